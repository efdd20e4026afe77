//! Choosing a stage's inputs from complete upstream cells by its rules: filter by
//! condition, rank by the mean of a table column (e.g. `evaluation.success`, ties by a
//! second one, `then_by`), keep the upstream cells that agree with the cell on every
//! parameter axis both have, then the top k — "the three best curriculum push policies by
//! evaluation success, ties broken by fewer mean steps" (docs/model.md §3). Remaining ties keep
//! plan order, so the choice is deterministic.

use crate::manifest::{InputRef, ManifestInput};
use crate::plan::{CellPlan, Plan, StagePlan};
use crate::spec::{InputRule, RankOrder};
use crate::stage::{GivenInputs, InputCell};
use crate::store::Store;
use crate::tables::column_mean;
use std::collections::HashMap;

/// The cells chosen for one rule of a stage, before per-cell `each` narrowing.
pub struct RuleChoice<'p> {
    /// The rule.
    pub rule: &'p InputRule,
    /// The candidate cells with their scores, best first when ranked (before the per-cell
    /// narrowing and `top`).
    pub cells: Vec<(&'p CellPlan, Option<f64>)>,
    /// Each candidate's position in `cells` by id: an `each` input is found in constant
    /// time, so a stage of C cells chooses its inputs in O(C), not O(C²).
    by_id: HashMap<&'p str, usize>,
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
                let mean_of = |cell: &CellPlan, by: &str| {
                    let (table, column) = by.split_once('.').expect("checked by the planner");
                    let path = store.cell_dir(cell).join(format!("{table}.parquet"));
                    column_mean(&path, column)
                };
                let mut keys = Vec::with_capacity(cells.len());
                for (cell, score) in cells.iter_mut() {
                    let s = mean_of(cell, rank_by)?;
                    *score = Some(s);
                    // Best first; NaN (an empty table) last.
                    let primary = if rule.order == RankOrder::Highest {
                        -s
                    } else {
                        s
                    };
                    let primary = if primary.is_nan() {
                        f64::INFINITY
                    } else {
                        primary
                    };
                    let tie = match &rule.then_by {
                        Some(by) => mean_of(cell, by)?,
                        None => 0.0,
                    };
                    keys.push((primary, if tie.is_nan() { f64::INFINITY } else { tie }));
                }
                // Ties of both keys keep plan order (a stable sort).
                let mut order: Vec<usize> = (0..cells.len()).collect();
                order.sort_by(|&a, &b| {
                    keys[a]
                        .0
                        .total_cmp(&keys[b].0)
                        .then(keys[a].1.total_cmp(&keys[b].1))
                });
                cells = order.into_iter().map(|i| cells[i]).collect();
            }
            let by_id = cells
                .iter()
                .enumerate()
                .map(|(k, (c, _))| (c.id.as_str(), k))
                .collect();
            Ok(RuleChoice { rule, cells, by_id })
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
        let rule = choice.rule;
        let chosen: Vec<&(&CellPlan, Option<f64>)> = if rule.each {
            let found = cell
                .each_input
                .as_deref()
                .and_then(|id| choice.by_id.get(id));
            found.map(|&k| &choice.cells[k]).into_iter().collect()
        } else {
            choice
                .cells
                .iter()
                .filter(|(c, _)| axes_agree(cell, c))
                .take(rule.top.unwrap_or(usize::MAX))
                .collect()
        };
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

