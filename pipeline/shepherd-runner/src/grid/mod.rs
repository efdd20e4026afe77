//! Grid expansion: a stage's cells are the product of its `each` input's cells, its
//! conditions, its parameter axes and its seeds; each cell gets its id, seed, resolved
//! params (located errors when the kind refuses them) and resolved `config.toml`.
//!
//! Three steps, one module each: the bases the cells start from (`bases`: nothing, or one
//! upstream cell each), the axes crossed on every base (`axes`), and the resolution of one
//! combination into a cell (`cell`).

mod axes;
mod bases;
mod cell;

use crate::error::SpecError;
use crate::plan::{CellPlan, ConfigTail, StagePlan};
use crate::source::{KeyPath, SpecSource};
use crate::spec::{ExperimentSpec, StageSpec};
use crate::stage::{CodeVersions, DynStageKind, EvalSet};
use cell::Combination;
use shepherd_sim::streams::derive_seed;
use std::collections::BTreeSet;

/// What every step of a stage's expansion reads: the spec, the stage and where it is
/// written, its kind, the experiment's eval sets, and the code versions behind the stage.
pub(crate) struct StageGrid<'a> {
    pub source: &'a SpecSource,
    pub spec: &'a ExperimentSpec,
    /// Where the stage is written (`stages[k]`).
    pub at: &'a KeyPath,
    pub stage: &'a StageSpec,
    pub kind: &'static dyn DynStageKind,
    pub eval_sets: &'a [EvalSet],
    /// This kind's version and every upstream kind's.
    pub code: &'a CodeVersions,
}

impl StageGrid<'_> {
    /// The stage's cells, in grid order (bases first, then the axes, the last axis varying
    /// fastest), and the config tails they share; `planned` holds the stages it depends
    /// on, `root_seed` the experiment's.
    pub fn expand(
        &self,
        root_seed: u64,
        planned: &[StagePlan],
    ) -> Result<(Vec<CellPlan>, Vec<ConfigTail>), SpecError> {
        let bases = self.bases(planned)?;
        let axes = self.axes()?;
        let stage_seed = derive_seed(root_seed, &self.stage.name);
        let mut cells: Vec<CellPlan> = Vec::new();
        let mut ids: BTreeSet<String> = BTreeSet::new();
        let mut resolutions = cell::Resolutions::default();
        for base in &bases {
            self.check_inherited(base, &axes)?;
            for values in axes::product(&axes) {
                let combination = Combination {
                    base,
                    values: &values,
                };
                // An axis the `each` input already has is matched, not crossed: the cell
                // takes its upstream cell's value (an evaluation meets its policy's own
                // setting).
                if combination.contradicts_base() {
                    continue;
                }
                let rel = combination.rel();
                let id = format!("{}/{rel}", self.stage.name);
                if !ids.insert(id.clone()) {
                    return Err(self
                        .source
                        .error_at(&self.at.key("grid"), format!("duplicate cell id {id:?}")));
                }
                cells.push(self.cell(&combination, rel, id, stage_seed, &mut resolutions)?);
            }
        }
        Ok((cells, resolutions.list))
    }
}
