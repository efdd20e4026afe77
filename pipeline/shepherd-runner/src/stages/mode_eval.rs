//! `mode-eval`: each trained mode policy of its `policy` input (a `mode-train` cell), greedy,
//! on the shared shepherding scenarios of the main env, with the push policy it was trained
//! on; curriculum policies as they stood after the simplified episodes also on the same
//! scenarios of the simplified env (Fig 4, upper part). Writes `evaluation.parquet`
//! (`scenario, scenario_seed, env, success, steps, decisions`) and `decisions.parquet` (`scenario, env,
//! index, start_step, mode, tau`), every decision of every episode, and the trajectories of the
//! first `record` main-env scenarios as they are evaluated ([`super::recording`]).

use crate::stage::{CellRun, CellWork, PlanContext, StageKind};
use crate::stages::mode_train::prefixed;
use crate::stages::push_eval::read_push_policy;
use crate::stages::{recording, trained_world};
use crate::world_config::{HerdingEnvConfig, HerdingEnvInput, SheepConfig};
use anyhow::Context;
use polars::prelude::*;
use serde::{Deserialize, Serialize};
use shepherd_mode::episode::Pusher;
use shepherd_mode::options::OptionConfig;
use shepherd_mode::{
    evaluate_mode_observed, EvalObserver, ModeDecisionRow, ModeEvalRow, ModePolicy,
};
use shepherd_sim::herding::HerdingPreset;
use shepherd_sim::ParamError;

/// The stage kind.
pub struct ModeEval;

/// `[stage.params]` of a `mode-eval` stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeEvalParams {
    /// The shared evaluation scenarios: a name declared under `[eval_sets]`.
    pub eval_set: String,
    /// Table 3, main row.
    #[serde(default)]
    pub main: HerdingEnvConfig,
    /// Table 3, simplified row.
    #[serde(default = "simplified_env")]
    pub simplified: HerdingEnvConfig,
    /// Table 1.
    #[serde(default)]
    pub sheep: SheepConfig,
    /// Retargeting rule and push-state normalisation (as in training, by default).
    #[serde(default)]
    pub options: OptionConfig,
    /// K: record the first K main-env scenarios (0: none).
    #[serde(default = "recording::default_record")]
    pub record: u32,
    /// Record every this many steps (and the last step).
    #[serde(default = "recording::default_record_every")]
    pub record_every: u32,
}

fn simplified_env() -> HerdingEnvConfig {
    HerdingEnvInput {
        preset: HerdingPreset::Simplified,
        ..HerdingEnvInput::default()
    }
    .into()
}

/// Reads a mode policy file, naming it in any error.
pub fn read_mode_policy(path: &std::path::Path) -> anyhow::Result<ModePolicy> {
    let bytes = std::fs::read(path).with_context(|| format!("while reading {}", path.display()))?;
    ModePolicy::from_bytes(&bytes).with_context(|| format!("while reading {}", path.display()))
}

impl StageKind for ModeEval {
    const NAME: &'static str = "mode-eval";
    const TAKES_CONDITION: bool = true;
    const INPUTS: &'static [&'static str] = &["policy"];
    type Params = ModeEvalParams;

    fn plan(p: &ModeEvalParams, ctx: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        p.main.params.validate().map_err(|e| prefixed("main", e))?;
        p.simplified
            .params
            .validate()
            .map_err(|e| prefixed("simplified", e))?;
        p.sheep.params.validate()?;
        recording::validate(p.record_every)?;
        let set = ctx.eval_set("eval_set", &p.eval_set)?;
        let envs = if ctx.condition == Some(crate::spec::Condition::NonCurriculum) {
            1
        } else {
            2
        };
        Ok(CellWork {
            episodes: envs * u64::from(set.scenarios),
            eval_sets: vec![set.name.clone()],
        })
    }

    fn run(p: &ModeEvalParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let [trained] = cell.inputs("policy") else {
            anyhow::bail!(
                "cell {} needs exactly one `policy` input (each = true)",
                cell.id
            );
        };
        trained_world::check(
            cell.id,
            trained,
            &[
                ("sheep", trained_world::value(&p.sheep)?),
                ("options", trained_world::value(&p.options)?),
            ],
        )?;
        let seeds = cell.eval_set(&p.eval_set)?.scenario_seeds();
        let mut push = read_push_policy(&trained.file("push_policy.bin"))?;
        let side = push.meta.layout.scale;
        let mut pusher = Pusher {
            policy: &mut push,
            trained_side: side,
            options: p.options,
        };
        let (mut rows, mut decisions): (Vec<ModeEvalRow>, Vec<ModeDecisionRow>) =
            (Vec::new(), Vec::new());
        let mut recorder = recording::ModeRecorder::new(p.record, "main", |k| {
            let scenario = (k, seeds[k as usize]);
            recording::meta(cell, scenario, &trained.id, p.record_every)
        });
        // The policy after the simplified episodes (curriculum cells) in the simplified env,
        // then the final policy in the main env.
        let runs = [
            ("after-simplified.bin", &p.simplified.params, "simplified"),
            ("policy.bin", &p.main.params, "main"),
        ];
        for (file, env, env_name) in runs {
            let path = trained.file(file);
            if file != "policy.bin" && !path.exists() {
                continue;
            }
            let policy = read_mode_policy(&path)?;
            // Only the main env's episodes are recorded.
            let observer: &mut dyn EvalObserver = if env_name == "main" {
                &mut recorder
            } else {
                &mut ()
            };
            let (r, d) = evaluate_mode_observed(
                &policy,
                &mut pusher,
                env,
                env_name,
                &p.sheep.params,
                &seeds,
                observer,
            )?;
            rows.extend(r);
            decisions.extend(d);
            cell.advance(seeds.len() as u64);
        }
        let mut evaluation = df!(
            "scenario" => rows.iter().map(|r| r.scenario).collect::<Vec<_>>(),
            "scenario_seed" => rows.iter().map(|r| seeds[r.scenario as usize]).collect::<Vec<_>>(),
            "env" => rows.iter().map(|r| r.env.as_str()).collect::<Vec<_>>(),
            "success" => rows.iter().map(|r| r.success).collect::<Vec<_>>(),
            "steps" => rows.iter().map(|r| r.steps).collect::<Vec<_>>(),
            "decisions" => rows.iter().map(|r| r.decisions).collect::<Vec<_>>(),
        )?;
        cell.write_table("evaluation", &mut evaluation)?;
        let mut log = df!(
            "scenario" => decisions.iter().map(|d| d.scenario).collect::<Vec<_>>(),
            "env" => decisions.iter().map(|d| d.env.as_str()).collect::<Vec<_>>(),
            "index" => decisions.iter().map(|d| d.index).collect::<Vec<_>>(),
            "start_step" => decisions.iter().map(|d| d.start_step).collect::<Vec<_>>(),
            "mode" => decisions.iter().map(|d| d.mode).collect::<Vec<_>>(),
            "tau" => decisions.iter().map(|d| d.tau).collect::<Vec<_>>(),
        )?;
        cell.write_table("decisions", &mut log)?;
        recording::write(cell, &recorder.trajectories)
    }
}
