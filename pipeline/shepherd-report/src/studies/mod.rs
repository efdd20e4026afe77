//! The report as a list of studies, in reading order ([`registry`]). A study reads the
//! [`Inputs`], finds what it finds ([`Study::analyse`]) and writes its section from that
//! ([`Study::write`]) through the [`Builder`], which records every table (for
//! `tables/*.csv`) and renders every figure (for `figures/*`). Every study is analysed
//! before the first is written. Statistics ([`crate::stats`], [`crate::evaluation`]), table
//! shapes ([`common`]) and figures ([`crate::figures`]) are shared beneath.
//!
//! A study's rows of the claims ledger ([`ledger`], written right after the opening) come
//! from [`Study::claims`].
//!
//! Adding a study is one file and one registry line: write `studies/<study>.rs` with a
//! unit struct implementing [`Study`], and add its `module::Struct` line to the
//! `registry!` list below where its section belongs in the report (the line declares the
//! module too).

mod behaviour_claims;
mod builder;
mod common;
mod family;
mod inputs;
mod learning_claims;
pub mod ledger;
mod paper_claims;

use std::marker::PhantomData;

pub use builder::Builder;
pub use family::{Adjusted, Family, Tested};
pub use inputs::Inputs;

use crate::document::Document;
use crate::error::ReportError;
use crate::table::Table;
use crate::ReportFile;

/// One study of the report (or a fixed section such as the overview or the methods).
pub trait Study: 'static {
    /// Its name, for the registry's tests and messages.
    const NAME: &'static str;
    /// What the study finds; may borrow from the inputs.
    type Findings<'a>: 'a;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError>;

    /// Writes the study's section (nothing when it has nothing to report).
    fn write(b: &mut Builder<'_>, findings: &Self::Findings<'_>) -> Result<(), ReportError>;

    /// The paper's claims the study bears on, as rows of the ledger that opens the report
    /// (none by default).
    fn claims(_findings: &Self::Findings<'_>, _family: &Adjusted) -> Vec<ledger::Claim> {
        Vec::new()
    }
}

/// A study's findings, ready to be written.
pub trait Analysed {
    fn write(&self, b: &mut Builder<'_>) -> Result<(), ReportError>;
    fn claims(&self, family: &Adjusted) -> Vec<ledger::Claim>;
}

struct Found<'a, S: Study>(S::Findings<'a>);

impl<S: Study> Analysed for Found<'_, S> {
    fn write(&self, b: &mut Builder<'_>) -> Result<(), ReportError> {
        S::write(b, &self.0)
    }

    fn claims(&self, family: &Adjusted) -> Vec<ledger::Claim> {
        S::claims(&self.0, family)
    }
}

/// A study behind a uniform interface, for the registry.
pub trait DynStudy: Sync {
    fn name(&self) -> &'static str;
    fn analyse<'a>(&self, inputs: &'a Inputs<'a>) -> Result<Box<dyn Analysed + 'a>, ReportError>;
}

/// The registry's entry for a study.
pub struct Registered<S>(PhantomData<fn() -> S>);

impl<S: Study> DynStudy for Registered<S> {
    fn name(&self) -> &'static str {
        S::NAME
    }

    fn analyse<'a>(&self, inputs: &'a Inputs<'a>) -> Result<Box<dyn Analysed + 'a>, ReportError> {
        Ok(Box::new(Found::<S>(S::analyse(inputs)?)))
    }
}

/// Declares each study's module and lists the studies, in report order, as [`registry`].
macro_rules! registry {
    ($($module:ident :: $study:ident),* $(,)?) => {
        $(mod $module;)*

        /// Every study, in report order.
        pub fn registry() -> &'static [&'static dyn DynStudy] {
            static STUDIES: &[&dyn DynStudy] = &[$(&Registered::<$module::$study>(PhantomData)),*];
            STUDIES
        }
    };
}

registry! {
    overview::Overview,
    paper::Paper,
    readings::Readings,
    push::Push,
    mode::Mode,
    learning_curves::LearningCurves,
    selectors::Selectors,
    strombom::Strombom,
    strombom_2014::Strombom2014,
    split_starts::SplitStarts,
    split_behaviour::SplitBehaviour,
    swarm::Swarm,
    summarised::Summarised,
    trajectory::Trajectory,
    episodes::Episodes,
    provenance::Provenance,
    methods::Methods,
}

/// The sheep model of every herding cell (mode training and evaluation, the reference
/// selectors, the Strömbom dog) where they all share one other than Eq. 2's; `None` for
/// the paper's sheep, for no herding cell, or for a mix.
fn herding_sheep_model(experiment: &crate::input::ExperimentInput) -> Option<String> {
    use crate::contract::{MODE_EVAL, MODE_TRAIN, SELECTOR_EVAL, STROMBOM_EVAL};
    let mut models = experiment
        .cells
        .iter()
        .filter(|c| {
            [MODE_TRAIN, MODE_EVAL, SELECTOR_EVAL, STROMBOM_EVAL].contains(&c.kind.as_str())
        })
        .map(|c| crate::runs::setting(c, "sheep.model").unwrap_or_else(|| "eq2".to_string()));
    let first = models.next()?;
    (first != "eq2" && models.all(|m| m == first)).then_some(first)
}

/// The cells whose recordings the episodes study plays.
pub fn episodes_wanted(runs: &crate::runs::Runs) -> Vec<String> {
    episodes::wanted(runs)
}

/// Analyses every study, then writes them in report order; returns the document with its
/// tables and figure files.
pub fn build(inputs: &Inputs<'_>) -> Result<(Document, Vec<Table>, Vec<ReportFile>), ReportError> {
    let analysed = registry()
        .iter()
        .map(|study| study.analyse(inputs))
        .collect::<Result<Vec<_>, _>>()?;
    let mut b = Builder::new(
        &inputs.experiment.name,
        inputs.options,
        inputs.family.adjust(),
    );
    let mut claims: Vec<ledger::Claim> = analysed
        .iter()
        .flat_map(|study| study.claims(&b.family))
        .collect();
    if let Some(model) = herding_sheep_model(inputs.experiment) {
        ledger::over_other_sheep(&mut claims, &model);
    }
    for (k, study) in analysed.iter().enumerate() {
        study.write(&mut b)?;
        // The ledger opens the report, right after the opening study.
        if k == 0 {
            ledger::write(&mut b, &claims);
        }
    }
    Ok((b.doc, b.tables, b.figure_files))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_study_has_its_own_name() {
        let mut names: Vec<&str> = registry().iter().map(|s| s.name()).collect();
        let count = names.len();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), count, "{names:?}");
    }
}
