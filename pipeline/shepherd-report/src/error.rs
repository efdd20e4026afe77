//! Why a report could not be written.

/// Every way `render_report` fails. Absent stages and missing cells are not errors (the
/// report names them); a table that breaks the contract, or no complete cell at all, is.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(
        "experiment `{experiment}` has no complete cell to report on ({cells} cell(s) given{missing})"
    )]
    NoCompleteCells {
        experiment: String,
        cells: usize,
        /// `; missing: a (reason), b (reason)` or empty.
        missing: String,
    },
    #[error("cell `{cell}`, table `{table}`: {problem}")]
    Table {
        cell: String,
        table: String,
        problem: String,
    },
    #[error("while drawing figure `{figure}`: {message}")]
    Figure { figure: String, message: String },
}
