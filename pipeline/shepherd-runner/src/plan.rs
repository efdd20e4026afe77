//! From a spec to a plan: names checked, the stage DAG ordered (cycles and missing
//! upstream stages refused), every stage's grid expanded into cells with readable ids
//! (`push/curriculum/seed-03`), seeds derived from (experiment, stage, cell), params
//! resolved by the stage's kind, and each cell's resolved `config.toml` and its hash.

use crate::error::SpecError;
use crate::hash::sha256_hex;
use crate::names::{check_component, check_name};
use crate::source::{KeyPath, Segment, SpecSource};
use crate::spec::{Condition, ExperimentSpec, InputRule, StageSpec};
use crate::stage::{seed_string, CellWork, DynStageKind, EvalSet, PlanContext};
use crate::stages;
use serde::Serialize;
use shepherd_sim::streams::derive_seed;
use std::collections::{BTreeSet, HashMap};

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
}

/// One cell: a self-contained unit of work.
#[derive(Debug, Clone)]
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
    /// Its params, resolved.
    pub params: toml::Table,
    /// What it will do.
    pub work: CellWork,
    /// Its resolved `config.toml`.
    pub config_text: String,
    /// SHA-256 of `config_text`.
    pub config_hash: String,
}

impl Plan {
    /// The stage called `name`.
    pub fn stage(&self, name: &str) -> Option<&StagePlan> {
        self.stages.iter().find(|s| s.name == name)
    }

    /// Every cell, in plan order (stages in dependency order, cells in grid order).
    pub fn cells(&self) -> impl Iterator<Item = &CellPlan> {
        self.stages.iter().flat_map(|s| s.cells.iter())
    }
}

/// The resolved configuration of a cell, as written to its `config.toml`.
#[derive(Serialize)]
struct CellConfig<'a> {
    experiment: &'a str,
    stage: &'a str,
    kind: &'a str,
    cell: &'a str,
    #[serde(serialize_with = "seed_string::serialize")]
    seed: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    condition: Option<Condition>,
    #[serde(skip_serializing_if = "Option::is_none")]
    each_input: Option<&'a str>,
    #[serde(skip_serializing_if = "toml::Table::is_empty")]
    axes: toml::Table,
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    inputs: &'a [InputRule],
    #[serde(skip_serializing_if = "Vec::is_empty")]
    eval_sets: Vec<EvalSet>,
    params: toml::Table,
}

/// One value along one axis, with where it was written.
#[derive(Clone)]
struct AxisValue {
    axis: String,
    shown: String,
    component: String,
    value: toml::Value,
    at: KeyPath,
}

/// The starting point of a stage's cells: nothing, or one upstream cell (`each`).
struct Base {
    components: Vec<String>,
    axes: Vec<(String, String)>,
    condition: Option<Condition>,
    replicate: Option<u64>,
    each_input: Option<String>,
}

