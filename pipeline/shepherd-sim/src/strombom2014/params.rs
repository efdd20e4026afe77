//! Table 1 of Strömbom et al. (2014) and the readings of the points its record leaves open
//! (docs/model.md §9). Every default of an open point was chosen, with the reason in its
//! doc comment, before any success rate of this model had been computed.

use crate::error::{non_negative, positive, ParamError};
use serde::{Deserialize, Serialize};

/// Which set of Table 1 values to start from.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Strombom2014Preset {
    /// Table 1 as transcribed by several independent sources, r_s = 65 (the default:
    /// it is the value the sources agree on; 45 is reported for the figure by hearsay only).
    #[default]
    Table1,
    /// Table 1 with r_s = 45, the value the success-map figure is said to use.
    Fig3Rs45,
}

/// When the flock counts as herded to the target (open in the record).
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SuccessCriterion {
    /// The agents' centre of mass within `success_radius` of the target (the default:
    /// agents repel within r_a = 2, so 150 of them need about 150·r_a² = 600 square units,
    /// more than the 314 of a disc of radius 10, and the every-agent reading would make
    /// the paper's large-N successes impossible).
    #[default]
    CentreOfMass,
    /// Every agent within `success_radius` of the target.
    EveryAgent,
}

/// The direction of a grazing agent's step (open in the record).
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum GrazingStep {
    /// A uniformly random direction (the default: it is the common reading of the public
    /// reimplementations, and grazing is described as random movement).
    #[default]
    RandomDirection,
    /// The agent's previous heading with noise, `unit(h·Ĥ + e·ε̂)`.
    Inertial,
}

/// Whether agents beyond r_s repel each other (open in the record).
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum GrazingRepulsion {
    /// Every step: an agent with others within r_a steps δ along `unit(ρ_a·R̂^a + g)`,
    /// `g` its grazing direction when it grazes this step and 0 otherwise (the default: the
    /// text says repulsion acts "regardless of distance to the shepherd").
    #[default]
    Always,
    /// Only on a grazing step: it goes along `unit(g + ρ_a·R̂^a)`.
    WhenGrazing,
    /// Never: a grazing step goes along `g` alone.
    Off,
}

/// The heading an agent carries into its next reacting step after standing still (open).
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum StandingHeading {
    /// The heading of its last move (the default: H is the agent's state, updated only
    /// when the agent computes a new heading, and a stand computes none).
    #[default]
    Keep,
    /// None: standing clears the heading, so the next reacting step has no inertia.
    Clear,
}

/// Who moves first in a step (open in the record).
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum UpdateOrder {
    /// The shepherd decides and moves from the agents at t, then the agents update
    /// synchronously from their positions at t and its new position (the default: it is
    /// the order of Strömbom's later code, the one source that states an order, and of
    /// this project's Eq. 2 world, so the two sheep models differ in the agent rule alone).
    #[default]
    ShepherdFirst,
    /// The agents update synchronously against the shepherd at t, then the shepherd
    /// decides and moves from their new positions.
    AgentsFirst,
}

/// Strömbom et al. (2014)'s agents, shepherd, world and episode: Table 1 and the open
/// readings. Keys are named `strombom_2014.<field>` in errors.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Strombom2014Params {
    /// N: the number of agents (at least 2).
    pub n_agents: usize,
    /// n: the number of nearest neighbours an agent is attracted to, 1 ≤ n ≤ N − 1.
    pub n_nearest: usize,
    /// r_a: agent–agent interaction distance (repulsion range; f(N) = r_a·N^(2/3)).
    pub r_a: f64,
    /// r_s: shepherd detection distance; agents farther from the shepherd graze.
    pub r_s: f64,
    /// ρ_a: weight of the repulsion from agents within r_a.
    pub rho_a: f64,
    /// c: weight of the attraction to the LCM of the n nearest neighbours.
    pub c: f64,
    /// ρ_s: weight of the repulsion from the shepherd.
    pub rho_s: f64,
    /// h: weight of the previous heading (inertia).
    pub h: f64,
    /// e: weight of the angular noise, for agents and the shepherd.
    pub e: f64,
    /// δ: an agent's step length.
    pub delta: f64,
    /// δ_s: the shepherd's step length.
    pub delta_s: f64,
    /// p: the probability that a grazing agent moves in a step, in [0, 1].
    pub p_graze: f64,
    /// L: side of the initial field (agents start in its upper-right quarter, the shepherd
    /// in its lower-left one, the target at its corner, the origin). No walls.
    pub field_side: f64,
    /// The distance to the target within which the flock counts as herded.
    pub success_radius: f64,
    /// The time limit in steps.
    pub max_steps: u32,
    /// What must be within `success_radius`: `"centre-of-mass"` or `"every-agent"`.
    pub success: SuccessCriterion,
    /// A grazing step's direction: `"random-direction"` or `"inertial"`.
    pub grazing_step: GrazingStep,
    /// Repulsion beyond r_s: `"always"`, `"when-grazing"` or `"off"`.
    pub grazing_repulsion: GrazingRepulsion,
    /// The heading kept after standing: `"keep"` or `"clear"`.
    pub standing_heading: StandingHeading,
    /// `"shepherd-first"` or `"agents-first"`.
    pub update_order: UpdateOrder,
}

