//! Config types for the simulator's parameter sets: a named preset (Table 1, Table 3) with
//! any field overridable. The resolved form writes every field out, so a cell's
//! `config.toml` shows the values that ran, not just the preset's name.

use serde::{Deserialize, Serialize};
use shepherd_sim::herding::{HerdingEnvParams, HerdingPreset};
use shepherd_sim::params::{Respond, SheepParams, SheepPreset};

/// The shepherding environment: a row of Table 3, fields overridable
/// (e.g. `env = { preset = "main", n_sheep = 30 }`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "HerdingEnvInput", into = "HerdingEnvInput")]
pub struct HerdingEnvConfig {
    /// The Table 3 row the fields start from.
    pub preset: HerdingPreset,
    /// The resolved parameters.
    pub params: HerdingEnvParams,
}

impl Default for HerdingEnvConfig {
    fn default() -> Self {
        HerdingEnvInput::default().into()
    }
}

/// The written form of [`HerdingEnvConfig`]: the preset, then optional overrides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HerdingEnvInput {
    /// `"simplified"` or `"main"` (Table 3); default `"main"`.
    #[serde(default = "main_preset")]
    pub preset: HerdingPreset,
    /// L: side of the field.
    pub side: Option<f64>,
    /// N: number of sheep.
    pub n_sheep: Option<usize>,
    /// R_G: goal radius.
    pub goal_radius: Option<f64>,
    /// T_max, counted in mode decisions.
    pub t_max_decisions: Option<u32>,
    /// τ_max: the longest option, in steps.
    pub tau_max: Option<u32>,
}

fn main_preset() -> HerdingPreset {
    HerdingPreset::Main
}

impl Default for HerdingEnvInput {
    fn default() -> Self {
        HerdingEnvInput {
            preset: main_preset(),
            side: None,
            n_sheep: None,
            goal_radius: None,
            t_max_decisions: None,
            tau_max: None,
        }
    }
}

impl From<HerdingEnvInput> for HerdingEnvConfig {
    fn from(i: HerdingEnvInput) -> Self {
        let p = HerdingEnvParams::preset(i.preset);
        HerdingEnvConfig {
            preset: i.preset,
            params: HerdingEnvParams {
                side: i.side.unwrap_or(p.side),
                n_sheep: i.n_sheep.unwrap_or(p.n_sheep),
                goal_radius: i.goal_radius.unwrap_or(p.goal_radius),
                t_max_decisions: i.t_max_decisions.unwrap_or(p.t_max_decisions),
                tau_max: i.tau_max.unwrap_or(p.tau_max),
            },
        }
    }
}

impl From<HerdingEnvConfig> for HerdingEnvInput {
    fn from(c: HerdingEnvConfig) -> Self {
        let p = c.params;
        HerdingEnvInput {
            preset: c.preset,
            side: Some(p.side),
            n_sheep: Some(p.n_sheep),
            goal_radius: Some(p.goal_radius),
            t_max_decisions: Some(p.t_max_decisions),
            tau_max: Some(p.tau_max),
        }
    }
}

/// The sheep and dog of Table 1: a preset (SPEC §1), fields overridable
/// (e.g. `sheep = { preset = "paper-literal" }`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(from = "SheepInput", into = "SheepInput")]
pub struct SheepConfig {
    /// The reading of Table 1 the fields start from.
    pub preset: SheepPreset,
    /// The resolved parameters.
    pub params: SheepParams,
}

/// The written form of [`SheepConfig`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct SheepInput {
    /// `"paper"` (default, reading B), `"paper-45-5"`, `"paper-044-5-5"` or
    /// `"paper-literal"` (SPEC §1; see `SheepPreset`).
    #[serde(default)]
    pub preset: SheepPreset,
    /// R_ππ: separation radius.
    pub r_separation: Option<f64>,
    /// R_πβ: the dog's influence range.
    pub r_dog: Option<f64>,
    /// R_Λ: attraction range.
    pub r_cohesion: Option<f64>,
    /// W_ππ: separation weight.
    pub w_separation: Option<f64>,
    /// W_πβ: dog-repulsion weight.
    pub w_dog: Option<f64>,
    /// W_Λ: cohesion weight.
    pub w_cohesion: Option<f64>,
    /// V_π: sheep speed.
    pub v_sheep: Option<f64>,
    /// V_β: dog speed.
    pub v_dog: Option<f64>,
    /// When a sheep moves: `"always"` (Eq. 2, default) or `"dog-in-range"` (Strömbom).
    pub respond: Option<Respond>,
    /// The `"dog-in-range"` detection range; 0 (default) means R_πβ.
    pub respond_range: Option<f64>,
}

impl From<SheepInput> for SheepConfig {
    fn from(i: SheepInput) -> Self {
        let p = SheepParams::preset(i.preset);
        SheepConfig {
            preset: i.preset,
            params: SheepParams {
                r_separation: i.r_separation.unwrap_or(p.r_separation),
                r_dog: i.r_dog.unwrap_or(p.r_dog),
                r_cohesion: i.r_cohesion.unwrap_or(p.r_cohesion),
                w_separation: i.w_separation.unwrap_or(p.w_separation),
                w_dog: i.w_dog.unwrap_or(p.w_dog),
                w_cohesion: i.w_cohesion.unwrap_or(p.w_cohesion),
                v_sheep: i.v_sheep.unwrap_or(p.v_sheep),
                v_dog: i.v_dog.unwrap_or(p.v_dog),
                respond: i.respond.unwrap_or(p.respond),
                respond_range: i.respond_range.unwrap_or(p.respond_range),
            },
        }
    }
}

impl From<SheepConfig> for SheepInput {
    fn from(c: SheepConfig) -> Self {
        let p = c.params;
        SheepInput {
            preset: c.preset,
            r_separation: Some(p.r_separation),
            r_dog: Some(p.r_dog),
            r_cohesion: Some(p.r_cohesion),
            w_separation: Some(p.w_separation),
            w_dog: Some(p.w_dog),
            w_cohesion: Some(p.w_cohesion),
            v_sheep: Some(p.v_sheep),
            v_dog: Some(p.v_dog),
            respond: Some(p.respond),
            respond_range: Some(p.respond_range),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_apply_and_the_resolved_form_round_trips() {
        let c: HerdingEnvConfig = toml::from_str("preset = \"simplified\"\nn_sheep = 7").unwrap();
        assert_eq!(c.params.n_sheep, 7);
        assert_eq!(c.params.side, 50.0);
        let written = toml::to_string(&c).unwrap();
        assert!(written.contains("side = 50.0"), "{written}");
        let back: HerdingEnvConfig = toml::from_str(&written).unwrap();
        assert_eq!(back, c);
        let s: SheepConfig = toml::from_str("preset = \"paper-literal\"").unwrap();
        assert_eq!(s.params.v_dog, 1.0);
    }
}
