//! `mode-train`: one mode-selection training run (docs/model.md §3) on top of a trained push
//! policy: run k uses the (k mod 3)-th of its `push_policy` inputs (the three best
//! curriculum push policies by evaluation success). Curriculum cells train 500 episodes in
//! the simplified env, then 10,000 in the main env; non-curriculum cells only the main
//! env. Outputs `policy.bin`, `after-simplified.bin` (curriculum cells), `push_policy.bin`
//! (the push policy it used, so evaluation runs the same one) and `episodes.parquet`:
//! `episode, env, reward, success, decisions, steps, collect, drive`. With `eval_every = K`
//! (see [`crate::stages::learning_curve`]) also `learning_curve.parquet`, one row per
//! checkpoint: `episode` (simplified episodes included), `env` (of the last episode
//! trained), `success, mean_steps` of the frozen policy, its modes sampled, on the main-env
//! scenarios of `curve_eval_set`.

use crate::spec::Condition;
use crate::stage::{CellRun, CellWork, PlanContext, StageKind};
use crate::stages::learning_curve;
use crate::stages::param_errors::config_error;
use crate::stages::policies::{push_training_cell, read_push_policy};
use crate::world_config::{HerdingEnvConfig, SheepConfig};
use polars::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use shepherd_mode::learner::ModeLearnerConfig;
use shepherd_mode::options::OptionConfig;
use shepherd_mode::{train_mode_checkpointed, ModeCondition, ModeTrainConfig};
use shepherd_report::contract;
use shepherd_sim::herding::HerdingPreset;
use shepherd_sim::ParamError;
use std::io::Write;

/// The stage kind.
pub struct ModeTrain;

/// `[stage.params]` of a `mode-train` stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ModeTrainParams {
    /// Episodes in the simplified env (curriculum cells; docs/model.md, Sub-task 2: 500).
    pub simplified_episodes: usize,
    /// Episodes in the main env (docs/model.md, Sub-task 2: 10,000).
    pub main_episodes: usize,
    /// Table 3, simplified row (preset, fields overridable).
    pub simplified: HerdingEnvConfig,
    /// Table 3, main row.
    pub main: HerdingEnvConfig,
    /// Table 1.
    pub sheep: SheepConfig,
    /// Retargeting rule and push-state normalisation.
    pub options: OptionConfig,
    /// γ, step sizes, traces, features of Eq. 5.
    pub learner: ModeLearnerConfig,
    /// Learning-curve checkpoints every K episodes, simplified ones counted (0 = off, the
    /// default).
    #[serde(skip_serializing_if = "learning_curve::is_off")]
    #[schemars(extend("default" = 0))]
    pub eval_every: usize,
    /// The eval set the checkpoints score the policy on, in the main env (with
    /// `eval_every` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub curve_eval_set: Option<String>,
}

impl Default for ModeTrainParams {
    fn default() -> Self {
        let c = ModeTrainConfig::default();
        ModeTrainParams {
            simplified_episodes: c.simplified_episodes,
            main_episodes: c.main_episodes,
            simplified: HerdingEnvConfig::from_preset(HerdingPreset::Simplified),
            main: HerdingEnvConfig::default(),
            sheep: SheepConfig::default(),
            options: c.options,
            learner: c.learner,
            eval_every: 0,
            curve_eval_set: None,
        }
    }
}

impl ModeTrainParams {
    /// The learner's configuration for a cell of `condition`.
    pub fn config(&self, condition: Option<Condition>) -> ModeTrainConfig {
        ModeTrainConfig {
            condition: match condition {
                Some(Condition::NonCurriculum) => ModeCondition::NonCurriculum,
                _ => ModeCondition::Curriculum,
            },
            simplified_episodes: self.simplified_episodes,
            main_episodes: self.main_episodes,
            simplified: self.simplified.params,
            main: self.main.params,
            sheep: self.sheep.params,
            options: self.options,
            learner: self.learner.clone(),
        }
    }
}

