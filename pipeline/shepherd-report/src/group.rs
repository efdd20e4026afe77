//! The groups a result belongs to, with the order and colour they keep in every table and
//! figure. A group is (who, variant):
//!
//! - *who* produced it: the curriculum or non-curriculum learner (the `condition` axis), a
//!   fixed reference selector of `selector-eval` (its `selector` axis), or the Strömbom dog;
//! - the *variant*: the cell's parameter axes other than `condition`, `seed` and the
//!   axes that name who (`policy`, `selector`) or the env of a Strömbom cell (`env`,
//!   `env.preset`), plus the stage's name when the experiment has more than one stage of
//!   that kind for that who (push-ablations' three `push-eval` stages are three variants).
//!
//! An experiment without parameter axes and with one stage per kind has empty variants
//! only, and its groups are curriculum, non-curriculum and Strömbom.
//!
//! (Over 500 lines with its tests, which pin the ordering and matching rules every table
//! relies on; the code itself is about 360.)

use std::collections::{BTreeMap, BTreeSet};

use crate::contract::{PUSH_STROMBOM, SELECTOR_EVAL, STROMBOM_EVAL};
use crate::input::CellInput;
use crate::world::World;

/// Who produced a result.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Who {
    Curriculum,
    NonCurriculum,
    /// A condition value the report does not know, kept under its own name.
    Other(String),
    /// A fixed reference selector of `selector-eval` (`drive-only`, `collect-only`,
    /// `uniform`), docs/model.md §3.
    Selector(String),
    /// The rule-based dog of Strömbom et al. (2014), docs/model.md §5.
    Strombom,
}

impl Who {
    /// The name a reader sees.
    pub fn label(&self) -> String {
        match self {
            Who::Curriculum => "curriculum".to_string(),
            Who::NonCurriculum => "non-curriculum".to_string(),
            Who::Strombom => "Strömbom".to_string(),
            Who::Selector(name) | Who::Other(name) => name.clone(),
        }
    }

    /// Report order of the classes: learned, then reference selectors, then Strömbom.
    fn class(&self) -> u8 {
        match self {
            Who::Curriculum | Who::NonCurriculum | Who::Other(_) => 0,
            Who::Selector(_) => 1,
            Who::Strombom => 2,
        }
    }
}

/// The parameter axes (and, where needed, the stage) that set a group's runs apart.
/// Variants sort by stage, then axis by axis: numbers by value, `actions` with `sample`
/// (the paper's) before `greedy`, `sheep.preset` in docs/model.md §1's order of readings (A, B, C),
/// other text alphabetically.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
pub struct Variant {
    /// The stage's name, when the experiment has several stages of this kind for this who.
    pub stage: Option<String>,
    /// Parameter axes, sorted by key.
    pub axes: Vec<(String, String)>,
}

impl Variant {
    /// No stage, no axis: the only variant of an experiment without parameter axes.
    pub const NONE: Variant = Variant {
        stage: None,
        axes: Vec::new(),
    };

    pub fn is_empty(&self) -> bool {
        self.stage.is_none() && self.axes.is_empty()
    }

    /// The value of a parameter axis, if the variant has it.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.axes
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// `stage · key=value · key=value` (empty for [`Variant::NONE`]).
    pub fn label(&self) -> String {
        self.stage
            .iter()
            .cloned()
            .chain(self.axes.iter().map(|(k, v)| format!("{k}={v}")))
            .collect::<Vec<_>>()
            .join(" · ")
    }

    /// The value of an axis, or the default the simulator takes without it
    /// ([`AXIS_DEFAULTS`]).
    pub fn get_or_default(&self, key: &str) -> Option<&str> {
        self.get(key).or_else(|| {
            AXIS_DEFAULTS
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| *v)
        })
    }

    /// The variant without the given axes.
    pub fn without(&self, keys: &[&str]) -> Variant {
        Variant {
            stage: self.stage.clone(),
            axes: self
                .axes
                .iter()
                .filter(|(k, _)| !keys.contains(&k.as_str()))
                .cloned()
                .collect(),
        }
    }
}

/// What the simulator and the mode crate take for an axis a cell does not set (docs/model.md §1
/// and §3): the `paper` reading of Table 1, sheep that always respond, no drive offset,
/// sampled modes.
pub const AXIS_DEFAULTS: [(&str, &str); 4] = [
    ("sheep.preset", "paper"),
    ("sheep.respond", "always"),
    ("options.drive_offset", "0"),
    ("actions", "sample"),
];

