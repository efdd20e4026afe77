//! Config types for the simulator's parameter sets: a named preset (Table 1, Table 3) with
//! any field overridable. The resolved form writes every field out, so a cell's
//! `config.toml` shows the values that ran, not just the preset's name.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use shepherd_sim::herding::{HerdingEnvParams, HerdingPreset};
use shepherd_sim::params::{NeighbourCount, Respond, SheepModel, SheepParams, SheepPreset};
use shepherd_sim::start::StartLayout;
use shepherd_sim::ParamError;

use crate::stages::param_errors::prefixed;

/// The shepherding environment: a row of Table 3, fields overridable
/// (e.g. `env = { preset = "main", n_sheep = 30 }`), the side, goal and budget optionally
/// following N by a rule (e.g. `env = { n_sheep = 500, side_rule = "constant-density" }`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(try_from = "HerdingEnvInput", into = "HerdingEnvInput")]
pub struct HerdingEnvConfig {
    /// The Table 3 row the fields start from.
    pub preset: HerdingPreset,
    /// The resolved parameters.
    pub params: HerdingEnvParams,
}

impl Default for HerdingEnvConfig {
    fn default() -> Self {
        HerdingEnvConfig::from_preset(HerdingPreset::Main)
    }
}

impl HerdingEnvConfig {
    /// Checks the resolved parameters, then that a groups start splits into exactly its
    /// `groups` clusters under `sheep`'s R_Λ (an error names the key under `prefix`), then
    /// that `sheep`'s model can move this env's N sheep (`sheep.n_nearest`).
    pub fn validate_with(&self, prefix: &str, sheep: &SheepConfig) -> Result<(), ParamError> {
        self.params
            .validate()
            .and_then(|()| self.params.start.check_clusters(sheep.params.r_cohesion))
            .map_err(|e| prefixed(prefix, e))?;
        sheep.params.validate_flock(self.params.n_sheep)
    }

    /// A row of Table 3 as it stands.
    pub fn from_preset(preset: HerdingPreset) -> Self {
        HerdingEnvConfig {
            preset,
            params: HerdingEnvParams::preset(preset),
        }
    }
}

/// The written form of [`HerdingEnvConfig`]: the preset, then optional overrides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HerdingEnvInput {
    /// `"simplified"` or `"main"` (Table 3): the env's values, each overridable below.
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
    /// How L follows N when `side` is not given: `"fixed"` (default: the preset's L) or
    /// `"constant-density"` (L = L₀·√(N/N₀), the preset's L₀ and N₀: 200·√(N/50) for
    /// `main`).
    pub side_rule: Option<SideRule>,
    /// How R_G follows N when `goal_radius` is not given: `"fixed"` (default: the preset's
    /// R_G) or `"sqrt-5n"` (R_G = √(5N), which Table 3's 2.2, 8.7 and 15.8 at N = 1, 15, 50
    /// follow).
    pub goal_rule: Option<GoalRule>,
    /// How T_max follows L when `t_max_decisions` is not given: `"fixed"` (default: the
    /// preset's), `"with-side"` (T_max = round(T₀·L/L₀): the dog's walk across the field
    /// grows with L) or `"per-group"` (T_max = k·T₀ for a flock starting as `groups = k`:
    /// the budget of k paper tasks done one after another, so each group keeps the paper's
    /// slack).
    pub budget_rule: Option<BudgetRule>,
    /// Where the flock starts: `"square"` (default: the paper's square of side L/2),
    /// `"groups"` (`groups` separated squares, see `group_side`, `group_gap`) or
    /// `"scattered"` (every sheep uniform over the field). `groups = 1` is the paper's
    /// square itself (one group), so a grid axis over `groups` keeps the paper's world as
    /// its k = 1 control.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<StartKind>,
    /// k: the number of groups (`start = "groups"`; at least 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub groups: Option<u32>,
    /// A group's side (`start = "groups"`; default 30: its diagonal, 42.4, is shorter than
    /// reading B's R_Λ = 55, so a group starts as one cluster).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group_side: Option<f64>,
    /// The least distance between two groups, in x or in y (`start = "groups"`; default 60,
    /// at least reading B's R_Λ = 55, so no two groups start as one cluster).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group_gap: Option<f64>,
}

