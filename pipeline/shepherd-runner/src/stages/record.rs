//! `record`: trajectory logs (issue 6) of the first K scenarios of one evaluation cell
//! (its `evaluated` input, `each = true` over a `mode-eval` or `strombom-eval` stage),
//! re-run with the same policy on the same seeded scenarios, so the recorded episodes are
//! exactly the evaluated ones. Writes `trajectories.mcap` (JSON with jsonschema schemas,
//! byte-deterministic) and `trajectories.rrd` (Rerun 0.36; the SDK stamps recording ids
//! and wall-clock time into it, so its bytes differ between runs) through
//! `shepherd-record`. A separate stage so evaluation cells stay fast and byte-stable.

use crate::stage::{CellRun, CellWork, InputCell, PlanContext, StageKind};
use crate::stages::mode_eval::{read_mode_policy, ModeEvalParams};
use crate::stages::push_eval::read_push_policy;
use crate::stages::strombom_eval::StrombomEvalParams;
use crate::tables::read_parquet;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use shepherd_mode::episode::{run_mode_episode, Chooser, Pusher};
use shepherd_mode::options::{Mode, OptionRunner};
use shepherd_record::mcap_writer::encode_mcap;
use shepherd_record::rrd_writer::encode_rrd;
use shepherd_record::{
    record_strombom_episode, ActiveOption, OptionMode, Trajectory, TrajectoryMeta,
    TrajectoryRecorder, MCAP_FILE, RRD_FILE,
};
use shepherd_sim::evaluate::scenario_for_seed;
use shepherd_sim::herding::HerdingEnv;
use shepherd_sim::mode_state::option_reward;
use shepherd_sim::strombom::StrombomDog;
use shepherd_sim::ParamError;
use std::io::Write;

/// The stage kind.
pub struct Record;

/// The first recorded trajectory as plain positions, for the report's top view (Fig 7):
/// `{title, field_size, goal: [x, y], goal_radius, dog: [[x, y]…], sheep: [[[x, y]…]…]}`
/// with `sheep[i][t]`.
pub const TOP_VIEW_FILE: &str = "top_view.json";

fn top_view_json(t: &Trajectory) -> serde_json::Value {
    let n = t.frames.first().map_or(0, |f| f.sheep.len());
    let sheep: Vec<Vec<[f64; 2]>> = (0..n)
        .map(|i| {
            t.frames
                .iter()
                .map(|f| [f.sheep[i].x, f.sheep[i].y])
                .collect()
        })
        .collect();
    serde_json::json!({
        "title": format!("{}, {} env, scenario {}", t.meta.cell_id, t.world.env, t.meta.scenario_index),
        "field_size": t.world.side,
        "goal": [t.world.goal.centre.x, t.world.goal.centre.y],
        "goal_radius": t.world.goal.radius,
        "dog": t.frames.iter().map(|f| [f.dog.x, f.dog.y]).collect::<Vec<_>>(),
        "sheep": sheep,
    })
}

/// `[stage.params]` of a `record` stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecordParams {
    /// K: how many of the evaluated scenarios to record, from the first.
    pub scenarios: u32,
}

impl Default for RecordParams {
    fn default() -> Self {
        RecordParams { scenarios: 3 }
    }
}

impl StageKind for Record {
    const NAME: &'static str = "record";
    const INPUTS: &'static [&'static str] = &["evaluated"];
    type Params = RecordParams;

    fn plan(p: &RecordParams, _ctx: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        if p.scenarios == 0 {
            return Err(ParamError::new("scenarios", 0, "must be at least 1"));
        }
        Ok(CellWork {
            episodes: u64::from(p.scenarios),
            eval_sets: Vec::new(),
        })
    }

    fn run(p: &RecordParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let [evaluated] = cell.inputs("evaluated") else {
            anyhow::bail!(
                "cell {} needs exactly one `evaluated` input (each = true)",
                cell.id
            );
        };
        let config = read_toml(&evaluated.file("config.toml"))?;
        let kind = config
            .get("kind")
            .and_then(|k| k.as_str())
            .unwrap_or_default()
            .to_owned();
        let params = config.get("params").cloned().ok_or_else(|| {
            anyhow::anyhow!(
                "{} has no [params]",
                evaluated.file("config.toml").display()
            )
        })?;
        let hash = sha256_hex(&std::fs::read(evaluated.file("config.toml"))?);
        let trajectories = match kind.as_str() {
            "strombom-eval" => {
                record_strombom(params.try_into()?, evaluated, &hash, p.scenarios, cell)?
            }
            "mode-eval" => record_mode(params.try_into()?, evaluated, &hash, p.scenarios, cell)?,
            other => anyhow::bail!(
                "cell {} is of kind {other:?}; `record` reads mode-eval and strombom-eval cells",
                evaluated.id
            ),
        };
        let mcap = encode_mcap(&trajectories)?;
        cell.write_with(MCAP_FILE, |f| Ok(f.write_all(&mcap)?))?;
        let rrd = encode_rrd(&trajectories)?;
        cell.write_with(RRD_FILE, |f| Ok(f.write_all(&rrd)?))?;
        let first = top_view_json(&trajectories[0]);
        cell.write_with(TOP_VIEW_FILE, |f| Ok(serde_json::to_writer(f, &first)?))
    }
}

