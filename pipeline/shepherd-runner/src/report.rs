//! The report of an experiment, shared by `shepherd report` and the `report`
//! stage: gather the cells ([`crate::report_input`]), render them with
//! [`shepherd_report::render_report`], write the files it returns (`report.md`,
//! `report.html`, `tables/*.csv`, `figures/*`) through the pipeline's one atomic writer,
//! and describe what was written in a [`ReportRecord`] (the `report` stage's
//! `report.json`).
//!
//! The report is a view over the artifacts, not a cell's output: it goes to
//! `reports/<experiment>/` next to the artifacts directory (`reports/` of the working
//! directory for the default `artifacts`, the repository root under `just`), so a run into
//! a scratch store never writes over the committed reports.

use crate::error::RunnerError;
use crate::plan::Plan;
use crate::report_input::{self, MissingCell, UsedCell};
use crate::store::{CellState, Store};
use serde::{Deserialize, Serialize};
use shepherd_report::ReportError;
use std::path::{Path, PathBuf};

/// The file a `report` stage cell writes.
pub const RECORD: &str = "report.json";

/// Where an experiment's report goes by default: `reports/<experiment>/` beside the
/// artifacts directory of `store` (`<artifacts>/<experiment>`): for `artifacts`,
/// `reports/<experiment>`; for `/scratch/store`, `/scratch/reports/<experiment>`.
pub fn default_dir(store: &Store, experiment: &str) -> PathBuf {
    let artifacts = store.root.parent().unwrap_or(Path::new(""));
    artifacts
        .parent()
        .unwrap_or(Path::new(""))
        .join("reports")
        .join(experiment)
}

/// What a report was made of. Deterministic (no timings), so a `report` cell's outputs
/// are byte-identical between runs over the same artifacts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportRecord {
    /// The experiment.
    pub experiment: String,
    /// The directory the report was written to, as given.
    pub out_dir: String,
    /// The files written, relative to `out_dir`.
    pub files: Vec<String>,
    /// Complete cells read, with their outputs digests.
    pub cells_read: Vec<UsedCell>,
    /// Cells named as missing in the report, with why.
    pub missing: Vec<MissingCell>,
    /// Stage kinds the report covers of which the experiment has no cell.
    pub kinds_not_run: Vec<String>,
}

/// What writing a report did, for the command line.
pub struct ReportOutcome {
    /// The record.
    pub record: ReportRecord,
    /// How many cells entered the statistics.
    pub cells_used: usize,
    /// The sum of the complete cells' wall times (from their manifests), seconds.
    pub summed_cell_wall_seconds: Option<f64>,
    /// The first cell's start to the last cell's end (from their manifests), seconds.
    pub elapsed_wall_seconds: Option<f64>,
    /// The `report` stage cell whose report was current and kept, if one was.
    pub written_by_stage: Option<String>,
}