/// The start layouts by name (see [`HerdingEnvInput::start`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum StartKind {
    /// The paper's square (the default).
    Square,
    /// `groups` separated squares.
    Groups,
    /// Uniform over the field.
    Scattered,
}

/// [`HerdingEnvInput::group_side`]'s default.
pub const DEFAULT_GROUP_SIDE: f64 = 30.0;
/// [`HerdingEnvInput::group_gap`]'s default.
pub const DEFAULT_GROUP_GAP: f64 = 60.0;

/// How the field's side follows the number of sheep (see [`HerdingEnvInput::side_rule`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SideRule {
    #[default]
    Fixed,
    ConstantDensity,
}

/// How the goal radius follows the number of sheep (see [`HerdingEnvInput::goal_rule`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum GoalRule {
    #[default]
    Fixed,
    #[serde(rename = "sqrt-5n")]
    Sqrt5N,
}

/// How the decision budget follows the field's side (see [`HerdingEnvInput::budget_rule`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum BudgetRule {
    #[default]
    Fixed,
    WithSide,
    PerGroup,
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
            side_rule: None,
            goal_rule: None,
            budget_rule: None,
            start: None,
            groups: None,
            group_side: None,
            group_gap: None,
        }
    }
}

/// The start layout the keys `start`, `groups`, `group_side` and `group_gap` describe.
fn start_layout(i: &HerdingEnvInput) -> Result<StartLayout, String> {
    let kind = i.start.unwrap_or(StartKind::Square);
    if kind != StartKind::Groups {
        for (key, given) in [
            ("groups", i.groups.is_some()),
            ("group_side", i.group_side.is_some()),
            ("group_gap", i.group_gap.is_some()),
        ] {
            if given {
                return Err(format!(
                    "`{key}` describes the groups layout: give it with start = \"groups\""
                ));
            }
        }
    }
    Ok(match kind {
        StartKind::Square => StartLayout::Square,
        StartKind::Scattered => StartLayout::Scattered,
        StartKind::Groups => match i.groups {
            None => return Err("start = \"groups\" needs `groups` (k ≥ 1)".into()),
            Some(0) => return Err("groups = 0: must be at least 1".into()),
            // One group is the paper's square start.
            Some(1) => StartLayout::Square,
            Some(groups) => StartLayout::Groups {
                groups,
                group_side: i.group_side.unwrap_or(DEFAULT_GROUP_SIDE),
                group_gap: i.group_gap.unwrap_or(DEFAULT_GROUP_GAP),
            },
        },
    })
}

/// A rule and the explicit value it would compute, both given.
fn both(rule: &str, key: &str) -> String {
    format!("`{rule}` computes `{key}`: give one of them, not both")
}

impl TryFrom<HerdingEnvInput> for HerdingEnvConfig {
    type Error = String;

