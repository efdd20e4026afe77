//! From a spec to a plan: names checked, the stage DAG ordered ([`crate::dag`]), every
//! stage's grid expanded into cells with readable ids such as `push/curriculum/seed-03`
//! ([`crate::grid`]), seeds derived from (experiment, stage, cell), params resolved by the
//! stage's kind, and each cell's resolved `config.toml` and its hash.

use crate::dag::{check_stages, dependency_order, depends_on};
use crate::error::SpecError;
pub(crate) use crate::grid::StageGrid;
use crate::names::check_name;
use crate::source::{KeyPath, SpecSource};
use crate::spec::{Condition, ExperimentSpec, InputRule};
use crate::stage::{CellWork, CodeVersions, DynStageKind, EvalSet};
use shepherd_sim::streams::derive_seed;
use std::collections::HashMap;

/// An expanded experiment.
pub struct Plan {
    /// The experiment's name.
    pub experiment: String,
    /// Its description.
    pub description: String,
    /// The root of all its streams: `derive_seed(seed, experiment)`.
    pub root_seed: u64,
    /// Its eval sets, by name.
    pub eval_sets: Vec<EvalSet>,
    /// Its stages in dependency order (ties in file order).
    pub stages: Vec<StagePlan>,
    /// Its `[slurm]` settings.
    pub slurm: crate::spec::SlurmSpec,
    /// Every cell's (stage, index) by id, for [`Plan::cell`].
    by_id: HashMap<String, (usize, usize)>,
}

/// One stage of a plan.
pub struct StagePlan {
    /// Its name.
    pub name: String,
    /// Its kind.
    pub kind: &'static dyn DynStageKind,
    /// The stages it waits for: `needs` and every `inputs[].from`.
    pub depends_on: Vec<String>,
    /// Its input rules.
    pub inputs: Vec<InputRule>,
    /// Its cells, in grid order.
    pub cells: Vec<CellPlan>,
    /// The code versions its results depend on: its kind's and those of every stage
    /// upstream (each cell's `[code]` table).
    pub code: CodeVersions,
    /// The config tails its cells share ([`CellPlan::tail`]).
    pub tails: Vec<ConfigTail>,
}

/// The end of a resolved `config.toml` that follows from the stage and the resolved
/// params alone (its inputs, eval sets, code versions and params), shared by every cell of
/// the stage resolved alike, with the work those params give.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ConfigTail {
    /// The tail's TOML: a cell's `config_text` ends with it.
    pub text: String,
    /// What a cell with these params will do.
    pub work: CellWork,
}

/// One cell: a self-contained unit of work.
#[derive(Debug, Clone, Default)]
pub struct CellPlan {
    /// `<stage>/<rel>`.
    pub id: String,
    /// Its stage.
    pub stage: String,
    /// The path of its directory inside the stage's, e.g. `curriculum/seed-03`.
    pub rel: String,
    /// Its seed, `derive_seed(derive_seed(root, stage), rel)`.
    pub seed: u64,
    /// Its condition, if any.
    pub condition: Option<Condition>,
    /// Its replicate: the value of its `seeds` axis (or its `each` input's), if any.
    pub replicate: Option<u64>,
    /// Its axis values, for display: (axis, value).
    pub axes: Vec<(String, String)>,
    /// For a stage with an `each` input: the upstream cell this cell is for.
    pub each_input: Option<String>,
    /// What it will do.
    pub work: CellWork,
    /// Its resolved `config.toml`.
    pub config_text: String,
    /// SHA-256 of `config_text`.
    pub config_hash: String,
    /// Its config's tail: an index into its stage's [`StagePlan::tails`].
    pub tail: usize,
}

impl CellPlan {
    /// Its params, resolved: the `[params]` table of its `config.toml`, parsed when asked
    /// for, so that a plan of many cells holds each cell's configuration once, as text
    /// (a parsed table per cell took most of a large plan's memory).
    pub fn params(&self) -> toml::Table {
        let config: toml::Table = toml::from_str(&self.config_text).unwrap_or_default();
        match config.get("params") {
            Some(toml::Value::Table(params)) => params.clone(),
            _ => toml::Table::new(),
        }
    }
}

impl Plan {
    /// The stage called `name`.
    pub fn stage(&self, name: &str) -> Option<&StagePlan> {
        self.stages.iter().find(|s| s.name == name)
    }

