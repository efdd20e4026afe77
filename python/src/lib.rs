//! `shepherd._core`: the Rust side of the `shepherd` Python package. Each environment of
//! the package is a thin Python class (in `shepherd/`) over one core here, which owns the
//! simulator's state and steps it: no simulation happens in Python.
//!
//! | Python | core | what it steps |
//! |---|---|---|
//! | `shepherd.PushEnv` | [`push_env::PushCore`] | sub-task 1, one sheep (docs/model.md §2) |
//! | `shepherd.HerdingEnv` | [`herding_env::HerdingCore`] | sub-task 2, one option per step (docs/model.md §3) |
//! | `shepherd.LowLevelHerdingEnv` | [`low_level::LowLevelCore`] | sub-task 2, one dog step per step |
//! | `shepherd.LowLevelHerdingVectorEnv` | [`low_level::LowLevelBatch`] | B of those in one call |
//!
//! Seeds ([`seeds`]) follow the runner's streams, so `reset(seed=s)` with a scenario seed
//! from an evaluation table replays that scenario.

mod config;
mod errors;
mod herding_env;
mod low_level;
mod observe;
mod push_env;
mod push_policy;
mod seeds;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<push_env::PushCore>()?;
    m.add_class::<herding_env::HerdingCore>()?;
    m.add_class::<low_level::LowLevelCore>()?;
    m.add_class::<low_level::LowLevelBatch>()?;
    m.add_class::<push_policy::PushPolicy>()?;
    m.add_function(wrap_pyfunction!(seeds::derive_seed, m)?)?;
    m.add_function(wrap_pyfunction!(seeds::derive_indexed, m)?)?;
    m.add_function(wrap_pyfunction!(seeds::eval_set_seeds, m)?)?;
    m.add_function(wrap_pyfunction!(config::sheep_presets, m)?)?;
    m.add_function(wrap_pyfunction!(config::sheep_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(config::herding_parameters, m)?)?;
    m.add("RESULTS_VERSION", shepherd_sim::RESULTS_VERSION)?;
    m.add("SIMD_PATH", simd_path())?;
    Ok(())
}

/// The SIMD path of Eq. 2's pair sweep this process runs on (every path gives the same bits).
fn simd_path() -> String {
    match shepherd_sim::simd::selected() {
        Ok(path) => path.name().to_owned(),
        Err(e) => format!("unavailable: {e}"),
    }
}
