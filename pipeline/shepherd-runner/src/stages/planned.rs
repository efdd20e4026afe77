//! Kinds that are part of the protocol but not implemented yet (each names its issue).
//! `expand` shows their cells so the full protocol can be read and counted; their params
//! cannot be checked, and `run` runs everything else and lists them as not run.

use crate::stage::{CellRun, CellWork, DynStageKind, ParamFailure, PlanContext};

/// A kind that a later issue implements.
pub struct Planned {
    name: &'static str,
    issue: u32,
}

impl Planned {
    /// The kind `name`, to be implemented in `issue`.
    pub const fn new(name: &'static str, issue: u32) -> Self {
        Planned { name, issue }
    }
}

impl DynStageKind for Planned {
    fn name(&self) -> &'static str {
        self.name
    }

    fn takes_condition(&self) -> bool {
        true
    }

    fn inputs(&self) -> &'static [&'static str] {
        &[]
    }

    fn code(&self) -> crate::stage::CodeVersions {
        crate::stage::CodeVersions::new()
    }

    fn planned_in_issue(&self) -> Option<u32> {
        Some(self.issue)
    }

    fn resolve(
        &self,
        params: toml::Table,
        _ctx: &PlanContext<'_>,
    ) -> Result<(toml::Table, CellWork), ParamFailure> {
        Ok((params, CellWork::default()))
    }

    fn run(&self, _params: &toml::Table, cell: &CellRun<'_>) -> anyhow::Result<()> {
        anyhow::bail!(
            "cell {}: stage kind {:?} is not implemented yet (issue {})",
            cell.id,
            self.name,
            self.issue
        )
    }
}
