//! The stage-kind trait: what a kind of work (push training, evaluation, the Strömbom
//! baseline, a report) provides to the runner, and what the runner hands a running cell.
//!
//! A kind is one module under `stages/` implementing [`StageKind`] plus one line in
//! [`crate::stages::registry`]. The runner owns files, threads, seeds and progress; the
//! kind computes its outputs from its parameters and the [`CellRun`] it is given.

use crate::names::check_component;
use crate::progress::CellProgress;
use crate::spec::Condition;
use crate::tables;
use polars::prelude::DataFrame;
use serde::de::DeserializeOwned;
use serde::Serialize;
use shepherd_report::contract::TableSpec;
use shepherd_sim::streams::derive_indexed;
use shepherd_sim::ParamError;
use std::path::{Path, PathBuf};

/// A kind of stage.
pub trait StageKind: Send + Sync + 'static {
    /// The name written as `kind = "…"` in specs.
    const NAME: &'static str;
    /// Whether the kind's cells take a condition (`grid.conditions`, curriculum or not).
    const TAKES_CONDITION: bool = false;
    /// The names of the `[[stage.inputs]]` the kind reads; each is required.
    const INPUTS: &'static [&'static str] = &[];
    /// The kind's algorithm version: bump it with any change that alters the kind's
    /// results. It enters the config hash of the kind's cells and of every cell downstream
    /// of them, so `run` recomputes exactly those, saying why.
    const VERSION: u32 = 1;
    /// A scheduling hint: roughly the wall seconds one work unit
    /// ([`CellWork::episodes`]) of the kind takes, so that a fresh run starts its longest
    /// cells first. Only the order of cells depends on it, never a result.
    const SECONDS_PER_EPISODE: f64 = 1e-3;
    /// Whether the kind's cells run the simulator: then its results version
    /// (`shepherd_sim::RESULTS_VERSION`) enters the hash too.
    const SIMULATES: bool = true;
    /// Whether the kind reads or writes policy files: then their format version
    /// (`shepherd_learn::policy_bytes::FORMAT_VERSION`) enters the hash too.
    const POLICIES: bool = false;
    /// The `[stage.params]` table: `#[serde(deny_unknown_fields)]`, every default in the
    /// type's `Default` (or a `#[serde(default = …)]`), serialising every field, and every
    /// field documented: its JSON schema, doc comments included, is the kind's entry in the
    /// parameter reference ([`crate::parameters`]).
    type Params: Serialize + DeserializeOwned + schemars::JsonSchema + Send + Sync;

    /// Checks values beyond their types (ranges, consistency) and says what a cell will do.
    /// Errors name the field relative to `params` (e.g. `env.n_sheep`).
    fn plan(params: &Self::Params, ctx: &PlanContext<'_>) -> Result<CellWork, ParamError>;

    /// Computes one cell's outputs, writing them through `cell`.
    fn run(params: &Self::Params, cell: &CellRun<'_>) -> anyhow::Result<()>;
}

/// What a cell will do, known before it runs.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CellWork {
    /// Work units (episodes) for progress and ETA.
    pub episodes: u64,
    /// The eval sets the cell uses (each must be declared under `[eval_sets]`); their
    /// seeds become part of the cell's resolved config.
    pub eval_sets: Vec<String>,
}

/// What a kind may look up while planning a cell.
pub struct PlanContext<'a> {
    /// The experiment's eval sets.
    pub eval_sets: &'a [EvalSet],
    /// The cell's condition, if its stage has one (work may depend on it).
    pub condition: Option<Condition>,
}

impl PlanContext<'_> {
    /// The eval set `name`, or an error naming the field that referenced it.
    pub fn eval_set(&self, field: &str, name: &str) -> Result<&EvalSet, ParamError> {
        self.eval_sets
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| {
                let known: Vec<&str> = self.eval_sets.iter().map(|s| s.name.as_str()).collect();
                ParamError::new(
                    field,
                    format!("{name:?}"),
                    format!("no such eval set; declared: [{}]", known.join(", ")),
                )
            })
    }
}

/// A shared, seeded set of evaluation scenarios (docs/model.md §8).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalSet {
    /// Its name under `[eval_sets]`.
    pub name: String,
    /// How many scenarios.
    pub scenarios: u32,
    /// The set's seed, derived from the experiment root and the set's name (written as a
    /// string: TOML integers are signed 64-bit).
    #[serde(with = "seed_string")]
    pub seed: u64,
}

impl EvalSet {
    /// The seed of every scenario, in order: the same for every cell that uses the set.
    pub fn scenario_seeds(&self) -> Vec<u64> {
        (0..u64::from(self.scenarios))
            .map(|i| derive_indexed(self.seed, i))
            .collect()
    }
}

