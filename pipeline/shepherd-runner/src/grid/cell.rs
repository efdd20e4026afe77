//! One combination of axis values on one base, resolved into a cell: its path and id, its
//! condition and replicate, its params (the stage's, the axes' values set, `[defaults]`
//! filled in, then resolved by the kind, its errors located where the value was written),
//! and its `config.toml` with the hash that names it.

use super::axes::AxisValue;
use super::bases::Base;
use super::StageGrid;
use crate::error::SpecError;
use crate::hash::sha256_hex;
use crate::plan::{CellPlan, ConfigTail};
use crate::source::{KeyPath, Segment};
use crate::spec::{Condition, InputRule};
use crate::stage::{seed_string, CellWork, CodeVersions, EvalSet, PlanContext};
use serde::Serialize;
use shepherd_sim::streams::derive_seed;

/// A cell's `config.toml` is its own fields ([`CellHead`]) then what every cell of the same
/// params shares ([`CellTail`]). TOML writes a struct's plain values before its tables and
/// each table with its full header, so the two halves written apart and joined by
/// [`join_halves`] are the bytes of one struct of all the fields written at once (the test
/// `halves_joined_are_the_whole_config` checks it on every cell of every experiment).
/// The fields of a cell's config that are its own.
#[derive(Serialize)]
pub(super) struct CellHead<'a> {
    pub experiment: &'a str,
    pub stage: &'a str,
    pub kind: &'a str,
    pub cell: &'a str,
    #[serde(serialize_with = "seed_string::serialize")]
    pub seed: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub condition: Option<Condition>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub each_input: Option<&'a str>,
    #[serde(skip_serializing_if = "toml::Table::is_empty")]
    pub axes: toml::Table,
}

/// The fields of a cell's config that follow from its stage and its resolved params.
#[derive(Serialize)]
pub(super) struct CellTail<'a> {
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    pub inputs: &'a [InputRule],
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub eval_sets: Vec<EvalSet>,
    /// The code versions behind the result (this kind's and every upstream kind's).
    pub code: &'a CodeVersions,
    pub params: toml::Table,
}

/// The tails of one stage's cells so far ([`ConfigTail`]), found by
/// [`Combination::resolution_key`]: a stage's cells whose param-setting axis values and
/// condition are the same share one resolution by the kind and one written tail
/// (resolving and writing them once per stage rather than once per cell is most of what
/// planning a large sweep saves).
#[derive(Default)]
pub(super) struct Resolutions {
    by_key: std::collections::HashMap<String, usize>,
    pub list: Vec<ConfigTail>,
}