/// Axis values as the same setting: equal text, or equal numbers (`0` and `0.0`).
pub fn same_value(a: &str, b: &str) -> bool {
    a == b || matches!((a.parse::<f64>(), b.parse::<f64>()), (Ok(x), Ok(y)) if x == y)
}

impl Ord for Variant {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        fn key<'a>(k: &'a str, v: &'a str) -> (&'a str, u8, f64, &'a str) {
            let rank = match (k, v) {
                ("actions", "sample") | ("sheep.preset", "paper-45-5") => 0,
                ("actions", "greedy") | ("sheep.preset", "paper") => 1,
                ("sheep.preset", "paper-044-5-5") => 2,
                _ => 3,
            };
            (k, rank, v.parse().unwrap_or(f64::NAN), v)
        }
        let keys = |v: &'_ Variant| -> Vec<(String, u8, f64, String)> {
            v.axes
                .iter()
                .map(|(k, x)| {
                    let (k, r, n, x) = key(k, x);
                    (k.to_string(), r, n, x.to_string())
                })
                .collect()
        };
        self.stage.cmp(&other.stage).then_with(|| {
            let (a, b) = (keys(self), keys(other));
            for (x, y) in a.iter().zip(&b) {
                let order =
                    x.0.cmp(&y.0)
                        .then(x.1.cmp(&y.1))
                        .then(x.2.total_cmp(&y.2))
                        .then_with(|| x.3.cmp(&y.3));
                if order.is_ne() {
                    return order;
                }
            }
            a.len().cmp(&b.len())
        })
    }
}

impl PartialOrd for Variant {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// Who and which variant.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Group {
    pub who: Who,
    pub variant: Variant,
    /// The main env of an evaluation ([`World`]); `None` for training cells and the
    /// Strömbom dog's simplified env.
    pub world: Option<World>,
}

impl Ord for Group {
    /// Learned groups first, variant by variant (curriculum before non-curriculum within
    /// one), then the reference selectors, then the Strömbom dog.
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        (self.who.class(), &self.variant, self.world, &self.who).cmp(&(
            other.who.class(),
            &other.variant,
            other.world,
            &other.who,
        ))
    }
}

impl PartialOrd for Group {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// Axes that never make a variant.
const NOT_VARIANT: [&str; 2] = ["condition", "seed"];

impl Group {
    pub const CURRICULUM: Group = Group::plain(Who::Curriculum);
    pub const NON_CURRICULUM: Group = Group::plain(Who::NonCurriculum);
    pub const STROMBOM: Group = Group::plain(Who::Strombom);

    /// A group without a variant.
    pub const fn plain(who: Who) -> Group {
        Group {
            who,
            variant: Variant::NONE,
            world: None,
        }
    }

    /// Who produced a cell's results: the Strömbom dog (`strombom-eval`, `push-strombom`),
    /// a reference selector (`selector-eval`, its `selector` axis), else the
    /// learner of its `condition` axis.
    pub fn who_of(cell: &CellInput) -> Who {
        if cell.kind == STROMBOM_EVAL || cell.kind == PUSH_STROMBOM {
            return Who::Strombom;
        }
        if cell.kind == SELECTOR_EVAL {
            let name = cell
                .axes
                .get("selector")
                .or_else(|| cell.config_summary.get("selector"))
                .cloned()
                .unwrap_or_else(|| "(no selector axis)".to_string());
            return Who::Selector(name);
        }
        match cell.axes.get("condition").map(String::as_str) {
            Some("curriculum") => Who::Curriculum,
            Some("non-curriculum") => Who::NonCurriculum,
            Some(other) => Who::Other(other.to_string()),
            None => Who::Other("(no condition axis)".to_string()),
        }
    }

    /// A cell's group; `with_stage` puts the stage's name into the variant (see
    /// [`Grouping`]).
    pub fn of_cell(cell: &CellInput, with_stage: bool) -> Group {
        let who = Self::who_of(cell);
        let skip = |k: &str| {
            NOT_VARIANT.contains(&k)
                || (matches!(who, Who::Selector(_)) && k == "selector")
                || (who == Who::Strombom && (k == "env" || k == "env.preset"))
        };
        let axes = cell
            .axes
            .iter()
            .filter(|(k, _)| !skip(k))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        Group {
            who,
            variant: Variant {
                stage: with_stage.then(|| cell.stage.clone()),
                axes,
            },
            world: World::of(cell),
        }
    }