    /// Fills in the preset's values, then applies the rules (side from N, goal from N,
    /// budget from the side). The resolved values are checked later by
    /// `HerdingEnvParams::validate`; here only what a rule cannot compute is refused.
    fn try_from(i: HerdingEnvInput) -> Result<Self, String> {
        let p = HerdingEnvParams::preset(i.preset);
        let start = start_layout(&i)?;
        let n_sheep = i.n_sheep.unwrap_or(p.n_sheep);
        let rule_needs_sheep =
            i.side_rule == Some(SideRule::ConstantDensity) || i.goal_rule == Some(GoalRule::Sqrt5N);
        if n_sheep == 0 && rule_needs_sheep {
            return Err("n_sheep = 0: must be at least 1".into());
        }
        let side = match (i.side, i.side_rule.unwrap_or_default()) {
            (Some(_), SideRule::ConstantDensity) => return Err(both("side_rule", "side")),
            (Some(side), SideRule::Fixed) => side,
            (None, SideRule::Fixed) => p.side,
            (None, SideRule::ConstantDensity) => {
                p.side * (n_sheep as f64 / p.n_sheep as f64).sqrt()
            }
        };
        let goal_radius = match (i.goal_radius, i.goal_rule.unwrap_or_default()) {
            (Some(_), GoalRule::Sqrt5N) => return Err(both("goal_rule", "goal_radius")),
            (Some(r), GoalRule::Fixed) => r,
            (None, GoalRule::Fixed) => p.goal_radius,
            (None, GoalRule::Sqrt5N) => (5.0 * n_sheep as f64).sqrt(),
        };
        let t_max_decisions = match (i.t_max_decisions, i.budget_rule.unwrap_or_default()) {
            (Some(_), BudgetRule::WithSide | BudgetRule::PerGroup) => {
                return Err(both("budget_rule", "t_max_decisions"))
            }
            (Some(t), BudgetRule::Fixed) => t,
            (None, BudgetRule::PerGroup) => p.t_max_decisions.saturating_mul(start.groups()),
            (None, BudgetRule::Fixed) => p.t_max_decisions,
            (None, BudgetRule::WithSide) => {
                let scaled = (f64::from(p.t_max_decisions) * side / p.side).round();
                if !(scaled.is_finite() && scaled >= 1.0 && scaled <= f64::from(u32::MAX)) {
                    return Err(format!(
                        "budget_rule = \"with-side\" gives T_max = {scaled} decisions at \
                         side = {side}: must be at least 1"
                    ));
                }
                scaled as u32
            }
        };
        Ok(HerdingEnvConfig {
            preset: i.preset,
            params: HerdingEnvParams {
                side,
                n_sheep,
                goal_radius,
                t_max_decisions,
                tau_max: i.tau_max.unwrap_or(p.tau_max),
                start,
            },
        })
    }
}

impl From<HerdingEnvConfig> for HerdingEnvInput {
    fn from(c: HerdingEnvConfig) -> Self {
        let p = c.params;
        let (start, groups, group_side, group_gap) = match p.start {
            // The paper's start is not written, so a resolved configuration that does not
            // use the option is the one it was before the option existed.
            StartLayout::Square => (None, None, None, None),
            StartLayout::Scattered => (Some(StartKind::Scattered), None, None, None),
            StartLayout::Groups {
                groups,
                group_side,
                group_gap,
            } => (
                Some(StartKind::Groups),
                Some(groups),
                Some(group_side),
                Some(group_gap),
            ),
        };
        HerdingEnvInput {
            preset: c.preset,
            side: Some(p.side),
            n_sheep: Some(p.n_sheep),
            goal_radius: Some(p.goal_radius),
            t_max_decisions: Some(p.t_max_decisions),
            tau_max: Some(p.tau_max),
            // The resolved form holds the values the rules computed.
            side_rule: None,
            goal_rule: None,
            budget_rule: None,
            start,
            groups,
            group_side,
            group_gap,
        }
    }
}

/// The sheep and dog of Table 1: a preset (docs/model.md, Table 1), fields overridable
/// (e.g. `sheep = { preset = "paper-literal" }`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default, JsonSchema)]
#[serde(try_from = "SheepInput", into = "SheepInput")]
pub struct SheepConfig {
    /// The reading of Table 1 the fields start from (Eq. 2's sheep; with
    /// `model = "strombom-2014"` the fields start from Strömbom's Table 1 and this is unused).
    pub preset: SheepPreset,
    /// The resolved parameters.
    pub params: SheepParams,
}