    /// The cell called `id`, found in constant time (a scan would make every lookup of
    /// a sweep's inputs O(cells)).
    pub fn cell(&self, id: &str) -> Option<&CellPlan> {
        self.by_id
            .get(id)
            .map(|&(stage, index)| &self.stages[stage].cells[index])
    }

    /// The (stage, index) of the cell called `id`.
    pub fn cell_position(&self, id: &str) -> Option<(usize, usize)> {
        self.by_id.get(id).copied()
    }

    /// Every cell, in plan order (stages in dependency order, cells in grid order).
    pub fn cells(&self) -> impl Iterator<Item = &CellPlan> {
        self.stages.iter().flat_map(|s| s.cells.iter())
    }
}

/// Checks and expands a spec.
pub fn plan(source: &SpecSource, spec: &ExperimentSpec) -> Result<Plan, SpecError> {
    plan_with_code(source, spec, &|kind| kind.code())
}

/// [`plan`], with the code versions of each kind given by `code_of` (a test changes one).
pub fn plan_with_code(
    source: &SpecSource,
    spec: &ExperimentSpec,
    code_of: &dyn Fn(&dyn DynStageKind) -> CodeVersions,
) -> Result<Plan, SpecError> {
    build(source, spec, code_of, &mut |grid, root_seed, planned| {
        grid.expand(root_seed, planned)
    })
}

/// A stage's cells and the tails they share, from its grid, the experiment's root seed
/// and the stages planned before it.
pub(crate) type CellsOf<'f, E> = dyn FnMut(&StageGrid<'_>, u64, &[StagePlan]) -> Result<(Vec<CellPlan>, Vec<ConfigTail>), E>
    + 'f;

