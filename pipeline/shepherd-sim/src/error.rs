//! The one error of this crate: a parameter that cannot describe a world.

use std::fmt;

/// An invalid parameter, named as in the configuration, with the value it had and the rule
/// it breaks. Raised when an environment is built, never inside a step.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    /// The parameter's name as it appears in the configuration (e.g. `sheep.v_sheep`).
    pub parameter: String,
    /// The offending value, as text.
    pub value: String,
    /// What the value must satisfy.
    pub rule: String,
}

impl ParamError {
    pub fn new(
        parameter: impl Into<String>,
        value: impl fmt::Display,
        rule: impl Into<String>,
    ) -> Self {
        ParamError {
            parameter: parameter.into(),
            value: value.to_string(),
            rule: rule.into(),
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "invalid parameter `{}` = {}: {}",
            self.parameter, self.value, self.rule
        )
    }
}

impl std::error::Error for ParamError {}

/// Checks `value > 0` and finite.
pub(crate) fn positive(name: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(name, value, "must be a finite number > 0"))
    }
}

/// Checks `value >= 0` and finite.
pub fn non_negative(name: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(name, value, "must be a finite number >= 0"))
    }
}
