//! `verify`: checks every cell of an experiment against the store — manifest present,
//! every checksum, the config hash, the recorded inputs — and reports every mismatch.

use crate::error::RunnerError;
use crate::plan::Plan;
use crate::provenance;
use crate::store::{CellState, Store};

/// What `verify` found for one cell.
enum Found {
    Ok,
    /// Verified, made by another revision than this binary's.
    OkOtherCode,
    Bad,
    Missing,
}

/// Checks one cell: its files, its config hash and the inputs it recorded; the report line.
fn check_one(
    plan: &Plan,
    store: &Store,
    cell: &crate::plan::CellPlan,
    now: &crate::manifest::Provenance,
) -> (Found, String) {
    match store.check(cell) {
        CellState::Complete(m) => {
            let stale_input = m.inputs.iter().flat_map(|i| &i.cells).find(|r| {
                plan.cell(&r.cell)
                    .and_then(|c| store.manifest(c).ok())
                    .is_none_or(|u| u.outputs_digest != r.outputs_digest)
            });
            match stale_input {
                Some(r) => (
                    Found::Bad,
                    format!("MISMATCH {}: input {} changed since", cell.id, r.cell),
                ),
                None if provenance::differs(&m.provenance, now) => (
                    Found::OkOtherCode,
                    format!(
                        "ok       {} (made by revision {}; this binary: {})",
                        cell.id,
                        provenance::shown(&m.provenance),
                        provenance::shown(now)
                    ),
                ),
                None => (Found::Ok, format!("ok       {}", cell.id)),
            }
        }
        CellState::Missing => (Found::Missing, format!("missing  {}", cell.id)),
        CellState::Stale(why) | CellState::Corrupt(why) => {
            (Found::Bad, format!("MISMATCH {}: {why}", cell.id))
        }
    }
}

/// Verifies the plan's cells; `Ok` with the report when everything that can run is
/// complete and verified.
pub fn verify(plan: &Plan, store: &Store) -> Result<String, RunnerError> {
    if !store.root.is_dir() {
        return Err(RunnerError::VerifyFailed(format!(
            "nothing to verify: {} does not exist",
            store.root.display()
        )));
    }
    use rayon::prelude::*;
    let now = provenance::current();
    let bar = crate::progress::checking("verify", plan.cells().count());
    // Each cell is checked on rayon's pool (its files hashed, its inputs' manifests read);
    // the lines are gathered in plan order.
    let cells: Vec<&crate::plan::CellPlan> = plan.cells().collect();
    let found: Vec<(Found, String)> = cells
        .par_iter()
        .map(|cell| {
            bar.inc(1);
            check_one(plan, store, cell, &now)
        })
        .collect();
    let mut report = String::new();
    let (mut ok, mut bad, mut missing, mut other_code) = (0, 0, 0, 0);
    for (found, line) in found {
        match found {
            Found::Ok => ok += 1,
            Found::OkOtherCode => {
                ok += 1;
                other_code += 1;
            }
            Found::Bad => bad += 1,
            Found::Missing => missing += 1,
        }
        report.push_str(&line);
        report.push('\n');
    }
    bar.finish_and_clear();
    report.push_str(&format!(
        "{ok} verified, {bad} mismatched, {missing} missing\n"
    ));
    if other_code > 0 {
        report.push_str(&format!(
            "{other_code} verified cells were made by another revision than this binary's ({})\n",
            provenance::shown(&now)
        ));
    }
    if bad > 0 || missing > 0 {
        Err(RunnerError::VerifyFailed(report))
    } else {
        Ok(report)
    }
}