/// Checks a spec and builds its plan, each stage's cells from `cells_of`: expanded from its
/// grid ([`plan`]) or read back from a plan index ([`crate::plan_index`]).
pub(crate) fn build<E: From<SpecError>>(
    source: &SpecSource,
    spec: &ExperimentSpec,
    code_of: &dyn Fn(&dyn DynStageKind) -> CodeVersions,
    cells_of: &mut CellsOf<'_, E>,
) -> Result<Plan, E> {
    let root = KeyPath::root();
    check_name(&spec.experiment)
        .map_err(|e| source.error_at(&root.key("experiment"), e.to_string()))?;
    let root_seed = derive_seed(spec.seed, &spec.experiment);

    let mut eval_sets = Vec::new();
    for (name, set) in &spec.eval_sets {
        let at = root.key("eval_sets").key(name);
        check_name(name).map_err(|e| source.error_at(&at, e.to_string()))?;
        if set.scenarios == 0 {
            return Err(source
                .error_at(&at.key("scenarios"), "must be at least 1")
                .into());
        }
        eval_sets.push(EvalSet {
            name: name.clone(),
            scenarios: set.scenarios,
            seed: derive_seed(root_seed, &format!("eval-set/{name}")),
        });
    }

    let kinds = check_stages(source, spec)?;
    let order = dependency_order(source, spec)?;

    let mut stages: Vec<StagePlan> = Vec::new();
    for index in order {
        let stage = &spec.stages[index];
        let at = root.key("stage").index(index);
        // The stage's own code versions and those of every stage upstream of it.
        let depends = depends_on(stage);
        let mut code = code_of(kinds[index]);
        for upstream in stages.iter().filter(|s| depends.contains(&s.name)) {
            code.extend(upstream.code.iter().map(|(k, v)| (k.clone(), *v)));
        }
        let grid = StageGrid {
            source,
            spec,
            at: &at,
            stage,
            kind: kinds[index],
            eval_sets: &eval_sets,
            code: &code,
        };
        let (cells, tails) = cells_of(&grid, root_seed, &stages)?;
        stages.push(StagePlan {
            name: stage.name.clone(),
            kind: kinds[index],
            depends_on: depends,
            inputs: stage.inputs.clone(),
            cells,
            code,
            tails,
        });
    }
    let by_id = stages
        .iter()
        .enumerate()
        .flat_map(|(s, stage)| {
            (stage.cells.iter().enumerate()).map(move |(i, c)| (c.id.clone(), (s, i)))
        })
        .collect();
    Ok(Plan {
        experiment: spec.experiment.clone(),
        description: spec.description.clone(),
        root_seed,
        eval_sets,
        stages,
        slurm: spec.slurm.clone(),
        by_id,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn plan_of(text: &str) -> Plan {
        let source = SpecSource {
            file: "t.toml".into(),
            text: text.into(),
        };
        plan(&source, &crate::load::load(&source).unwrap()).unwrap()
    }

    const SPEC: &str = r#"
experiment = "ids"
[eval_sets.herding]
scenarios = 5
[[stage]]
name = "push"
kind = "push-train"
grid = { seeds = 12, conditions = ["curriculum", "non-curriculum"] }
[[stage]]
name = "eval"
kind = "push-eval"
params.eval_set = "herding"
[[stage.inputs]]
name = "policy"
from = "push"
each = true
condition = "curriculum"
[[stage]]
name = "baseline"
kind = "strombom-eval"
grid.params."env.n_sheep" = [10, 20]
params.eval_set = "herding"
"#;

    fn hashes_of(text: &str) -> Vec<(String, String)> {
        plan_of(text)
            .cells()
            .map(|c| (c.id.clone(), c.config_hash.clone()))
            .collect()
    }

    const STAGES_WITH: &str = r#"
[[stage]]
name = "push"
kind = "push-train"
grid.seeds = 2
params = { episodes = 5, sheep = { preset = "paper-45-5" } }
[[stage]]
name = "baseline"
kind = "strombom-eval"
params = { eval_set = "herding", record = 0, sheep = { preset = "paper-45-5" } }
"#;

    const STAGES_WITHOUT: &str = r#"
[[stage]]
name = "push"
kind = "push-train"
grid.seeds = 2
params = { episodes = 5 }
[[stage]]
name = "baseline"
kind = "strombom-eval"
"#;

    const HEAD: &str = "experiment = \"d\"\n[eval_sets.herding]\nscenarios = 3\n";

    #[test]
    fn defaults_reach_the_stages_that_take_them_and_resolve_as_if_written_there() {
        let explicit = hashes_of(&format!("{HEAD}{STAGES_WITH}"));
        let defaults = format!(
            "{HEAD}[defaults]\nsheep = {{ preset = \"paper-45-5\" }}\neval_set = \"herding\"\nrecord = 0\n{STAGES_WITHOUT}"
        );
        // push-train takes `sheep` but neither `eval_set` nor `record`.
        assert_eq!(hashes_of(&defaults), explicit);
        // A stage's own value wins, table by table.
        let partial = defaults.replace(
            "params = { episodes = 5 }",
            "params = { episodes = 5, sheep = { r_dog = 12.0 } }",
        );
        let plan = plan_of(&partial);
        let push = &plan.stage("push").unwrap().cells[0].config_text;
        assert!(push.contains("preset = \"paper-45-5\""), "{push}");
        assert!(push.contains("r_dog = 12.0"), "{push}");
        // An axis overrides a default too.
        let axis = defaults.replace(
            "params = { episodes = 5 }",
            "grid.params.\"sheep.preset\" = [\"paper\"]\nparams = { episodes = 5 }",
        );
        let plan = plan_of(&axis);
        let push = &plan.stage("push").unwrap().cells[0].config_text;
        assert!(push.contains("preset = \"paper\"\n"), "{push}");
    }

    #[test]
    fn a_default_no_stage_takes_or_with_a_bad_value_is_refused_where_it_is_written() {
        let refuse = |text: &str| {
            let source = SpecSource {
                file: "t.toml".into(),
                text: text.into(),
            };
            let spec = crate::load::load(&source).unwrap();
            plan(&source, &spec).err().expect("refused").to_string()
        };
        let typo = refuse(&format!(
            "{HEAD}[defaults]\nevalset = \"herding\"\n{STAGES_WITHOUT}"
        ));
        assert!(
            typo.contains("defaults.evalset") && typo.contains("no stage"),
            "{typo}"
        );
        assert!(
            typo.contains("eval_set"),
            "lists what the stages take: {typo}"
        );
        let bad = refuse(&format!(
            "{HEAD}[defaults]\neval_set = \"herding\"\nrecord = -1\n{STAGES_WITHOUT}"
        ));
        assert!(
            bad.contains("t.toml:6:") && bad.contains("defaults.record"),
            "{bad}"
        );
    }

    #[test]
    fn a_changed_kind_version_changes_exactly_its_cells_and_their_dependants() {
        let source = SpecSource {
            file: "t.toml".into(),
            text: SPEC.into(),
        };
        let spec = crate::load::load(&source).unwrap();
        let hashes = |bump: Option<&str>| -> Vec<(String, String)> {
            let code_of = |kind: &dyn DynStageKind| {
                let mut code = kind.code();
                if Some(kind.name()) == bump {
                    *code.get_mut(kind.name()).unwrap() += 1;
                }
                code
            };
            let plan = plan_with_code(&source, &spec, &code_of).unwrap();
            plan.cells()
                .map(|c| (c.id.clone(), c.config_hash.clone()))
                .collect()
        };
        let before = hashes(None);
        for (bumped, expected) in [
            ("push-train", ["push/", "eval/"].as_slice()),
            ("push-eval", ["eval/"].as_slice()),
            ("strombom-eval", ["baseline/"].as_slice()),
        ] {
            let after = hashes(Some(bumped));
            let changed: BTreeSet<&str> = before
                .iter()
                .zip(&after)
                .filter(|(b, a)| b.1 != a.1)
                .map(|(b, _)| b.0.split('/').next().unwrap())
                .collect();
            let expected: BTreeSet<&str> =
                expected.iter().map(|s| s.trim_end_matches('/')).collect();
            assert_eq!(changed, expected, "bumping {bumped}");
            // Every cell of a changed stage changed.
            for ((id, b), (_, a)) in before.iter().zip(&after) {
                let stage = id.split('/').next().unwrap();
                assert_eq!(
                    b != a,
                    expected.contains(stage),
                    "{id} after bumping {bumped}"
                );
            }
        }
        // The versions are written into each cell's resolved config.
        let plan = plan_with_code(&source, &spec, &|k| k.code()).unwrap();
        let eval = &plan.stage("eval").unwrap().cells[0].config_text;
        assert!(
            eval.contains("[code]") && eval.contains("push-train = 1"),
            "{eval}"
        );
        assert!(eval.contains("policy-format = "), "{eval}");
    }

    #[test]
    fn cells_get_readable_ids_and_seeds_from_experiment_stage_and_cell() {
        let plan = plan_of(SPEC);
        let push = plan.stage("push").unwrap();
        assert_eq!(push.cells.len(), 24);
        assert_eq!(push.cells[3].id, "push/curriculum/seed-03");
        assert_eq!(push.cells[12].id, "push/non-curriculum/seed-00");
        assert_eq!(push.cells[3].replicate, Some(3));
        assert_eq!(push.cells[3].condition, Some(Condition::Curriculum));
        let root = derive_seed(0, "ids");
        assert_eq!(
            push.cells[3].seed,
            derive_seed(derive_seed(root, "push"), "curriculum/seed-03")
        );
        let seeds: BTreeSet<u64> = plan.cells().map(|c| c.seed).collect();
        assert_eq!(seeds.len(), plan.cells().count());

        // `each` mirrors the upstream ids, condition and replicate.
        let eval = plan.stage("eval").unwrap();
        assert_eq!(eval.cells.len(), 12);
        assert_eq!(eval.cells[5].id, "eval/curriculum/seed-05");
        assert_eq!(
            eval.cells[5].each_input.as_deref(),
            Some("push/curriculum/seed-05")
        );
        assert_eq!(eval.cells[5].replicate, Some(5));

        // Evaluation scenarios come from the experiment and the set's name, not the cell.
        assert_eq!(
            plan.eval_sets[0].seed,
            derive_seed(root, "eval-set/herding")
        );
        let baseline = plan.stage("baseline").unwrap();
        assert_eq!(baseline.cells[1].id, "baseline/env.n_sheep-20");
        for cell in &baseline.cells {
            assert!(cell
                .config_text
                .contains(&format!("seed = \"{}\"", plan.eval_sets[0].seed)));
        }
        assert_ne!(baseline.cells[0].config_hash, baseline.cells[1].config_hash);
        // Re-planning gives the same hashes.
        let again = plan_of(SPEC);
        let hashes = |p: &Plan| p.cells().map(|c| c.config_hash.clone()).collect::<Vec<_>>();
        assert_eq!(hashes(&plan), hashes(&again));
    }
}
