//! Recording an episode of the Strömbom dog (docs/model.md §5): its behaviour at each step is shown as
//! an option — collect pushes the furthest sheep towards the GCM, drive pushes the GCM towards
//! the goal — with τ counting the consecutive steps spent in that behaviour.
//!
//! The recorded episode is the same episode the unrecorded evaluation runs: the dog is wrapped,
//! not changed, and the wrapper only reads the state the dog decides from.

use crate::capture::TrajectoryRecorder;
use crate::trajectory::{ActiveOption, OptionMode, Trajectory, TrajectoryMeta};
use shepherd_sim::evaluate::{run_episode_observed, DogPolicy, EpisodeOutcome};
use shepherd_sim::herding::{HerdingEnv, HerdingScenario};
use shepherd_sim::mode_state::option_reward;
use shepherd_sim::strombom::StrombomDog;
use shepherd_sim::Vec2;
use std::cell::Cell;

/// The Strömbom dog, reporting through `option` the push each of its steps makes, decided
/// from the state before the step (the one the dog acts on).
struct ObservedStrombom<'a> {
    dog: &'a mut StrombomDog,
    option: &'a Cell<Option<ActiveOption>>,
}

impl DogPolicy for ObservedStrombom<'_> {
    fn reset(&mut self, env: &HerdingEnv) {
        self.option.set(None);
        self.dog.reset(env);
    }

    fn act(&mut self, env: &HerdingEnv) -> Vec2 {
        let (mode, p_a, p_b, _) = self.dog.decide(&env.world.sheep, env.goal.centre);
        let mode = OptionMode::from(mode);
        let tau = match self.option.get() {
            Some(previous) if previous.mode == mode => previous.tau + 1,
            _ => 1,
        };
        self.option.set(Some(ActiveOption {
            mode,
            p_a,
            p_b,
            tau,
        }));
        self.dog.act(env)
    }
}

/// Runs `dog` on `scenario` (as `run_episode` does) and records it (every
/// `meta.record_every`-th step and the last). The reward of a step is the mode task's (docs/model.md §3) with every Strömbom step counted as a decision of τ = 1:
/// −0.005, or +30 on the step that reaches Eq. 1.
pub fn record_strombom_episode(
    env: &mut HerdingEnv,
    dog: &mut StrombomDog,
    scenario: &HerdingScenario,
    env_name: &str,
    meta: TrajectoryMeta,
) -> (EpisodeOutcome, Trajectory) {
    // `run_episode_observed` resets again; a reset is a pure function of the scenario.
    env.reset(scenario);
    let mut recorder = TrajectoryRecorder::start(env_name, env, meta);
    let option = Cell::new(None);
    let mut policy = ObservedStrombom {
        dog,
        option: &option,
    };
    let outcome = run_episode_observed(env, &mut policy, scenario, |env, action| {
        let reward = option_reward(env.success(), 1);
        recorder.observe(env, action, option.get(), reward);
    });
    (outcome, recorder.finish(env))
}

#[cfg(test)]
mod tests {
    use super::*;
    use shepherd_sim::evaluate::{run_episode, scenario_for_seed};
    use shepherd_sim::herding::{HerdingEnvParams, HerdingPreset};
    use shepherd_sim::params::SheepParams;

    fn meta() -> TrajectoryMeta {
        TrajectoryMeta {
            cell_id: "test/cell".into(),
            config_hash: "abc".into(),
            scenario_index: 0,
            scenario_seed: 7,
            policy: "strombom".into(),
            record_every: 1,
        }
    }

    #[test]
    fn recording_does_not_change_the_episode() {
        let params = HerdingEnvParams::preset(HerdingPreset::Simplified);
        let scenario = scenario_for_seed(&params, 7);
        let mut env = HerdingEnv::new(params, SheepParams::default(), &scenario).unwrap();
        let plain = run_episode(&mut env, &mut StrombomDog::default(), &scenario);
        let plain_final = env.world.sheep.clone();

        let (outcome, trajectory) = record_strombom_episode(
            &mut env,
            &mut StrombomDog::default(),
            &scenario,
            "simplified",
            meta(),
        );
        assert_eq!(outcome, plain);
        assert_eq!(trajectory.frames.len() as u32, outcome.steps + 1);
        let steps: Vec<u32> = trajectory.frames.iter().map(|f| f.step).collect();
        assert_eq!(steps, (0..=outcome.steps).collect::<Vec<_>>());
        assert_eq!(trajectory.frames[0].sheep, scenario.sheep);
        assert_eq!(trajectory.frames.last().unwrap().sheep, plain_final);
        assert!(trajectory.frames[0].option.is_none());
        assert!(trajectory.frames[1..].iter().all(|f| f.option.is_some()));
        if outcome.success {
            let last = trajectory.frames.last().unwrap();
            assert_eq!(last.sheep_in_goal as usize, params.n_sheep);
            assert_eq!(last.reward, 30.0);
        }
    }

    #[test]
    fn every_kth_step_keeps_those_frames_the_last_and_the_return() {
        let params = HerdingEnvParams::preset(HerdingPreset::Simplified);
        let scenario = scenario_for_seed(&params, 7);
        let mut env = HerdingEnv::new(params, SheepParams::default(), &scenario).unwrap();
        let record = |env: &mut HerdingEnv, every| {
            let meta = TrajectoryMeta {
                record_every: every,
                ..meta()
            };
            record_strombom_episode(env, &mut StrombomDog::default(), &scenario, "s", meta)
        };
        let (outcome, full) = record(&mut env, 1);
        let (strided_outcome, strided) = record(&mut env, 10);
        assert_eq!(strided_outcome, outcome);
        let steps: Vec<u32> = strided.frames.iter().map(|f| f.step).collect();
        let mut expected: Vec<u32> = (0..=outcome.steps).step_by(10).collect();
        if outcome.steps % 10 != 0 {
            expected.push(outcome.steps);
        }
        assert_eq!(steps, expected);
        for f in &strided.frames {
            let same = &full.frames[f.step as usize];
            assert_eq!(
                (&f.sheep, &f.clusters, f.dog),
                (&same.sheep, &same.clusters, same.dog)
            );
            assert_eq!((f.action, f.option), (same.action, same.option));
        }
        assert!((strided.episode_return() - full.episode_return()).abs() < 1e-9);
    }

    #[test]
    fn tau_counts_consecutive_steps_in_one_mode() {
        let params = HerdingEnvParams::preset(HerdingPreset::Simplified);
        let scenario = scenario_for_seed(&params, 3);
        let mut env = HerdingEnv::new(params, SheepParams::default(), &scenario).unwrap();
        let (_, t) = record_strombom_episode(
            &mut env,
            &mut StrombomDog::default(),
            &scenario,
            "simplified",
            meta(),
        );
        for pair in t.frames[1..].windows(2) {
            let (a, b) = (pair[0].option.unwrap(), pair[1].option.unwrap());
            let expected = if a.mode == b.mode { a.tau + 1 } else { 1 };
            assert_eq!(b.tau, expected);
        }
    }
}