impl Strombom2014Params {
    /// Table 1 (or its figure reading) for N agents attracted to n neighbours; the world,
    /// the time limit and the open readings at their defaults.
    pub fn preset(preset: Strombom2014Preset, n_agents: usize, n_nearest: usize) -> Self {
        let r_s = match preset {
            Strombom2014Preset::Table1 => 65.0,
            Strombom2014Preset::Fig3Rs45 => 45.0,
        };
        Strombom2014Params {
            n_agents,
            n_nearest,
            r_a: 2.0,
            r_s,
            rho_a: 2.0,
            c: 1.05,
            rho_s: 1.0,
            h: 0.5,
            e: 0.3,
            delta: 1.0,
            delta_s: 1.5,
            p_graze: 0.05,
            field_side: 150.0,
            success_radius: 10.0,
            max_steps: 8_000,
            success: SuccessCriterion::default(),
            grazing_step: GrazingStep::default(),
            grazing_repulsion: GrazingRepulsion::default(),
            standing_heading: StandingHeading::default(),
            update_order: UpdateOrder::default(),
        }
    }

    /// Rejects what cannot describe a world, naming the key.
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.n_agents < 2 {
            return Err(ParamError::new(
                "strombom_2014.n_agents",
                self.n_agents,
                "must be at least 2 (an agent needs a neighbour)",
            ));
        }
        if self.n_nearest < 1 || self.n_nearest >= self.n_agents {
            return Err(ParamError::new(
                "strombom_2014.n_nearest",
                self.n_nearest,
                format!("must satisfy 1 <= n <= N - 1 = {}", self.n_agents - 1),
            ));
        }
        positive("strombom_2014.r_a", self.r_a)?;
        positive("strombom_2014.r_s", self.r_s)?;
        non_negative("strombom_2014.rho_a", self.rho_a)?;
        non_negative("strombom_2014.c", self.c)?;
        non_negative("strombom_2014.rho_s", self.rho_s)?;
        non_negative("strombom_2014.h", self.h)?;
        non_negative("strombom_2014.e", self.e)?;
        positive("strombom_2014.delta", self.delta)?;
        positive("strombom_2014.delta_s", self.delta_s)?;
        if !(0.0..=1.0).contains(&self.p_graze) {
            return Err(ParamError::new(
                "strombom_2014.p_graze",
                self.p_graze,
                "must be a probability in [0, 1]",
            ));
        }
        positive("strombom_2014.field_side", self.field_side)?;
        positive("strombom_2014.success_radius", self.success_radius)?;
        if self.max_steps == 0 {
            return Err(ParamError::new(
                "strombom_2014.max_steps",
                0,
                "must be at least 1",
            ));
        }
        Ok(())
    }

    /// f(N) = r_a·N^(2/3): the largest distance from the centre of mass at which every
    /// agent counts as collected.
    pub fn collected_radius(&self) -> f64 {
        self.r_a * (self.n_agents as f64).powf(2.0 / 3.0)
    }
}

/// Table 1 with N = 46, n = 45, the flock of the paper's distance study.
impl Default for Strombom2014Params {
    fn default() -> Self {
        Strombom2014Params::preset(Strombom2014Preset::Table1, 46, 45)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused(p: Strombom2014Params) -> String {
        p.validate().unwrap_err().parameter
    }

    #[test]
    fn the_presets_are_table_1() {
        let p = Strombom2014Params::preset(Strombom2014Preset::Table1, 50, 49);
        p.validate().unwrap();
        assert_eq!(
            [p.r_a, p.r_s, p.rho_a, p.c, p.rho_s, p.h, p.e, p.delta, p.delta_s, p.p_graze],
            [2.0, 65.0, 2.0, 1.05, 1.0, 0.5, 0.3, 1.0, 1.5, 0.05]
        );
        assert_eq!((p.field_side, p.max_steps), (150.0, 8_000));
        let f = Strombom2014Params::preset(Strombom2014Preset::Fig3Rs45, 50, 49);
        assert_eq!(f.r_s, 45.0);
        assert!((p.collected_radius() - 2.0 * 50f64.powf(2.0 / 3.0)).abs() < 1e-12);
    }

    #[test]
    fn bad_values_name_the_key() {
        let ok = Strombom2014Params::default();
        let with = |f: fn(&mut Strombom2014Params)| {
            let mut p = ok;
            f(&mut p);
            refused(p)
        };
        assert_eq!(with(|p| p.n_nearest = 0), "strombom_2014.n_nearest");
        assert_eq!(with(|p| p.n_nearest = 46), "strombom_2014.n_nearest");
        assert_eq!(with(|p| p.n_agents = 1), "strombom_2014.n_agents");
        assert_eq!(with(|p| p.r_s = 0.0), "strombom_2014.r_s");
        assert_eq!(with(|p| p.r_s = -3.0), "strombom_2014.r_s");
        assert_eq!(with(|p| p.r_a = f64::NAN), "strombom_2014.r_a");
        assert_eq!(with(|p| p.c = -1.0), "strombom_2014.c");
        assert_eq!(with(|p| p.e = f64::INFINITY), "strombom_2014.e");
        assert_eq!(with(|p| p.delta_s = 0.0), "strombom_2014.delta_s");
        assert_eq!(with(|p| p.p_graze = 1.5), "strombom_2014.p_graze");
        assert_eq!(with(|p| p.p_graze = f64::NAN), "strombom_2014.p_graze");
        assert_eq!(with(|p| p.max_steps = 0), "strombom_2014.max_steps");
        let e = with(|p| p.n_nearest = 46);
        assert!(e.contains("n_nearest"));
        let msg = Strombom2014Params {
            n_nearest: 46,
            ..ok
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(msg.contains("N - 1 = 45"), "{msg}");
    }
}
