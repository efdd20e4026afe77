//! A small synthetic experiment with every contract table, for the tests and the example
//! report. The numbers are drawn from a seeded generator and mean nothing: they only
//! exercise the report's code paths at the shape of the real protocol.

#![allow(dead_code)]

pub mod swarm;
pub mod variants;
pub mod written;

use std::collections::BTreeMap;

use polars::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shepherd_report::{CellInput, ExperimentInput, TrajectoryInput};

pub const SEEDS: u32 = 3;
pub const PUSH_EPISODES: u32 = 300;
pub const SCENARIOS: u32 = 20;
pub const SIMPLIFIED_EPISODES: u32 = 20;
pub const MAIN_EPISODES: u32 = 150;

pub fn rng(tag: &str, seed: u32) -> ChaCha8Rng {
    let h = tag.bytes().fold(1469598103934665603u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(1099511628211)
    });
    ChaCha8Rng::seed_from_u64(h ^ u64::from(seed))
}

fn axes(pairs: &[(&str, String)]) -> BTreeMap<String, String> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

pub fn cell(stage: &str, kind: &str, id: &str, axes: BTreeMap<String, String>) -> CellInput {
    let mut config_summary = BTreeMap::new();
    config_summary.insert("preset".to_string(), "paper".to_string());
    config_summary.insert(
        "features".to_string(),
        "rotation-invariant tiles".to_string(),
    );
    if let Some(seed) = axes.get("seed") {
        config_summary.insert("seed".to_string(), seed.clone());
    }
    CellInput {
        stage: stage.to_string(),
        kind: kind.to_string(),
        cell_id: id.to_string(),
        axes,
        complete: true,
        tables: BTreeMap::new(),
        wall_seconds: Some(1.5),
        each_input: None,
        config_hash: format!("{:016x}", id.len() * 7919),
        config_summary,
    }
}

pub const CONDITIONS: [&str; 2] = ["curriculum", "non-curriculum"];

pub fn push_train(condition: &str, seed: u32) -> CellInput {
    let mut r = rng(&format!("push-train/{condition}"), seed);
    let d_max = 2f64.sqrt() * 60.0;
    let (mut episode, mut reward, mut norm, mut success, mut length) =
        (vec![], vec![], vec![], vec![], vec![]);
    let (mut d_ab, mut d_a_dog, mut b_ab, mut b_a_dog) = (vec![], vec![], vec![], vec![]);
    for e in 0..PUSH_EPISODES {
        let progress = f64::from(e) / f64::from(PUSH_EPISODES);
        let (p, bound_ab, bound_dog) = if condition == "curriculum" {
            (
                0.3 + 0.6 * progress,
                (3.2 + 60.0 * progress).min(d_max),
                (46.0 + 30.0 * progress).min(d_max),
            )
        } else {
            (0.03, d_max, d_max)
        };
        let s = r.random::<f64>() < p;
        let ab = bound_ab * r.random_range(0.3..1.0);
        let dog = bound_dog * r.random_range(0.3..1.0);
        let len: u32 = if s { r.random_range(20..200) } else { 250 };
        let rew = -0.06 * f64::from(len) + if s { 15.0 } else { 0.0 };
        episode.push(e);
        reward.push(rew);
        norm.push((rew + 15.0) * (ab + dog) / (2.0 * d_max));
        success.push(s);
        length.push(len);
        d_ab.push(ab);
        d_a_dog.push(dog);
        b_ab.push(bound_ab);
        b_a_dog.push(bound_dog);
    }
    let df = df!(
        "episode" => episode, "reward" => reward, "normalized_reward" => norm,
        "success" => success, "length" => length, "d_ab" => d_ab, "d_a_dog" => d_a_dog,
        "bound_d_ab" => b_ab, "bound_d_a_dog" => b_a_dog
    )
    .expect("a valid frame");
    let mut c = cell(
        "push-train",
        "push-train",
        &format!("push/{condition}/seed-{seed:02}"),
        axes(&[
            ("condition", condition.to_string()),
            ("seed", seed.to_string()),
        ]),
    );
    c.tables.insert("episodes".to_string(), df);
    c
}

pub fn push_eval_frame(p: f64, tag: &str, seed: u32) -> DataFrame {
    let mut r = rng(tag, seed);
    let (mut scenario, mut success, mut length) = (vec![], vec![], vec![]);
    for s in 0..SCENARIOS {
        let ok = r.random::<f64>() < p;
        scenario.push(s);
        success.push(ok);
        length.push(if ok { r.random_range(30u32..220) } else { 250 });
    }
    df!("scenario" => scenario, "success" => success, "length" => length).expect("a valid frame")
}

