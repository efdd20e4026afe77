//! Synthetic experiments with parameter axes, several stages of one kind, reference
//! selectors, the optional columns, and several readings of Table 1: the shapes of
//! paper.toml, push-ablations.toml and readings.toml, at toy sizes. Numbers are either
//! drawn from a seeded generator (shape only) or set by hand where a test checks them.

use std::collections::BTreeMap;

use polars::prelude::*;
use rand::Rng;
use shepherd_report::{CellInput, ExperimentInput, RecordedEpisode, RecordedFrame, RecordedOption};

use super::{cell, push_eval_frame, push_train, rng, CONDITIONS, SCENARIOS};

pub fn axes(pairs: &[(&str, &str)]) -> BTreeMap<String, String> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// One evaluated scenario of a herding selector.
#[derive(Clone, Copy)]
pub struct Outcome {
    pub scenario: u32,
    pub success: bool,
    pub steps: u32,
    pub push_policy: Option<u32>,
    /// Modes of its decisions, in order (`true` = collect).
    pub collect: &'static [bool],
    /// Per decision: Eq. 4 held at the start.
    pub held: &'static [bool],
    /// What ended it; `None` derives it from success (`success` / `steps`).
    pub ended_by: Option<&'static str>,
    pub clusters: u32,
}

impl Outcome {
    pub fn new(scenario: u32, success: bool, steps: u32) -> Self {
        Outcome {
            scenario,
            success,
            steps,
            push_policy: None,
            collect: &[false],
            held: &[false],
            ended_by: None,
            clusters: 1,
        }
    }

    pub fn policy(mut self, k: u32) -> Self {
        self.push_policy = Some(k);
        self
    }
}

