//! `shepherd status SPEC`: per stage, how many cells are complete (by their manifests and
//! file sizes; `verify` checks every checksum), claimed (by whom),
//! failed (with the error the failing runner recorded), or not started; and, when the
//! experiment was submitted to Slurm, the job ids of its stages.

use crate::claims;
use crate::plan::Plan;
use crate::slurm;
use crate::store::{CellState, Store};
use std::fmt::Write;

/// One stage's cells by state.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct StageStatus {
    pub stage: String,
    pub cells: usize,
    pub complete: usize,
    /// Cell id and claimant, for cells being computed.
    pub claimed: Vec<(String, String)>,
    /// Cell id and recorded error, for cells whose last attempt failed.
    pub failed: Vec<(String, String)>,
    /// Cells neither complete, claimed nor failed (stale ones included).
    pub not_started: usize,
}

/// The status of every stage of `plan` in `store`.
pub fn stages(plan: &Plan, store: &Store) -> Vec<StageStatus> {
    let bar = crate::progress::checking("status", plan.cells().count());
    let stages = plan
        .stages
        .iter()
        .map(|stage| {
            let mut s = StageStatus {
                stage: stage.name.clone(),
                cells: stage.cells.len(),
                ..StageStatus::default()
            };
            for cell in &stage.cells {
                bar.inc(1);
                if matches!(store.check_sizes(cell), CellState::Complete(_)) {
                    s.complete += 1;
                } else if let Some(by) = claims::holder(&store.root, cell) {
                    let state = by
                        .stale(None)
                        .map_or_else(|| by.shown(), |why| format!("abandoned: {why}"));
                    s.claimed.push((cell.id.clone(), state));
                } else if let Some(error) = claims::recorded_failure(&store.root, cell) {
                    s.failed.push((cell.id.clone(), error));
                } else {
                    s.not_started += 1;
                }
            }
            s
        })
        .collect();
    bar.finish_and_clear();
    stages
}

/// The text `status` prints.
pub fn render(plan: &Plan, store: &Store) -> String {
    let jobs = slurm::submitted(store);
    let mut out = format!("{} ({})\n", plan.experiment, store.root.display());
    let _ = writeln!(
        out,
        "{:<20} {:>6} {:>9} {:>8} {:>7} {:>12}  slurm job",
        "stage", "cells", "complete", "claimed", "failed", "not started"
    );
    for s in stages(plan, store) {
        let job = jobs.get(&s.stage).cloned().unwrap_or_default();
        let _ = writeln!(
            out,
            "{:<20} {:>6} {:>9} {:>8} {:>7} {:>12}  {job}",
            s.stage,
            s.cells,
            s.complete,
            s.claimed.len(),
            s.failed.len(),
            s.not_started
        );
        for (cell, by) in &s.claimed {
            let _ = writeln!(out, "  claimed {cell}: {by}");
        }
        for (cell, error) in &s.failed {
            let _ = writeln!(out, "  failed  {cell}: {error}");
        }
    }
    out.push_str("(complete: manifest, config hash and file sizes; `shepherd verify` checks every checksum)\n");
    out
}