pub fn push_eval(condition: &str, seed: u32) -> CellInput {
    let p = if condition == "curriculum" { 0.9 } else { 0.05 };
    let mut c = cell(
        "push-eval",
        "push-eval",
        &format!("push-eval/{condition}/seed-{seed:02}"),
        axes(&[
            ("condition", condition.to_string()),
            ("seed", seed.to_string()),
        ]),
    );
    c.tables.insert(
        "evaluation".to_string(),
        push_eval_frame(p, &format!("push-eval/{condition}"), seed),
    );
    c
}

pub fn push_eval_strombom() -> CellInput {
    let mut c = cell(
        "push-strombom",
        "push-strombom",
        "push-strombom/0",
        axes(&[]),
    );
    c.tables.insert(
        "evaluation".to_string(),
        push_eval_frame(0.85, "push-eval/strombom", 0),
    );
    c
}

pub fn mode_train(condition: &str, seed: u32) -> CellInput {
    let mut r = rng(&format!("mode-train/{condition}"), seed);
    let simplified = if condition == "curriculum" {
        SIMPLIFIED_EPISODES
    } else {
        0
    };
    let mut cols: (Vec<u32>, Vec<String>, Vec<f64>, Vec<bool>) = Default::default();
    let mut counts: (Vec<u32>, Vec<u32>, Vec<u32>, Vec<u32>) = Default::default();
    for e in 0..simplified + MAIN_EPISODES {
        let main = e >= simplified;
        let progress = f64::from(e.saturating_sub(simplified)) / f64::from(MAIN_EPISODES);
        let ok = r.random::<f64>() < if main { 0.4 + 0.5 * progress } else { 0.7 };
        let decisions: u32 = r.random_range(40..350);
        let steps = decisions * r.random_range(5..10);
        let collect = r.random_range(0..decisions);
        cols.0.push(e);
        cols.1
            .push(if main { "main" } else { "simplified" }.to_string());
        cols.2
            .push(if ok { 30.0 } else { -0.005 * f64::from(steps) });
        cols.3.push(ok);
        counts.0.push(decisions);
        counts.1.push(steps);
        counts.2.push(collect);
        counts.3.push(decisions - collect);
    }
    let df = df!(
        "episode" => cols.0, "env" => cols.1, "reward" => cols.2, "success" => cols.3,
        "decisions" => counts.0, "steps" => counts.1, "collect" => counts.2, "drive" => counts.3
    )
    .expect("a valid frame");
    let mut c = cell(
        "mode-train",
        "mode-train",
        &format!("mode/{condition}/seed-{seed:02}"),
        axes(&[
            ("condition", condition.to_string()),
            ("seed", seed.to_string()),
        ]),
    );
    c.tables.insert("episodes".to_string(), df);
    c
}

#[derive(Default)]
struct ModeEvalColumns(Vec<u32>, Vec<String>, Vec<bool>, Vec<u32>, Vec<u32>);

#[derive(Default)]
struct DecisionColumns(
    Vec<u32>,
    Vec<String>,
    Vec<u32>,
    Vec<u32>,
    Vec<String>,
    Vec<u32>,
);

/// Evaluation and decision frames of one mode policy in the given envs.
pub fn mode_eval_frames(tag: &str, seed: u32, envs: &[&str]) -> (DataFrame, DataFrame) {
    let mut r = rng(tag, seed);
    let mut ev = ModeEvalColumns::default();
    let mut de = DecisionColumns::default();
    for env in envs {
        let (budget, early_collect) = if *env == "main" {
            (3500, 0.6)
        } else {
            (1500, 0.1)
        };
        for s in 0..SCENARIOS {
            let ok = r.random::<f64>() < 0.93;
            let steps: u32 = if ok {
                r.random_range(budget / 5..budget * 3 / 4)
            } else {
                budget
            };
            let mut t = 0;
            let mut index = 0;
            while t < steps {
                let tau = r.random_range(3..=10).min(steps - t);
                let p_collect = early_collect * (1.0 - f64::from(t) / f64::from(budget));
                de.0.push(s);
                de.1.push(env.to_string());
                de.2.push(index);
                de.3.push(t);
                de.4.push(
                    if r.random::<f64>() < p_collect {
                        "collect"
                    } else {
                        "drive"
                    }
                    .to_string(),
                );
                de.5.push(tau);
                t += tau;
                index += 1;
            }
            ev.0.push(s);
            ev.1.push(env.to_string());
            ev.2.push(ok);
            ev.3.push(steps);
            ev.4.push(index);
        }
    }
    (
        df!("scenario" => ev.0, "env" => ev.1, "success" => ev.2, "steps" => ev.3, "decisions" => ev.4)
            .expect("a valid frame"),
        df!("scenario" => de.0, "env" => de.1, "index" => de.2, "start_step" => de.3,
            "mode" => de.4, "tau" => de.5)
        .expect("a valid frame"),
    )
}