/// Evaluation and decision frames in the main env from hand-set outcomes, with or without
/// the optional columns (`ended_by`, `initial_clusters`, `held_at_start`).
pub fn herding_frames(outcomes: &[Outcome], optional: bool) -> (DataFrame, DataFrame) {
    let n = outcomes.len();
    let mut ev = df!(
        "scenario" => outcomes.iter().map(|o| o.scenario).collect::<Vec<_>>(),
        "scenario_seed" => outcomes.iter().map(|o| 1000 + u64::from(o.scenario)).collect::<Vec<_>>(),
        "env" => vec!["main"; n],
        "success" => outcomes.iter().map(|o| o.success).collect::<Vec<_>>(),
        "steps" => outcomes.iter().map(|o| o.steps).collect::<Vec<_>>(),
        "decisions" => outcomes.iter().map(|o| o.collect.len() as u32).collect::<Vec<_>>(),
    )
    .expect("a valid frame");
    let (mut scenario, mut index, mut start, mut mode, mut tau, mut held, mut policy) =
        (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for o in outcomes {
        let k = o.collect.len() as u32;
        for (i, c) in o.collect.iter().enumerate() {
            scenario.push(o.scenario);
            index.push(i as u32);
            start.push(i as u32 * o.steps / k);
            mode.push(if *c { "collect" } else { "drive" });
            tau.push((o.steps / k).max(1));
            held.push(o.held.get(i).copied().unwrap_or(false));
            policy.push(o.push_policy.unwrap_or(0));
        }
    }
    let rows = scenario.len();
    let mut de = df!(
        "scenario" => scenario, "env" => vec!["main"; rows], "index" => index,
        "start_step" => start, "mode" => mode, "tau" => tau
    )
    .expect("a valid frame");
    if optional {
        ev.with_column(Column::new(
            "ended_by".into(),
            outcomes
                .iter()
                .map(|o| {
                    o.ended_by
                        .unwrap_or(if o.success { "success" } else { "steps" })
                })
                .collect::<Vec<_>>(),
        ))
        .expect("a column");
        ev.with_column(Column::new(
            "initial_clusters".into(),
            outcomes.iter().map(|o| o.clusters).collect::<Vec<_>>(),
        ))
        .expect("a column");
        de.with_column(Column::new("held_at_start".into(), held))
            .expect("a column");
    }
    if outcomes.iter().any(|o| o.push_policy.is_some()) {
        ev.with_column(Column::new(
            "push_policy".into(),
            outcomes
                .iter()
                .map(|o| o.push_policy.unwrap_or(0))
                .collect::<Vec<_>>(),
        ))
        .expect("a column");
        de.with_column(Column::new("push_policy".into(), policy))
            .expect("a column");
    }
    (ev, de)
}

/// A `mode-eval` or `selector-eval` cell from hand-set outcomes.
pub fn herding_cell(
    stage: &str,
    kind: &str,
    id: &str,
    axes: BTreeMap<String, String>,
    outcomes: &[Outcome],
    optional: bool,
) -> CellInput {
    let (evaluation, decisions) = herding_frames(outcomes, optional);
    let mut c = cell(stage, kind, id, axes);
    c.tables.insert("evaluation".to_string(), evaluation);
    c.tables.insert("decisions".to_string(), decisions);
    c
}

/// A `strombom-eval` cell from hand-set outcomes (`scenarios` table, the runner's shape).
pub fn strombom_cell(
    stage: &str,
    id: &str,
    axes: BTreeMap<String, String>,
    outcomes: &[Outcome],
) -> CellInput {
    let (evaluation, _) = herding_frames(outcomes, true);
    let evaluation = evaluation
        .drop_many(["env", "decisions"])
        .select([
            "scenario",
            "scenario_seed",
            "success",
            "steps",
            "ended_by",
            "initial_clusters",
        ])
        .expect("the columns");
    let mut c = cell(stage, "strombom-eval", id, axes);
    c.tables.insert("evaluation".to_string(), evaluation);
    c
}

fn experiment(name: &str, description: &str, cells: Vec<CellInput>) -> ExperimentInput {
    ExperimentInput {
        name: name.to_string(),
        description: description.to_string(),
        git_revision: "0000000".to_string(),
        machine: "test machine".to_string(),
        total_wall_seconds: None,
        elapsed_wall_seconds: None,
        cells,
        trajectory: None,
        recordings: Default::default(),
    }
}

/// The hand-checkable paired case: main env, four scenarios. The learned curriculum
/// selector (two runs) against drive-only (three push policies) and the Strömbom dog.
///
/// | scenario | learned A | learned B | drive-only p0 / p1 / p2 | Strömbom |
/// |---|---|---|---|---|
/// | 0 | 100 ✓ | 120 ✓ | 150 ✓ / 150 ✓ / 150 ✓ | 200 ✓ |
/// | 1 | 200 ✓ | 220 ✓ | 150 ✓ / 300 ✓ / 150 ✓ | 200 ✓ |
/// | 2 | 3500 ✗ | 400 ✓ | 150 ✓ / 600 ✓ / 3500 ✗ | 200 ✓ |
/// | 3 | 300 ✓ | 3500 ✗ | 150 ✓ / 150 ✓ / 150 ✓ | 200 ✓ |
pub fn paired_case() -> ExperimentInput {
    let o = Outcome::new;
    let learned = |seed: &str, outcomes: &[Outcome]| {
        herding_cell(
            "mode-eval",
            "mode-eval",
            &format!("mode-eval/curriculum/seed-{seed}"),
            axes(&[("condition", "curriculum"), ("seed", seed)]),
            outcomes,
            true,
        )
    };
    let drive_only: Vec<Outcome> = [
        [150, 150, 150, 150],
        [150, 300, 600, 150],
        [150, 150, 3500, 150],
    ]
    .iter()
    .enumerate()
    .flat_map(|(k, steps)| {
        steps
            .iter()
            .enumerate()
            .map(move |(s, t)| o(s as u32, *t < 3500, *t).policy(k as u32))
    })
    .collect();
    experiment(
        "paired",
        "A hand-checkable paired case",
        vec![
            learned(
                "0",
                &[
                    o(0, true, 100),
                    o(1, true, 200),
                    o(2, false, 3500),
                    o(3, true, 300),
                ],
            ),
            learned(
                "1",
                &[
                    o(0, true, 120),
                    o(1, true, 220),
                    o(2, true, 400),
                    o(3, false, 3500),
                ],
            ),
            herding_cell(
                "selector-eval",
                "selector-eval",
                "selector-eval/drive-only",
                axes(&[("selector", "drive-only")]),
                &drive_only,
                true,
            ),
            strombom_cell(
                "strombom",
                "strombom/main",
                axes(&[("env.preset", "main")]),
                &(0..4).map(|s| o(s, true, 200)).collect::<Vec<_>>(),
            ),
        ],
    )
}

/// Drawn outcomes of one policy on `SCENARIOS` main-env scenarios: success with
/// probability `p`, greedy ones choosing the same mode over and over with one-step options.
fn drawn(tag: &str, seed: u32, p: f64, greedy: bool, policy: Option<u32>) -> Vec<Outcome> {
    const GREEDY: [bool; 6] = [false; 6];
    const GREEDY_HELD: [bool; 6] = [true, true, true, true, true, false];
    const SAMPLED: [bool; 5] = [true, false, true, false, false];
    const SAMPLED_HELD: [bool; 5] = [false; 5];
    let mut r = rng(tag, seed);
    (0..SCENARIOS)
        .map(|s| {
            let ok = r.random::<f64>() < p;
            Outcome {
                scenario: s,
                success: ok,
                steps: if ok { r.random_range(400..3000) } else { 3500 },
                push_policy: policy,
                collect: if greedy { &GREEDY } else { &SAMPLED },
                held: if greedy { &GREEDY_HELD } else { &SAMPLED_HELD },
                ended_by: if ok {
                    Some("success")
                } else if greedy {
                    Some("decisions")
                } else {
                    Some("steps")
                },
                clusters: 1 + s % 2,
            }
        })
        .collect()
}

/// paper.toml's shape: mode selection with `options.drive_offset` ∈ {0.0, 0.2} and
/// `actions` ∈ {sample, greedy}, the three reference selectors at both offsets, the
/// Strömbom dog, every optional column.
pub fn paper_like() -> ExperimentInput {
    let mut cells = Vec::new();
    for condition in CONDITIONS {
        for seed in 0..2u32 {
            cells.push(push_train(condition, seed));
        }
    }
    for offset in ["0.0", "0.2"] {
        for condition in CONDITIONS {
            for seed in 0..2u32 {
                for actions in ["sample", "greedy"] {
                    let greedy = actions == "greedy";
                    let p = match (greedy, offset) {
                        (true, _) => 0.3,
                        (false, "0.0") => 0.8,
                        _ => 0.95,
                    };
                    let tag = format!("mode/{condition}/{offset}/{actions}");
                    cells.push(herding_cell(
                        "mode-eval",
                        "mode-eval",
                        &format!("mode-eval/{condition}/offset-{offset}/{actions}/seed-{seed:02}"),
                        axes(&[
                            ("condition", condition),
                            ("seed", &seed.to_string()),
                            ("actions", actions),
                            ("options.drive_offset", offset),
                        ]),
                        &drawn(&tag, seed, p, greedy, None),
                        true,
                    ));
                }
            }
        }
        for (selector, p) in [
            ("drive-only", 0.85),
            ("collect-only", 0.05),
            ("uniform", 0.4),
        ] {
            let outcomes: Vec<Outcome> = (0..3)
                .flat_map(|k| drawn(&format!("{selector}/{offset}"), k, p, false, Some(k)))
                .collect();
            cells.push(herding_cell(
                "selector-eval",
                "selector-eval",
                &format!("selector-eval/{selector}/offset-{offset}"),
                axes(&[("selector", selector), ("options.drive_offset", offset)]),
                &outcomes,
                true,
            ));
        }
    }
    cells.push(strombom_cell(
        "strombom",
        "strombom/main",
        axes(&[("env.preset", "main")]),
        &drawn("strombom", 0, 0.9, false, None),
    ));
    for c in &mut cells {
        c.config_summary
            .insert("sheep.preset".to_string(), "paper".to_string());
    }
    experiment(
        "paper-like",
        "Mode selection faithful and improved, sampled and greedy, beside the reference selectors",
        cells,
    )
}

/// A recorded main-env episode of scenario `k` (15 sheep walking to the goal in two
/// clusters that merge, the dog behind them, collect then drive), `frames` frames every
/// 10th step.
pub fn recorded_episode(k: u32, frames: u32) -> RecordedEpisode {
    let mut r = rng(&format!("recorded/{k}"), k);
    let starts: Vec<(f32, f32)> = (0..15)
        .map(|i| {
            let base = if i < 8 { 40.0 } else { 120.0 };
            (
                base + r.random_range(0.0..20.0),
                base + r.random_range(0.0..20.0),
            )
        })
        .collect();
    let goal = (180.0f32, 180.0f32);
    RecordedEpisode {
        scenario_index: k,
        env: "main".to_string(),
        field_size: 200.0,
        goal: (180.0, 180.0),
        goal_radius: 10.0,
        frames: (0..frames)
            .map(|t| {
                let a = t as f32 / frames.max(2).saturating_sub(1) as f32;
                let sheep: Vec<(f32, f32)> = starts
                    .iter()
                    .map(|p| (p.0 + a * (goal.0 - p.0), p.1 + a * (goal.1 - p.1)))
                    .collect();
                let collect = a < 0.4;
                RecordedFrame {
                    step: t * 10,
                    clusters: (0..15)
                        .map(|i| if collect && i >= 8 { 8 } else { 0 })
                        .collect(),
                    dog: (sheep[0].0 - 5.0, sheep[0].1 - 5.0),
                    option: (t > 0).then_some(RecordedOption {
                        collect,
                        p_a: sheep[0],
                        p_b: if collect { sheep[8] } else { goal },
                    }),
                    sheep,
                }
            })
            .collect(),
    }
}

/// `input` with a recording of scenarios 0, 1, 2 for every cell the report asks for, of
/// 20 + 5·(cell's position) frames.
pub fn with_recordings(mut input: ExperimentInput) -> ExperimentInput {
    let wanted = shepherd_report::recordings_wanted(&input).expect("the synthetic input reads");
    for (i, id) in wanted.into_iter().enumerate() {
        let episodes = (0..3)
            .map(|k| recorded_episode(k, 20 + 5 * i as u32))
            .collect();
        input.recordings.insert(id, episodes);
    }
    input
}

/// push-ablations.toml's shape: three push-train stages, each with its push-eval stage,
/// at very different success rates (so pooling them would show).
pub fn push_ablations_like() -> ExperimentInput {
    let mut cells = Vec::new();
    for (suffix, p) in [("raw-eq3", 0.05), ("frame", 0.5), ("frame-walls", 0.95)] {
        for condition in CONDITIONS {
            for seed in 0..2u32 {
                let mut train = push_train(condition, seed);
                train.stage = format!("push-train-{suffix}");
                train.cell_id = format!("push-train-{suffix}/{condition}/seed-{seed:02}");
                train
                    .config_summary
                    .insert("basis.kind".to_string(), suffix.to_string());
                cells.push(train);
                let mut eval = cell(
                    &format!("push-eval-{suffix}"),
                    "push-eval",
                    &format!("push-eval-{suffix}/{condition}/seed-{seed:02}"),
                    axes(&[("condition", condition), ("seed", &seed.to_string())]),
                );
                let p = if condition == "curriculum" {
                    p
                } else {
                    p / 2.0
                };
                eval.tables.insert(
                    "evaluation".to_string(),
                    push_eval_frame(p, &format!("{suffix}/{condition}"), seed),
                );
                cells.push(eval);
            }
        }
    }
    experiment("push-ablations-like", "Push sub-task on three bases", cells)
}

/// Table 1's three readings (`sheep.r_dog` 45, 4, 5) and reading B with dog-in-range
/// sheep: Strömbom in both envs (success set by hand), raw Eq. 3 and default push
/// training, push evaluation, a short mode evaluation.
pub fn readings_like() -> ExperimentInput {
    let o = Outcome::new;
    let readings: [(&str, Option<&str>, &str, [bool; 4]); 4] = [
        ("paper-45-5", None, "45.0", [false, false, false, false]),
        ("paper", None, "4.0", [true, true, true, true]),
        ("paper-044-5-5", None, "5.0", [false, false, false, false]),
        (
            "paper",
            Some("dog-in-range"),
            "4.0",
            [true, false, false, false],
        ),
    ];
    let mut cells = Vec::new();
    for (preset, respond, r_dog, main_success) in readings {
        let suffix = if respond.is_some() {
            "-dog-in-range"
        } else {
            ""
        };
        let mut reading: Vec<(&str, &str)> = vec![("sheep.preset", preset)];
        if let Some(r) = respond {
            reading.push(("sheep.respond", r));
        }
        let with = |extra: &[(&str, &str)]| {
            let mut pairs = reading.clone();
            pairs.extend_from_slice(extra);
            axes(&pairs)
        };
        for env in ["simplified", "main"] {
            let outcomes: Vec<Outcome> = (0..4u32)
                .map(|s| {
                    let ok = env == "simplified" || main_success[s as usize];
                    Outcome {
                        clusters: if preset == "paper" { 1 } else { 1 + s },
                        ..o(s, ok, if ok { 500 + 100 * s } else { 3500 })
                    }
                })
                .collect();
            cells.push(strombom_cell(
                &format!("strombom{suffix}"),
                &format!("strombom{suffix}/{preset}/{env}"),
                with(&[("env.preset", env)]),
                &outcomes,
            ));
        }
        for (stage, basis) in [
            ("push-train-raw-eq3", "raw-eq3"),
            ("push-train", "frame-walls-normal"),
        ] {
            if respond.is_some() && basis == "raw-eq3" {
                continue;
            }
            for condition in CONDITIONS {
                for seed in 0..2u32 {
                    let mut c = push_train(condition, seed);
                    c.stage = format!("{stage}{suffix}");
                    c.cell_id = format!("{stage}{suffix}/{preset}/{condition}/seed-{seed:02}");
                    c.axes.extend(with(&[]));
                    c.config_summary
                        .insert("sheep.r_dog".to_string(), r_dog.to_string());
                    c.config_summary
                        .insert("curriculum.d0".to_string(), "1.0".to_string());
                    c.config_summary
                        .insert("basis.kind".to_string(), basis.to_string());
                    cells.push(c);
                    let eval_stage = stage.replace("train", "eval");
                    let mut e = cell(
                        &format!("{eval_stage}{suffix}"),
                        "push-eval",
                        &format!("{eval_stage}{suffix}/{preset}/{condition}/seed-{seed:02}"),
                        with(&[("condition", condition), ("seed", &seed.to_string())]),
                    );
                    e.tables.insert(
                        "evaluation".to_string(),
                        push_eval_frame(0.5, &format!("{eval_stage}/{preset}"), seed),
                    );
                    cells.push(e);
                }
            }
        }
        for condition in CONDITIONS {
            cells.push(herding_cell(
                &format!("mode-eval{suffix}"),
                "mode-eval",
                &format!("mode-eval{suffix}/{preset}/{condition}"),
                with(&[("condition", condition), ("seed", "0")]),
                &[o(0, true, 900), o(1, main_success[1], 1000)],
                false,
            ));
        }
    }
    experiment("readings-like", "Table 1 read three ways", cells)
}