/// A complete upstream cell handed to a stage.
#[derive(Debug, Clone, PartialEq)]
pub struct InputCell {
    /// Its id, e.g. `push-eval/curriculum/seed-03`.
    pub id: String,
    /// Its stage.
    pub stage: String,
    /// Its artifact directory.
    pub dir: PathBuf,
    /// Its condition, if its stage has one.
    pub condition: Option<Condition>,
    /// The value it was ranked by (`rank_by`), if any.
    pub score: Option<f64>,
    /// Its own inputs, in the order its manifest lists them (e.g. an evaluation cell's
    /// trained policy).
    pub inputs: Vec<InputCell>,
}

impl InputCell {
    /// The path of one of its output files.
    pub fn file(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }
}

/// The inputs given to a cell: per input rule, its name and the chosen cells.
pub type GivenInputs = Vec<(String, Vec<InputCell>)>;

/// What a running cell is given.
pub struct CellRun<'a> {
    /// Its id.
    pub id: &'a str,
    /// Its config hash (as in its manifest).
    pub config_hash: &'a str,
    /// Its seed, derived from (experiment, stage, cell): the root of all its random streams.
    pub seed: u64,
    /// Its condition, if its stage takes one.
    pub condition: Option<Condition>,
    /// Its replicate (the `seeds` axis value, e.g. 3 for `seed-03`), if any: mode-selection
    /// run k uses the (k mod 3)-th push policy.
    pub replicate: Option<u64>,
    pub(crate) eval_sets: &'a [EvalSet],
    pub(crate) inputs: &'a GivenInputs,
    pub(crate) dir: &'a Path,
    pub(crate) progress: &'a CellProgress,
    /// The whole experiment and its artifact store, for a kind that reads across the
    /// experiment rather than through its inputs (the `report` stage); other kinds read
    /// upstream cells through [`CellRun::inputs`] only.
    pub(crate) plan: &'a crate::plan::Plan,
    pub(crate) store: &'a crate::store::Store,
}

impl CellRun<'_> {
    /// An eval set the kind named in [`CellWork::eval_sets`].
    pub fn eval_set(&self, name: &str) -> anyhow::Result<&EvalSet> {
        self.eval_sets
            .iter()
            .find(|s| s.name == name)
            .ok_or_else(|| anyhow::anyhow!("cell {} did not declare eval set {name:?}", self.id))
    }

    /// The cells selected for input `name`, best first when ranked.
    pub fn inputs(&self, name: &str) -> &[InputCell] {
        self.inputs
            .iter()
            .find(|(n, _)| n == name)
            .map_or(&[], |(_, cells)| cells.as_slice())
    }

    /// Reports `episodes` more work units done.
    pub fn advance(&self, episodes: u64) {
        self.progress.advance(episodes);
    }

    /// Writes `df` as the Parquet table `<table>.parquet` of this cell, after checking it
    /// against its contract (the report reads it by the same [`TableSpec`]).
    pub fn write_table(&self, spec: &TableSpec, df: &mut DataFrame) -> anyhow::Result<()> {
        spec.check(df).map_err(anyhow::Error::msg)?;
        let file = format!("{}.parquet", spec.table);
        self.write_with(&file, |w| tables::write_parquet(w, df))
    }

    /// Writes any other output file (a policy, a recording) through `write`: to a temporary
    /// name first, renamed when complete.
    pub fn write_with(
        &self,
        file: &str,
        write: impl FnOnce(&mut std::fs::File) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        check_component(file)?;
        anyhow::ensure!(
            file != "manifest.json" && file != "config.toml" && !file.ends_with(".tmp"),
            "{file:?} is reserved by the runner"
        );
        let mut failed = None;
        shepherd_files::write_file(self.dir, file, |f| {
            write(f).map_err(|e| {
                let message = format!("{e:#}");
                failed = Some(e);
                std::io::Error::other(message)
            })
        })
        .map_err(|io| match failed.take() {
            // The writer's own error, with the file named.
            Some(e) => e.context(format!("cannot write {}", self.dir.join(file).display())),
            None => io.into(),
        })
        .map(|_| ())
    }
}

