//! One mode-selection episode: at each decision the state of Eq. 5, a mode chosen by the
//! learner (sampled, then learned from) or by a frozen policy (greedy), the option run by
//! the pushing policy, and its reward (+30 on success, else −0.005·τ). The episode ends on
//! success (Eq. 1), after T_max decisions, or when the step budget runs out.

use crate::decision::DecisionGeometry;
use crate::features::ModeFeatures;
use crate::learner::ModeLearner;
use crate::options::{Mode, OptionConfig, OptionOutcome, OptionRunner};
use crate::policy::ModePolicy;
use rand::Rng;
use shepherd_learn::PushController;
use shepherd_sim::herding::{HerdingEnv, HerdingScenario};
use shepherd_sim::mode_state::{mode_state, option_reward};
use shepherd_sim::streams::Stream;
use shepherd_sim::Vec2;

/// Who chooses the modes.
pub enum Chooser<'a> {
    /// Sample from the learner's softmax and update it after every option.
    Learn(&'a mut ModeLearner, &'a mut Stream),
    /// The frozen policy's most preferred mode (`actions = "greedy"`).
    Greedy(&'a ModePolicy),
    /// A mode drawn from the frozen policy's softmax (`actions = "sample"`).
    Sample(&'a ModePolicy, &'a mut Stream),
    /// Always the same mode: the `drive-only` and `collect-only` reference selectors.
    Only(Mode),
    /// Collect or drive with probability 1/2 each: the reference a learner must beat.
    Uniform(&'a mut Stream),
}

impl Chooser<'_> {
    /// The features of Eq. 5 the chooser reads, if it reads any.
    fn features(&self) -> Option<&ModeFeatures> {
        match self {
            Chooser::Learn(l, _) => Some(l.features()),
            Chooser::Greedy(p) | Chooser::Sample(p, _) => Some(p.features()),
            Chooser::Only(_) | Chooser::Uniform(_) => None,
        }
    }

    fn choose(&mut self, active: &[usize]) -> Mode {
        match self {
            Chooser::Learn(learner, rng) => learner.sample(active, *rng),
            Chooser::Greedy(policy) => policy.greedy(active),
            Chooser::Sample(policy, rng) => policy.sample(active, *rng),
            Chooser::Only(mode) => *mode,
            Chooser::Uniform(rng) => Mode::from_index(usize::from(rng.random::<bool>())),
        }
    }
}

/// Which limit ended an episode (docs/model.md §3, budgets).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndedBy {
    /// Eq. 1 held: every sheep in the goal.
    Success,
    /// T_max decisions were taken.
    Decisions,
    /// The T_max·τ_max step budget ran out.
    Steps,
}

impl EndedBy {
    pub fn name(self) -> &'static str {
        match self {
            EndedBy::Success => "success",
            EndedBy::Decisions => "decisions",
            EndedBy::Steps => "steps",
        }
    }
}

/// What one episode did.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeEpisode {
    pub success: bool,
    /// Sum of the option rewards.
    pub reward: f64,
    /// Low-level steps (the task time when successful).
    pub steps: u32,
    /// Every decision, in order.
    pub options: Vec<OptionOutcome>,
    /// The flock at each decision, in the same order.
    pub geometry: Vec<DecisionGeometry>,
    /// Which limit ended it.
    pub ended_by: EndedBy,
    /// Clusters (docs/model.md §3) of the scenario's start.
    pub initial_clusters: u32,
}

impl ModeEpisode {
    pub fn count(&self, mode: Mode) -> u32 {
        self.options.iter().filter(|o| o.mode == mode).count() as u32
    }
}

/// The pushing side of an episode: the policy, its training L, and the option settings.
pub struct Pusher<'a, P: PushController> {
    pub policy: &'a mut P,
    /// The L the push policy was trained with (for `push_normalisation = "env-l"`).
    pub trained_side: f64,
    pub options: OptionConfig,
}

