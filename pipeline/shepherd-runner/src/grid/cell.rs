//! One combination of axis values on one base, resolved into a cell: its path and id, its
//! condition and replicate, its params (the stage's, the axes' values set, `[defaults]`
//! filled in, then resolved by the kind, its errors located where the value was written),
//! and its `config.toml` with the hash that names it.

use super::axes::AxisValue;
use super::bases::Base;
use super::StageGrid;
use crate::error::SpecError;
use crate::hash::sha256_hex;
use crate::plan::CellPlan;
use crate::source::{KeyPath, Segment};
use crate::spec::{Condition, InputRule};
use crate::stage::{seed_string, CellWork, CodeVersions, EvalSet, PlanContext};
use serde::Serialize;
use shepherd_sim::streams::derive_seed;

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

/// One value of every axis, on one base.
pub(super) struct Combination<'a> {
    pub base: &'a Base,
    pub values: &'a [AxisValue],
}

impl Combination<'_> {
    /// The base's value of `v`'s axis, when the base has that axis.
    fn inherited(&self, v: &AxisValue) -> Option<&(String, String)> {
        self.base.axes.iter().find(|(k, _)| *k == v.axis)
    }

    /// Whether a value differs from the base's value of the same axis.
    pub fn contradicts_base(&self) -> bool {
        self.values.iter().any(|v| {
            self.inherited(v)
                .is_some_and(|(_, shown)| *shown != v.shown)
        })
    }

    /// The values of the axes the base does not have.
    fn own(&self) -> impl Iterator<Item = &AxisValue> {
        self.values.iter().filter(|v| self.inherited(v).is_none())
    }

    /// The cell's path inside its stage: the base's, then one component per own axis
    /// (`single` when there is none).
    pub fn rel(&self) -> String {
        let mut components = self.base.components.clone();
        components.extend(self.own().map(|v| v.component.clone()));
        if components.is_empty() {
            "single".to_string()
        } else {
            components.join("/")
        }
    }

    /// The condition axis's value, else the base's.
    fn condition(&self) -> Option<Condition> {
        self.values
            .iter()
            .find(|v| v.axis == "condition")
            .map(|v| {
                if v.shown == "curriculum" {
                    Condition::Curriculum
                } else {
                    Condition::NonCurriculum
                }
            })
            .or(self.base.condition)
    }

    /// The seed axis's value, else the base's replicate.
    fn replicate(&self) -> Option<u64> {
        self.values
            .iter()
            .find(|v| v.axis == "seed")
            .and_then(|v| v.value.as_integer())
            .map(|s| s as u64)
            .or(self.base.replicate)
    }
}

impl StageGrid<'_> {
    /// The cell of `combination`, at `rel` in its stage, called `id`.
    pub(super) fn cell(
        &self,
        combination: &Combination<'_>,
        rel: String,
        id: String,
        stage_seed: u64,
    ) -> Result<CellPlan, SpecError> {
        let condition = combination.condition();
        let (params, work) = self.resolve(combination, condition, &id)?;
        let base = combination.base;
        let mut cell_axes = base.axes.clone();
        cell_axes.extend(combination.own().map(|v| (v.axis.clone(), v.shown.clone())));
        let mut axes_table = toml::Table::new();
        for v in combination.values {
            axes_table.insert(v.axis.clone(), v.value.clone());
        }
        let seed = derive_seed(stage_seed, &rel);
        let used_sets: Vec<EvalSet> = self
            .eval_sets
            .iter()
            .filter(|s| work.eval_sets.contains(&s.name))
            .cloned()
            .collect();
        let config = CellConfig {
            experiment: &self.spec.experiment,
            stage: &self.stage.name,
            kind: self.kind.name(),
            cell: &id,
            seed,
            condition,
            each_input: base.each_input.as_deref(),
            axes: axes_table,
            inputs: &self.stage.inputs,
            eval_sets: used_sets,
            code: self.code,
            params,
        };
        let body = toml::to_string(&config).map_err(|e| {
            self.source.error_at(
                self.at,
                format!("cannot write the resolved config of {id}: {e}"),
            )
        })?;
        let config_text = format!(
            "# The resolved configuration of cell {id}, written by shepherd: every\n\
             # default filled in. Its SHA-256 is the cell's config hash.\n{body}"
        );
        Ok(CellPlan {
            config_hash: sha256_hex(config_text.as_bytes()),
            config_text,
            id,
            stage: self.stage.name.clone(),
            rel,
            seed,
            condition,
            axes: cell_axes,
            replicate: combination.replicate(),
            each_input: base.each_input.clone(),
            work,
        })
    }

    /// The cell's params as the kind resolves them: the stage's, each axis's value set at
    /// its dotted path, the `[defaults]` the kind takes filled in. A field the kind refuses
    /// is located at the axis value that set it, at `[defaults]` when it came from there,
    /// else in the stage's `params`.
    fn resolve(
        &self,
        combination: &Combination<'_>,
        condition: Option<Condition>,
        id: &str,
    ) -> Result<(toml::Table, CellWork), SpecError> {
        let (source, at, spec) = (self.source, self.at, self.spec);
        let mut params = self.stage.params.clone();
        for v in combination.values.iter().filter(|v| v.sets_param()) {
            set_dotted(&mut params, &v.axis, v.value.clone())
                .map_err(|m| source.error_at(&at.key("params").dotted(&v.axis), m))?;
        }
        let own = params.clone();
        fill_defaults(&mut params, &spec.defaults, self.kind.param_keys());
        let ctx = PlanContext {
            eval_sets: self.eval_sets,
            condition,
        };
        self.kind.resolve(params, &ctx).map_err(|f| {
            let from_axis = combination.values.iter().find(|v| {
                let axis: Vec<Segment> = KeyPath::root().dotted(&v.axis).0;
                v.sets_param() && f.field.starts_with(&axis)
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
        })
    }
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