/// The object-safe face of a [`StageKind`], as the registry holds it.
pub trait DynStageKind: Send + Sync {
    /// [`StageKind::NAME`].
    fn name(&self) -> &'static str;
    /// [`StageKind::TAKES_CONDITION`].
    fn takes_condition(&self) -> bool;
    /// [`StageKind::INPUTS`].
    fn inputs(&self) -> &'static [&'static str];
    /// [`StageKind::SECONDS_PER_EPISODE`].
    fn seconds_per_episode(&self) -> f64;
    /// The top-level keys of the kind's params (which `[defaults]` keys apply to it).
    fn param_keys(&self) -> &'static [&'static str];
    /// The JSON schema of [`StageKind::Params`], as deserialised: names, types, defaults
    /// and the doc comments.
    fn params_schema(&self) -> schemars::Schema;
    /// The code versions behind the kind's results: its own [`StageKind::VERSION`] under
    /// its name, the simulator's under `simulator` if it simulates, and the policy format
    /// under `policy-format` if it uses policies.
    fn code(&self) -> CodeVersions;
    /// Deserialises and checks `params`, returning them resolved (every field written) and
    /// the cell's work.
    fn resolve(
        &self,
        params: toml::Table,
        ctx: &PlanContext<'_>,
    ) -> Result<(toml::Table, CellWork), ParamFailure>;
    /// Runs a cell from its resolved params.
    fn run(&self, params: &toml::Table, cell: &CellRun<'_>) -> anyhow::Result<()>;
}

/// Code versions by name (a stage kind's, `policy-format`): a cell's `[code]` table.
pub type CodeVersions = std::collections::BTreeMap<String, u32>;

/// The name of the simulator's results version in [`CodeVersions`].
pub const SIMULATOR: &str = "simulator";

/// The name of the policy format's version in [`CodeVersions`].
pub const POLICY_FORMAT: &str = "policy-format";

/// Why a stage's params were refused: the field (relative to `params`) and the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamFailure {
    /// Dotted field path relative to `params`, `""` for the table itself.
    pub field: Vec<crate::source::Segment>,
    /// What is wrong.
    pub message: String,
}

/// Adapts a [`StageKind`] to [`DynStageKind`].
pub struct Registered<K>(std::marker::PhantomData<K>);

impl<K> Registered<K> {
    /// The registry entry of `K`.
    pub const fn new() -> Self {
        Registered(std::marker::PhantomData)
    }
}

impl<K> Default for Registered<K> {
    fn default() -> Self {
        Self::new()
    }
}

impl<K: StageKind> DynStageKind for Registered<K> {
    fn name(&self) -> &'static str {
        K::NAME
    }

    fn takes_condition(&self) -> bool {
        K::TAKES_CONDITION
    }

    fn inputs(&self) -> &'static [&'static str] {
        K::INPUTS
    }

    fn seconds_per_episode(&self) -> f64 {
        K::SECONDS_PER_EPISODE
    }

    fn param_keys(&self) -> &'static [&'static str] {
        serde_aux::serde_introspection::serde_introspect::<K::Params>()
    }

    fn params_schema(&self) -> schemars::Schema {
        schemars::schema_for!(K::Params)
    }

    fn code(&self) -> CodeVersions {
        let mut code = CodeVersions::new();
        code.insert(K::NAME.to_string(), K::VERSION);
        if K::SIMULATES {
            code.insert(SIMULATOR.to_string(), shepherd_sim::RESULTS_VERSION);
        }
        if K::POLICIES {
            code.insert(
                POLICY_FORMAT.to_string(),
                shepherd_learn::policy_bytes::FORMAT_VERSION,
            );
        }
        code
    }

    fn resolve(
        &self,
        params: toml::Table,
        ctx: &PlanContext<'_>,
    ) -> Result<(toml::Table, CellWork), ParamFailure> {
        let typed: K::Params = serde_path_to_error::deserialize(toml::Value::Table(params))
            .map_err(|e| ParamFailure {
                field: crate::source::KeyPath::root().extend_serde(e.path()).0,
                message: e.inner().message().to_string(),
            })?;
        let work = K::plan(&typed, ctx).map_err(|e| ParamFailure {
            field: crate::source::KeyPath::root().dotted(&e.parameter).0,
            message: format!("{} (value {})", e.rule, e.value),
        })?;
        let resolved = toml::Table::try_from(&typed).map_err(|e| ParamFailure {
            field: Vec::new(),
            message: format!("cannot write the resolved params: {e}"),
        })?;
        Ok((resolved, work))
    }

    fn run(&self, params: &toml::Table, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let typed: K::Params = toml::Value::Table(params.clone()).try_into()?;
        K::run(&typed, cell)
    }
}

/// Seeds as decimal strings in TOML (its integers are signed 64-bit).
pub mod seed_string {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes a seed as a string.
    pub fn serialize<S: Serializer>(seed: &u64, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&seed.to_string())
    }

    /// Reads a seed from a string.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        String::deserialize(d)?
            .parse()
            .map_err(serde::de::Error::custom)
    }
}