/// Runs one episode from `scenario`. `observe(env, action, mode, P_a, P_b, τ so far)` sees
/// every low-level step (for trajectory logs).
pub fn run_mode_episode<P: PushController>(
    env: &mut HerdingEnv,
    scenario: &HerdingScenario,
    pusher: &mut Pusher<'_, P>,
    mut chooser: Chooser<'_>,
    runner: &mut OptionRunner,
    mut observe: impl FnMut(&HerdingEnv, Vec2, Mode, Vec2, Vec2, u32),
) -> ModeEpisode {
    env.reset(scenario);
    if let Chooser::Learn(learner, _) = &mut chooser {
        learner.begin_episode();
    }
    let (t_max, tau_max, limit) = (
        env.params.t_max_decisions,
        env.params.tau_max,
        env.params.step_limit(),
    );
    let (mut s, mut s_next) = (Vec::new(), Vec::new());
    // The flock analysis before every option (the option runner needs it fresh), and the
    // state of Eq. 5 for a chooser that reads it.
    let observe_state = |env: &HerdingEnv,
                         runner: &mut OptionRunner,
                         chooser: &Chooser<'_>,
                         out: &mut Vec<usize>| {
        let flock = runner.analyse(env);
        if let Some(features) = chooser.features() {
            let state = mode_state(
                &env.world.sheep,
                env.world.dog,
                &env.goal,
                flock,
                env.params.side,
            );
            features.observe(&state, out);
        }
    };
    observe_state(env, runner, &chooser, &mut s);
    let mut episode = ModeEpisode {
        success: env.success(),
        reward: 0.0,
        steps: 0,
        options: Vec::new(),
        geometry: Vec::new(),
        ended_by: EndedBy::Decisions,
        initial_clusters: runner.flock().cluster_sizes.len() as u32,
    };
    for decision in 0..t_max {
        if episode.success || env.steps >= limit {
            break;
        }
        let chosen = chooser.choose(&s);
        let (mode, refused) = pusher.options.held.apply(chosen, runner.flock(), env);
        episode.geometry.push(DecisionGeometry::of(
            runner.flock(),
            &env.world.sheep,
            env.goal.centre,
        ));
        let mut out = runner.run_option(
            env,
            pusher.policy,
            mode,
            &pusher.options,
            pusher.trained_side,
            tau_max,
            |e, a, pa, pb, tau| observe(e, a, mode, pa, pb, tau),
        );
        out.refused = refused;
        let reward = option_reward(out.success, out.tau);
        episode.reward += reward;
        episode.options.push(out);
        episode.success = out.success;
        let last = out.success || decision + 1 == t_max || env.steps >= limit;
        if !out.success {
            observe_state(env, runner, &chooser, &mut s_next);
        }
        if let Chooser::Learn(learner, _) = &mut chooser {
            // Success is terminal; the decision and step limits are time limits, not states
            // of the task, so the state there still bootstraps.
            learner.learn(
                &s,
                mode,
                reward,
                out.tau,
                (!out.success).then_some(&s_next[..]),
            );
        }
        if last {
            break;
        }
        std::mem::swap(&mut s, &mut s_next);
    }
    episode.steps = env.steps;
    episode.ended_by = if episode.success {
        EndedBy::Success
    } else if env.steps >= limit {
        EndedBy::Steps
    } else {
        EndedBy::Decisions
    };
    episode
}

#[cfg(test)]
mod tests {
    use super::*;
    use shepherd_learn::StrombomPush;
    use shepherd_sim::evaluate::scenario_for_seed;
    use shepherd_sim::herding::{HerdingEnvParams, HerdingPreset};
    use shepherd_sim::params::SheepParams;
    use shepherd_sim::streams::stream;

    /// Runs `choose(seed)`'s chooser on simplified-env scenarios of seeds 0..n with the
    /// Strömbom pushing behaviour; `check` sees each episode, its env and its step count.
    fn episodes(
        n: u64,
        mut choose: impl FnMut(u64, &mut Stream) -> Chooser<'_>,
        mut check: impl FnMut(&ModeEpisode, &HerdingEnv, u32),
    ) {
        let params = HerdingEnvParams::preset(HerdingPreset::Simplified);
        let mut push = StrombomPush {
            offset: 1.0,
            v_dog: 1.5,
        };
        let mut pusher = Pusher {
            policy: &mut push,
            trained_side: 60.0,
            options: OptionConfig::default(),
        };
        let mut runner = OptionRunner::default();
        for seed in 0..n {
            let scenario = scenario_for_seed(&params, seed);
            let mut env = HerdingEnv::new(params, SheepParams::default(), &scenario).unwrap();
            let mut rng = stream(seed);
            let mut observed = 0u32;
            let ep = run_mode_episode(
                &mut env,
                &scenario,
                &mut pusher,
                choose(seed, &mut rng),
                &mut runner,
                |_, _, _, _, _, _| observed += 1,
            );
            check(&ep, &env, observed);
        }
    }

    #[test]
    fn decision_log_sums_to_the_step_count() {
        let params = HerdingEnvParams::preset(HerdingPreset::Simplified);
        episodes(
            6,
            |_, rng| Chooser::Uniform(rng),
            |ep, env, observed| {
                let taus: u32 = ep.options.iter().map(|o| o.tau).sum();
                assert_eq!(taus, ep.steps);
                assert_eq!(observed, ep.steps);
                assert!(ep.options.len() as u32 <= params.t_max_decisions);
                assert!(ep
                    .options
                    .iter()
                    .all(|o| (1..=params.tau_max).contains(&o.tau)));
                // Options follow each other without gaps.
                let mut next = 0;
                for o in &ep.options {
                    assert_eq!(o.start_step, next);
                    next += o.tau;
                }
                assert_eq!(ep.success, env.success());
                let ended = if ep.success {
                    EndedBy::Success
                } else if ep.steps >= params.step_limit() {
                    EndedBy::Steps
                } else {
                    EndedBy::Decisions
                };
                assert_eq!(ep.ended_by, ended);
                assert!(ep.initial_clusters >= 1);
            },
        );
    }

    #[test]
    fn collect_only_collects_and_a_held_goal_is_a_one_step_option() {
        episodes(
            3,
            |_, _| Chooser::Only(Mode::Collect),
            |ep, _, _| {
                assert!(ep.options.iter().all(|o| o.mode == Mode::Collect));
                // Under reading B (R_Λ = 55) the straggler is soon within R_G of the flock's
                // centre and collect keeps holding: such an option is over after one step.
                assert!(ep.options.iter().any(|o| o.held_at_start));
                for o in ep.options.iter().filter(|o| o.held_at_start) {
                    assert_eq!(o.tau, 1);
                }
            },
        );
    }
}