    /// The name a reader sees: `curriculum`, or `curriculum · actions=sample ·
    /// options.drive_offset=0.0` for a variant.
    pub fn label(&self) -> String {
        if self.variant.is_empty() {
            self.who.label()
        } else {
            format!("{} · {}", self.who.label(), self.variant.label())
        }
    }

    /// RGB colour of who produced it, the same in every figure (Okabe–Ito palette,
    /// colour-blind safe); figures lighten it per variant ([`crate::figures::shade`]).
    pub fn colour(&self) -> (u8, u8, u8) {
        match &self.who {
            Who::Curriculum => (0, 114, 178),
            Who::NonCurriculum => (213, 94, 0),
            Who::Strombom => (0, 158, 115),
            Who::Selector(name) => match name.as_str() {
                "drive-only" => (70, 70, 70),
                "collect-only" => (204, 121, 167),
                "uniform" => (230, 159, 0),
                _ => (150, 150, 60),
            },
            Who::Other(_) => (120, 120, 120),
        }
    }

    /// Whether two groups' results may be set side by side: they agree on every axis that
    /// applies to both (an axis one lacks taking its default, [`AXIS_DEFAULTS`]; an axis
    /// without a default compared only where both have it). The stage is not compared. So
    /// a learned group meets the Strömbom dog of its own Table 1 reading, and a reference
    /// selector of its own drive offset; `actions` applies to learners only, `options.*`
    /// to learners and selectors, not to the Strömbom dog. Two groups of different
    /// worlds ([`World`]: N and L of the main env) never meet.
    pub fn meets(&self, other: &Group) -> bool {
        if let (Some(a), Some(b)) = (self.world, other.world) {
            if a != b {
                return false;
            }
        }
        fn applies(who: &Who, key: &str) -> bool {
            if key == "actions" {
                who.class() == 0
            } else if key.starts_with("options.") {
                who.class() <= 1
            } else {
                true
            }
        }
        self.variant
            .axes
            .iter()
            .chain(&other.variant.axes)
            .filter(|(k, _)| applies(&self.who, k) && applies(&other.who, k))
            .all(|(k, _)| {
                match (
                    self.variant.get_or_default(k),
                    other.variant.get_or_default(k),
                ) {
                    (Some(a), Some(b)) => same_value(a, b),
                    _ => true,
                }
            })
    }

    /// A learner of either condition (not a fixed selector, not the Strömbom dog).
    pub fn is_learned(&self) -> bool {
        self.who.class() == 0
    }
}

/// Which kinds carry the stage's name in their variants: those with more than one stage
/// for the same class of who (learned, selector, Strömbom), counted over every cell of the
/// experiment, missing ones included, so labels do not change as cells complete.
#[derive(Debug, Default)]
pub struct Grouping {
    stages: BTreeMap<(String, u8), BTreeSet<String>>,
}

impl Grouping {
    pub fn of(cells: &[CellInput]) -> Self {
        let mut stages: BTreeMap<(String, u8), BTreeSet<String>> = BTreeMap::new();
        for c in cells {
            stages
                .entry((c.kind.clone(), Group::who_of(c).class()))
                .or_default()
                .insert(c.stage.clone());
        }
        Self { stages }
    }

    /// The group of one cell.
    pub fn group(&self, cell: &CellInput) -> Group {
        let key = (cell.kind.clone(), Group::who_of(cell).class());
        let several = self.stages.get(&key).is_some_and(|s| s.len() > 1);
        Group::of_cell(cell, several)
    }
}

/// Colours of the two modes in Fig 4 (distinct from the group colours).
pub const COLLECT_COLOUR: (u8, u8, u8) = (204, 121, 167);
pub const DRIVE_COLOUR: (u8, u8, u8) = (86, 180, 233);

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(stage: &str, kind: &str, axes: &[(&str, &str)]) -> CellInput {
        CellInput {
            stage: stage.into(),
            kind: kind.into(),
            axes: axes
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
            ..CellInput::default()
        }
    }

    #[test]
    fn parameter_axes_make_variants_and_condition_seed_do_not() {
        let c = cell(
            "mode-eval",
            "mode-eval",
            &[
                ("condition", "curriculum"),
                ("seed", "3"),
                ("actions", "sample"),
                ("options.drive_offset", "0.0"),
            ],
        );
        let g = Grouping::of(std::slice::from_ref(&c)).group(&c);
        assert_eq!(g.who, Who::Curriculum);
        assert_eq!(
            g.label(),
            "curriculum · actions=sample · options.drive_offset=0.0"
        );
    }

