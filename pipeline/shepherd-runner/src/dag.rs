//! The stage graph: names, kinds, references to other stages and input rules checked;
//! stages ordered so every stage comes after those it depends on; cycles refused, named.

use crate::error::SpecError;
use crate::names::{check_component, check_name};
use crate::source::{KeyPath, SpecSource};
use crate::spec::{ExperimentSpec, StageSpec};
use crate::stage::DynStageKind;
use crate::stages;
use std::collections::HashMap;

/// `needs` and every `inputs[].from`, first appearance first.
pub(crate) fn depends_on(stage: &StageSpec) -> Vec<String> {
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
pub(crate) fn check_stages(
    source: &SpecSource,
    spec: &ExperimentSpec,
) -> Result<Vec<&'static dyn DynStageKind>, SpecError> {
    if spec.stages.is_empty() {
        return Err(source.error_at(
            &KeyPath::root(),
            "the experiment has no `[[stage]]`: there is nothing to run",
        ));
    }
    let mut kinds = Vec::new();
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for (i, stage) in spec.stages.iter().enumerate() {
        let at = KeyPath::root().key("stage").index(i);
        check_name(&stage.name).map_err(|e| source.error_at(&at.key("name"), e.to_string()))?;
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
            check_name(&rule.name).map_err(|e| source.error_at(&rat.key("name"), e.to_string()))?;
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
            if rule.then_by.is_some() && rule.rank_by.is_none() {
                return Err(source.error_at(&rat.key("then_by"), "`then_by` needs `rank_by`"));
            }
            for (key, value) in [("rank_by", &rule.rank_by), ("then_by", &rule.then_by)] {
                let Some(value) = value else { continue };
                let ok = value
                    .split_once('.')
                    .is_some_and(|(t, c)| check_component(t).is_ok() && !c.is_empty());
                if !ok {
                    return Err(source.error_at(
                        &rat.key(key),
                        "must be \"<table>.<column>\", e.g. \"evaluation.success\"",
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
            if !kind.inputs().contains(&rule.name.as_str()) {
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
    check_rankings(source, spec, &kinds)?;
    for key in spec.defaults.keys() {
        if !kinds.iter().any(|k| k.param_keys().contains(&key.as_str())) {
            let mut known: Vec<&str> = kinds.iter().flat_map(|k| k.param_keys()).copied().collect();
            known.sort_unstable();
            known.dedup();
            return Err(source.error_at(
                &KeyPath::root().key("defaults").key(key),
                format!(
                    "no stage of this experiment takes this parameter (they take: [{}])",
                    known.join(", ")
                ),
            ));
        }
    }
    Ok(kinds)
}

/// Every `rank_by` and `then_by` names a table and column the upstream kind writes (the
/// table contract of `shepherd_report::contract`), so a typo stops the plan, not a run.
fn check_rankings(
    source: &SpecSource,
    spec: &ExperimentSpec,
    kinds: &[&'static dyn DynStageKind],
) -> Result<(), SpecError> {
    for (i, stage) in spec.stages.iter().enumerate() {
        for (j, rule) in stage.inputs.iter().enumerate() {
            let Some(upstream) = spec.stages.iter().position(|s| s.name == rule.from) else {
                continue;
            };
            let kind = kinds[upstream].name();
            let tables = shepherd_report::contract::required_tables(kind);
            for (key, value) in [("rank_by", &rule.rank_by), ("then_by", &rule.then_by)] {
                let Some((table, column)) = value.as_deref().and_then(|v| v.split_once('.')) else {
                    continue;
                };
                let known: Vec<String> = tables
                    .iter()
                    .flat_map(|t| {
                        t.columns
                            .iter()
                            .chain(t.optional)
                            .map(move |(c, _)| format!("{}.{c}", t.table))
                    })
                    .collect();
                if !known.iter().any(|k| *k == format!("{table}.{column}")) {
                    let at = KeyPath::root()
                        .key("stage")
                        .index(i)
                        .key("inputs")
                        .index(j)
                        .key(key);
                    return Err(source.error_at(
                        &at,
                        format!(
                            "stage {:?} (kind {kind}) writes no such column; it writes: [{}]",
                            rule.from,
                            known.join(", ")
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Stage indices in dependency order, ties in file order; a cycle is an error naming it.
pub(crate) fn dependency_order(
    source: &SpecSource,
    spec: &ExperimentSpec,
) -> Result<Vec<usize>, SpecError> {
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
