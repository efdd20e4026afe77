//! Running a dog policy on the shepherding task: one episode, or a list of seeded
//! scenarios (the shared evaluation set every policy and the baseline are scored on).

use crate::error::ParamError;
use crate::geometry::Vec2;
use crate::herding::{draw_herding_scenario, HerdingEnv, HerdingEnvParams, HerdingScenario};
use crate::params::SheepParams;
use crate::streams::stream;

/// Anything that moves the dog one step at a time from the full state.
pub trait DogPolicy {
    /// Called before the first step of an episode.
    fn reset(&mut self, env: &HerdingEnv);
    /// The action `a ∈ [−1, 1]²` for the current state.
    fn act(&mut self, env: &HerdingEnv) -> Vec2;
}

/// How one episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeOutcome {
    /// Eq. 1 held before the step budget ran out.
    pub success: bool,
    /// Low-level steps taken (the task time when successful).
    pub steps: u32,
}

/// Runs one episode from `scenario` until success or `env.params.step_limit()` steps,
/// calling `observe(env, action)` after every step (for trajectory logs).
pub fn run_episode_observed(
    env: &mut HerdingEnv,
    policy: &mut impl DogPolicy,
    scenario: &HerdingScenario,
    mut observe: impl FnMut(&HerdingEnv, Vec2),
) -> EpisodeOutcome {
    env.reset(scenario);
    policy.reset(env);
    let limit = env.params.step_limit();
    while env.steps < limit {
        let action = policy.act(env);
        let success = env.step(action);
        observe(env, action);
        if success {
            return EpisodeOutcome {
                success: true,
                steps: env.steps,
            };
        }
    }
    EpisodeOutcome {
        success: false,
        steps: env.steps,
    }
}

/// [`run_episode_observed`] without an observer.
pub fn run_episode(
    env: &mut HerdingEnv,
    policy: &mut impl DogPolicy,
    scenario: &HerdingScenario,
) -> EpisodeOutcome {
    run_episode_observed(env, policy, scenario, |_, _| {})
}

/// The scenario of a seed: the same seed gives the same scenario to every policy.
pub fn scenario_for_seed(params: &HerdingEnvParams, seed: u64) -> HerdingScenario {
    draw_herding_scenario(params, &mut stream(seed))
}

/// Runs `policy` once on the scenario of each seed, in order.
pub fn evaluate_on_seeds(
    params: &HerdingEnvParams,
    sheep: &SheepParams,
    policy: &mut impl DogPolicy,
    seeds: &[u64],
) -> Result<Vec<EpisodeOutcome>, ParamError> {
    let Some(&first) = seeds.first() else {
        return Ok(Vec::new());
    };
    let mut env = HerdingEnv::new(*params, *sheep, &scenario_for_seed(params, first))?;
    Ok(seeds
        .iter()
        .map(|&seed| run_episode(&mut env, policy, &scenario_for_seed(params, seed)))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::herding::HerdingPreset;
    use crate::streams::{derive_indexed, derive_seed};
    use crate::strombom::StrombomDog;

    #[test]
    fn strombom_completes_100_main_env_scenarios() {
        let env = HerdingEnvParams::preset(HerdingPreset::Main);
        let root = derive_seed(0, "test-eval");
        let seeds: Vec<u64> = (0..100).map(|k| derive_indexed(root, k)).collect();
        let outcomes = evaluate_on_seeds(
            &env,
            &SheepParams::default(),
            &mut StrombomDog::default(),
            &seeds,
        )
        .unwrap();
        assert_eq!(outcomes.len(), 100);
        for o in &outcomes {
            assert!(o.steps >= 1 && o.steps <= env.step_limit());
            assert!(o.success || o.steps == env.step_limit());
        }
        // The same seeds give the same outcomes (shared, paired evaluation sets).
        let again = evaluate_on_seeds(
            &env,
            &SheepParams::default(),
            &mut StrombomDog::default(),
            &seeds[..5],
        )
        .unwrap();
        assert_eq!(&outcomes[..5], &again[..]);
    }

    #[test]
    fn observer_sees_every_step() {
        let env_p = HerdingEnvParams::preset(HerdingPreset::Simplified);
        let scenario = scenario_for_seed(&env_p, 3);
        let mut env = HerdingEnv::new(env_p, SheepParams::default(), &scenario).unwrap();
        let mut seen = 0;
        let out = run_episode_observed(&mut env, &mut StrombomDog::default(), &scenario, |e, _| {
            seen += 1;
            assert_eq!(e.steps, seen);
        });
        assert_eq!(out.steps, seen);
    }
}
