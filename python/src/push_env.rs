//! Sub-task 1 (docs/model.md §2): one sheep at P_a, a target P_b, the dog. The observation is Eq. 3,
//! the reward −0.06 a step and +15 on the step that meets Eq. 4, which ends the episode
//! (terminated); T_max steps truncate it. With Algorithm 1's curriculum, every reset draws
//! the scenario within the curriculum's current bounds, and every finished episode's
//! outcome feeds it, as `shepherd_learn::train_push` does.

use crate::config::sheep_params;
use crate::errors::{count, finite, param_error, value_error};
use crate::seeds::SeedSchedule;
use numpy::PyArray1;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use shepherd_sim::curriculum::{Algorithm1Curriculum, CurriculumParams};
use shepherd_sim::push::{
    draw_push_scenario, normalized_reward, PushBounds, PushEnv, PushEnvParams, PushScenario,
};
use shepherd_sim::streams::stream;
use shepherd_sim::Vec2;

/// The push environment's state.
#[pyclass(module = "shepherd._core")]
pub struct PushCore {
    env: PushEnv,
    curriculum: Option<Algorithm1Curriculum>,
    seeds: SeedSchedule,
    scenario: PushScenario,
    bounds: PushBounds,
    episode_return: f64,
    done: bool,
}

#[pymethods]
impl PushCore {
    /// Table 2's parameters; `curriculum = (d0, theta, omega, delta)` turns Algorithm 1 on.
    #[new]
    #[pyo3(signature = (side, goal_radius, t_max, step_reward, success_reward, sheep, curriculum = None))]
    pub fn new(
        side: f64,
        goal_radius: f64,
        t_max: i64,
        step_reward: f64,
        success_reward: f64,
        sheep: &Bound<'_, PyAny>,
        curriculum: Option<(f64, f64, i64, f64)>,
    ) -> PyResult<Self> {
        let params = PushEnvParams {
            side: finite("side", side)?,
            goal_radius: finite("goal_radius", goal_radius)?,
            t_max: u32::try_from(count("t_max", t_max, 1)?)
                .map_err(|_| value_error("t_max", "too large"))?,
            step_reward: finite("step_reward", step_reward)?,
            success_reward: finite("success_reward", success_reward)?,
        };
        params.validate().map_err(param_error)?;
        let sheep = sheep_params(sheep)?;
        let curriculum = curriculum
            .map(|(d0, theta, omega, delta)| {
                let p = CurriculumParams {
                    d0,
                    theta,
                    omega: count("curriculum.omega", omega, 1)? as usize,
                    delta,
                };
                Algorithm1Curriculum::new(p, sheep.r_dog, params.goal_radius, params.side)
                    .map_err(param_error)
            })
            .transpose()?;
        let bounds = PushBounds::unrestricted(params.side);
        let scenario = draw_push_scenario(&params, bounds, &mut stream(0));
        let env = PushEnv::new(params, sheep, &scenario).map_err(param_error)?;
        Ok(PushCore {
            env,
            curriculum,
            seeds: SeedSchedule::default(),
            scenario,
            bounds,
            episode_return: 0.0,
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
        let side = self.env.params.side;
        self.bounds = match self.curriculum.as_mut() {
            Some(c) => c.bounds_for_next_episode(),
            None => PushBounds::unrestricted(side),
        };
        self.scenario =
            draw_push_scenario(&self.env.params, self.bounds, &mut stream(scenario_seed));
        self.env.reset(&self.scenario);
        self.episode_return = 0.0;
        self.done = false;
        (PyArray1::from_slice(py, &self.env.state()), scenario_seed)
    }

    /// One step under the dog action `(a_x, a_y)` (clipped to the unit disc's square by the
    /// simulator): observation, reward, terminated (Eq. 4), truncated (T_max).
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
        let out = self.env.step(Vec2::new(ax, ay));
        self.episode_return += out.reward;
        if out.done {
            self.done = true;
            if let Some(c) = self.curriculum.as_mut() {
                c.record(out.reached);
            }
        }
        let truncated = out.done && !out.reached;
        Ok((
            PyArray1::from_slice(py, &self.env.state()),
            out.reward,
            out.reached,
            truncated,
        ))
    }

    /// P_β.
    #[getter]
    pub fn dog(&self) -> (f64, f64) {
        let p = self.env.world.dog;
        (p.x, p.y)
    }

    /// P_a.
    #[getter]
    pub fn sheep(&self) -> (f64, f64) {
        let p = self.env.sheep();
        (p.x, p.y)
    }

    /// P_b.
    #[getter]
    pub fn target(&self) -> (f64, f64) {
        (self.env.target.x, self.env.target.y)
    }

    /// L.
    #[getter]
    pub fn side(&self) -> f64 {
        self.env.params.side
    }

    /// Steps taken this episode.
    #[getter]
    pub fn steps(&self) -> u32 {
        self.env.steps
    }

    /// The episode's return so far.
    #[getter]
    pub fn episode_return(&self) -> f64 {
        self.episode_return
    }

    /// Eq. 6 of the return so far, with this episode's initial distances.
    #[getter]
    pub fn normalized_return(&self) -> f64 {
        normalized_reward(self.episode_return, &self.env.params, &self.scenario)
    }

    /// The bounds (D_ab, D_aβ) this episode's scenario was drawn within.
    #[getter]
    pub fn bounds(&self) -> (f64, f64) {
        (self.bounds.d_ab, self.bounds.d_a_dog)
    }
}
