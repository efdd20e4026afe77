//! Sorting the experiment's cells into those the report uses and those it names as missing
//! (incomplete, or complete without a contract table). Missing cells never enter a
//! statistic; a stage with no cells at all is "not run yet".

use std::collections::BTreeMap;

use crate::contract::{known_kind, protocol_kinds, required_tables};
use crate::error::ReportError;
use crate::input::{CellInput, ExperimentInput};

/// A cell left out of every statistic, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct MissingCell {
    pub cell_id: String,
    pub stage: String,
    pub kind: String,
    pub reason: String,
}

/// The cells sorted by use.
#[derive(Debug)]
pub struct Inventory<'a> {
    /// Usable cells by kind (known kinds only, see [`known_kind`]).
    pub usable: BTreeMap<&'static str, Vec<&'a CellInput>>,
    pub missing: Vec<MissingCell>,
    /// Kinds of the paper's protocol ([`protocol_kinds`]) without a single cell in the
    /// experiment.
    pub not_run: Vec<&'static str>,
    /// Cells of kinds the report does not know (listed as not analysed).
    pub other: Vec<&'a CellInput>,
}

impl<'a> Inventory<'a> {
    /// Sorts the cells; fails when none is usable.
    pub fn of(input: &'a ExperimentInput) -> Result<Self, ReportError> {
        let mut usable: BTreeMap<&'static str, Vec<&CellInput>> = BTreeMap::new();
        let mut missing = Vec::new();
        let mut other = Vec::new();
        for cell in &input.cells {
            let Some(kind) = known_kind(&cell.kind) else {
                other.push(cell);
                continue;
            };
            match why_missing(cell) {
                Some(reason) => missing.push(MissingCell {
                    cell_id: cell.cell_id.clone(),
                    stage: cell.stage.clone(),
                    kind: cell.kind.clone(),
                    reason,
                }),
                None => usable.entry(kind).or_default().push(cell),
            }
        }
        if usable.is_empty() {
            const SHOWN: usize = 5;
            let mut listed: Vec<String> = missing
                .iter()
                .take(SHOWN)
                .map(|m| format!("{} ({})", m.cell_id, m.reason))
                .collect();
            if missing.len() > SHOWN {
                listed.push(format!("and {} more", missing.len() - SHOWN));
            }
            return Err(ReportError::NoCompleteCells {
                experiment: input.name.clone(),
                cells: input.cells.len(),
                missing: if listed.is_empty() {
                    String::new()
                } else {
                    format!("; missing: {}", listed.join(", "))
                },
            });
        }
        let not_run = protocol_kinds()
            .filter(|k| !input.cells.iter().any(|c| c.kind == *k))
            .collect();
        Ok(Self {
            usable,
            missing,
            not_run,
            other,
        })
    }

    /// Usable cells of a kind (empty when none).
    pub fn cells(&self, kind: &str) -> &[&'a CellInput] {
        self.usable.get(kind).map(Vec::as_slice).unwrap_or(&[])
    }

    /// Whether the kind has cells at all (usable or missing).
    pub fn has_run(&self, kind: &str) -> bool {
        self.usable.contains_key(kind) || self.missing.iter().any(|m| m.kind == kind)
    }

    /// Missing cells of one kind.
    pub fn missing_of(&self, kind: &str) -> Vec<&MissingCell> {
        self.missing.iter().filter(|m| m.kind == kind).collect()
    }
}

fn why_missing(cell: &CellInput) -> Option<String> {
    if !cell.complete {
        return Some("incomplete: no verified manifest".to_string());
    }
    let specs = required_tables(&cell.kind);
    let absent: Vec<&str> = specs
        .iter()
        .filter(|spec| spec.find(cell).is_none())
        .map(|spec| spec.table)
        .collect();
    if !absent.is_empty() {
        return Some(format!(
            "complete, but table(s) absent: {}",
            absent.join(", ")
        ));
    }
    // A run's decision log may be empty only if its evaluation is; an empty evaluation
    // or training table is a run without results.
    let empty: Vec<&str> = specs
        .iter()
        .filter(|spec| spec.table != "decisions")
        .filter_map(|spec| spec.find(cell))
        .filter(|(_, frame)| frame.height() == 0)
        .map(|(name, _)| name)
        .collect();
    if !empty.is_empty() {
        return Some(format!(
            "complete, but table(s) empty: {}",
            empty.join(", ")
        ));
    }
    None
}
