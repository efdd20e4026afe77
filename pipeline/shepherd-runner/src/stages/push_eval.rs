//! `push-eval` and `push-strombom`: pushing controllers on a shared set of unrestricted
//! scenarios (docs/model.md §2, §6.1.2), greedy. `push-eval` reads each trained `policy.bin` of its
//! `policy` input; `push-strombom` scores the Strömbom dog's pushing behaviour on the same
//! scenarios, the reference row. Both write `evaluation.parquet`: `scenario, scenario_seed,
//! success` (Eq. 4 within T_max), `length`.

use crate::stage::{CellRun, CellWork, PlanContext, StageKind};
use crate::stages::policies::read_push_policy;
use crate::stages::trained_world;
use crate::world_config::SheepConfig;
use polars::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use shepherd_learn::{evaluate_push, PushController, StrombomPush};
use shepherd_report::contract;
use shepherd_sim::push::PushEnvParams;
use shepherd_sim::strombom::StrombomParams;
use shepherd_sim::ParamError;

/// The stage kind of learned policies.
pub struct PushEval;

/// The stage kind of the Strömbom reference.
pub struct PushStrombom;

/// `[stage.params]` of a `push-eval` stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PushEvalParams {
    /// The shared evaluation scenarios: a name declared under `[eval_sets]`.
    pub eval_set: String,
    /// Table 2 (the evaluation field; T_max bounds an episode).
    #[serde(default)]
    pub env: PushEnvParams,
    /// Table 1.
    #[serde(default)]
    pub sheep: SheepConfig,
}

/// `[stage.params]` of a `push-strombom` stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PushStrombomParams {
    /// The shared evaluation scenarios: a name declared under `[eval_sets]`.
    pub eval_set: String,
    #[serde(default)]
    pub env: PushEnvParams,
    #[serde(default)]
    pub sheep: SheepConfig,
    /// The rule's distances (docs/model.md, The Strömbom dog); pushing one sheep uses the drive offset for N = 1.
    #[serde(default)]
    pub strombom: StrombomParams,
}

fn plan_eval(
    eval_set: &str,
    env: &PushEnvParams,
    sheep: &SheepConfig,
    ctx: &PlanContext<'_>,
) -> Result<CellWork, ParamError> {
    env.validate()?;
    sheep.params.validate_flock(1)?;
    let set = ctx.eval_set("eval_set", eval_set)?;
    Ok(CellWork {
        episodes: u64::from(set.scenarios),
        eval_sets: vec![set.name.clone()],
    })
}

/// Scores `controller` on the eval set and writes the `evaluation` table.
fn run_eval(
    controller: &mut impl PushController,
    eval_set: &str,
    env: &PushEnvParams,
    sheep: &SheepConfig,
    cell: &CellRun<'_>,
) -> anyhow::Result<()> {
    let seeds = cell.eval_set(eval_set)?.scenario_seeds();
    let rows = evaluate_push(controller, env, &sheep.params, &seeds)?;
    cell.advance(seeds.len() as u64);
    let mut table = df!(
        "scenario" => rows.iter().map(|r| r.scenario).collect::<Vec<_>>(),
        "scenario_seed" => seeds,
        "success" => rows.iter().map(|r| r.success).collect::<Vec<_>>(),
        "length" => rows.iter().map(|r| r.length).collect::<Vec<_>>(),
    )?;
    cell.write_table(&contract::PUSH_EVALUATION, &mut table)
}

impl StageKind for PushEval {
    const NAME: &'static str = contract::PUSH_EVAL;
    const SECONDS_PER_EPISODE: f64 = 3e-6;
    const VERSION: u32 = 2;
    const POLICIES: bool = true;
    const TAKES_CONDITION: bool = true;
    const INPUTS: &'static [&'static str] = &["policy"];
    type Params = PushEvalParams;

    fn plan(p: &PushEvalParams, ctx: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        plan_eval(&p.eval_set, &p.env, &p.sheep, ctx)
    }

    fn run(p: &PushEvalParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let [trained] = cell.inputs("policy") else {
            anyhow::bail!(
                "cell {} needs exactly one `policy` input (each = true)",
                cell.id
            );
        };
        trained_world::check(
            cell.id,
            trained,
            &[("sheep", trained_world::value(&p.sheep)?)],
        )?;
        let mut policy = read_push_policy(&trained.file("policy.bin"))?;
        run_eval(&mut policy, &p.eval_set, &p.env, &p.sheep, cell)
    }
}

impl StageKind for PushStrombom {
    const NAME: &'static str = contract::PUSH_STROMBOM;
    const SECONDS_PER_EPISODE: f64 = 3e-6;
    const VERSION: u32 = 2;
    type Params = PushStrombomParams;

    fn plan(p: &PushStrombomParams, ctx: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        p.strombom.validate()?;
        plan_eval(&p.eval_set, &p.env, &p.sheep, ctx)
    }

    fn run(p: &PushStrombomParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let mut dog = StrombomPush::for_one_sheep(&p.strombom, &p.sheep.params);
        run_eval(&mut dog, &p.eval_set, &p.env, &p.sheep, cell)
    }
}
