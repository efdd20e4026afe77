//! Table 1: the sheep and sheepdog parameters, with its readings (docs/model.md, Table 1).

use crate::error::{non_negative, positive, ParamError};
use crate::geometry::Vec2;
use crate::strombom2014::{Strombom2014Params, Strombom2014Preset};
use serde::{Deserialize, Serialize};

/// Which reading of Table 1 to use (docs/model.md, Table 1). The extraction prints the
/// row's first three values as the digits `0.4455`; the presets name the three ways to
/// split them. Every preset takes the weights and speeds in Strömbom's order (separation
/// outweighs cohesion, the dog is faster than the sheep) but `paper-literal`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SheepPreset {
    /// Reading B, `0.4 4 55` (the default): the dog is felt within
    /// R_πβ = 4 and sheep attract within R_Λ = 55. Algorithm 1 then starts the dog just
    /// outside R_πβ (`D⁰_aβ = R_πβ + d₀` = 5) and the main env is solvable in the paper's
    /// order of task time.
    #[default]
    Paper,
    /// Reading A, `0.4 45 5`: R_πβ = 45, R_Λ = 5 (this project's earlier default,
    /// then called `paper`).
    #[serde(rename = "paper-45-5")]
    Paper45_5,
    /// Reading C, `0.44 5 5`: R_ππ = 0.44, R_πβ = 5, R_Λ = 5.
    #[serde(rename = "paper-044-5-5")]
    Paper044_5_5,
    /// Reading B with the weights and speeds in the header's order: the dog (1.0) slower
    /// than the sheep (1.5) and cohesion outweighing separation.
    PaperLiteral,
}

impl SheepPreset {
    /// Every preset by its configuration name.
    pub const ALL: [(SheepPreset, &'static str); 4] = [
        (SheepPreset::Paper, "paper"),
        (SheepPreset::Paper45_5, "paper-45-5"),
        (SheepPreset::Paper044_5_5, "paper-044-5-5"),
        (SheepPreset::PaperLiteral, "paper-literal"),
    ];

    /// The configuration name.
    pub fn name(self) -> &'static str {
        SheepPreset::ALL
            .iter()
            .find(|(p, _)| *p == self)
            .map(|(_, n)| *n)
            .expect("every preset is listed")
    }

    /// The preset called `name`; a retired name is refused with the preset
    /// that now holds its values.
    pub fn from_name(name: &str) -> Result<SheepPreset, String> {
        if let Some((p, _)) = SheepPreset::ALL.iter().find(|(_, n)| *n == name) {
            return Ok(*p);
        }
        let known: Vec<&str> = SheepPreset::ALL.iter().map(|(_, n)| *n).collect();
        Err(match name {
            "paper-4-55" => "the sheep preset \"paper-4-55\" was renamed: reading B \
                             (R_πβ = 4, R_Λ = 55) is now the default preset \"paper\" \
                             (docs/model.md, Table 1); the old \"paper\" (R_πβ = 45, R_Λ = 5) is \"paper-45-5\""
                .to_string(),
            _ => format!(
                "unknown sheep preset {name:?}; expected one of: {}",
                known.join(", ")
            ),
        })
    }
}

impl<'de> Deserialize<'de> for SheepPreset {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        SheepPreset::from_name(&name).map_err(serde::de::Error::custom)
    }
}

/// The schema of the preset's written form: one of its names.
#[cfg(feature = "schema")]
impl schemars::JsonSchema for SheepPreset {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "SheepPreset".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        let names: Vec<&str> = SheepPreset::ALL.iter().map(|(_, n)| *n).collect();
        schemars::json_schema!({
            "description": "A reading of Table 1 (docs/model.md, Table 1).",
            "type": "string",
            "enum": names,
        })
    }
}

/// When a sheep moves (docs/model.md, Eq. 2, "When sheep respond").
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Respond {
    /// Eq. 2 as written: cohesion and separation act at every step (the default).
    #[default]
    Always,
    /// As in Strömbom's model: a sheep moves only while the dog is within range
    /// ([`SheepParams::respond_range`], R_πβ when 0).
    DogInRange,
}

/// Which model moves the sheep (docs/model.md §1 and §9).
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum SheepModel {
    /// Hussein et al.'s Eq. 2 (the default).
    #[default]
    #[serde(rename = "eq2")]
    Eq2,
    /// Strömbom et al. (2014)'s agents: attraction to the centre of the n nearest
    /// neighbours, inertia, angular noise, a fixed step, grazing beyond the dog's range
    /// ([`crate::strombom2014::agents`]), in this world's walled field.
    #[serde(rename = "strombom-2014")]
    Strombom2014,
}

