//! Mode-selection evaluation (SPEC §3): a frozen policy, greedy, on the shared seeded
//! scenarios of an env (the same ones the Strömbom dog is scored on); one row per scenario
//! and one per decision, for the action-mode histogram of Fig 4.

use crate::episode::{run_mode_episode, Chooser, Pusher};
use crate::options::OptionRunner;
use crate::policy::ModePolicy;
use serde::Serialize;
use shepherd_learn::PushController;
use shepherd_sim::evaluate::scenario_for_seed;
use shepherd_sim::herding::{HerdingEnv, HerdingEnvParams};
use shepherd_sim::params::SheepParams;
use shepherd_sim::ParamError;

/// One evaluation scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeEvalRow {
    pub scenario: u32,
    pub env: String,
    pub success: bool,
    /// Low-level steps: the task time when successful.
    pub steps: u32,
    pub decisions: u32,
}

/// One decision of an evaluation episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeDecisionRow {
    pub scenario: u32,
    pub env: String,
    /// Decision index within the episode.
    pub index: u32,
    /// Episode step at which the option started.
    pub start_step: u32,
    /// `"collect"` or `"drive"`.
    pub mode: &'static str,
    pub tau: u32,
}

/// Runs `policy` greedily on the scenario of each seed.
pub fn evaluate_mode<P: PushController>(
    policy: &ModePolicy,
    pusher: &mut Pusher<'_, P>,
    env_params: &HerdingEnvParams,
    env_name: &str,
    sheep: &SheepParams,
    seeds: &[u64],
) -> Result<(Vec<ModeEvalRow>, Vec<ModeDecisionRow>), ParamError> {
    pusher.options.validate()?;
    let (mut rows, mut decisions) = (Vec::new(), Vec::new());
    let Some(&first) = seeds.first() else {
        return Ok((rows, decisions));
    };
    let mut env = HerdingEnv::new(*env_params, *sheep, &scenario_for_seed(env_params, first))?;
    let mut runner = OptionRunner::default();
    for (k, &seed) in seeds.iter().enumerate() {
        let scenario = scenario_for_seed(env_params, seed);
        let ep = run_mode_episode(
            &mut env,
            &scenario,
            pusher,
            Chooser::Greedy(policy),
            &mut runner,
            |_, _, _, _, _, _| {},
        );
        rows.push(ModeEvalRow {
            scenario: k as u32,
            env: env_name.to_owned(),
            success: ep.success,
            steps: ep.steps,
            decisions: ep.options.len() as u32,
        });
        decisions.extend(ep.options.iter().enumerate().map(|(i, o)| ModeDecisionRow {
            scenario: k as u32,
            env: env_name.to_owned(),
            index: i as u32,
            start_step: o.start_step,
            mode: o.mode.name(),
            tau: o.tau,
        }));
    }
    Ok((rows, decisions))
}
