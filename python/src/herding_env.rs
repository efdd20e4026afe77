//! Sub-task 2 (docs/model.md §3) as a semi-MDP: every step is one decision, collect (0) or drive (1),
//! and runs that option to its end with a push policy, exactly as
//! `shepherd_mode::episode::run_mode_episode` does. The observation is Eq. 5; the reward is
//! the option's (+30 on success, else −0.005·τ), and the option's discount γ^τ is returned
//! beside it. Success (Eq. 1) terminates; T_max decisions or the T_max·τ_max step budget
//! truncate.

use crate::config::{herding_params, option_config, sheep_params};
use crate::errors::{finite, param_error, value_error};
use crate::push_policy::Pusher;
use crate::seeds::SeedSchedule;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use shepherd_mode::options::{OptionConfig, OptionRunner};
use shepherd_mode::Mode;
use shepherd_sim::evaluate::scenario_for_seed;
use shepherd_sim::herding::HerdingEnv;
use shepherd_sim::mode_state::{mode_state, option_reward};

/// The mode-selection environment's state.
#[pyclass(module = "shepherd._core")]
pub struct HerdingCore {
    env: HerdingEnv,
    runner: OptionRunner,
    pusher: Pusher,
    options: OptionConfig,
    gamma: f64,
    seeds: SeedSchedule,
    decisions: u32,
    done: bool,
}

/// What one decision did, beside the observation.
#[derive(IntoPyObject)]
pub struct Decision {
    reward: f64,
    terminated: bool,
    truncated: bool,
    /// τ: the option's low-level steps.
    tau: u32,
    /// γ^τ, the discount of the option.
    discount: f64,
    /// Eq. 4 held for the option's P_a, P_b when it ended.
    reached: bool,
    /// Eq. 4 already held when it started (a one-step option).
    held_at_start: bool,
    /// Low-level steps of the episode so far.
    steps: u32,
    /// Decisions of the episode so far.
    decisions: u32,
    /// `"success"`, `"decisions"` or `"steps"` once the episode is over, else `""`.
    ended_by: &'static str,
}

impl HerdingCore {
    /// Eq. 5 for the current state (the flock analysis must be fresh).
    fn state(&self) -> [f64; 6] {
        let e = &self.env;
        mode_state(
            &e.world.sheep,
            e.world.dog,
            &e.goal,
            self.runner.flock(),
            e.params.side,
        )
    }
}

#[pymethods]
impl HerdingCore {
    /// Table 3's row `preset` with `overrides`, Table 1's `sheep`, the push policy's bytes
    /// (`None`: the scripted pusher), the options of docs/model.md §3 and the discount per step.
    #[new]
    #[pyo3(signature = (preset, overrides, sheep, push_policy, retarget, push_normalisation, drive_offset, gamma))]
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        preset: &str,
        overrides: Option<&Bound<'_, PyDict>>,
        sheep: &Bound<'_, PyAny>,
        push_policy: Option<&[u8]>,
        retarget: &str,
        push_normalisation: &str,
        drive_offset: f64,
        gamma: f64,
    ) -> PyResult<Self> {
        let params = herding_params(preset, overrides)?;
        let sheep = sheep_params(sheep)?;
        let options = option_config(retarget, push_normalisation, drive_offset)?;
        let gamma = finite("gamma", gamma)?;
        if !(gamma > 0.0 && gamma <= 1.0) {
            return Err(value_error("gamma", format!("{gamma} must lie in (0, 1]")));
        }
        let pusher = Pusher::new(push_policy, sheep.v_dog)?;
        let env =
            HerdingEnv::new(params, sheep, &scenario_for_seed(&params, 0)).map_err(param_error)?;
        Ok(HerdingCore {
            env,
            runner: OptionRunner::default(),
            pusher,
            options,
            gamma,
            seeds: SeedSchedule::default(),
            decisions: 0,
            done: true,
        })
    }

    /// Starts an episode; returns Eq. 5 of its start and its scenario seed.
    #[pyo3(signature = (seed = None))]
    pub fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> (Bound<'py, PyArray1<f64>>, u64) {
        let scenario_seed = self.seeds.episode_seed(seed);
        let scenario = scenario_for_seed(&self.env.params, scenario_seed);
        self.env.reset(&scenario);
        self.runner.analyse(&self.env);
        self.decisions = 0;
        self.done = false;
        (PyArray1::from_slice(py, &self.state()), scenario_seed)
    }

    /// Runs option `mode` (0 = collect, 1 = drive) to its end.
    pub fn step<'py>(
        &mut self,
        py: Python<'py>,
        mode: i64,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Decision)> {
        if self.done {
            return Err(PyRuntimeError::new_err(
                "the episode is over: call reset() before step()",
            ));
        }
        let mode = match mode {
            0 => Mode::Collect,
            1 => Mode::Drive,
            other => {
                return Err(value_error(
                    "action",
                    format!("{other} is not a mode: 0 = collect, 1 = drive"),
                ))
            }
        };
        let tau_max = self.env.params.tau_max;
        let trained_side = self.pusher.trained_side();
        let out = self.runner.run_option(
            &mut self.env,
            &mut self.pusher,
            mode,
            &self.options,
            trained_side,
            tau_max,
            |_, _, _, _, _| {},
        );
        self.decisions += 1;
        // The state after the option; the next option needs this flock analysis.
        self.runner.analyse(&self.env);
        let limit = self.env.params.step_limit();
        let out_of_steps = self.env.steps >= limit;
        let out_of_decisions = self.decisions >= self.env.params.t_max_decisions;
        let truncated = !out.success && (out_of_steps || out_of_decisions);
        self.done = out.success || truncated;
        let ended_by = if out.success {
            "success"
        } else if out_of_steps {
            "steps"
        } else if out_of_decisions {
            "decisions"
        } else {
            ""
        };
        let decision = Decision {
            reward: option_reward(out.success, out.tau),
            terminated: out.success,
            truncated,
            tau: out.tau,
            discount: self.gamma.powi(out.tau as i32),
            reached: out.reached,
            held_at_start: out.held_at_start,
            steps: self.env.steps,
            decisions: self.decisions,
            ended_by,
        };
        Ok((PyArray1::from_slice(py, &self.state()), decision))
    }

    /// Every sheep's position, `[N, 2]`.
    pub fn sheep_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        sheep_array(py, &self.env)
    }

    /// P_β.
    #[getter]
    pub fn dog(&self) -> (f64, f64) {
        (self.env.world.dog.x, self.env.world.dog.y)
    }

    /// P_G and R_G.
    #[getter]
    pub fn goal(&self) -> ((f64, f64), f64) {
        let g = self.env.goal;
        ((g.centre.x, g.centre.y), g.radius)
    }

    /// Low-level steps taken this episode.
    #[getter]
    pub fn steps(&self) -> u32 {
        self.env.steps
    }

    /// Clusters (docs/model.md §3) of the current state.
    #[getter]
    pub fn clusters(&self) -> usize {
        self.runner.flock().cluster_sizes.len()
    }

    /// The L the pusher's state is normalised by.
    #[getter]
    pub fn trained_side(&self) -> f64 {
        self.pusher.trained_side()
    }
}

/// The sheep of `env` as an `[N, 2]` array.
pub fn sheep_array<'py>(py: Python<'py>, env: &HerdingEnv) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = env.world.sheep.iter().flat_map(|p| [p.x, p.y]).collect();
    PyArray1::from_vec(py, flat)
        .reshape([env.world.sheep.len(), 2])
        .expect("N × 2 values")
}