/// Checks and expands a spec.
pub fn plan(source: &SpecSource, spec: &ExperimentSpec) -> Result<Plan, SpecError> {
    let root = KeyPath::root();
    check_name(&spec.experiment).map_err(|m| source.error_at(&root.key("experiment"), m))?;
    let root_seed = derive_seed(spec.seed, &spec.experiment);

    let mut eval_sets = Vec::new();
    for (name, set) in &spec.eval_sets {
        let at = root.key("eval_sets").key(name);
        check_name(name).map_err(|m| source.error_at(&at, m))?;
        if set.scenarios == 0 {
            return Err(source.error_at(&at.key("scenarios"), "must be at least 1"));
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
        let cells = expand_stage(
            source,
            spec,
            &at,
            stage,
            kinds[index],
            root_seed,
            &eval_sets,
            &stages,
        )?;
        stages.push(StagePlan {
            name: stage.name.clone(),
            kind: kinds[index],
            depends_on: depends_on(stage),
            inputs: stage.inputs.clone(),
            cells,
        });
    }
    Ok(Plan {
        experiment: spec.experiment.clone(),
        description: spec.description.clone(),
        root_seed,
        eval_sets,
        stages,
    })
}

/// `needs` and every `inputs[].from`, first appearance first.
fn depends_on(stage: &StageSpec) -> Vec<String> {
    let mut deps: Vec<String> = Vec::new();
    for d in stage
        .needs
        .iter()
        .chain(stage.inputs.iter().map(|i| &i.from))
    {
        if !deps.contains(d) {
            deps.push(d.clone());
        }
    }
    deps
}

/// Names, kinds, references to other stages and input rules.
fn check_stages(
    source: &SpecSource,
    spec: &ExperimentSpec,
) -> Result<Vec<&'static dyn DynStageKind>, SpecError> {
    let mut kinds = Vec::new();
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for (i, stage) in spec.stages.iter().enumerate() {
        let at = KeyPath::root().key("stage").index(i);
        check_name(&stage.name).map_err(|m| source.error_at(&at.key("name"), m))?;
        if let Some(first) = seen.insert(&stage.name, i) {
            return Err(source.error_at(
                &at.key("name"),
                format!("duplicate stage name (also stage[{first}]); cell ids must be unique"),
            ));
        }
        let kind = stages::find(&stage.kind).ok_or_else(|| {
            source.error_at(
                &at.key("kind"),
                format!(
                    "unknown stage kind; known kinds: {}",
                    stages::names().join(", ")
                ),
            )
        })?;
        kinds.push(kind);
    }
    for (i, stage) in spec.stages.iter().enumerate() {
        let at = KeyPath::root().key("stage").index(i);
        let kind = kinds[i];
        for (j, need) in stage.needs.iter().enumerate() {
            if !seen.contains_key(need.as_str()) {
                return Err(source.error_at(
                    &at.key("needs").index(j),
                    "no stage of this name in the experiment (missing upstream stage)",
                ));
            }
        }
        let mut each_count = 0;
        for (j, rule) in stage.inputs.iter().enumerate() {
            let rat = at.key("inputs").index(j);
            check_name(&rule.name).map_err(|m| source.error_at(&rat.key("name"), m))?;
            if !seen.contains_key(rule.from.as_str()) {
                return Err(source.error_at(
                    &rat.key("from"),
                    "no stage of this name in the experiment (missing upstream stage)",
                ));
            }
            if rule.top == Some(0) {
                return Err(source.error_at(&rat.key("top"), "must be at least 1"));
            }
            if rule.top.is_some() && rule.rank_by.is_none() {
                return Err(source.error_at(&rat.key("top"), "`top` needs `rank_by`"));
            }
            if let Some(rank_by) = &rule.rank_by {
                let ok = rank_by
                    .split_once('.')
                    .is_some_and(|(t, c)| check_component(t).is_ok() && !c.is_empty());
                if !ok {
                    return Err(source.error_at(
                        &rat.key("rank_by"),
                        "must be \"<table>.<column>\", e.g. \"scenarios.success\"",
                    ));
                }
            }
            if rule.each {
                each_count += 1;
                if each_count > 1 {
                    return Err(source.error_at(
                        &rat.key("each"),
                        "a stage can have one `each` input at most",
                    ));
                }
                if rule.top.is_some() {
                    return Err(source.error_at(
                        &rat.key("top"),
                        "`top` cannot be combined with `each` (the cells must be known before running)",
                    ));
                }
            }
            if kind.planned_in_issue().is_none() && !kind.inputs().contains(&rule.name.as_str()) {
                return Err(source.error_at(
                    &rat.key("name"),
                    format!(
                        "stage kind {:?} reads no input of this name (it reads: [{}])",
                        kind.name(),
                        kind.inputs().join(", ")
                    ),
                ));
            }
        }
        for needed in kind.inputs() {
            if !stage.inputs.iter().any(|r| r.name == *needed) {
                return Err(source.error_at(
                    &at.key("kind"),
                    format!(
                        "stage kind {:?} needs an input named {needed:?}",
                        kind.name()
                    ),
                ));
            }
        }
        if !stage.grid.conditions.is_empty() && !kind.takes_condition() {
            return Err(source.error_at(
                &at.key("grid").key("conditions"),
                format!("stage kind {:?} takes no condition", kind.name()),
            ));
        }
    }
    Ok(kinds)
}

