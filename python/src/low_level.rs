//! Sub-task 2 at the dog's level: every step is one dog action `(a_x, a_y)`, the N sheep
//! update by Eq. 2, the observation is every position over L ([`crate::observe`]), the reward
//! −0.005 a step and +30 on the step that meets Eq. 1 (the per-step form of the option reward),
//! which terminates; the T_max·τ_max step budget truncates. [`LowLevelBatch`] steps B such
//! envs in one call, reading actions from and writing results into the caller's numpy arrays.

use crate::config::{herding_params, sheep_params};
use crate::errors::{param_error, value_error};
use crate::herding_env::sheep_array;
use crate::observe::{observation_len, write_positions};
use crate::seeds::SeedSchedule;
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyReadwriteArray1, PyReadwriteArray2,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use shepherd_sim::evaluate::{scenario_for_seed, DogPolicy};
use shepherd_sim::herding::{HerdingEnv, HerdingEnvParams};
use shepherd_sim::mode_state::option_reward;
use shepherd_sim::strombom::StrombomDog;
use shepherd_sim::Vec2;

/// One low-level step's reward, termination and truncation.
fn step_env(env: &mut HerdingEnv, action: Vec2) -> (f64, bool, bool) {
    let success = env.step(action);
    let truncated = !success && env.steps >= env.params.step_limit();
    (option_reward(success, 1), success, truncated)
}

/// A herding env of `params` and `sheep`, at the scenario of seed 0 until reset.
fn new_env(
    preset: &str,
    overrides: Option<&Bound<'_, PyDict>>,
    sheep: &Bound<'_, PyAny>,
) -> PyResult<HerdingEnv> {
    let params: HerdingEnvParams = herding_params(preset, overrides)?;
    let sheep = sheep_params(sheep)?;
    HerdingEnv::new(params, sheep, &scenario_for_seed(&params, 0)).map_err(param_error)
}

/// The Strömbom dog's action for the current state (docs/model.md §5, default distances): the
/// baseline of every comparison, and a teacher for imitation.
fn strombom_action(env: &HerdingEnv) -> (f64, f64) {
    let a = StrombomDog::default().act(env);
    (a.x, a.y)
}

/// One low-level herding env.
#[pyclass(module = "shepherd._core")]
pub struct LowLevelCore {
    env: HerdingEnv,
    seeds: SeedSchedule,
    obs: Vec<f64>,
    done: bool,
}

#[pymethods]
impl LowLevelCore {
    #[new]
    #[pyo3(signature = (preset, overrides, sheep))]
    pub fn new(
        preset: &str,
        overrides: Option<&Bound<'_, PyDict>>,
        sheep: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let env = new_env(preset, overrides, sheep)?;
        let obs = vec![0.0; observation_len(env.params.n_sheep)];
        Ok(LowLevelCore {
            env,
            seeds: SeedSchedule::default(),
            obs,
            done: true,
        })
    }

    /// Starts an episode; returns its observation and its scenario seed.
    #[pyo3(signature = (seed = None))]
    pub fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> (Bound<'py, PyArray1<f64>>, u64) {
        let scenario_seed = self.seeds.episode_seed(seed);
        self.env
            .reset(&scenario_for_seed(&self.env.params, scenario_seed));
        self.done = false;
        write_positions(&self.env, &mut self.obs);
        (PyArray1::from_slice(py, &self.obs), scenario_seed)
    }

    /// One dog step: observation, reward, terminated (Eq. 1), truncated (step budget).
    pub fn step<'py>(
        &mut self,
        py: Python<'py>,
        ax: f64,
        ay: f64,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool)> {
        if self.done {
            return Err(PyRuntimeError::new_err(
                "the episode is over: call reset() before step()",
            ));
        }
        let (reward, terminated, truncated) = step_env(&mut self.env, Vec2::new(ax, ay));
        self.done = terminated || truncated;
        write_positions(&self.env, &mut self.obs);
        Ok((
            PyArray1::from_slice(py, &self.obs),
            reward,
            terminated,
            truncated,
        ))
    }

    /// The Strömbom dog's action for the current state.
    pub fn strombom_action(&self) -> (f64, f64) {
        strombom_action(&self.env)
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

    /// Steps taken this episode.
    #[getter]
    pub fn steps(&self) -> u32 {
        self.env.steps
    }

    /// Sheep strictly inside the goal disc.
    #[getter]
    pub fn sheep_in_goal(&self) -> usize {
        self.env.sheep_in_goal()
    }

    /// The observation's length, 4 + 2N.
    #[getter]
    pub fn observation_len(&self) -> usize {
        self.obs.len()
    }
}

/// B low-level herding envs stepped together. Env `i` behaves exactly as a
/// [`LowLevelCore`] reset with the same seeds; an env whose episode ended is reset by the
/// next `step` call (Gymnasium's next-step autoreset), which ignores its action then.
#[pyclass(module = "shepherd._core")]
pub struct LowLevelBatch {
    envs: Vec<HerdingEnv>,
    seeds: Vec<SeedSchedule>,
    ended: Vec<bool>,
    obs_len: usize,
}

impl LowLevelBatch {
    fn reset_env(&mut self, i: usize, seed: Option<u64>, obs: &mut [f64]) -> u64 {
        let scenario_seed = self.seeds[i].episode_seed(seed);
        let env = &mut self.envs[i];
        env.reset(&scenario_for_seed(&env.params, scenario_seed));
        self.ended[i] = false;
        write_positions(env, obs);
        scenario_seed
    }

