//! The axes crossed on every base: the grid's conditions, its parameter overrides (dotted
//! paths into `params`) and its seeds, each value with the path component it gives the
//! cell id and where it was written; repeats refused.

use super::bases::Base;
use super::StageGrid;
use crate::error::SpecError;
use crate::names::{check_component, check_name};
use crate::source::{KeyPath, SpecSource};

/// One value along one axis, with where it was written.
#[derive(Clone)]
pub(super) struct AxisValue {
    pub axis: String,
    pub shown: String,
    pub component: String,
    pub value: toml::Value,
    pub at: KeyPath,
}

impl AxisValue {
    /// Whether the value sets a parameter (the condition and seed axes do not).
    pub fn sets_param(&self) -> bool {
        self.axis != "condition" && self.axis != "seed"
    }
}

impl StageGrid<'_> {
    /// The stage's axes in order: conditions, parameter overrides, seeds, each checked for
    /// repeats.
    pub(super) fn axes(&self) -> Result<Vec<Vec<AxisValue>>, SpecError> {
        let (source, stage) = (self.source, self.stage);
        let grid_at = self.at.key("grid");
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
                _ => {
                    return Err(source.error_at(&vat, "an axis must be a non-empty list of values"))
                }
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
            // A map of the values seen, not a scan of them: an axis of 25,000 seeds is
            // checked in linear time.
            let mut seen: std::collections::HashMap<&str, usize> =
                std::collections::HashMap::with_capacity(values.len());
            for (k, v) in values.iter().enumerate() {
                if let Some(&first) = seen.get(v.component.as_str()) {
                    return Err(source.error_at(
                        &v.at,
                        format!(
                            "duplicate cell id: this value repeats entry {first} of the axis ({:?})",
                            v.component
                        ),
                    ));
                }
                seen.insert(&v.component, k);
            }
        }
        Ok(axes)
    }

    /// Refuses an axis that the `each` input's cell also has when none of its values is
    /// that cell's value: the cell would silently drop out of the stage.
    pub(super) fn check_inherited(
        &self,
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
                    return Err(self.source.error_at(
                        &first.at,
                        format!(
                            "the `each` input's cell {} has {} = {shown}, which this axis does \
                             not list ([{}]): an inherited axis is matched, not crossed",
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

/// The Cartesian product of the axes, the last axis varying fastest.
pub(super) fn product(axes: &[Vec<AxisValue>]) -> Vec<Vec<AxisValue>> {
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