/// Joins a config's two halves as TOML writes the whole: plain values, then tables, each
/// table preceded by a blank line when anything precedes it.
fn join_halves(head: &str, tail: &str) -> String {
    if head.is_empty() {
        tail.to_string()
    } else {
        format!("{head}\n{tail}")
    }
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

    /// What a cell's resolution depends on besides its stage: its condition and the values
    /// of its param-setting axes.
    pub fn resolution_key(&self) -> String {
        let mut key = format!("{:?}", self.condition());
        for v in self.values.iter().filter(|v| v.sets_param()) {
            key.push('\0');
            key.push_str(&v.axis);
            key.push('=');
            key.push_str(&v.value.to_string());
        }
        key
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
    /// The cell of `combination`, at `rel` in its stage, called `id`; its resolution taken
    /// from `resolutions` when an earlier cell had the same key.
    pub(super) fn cell(
        &self,
        combination: &Combination<'_>,
        rel: String,
        id: String,
        stage_seed: u64,
        resolutions: &mut Resolutions,
    ) -> Result<CellPlan, SpecError> {
        let condition = combination.condition();
        let key = combination.resolution_key();
        let tail = match resolutions.by_key.get(&key) {
            Some(&t) => t,
            None => {
                let resolved = self.resolution(combination, condition, &id)?;
                resolutions.list.push(resolved);
                resolutions.by_key.insert(key, resolutions.list.len() - 1);
                resolutions.list.len() - 1
            }
        };
        let resolved = &resolutions.list[tail];
        let base = combination.base;
        let mut cell_axes = base.axes.clone();
        cell_axes.extend(combination.own().map(|v| (v.axis.clone(), v.shown.clone())));
        let seed = derive_seed(stage_seed, &rel);
        let head = self.head(combination, condition, &id, seed);
        let body = self
            .write_toml(&head, &id)
            .map(|h| join_halves(&h, &resolved.text))?;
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
            work: resolved.work.clone(),
            tail,
        })
    }

    /// The fields of the cell's config that are its own.
    fn head<'a>(
        &'a self,
        combination: &Combination<'a>,
        condition: Option<Condition>,
        id: &'a str,
        seed: u64,
    ) -> CellHead<'a> {
        let mut axes = toml::Table::new();
        for v in combination.values {
            axes.insert(v.axis.clone(), v.value.clone());
        }
        CellHead {
            experiment: &self.spec.experiment,
            stage: &self.stage.name,
            kind: self.kind.name(),
            cell: id,
            seed,
            condition,
            each_input: combination.base.each_input.as_deref(),
            axes,
        }
    }

    /// The params of `combination` resolved by the kind, and its config's tail.
    fn resolution(
        &self,
        combination: &Combination<'_>,
        condition: Option<Condition>,
        id: &str,
    ) -> Result<ConfigTail, SpecError> {
        let (params, work) = self.resolve(combination, condition, id)?;
        let tail = self.tail(params, &work);
        Ok(ConfigTail {
            text: self.write_toml(&tail, id)?,
            work,
        })
    }

    /// The fields of a config that follow from the stage and the resolved `params`.
    fn tail(&self, params: toml::Table, work: &CellWork) -> CellTail<'_> {
        CellTail {
            inputs: &self.stage.inputs,
            eval_sets: (self.eval_sets.iter())
                .filter(|s| work.eval_sets.contains(&s.name))
                .cloned()
                .collect(),
            code: self.code,
            params,
        }
    }

    /// `value` as TOML, or a located error naming cell `id`.
    fn write_toml(&self, value: &impl Serialize, id: &str) -> Result<String, SpecError> {
        toml::to_string(value).map_err(|e| {
            self.source.error_at(
                self.at,
                format!("cannot write the resolved config of {id}: {e}"),
            )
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::source::SpecSource;
    use std::path::Path;

    /// Every field of a cell's config in one struct, written at once: what the two halves
    /// joined must equal.
    #[derive(Serialize)]
    struct Whole<'a> {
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
        code: &'a CodeVersions,
        params: toml::Table,
    }

    #[test]
    fn halves_joined_are_the_whole_config() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../experiments");
        let mut checked = 0;
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let source = SpecSource::read(&path).unwrap();
            let spec = crate::load::load(&source).unwrap();
            let plan = crate::plan::plan(&source, &spec).unwrap();
            for stage in &plan.stages {
                for cell in &stage.cells {
                    let config: toml::Table = toml::from_str(&cell.config_text).unwrap();
                    let text = |k: &str| config.get(k).and_then(|v| v.as_str()).unwrap_or("");
                    let table = |k: &str| {
                        config
                            .get(k)
                            .and_then(|v| v.as_table())
                            .cloned()
                            .unwrap_or_default()
                    };
                    let inputs: Vec<InputRule> = config
                        .get("inputs")
                        .map(|v| v.clone().try_into().unwrap())
                        .unwrap_or_default();
                    let eval_sets: Vec<EvalSet> = config
                        .get("eval_sets")
                        .map(|v| v.clone().try_into().unwrap())
                        .unwrap_or_default();
                    let whole = Whole {
                        experiment: text("experiment"),
                        stage: text("stage"),
                        kind: text("kind"),
                        cell: text("cell"),
                        seed: cell.seed,
                        condition: cell.condition,
                        each_input: config.get("each_input").and_then(|v| v.as_str()),
                        axes: table("axes"),
                        inputs: &inputs,
                        eval_sets,
                        code: &stage.code,
                        params: table("params"),
                    };
                    let body = toml::to_string(&whole).unwrap();
                    assert!(
                        cell.config_text.ends_with(&body),
                        "{}: the config written in two halves differs from the whole",
                        cell.id
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{checked} cells");
    }
}