impl SheepModel {
    /// Whether this is the default model (the written configuration then omits it).
    pub fn is_eq2(&self) -> bool {
        *self == SheepModel::Eq2
    }
}

/// How many nearest neighbours one of Strömbom's agents is attracted to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NeighbourCount {
    /// n, the same in every env (written as the integer).
    Count(usize),
    /// n = N − 1 in each env, every other agent (written `"all"`): one sheep table then
    /// serves the simplified and the main env.
    #[default]
    All,
}

impl NeighbourCount {
    /// Whether this is the default, `"all"`.
    pub fn is_all(&self) -> bool {
        *self == NeighbourCount::All
    }

    /// n for a flock of `n_sheep`.
    pub fn of(self, n_sheep: usize) -> usize {
        match self {
            NeighbourCount::Count(n) => n,
            NeighbourCount::All => n_sheep.saturating_sub(1),
        }
    }
}

impl Serialize for NeighbourCount {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            NeighbourCount::Count(n) => serializer.serialize_u64(*n as u64),
            NeighbourCount::All => serializer.serialize_str("all"),
        }
    }
}

impl<'de> Deserialize<'de> for NeighbourCount {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = NeighbourCount;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a neighbour count n >= 1 or \"all\" (n = N - 1)")
            }
            fn visit_u64<E: serde::de::Error>(self, n: u64) -> Result<NeighbourCount, E> {
                usize::try_from(n)
                    .map(NeighbourCount::Count)
                    .map_err(|_| E::custom(format!("{n} is too large")))
            }
            fn visit_i64<E: serde::de::Error>(self, n: i64) -> Result<NeighbourCount, E> {
                u64::try_from(n)
                    .map_err(|_| E::custom(format!("{n} is negative; expected n >= 1 or \"all\"")))
                    .and_then(|n| self.visit_u64(n))
            }
            fn visit_str<E: serde::de::Error>(self, s: &str) -> Result<NeighbourCount, E> {
                match s {
                    "all" => Ok(NeighbourCount::All),
                    _ => Err(E::custom(format!(
                        "unknown neighbour count {s:?}; expected an integer n >= 1 or \"all\""
                    ))),
                }
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

/// The schema of the written form: an integer or `"all"`.
#[cfg(feature = "schema")]
impl schemars::JsonSchema for NeighbourCount {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "NeighbourCount".into()
    }

    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "description": "n >= 1, or \"all\" for n = N - 1 in each env.",
            "anyOf": [{ "type": "integer", "minimum": 1 }, { "const": "all" }],
        })
    }
}

/// Sheep (Eq. 2) and dog parameters of Table 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SheepParams {
    /// R_ππ: separation radius; sheep closer than this push apart.
    pub r_separation: f64,
    /// R_πβ: the dog's influence range; sheep closer than this flee the dog.
    pub r_dog: f64,
    /// R_Λ: attraction range; neighbours closer than this attract (and define clusters).
    pub r_cohesion: f64,
    /// W_ππ: weight of the separation force.
    pub w_separation: f64,
    /// W_πβ: weight of the dog-repulsion force.
    pub w_dog: f64,
    /// W_Λ: weight of the cohesion force.
    pub w_cohesion: f64,
    /// V_π: maximum sheep speed per step.
    pub v_sheep: f64,
    /// V_β: maximum dog speed per step.
    pub v_dog: f64,
    /// When a sheep moves: `"always"` (Eq. 2 as written) or `"dog-in-range"`.
    #[serde(default)]
    pub respond: Respond,
    /// With `respond = "dog-in-range"`: the dog's detection range; 0 means R_πβ.
    #[serde(default)]
    pub respond_range: f64,
    /// Which model moves the sheep: `"eq2"` (the default) or `"strombom-2014"`, whose
    /// agents read the fields above as Strömbom's Table 1 ([`SheepParams::strombom_2014`]).
    #[serde(default, skip_serializing_if = "SheepModel::is_eq2")]
    pub model: SheepModel,
    /// With `model = "strombom-2014"`: n, the nearest neighbours an agent is attracted
    /// to, 1 ≤ n ≤ N − 1, or `"all"` (N − 1 in each env).
    #[serde(default, skip_serializing_if = "NeighbourCount::is_all")]
    pub n_nearest: NeighbourCount,
}

