//! Capturing frames while an episode runs: [`Frame::capture`] for the shepherding env (called
//! from a `run_episode_observed` callback), [`Frame::capture_push`] for the push env, and a
//! [`TrajectoryRecorder`] that owns the cluster analysis for callers without a `Flock` at hand.
//!
//! Capture copies positions and labels and nothing else: the recording's cost is paid when the
//! writers encode it, after the episode.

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
/// itself with reused buffers.
#[derive(Debug)]
pub struct TrajectoryRecorder {
    kernel: FlockKernel,
    flock: Flock,
    trajectory: Trajectory,
}

impl TrajectoryRecorder {
    /// A recorder whose first frame is `env`'s current state (call it right after the reset).
    pub fn start(env_name: &str, env: &HerdingEnv, meta: TrajectoryMeta) -> Self {
        let mut recorder = TrajectoryRecorder {
            kernel: FlockKernel::new(),
            flock: Flock::default(),
            trajectory: Trajectory {
                world: WorldInfo::herding(env_name, env),
                meta,
                frames: Vec::with_capacity(env.params.step_limit() as usize + 1),
            },
        };
        recorder.observe(env, Vec2::ZERO, None, 0.0);
        recorder
    }

    /// Appends the frame of `env` after a step (see [`Frame::capture`]).
    pub fn observe(
        &mut self,
        env: &HerdingEnv,
        action: Vec2,
        option: Option<ActiveOption>,
        reward: f64,
    ) {
        self.kernel.analyse(
            &env.world.sheep,
            env.world.params.r_cohesion,
            &mut self.flock,
        );
        self.trajectory
            .frames
            .push(Frame::capture(env, action, &self.flock, option, reward));
    }

    /// Appends a frame whose cluster analysis the caller already has.
    pub fn observe_with_flock(
        &mut self,
        env: &HerdingEnv,
        action: Vec2,
        flock: &Flock,
        option: Option<ActiveOption>,
        reward: f64,
    ) {
        self.trajectory
            .frames
            .push(Frame::capture(env, action, flock, option, reward));
    }

    pub fn frames(&self) -> &[Frame] {
        &self.trajectory.frames
    }

    pub fn finish(self) -> Trajectory {
        self.trajectory
    }
}