impl StageKind for ModeTrain {
    const NAME: &'static str = contract::MODE_TRAIN;
    const SECONDS_PER_EPISODE: f64 = 3e-3;
    const POLICIES: bool = true;
    const TAKES_CONDITION: bool = true;
    const INPUTS: &'static [&'static str] = &["push_policy"];
    type Params = ModeTrainParams;

    fn plan(p: &ModeTrainParams, ctx: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        p.sheep.params.validate()?;
        p.simplified.validate_with("simplified", &p.sheep)?;
        p.main.validate_with("main", &p.sheep)?;
        p.learner.validate().map_err(config_error)?;
        let simplified = match ctx.condition {
            Some(Condition::NonCurriculum) => 0,
            _ => p.simplified_episodes,
        };
        let budget = simplified + p.main_episodes;
        let eval_sets =
            learning_curve::plan(p.eval_every, p.curve_eval_set.as_deref(), budget, ctx)?;
        Ok(CellWork {
            episodes: budget as u64,
            eval_sets,
        })
    }

    fn run(p: &ModeTrainParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let candidates = cell.inputs("push_policy");
        anyhow::ensure!(
            !candidates.is_empty(),
            "cell {} has no push_policy input",
            cell.id
        );
        // Run k uses the (k mod 3)-th best push policy (docs/model.md §3); replicates count from 0.
        let k = cell.replicate.unwrap_or(0) as usize % candidates.len();
        let path = push_training_cell(&candidates[k])?.file("policy.bin");
        let mut push = read_push_policy(&path)?;
        let side = push.meta.layout.scale;
        let config = p.config(cell.condition);
        let checkpoints =
            learning_curve::checkpoints(p.eval_every, p.curve_eval_set.as_deref(), cell)?;
        let out =
            train_mode_checkpointed(&config, &mut push, side, cell.seed, &checkpoints, |_| {
                cell.advance(1)
            })?;
        let push_bytes = std::fs::read(&path)?;
        cell.write_with("push_policy.bin", |f| Ok(f.write_all(&push_bytes)?))?;
        let bytes = out.policy.to_bytes();
        cell.write_with("policy.bin", |f| Ok(f.write_all(&bytes)?))?;
        if let Some(snapshot) = &out.after_simplified {
            let bytes = snapshot.to_bytes();
            cell.write_with("after-simplified.bin", |f| Ok(f.write_all(&bytes)?))?;
        }
        let rows = &out.episodes;
        let mut table = df!(
            "episode" => rows.iter().map(|r| r.episode).collect::<Vec<_>>(),
            "env" => rows.iter().map(|r| r.env).collect::<Vec<_>>(),
            "reward" => rows.iter().map(|r| r.reward).collect::<Vec<_>>(),
            "success" => rows.iter().map(|r| r.success).collect::<Vec<_>>(),
            "decisions" => rows.iter().map(|r| r.decisions).collect::<Vec<_>>(),
            "steps" => rows.iter().map(|r| r.steps).collect::<Vec<_>>(),
            "collect" => rows.iter().map(|r| r.collect).collect::<Vec<_>>(),
            "drive" => rows.iter().map(|r| r.drive).collect::<Vec<_>>(),
        )?;
        cell.write_table(&contract::MODE_EPISODES, &mut table)?;
        if checkpoints.every == 0 {
            return Ok(());
        }
        let curve = &out.curve;
        let mut table = df!(
            "episode" => curve.iter().map(|r| r.episode).collect::<Vec<_>>(),
            "env" => curve.iter().map(|r| r.env).collect::<Vec<_>>(),
            "success" => curve.iter().map(|r| r.success).collect::<Vec<_>>(),
            "mean_steps" => curve.iter().map(|r| r.mean_steps).collect::<Vec<_>>(),
        )?;
        cell.write_table(&contract::MODE_LEARNING_CURVE, &mut table)
    }
}