    fn check_rows(&self, name: &str, rows: usize) -> PyResult<()> {
        if rows != self.envs.len() {
            return Err(value_error(
                name,
                format!("has {rows} rows, the batch has {} envs", self.envs.len()),
            ));
        }
        Ok(())
    }
}

#[pymethods]
impl LowLevelBatch {
    #[new]
    #[pyo3(signature = (num_envs, preset, overrides, sheep))]
    pub fn new(
        num_envs: i64,
        preset: &str,
        overrides: Option<&Bound<'_, PyDict>>,
        sheep: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let b = crate::errors::count("num_envs", num_envs, 1)? as usize;
        let env = new_env(preset, overrides, sheep)?;
        let obs_len = observation_len(env.params.n_sheep);
        Ok(LowLevelBatch {
            envs: vec![env; b],
            seeds: vec![SeedSchedule::default(); b],
            ended: vec![true; b],
            obs_len,
        })
    }

    /// Resets the envs whose `mask` entry is true (all without a mask), env `i` with
    /// `seeds[i]` (`None`: its next seed), writing their observations into `obs` `[B, 4+2N]`.
    /// Returns every env's scenario seed (0 for envs not reset).
    #[pyo3(signature = (seeds, obs, mask = None))]
    pub fn reset(
        &mut self,
        seeds: Vec<Option<u64>>,
        mut obs: PyReadwriteArray2<'_, f64>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<Vec<u64>> {
        self.check_rows("seeds", seeds.len())?;
        self.check_rows("obs", obs.shape()[0])?;
        if let Some(m) = &mask {
            self.check_rows("reset_mask", m.len())?;
        }
        let width = self.obs_len;
        let obs = obs
            .as_slice_mut()
            .map_err(|_| value_error("obs", "must be a C-contiguous float64 array"))?;
        let mut out = vec![0; self.envs.len()];
        for (i, seed) in seeds.into_iter().enumerate() {
            if mask.as_ref().is_none_or(|m| m[i]) {
                out[i] = self.reset_env(i, seed, &mut obs[i * width..(i + 1) * width]);
            }
        }
        Ok(out)
    }

    /// One step of every env: `actions` `[B, 2]` in; observations `[B, 4+2N]`, rewards,
    /// terminated and truncated `[B]` written in place. An env that ended at the previous
    /// call is reset instead (reward 0, not terminated, not truncated).
    pub fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray2<'_, f64>,
        mut obs: PyReadwriteArray2<'_, f64>,
        mut rewards: PyReadwriteArray1<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
    ) -> PyResult<()> {
        let b = self.envs.len();
        self.check_rows("actions", actions.shape()[0])?;
        if actions.shape()[1] != 2 {
            return Err(value_error("actions", "must have 2 columns (a_x, a_y)"));
        }
        self.check_rows("obs", obs.shape()[0])?;
        let contiguous =
            |name: &str| value_error(name, "must be a C-contiguous array of the batch's size");
        let actions = actions.as_slice().map_err(|_| contiguous("actions"))?;
        let obs = obs.as_slice_mut().map_err(|_| contiguous("obs"))?;
        let rewards = rewards.as_slice_mut().map_err(|_| contiguous("rewards"))?;
        let terminated = terminated
            .as_slice_mut()
            .map_err(|_| contiguous("terminated"))?;
        let truncated = truncated
            .as_slice_mut()
            .map_err(|_| contiguous("truncated"))?;
        if obs.len() != b * self.obs_len
            || rewards.len() != b
            || terminated.len() != b
            || truncated.len() != b
        {
            return Err(contiguous("obs, rewards, terminated and truncated"));
        }
        let width = self.obs_len;
        py.detach(|| {
            for i in 0..b {
                let row = &mut obs[i * width..(i + 1) * width];
                if self.ended[i] {
                    self.reset_env(i, None, row);
                    (rewards[i], terminated[i], truncated[i]) = (0.0, false, false);
                    continue;
                }
                let env = &mut self.envs[i];
                let action = Vec2::new(actions[2 * i], actions[2 * i + 1]);
                let (reward, term, trunc) = step_env(env, action);
                write_positions(env, row);
                (rewards[i], terminated[i], truncated[i]) = (reward, term, trunc);
                self.ended[i] = term || trunc;
            }
        });
        Ok(())
    }

    /// The Strömbom dog's actions for every env's current state, `[B, 2]`.
    pub fn strombom_actions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat: Vec<f64> = self
            .envs
            .iter()
            .flat_map(|e| {
                let (x, y) = strombom_action(e);
                [x, y]
            })
            .collect();
        PyArray1::from_vec(py, flat)
            .reshape([self.envs.len(), 2])
            .expect("B × 2 values")
    }

    /// Steps taken in each env's episode.
    pub fn steps(&self) -> Vec<u32> {
        self.envs.iter().map(|e| e.steps).collect()
    }

    /// The observation's length, 4 + 2N.
    #[getter]
    pub fn observation_len(&self) -> usize {
        self.obs_len
    }

    /// B.
    #[getter]
    pub fn num_envs(&self) -> usize {
        self.envs.len()
    }
}