impl SheepParams {
    pub fn preset(preset: SheepPreset) -> Self {
        match preset {
            SheepPreset::Paper => SheepParams {
                r_separation: 0.4,
                r_dog: 4.0,
                r_cohesion: 55.0,
                w_separation: 2.0,
                w_dog: 1.0,
                w_cohesion: 1.05,
                v_sheep: 1.0,
                v_dog: 1.5,
                respond: Respond::Always,
                respond_range: 0.0,
                model: SheepModel::Eq2,
                n_nearest: NeighbourCount::All,
            },
            SheepPreset::Paper45_5 => SheepParams {
                r_dog: 45.0,
                r_cohesion: 5.0,
                ..SheepParams::preset(SheepPreset::Paper)
            },
            SheepPreset::Paper044_5_5 => SheepParams {
                r_separation: 0.44,
                r_dog: 5.0,
                r_cohesion: 5.0,
                ..SheepParams::preset(SheepPreset::Paper)
            },
            SheepPreset::PaperLiteral => SheepParams {
                w_separation: 1.05,
                w_cohesion: 2.0,
                v_sheep: 1.5,
                v_dog: 1.0,
                ..SheepParams::preset(SheepPreset::Paper)
            },
        }
    }

    /// Strömbom et al. (2014)'s Table 1 in this table's fields, agents attracted to their
    /// `n_nearest` nearest neighbours (docs/model.md §9): r_a = 2 as R_ππ, r_s = 65 as
    /// R_πβ, ρ_a = 2, ρ_s = 1 and c = 1.05 as W_ππ, W_πβ and W_Λ, δ = 1 and δ_s = 1.5 as
    /// V_π and V_β. R_Λ, which Strömbom's topological attraction does not use, keeps
    /// reading B's 55 as the radius of the clusters (Eq. 5, the options), so a selector's
    /// state means what it means over Eq. 2 sheep.
    pub fn strombom_2014(n_nearest: NeighbourCount) -> Self {
        SheepParams {
            r_separation: 2.0,
            r_dog: 65.0,
            w_separation: 2.0,
            w_dog: 1.0,
            w_cohesion: 1.05,
            v_sheep: 1.0,
            v_dog: 1.5,
            model: SheepModel::Strombom2014,
            n_nearest,
            ..SheepParams::preset(SheepPreset::Paper)
        }
    }

    /// The agent parameters of `model = "strombom-2014"` for a flock of `n_agents`: the
    /// fields as [`SheepParams::strombom_2014`] maps them; h = 0.5, e = 0.3, p = 0.05 and
    /// the open readings at their defaults ([`Strombom2014Params::preset`]).
    pub fn agent_params(&self, n_agents: usize) -> Strombom2014Params {
        Strombom2014Params {
            r_a: self.r_separation,
            r_s: self.r_dog,
            rho_a: self.w_separation,
            rho_s: self.w_dog,
            c: self.w_cohesion,
            delta: self.v_sheep,
            delta_s: self.v_dog,
            ..Strombom2014Params::preset(
                Strombom2014Preset::Table1,
                n_agents,
                self.n_nearest.of(n_agents),
            )
        }
    }

    /// [`SheepParams::validate`], and what the model needs of a flock of `n_sheep`: with
    /// `model = "strombom-2014"`, 1 ≤ n ≤ N − 1, R_ππ, R_πβ > 0, and `respond` left at
    /// `"always"` (Strömbom's agents have their own rule for the dog's range: they graze
    /// beyond it).
    pub fn validate_flock(&self, n_sheep: usize) -> Result<(), ParamError> {
        self.validate()?;
        if self.model == SheepModel::Eq2 {
            return Ok(());
        }
        let n = self.n_nearest.of(n_sheep);
        if n < 1 || n >= n_sheep {
            return Err(ParamError::new(
                "sheep.n_nearest",
                n,
                format!(
                    "sheep.model = \"strombom-2014\" needs 1 <= n <= N - 1 = {} (N = {n_sheep} \
                     sheep: an agent needs a neighbour)",
                    n_sheep.saturating_sub(1)
                ),
            ));
        }
        if self.respond != Respond::Always || self.respond_range != 0.0 {
            return Err(ParamError::new(
                "sheep.respond",
                format!("{:?} within {}", self.respond, self.respond_range),
                "applies to Eq. 2's sheep only: with sheep.model = \"strombom-2014\" agents \
                 farther than R_πβ from the dog graze",
            ));
        }
        positive("sheep.r_separation", self.r_separation)?;
        positive("sheep.r_dog", self.r_dog)
    }

