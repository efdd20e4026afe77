//! The report stage of the shepherding reproduction (issue 7): from the tables of an
//! experiment's cells to `report.md`, a self-contained `report.html`, `tables/*.csv` and
//! `figures/*.svg` + `*.png`.
//!
//! The runner reads each cell's Parquet tables and calls [`write_report`] with an
//! [`ExperimentInput`]; this crate does no other I/O. The table contract (which kind
//! writes which columns) is in [`contract`]. Missing or incomplete cells are named in the
//! report and never averaged over; a stage without cells is reported as not run yet; an
//! experiment without a single complete cell is an error.
//!
//! Reading order: [`inventory`] sorts the cells, [`runs`] reads them into typed runs,
//! [`evaluation`], [`training`] and [`mode_shares`] compute, [`stats`] holds the
//! statistics, [`sections`] writes the report through [`document`], [`figures`] draws.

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
    let runs = Runs::read(&inventory)?;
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