/// Stage indices in dependency order, ties in file order; a cycle is an error naming it.
fn dependency_order(source: &SpecSource, spec: &ExperimentSpec) -> Result<Vec<usize>, SpecError> {
    let index: HashMap<&str, usize> = spec
        .stages
        .iter()
        .enumerate()
        .map(|(i, s)| (s.name.as_str(), i))
        .collect();
    let deps: Vec<Vec<usize>> = spec
        .stages
        .iter()
        .map(|s| depends_on(s).iter().map(|d| index[d.as_str()]).collect())
        .collect();
    let mut done = vec![false; spec.stages.len()];
    let mut order = Vec::new();
    while order.len() < spec.stages.len() {
        let next = (0..spec.stages.len()).find(|&i| !done[i] && deps[i].iter().all(|&d| done[d]));
        match next {
            Some(i) => {
                done[i] = true;
                order.push(i);
            }
            None => {
                // Every remaining stage waits on another remaining one: walk to a repeat.
                let mut path = vec![(0..spec.stages.len()).find(|&i| !done[i]).unwrap()];
                loop {
                    let last = *path.last().unwrap();
                    let d = *deps[last].iter().find(|&&d| !done[d]).unwrap();
                    if let Some(start) = path.iter().position(|&p| p == d) {
                        let cycle: Vec<&str> = path[start..]
                            .iter()
                            .chain(std::iter::once(&d))
                            .map(|&i| spec.stages[i].name.as_str())
                            .collect();
                        let first = path[start];
                        let at = KeyPath::root().key("stage").index(first);
                        let field = if spec.stages[first].needs.is_empty() {
                            at.key("inputs")
                        } else {
                            at.key("needs")
                        };
                        return Err(source
                            .error_at(&field, format!("dependency cycle: {}", cycle.join(" → "))));
                    }
                    path.push(d);
                }
            }
        }
    }
    Ok(order)
}

/// The component and display form of an axis value.
fn axis_value(
    source: &SpecSource,
    axis: &str,
    value: &toml::Value,
    at: &KeyPath,
) -> Result<AxisValue, SpecError> {
    let shown = match value {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(_) | toml::Value::Float(_) | toml::Value::Boolean(_) => {
            value.to_string()
        }
        _ => return Err(source.error_at(at, "an axis value must be a string, number or boolean")),
    };
    let component = format!("{axis}-{shown}");
    check_component(&component).map_err(|m| source.error_at(at, m))?;
    Ok(AxisValue {
        axis: axis.to_string(),
        component,
        shown,
        value: value.clone(),
        at: at.clone(),
    })
}

