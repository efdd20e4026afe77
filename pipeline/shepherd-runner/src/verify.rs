//! `verify`: checks every cell of an experiment against the store — manifest present,
//! every checksum, the config hash, the recorded inputs — and reports every mismatch.

use crate::error::RunnerError;
use crate::plan::Plan;
use crate::provenance;
use crate::store::{CellState, Store};

/// Verifies the plan's cells; `Ok` with the report when everything that can run is
/// complete and verified.
pub fn verify(plan: &Plan, store: &Store) -> Result<String, RunnerError> {
    if !store.root.is_dir() {
        return Err(RunnerError::VerifyFailed(format!(
            "nothing to verify: {} does not exist",
            store.root.display()
        )));
    }
    let mut report = String::new();
    let (mut ok, mut bad, mut missing) = (0, 0, 0);
    let (now, mut other_code) = (provenance::current(), 0);
    let bar = crate::progress::checking("verify", plan.cells().count());
    for stage in &plan.stages {
        for cell in &stage.cells {
            bar.inc(1);
            let line = match store.check(cell) {
                CellState::Complete(m) => {
                    let stale_input = m.inputs.iter().flat_map(|i| &i.cells).find(|r| {
                        plan.cell(&r.cell)
                            .and_then(|c| store.manifest(c).ok())
                            .is_none_or(|u| u.outputs_digest != r.outputs_digest)
                    });
                    match stale_input {
                        Some(r) => {
                            bad += 1;
                            format!("MISMATCH {}: input {} changed since", cell.id, r.cell)
                        }
                        None => {
                            ok += 1;
                            if provenance::differs(&m.provenance, &now) {
                                other_code += 1;
                                format!(
                                    "ok       {} (made by revision {}; this binary: {})",
                                    cell.id,
                                    provenance::shown(&m.provenance),
                                    provenance::shown(&now)
                                )
                            } else {
                                format!("ok       {}", cell.id)
                            }
                        }
                    }
                }
                CellState::Missing => {
                    missing += 1;
                    format!("missing  {}", cell.id)
                }
                CellState::Stale(why) | CellState::Corrupt(why) => {
                    bad += 1;
                    format!("MISMATCH {}: {why}", cell.id)
                }
            };
            report.push_str(&line);
            report.push('\n');
        }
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
