//! `strombom-eval`: the Strömbom et al. (2014) dog (docs/model.md §5) on a shared, seeded set of
//! shepherding scenarios — the baseline every learned policy is compared with, paired
//! scenario by scenario. One row per scenario in `evaluation.parquet`:
//! `scenario` (index), `scenario_seed`, `success` (Eq. 1 within the step budget), `steps`,
//! `ended_by` (`success` or `steps`: the budget ran out), `initial_clusters` (clusters of
//! the start, docs/model.md §3);
//! and the trajectories of the first `record` scenarios as they are evaluated
//! ([`super::recording`]).

use crate::stage::{CellRun, CellWork, PlanContext, StageKind};
use crate::stages::recording;
use crate::world_config::{HerdingEnvConfig, SheepConfig};
use polars::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use shepherd_record::record_strombom_episode;
use shepherd_report::contract;
use shepherd_sim::clusters::{Flock, FlockKernel};
use shepherd_sim::evaluate::{evaluate_on_seeds, scenario_for_seed};
use shepherd_sim::herding::HerdingEnv;
use shepherd_sim::strombom::{StrombomDog, StrombomParams};
use shepherd_sim::ParamError;

/// The stage kind.
pub struct StrombomEval;

/// `[stage.params]` of a `strombom-eval` stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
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
    /// The rule's distances (docs/model.md, The Strömbom dog).
    #[serde(default)]
    pub strombom: StrombomParams,
    /// K: record the first K scenarios (0: none).
    #[serde(default = "recording::default_record")]
    pub record: u32,
    /// Record every this many steps (and the last step).
    #[serde(default = "recording::default_record_every")]
    pub record_every: u32,
}

impl StageKind for StrombomEval {
    const NAME: &'static str = contract::STROMBOM_EVAL;
    const SECONDS_PER_EPISODE: f64 = 1e-3;
    const VERSION: u32 = 2;
    type Params = StrombomEvalParams;

    fn plan(p: &StrombomEvalParams, ctx: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        p.sheep.params.validate()?;
        p.env.validate_with("env", &p.sheep)?;
        p.strombom.validate()?;
        recording::validate(p.record_every)?;
        let set = ctx.eval_set("eval_set", &p.eval_set)?;
        Ok(CellWork {
            episodes: u64::from(set.scenarios),
            eval_sets: vec![set.name.clone()],
        })
    }

    fn run(p: &StrombomEvalParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let seeds = cell.eval_set(&p.eval_set)?.scenario_seeds();
        let mut dog = StrombomDog::new(p.strombom)?;
        let env_name = format!("{:?}", p.env.preset).to_lowercase();
        let (mut success, mut steps, mut clusters) = (Vec::new(), Vec::new(), Vec::new());
        let (mut kernel, mut flock) = (FlockKernel::new(), Flock::default());
        let mut trajectories = Vec::new();
        for (k, &seed) in seeds.iter().enumerate() {
            let start = scenario_for_seed(&p.env.params, seed);
            kernel.analyse(&start.sheep, p.sheep.params.r_cohesion, &mut flock);
            clusters.push(flock.cluster_sizes.len() as u32);
            // A recorded scenario runs the same episode, watched (tested in shepherd-record).
            let outcome = if k < p.record as usize {
                let scenario = scenario_for_seed(&p.env.params, seed);
                let mut env = HerdingEnv::new(p.env.params, p.sheep.params, &scenario)?;
                let meta = recording::meta(cell, (k as u32, seed), "strombom", p.record_every);
                let (outcome, trajectory) =
                    record_strombom_episode(&mut env, &mut dog, &scenario, &env_name, meta);
                trajectories.push(trajectory);
                outcome
            } else {
                evaluate_on_seeds(&p.env.params, &p.sheep.params, &mut dog, &[seed])?[0]
            };
            success.push(outcome.success);
            steps.push(outcome.steps);
            cell.advance(1);
        }
        let scenario: Vec<u32> = (0..seeds.len() as u32).collect();
        let ended_by: Vec<&str> = success
            .iter()
            .map(|&s| if s { "success" } else { "steps" })
            .collect();
        let mut table = df!(
            "scenario" => scenario,
            "scenario_seed" => seeds,
            "success" => &success,
            "steps" => steps,
            "ended_by" => ended_by,
            "initial_clusters" => clusters,
        )?;
        cell.write_table(&contract::STROMBOM_EVALUATION, &mut table)?;
        recording::write(cell, &trajectories)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::SpecSource;
    use std::path::Path;

    /// `experiments/split-starts.toml`'s worlds, on every scenario of its eval set: the
    /// groups worlds by construction, the paper's square (k = 1) as measured on this set.
    #[test]
    fn every_scenario_of_the_split_starts_set_starts_as_exactly_k_clusters() {
        let file =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments/split-starts.toml");
        let source = SpecSource::read(&file).unwrap();
        let plan = crate::plan::plan(&source, &crate::load::load(&source).unwrap()).unwrap();
        let set = plan.eval_sets.iter().find(|s| s.name == "herding").unwrap();
        let (mut kernel, mut flock) = (FlockKernel::new(), Flock::default());
        let mut worlds = Vec::new();
        for cell in &plan.stage("strombom").unwrap().cells {
            let p: StrombomEvalParams = toml::Value::Table(cell.params()).try_into().unwrap();
            let k = p.env.params.start.groups();
            for seed in set.scenario_seeds() {
                let scenario = scenario_for_seed(&p.env.params, seed);
                kernel.analyse(&scenario.sheep, p.sheep.params.r_cohesion, &mut flock);
                assert_eq!(
                    flock.cluster_sizes.len(),
                    k as usize,
                    "{} seed {seed}",
                    cell.id
                );
            }
            worlds.push(k);
        }
        assert_eq!(worlds, [1, 2, 3, 4]);
    }
}
