//! Parameter errors as the runner reports them, for the kinds whose parameters nest an
//! environment (`main.side`) or a learner's configuration.

use shepherd_sim::ParamError;

/// `e` with its parameter name under `prefix`, an `env.` in front dropped (`env.side`
/// under `main` is `main.side`).
pub fn prefixed(prefix: &str, e: ParamError) -> ParamError {
    let name = e
        .parameter
        .strip_prefix("env.")
        .unwrap_or(&e.parameter)
        .to_owned();
    ParamError {
        parameter: format!("{prefix}.{name}"),
        ..e
    }
}

/// A learner's configuration error as the runner reports parameter errors.
pub fn config_error(e: shepherd_learn::ConfigError) -> ParamError {
    use shepherd_learn::ConfigError;
    match e {
        ConfigError::World(e) => e,
        ConfigError::Features(e) => ParamError::new("basis", "(the tile layout)", e.0),
        ConfigError::Learner { parameter, rule } => ParamError::new(parameter, "(as given)", rule),
    }
}
