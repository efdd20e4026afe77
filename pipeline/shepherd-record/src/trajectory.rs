//! The data model of a recording: one [`Trajectory`] per recorded episode, holding what the
//! world looked like (L, the goal, the env) and, step by step, a [`Frame`] of the sheep (with
//! their cluster labels), the dog and its action, the active option and the metrics.
//!
//! Frames are captured by the runner while the simulator runs (see [`crate::capture`]); the
//! writers ([`crate::mcap_writer`], [`crate::rrd_writer`]) only read this model.

use serde::{Deserialize, Serialize};
use shepherd_sim::herding::Goal;
use shepherd_sim::Vec2;

/// One recorded episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    pub world: WorldInfo,
    pub meta: TrajectoryMeta,
    /// Frames in step order: the initial state (step 0), every `meta.record_every`-th step,
    /// and the last step taken.
    pub frames: Vec<Frame>,
}

/// The fixed part of an episode: the field, the goal and which environment it is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldInfo {
    /// The environment's name, e.g. `main`, `simplified` or `push`.
    pub env: String,
    /// L: the field is `[0, L]²`.
    pub side: f64,
    /// P_G and R_G (for the push env: the target P_b and the Eq. 4 radius).
    pub goal: Goal,
    /// N.
    pub n_sheep: usize,
    /// V_β, the dog's step length: an action `a` moves the dog by `V_β · a`.
    pub v_dog: f64,
}

/// Where the episode comes from: enough to find and re-run it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TrajectoryMeta {
    /// The runner's cell id, e.g. `baseline-eval/main`.
    pub cell_id: String,
    /// The cell's config hash (as in its manifest).
    pub config_hash: String,
    /// The scenario's index in the cell's evaluation set.
    pub scenario_index: u32,
    /// The seed the scenario was drawn from (`scenario_for_seed`).
    pub scenario_seed: u64,
    /// Which dog acted, e.g. `strombom` or a policy id.
    pub policy: String,
    /// Frames were captured at every step that is a multiple of this (1: every step), and at
    /// the last step.
    pub record_every: u32,
}

/// The state after `step` low-level steps, and what happened since the previous frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Low-level steps taken; 0 is the initial state.
    pub step: u32,
    /// Sheep positions, in sheep index order.
    pub sheep: Vec<Vec2>,
    /// Cluster label per sheep (`Flock::labels`: numbered by the lowest sheep index).
    pub clusters: Vec<u32>,
    /// The dog's position.
    pub dog: Vec2,
    /// The action `a ∈ [−1, 1]²` of the step that led here (zero in the initial frame).
    pub action: Vec2,
    /// The option or push the dog was executing in that step, if the policy has one.
    pub option: Option<ActiveOption>,
    /// The reward of the steps since the previous frame (of the one step that led here when
    /// every step is recorded; 0 in the initial frame), so the frames' rewards sum to the
    /// episode's return.
    pub reward: f64,
    /// Sheep strictly inside the goal disc.
    pub sheep_in_goal: u32,
}

/// What the dog is doing: push `P_a` towards `P_b` (docs/model.md §3), for `tau` steps so far.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ActiveOption {
    pub mode: OptionMode,
    /// P_a: the point being pushed (π* when collecting, the LCCM when driving).
    pub p_a: Vec2,
    /// P_b: where it is pushed to (the LCCM when collecting, the goal when driving).
    pub p_b: Vec2,
    /// τ: steps spent in this option, counting the current one (1 on its first step).
    pub tau: u32,
}

/// The option kinds of docs/model.md §3, plus the single push of sub-task 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OptionMode {
    Collect,
    Drive,
    /// Sub-task 1: push the one sheep to the target.
    Push,
}

impl OptionMode {
    pub fn name(self) -> &'static str {
        match self {
            OptionMode::Collect => "collect",
            OptionMode::Drive => "drive",
            OptionMode::Push => "push",
        }
    }
}

impl From<shepherd_sim::strombom::StrombomMode> for OptionMode {
    fn from(mode: shepherd_sim::strombom::StrombomMode) -> Self {
        match mode {
            shepherd_sim::strombom::StrombomMode::Collect => OptionMode::Collect,
            shepherd_sim::strombom::StrombomMode::Drive => OptionMode::Drive,
        }
    }
}

impl Trajectory {
    /// The last step taken (0 for a trajectory of only the initial frame or none).
    pub fn last_step(&self) -> u32 {
        self.frames.last().map_or(0, |f| f.step)
    }

    /// The sum of the frames' rewards.
    pub fn episode_return(&self) -> f64 {
        self.frames.iter().map(|f| f.reward).sum()
    }
}
