//! `strombom-eval`: the Strömbom et al. (2014) dog (SPEC §5) on a shared, seeded set of
//! shepherding scenarios — the baseline every learned policy is compared with, paired
//! scenario by scenario. One row per scenario in `scenarios.parquet`:
//! `scenario` (index), `scenario_seed`, `success` (Eq. 1 within the step budget), `steps`.

use crate::stage::{CellRun, CellWork, PlanContext, StageKind};
use crate::world_config::{HerdingEnvConfig, SheepConfig};
use polars::prelude::*;
use serde::{Deserialize, Serialize};
use shepherd_sim::evaluate::evaluate_on_seeds;
use shepherd_sim::strombom::{StrombomDog, StrombomParams};
use shepherd_sim::ParamError;

/// The stage kind.
pub struct StrombomEval;

/// `[stage.params]` of a `strombom-eval` stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StrombomEvalParams {
    /// The shared evaluation scenarios: a name declared under `[eval_sets]`.
    pub eval_set: String,
    /// The environment (Table 3 row, overridable); default the main env.
    #[serde(default)]
    pub env: HerdingEnvConfig,
    /// Sheep and dog parameters (Table 1 preset, overridable); default `paper`.
    #[serde(default)]
    pub sheep: SheepConfig,
    /// The rule's distances (SPEC §5).
    #[serde(default)]
    pub strombom: StrombomParams,
}

impl StageKind for StrombomEval {
    const NAME: &'static str = "strombom-eval";
    type Params = StrombomEvalParams;

    fn plan(p: &StrombomEvalParams, ctx: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        p.env.params.validate()?;
        p.sheep.params.validate()?;
        p.strombom.validate()?;
        let set = ctx.eval_set("eval_set", &p.eval_set)?;
        Ok(CellWork {
            episodes: u64::from(set.scenarios),
            eval_sets: vec![set.name.clone()],
        })
    }

    fn run(p: &StrombomEvalParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let seeds = cell.eval_set(&p.eval_set)?.scenario_seeds();
        let mut dog = StrombomDog::new(p.strombom)?;
        let (mut success, mut steps) = (Vec::new(), Vec::new());
        for &seed in &seeds {
            let outcome = evaluate_on_seeds(&p.env.params, &p.sheep.params, &mut dog, &[seed])?;
            success.push(outcome[0].success);
            steps.push(outcome[0].steps);
            cell.advance(1);
        }
        let scenario: Vec<u32> = (0..seeds.len() as u32).collect();
        let mut table = df!(
            "scenario" => scenario,
            "scenario_seed" => seeds,
            "success" => success,
            "steps" => steps,
        )?;
        cell.write_table("scenarios", &mut table)
    }
}
