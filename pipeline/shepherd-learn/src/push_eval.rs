//! Push evaluation (docs/model.md §2, §6.1.2): a controller on a fixed list of scenarios drawn
//! unrestricted (D = D_max), one per seed, so every policy and the Strömbom reference are
//! scored on the same set. Greedy: the learned policy acts with its mean.

use crate::controller::PushController;
use crate::push_train::view;
use serde::{Deserialize, Serialize};
use shepherd_sim::params::SheepParams;
use shepherd_sim::push::{draw_push_scenario, PushBounds, PushEnv, PushEnvParams, PushScenario};
use shepherd_sim::streams::{derive_indexed, derive_seed, stream};
use shepherd_sim::ParamError;

/// One evaluation scenario's outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PushEvalRow {
    /// Index of the scenario in the evaluation set.
    pub scenario: u32,
    /// Eq. 4 was reached within T_max.
    pub success: bool,
    /// Steps taken (T_max when unsuccessful).
    pub length: u32,
}

/// The evaluation scenario of a seed.
pub fn evaluation_scenario(params: &PushEnvParams, seed: u64) -> PushScenario {
    draw_push_scenario(
        params,
        PushBounds::unrestricted(params.side),
        &mut stream(seed),
    )
}

/// `count` scenario seeds derived from `parent` (the experiment's evaluation set).
pub fn evaluation_seeds(parent: u64, count: usize) -> Vec<u64> {
    let base = derive_seed(parent, "push-eval");
    (0..count as u64).map(|k| derive_indexed(base, k)).collect()
}

/// Runs `controller` once on the scenario of each seed, in order.
pub fn evaluate_push(
    controller: &mut impl PushController,
    params: &PushEnvParams,
    sheep: &SheepParams,
    seeds: &[u64],
) -> Result<Vec<PushEvalRow>, ParamError> {
    let Some(&first) = seeds.first() else {
        return Ok(Vec::new());
    };
    let mut env = PushEnv::new(*params, *sheep, &evaluation_scenario(params, first))?;
    Ok(seeds
        .iter()
        .enumerate()
        .map(|(k, &seed)| {
            env.reset(&evaluation_scenario(params, seed));
            let success = loop {
                let step = env.step(controller.act(&view(&env)));
                if step.done {
                    break step.reached;
                }
            };
            PushEvalRow {
                scenario: k as u32,
                success,
                length: env.steps,
            }
        })
        .collect())
}

/// Success rate and mean length over all scenarios (failures count T_max).
pub fn summarise(rows: &[PushEvalRow]) -> (f64, f64) {
    let n = rows.len().max(1) as f64;
    let successes = rows.iter().filter(|r| r.success).count() as f64;
    let length: f64 = rows.iter().map(|r| f64::from(r.length)).sum();
    (successes / n, length / n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::StrombomPush;
    use shepherd_sim::strombom::StrombomParams;

    #[test]
    fn the_strombom_reference_is_scored_on_the_shared_scenarios() {
        let (params, sheep) = (PushEnvParams::default(), SheepParams::default());
        let mut dog = StrombomPush::for_one_sheep(&StrombomParams::default(), &sheep);
        // Strömbom's drive offset for one sheep: r_a · √1.
        assert_eq!(dog.offset, 0.4);
        let seeds = evaluation_seeds(9, 40);
        let rows = evaluate_push(&mut dog, &params, &sheep, &seeds).unwrap();
        assert_eq!(rows.len(), 40);
        assert!(rows.iter().enumerate().all(|(k, r)| r.scenario == k as u32));
        assert!(rows
            .iter()
            .all(|r| r.length <= params.t_max && (r.success || r.length == params.t_max)));
        let (success, length) = summarise(&rows);
        assert!(success > 0.6, "the reference solved only {success}");
        assert!(length > 10.0 && length <= f64::from(params.t_max));
        // The same seeds give the same scenarios, hence the same rows.
        assert_eq!(
            evaluate_push(&mut dog, &params, &sheep, &seeds).unwrap(),
            rows
        );
    }

    #[test]
    fn evaluation_scenarios_are_unrestricted_draws() {
        let params = PushEnvParams::default();
        let seeds = evaluation_seeds(0, 300);
        let far = seeds
            .iter()
            .map(|&s| evaluation_scenario(&params, s))
            .filter(|s| s.sheep.distance(s.dog) > 46.0)
            .count();
        // Beyond any early curriculum bound D⁰_aβ = R_πβ + d₀.
        assert!(far > 10, "{far}");
    }
}
