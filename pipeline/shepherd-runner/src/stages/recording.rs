//! Trajectory recordings of an evaluation cell's first K scenarios, captured while
//! the cell evaluates them — the recorded episodes are the evaluated ones, simulated once —
//! and written beside its tables: `trajectories.mcap` and the first trajectory's
//! `top_view.json` (the report's Fig 7), through `shepherd-record`. A cell with `record = 0`
//! writes neither. The Rerun recording is made from the MCAP file by `shepherd view`.

use crate::stage::CellRun;
use anyhow::Context;
use shepherd_mode::{EvalObserver, Mode, OptionStep};
use shepherd_record::{ActiveOption, OptionMode, Trajectory, TrajectoryMeta, TrajectoryRecorder};
use shepherd_sim::herding::HerdingEnv;
use shepherd_sim::mode_state::option_reward;
use shepherd_sim::ParamError;
use std::io::Write;

/// K by default: the first 3 evaluated scenarios of every cell.
pub fn default_record() -> u32 {
    3
}

/// The default frame stride: every 10th step, which keeps recording a small part of an
/// evaluation cell's time while every step would not (the measurements are in the README,
/// "Trajectory recordings").
pub fn default_record_every() -> u32 {
    10
}

/// Checks `record_every` (K may be anything; more than the set records the whole set).
pub fn validate(record_every: u32) -> Result<(), ParamError> {
    if record_every == 0 {
        return Err(ParamError::new("record_every", 0, "must be at least 1"));
    }
    Ok(())
}

/// Where a recorded scenario comes from.
pub fn meta(
    cell: &CellRun<'_>,
    (index, seed): (u32, u64),
    policy: &str,
    record_every: u32,
) -> TrajectoryMeta {
    TrajectoryMeta {
        cell_id: cell.id.to_owned(),
        config_hash: cell.config_hash.to_owned(),
        scenario_index: index,
        scenario_seed: seed,
        policy: policy.to_owned(),
        record_every,
    }
}

/// Writes the cell's recordings; nothing when there are none.
pub fn write(cell: &CellRun<'_>, trajectories: &[Trajectory]) -> anyhow::Result<()> {
    if trajectories.is_empty() {
        return Ok(());
    }
    let files = shepherd_record::encode_cell_recordings(trajectories)
        .with_context(|| format!("cell {}", cell.id))?;
    for (name, bytes) in files {
        cell.write_with(name, |f| Ok(f.write_all(&bytes)?))?;
    }
    Ok(())
}

/// Records the first `k` scenarios of a mode evaluation.
pub struct ModeRecorder<'a> {
    k: u32,
    env_name: &'a str,
    meta: Box<dyn Fn(u32) -> TrajectoryMeta + 'a>,
    current: Option<TrajectoryRecorder>,
    /// The finished trajectories, in scenario order.
    pub trajectories: Vec<Trajectory>,
}

impl<'a> ModeRecorder<'a> {
    /// `meta(k)` describes scenario `k`.
    pub fn new(k: u32, env_name: &'a str, meta: impl Fn(u32) -> TrajectoryMeta + 'a) -> Self {
        ModeRecorder {
            k,
            env_name,
            meta: Box::new(meta),
            current: None,
            trajectories: Vec::new(),
        }
    }
}

impl EvalObserver for ModeRecorder<'_> {
    fn begin(&mut self, k: u32, env: &HerdingEnv) {
        if k < self.k {
            self.current = Some(TrajectoryRecorder::start(
                self.env_name,
                env,
                (self.meta)(k),
            ));
        }
    }

    fn step(&mut self, _k: u32, env: &HerdingEnv, step: &OptionStep) {
        if let Some(recorder) = &mut self.current {
            let mode = match step.mode {
                Mode::Collect => OptionMode::Collect,
                Mode::Drive => OptionMode::Drive,
            };
            let option = ActiveOption {
                mode,
                p_a: step.p_a,
                p_b: step.p_b,
                tau: step.tau,
            };
            // Per-step reward as logged: −0.005 a step, +30 on the step that succeeds.
            let reward = option_reward(env.success(), 1);
            recorder.observe(env, step.action, Some(option), reward);
        }
    }

    fn end(&mut self, _k: u32, env: &HerdingEnv) {
        if let Some(recorder) = self.current.take() {
            self.trajectories.push(recorder.finish(env));
        }
    }
}