/// The written form of [`SheepConfig`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SheepInput {
    /// `"paper"` (default, reading B), `"paper-45-5"`, `"paper-044-5-5"` or
    /// `"paper-literal"` (docs/model.md, Table 1): readings of Eq. 2's parameters, so
    /// not with `model = "strombom-2014"`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preset: Option<SheepPreset>,
    /// Which model moves the sheep: `"eq2"` (default: Hussein et al.'s Eq. 2) or
    /// `"strombom-2014"` (Strömbom et al.'s agents, docs/model.md §9: the fields below then
    /// start from Strömbom's Table 1, r_a as R_ππ, r_s = 65 as R_πβ, ρ_a, ρ_s, c as the
    /// weights, δ, δ_s as the speeds, R_Λ = 55 the clusters' radius). Herding kinds only:
    /// the push kinds refuse it (their one sheep has no neighbour).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schemars(extend("default" = "eq2"))]
    pub model: Option<SheepModel>,
    /// With `model = "strombom-2014"` (and then required): n, the nearest neighbours an
    /// agent is attracted to, 1 ≤ n ≤ N − 1, or `"all"` (N − 1 in each env, so one table
    /// serves the simplified and the main env).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub n_nearest: Option<NeighbourCount>,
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

impl TryFrom<SheepInput> for SheepConfig {
    type Error = String;

    fn try_from(i: SheepInput) -> Result<Self, String> {
        let model = i.model.unwrap_or_default();
        let p = match (model, i.preset) {
            (SheepModel::Eq2, _) if i.n_nearest.is_some() => {
                return Err(
                    "sheep.n_nearest applies only with sheep.model = \"strombom-2014\" \
                            (Eq. 2's sheep attract within R_Λ, not to their nearest neighbours)"
                        .to_string(),
                )
            }
            (SheepModel::Eq2, preset) => SheepParams::preset(preset.unwrap_or_default()),
            (SheepModel::Strombom2014, None) => {
                let n = i.n_nearest.ok_or(
                    "sheep.n_nearest is required with sheep.model = \"strombom-2014\" \
                     (the nearest neighbours an agent is attracted to, 1 <= n <= N - 1)",
                )?;
                SheepParams::strombom_2014(n)
            }
            (SheepModel::Strombom2014, Some(preset)) => {
                return Err(format!(
                    "sheep.preset = {:?} is a reading of Eq. 2's Table 1 and does not apply \
                     with sheep.model = \"strombom-2014\" (whose values are Strömbom's Table 1; \
                     override single fields instead)",
                    preset.name()
                ))
            }
        };
        Ok(SheepConfig {
            preset: i.preset.unwrap_or_default(),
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
                model,
                n_nearest: i.n_nearest.unwrap_or(p.n_nearest),
            },
        })
    }
}

