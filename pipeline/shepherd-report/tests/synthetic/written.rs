//! Renders a report and writes its files under a directory with `std::fs`, as the runner
//! does through its atomic writer, so the tests can read them back.

use std::path::{Path, PathBuf};

use shepherd_report::{
    render_report_with, ExperimentInput, MissingCell, ReportError, ReportOptions,
};

/// A report written into a directory.
#[derive(Debug)]
pub struct Written {
    pub report_md: PathBuf,
    pub report_html: PathBuf,
    pub cells_used: usize,
    pub missing: Vec<MissingCell>,
    pub not_run: Vec<String>,
}

pub fn write_report(input: &ExperimentInput, dir: &Path) -> Result<Written, ReportError> {
    write_report_with(input, dir, &ReportOptions::default())
}

pub fn write_report_with(
    input: &ExperimentInput,
    dir: &Path,
    options: &ReportOptions,
) -> Result<Written, ReportError> {
    let report = render_report_with(input, options)?;
    for file in &report.files {
        let path = dir.join(&file.path);
        std::fs::create_dir_all(path.parent().expect("a file has a parent")).unwrap();
        std::fs::write(&path, &file.bytes).unwrap();
    }
    Ok(Written {
        report_md: dir.join("report.md"),
        report_html: dir.join("report.html"),
        cells_used: report.cells_used,
        missing: report.missing,
        not_run: report.not_run,
    })
}
