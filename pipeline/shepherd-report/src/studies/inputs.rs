//! What every study reads: the experiment, its cells sorted by use, the typed runs, the
//! report's options, and the evaluation statistics several studies share (the push and
//! mode-selection evaluations: the paper comparison, the selector study and the claims
//! read them besides their own study), each computed once on first use.

use std::cell::OnceCell;

use super::family::Family;
use super::mode::{self, ModeAnalysis};
use super::push::{self, PushAnalysis};
use crate::input::{ExperimentInput, ReportOptions};
use crate::inventory::Inventory;
use crate::runs::Runs;

pub struct Inputs<'a> {
    pub experiment: &'a ExperimentInput,
    pub inventory: &'a Inventory<'a>,
    pub runs: &'a Runs,
    pub options: &'a ReportOptions,
    /// The report's family of tests, registered while the studies analyse.
    pub family: Family,
    push: OnceCell<PushAnalysis>,
    mode: OnceCell<ModeAnalysis>,
}

impl<'a> Inputs<'a> {
    pub fn new(
        experiment: &'a ExperimentInput,
        inventory: &'a Inventory<'a>,
        runs: &'a Runs,
        options: &'a ReportOptions,
    ) -> Self {
        Inputs {
            experiment,
            inventory,
            runs,
            options,
            family: Family::default(),
            push: OnceCell::new(),
            mode: OnceCell::new(),
        }
    }

    /// The push evaluation's summaries and comparisons.
    pub fn push(&self) -> &PushAnalysis {
        self.push
            .get_or_init(|| push::evaluation(self.runs, self.options))
    }

    /// The mode-selection evaluation per env, Fig 4's shares and the choices.
    pub fn mode(&self) -> &ModeAnalysis {
        self.mode
            .get_or_init(|| mode::evaluation(self.runs, self.options))
    }
}