impl From<SheepConfig> for SheepInput {
    fn from(c: SheepConfig) -> Self {
        let p = c.params;
        // The Eq. 2 model writes what it always wrote (so its cells keep their hashes).
        let strombom = p.model == SheepModel::Strombom2014;
        SheepInput {
            preset: (!strombom).then_some(c.preset),
            model: strombom.then_some(p.model),
            n_nearest: strombom.then_some(p.n_nearest),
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

    #[test]
    fn the_strombom_2014_model_starts_from_its_table_1_and_round_trips() {
        let s: SheepConfig =
            toml::from_str("model = \"strombom-2014\"\nn_nearest = \"all\"").unwrap();
        let p = s.params;
        assert_eq!(p.model, SheepModel::Strombom2014);
        assert_eq!(p.n_nearest, NeighbourCount::All);
        assert_eq!((p.r_separation, p.r_dog, p.r_cohesion), (2.0, 65.0, 55.0));
        let written = toml::to_string(&s).unwrap();
        assert!(written.contains("model = \"strombom-2014\""), "{written}");
        assert!(written.contains("n_nearest = \"all\"") && !written.contains("preset"));
        assert_eq!(toml::from_str::<SheepConfig>(&written).unwrap(), s);
        let n: SheepConfig =
            toml::from_str("model = \"strombom-2014\"\nn_nearest = 12\nr_dog = 45.0").unwrap();
        assert_eq!(
            (n.params.n_nearest, n.params.r_dog),
            (NeighbourCount::Count(12), 45.0)
        );
        // Eq. 2's written form is what it always was (its cells keep their hashes).
        let eq2 = toml::to_string(&SheepConfig::default()).unwrap();
        assert!(eq2.starts_with("preset = \"paper\"\n"), "{eq2}");
        assert!(
            !eq2.contains("model") && !eq2.contains("n_nearest"),
            "{eq2}"
        );
    }

    #[test]
    fn the_rules_scale_side_goal_and_budget_with_n() {
        let rules = "side_rule = \"constant-density\"\ngoal_rule = \"sqrt-5n\"\nbudget_rule = \"with-side\"";
        let at = |n: usize| -> HerdingEnvParams {
            let c: HerdingEnvConfig = toml::from_str(&format!("n_sheep = {n}\n{rules}")).unwrap();
            c.params
        };
        // N = 50 is the main row itself (R_G = √250 = 15.81 against Table 3's 15.8).
        let p = at(50);
        assert_eq!((p.side, p.t_max_decisions), (200.0, 350));
        assert!((p.goal_radius - 15.8).abs() < 0.02);
        let p = at(200);
        assert_eq!((p.side, p.t_max_decisions), (400.0, 700));
        assert!((p.goal_radius - 1000f64.sqrt()).abs() < 1e-12);
        let p = at(10);
        assert!((p.side - 200.0 * 0.2f64.sqrt()).abs() < 1e-12);
        assert_eq!(p.t_max_decisions, (350.0 * 0.2f64.sqrt()).round() as u32);
        // Fixed side: only the goal follows N; the resolved form holds the numbers.
        let c: HerdingEnvConfig =
            toml::from_str("n_sheep = 500\ngoal_rule = \"sqrt-5n\"\nbudget_rule = \"with-side\"")
                .unwrap();
        assert_eq!(
            (
                c.params.side,
                c.params.goal_radius,
                c.params.t_max_decisions
            ),
            (200.0, 50.0, 350)
        );
        let written = toml::to_string(&c).unwrap();
        assert!(!written.contains("rule"), "{written}");
        assert_eq!(toml::from_str::<HerdingEnvConfig>(&written).unwrap(), c);
    }

    #[test]
    fn a_rule_and_its_value_together_are_refused() {
        for (text, rule) in [
            (
                "side = 100.0\nside_rule = \"constant-density\"",
                "side_rule",
            ),
            ("goal_radius = 5.0\ngoal_rule = \"sqrt-5n\"", "goal_rule"),
            (
                "t_max_decisions = 5\nbudget_rule = \"with-side\"",
                "budget_rule",
            ),
            ("n_sheep = 0\nside_rule = \"constant-density\"", "n_sheep"),
        ] {
            let e = toml::from_str::<HerdingEnvConfig>(text)
                .unwrap_err()
                .to_string();
            assert!(e.contains(rule), "{text}: {e}");
        }
    }

    #[test]
    fn a_groups_start_resolves_with_its_budget_and_one_group_is_the_paper_s_square() {
        let at = |k: u32| -> HerdingEnvConfig {
            toml::from_str(&format!(
                "start = \"groups\"\ngroups = {k}\nbudget_rule = \"per-group\""
            ))
            .unwrap()
        };
        assert_eq!(at(1), HerdingEnvConfig::default());
        let written = toml::to_string(&at(1)).unwrap();
        assert!(
            !written.contains("start") && !written.contains("group"),
            "{written}"
        );
        let c = at(3);
        assert_eq!(c.params.t_max_decisions, 3 * 350);
        assert_eq!(
            c.params.start,
            StartLayout::Groups {
                groups: 3,
                group_side: DEFAULT_GROUP_SIDE,
                group_gap: DEFAULT_GROUP_GAP
            }
        );
        let written = toml::to_string(&c).unwrap();
        assert!(written.contains("start = \"groups\"") && written.contains("groups = 3"));
        assert_eq!(toml::from_str::<HerdingEnvConfig>(&written).unwrap(), c);
        let scattered: HerdingEnvConfig = toml::from_str("start = \"scattered\"").unwrap();
        let written = toml::to_string(&scattered).unwrap();
        assert_eq!(
            toml::from_str::<HerdingEnvConfig>(&written).unwrap(),
            scattered
        );
    }
}
