//! The one imputation of a failed episode's task time: the full step budget T_max·τ_max of
//! its env, whatever ended it (a failure that ran out of decisions early would otherwise
//! look fast). Every comparison of task time that decides a verdict reads runs imputed here
//! ([`TIME_CAPPED`]); the solved-only time ([`crate::evaluation::LENGTH_SOLVED`]) is the
//! labelled secondary column.

use std::collections::BTreeMap;

use crate::evaluation::Metric;
use crate::input::{CellInput, ExperimentInput};
use crate::runs::{cell_of, EvalRun};

/// Task time with a failure at the full step budget: the time to the goal, capped. Read
/// from runs imputed by [`capped`].
pub const TIME_CAPPED: Metric = Metric {
    key: "time_capped",
    label: "steps to the goal (a failure at the full budget)",
    ..crate::evaluation::LENGTH
};

/// The step budget T_max·τ_max of a cell's main env (`main.*`, or `env.*` for the
/// Strömbom dog).
pub fn step_budget(cell: &CellInput) -> Option<f64> {
    ["main", "env"].iter().find_map(|env| {
        let get = |key: &str| -> Option<f64> {
            cell.config_summary
                .get(&format!("{env}.{key}"))?
                .parse()
                .ok()
        };
        Some(get("t_max_decisions")? * get("tau_max")?)
    })
}

/// A run with every failure's length set to `budget` (unchanged if the budget is unknown).
pub fn capped(run: &EvalRun, budget: f64) -> EvalRun {
    let mut c = run.clone();
    for (length, success) in c.length.iter_mut().zip(&run.success) {
        if !success && budget.is_finite() {
            *length = budget;
        }
    }
    c
}

/// Every run of `runs` imputed at its own cell's budget.
pub fn capped_runs(input: &ExperimentInput, runs: &[&EvalRun]) -> Vec<EvalRun> {
    let cells: BTreeMap<&str, &CellInput> = input
        .cells
        .iter()
        .map(|c| (c.cell_id.as_str(), c))
        .collect();
    runs.iter()
        .map(|r| {
            let budget = cells
                .get(cell_of(&r.cell_id))
                .and_then(|c| step_budget(c))
                .unwrap_or(f64::NAN);
            capped(r, budget)
        })
        .collect()
}