    #[test]
    fn several_stages_of_a_kind_are_variants_but_the_strombom_reference_is_not_one() {
        let cells = [
            cell(
                "push-eval-frame",
                "push-eval",
                &[("condition", "curriculum")],
            ),
            cell(
                "push-eval-raw-eq3",
                "push-eval",
                &[("condition", "curriculum")],
            ),
            cell("push-strombom", PUSH_STROMBOM, &[]),
        ];
        let grouping = Grouping::of(&cells);
        let labels: Vec<String> = cells.iter().map(|c| grouping.group(c).label()).collect();
        assert_eq!(
            labels,
            [
                "curriculum · push-eval-frame",
                "curriculum · push-eval-raw-eq3",
                "Strömbom"
            ]
        );
    }

    #[test]
    fn strombom_env_and_selector_name_are_who_and_env_not_variants() {
        let s = cell(
            "strombom",
            STROMBOM_EVAL,
            &[("env.preset", "main"), ("sheep.preset", "paper-45-5")],
        );
        let g = Group::of_cell(&s, false);
        assert_eq!(g.label(), "Strömbom · sheep.preset=paper-45-5");
        let d = cell(
            "ref",
            SELECTOR_EVAL,
            &[("selector", "drive-only"), ("options.drive_offset", "0.2")],
        );
        let g = Group::of_cell(&d, false);
        assert_eq!(g.who, Who::Selector("drive-only".into()));
        assert_eq!(g.label(), "drive-only · options.drive_offset=0.2");
    }

    #[test]
    fn groups_sort_learned_by_variant_then_selectors_then_strombom() {
        let v = |a: &str| Variant {
            stage: None,
            axes: vec![("actions".into(), a.into())],
        };
        let mut groups = [
            Group::STROMBOM,
            Group {
                who: Who::Selector("drive-only".into()),
                variant: Variant::NONE,
                world: None,
            },
            Group {
                who: Who::NonCurriculum,
                variant: v("greedy"),
                world: None,
            },
            Group {
                who: Who::Curriculum,
                variant: v("sample"),
                world: None,
            },
            Group {
                who: Who::Curriculum,
                variant: v("greedy"),
                world: None,
            },
        ];
        groups.sort();
        let labels: Vec<String> = groups.iter().map(Group::label).collect();
        assert_eq!(
            labels,
            [
                "curriculum · actions=sample",
                "curriculum · actions=greedy",
                "non-curriculum · actions=greedy",
                "drive-only",
                "Strömbom"
            ]
        );
    }

    #[test]
    fn groups_meet_on_the_axes_that_apply_to_both() {
        let group = |who: Who, axes: &[(&str, &str)]| Group {
            who,
            variant: Variant {
                stage: None,
                axes: axes
                    .iter()
                    .map(|(k, v)| (k.to_string(), v.to_string()))
                    .collect(),
            },
            world: None,
        };
        let learned = group(
            Who::Curriculum,
            &[
                ("actions", "greedy"),
                ("options.drive_offset", "0.0"),
                ("sheep.preset", "paper"),
            ],
        );
        let strombom = |axes: &[(&str, &str)]| group(Who::Strombom, axes);
        assert!(learned.meets(&strombom(&[("sheep.preset", "paper")])));
        assert!(
            learned.meets(&strombom(&[])),
            "paper is the default reading"
        );
        assert!(!learned.meets(&strombom(&[("sheep.preset", "paper-45-5")])));
        assert!(
            !learned.meets(&strombom(&[("sheep.respond", "dog-in-range")])),
            "a missing axis takes its default"
        );
        let selector = |offset: &str| {
            group(
                Who::Selector("drive-only".into()),
                &[("options.drive_offset", offset)],
            )
        };
        assert!(
            learned.meets(&selector("0")),
            "actions do not apply to selectors"
        );
        assert!(!learned.meets(&selector("0.2")));
        let improved = group(Who::Curriculum, &[("options.drive_offset", "0.2")]);
        assert!(
            improved.meets(&strombom(&[])),
            "options do not apply to Strömbom"
        );
        assert!(!improved.meets(&group(Who::Selector("uniform".into()), &[])));
    }
}
