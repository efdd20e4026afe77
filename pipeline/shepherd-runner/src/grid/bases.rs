//! The bases of a stage's cells: one empty base, or one per upstream cell of its `each`
//! input, whose path, axes, condition and replicate the cells built on it inherit.

use super::StageGrid;
use crate::error::SpecError;
use crate::plan::{CellPlan, StagePlan};
use crate::spec::Condition;

/// The starting point of a stage's cells: nothing, or one upstream cell (`each`).
pub(super) struct Base {
    pub components: Vec<String>,
    pub axes: Vec<(String, String)>,
    pub condition: Option<Condition>,
    pub replicate: Option<u64>,
    pub each_input: Option<String>,
}

impl StageGrid<'_> {
    /// The bases, after checking every input rule against the upstream cells (`planned`
    /// holds the upstream stages) and that the grid does not set a condition its `each`
    /// input already has.
    pub(super) fn bases(&self, planned: &[StagePlan]) -> Result<Vec<Base>, SpecError> {
        let (source, at, stage) = (self.source, self.at, self.stage);
        let mut bases = vec![Base {
            components: Vec::new(),
            axes: Vec::new(),
            condition: None,
            replicate: None,
            each_input: None,
        }];
        for (j, rule) in stage.inputs.iter().enumerate() {
            let upstream = planned
                .iter()
                .find(|s| s.name == rule.from)
                .expect("dependency order puts upstream stages first");
            let matching: Vec<&CellPlan> = upstream
                .cells
                .iter()
                .filter(|c| rule.condition.is_none() || c.condition == rule.condition)
                .collect();
            let rat = at.key("inputs").index(j);
            if matching.is_empty() {
                return Err(source.error_at(
                    &rat,
                    format!("no cell of stage {:?} matches this input rule", rule.from),
                ));
            }
            if let Some(top) = rule.top {
                if top > matching.len() {
                    return Err(source.error_at(
                        &rat.key("top"),
                        format!(
                            "stage {:?} has only {} matching cells",
                            rule.from,
                            matching.len()
                        ),
                    ));
                }
            }
            if rule.each {
                bases = matching
                    .iter()
                    .map(|c| Base {
                        components: c.rel.split('/').map(str::to_string).collect(),
                        axes: c.axes.clone(),
                        condition: c.condition,
                        replicate: c.replicate,
                        each_input: Some(c.id.clone()),
                    })
                    .collect();
            }
        }
        if !stage.grid.conditions.is_empty() && bases.iter().any(|b| b.condition.is_some()) {
            return Err(source.error_at(
                &at.key("grid").key("conditions"),
                "the condition is inherited from the `each` input; do not set it again",
            ));
        }
        Ok(bases)
    }
}
