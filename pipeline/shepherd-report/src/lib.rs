//! The report stage of the shepherding reproduction: from the tables of an
//! experiment's cells to `report.md`, a self-contained `report.html`, `tables/*.csv` and
//! `figures/*.svg` + `*.png`.
//!
//! The runner reads each cell's Parquet tables, calls [`render_report`] with an
//! [`ExperimentInput`] and writes the files it returns; this crate does no I/O. The table contract (which kind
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
//! The report is a list of studies ([`studies::registry`], in report order): the
//! experiment's description and Table 1 reading; missing cells; the claims ledger (every
//! claim of the paper the studies bear on, with its verdict); the paper's numbers beside
//! ours (faithful variant, greedy beside it, the improved variant as not in the paper);
//! docs/model.md §1's readings table when the cells hold several Table 1 readings; pushing; mode
//! selection (with Fig 4 for every selector and why greedy fails); the learned selector
//! against the reference selectors and the Strömbom dog, run by run; the Strömbom
//! dog; swarm size; the summarised kinds; configuration, provenance, methods. Each study
//! analyses the shared [`studies::Inputs`] and then writes its section; adding a study is
//! one file and one registry line (see [`studies`]).
//!
//! Reading order: [`inventory`] sorts the cells, [`group`] names their groups, [`runs`]
//! reads them into typed runs, [`evaluation`], [`training`], [`mode_shares`] and
//! [`choices`] compute, [`stats`] holds the statistics (paired ones included, and the one
//! rule that turns tests into verdicts), [`run_level`] sets up the run-level comparisons,
//! [`imputation`] the one imputation of a failure's time, [`studies`] analyse and write the
//! report through [`document`], [`figures`] draws.

#![forbid(unsafe_code)]

pub mod choices;
pub mod contract;
pub mod document;
pub mod error;
pub mod evaluation;
pub mod figures;
pub mod group;
pub mod imputation;
pub mod input;
pub mod inventory;
pub mod mode_shares;
pub mod output;
pub mod paper;
pub mod run_level;
pub mod runs;
pub mod stats;
pub mod studies;
pub mod table;
pub mod training;
pub mod world;

pub use error::ReportError;
pub use input::{
    CellInput, ExperimentInput, RecordedEpisode, RecordedFrame, RecordedOption, ReportOptions,
    TrajectoryInput,
};
pub use inventory::MissingCell;

use inventory::Inventory;
use runs::Runs;

/// The rendering code's identity, named in every report: the crate's version and a digest
/// of its sources (`build.rs`). A report whose stamp differs was written by other code and
/// is rewritten by `shepherd report`.
pub const RENDERER: &str = concat!(
    "shepherd-report ",
    env!("CARGO_PKG_VERSION"),
    ", sources ",
    env!("SHEPHERD_REPORT_SOURCES")
);

/// One file of a report: its path relative to the report's directory (`report.md`,
/// `tables/<stem>.csv`, `figures/<stem>.svg`) and its bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportFile {
    pub path: String,
    pub bytes: Vec<u8>,
}

/// A report as rendered: its files, and what it was made of. The caller writes the files
/// (the runner, through the pipeline's one atomic writer).
#[derive(Debug, Clone)]
pub struct RenderedReport {
    /// `report.md`, `report.html`, then `tables/*.csv` and `figures/*`, in report order.
    pub files: Vec<ReportFile>,
    /// Cells that entered the statistics.
    pub cells_used: usize,
    /// Cells named as missing or incomplete.
    pub missing: Vec<MissingCell>,
    /// Known stage kinds without any cell.
    pub not_run: Vec<String>,
}

impl RenderedReport {
    /// The bytes of the file at `path` (relative, as in [`ReportFile::path`]).
    pub fn file(&self, path: &str) -> Option<&[u8]> {
        self.files
            .iter()
            .find(|f| f.path == path)
            .map(|f| f.bytes.as_slice())
    }
}

/// The cells whose recordings the report plays (its episodes section): the runner decodes
/// these cells' recordings into [`ExperimentInput::recordings`] before rendering.
pub fn recordings_wanted(input: &ExperimentInput) -> Result<Vec<String>, ReportError> {
    let inventory = Inventory::of(input)?;
    let runs = Runs::read(input, &inventory)?;
    Ok(studies::episodes_wanted(&runs))
}

/// Renders the report of `input` with the default [`ReportOptions`].
pub fn render_report(input: &ExperimentInput) -> Result<RenderedReport, ReportError> {
    render_report_with(input, &ReportOptions::default())
}

/// Renders the report with explicit options.
pub fn render_report_with(
    input: &ExperimentInput,
    options: &ReportOptions,
) -> Result<RenderedReport, ReportError> {
    let inventory = Inventory::of(input)?;
    let runs = Runs::read(input, &inventory)?;
    let inputs = studies::Inputs::new(input, &inventory, &runs, options);
    let (doc, tables, figures) = studies::build(&inputs)?;
    let mut files = vec![
        ReportFile {
            path: "report.md".to_string(),
            bytes: document::to_markdown(&doc).into_bytes(),
        },
        ReportFile {
            path: "report.html".to_string(),
            bytes: document::to_html(&doc).into_bytes(),
        },
    ];
    files.extend(tables.iter().map(|table| ReportFile {
        path: format!("tables/{}.csv", table.stem),
        bytes: table.to_csv().into_bytes(),
    }));
    files.extend(figures);
    Ok(RenderedReport {
        files,
        cells_used: inventory.usable.values().map(Vec::len).sum(),
        missing: inventory.missing.clone(),
        not_run: inventory.not_run.iter().map(|k| k.to_string()).collect(),
    })
}