/// Whether an upstream cell agrees with `cell` on every parameter axis both have (the
/// `sheep.preset` of a readings study): a cell reads the upstream cells of its own world.
/// Conditions are chosen by the rule and replicates never pair.
fn axes_agree(cell: &CellPlan, upstream: &CellPlan) -> bool {
    upstream
        .axes
        .iter()
        .filter(|(k, _)| k != "condition" && k != "seed")
        .all(|(k, v)| cell.axes.iter().all(|(k2, v2)| k2 != k || v2 == v))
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
                .cell(&r.cell)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::{run, RunOptions};
    use crate::source::SpecSource;
    use shepherd_sim::evaluate::evaluate_on_seeds;
    use shepherd_sim::herding::{HerdingEnvParams, HerdingPreset};
    use shepherd_sim::params::SheepParams;
    use shepherd_sim::strombom::{StrombomDog, StrombomParams};

    const OFFSETS: [f64; 4] = [0.5, 1.0, 4.0, 10.0];

    const SPEC: &str = r#"
experiment = "select"
[eval_sets.herding]
scenarios = 6

[[stage]]
name = "baseline"
kind = "strombom-eval"
grid.params."strombom.collect_offset" = [0.5, 1.0, 4.0, 10.0]
params.eval_set = "herding"
params.env = { preset = "simplified", t_max_decisions = 30 }

"#;

    /// The consumers of the baseline, planned (not run) over the baseline's stored cells.
    const CONSUMERS: &str = r#"
[[stage]]
name = "best"
kind = "mode-train"
[[stage.inputs]]
name = "push_policy"
from = "baseline"
rank_by = "evaluation.steps"
order = "lowest"
top = 2

[[stage]]
name = "per-cell"
kind = "push-eval"
params.eval_set = "herding"
[[stage.inputs]]
name = "policy"
from = "baseline"
each = true
"#;

    #[test]
    fn top_k_by_a_table_mean_matches_an_independent_evaluation() {
        let dir = tempfile::tempdir().unwrap();
        let source = SpecSource {
            file: "select.toml".into(),
            text: SPEC.into(),
        };
        let baseline_plan =
            crate::plan::plan(&source, &crate::load::load(&source).unwrap()).unwrap();
        let store = Store::new(dir.path(), &baseline_plan.experiment);
        let options = RunOptions {
            jobs: 2,
            force: false,
            shard: None,
            only: None,
            lease: None,
        };
        let summary = run(
            &baseline_plan,
            &store,
            &options,
            &crate::provenance::current(),
        )
        .unwrap();
        assert_eq!(summary.computed, 4);
        let source = SpecSource {
            file: "select.toml".into(),
            text: format!("{SPEC}{CONSUMERS}"),
        };
        let plan = crate::plan::plan(&source, &crate::load::load(&source).unwrap()).unwrap();

        // The same evaluation, straight from the simulator.
        let mut env = HerdingEnvParams::preset(HerdingPreset::Simplified);
        env.t_max_decisions = 30;
        let seeds = plan.eval_sets[0].scenario_seeds();
        let mut means: Vec<(usize, f64)> = OFFSETS
            .iter()
            .enumerate()
            .map(|(i, &collect_offset)| {
                let params = StrombomParams {
                    collect_offset,
                    ..StrombomParams::default()
                };
                let mut dog = StrombomDog::new(params).unwrap();
                let outcomes =
                    evaluate_on_seeds(&env, &SheepParams::default(), &mut dog, &seeds).unwrap();
                let steps: u32 = outcomes.iter().map(|o| o.steps).sum();
                (i, f64::from(steps) / outcomes.len() as f64)
            })
            .collect();
        means.sort_by(|a, b| a.1.total_cmp(&b.1));

        let best = plan.stage("best").unwrap();
        let choices = choose(&plan, best, &store).unwrap();
        let baseline = &plan.stage("baseline").unwrap().cells;
        let chosen: Vec<(&str, f64)> = choices[0].cells[..2]
            .iter()
            .map(|(c, s)| (c.id.as_str(), s.unwrap()))
            .collect();
        let expected: Vec<(&str, f64)> = means[..2]
            .iter()
            .map(|&(i, m)| (baseline[i].id.as_str(), m))
            .collect();
        assert_eq!(chosen, expected);

        // What a cell is given and what its manifest records.
        let (given, recorded) = cell_inputs(&plan, &store, &choices, &best.cells[0]).unwrap();
        assert_eq!(given[0].0, "push_policy");
        let given_ids: Vec<&str> = given[0].1.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(
            given_ids,
            [expected[0].0, expected[1].0],
            "the top 2, best first"
        );
        assert!(given[0].1[0].file("evaluation.parquet").exists());
        let upstream = baseline.iter().find(|c| c.id == expected[0].0).unwrap();
        assert_eq!(
            recorded[0].cells[0].outputs_digest,
            store.manifest(upstream).unwrap().outputs_digest
        );

        // `each`: one cell per upstream cell, given exactly that cell.
        let per = plan.stage("per-cell").unwrap();
        assert_eq!(per.cells.len(), 4);
        assert_eq!(per.cells[2].id, "per-cell/strombom.collect_offset-4.0");
        let choices = choose(&plan, per, &store).unwrap();
        let (given, _) = cell_inputs(&plan, &store, &choices, &per.cells[2]).unwrap();
        assert_eq!(given[0].1.len(), 1);
        assert_eq!(given[0].1[0].id, "baseline/strombom.collect_offset-4.0");
    }
}
