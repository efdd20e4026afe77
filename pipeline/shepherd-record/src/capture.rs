//! Capturing frames while an episode runs: [`Frame::capture`] for the shepherding env (called
//! from a `run_episode_observed` callback), [`Frame::capture_push`] for the push env, and a
//! [`TrajectoryRecorder`] that owns the cluster analysis for callers without a `Flock` at hand.
//!
//! Capture copies positions and labels and nothing else: the rest of the recording's cost is
//! paid when the writers encode it, after the episode.

use crate::trajectory::{ActiveOption, Frame, OptionMode, Trajectory, TrajectoryMeta, WorldInfo};
use shepherd_sim::clusters::{Flock, FlockKernel};
use shepherd_sim::herding::{Goal, HerdingEnv};
use shepherd_sim::push::{push_reached, PushEnv};
use shepherd_sim::Vec2;

impl Frame {
    /// The frame of `env` as it stands, after the step that took `action` (pass
    /// `Vec2::ZERO` and reward 0 for the initial state). `flock` must be the analysis of the
    /// current sheep positions (its labels become the sheep's cluster labels).
    pub fn capture(
        env: &HerdingEnv,
        action: Vec2,
        flock: &Flock,
        option: Option<ActiveOption>,
        reward: f64,
    ) -> Frame {
        debug_assert_eq!(flock.labels.len(), env.world.sheep.len());
        Frame {
            step: env.steps,
            sheep: env.world.sheep.clone(),
            clusters: flock.labels.clone(),
            dog: env.world.dog,
            action,
            option,
            reward,
            sheep_in_goal: env.sheep_in_goal() as u32,
        }
    }

    /// The frame of a push episode: one sheep (cluster 0), the push `P_a → P_b` as the option,
    /// and "in the goal" meaning Eq. 4 holds.
    pub fn capture_push(env: &PushEnv, action: Vec2, reward: f64) -> Frame {
        let sheep = env.sheep();
        Frame {
            step: env.steps,
            sheep: vec![sheep],
            clusters: vec![0],
            dog: env.world.dog,
            action,
            option: Some(ActiveOption {
                mode: OptionMode::Push,
                p_a: sheep,
                p_b: env.target,
                tau: env.steps,
            }),
            reward,
            sheep_in_goal: u32::from(push_reached(sheep, env.target, env.params.goal_radius)),
        }
    }
}

impl WorldInfo {
    /// The world of a shepherding env; `env_name` is the runner's name for it (`main`, …).
    pub fn herding(env_name: &str, env: &HerdingEnv) -> WorldInfo {
        WorldInfo {
            env: env_name.to_owned(),
            side: env.params.side,
            goal: env.goal,
            n_sheep: env.params.n_sheep,
            v_dog: env.world.params.v_dog,
        }
    }

    /// The world of a push env: the target P_b with the Eq. 4 radius stands for the goal.
    pub fn push(env: &PushEnv) -> WorldInfo {
        WorldInfo {
            env: "push".to_owned(),
            side: env.params.side,
            goal: Goal {
                centre: env.target,
                radius: env.params.goal_radius,
            },
            n_sheep: 1,
            v_dog: env.world.params.v_dog,
        }
    }
}

/// Builds one [`Trajectory`] frame by frame, running the cluster analysis (`distance < R_Λ`)
/// itself with reused buffers. Every step is offered to [`TrajectoryRecorder::observe`]; a
/// frame is captured (positions copied, clusters labelled) only at steps that are multiples
/// of `meta.record_every` and at the last step ([`TrajectoryRecorder::finish`]); in between
/// it only adds up the reward and remembers the action and option.
#[derive(Debug)]
pub struct TrajectoryRecorder {
    kernel: FlockKernel,
    flock: Flock,
    trajectory: Trajectory,
    every: u32,
    /// Since the last captured frame: the rewards' sum, the last action and option.
    reward: f64,
    action: Vec2,
    option: Option<ActiveOption>,
}

