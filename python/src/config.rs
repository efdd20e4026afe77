//! Parameters from Python keyword arguments: Table 1's sheep presets with overrides, Table 3's
//! environments with overrides, the options of docs/model.md §3. Every unknown name, preset or bad
//! value is a `ValueError` naming the parameter and, for names, listing the accepted ones.

use crate::errors::{count, finite, param_error, value_error};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use shepherd_mode::options::OptionConfig;
use shepherd_mode::{PushNormalisation, Retarget};
use shepherd_sim::herding::{HerdingEnvParams, HerdingPreset};
use shepherd_sim::params::{Respond, SheepParams, SheepPreset};

/// The numeric fields of [`SheepParams`], by their configuration names.
const SHEEP_NUMBERS: [&str; 9] = [
    "r_separation",
    "r_dog",
    "r_cohesion",
    "w_separation",
    "w_dog",
    "w_cohesion",
    "v_sheep",
    "v_dog",
    "respond_range",
];

fn sheep_number<'a>(p: &'a mut SheepParams, name: &str) -> &'a mut f64 {
    match name {
        "r_separation" => &mut p.r_separation,
        "r_dog" => &mut p.r_dog,
        "r_cohesion" => &mut p.r_cohesion,
        "w_separation" => &mut p.w_separation,
        "w_dog" => &mut p.w_dog,
        "w_cohesion" => &mut p.w_cohesion,
        "v_sheep" => &mut p.v_sheep,
        "v_dog" => &mut p.v_dog,
        _ => &mut p.respond_range,
    }
}

/// The sheep preset called `name`, naming the `sheep` parameter when unknown.
fn sheep_preset(name: &str) -> PyResult<SheepPreset> {
    SheepPreset::from_name(name).map_err(|e| value_error("sheep", e))
}

/// Sheep and dog parameters from `sheep`: a preset name (`"paper"`, …) or a dict with an
/// optional `"preset"` and any field of Table 1 (`r_dog`, `v_dog`, …, `respond`).
pub fn sheep_params(sheep: &Bound<'_, PyAny>) -> PyResult<SheepParams> {
    if let Ok(name) = sheep.cast::<PyString>() {
        return Ok(SheepParams::preset(sheep_preset(name.to_str()?)?));
    }
    let Ok(table) = sheep.cast::<PyDict>() else {
        return Err(value_error(
            "sheep",
            "must be a preset name or a dict of Table 1 parameters",
        ));
    };
    let preset = match table.get_item("preset")? {
        Some(v) => sheep_preset(&v.extract::<String>()?)?,
        None => SheepPreset::default(),
    };
    let mut p = SheepParams::preset(preset);
    for (key, value) in table.iter() {
        let key: String = key.extract()?;
        let name = format!("sheep.{key}");
        match key.as_str() {
            "preset" => {}
            "respond" => {
                p.respond = match value.extract::<String>()?.as_str() {
                    "always" => Respond::Always,
                    "dog-in-range" => Respond::DogInRange,
                    other => {
                        return Err(value_error(
                            &name,
                            format!(
                                "unknown value {other:?}; expected one of: always, dog-in-range"
                            ),
                        ))
                    }
                }
            }
            k if SHEEP_NUMBERS.contains(&k) => {
                *sheep_number(&mut p, k) = finite(&name, value.extract::<f64>()?)?;
            }
            _ => {
                return Err(value_error(
                    &name,
                    format!(
                        "unknown sheep parameter; expected preset, respond or one of: {}",
                        SHEEP_NUMBERS.join(", ")
                    ),
                ))
            }
        }
    }
    p.validate().map_err(param_error)?;
    Ok(p)
}

/// The herding preset called `name` (Table 3's rows).
fn herding_preset(name: &str) -> PyResult<HerdingPreset> {
    match name {
        "main" => Ok(HerdingPreset::Main),
        "simplified" => Ok(HerdingPreset::Simplified),
        other => Err(value_error(
            "preset",
            format!("unknown environment preset {other:?}; expected one of: main, simplified"),
        )),
    }
}