/// Writes the report of `plan`'s cells in `store` into `out_dir`. With no complete cell nothing is written and the report crate's error
/// comes back as bad input (exit status 2).
///
/// With `reuse_stage_report`, a report that a complete `report` stage cell already wrote
/// into `out_dir` from exactly the cells the store holds now (same ids, same outputs
/// digests, same missing cells) *and* with the rendering code compiled now (its
/// `report.md` names [`shepherd_report::RENDERER`]) *and* naming the revisions that made
/// those cells now is kept as it is: `run` then `report` does the work once, a change to
/// the report code always rewrites the report, and so does a cell recomputed to the same
/// bytes by another build (its digests are unchanged, the header's revisions are not).
pub fn write(
    plan: &Plan,
    store: &Store,
    out_dir: &Path,
    reuse_stage_report: bool,
) -> Result<ReportOutcome, RunnerError> {
    let gathered = report_input::gather(plan, store).map_err(|e| {
        RunnerError::RunFailed(format!(
            "while reading the artifacts of {}: {e:#}",
            plan.experiment
        ))
    })?;
    let summed_cell_wall_seconds = gathered.input.total_wall_seconds;
    let elapsed_wall_seconds = gathered.input.elapsed_wall_seconds;
    if reuse_stage_report {
        if let Some((cell, record)) = stage_record(plan, store, out_dir, &gathered) {
            return Ok(ReportOutcome {
                cells_used: record.cells_read.len(),
                record,
                summed_cell_wall_seconds,
                elapsed_wall_seconds,
                written_by_stage: Some(cell),
            });
        }
    }
    let summary = shepherd_report::render_report(&gathered.input).map_err(|e| match e {
        ReportError::NoCompleteCells { .. } => {
            const SHOWN: usize = 20;
            let mut why: Vec<String> = gathered
                .missing
                .iter()
                .take(SHOWN)
                .map(|m| format!("\n  {}: {}", m.cell, m.reason))
                .collect();
            if gathered.missing.len() > SHOWN {
                why.push(format!("\n  and {} more", gathered.missing.len() - SHOWN));
            }
            RunnerError::BadInput(format!(
                "no report written: {e}\nthe store ({}) says:{}",
                store.root.display(),
                why.concat()
            ))
        }
        other => RunnerError::RunFailed(format!(
            "while rendering the report of {}: {other}",
            plan.experiment
        )),
    })?;
    for file in &summary.files {
        let path = out_dir.join(&file.path);
        let written = path
            .parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|()| shepherd_files::write_bytes(&path, &file.bytes));
        written.map_err(|e| {
            RunnerError::RunFailed(format!(
                "while writing the report of {}: {e} ({})",
                plan.experiment,
                path.display()
            ))
        })?;
    }
    let mut files: Vec<String> = summary.files.iter().map(|f| f.path.clone()).collect();
    files.sort();
    // The store's reason for the cells it does not hold complete; the report's own for
    // complete cells it could not use (e.g. without their contract table).
    let mut missing = gathered.missing.clone();
    for m in &summary.missing {
        if !missing.iter().any(|g| g.cell == m.cell_id) {
            missing.push(MissingCell {
                cell: m.cell_id.clone(),
                reason: m.reason.clone(),
            });
        }
    }
    Ok(ReportOutcome {
        record: ReportRecord {
            experiment: plan.experiment.clone(),
            out_dir: out_dir.to_string_lossy().into_owned(),
            files,
            cells_read: gathered.complete,
            missing,
            kinds_not_run: summary.not_run,
        },
        cells_used: summary.cells_used,
        summed_cell_wall_seconds,
        elapsed_wall_seconds,
        written_by_stage: None,
    })
}

/// Whether the report in `out_dir` names the rendering code compiled into this binary and,
/// in its header, exactly `revisions` (the revisions of the cells it would be made from).
fn rendered_by_this_code_from(out_dir: &Path, revisions: &str) -> bool {
    std::fs::read_to_string(out_dir.join("report.md")).is_ok_and(|md| {
        md.contains(shepherd_report::RENDERER) && md.contains(&format!("`{revisions}`"))
    })
}

/// A complete `report` stage cell whose `report.json` describes a report in `out_dir`
/// over exactly the cells gathered now, and its record.
fn stage_record(
    plan: &Plan,
    store: &Store,
    out_dir: &Path,
    gathered: &report_input::Gathered,
) -> Option<(String, ReportRecord)> {
    // The same cells missing: every one the store lacks, and beyond them only complete
    // cells the report itself refused (e.g. without their contract table).
    let same_missing = |record: &ReportRecord| {
        gathered
            .missing
            .iter()
            .all(|g| record.missing.iter().any(|m| m.cell == g.cell))
            && record.missing.iter().all(|m| {
                gathered.missing.iter().any(|g| g.cell == m.cell)
                    || gathered.complete.iter().any(|c| c.cell == m.cell)
            })
    };
    plan.stages
        .iter()
        .filter(|s| s.kind.name() == report_input::REPORT_KIND)
        .flat_map(|s| &s.cells)
        .filter(|c| matches!(store.check(c), CellState::Complete(_)))
        .find_map(|c| {
            let bytes = std::fs::read(store.cell_dir(c).join(RECORD)).ok()?;
            let record: ReportRecord = serde_json::from_slice(&bytes).ok()?;
            let current = Path::new(&record.out_dir) == out_dir
                && record.cells_read == gathered.complete
                && same_missing(&record)
                && record.files.iter().all(|f| out_dir.join(f).is_file())
                && rendered_by_this_code_from(out_dir, &gathered.input.git_revision);
            current.then(|| (c.id.clone(), record))
        })
}