fn read_toml(path: &std::path::Path) -> anyhow::Result<toml::Table> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("while reading {}", path.display()))?;
    text.parse::<toml::Table>()
        .map_err(|e| anyhow::anyhow!("while parsing {}: {e}", path.display()))
}

fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The first `k` scenario seeds of `table` in `cell` (rows of env `env`, if given).
fn first_seeds(
    cell: &InputCell,
    table: &str,
    env: Option<&str>,
    k: u32,
) -> anyhow::Result<Vec<(u32, u64)>> {
    let df = read_parquet(&cell.file(&format!("{table}.parquet")))?;
    let scenario = df.column("scenario")?.u32()?.clone();
    let seed = df.column("scenario_seed")?.u64()?.clone();
    let envs = match env {
        Some(_) => Some(df.column("env")?.str()?.clone()),
        None => None,
    };
    Ok(scenario
        .into_no_null_iter()
        .zip(seed.into_no_null_iter())
        .enumerate()
        .filter(|(row, _)| match (&envs, env) {
            (Some(envs), Some(e)) => envs.get(*row) == Some(e),
            _ => true,
        })
        .map(|(_, pair)| pair)
        .take(k as usize)
        .collect())
}

fn meta(
    evaluated: &InputCell,
    hash: &str,
    (index, seed): (u32, u64),
    policy: &str,
) -> TrajectoryMeta {
    TrajectoryMeta {
        cell_id: evaluated.id.clone(),
        config_hash: hash.to_owned(),
        scenario_index: index,
        scenario_seed: seed,
        policy: policy.to_owned(),
    }
}

fn record_strombom(
    p: StrombomEvalParams,
    evaluated: &InputCell,
    hash: &str,
    k: u32,
    cell: &CellRun<'_>,
) -> anyhow::Result<Vec<Trajectory>> {
    let env_name = format!("{:?}", p.env.preset).to_lowercase();
    let mut dog = StrombomDog::new(p.strombom)?;
    let mut out = Vec::new();
    for scenario in first_seeds(evaluated, "scenarios", None, k)? {
        let s = scenario_for_seed(&p.env.params, scenario.1);
        let mut env = HerdingEnv::new(p.env.params, p.sheep.params, &s)?;
        let (_, trajectory) = record_strombom_episode(
            &mut env,
            &mut dog,
            &s,
            &env_name,
            meta(evaluated, hash, scenario, "strombom"),
        );
        out.push(trajectory);
        cell.advance(1);
    }
    Ok(out)
}

fn record_mode(
    p: ModeEvalParams,
    evaluated: &InputCell,
    hash: &str,
    k: u32,
    cell: &CellRun<'_>,
) -> anyhow::Result<Vec<Trajectory>> {
    let trained = evaluated.inputs.first().ok_or_else(|| {
        anyhow::anyhow!("mode-eval cell {} lists no mode-train input", evaluated.id)
    })?;
    let policy = read_mode_policy(&trained.file("policy.bin"))?;
    let mut push = read_push_policy(&trained.file("push_policy.bin"))?;
    let side = push.meta.layout.scale;
    let mut pusher = Pusher {
        policy: &mut push,
        trained_side: side,
        options: p.options,
    };
    let mut runner = OptionRunner::default();
    let mut out = Vec::new();
    for scenario in first_seeds(evaluated, "evaluation", Some("main"), k)? {
        let s = scenario_for_seed(&p.main.params, scenario.1);
        let mut env = HerdingEnv::new(p.main.params, p.sheep.params, &s)?;
        env.reset(&s);
        let mut recorder =
            TrajectoryRecorder::start("main", &env, meta(evaluated, hash, scenario, &trained.id));
        run_mode_episode(
            &mut env,
            &s,
            &mut pusher,
            Chooser::Greedy(&policy),
            &mut runner,
            |e, action, mode, p_a, p_b, tau| {
                let mode = match mode {
                    Mode::Collect => OptionMode::Collect,
                    Mode::Drive => OptionMode::Drive,
                };
                // Per-step reward as logged: −0.005 a step, +30 on the step that succeeds.
                recorder.observe(
                    e,
                    action,
                    Some(ActiveOption {
                        mode,
                        p_a,
                        p_b,
                        tau,
                    }),
                    option_reward(e.success(), 1),
                );
            },
        );
        out.push(recorder.finish());
        cell.advance(1);
    }
    Ok(out)
}