    /// Rejects negative radii and weights and non-positive speeds, naming the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        non_negative("sheep.r_separation", self.r_separation)?;
        non_negative("sheep.r_dog", self.r_dog)?;
        non_negative("sheep.r_cohesion", self.r_cohesion)?;
        non_negative("sheep.w_separation", self.w_separation)?;
        non_negative("sheep.w_dog", self.w_dog)?;
        non_negative("sheep.w_cohesion", self.w_cohesion)?;
        positive("sheep.v_sheep", self.v_sheep)?;
        positive("sheep.v_dog", self.v_dog)?;
        non_negative("sheep.respond_range", self.respond_range)?;
        Ok(())
    }

    /// The distance below which the dog makes a sheep move, `None` when sheep always move:
    /// with `respond = "dog-in-range"`, [`SheepParams::respond_range`], or R_πβ when that
    /// is 0. The one statement of the rule; the vector motion path reads it too.
    pub fn detection_range(&self) -> Option<f64> {
        match self.respond {
            Respond::Always => None,
            Respond::DogInRange if self.respond_range > 0.0 => Some(self.respond_range),
            Respond::DogInRange => Some(self.r_dog),
        }
    }

    /// Whether a sheep at `sheep` moves this step, the dog standing at `dog`: the dog
    /// strictly within [`SheepParams::detection_range`].
    pub fn responds(&self, sheep: Vec2, dog: Vec2) -> bool {
        self.detection_range()
            .is_none_or(|range| (sheep - dog).norm() < range)
    }
}

impl Default for SheepParams {
    fn default() -> Self {
        SheepParams::preset(SheepPreset::Paper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_the_readings_of_spec_section_1() {
        let row = |p: SheepPreset| {
            let s = SheepParams::preset(p);
            s.validate().unwrap();
            [
                s.r_separation,
                s.r_dog,
                s.r_cohesion,
                s.w_separation,
                s.w_dog,
                s.w_cohesion,
                s.v_sheep,
                s.v_dog,
            ]
        };
        assert_eq!(
            row(SheepPreset::Paper),
            [0.4, 4.0, 55.0, 2.0, 1.0, 1.05, 1.0, 1.5]
        );
        assert_eq!(
            row(SheepPreset::Paper45_5),
            [0.4, 45.0, 5.0, 2.0, 1.0, 1.05, 1.0, 1.5]
        );
        assert_eq!(
            row(SheepPreset::Paper044_5_5),
            [0.44, 5.0, 5.0, 2.0, 1.0, 1.05, 1.0, 1.5]
        );
        assert_eq!(
            row(SheepPreset::PaperLiteral),
            [0.4, 4.0, 55.0, 1.05, 1.0, 2.0, 1.5, 1.0]
        );
        assert_eq!(SheepPreset::default(), SheepPreset::Paper);
        for (p, name) in SheepPreset::ALL {
            assert_eq!(SheepPreset::from_name(name), Ok(p));
            assert_eq!(p.name(), name);
        }
    }

    #[test]
    fn a_retired_preset_name_is_refused_naming_its_successor() {
        let e = SheepPreset::from_name("paper-4-55").unwrap_err();
        assert!(e.contains("\"paper\"") && e.contains("paper-45-5"), "{e}");
        let e = SheepPreset::from_name("papr").unwrap_err();
        assert!(e.contains("paper-044-5-5"), "{e}");
    }

    #[test]
    fn dog_in_range_gates_on_the_range_or_r_dog() {
        let mut p = SheepParams {
            respond: Respond::DogInRange,
            ..SheepParams::default()
        };
        let (sheep, dog) = (Vec2::new(0.0, 0.0), Vec2::new(3.0, 0.0));
        assert!(p.responds(sheep, dog));
        assert!(!p.responds(sheep, Vec2::new(5.0, 0.0)));
        p.respond_range = 6.0;
        assert!(p.responds(sheep, Vec2::new(5.0, 0.0)));
        assert!(SheepParams::default().responds(sheep, Vec2::new(500.0, 0.0)));
    }

    #[test]
    fn bad_values_name_the_parameter() {
        let p = SheepParams {
            v_sheep: 0.0,
            ..SheepParams::default()
        };
        let e = p.validate().unwrap_err();
        assert_eq!(e.parameter, "sheep.v_sheep");
        assert!(e.to_string().contains("sheep.v_sheep") && e.to_string().contains('0'));
        let p = SheepParams {
            r_cohesion: -1.0,
            ..SheepParams::default()
        };
        assert_eq!(p.validate().unwrap_err().parameter, "sheep.r_cohesion");
    }
}
