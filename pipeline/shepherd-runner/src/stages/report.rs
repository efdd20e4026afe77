//! `report`: the report of the experiment the cell belongs to — the same as
//! `shepherd report SPEC`, run as the last stage of the DAG (give it `needs` on the
//! stages it should wait for).
//!
//! The report is a view over the artifacts, not a cell output: it is written to
//! `reports/<experiment>/` relative to the runner's working directory (the repository
//! root under `just`, beside `artifacts/`). The cell's own output is `report.json`, a
//! deterministic record of the files written and of the cells read (with their outputs
//! digests) and missing; `shepherd report` keeps a report that such a record shows to be
//! current instead of writing it again.
//!
//! The cell records no inputs (a report reads every cell, not an input rule), so `run`
//! does not recompute it when upstream cells change; `shepherd report`, which compares the
//! record with the store, writes a fresh report then.

use crate::report::{self, RECORD};
use crate::stage::{CellRun, CellWork, PlanContext, StageKind};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use shepherd_sim::ParamError;

/// The stage kind.
pub struct Report;

/// `[stage.params]` of a `report` stage: none (the report's own choices, such as the
/// smoothing window, are `shepherd_report::ReportOptions` defaults).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReportParams {}

impl StageKind for Report {
    const NAME: &'static str = crate::report_input::REPORT_KIND;
    const SIMULATES: bool = false;
    type Params = ReportParams;

    fn plan(_: &ReportParams, _: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        Ok(CellWork::default())
    }

    fn run(_: &ReportParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let out_dir = report::default_dir(cell.store, &cell.plan.experiment);
        let outcome = report::write(cell.plan, cell.store, &out_dir, false)?;
        cell.write_with(RECORD, |file| {
            serde_json::to_writer_pretty(&mut *file, &outcome.record)?;
            Ok(())
        })
    }
}
