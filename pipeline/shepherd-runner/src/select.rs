//! Choosing a stage's inputs from complete upstream cells by its rules: filter by
//! condition, rank by the mean of a table column (e.g. `scenarios.success`), keep the top
//! k — "the three best curriculum push policies by evaluation success" (SPEC §3).
//! Ties keep plan order, so the choice is deterministic.

use crate::manifest::{InputRef, ManifestInput};
use crate::plan::{CellPlan, Plan, StagePlan};
use crate::spec::{InputRule, RankOrder};
use crate::stage::{GivenInputs, InputCell};
use crate::store::Store;
use crate::tables::column_mean;

/// The cells chosen for one rule of a stage, before per-cell `each` narrowing.
pub struct RuleChoice<'p> {
    /// The rule.
    pub rule: &'p InputRule,
    /// The chosen cells with their scores, best first when ranked.
    pub cells: Vec<(&'p CellPlan, Option<f64>)>,
}

/// Applies every input rule of `stage` (its upstream stages must be complete).
pub fn choose<'p>(
    plan: &'p Plan,
    stage: &'p StagePlan,
    store: &Store,
) -> anyhow::Result<Vec<RuleChoice<'p>>> {
    stage
        .inputs
        .iter()
        .map(|rule| {
            let upstream = plan
                .stage(&rule.from)
                .ok_or_else(|| anyhow::anyhow!("no stage {:?}", rule.from))?;
            let mut cells: Vec<(&CellPlan, Option<f64>)> = upstream
                .cells
                .iter()
                .filter(|c| rule.condition.is_none() || c.condition == rule.condition)
                .map(|c| (c, None))
                .collect();
            if let Some(rank_by) = &rule.rank_by {
                let (table, column) = rank_by.split_once('.').expect("checked by the planner");
                for (cell, score) in cells.iter_mut() {
                    let path = store.cell_dir(cell).join(format!("{table}.parquet"));
                    *score = Some(column_mean(&path, column)?);
                }
                // Best first; NaN (an empty table) last; ties in plan order (stable sort).
                cells.sort_by(|(_, a), (_, b)| {
                    let key = |s: &Option<f64>| {
                        let v = s.unwrap_or(f64::NAN);
                        let v = if rule.order == RankOrder::Highest {
                            -v
                        } else {
                            v
                        };
                        if v.is_nan() {
                            f64::INFINITY
                        } else {
                            v
                        }
                    };
                    key(a).total_cmp(&key(b))
                });
            }
            if let Some(top) = rule.top {
                cells.truncate(top);
            }
            Ok(RuleChoice { rule, cells })
        })
        .collect()
}

/// One cell's inputs: what the kind reads (with upstream directories and their own
/// inputs) and what its manifest records.
pub fn cell_inputs(
    plan: &Plan,
    store: &Store,
    choices: &[RuleChoice<'_>],
    cell: &CellPlan,
) -> anyhow::Result<(GivenInputs, Vec<ManifestInput>)> {
    let mut given = Vec::new();
    let mut recorded = Vec::new();
    for choice in choices {
        let chosen: Vec<&(&CellPlan, Option<f64>)> = choice
            .cells
            .iter()
            .filter(|(c, _)| !choice.rule.each || cell.each_input.as_deref() == Some(&c.id))
            .collect();
        let mut cells = Vec::new();
        let mut refs = Vec::new();
        for (upstream, score) in chosen {
            let m = store.manifest(upstream)?;
            // NaN (an empty table) is recorded as no score: JSON has no NaN.
            let score = score.filter(|s| !s.is_nan());
            refs.push(InputRef {
                cell: upstream.id.clone(),
                outputs_digest: m.outputs_digest.clone(),
                score,
            });
            cells.push(input_cell(plan, store, upstream, score)?);
        }
        given.push((choice.rule.name.clone(), cells));
        recorded.push(ManifestInput {
            name: choice.rule.name.clone(),
            cells: refs,
        });
    }
    Ok((given, recorded))
}

/// A complete cell as an input, with its own inputs read from its manifest.
fn input_cell(
    plan: &Plan,
    store: &Store,
    cell: &CellPlan,
    score: Option<f64>,
) -> anyhow::Result<InputCell> {
    let m = store.manifest(cell)?;
    let mut inputs = Vec::new();
    for input in &m.inputs {
        for r in &input.cells {
            let upstream = plan
                .cells()
                .find(|c| c.id == r.cell)
                .ok_or_else(|| anyhow::anyhow!("{} names unknown input {}", cell.id, r.cell))?;
            inputs.push(input_cell(plan, store, upstream, r.score)?);
        }
    }
    Ok(InputCell {
        id: cell.id.clone(),
        stage: cell.stage.clone(),
        dir: store.cell_dir(cell),
        condition: cell.condition,
        score,
        inputs,
    })
}
