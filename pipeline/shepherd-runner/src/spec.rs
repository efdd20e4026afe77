//! The experiment spec: one type tree, mirrored one-to-one by the TOML files in
//! `experiments/`. Unknown keys are errors at every depth. A stage's `params` table is
//! typed by its kind (see [`crate::stage::StageKind::Params`]); everything else is here.
//!
//! ```toml
//! experiment = "quick"            # artifacts/quick/
//! seed = 0                        # root of every random stream (default 0)
//!
//! [eval_sets.herding]             # a shared, seeded set of evaluation scenarios
//! scenarios = 20
//!
//! [[stage]]
//! name = "strombom"
//! kind = "strombom-eval"
//! grid.seeds = 3                  # or a list: [0, 4, 7]
//! grid.params."env.preset" = ["simplified", "main"]   # any parameter as an axis
//! params.eval_set = "herding"
//!
//! [[stage]]
//! name = "mode"
//! kind = "mode-train"
//! grid = { seeds = 15, conditions = ["curriculum", "non-curriculum"] }
//! [[stage.inputs]]                # the top 3 curriculum push policies by success
//! name = "push_policy"
//! from = "push-eval"
//! condition = "curriculum"
//! rank_by = "evaluation.success"
//! top = 3
//! ```

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;

/// A whole experiment file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSpec {
    /// The experiment's name; its artifacts live in `<artifacts>/<experiment>/`.
    /// Letters, digits, `-` and `_` only.
    pub experiment: String,
    /// Free text for readers of the file and of `expand`.
    #[serde(default)]
    pub description: String,
    /// Root seed: every random stream of the experiment derives from (seed, experiment, …).
    #[serde(default)]
    pub seed: u64,
    /// Parameters every stage takes unless it sets them itself (e.g. `sheep = { preset =
    /// "paper-45-5" }` or `eval_set = "herding"`): each top-level key goes to the stages
    /// whose kind has that parameter, merged key by key into tables the stage sets in part.
    /// Resolved `config.toml` files show the merged values, so a cell's config hash does
    /// not depend on where a value was written.
    #[serde(default)]
    pub defaults: toml::Table,
    /// Named evaluation sets, shared by every cell that names them (docs/model.md §8: paired
    /// comparisons on one fixed set of scenarios).
    #[serde(default)]
    pub eval_sets: BTreeMap<String, EvalSetSpec>,
    /// The stages, in any order: `needs` and `inputs` define the dependency graph.
    #[serde(default, rename = "stage")]
    pub stages: Vec<StageSpec>,
    /// How `shepherd slurm` submits the experiment (flags override each key).
    #[serde(default)]
    pub slurm: SlurmSpec,
}

/// `[slurm]`: the `#SBATCH` settings of every stage's job array.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SlurmSpec {
    /// `--partition`.
    #[serde(default, deserialize_with = "sbatch_word")]
    pub partition: Option<String>,
    /// `--time` (Slurm's formats: `M`, `M:S`, `H:M:S`, `D-H`, `D-H:M`, `D-H:M:S`); also the
    /// claims' lease, so a task killed on a node that died is taken over after it.
    #[serde(default, deserialize_with = "sbatch_word")]
    pub time: Option<String>,
    /// `--cpus-per-task`, and each task's `--jobs`.
    pub cpus_per_task: Option<u32>,
    /// `--account`.
    #[serde(default, deserialize_with = "sbatch_word")]
    pub account: Option<String>,
    /// At most this many tasks of one array at once (`--array=…%K`).
    pub max_parallel: Option<u32>,
    /// Further `#SBATCH` lines, e.g. `"--mem=4G"`.
    #[serde(default, deserialize_with = "sbatch_options")]
    pub extra: Vec<String>,
}

/// A `[slurm]` value that goes into an `#SBATCH` line as one word: refused, with the
/// reason, when it is not one ([`crate::slurm::sbatch_word_error`]).
fn sbatch_word<'de, D: Deserializer<'de>>(d: D) -> Result<Option<String>, D::Error> {
    let value = Option::<String>::deserialize(d)?;
    match value.as_deref().and_then(crate::slurm::sbatch_word_error) {
        Some(why) => Err(de::Error::custom(why)),
        None => Ok(value),
    }
}

/// `[slurm] extra`: each a whole `#SBATCH` option ([`crate::slurm::sbatch_option_error`]).
fn sbatch_options<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<String>, D::Error> {
    let lines = Vec::<String>::deserialize(d)?;
    match lines
        .iter()
        .find_map(|l| crate::slurm::sbatch_option_error(l))
    {
        Some(why) => Err(de::Error::custom(why)),
        None => Ok(lines),
    }
}

/// A shared set of evaluation scenarios: scenario `i` has the seed
/// `derive_indexed(derive_seed(experiment root, "eval-set/<name>"), i)`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EvalSetSpec {
    /// How many scenarios (at least 1).
    pub scenarios: u32,
}