/// Table 3's row `preset` with overrides (`side`, `n_sheep`, `goal_radius`,
/// `t_max_decisions`, `tau_max`; `None` keeps the preset's value).
pub fn herding_params(
    preset: &str,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<HerdingEnvParams> {
    let mut p = HerdingEnvParams::preset(herding_preset(preset)?);
    for (key, value) in overrides.into_iter().flat_map(|d| d.iter()) {
        let key: String = key.extract()?;
        if value.is_none() {
            continue;
        }
        match key.as_str() {
            "side" => p.side = finite("side", value.extract()?)?,
            "goal_radius" => p.goal_radius = finite("goal_radius", value.extract()?)?,
            "n_sheep" => p.n_sheep = count("n_sheep", value.extract()?, 1)? as usize,
            "t_max_decisions" => {
                p.t_max_decisions = u32_count("t_max_decisions", value.extract()?)?
            }
            "tau_max" => p.tau_max = u32_count("tau_max", value.extract()?)?,
            other => {
                return Err(value_error(
                    other,
                    "unknown environment parameter; expected one of: side, n_sheep, \
                     goal_radius, t_max_decisions, tau_max",
                ))
            }
        }
    }
    p.validate().map_err(param_error)?;
    Ok(p)
}

/// A count of at least 1 that fits a `u32`.
pub fn u32_count(parameter: &str, value: i64) -> PyResult<u32> {
    let n = count(parameter, value, 1)?;
    u32::try_from(n).map_err(|_| value_error(parameter, format!("{n} is too large")))
}

/// The options of docs/model.md §3 from their names.
pub fn option_config(
    retarget: &str,
    push_normalisation: &str,
    drive_offset: f64,
) -> PyResult<OptionConfig> {
    let retarget = match retarget {
        "option-start" => Retarget::OptionStart,
        "every-step" => Retarget::EveryStep,
        other => {
            return Err(value_error(
                "retarget",
                format!("unknown value {other:?}; expected one of: option-start, every-step"),
            ))
        }
    };
    let push_normalisation = match push_normalisation {
        "trained-l" => PushNormalisation::TrainedL,
        "env-l" => PushNormalisation::EnvL,
        other => {
            return Err(value_error(
                "push_normalisation",
                format!("unknown value {other:?}; expected one of: trained-l, env-l"),
            ))
        }
    };
    let config = OptionConfig {
        retarget,
        push_normalisation,
        drive_offset,
        ..OptionConfig::default()
    };
    config.validate().map_err(param_error)?;
    Ok(config)
}

/// The names of Table 1's presets (docs/model.md §1), the default first.
#[pyfunction]
pub fn sheep_presets() -> Vec<&'static str> {
    SheepPreset::ALL.iter().map(|(_, name)| *name).collect()
}

/// The resolved sheep parameters of `sheep` (a preset name or a dict), as a dict.
#[pyfunction]
pub fn sheep_parameters<'py>(sheep: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
    let p = sheep_params(sheep)?;
    let out = PyDict::new(sheep.py());
    for name in SHEEP_NUMBERS {
        out.set_item(name, *sheep_number(&mut p.clone(), name))?;
    }
    let respond = match p.respond {
        Respond::Always => "always",
        Respond::DogInRange => "dog-in-range",
    };
    out.set_item("respond", respond)?;
    Ok(out)
}

/// The resolved environment parameters of Table 3's row `preset` with `overrides`.
#[pyfunction]
#[pyo3(signature = (preset, overrides = None))]
pub fn herding_parameters<'py>(
    py: Python<'py>,
    preset: &str,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = herding_params(preset, overrides)?;
    let out = PyDict::new(py);
    out.set_item("side", p.side)?;
    out.set_item("n_sheep", p.n_sheep)?;
    out.set_item("goal_radius", p.goal_radius)?;
    out.set_item("t_max_decisions", p.t_max_decisions)?;
    out.set_item("tau_max", p.tau_max)?;
    Ok(out)
}
