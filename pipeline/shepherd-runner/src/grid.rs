//! Grid expansion: a stage's cells are the product of its `each` input's cells, its
//! conditions, its parameter axes and its seeds; each cell gets its id, seed, resolved
//! params (located errors when the kind refuses them) and resolved `config.toml`.

use crate::error::SpecError;
use crate::hash::sha256_hex;
use crate::names::{check_component, check_name};
use crate::plan::{CellPlan, StagePlan};
use crate::source::{KeyPath, Segment, SpecSource};
use crate::spec::{Condition, ExperimentSpec, InputRule, StageSpec};
use crate::stage::{seed_string, CodeVersions, DynStageKind, EvalSet, PlanContext};
use serde::Serialize;
use shepherd_sim::streams::derive_seed;
use std::collections::BTreeSet;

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
    /// The code versions behind the result (this kind's and every upstream kind's).
    code: &'a CodeVersions,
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
    check_component(&component).map_err(|e| source.error_at(at, e.to_string()))?;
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
pub(crate) fn expand_stage(
    source: &SpecSource,
    spec: &ExperimentSpec,
    at: &KeyPath,
    stage: &StageSpec,
    kind: &'static dyn DynStageKind,
    root_seed: u64,
    eval_sets: &[EvalSet],
    planned: &[StagePlan],
    code: &CodeVersions,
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
        check_inherited(source, base, &axes)?;
        for combo in product(&axes) {
            // An axis the `each` input already has is matched, not crossed: the cell takes
            // its upstream cell's value (an evaluation meets its policy's own setting).
            let inherited = |v: &AxisValue| base.axes.iter().find(|(k, _)| *k == v.axis);
            if combo
                .iter()
                .any(|v| inherited(v).is_some_and(|(_, shown)| *shown != v.shown))
            {
                continue;
            }
            let mut components = base.components.clone();
            components.extend(
                combo
                    .iter()
                    .filter(|v| inherited(v).is_none())
                    .map(|v| v.component.clone()),
            );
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
            let own = params.clone();
            fill_defaults(&mut params, &spec.defaults, kind.param_keys());
            let ctx = PlanContext {
                eval_sets,
                condition,
            };
            let (params, work) = kind.resolve(params, &ctx).map_err(|f| {
                // A field set by an axis is located at that axis's value, one filled in
                // from `[defaults]` there.
                let from_axis = combo.iter().find(|v| {
                    let axis: Vec<Segment> = KeyPath::root().dotted(&v.axis).0;
                    v.axis != "condition" && v.axis != "seed" && f.field.starts_with(&axis)
                });
                let path = match from_axis {
                    Some(v) => v.at.clone(),
                    None => {
                        let from_defaults = !f.field.is_empty()
                            && !has_path(&own, &f.field)
                            && has_path(&spec.defaults, &f.field);
                        let mut p = if from_defaults {
                            KeyPath::root().key("defaults")
                        } else {
                            at.key("params")
                        };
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
            cell_axes.extend(
                combo
                    .iter()
                    .filter(|v| inherited(v).is_none())
                    .map(|v| (v.axis.clone(), v.shown.clone())),
            );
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
                code,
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

/// Fills in every `[defaults]` key the kind takes (`keys`) that `params` does not set,
/// merging tables key by key (the stage's own values win).
fn fill_defaults(params: &mut toml::Table, defaults: &toml::Table, keys: &[&str]) {
    fn merge(into: &mut toml::Table, from: &toml::Table) {
        for (key, value) in from {
            match (into.get_mut(key), value) {
                (None, _) => {
                    into.insert(key.clone(), value.clone());
                }
                (Some(toml::Value::Table(mine)), toml::Value::Table(theirs)) => merge(mine, theirs),
                (Some(_), _) => {}
            }
        }
    }
    let applicable: toml::Table = defaults
        .iter()
        .filter(|(k, _)| keys.contains(&k.as_str()))
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    merge(params, &applicable);
}

/// Whether `table` holds a value at `path`.
fn has_path(table: &toml::Table, path: &[Segment]) -> bool {
    let mut current = toml::Value::Table(table.clone());
    for segment in path {
        let next = match (segment, &current) {
            (Segment::Key(k), toml::Value::Table(t)) => t.get(k).cloned(),
            (Segment::Index(i), toml::Value::Array(a)) => a.get(*i).cloned(),
            _ => None,
        };
        match next {
            Some(v) => current = v,
            None => return false,
        }
    }
    true
}

/// Refuses an axis that the `each` input's cell also has when none of its values is that
/// cell's value: the cell would silently drop out of the stage.
fn check_inherited(
    source: &SpecSource,
    base: &Base,
    axes: &[Vec<AxisValue>],
) -> Result<(), SpecError> {
    for values in axes {
        let Some(first) = values.first() else {
            continue;
        };
        if let Some((_, shown)) = base.axes.iter().find(|(k, _)| *k == first.axis) {
            if !values.iter().any(|v| v.shown == *shown) {
                let listed: Vec<&str> = values.iter().map(|v| v.shown.as_str()).collect();
                return Err(source.error_at(
                    &first.at,
                    format!(
                        "the `each` input's cell {} has {} = {shown}, which this axis does not \
                         list ([{}]): an inherited axis is matched, not crossed",
                        base.each_input.as_deref().unwrap_or("?"),
                        first.axis,
                        listed.join(", ")
                    ),
                ));
            }
        }
    }
    Ok(())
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
