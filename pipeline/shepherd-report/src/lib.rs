//! The report stage of the shepherding reproduction: from the tables of an
//! experiment's cells to `report.md`, a self-contained `report.html`, `tables/*.csv` and
//! `figures/*.svg` + `*.png`.
//!
//! The runner reads each cell's Parquet tables and calls [`write_report`] with an
//! [`ExperimentInput`]; this crate does no other I/O. The table contract (which kind
//! writes which columns, which are optional, which axes a cell carries) is in
//! [`contract`]. Missing or incomplete cells are named in the report and never averaged
//! over; a stage of the paper's protocol without cells is reported as not run yet; a kind
//! the report does not know is listed as not analysed; an experiment without a single
//! complete cell is an error.
//!
//! Every result belongs to a [`group::Group`]: who produced it (curriculum,
//! non-curriculum, a reference selector, the Strömbom dog) and its variant (the cell's
//! parameter axes, plus the stage where an experiment has several stages of one kind).
//! Tables and figures keep variants apart; curriculum is compared with non-curriculum
//! within a variant, a learned group with the references whose variant it meets.
//!
//! The report, in order: the experiment's description and Table 1 reading; missing cells;
//! the paper's numbers beside ours (faithful variant, greedy beside it, the improved
//! variant as not in the paper); SPEC §1's readings table when the cells hold several
//! Table 1 readings; pushing; mode selection (with Fig 4 for every selector and why greedy
//! fails); the learned selector against the reference selectors and the Strömbom dog,
//! paired per scenario; the Strömbom dog; configuration, provenance, methods.
//!
//! Reading order: [`inventory`] sorts the cells, [`group`] names their groups, [`runs`]
//! reads them into typed runs, [`evaluation`], [`training`], [`mode_shares`] and
//! [`choices`] compute, [`stats`] holds the statistics (paired ones included),
//! `sections` writes the report through [`document`], [`figures`] draws.

#![forbid(unsafe_code)]

pub mod choices;
pub mod contract;
pub mod document;
pub mod error;
pub mod evaluation;
pub mod figures;
pub mod group;
pub mod input;
pub mod inventory;
pub mod mode_shares;
pub mod output;
pub mod paper;
pub mod runs;
mod sections;
pub mod stats;
pub mod table;
pub mod training;

use std::path::{Path, PathBuf};

pub use error::ReportError;
pub use input::{CellInput, ExperimentInput, ReportOptions, TrajectoryInput};
pub use inventory::MissingCell;

use inventory::Inventory;
use output::{create_dir, write_atomically};
use runs::Runs;

/// What a written report holds.
#[derive(Debug, Clone)]
pub struct ReportSummary {
    pub report_md: PathBuf,
    pub report_html: PathBuf,
    pub tables: Vec<PathBuf>,
    pub figures: Vec<PathBuf>,
    /// Cells that entered the statistics.
    pub cells_used: usize,
    /// Cells named as missing or incomplete.
    pub missing: Vec<MissingCell>,
    /// Known stage kinds without any cell.
    pub not_run: Vec<String>,
}

/// Writes the report of `input` into `out_dir` (created if needed) with the default
/// [`ReportOptions`].
pub fn write_report(input: &ExperimentInput, out_dir: &Path) -> Result<ReportSummary, ReportError> {
    write_report_with(input, out_dir, &ReportOptions::default())
}

/// Writes the report with explicit options.
pub fn write_report_with(
    input: &ExperimentInput,
    out_dir: &Path,
    options: &ReportOptions,
) -> Result<ReportSummary, ReportError> {
    let inventory = Inventory::of(input)?;
    let runs = Runs::read(input, &inventory)?;
    let table_dir = out_dir.join("tables");
    let figure_dir = out_dir.join("figures");
    create_dir(&table_dir)?;
    create_dir(&figure_dir)?;

    let (doc, tables, figures) = sections::build(input, &inventory, &runs, &figure_dir, options)?;
    let mut table_files = Vec::new();
    for table in &tables {
        let path = table_dir.join(format!("{}.csv", table.stem));
        write_atomically(&path, table.to_csv().as_bytes())?;
        table_files.push(path);
    }
    let report_md = out_dir.join("report.md");
    write_atomically(&report_md, document::to_markdown(&doc).as_bytes())?;
    let report_html = out_dir.join("report.html");
    write_atomically(&report_html, document::to_html(&doc).as_bytes())?;
    Ok(ReportSummary {
        report_md,
        report_html,
        tables: table_files,
        figures,
        cells_used: inventory.usable.values().map(Vec::len).sum(),
        missing: inventory.missing.clone(),
        not_run: inventory.not_run.iter().map(|k| k.to_string()).collect(),
    })
}
