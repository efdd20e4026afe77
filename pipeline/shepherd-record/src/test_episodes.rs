//! Real short episodes for the tests: the Strömbom dog on simplified-env scenarios.

use crate::{record_strombom_episode, Trajectory, TrajectoryMeta};
use shepherd_sim::evaluate::scenario_for_seed;
use shepherd_sim::herding::{HerdingEnv, HerdingEnvParams, HerdingPreset};
use shepherd_sim::params::{SheepParams, SheepPreset};
use shepherd_sim::strombom::StrombomDog;

/// The simplified env with a step budget of `max_steps` (decisions of one step each).
pub fn small_env(max_steps: u32) -> HerdingEnvParams {
    HerdingEnvParams {
        t_max_decisions: max_steps,
        tau_max: 1,
        ..HerdingEnvParams::preset(HerdingPreset::Simplified)
    }
}

/// One recorded Strömbom episode per seed, scenario indices 0, 1, …, with reading A's
/// sheep (R_Λ = 5), among which the dog seldom finishes early: the episodes run about their
/// whole length, so tests get long trajectories.
pub fn strombom_trajectories(params: HerdingEnvParams, seeds: &[u64]) -> Vec<Trajectory> {
    let mut env = HerdingEnv::new(
        params,
        SheepParams::preset(SheepPreset::Paper45_5),
        &scenario_for_seed(&params, seeds[0]),
    )
    .unwrap();
    seeds
        .iter()
        .enumerate()
        .map(|(i, &seed)| {
            let meta = TrajectoryMeta {
                cell_id: "baseline-eval/simplified".into(),
                config_hash: "0123abcd".into(),
                scenario_index: i as u32,
                scenario_seed: seed,
                policy: "strombom".into(),
                record_every: 1,
            };
            let scenario = scenario_for_seed(&params, seed);
            record_strombom_episode(
                &mut env,
                &mut StrombomDog::default(),
                &scenario,
                "simplified",
                meta,
            )
            .1
        })
        .collect()
}