pub fn mode_eval(condition: &str, seed: u32) -> CellInput {
    let envs: &[&str] = if condition == "curriculum" {
        &["simplified", "main"]
    } else {
        &["main"]
    };
    let (evaluation, decisions) = mode_eval_frames(&format!("mode-eval/{condition}"), seed, envs);
    let mut c = cell(
        "mode-eval",
        "mode-eval",
        &format!("mode-eval/{condition}/seed-{seed:02}"),
        axes(&[
            ("condition", condition.to_string()),
            ("seed", seed.to_string()),
        ]),
    );
    c.tables.insert("evaluation".to_string(), evaluation);
    c.tables.insert("decisions".to_string(), decisions);
    c
}

pub fn strombom_eval(env: &str) -> CellInput {
    let mut r = rng(&format!("strombom/{env}"), 0);
    let budget = if env == "main" { 3500u32 } else { 1500 };
    let (mut scenario, mut seed, mut success, mut steps) = (vec![], vec![], vec![], vec![]);
    for s in 0..SCENARIOS {
        let ok = r.random::<f64>() < 0.8;
        scenario.push(s);
        seed.push(1000 + u64::from(s));
        success.push(ok);
        steps.push(if ok {
            r.random_range(budget / 4..budget)
        } else {
            budget
        });
    }
    let mut c = cell(
        "strombom",
        "strombom-eval",
        &format!("strombom/{env}"),
        axes(&[("env", env.to_string())]),
    );
    c.tables.insert(
        "evaluation".to_string(),
        df!("scenario" => scenario, "seed" => seed, "success" => success, "steps" => steps)
            .expect("a valid frame"),
    );
    c
}

/// A short herding episode: sheep drift towards the goal, the dog circles behind them.
pub fn trajectory() -> TrajectoryInput {
    let mut r = rng("trajectory", 0);
    let goal = (40.0, 40.0);
    let steps = 120;
    let sheep: Vec<Vec<(f64, f64)>> = (0..15)
        .map(|_| {
            let mut p = (r.random_range(5.0..25.0), r.random_range(5.0..25.0));
            (0..=steps)
                .map(|_| {
                    let here = p;
                    p.0 += 0.2 * (goal.0 - p.0) / 40.0 + r.random_range(-0.3..0.3);
                    p.1 += 0.2 * (goal.1 - p.1) / 40.0 + r.random_range(-0.3..0.3);
                    here
                })
                .collect()
        })
        .collect();
    let dog = (0..=steps)
        .map(|t| {
            let a = f64::from(t) / 20.0;
            (
                10.0 + 8.0 * a.cos() + 0.15 * f64::from(t),
                10.0 + 8.0 * a.sin() + 0.15 * f64::from(t),
            )
        })
        .collect();
    TrajectoryInput {
        title: "synthetic episode, simplified env".to_string(),
        field_size: 50.0,
        origin: 0.0,
        goal,
        goal_radius: 8.7,
        steps,
        dog,
        sheep,
    }
}

/// Every stage with `SEEDS` seeds per condition, plus one incomplete cell and one complete
/// cell without its table (both must be named as missing and left out).
pub fn experiment() -> ExperimentInput {
    let mut cells = Vec::new();
    for condition in CONDITIONS {
        for seed in 0..SEEDS {
            cells.push(push_train(condition, seed));
            cells.push(push_eval(condition, seed));
            cells.push(mode_train(condition, seed));
            cells.push(mode_eval(condition, seed));
        }
    }
    cells.push(push_eval_strombom());
    cells.push(strombom_eval("simplified"));
    cells.push(strombom_eval("main"));
    cells.extend(broken_cells());
    ExperimentInput {
        name: "synthetic".to_string(),
        description: "A synthetic experiment for the report's tests".to_string(),
        git_revision: "0000000".to_string(),
        machine: "test machine".to_string(),
        total_wall_seconds: Some(123.4),
        elapsed_wall_seconds: Some(61.7),
        cells,
        trajectory: Some(trajectory()),
        recordings: Default::default(),
    }
}

/// An incomplete push-eval cell with perfect numbers (must not raise the mean) and a
/// complete mode-eval cell that lacks its decisions table.
pub fn broken_cells() -> Vec<CellInput> {
    let mut incomplete = push_eval("curriculum", 99);
    incomplete.cell_id = "push-eval/curriculum/seed-99".to_string();
    incomplete.complete = false;
    incomplete.tables.insert(
        "evaluation".to_string(),
        df!("scenario" => (0..SCENARIOS).collect::<Vec<u32>>(),
            "success" => vec![true; SCENARIOS as usize],
            "length" => vec![1u32; SCENARIOS as usize])
        .expect("a valid frame"),
    );
    let mut tableless = mode_eval("non-curriculum", 98);
    tableless.cell_id = "mode-eval/non-curriculum/seed-98".to_string();
    tableless.tables.remove("decisions");
    vec![incomplete, tableless]
}
