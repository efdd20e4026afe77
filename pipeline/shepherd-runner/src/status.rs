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

/// What `status` found for one cell.
enum Found {
    Complete,
    Claimed(String),
    Failed(String),
    NotStarted,
}

/// The status of every stage of `plan` in `store`. The cells are read on rayon's pool (the
/// work is one manifest and a few `stat`s per cell, mostly waiting on the file system) and
/// counted in plan order.
pub fn stages(plan: &Plan, store: &Store) -> Vec<StageStatus> {
    use rayon::prelude::*;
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
            let found: Vec<Found> = stage
                .cells
                .par_iter()
                .map(|cell| {
                    bar.inc(1);
                    if matches!(store.check_sizes(cell), CellState::Complete(_)) {
                        Found::Complete
                    } else if let Some(by) = claims::holder(&store.root, cell) {
                        Found::Claimed(
                            by.stale(None)
                                .map_or_else(|| by.shown(), |why| format!("abandoned: {why}")),
                        )
                    } else if let Some(error) = claims::recorded_failure(&store.root, cell) {
                        Found::Failed(error)
                    } else {
                        Found::NotStarted
                    }
                })
                .collect();
            for (cell, found) in stage.cells.iter().zip(found) {
                match found {
                    Found::Complete => s.complete += 1,
                    Found::Claimed(by) => s.claimed.push((cell.id.clone(), by)),
                    Found::Failed(error) => s.failed.push((cell.id.clone(), error)),
                    Found::NotStarted => s.not_started += 1,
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