/// One stage: a kind of work, expanded over its grid into cells.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StageSpec {
    /// The stage's name, unique in the experiment; its artifacts live in `<experiment>/<name>/`.
    pub name: String,
    /// The stage kind (a module under `stages/`), e.g. `"strombom-eval"`.
    pub kind: String,
    /// Stages that must be complete before this one starts (stages named in `inputs` are
    /// needed implicitly).
    #[serde(default)]
    pub needs: Vec<String>,
    /// Cells of upstream stages this stage reads, chosen by rule.
    #[serde(default)]
    pub inputs: Vec<InputRule>,
    /// The axes the stage is expanded over.
    #[serde(default)]
    pub grid: GridSpec,
    /// The kind's parameters; every field has a default in the kind's module.
    #[serde(default)]
    pub params: toml::Table,
}

/// The grid axes of a stage; the cells are their product.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Replicates: a count `n` (seeds 0…n−1) or an explicit list. Absent: one cell.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seeds: Option<Seeds>,
    /// Training conditions; only for kinds that take one.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub conditions: Vec<Condition>,
    /// Any parameter as an axis: a dotted key path into `params` → the list of its values,
    /// e.g. `"sheep.preset" = ["paper", "paper-literal"]`.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub params: toml::Table,
}

/// The replicate axis: seeds by count or by list.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Seeds {
    /// Seeds 0, 1, …, n−1.
    Count(u64),
    /// These seeds.
    List(Vec<u64>),
}

impl Seeds {
    /// The seeds in order.
    pub fn values(&self) -> Vec<u64> {
        match self {
            Seeds::Count(n) => (0..*n).collect(),
            Seeds::List(v) => v.clone(),
        }
    }
}

impl<'de> Deserialize<'de> for Seeds {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct SeedsVisitor;
        impl<'de> Visitor<'de> for SeedsVisitor {
            type Value = Seeds;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number of seeds (≥ 1) or a list of non-negative seeds")
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Seeds, E> {
                match u64::try_from(v) {
                    Ok(n) if n >= 1 => Ok(Seeds::Count(n)),
                    _ => Err(E::invalid_value(de::Unexpected::Signed(v), &self)),
                }
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Seeds, E> {
                if v >= 1 {
                    Ok(Seeds::Count(v))
                } else {
                    Err(E::invalid_value(de::Unexpected::Unsigned(v), &self))
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Seeds, A::Error> {
                let mut seeds = Vec::new();
                while let Some(seed) = seq.next_element::<u64>()? {
                    seeds.push(seed);
                }
                if seeds.is_empty() {
                    return Err(de::Error::invalid_length(0, &self));
                }
                Ok(Seeds::List(seeds))
            }
        }
        deserializer.deserialize_any(SeedsVisitor)
    }
}

/// The training condition of docs/model.md §2–3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Condition {
    /// With the curriculum (Algorithm 1 for push; simplified → main for mode selection).
    Curriculum,
    /// Without it.
    NonCurriculum,
}

impl Condition {
    /// The name as written in specs and cell ids.
    pub fn as_str(self) -> &'static str {
        match self {
            Condition::Curriculum => "curriculum",
            Condition::NonCurriculum => "non-curriculum",
        }
    }
}

/// Which upstream cells a stage reads.
///
/// Without `each`, every cell of the stage gets the selected cells as the input `name`
/// (ranked, best first, when `rank_by` is given). With `each = true`, the stage has one
/// cell per selected upstream cell (inheriting its id and axes), and that cell is its input;
/// a `grid.params` axis the upstream cell also has is matched, not crossed (the cell takes
/// the upstream value, e.g. an evaluation its training cell's `options.drive_offset`).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InputRule {
    /// The name the stage kind reads the input by.
    pub name: String,
    /// The upstream stage.
    pub from: String,
    /// One cell of this stage per selected upstream cell.
    #[serde(default)]
    pub each: bool,
    /// Only upstream cells of this condition.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub condition: Option<Condition>,
    /// Rank the upstream cells by the mean of a column of one of their tables:
    /// `"<table>.<column>"`, e.g. `"evaluation.success"` (booleans count as 0/1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank_by: Option<String>,
    /// Which end of the ranking is best.
    #[serde(default)]
    pub order: RankOrder,
    /// Ties of `rank_by` are broken by the lowest mean of this `"<table>.<column>"` (e.g.
    /// `"evaluation.length"`: fewer mean steps), then by plan order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub then_by: Option<String>,
    /// Keep only the best `top` cells (requires `rank_by`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top: Option<usize>,
}

/// Which end of a ranking is best.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RankOrder {
    /// The highest mean first (success rates).
    #[default]
    Highest,
    /// The lowest mean first (episode lengths).
    Lowest,
}
