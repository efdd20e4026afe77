//! `push-train`: one pushing training run (docs/model.md §2) — 10,000 episodes of the linear
//! actor-critic of `shepherd-learn`, with Algorithm 1's curriculum or without, by the
//! cell's condition. Outputs `policy.bin` (lossless, versioned) and `episodes.parquet`, one
//! row per episode: `episode, reward, normalized_reward` (Eq. 6), `success, length, d_ab,
//! d_a_dog` (initial distances), `bound_d_ab, bound_d_a_dog` (the curriculum bounds).
//! With `eval_every = K` (see [`crate::stages::learning_curve`]) also
//! `learning_curve.parquet`, one row per checkpoint: `episode, success, mean_steps` of the
//! frozen policy, greedy on the unrestricted scenarios of `curve_eval_set`, and
//! `bound_d_ab, bound_d_a_dog`, Algorithm 1's bounds in force.

use crate::spec::Condition;
use crate::stage::{CellRun, CellWork, PlanContext, StageKind};
use crate::stages::learning_curve;
use crate::stages::param_errors::config_error;
use crate::world_config::SheepConfig;
use polars::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use shepherd_learn::push_basis::PushBasisConfig;
use shepherd_learn::push_train::PushLearnerConfig;
use shepherd_learn::{train_push_checkpointed, PushCondition, PushTrainConfig};
use shepherd_report::contract;
use shepherd_sim::curriculum::CurriculumParams;
use shepherd_sim::push::PushEnvParams;
use shepherd_sim::ParamError;
use std::io::Write;

/// The stage kind.
pub struct PushTrain;

/// `[stage.params]` of a `push-train` stage: a `PushTrainConfig` whose condition comes from
/// the cell's grid axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PushTrainParams {
    /// Training episodes (docs/model.md, Sub-task 1: 10,000).
    pub episodes: usize,
    /// Table 2 and the reward.
    pub env: PushEnvParams,
    /// Table 1 (preset, fields overridable).
    pub sheep: SheepConfig,
    /// Algorithm 1's d₀, θ, ω, δ (curriculum cells).
    pub curriculum: CurriculumParams,
    /// What the actor and critic see (`kind = "frame"` or the paper's `"raw-eq3"`).
    pub basis: PushBasisConfig,
    /// Discount, step sizes, traces, exploration.
    pub learner: PushLearnerConfig,
    /// Learning-curve checkpoints every K episodes (0 = off, the default).
    #[serde(skip_serializing_if = "learning_curve::is_off")]
    #[schemars(extend("default" = 0))]
    pub eval_every: usize,
    /// The eval set the checkpoints score the policy on (with `eval_every` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub curve_eval_set: Option<String>,
}

impl Default for PushTrainParams {
    fn default() -> Self {
        let c = PushTrainConfig::default();
        PushTrainParams {
            episodes: c.episodes,
            env: c.env,
            sheep: SheepConfig::default(),
            curriculum: c.curriculum,
            basis: c.basis,
            learner: c.learner,
            eval_every: 0,
            curve_eval_set: None,
        }
    }
}

impl PushTrainParams {
    /// The learner's configuration for a cell of `condition`.
    pub fn config(&self, condition: Option<Condition>) -> PushTrainConfig {
        PushTrainConfig {
            episodes: self.episodes,
            condition: match condition {
                Some(Condition::NonCurriculum) => PushCondition::NonCurriculum,
                _ => PushCondition::Curriculum,
            },
            env: self.env,
            sheep: self.sheep.params,
            curriculum: self.curriculum,
            basis: self.basis.clone(),
            learner: self.learner,
        }
    }
}

impl StageKind for PushTrain {
    const NAME: &'static str = contract::PUSH_TRAIN;
    const SECONDS_PER_EPISODE: f64 = 3e-5;
    const POLICIES: bool = true;
    const TAKES_CONDITION: bool = true;
    type Params = PushTrainParams;

    fn plan(p: &PushTrainParams, ctx: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        p.config(ctx.condition).validate().map_err(config_error)?;
        let eval_sets =
            learning_curve::plan(p.eval_every, p.curve_eval_set.as_deref(), p.episodes, ctx)?;
        Ok(CellWork {
            episodes: p.episodes as u64,
            eval_sets,
        })
    }

    fn run(p: &PushTrainParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let checkpoints =
            learning_curve::checkpoints(p.eval_every, p.curve_eval_set.as_deref(), cell)?;
        let out = train_push_checkpointed(&p.config(cell.condition), cell.seed, &checkpoints)?;
        cell.advance(p.episodes as u64);
        let bytes = out.policy.to_bytes();
        cell.write_with("policy.bin", |f| Ok(f.write_all(&bytes)?))?;
        let rows = &out.episodes;
        let mut table = df!(
            "episode" => rows.iter().map(|r| r.episode).collect::<Vec<_>>(),
            "reward" => rows.iter().map(|r| r.reward).collect::<Vec<_>>(),
            "normalized_reward" => rows.iter().map(|r| r.normalized_reward).collect::<Vec<_>>(),
            "success" => rows.iter().map(|r| r.success).collect::<Vec<_>>(),
            "length" => rows.iter().map(|r| r.length).collect::<Vec<_>>(),
            "d_ab" => rows.iter().map(|r| r.d_ab).collect::<Vec<_>>(),
            "d_a_dog" => rows.iter().map(|r| r.d_a_dog).collect::<Vec<_>>(),
            "bound_d_ab" => rows.iter().map(|r| r.bound_d_ab).collect::<Vec<_>>(),
            "bound_d_a_dog" => rows.iter().map(|r| r.bound_d_a_dog).collect::<Vec<_>>(),
        )?;
        cell.write_table(&contract::PUSH_EPISODES, &mut table)?;
        if checkpoints.every == 0 {
            return Ok(());
        }
        let curve = &out.curve;
        let mut table = df!(
            "episode" => curve.iter().map(|r| r.episode).collect::<Vec<_>>(),
            "success" => curve.iter().map(|r| r.success).collect::<Vec<_>>(),
            "mean_steps" => curve.iter().map(|r| r.mean_steps).collect::<Vec<_>>(),
            "bound_d_ab" => curve.iter().map(|r| r.bound_d_ab).collect::<Vec<_>>(),
            "bound_d_a_dog" => curve.iter().map(|r| r.bound_d_a_dog).collect::<Vec<_>>(),
        )?;
        cell.write_table(&contract::PUSH_LEARNING_CURVE, &mut table)
    }
}