impl TrajectoryRecorder {
    /// A recorder whose first frame is `env`'s current state (call it right after the reset).
    /// `meta.record_every` of 0 counts as 1.
    pub fn start(env_name: &str, env: &HerdingEnv, mut meta: TrajectoryMeta) -> Self {
        meta.record_every = meta.record_every.max(1);
        let every = meta.record_every;
        let frames = env.params.step_limit() / every + 2;
        let mut recorder = TrajectoryRecorder {
            kernel: FlockKernel::new(),
            flock: Flock::default(),
            trajectory: Trajectory {
                world: WorldInfo::herding(env_name, env),
                meta,
                frames: Vec::with_capacity(frames as usize),
            },
            every,
            reward: 0.0,
            action: Vec2::ZERO,
            option: None,
        };
        recorder.capture(env);
        recorder
    }

    /// Sees `env` after a step that took `action` under `option` and earned `reward`;
    /// captures a frame if the step is one to record.
    pub fn observe(
        &mut self,
        env: &HerdingEnv,
        action: Vec2,
        option: Option<ActiveOption>,
        reward: f64,
    ) {
        self.reward += reward;
        self.action = action;
        self.option = option;
        if env.steps.is_multiple_of(self.every) {
            self.capture(env);
        }
    }

    fn capture(&mut self, env: &HerdingEnv) {
        self.kernel.analyse(
            &env.world.sheep,
            env.world.params.r_cohesion,
            &mut self.flock,
        );
        let frame = Frame::capture(env, self.action, &self.flock, self.option, self.reward);
        self.trajectory.frames.push(frame);
        self.reward = 0.0;
    }

    pub fn frames(&self) -> &[Frame] {
        &self.trajectory.frames
    }

    /// The trajectory, ending with `env`'s state (the episode's last step) if that step was
    /// not captured yet.
    pub fn finish(mut self, env: &HerdingEnv) -> Trajectory {
        if self.trajectory.last_step() != env.steps {
            self.capture(env);
        }
        self.trajectory
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use shepherd_sim::params::SheepParams;
    use shepherd_sim::push::{PushEnvParams, PushScenario};

    #[test]
    fn a_push_frame_holds_the_one_sheep_and_the_push() {
        let scenario = PushScenario {
            sheep: Vec2::new(30.0, 30.0),
            target: Vec2::new(40.0, 30.0),
            dog: Vec2::new(28.0, 30.0),
        };
        let mut env =
            PushEnv::new(PushEnvParams::default(), SheepParams::default(), &scenario).unwrap();
        let action = Vec2::new(1.0, 0.0);
        let step = env.step(action);
        let frame = Frame::capture_push(&env, action, step.reward);
        assert_eq!(frame.step, 1);
        assert_eq!(frame.sheep, vec![env.sheep()]);
        assert_eq!(frame.clusters, vec![0]);
        assert_eq!(frame.dog, env.world.dog);
        assert_eq!(frame.reward, step.reward);
        let option = frame.option.unwrap();
        assert_eq!(
            (option.mode, option.p_b, option.tau),
            (OptionMode::Push, env.target, 1)
        );
        assert_eq!(frame.sheep_in_goal, u32::from(step.reached));
        let world = WorldInfo::push(&env);
        assert_eq!((world.goal.centre, world.goal.radius), (env.target, 2.2));
    }

    #[test]
    fn the_recorder_labels_clusters_like_the_flock_kernel() {
        let params = shepherd_sim::herding::HerdingEnvParams::preset(
            shepherd_sim::herding::HerdingPreset::Simplified,
        );
        let scenario = shepherd_sim::evaluate::scenario_for_seed(&params, 5);
        let env = HerdingEnv::new(params, SheepParams::default(), &scenario).unwrap();
        let meta = TrajectoryMeta {
            cell_id: String::new(),
            config_hash: String::new(),
            scenario_index: 0,
            scenario_seed: 5,
            policy: String::new(),
            record_every: 1,
        };
        let recorder = TrajectoryRecorder::start("simplified", &env, meta);
        let mut flock = Flock::default();
        FlockKernel::new().analyse(&env.world.sheep, env.world.params.r_cohesion, &mut flock);
        let frame = &recorder.frames()[0];
        assert_eq!(frame.clusters, flock.labels);
        assert_eq!(
            (frame.step, frame.action, frame.reward),
            (0, Vec2::ZERO, 0.0)
        );
        assert_eq!(frame.sheep_in_goal as usize, env.sheep_in_goal());
    }
}
