//! Errors as Python sees them: every bad parameter is a `ValueError` whose message names it.

use pyo3::exceptions::PyValueError;
use pyo3::PyErr;
use shepherd_sim::ParamError;

/// A `ValueError` for a parameter the simulator refused (its message names the parameter).
pub fn param_error(e: ParamError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A `ValueError` naming `parameter`.
pub fn value_error(parameter: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("{parameter}: {message}"))
}

/// A count given from Python: at least `min`, naming `parameter` otherwise.
pub fn count(parameter: &str, value: i64, min: i64) -> Result<u64, PyErr> {
    if value < min {
        return Err(value_error(
            parameter,
            format!("{value} is not allowed, must be at least {min}"),
        ));
    }
    Ok(value as u64)
}

/// A finite number given from Python, naming `parameter` otherwise.
pub fn finite(parameter: &str, value: f64) -> Result<f64, PyErr> {
    if !value.is_finite() {
        return Err(value_error(
            parameter,
            format!("{value} must be a finite number"),
        ));
    }
    Ok(value)
}