/// Sets `table[path]` (dotted), refusing a key that `params` already sets.
fn set_dotted(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), &'static str> {
    let keys: Vec<&str> = path.split('.').collect();
    let mut current = table;
    for key in &keys[..keys.len() - 1] {
        let entry = current
            .entry(key.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = entry
            .as_table_mut()
            .ok_or("a parent of this key is not a table in `params`")?;
    }
    let last = keys[keys.len() - 1];
    if current.contains_key(last) {
        return Err("also set in `params`: give a value in one place, either fixed or as an axis");
    }
    current.insert(last.to_string(), value);
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn expand_stage(
    source: &SpecSource,
    spec: &ExperimentSpec,
    at: &KeyPath,
    stage: &StageSpec,
    kind: &'static dyn DynStageKind,
    root_seed: u64,
    eval_sets: &[EvalSet],
    planned: &[StagePlan],
) -> Result<Vec<CellPlan>, SpecError> {
    // Bases: one empty base, or one per upstream cell of the `each` input.
    let mut bases = vec![Base {
        components: Vec::new(),
        axes: Vec::new(),
        condition: None,
        replicate: None,
        each_input: None,
    }];
    for (j, rule) in stage.inputs.iter().enumerate() {
        let upstream = planned
            .iter()
            .find(|s| s.name == rule.from)
            .expect("dependency order puts upstream stages first");
        let matching: Vec<&CellPlan> = upstream
            .cells
            .iter()
            .filter(|c| rule.condition.is_none() || c.condition == rule.condition)
            .collect();
        let rat = at.key("inputs").index(j);
        if matching.is_empty() {
            return Err(source.error_at(
                &rat,
                format!("no cell of stage {:?} matches this input rule", rule.from),
            ));
        }
        if let Some(top) = rule.top {
            if top > matching.len() {
                return Err(source.error_at(
                    &rat.key("top"),
                    format!(
                        "stage {:?} has only {} matching cells",
                        rule.from,
                        matching.len()
                    ),
                ));
            }
        }
        if rule.each {
            bases = matching
                .iter()
                .map(|c| Base {
                    components: c.rel.split('/').map(str::to_string).collect(),
                    axes: c.axes.clone(),
                    condition: c.condition,
                    replicate: c.replicate,
                    each_input: Some(c.id.clone()),
                })
                .collect();
        }
    }
    let grid_at = at.key("grid");
    if !stage.grid.conditions.is_empty() && bases.iter().any(|b| b.condition.is_some()) {
        return Err(source.error_at(
            &grid_at.key("conditions"),
            "the condition is inherited from the `each` input; do not set it again",
        ));
    }

    // Axes: conditions, parameter overrides, seeds, each checked for repeats.
    let mut axes: Vec<Vec<AxisValue>> = Vec::new();
    if !stage.grid.conditions.is_empty() {
        let mut values = Vec::new();
        for (k, c) in stage.grid.conditions.iter().enumerate() {
            let v = AxisValue {
                axis: "condition".into(),
                shown: c.as_str().into(),
                component: c.as_str().into(),
                value: toml::Value::String(c.as_str().into()),
                at: grid_at.key("conditions").index(k),
            };
            values.push(v);
        }
        axes.push(values);
    }
    for (key, values) in &stage.grid.params {
        let vat = grid_at.key("params").key(key);
        if key.split('.').any(|k| check_name(k).is_err()) {
            return Err(source.error_at(
                &vat,
                "an axis key must be a dotted path of names into `params`, e.g. \"env.n_sheep\"",
            ));
        }
        let list = match values {
            toml::Value::Array(list) if !list.is_empty() => list,
            _ => return Err(source.error_at(&vat, "an axis must be a non-empty list of values")),
        };
        let values = list
            .iter()
            .enumerate()
            .map(|(k, v)| axis_value(source, key, v, &vat.index(k)))
            .collect::<Result<Vec<_>, _>>()?;
        axes.push(values);
    }
    if let Some(seeds) = &stage.grid.seeds {
        let list = seeds.values();
        let width = list.iter().max().map_or(1, |m| m.to_string().len()).max(2);
        let values = list
            .iter()
            .enumerate()
            .map(|(k, s)| AxisValue {
                axis: "seed".into(),
                shown: s.to_string(),
                component: format!("seed-{s:0width$}"),
                value: toml::Value::Integer(*s as i64),
                at: match stage.grid.seeds {
                    Some(crate::spec::Seeds::List(_)) => grid_at.key("seeds").index(k),
                    _ => grid_at.key("seeds"),
                },
            })
            .collect();
        axes.push(values);
    }
    for values in &axes {
        for (k, v) in values.iter().enumerate() {
            if let Some(first) = values[..k].iter().position(|w| w.component == v.component) {
                return Err(source.error_at(
                    &v.at,
                    format!(
                        "duplicate cell id: this value repeats entry {first} of the axis ({:?})",
                        v.component
                    ),
                ));
            }
        }
    }

    let stage_seed = derive_seed(root_seed, &stage.name);
    let mut cells: Vec<CellPlan> = Vec::new();
    let mut ids: BTreeSet<String> = BTreeSet::new();
    for base in &bases {
        for combo in product(&axes) {
            let mut components = base.components.clone();
            components.extend(combo.iter().map(|v| v.component.clone()));
            let rel = if components.is_empty() {
                "single".to_string()
            } else {
                components.join("/")
            };
            let id = format!("{}/{rel}", stage.name);
            if !ids.insert(id.clone()) {
                return Err(source.error_at(&grid_at, format!("duplicate cell id {id:?}")));
            }
            let condition = combo
                .iter()
                .find(|v| v.axis == "condition")
                .map(|v| {
                    if v.shown == "curriculum" {
                        Condition::Curriculum
                    } else {
                        Condition::NonCurriculum
                    }
                })
                .or(base.condition);

            let mut params = stage.params.clone();
            for v in combo
                .iter()
                .filter(|v| v.axis != "condition" && v.axis != "seed")
            {
                set_dotted(&mut params, &v.axis, v.value.clone())
                    .map_err(|m| source.error_at(&at.key("params").dotted(&v.axis), m))?;
            }
            let ctx = PlanContext {
                eval_sets,
                condition,
            };
            let (params, work) = kind.resolve(params, &ctx).map_err(|f| {
                // A field set by an axis is located at that axis's value.
                let from_axis = combo.iter().find(|v| {
                    let axis: Vec<Segment> = KeyPath::root().dotted(&v.axis).0;
                    v.axis != "condition" && v.axis != "seed" && f.field.starts_with(&axis)
                });
                let path = match from_axis {
                    Some(v) => v.at.clone(),
                    None => {
                        let mut p = at.key("params");
                        p.0.extend(f.field.iter().cloned());
                        p
                    }
                };
                let message = match from_axis {
                    // Name the parameter too, not only the axis entry that set it.
                    Some(_) => {
                        let mut param = at.key("params");
                        param.0.extend(f.field.iter().cloned());
                        format!("sets `{param}`: {} (cell {id})", f.message)
                    }
                    None => format!("{} (cell {id})", f.message),
                };
                source.error_at(&path, message)
            })?;
            let mut cell_axes = base.axes.clone();
            cell_axes.extend(combo.iter().map(|v| (v.axis.clone(), v.shown.clone())));
            let mut axes_table = toml::Table::new();
            for v in &combo {
                axes_table.insert(v.axis.clone(), v.value.clone());
            }
            let seed = derive_seed(stage_seed, &rel);
            let used_sets: Vec<EvalSet> = eval_sets
                .iter()
                .filter(|s| work.eval_sets.contains(&s.name))
                .cloned()
                .collect();
            let config = CellConfig {
                experiment: &spec.experiment,
                stage: &stage.name,
                kind: kind.name(),
                cell: &id,
                seed,
                condition,
                each_input: base.each_input.as_deref(),
                axes: axes_table,
                inputs: &stage.inputs,
                eval_sets: used_sets,
                params: params.clone(),
            };
            let body = toml::to_string(&config).map_err(|e| {
                source.error_at(at, format!("cannot write the resolved config of {id}: {e}"))
            })?;
            let config_text = format!(
                "# The resolved configuration of cell {id}, written by shepherd: every\n\
                 # default filled in. Its SHA-256 is the cell's config hash.\n{body}"
            );
            cells.push(CellPlan {
                config_hash: sha256_hex(config_text.as_bytes()),
                config_text,
                id,
                stage: stage.name.clone(),
                rel,
                seed,
                condition,
                axes: cell_axes,
                replicate: combo
                    .iter()
                    .find(|v| v.axis == "seed")
                    .and_then(|v| v.value.as_integer())
                    .map(|s| s as u64)
                    .or(base.replicate),
                each_input: base.each_input.clone(),
                params,
                work,
            });
        }
    }
    Ok(cells)
}

/// The Cartesian product of the axes, the last axis varying fastest.
fn product(axes: &[Vec<AxisValue>]) -> Vec<Vec<AxisValue>> {
    axes.iter().fold(vec![Vec::new()], |acc, values| {
        acc.iter()
            .flat_map(|prefix| {
                values.iter().map(move |v| {
                    let mut p = prefix.clone();
                    p.push(v.clone());
                    p
                })
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
