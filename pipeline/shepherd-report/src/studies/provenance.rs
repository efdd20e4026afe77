//! The configuration that produced the results (per stage, every summarised key with its
//! values) and the provenance: wall time per stage and every cell with its config hash.

use std::collections::{BTreeMap, BTreeSet};

use super::overview::duration;
use super::{Builder, Inputs, Study};
use crate::error::ReportError;
use crate::contract::TableReader;
use crate::input::{CellInput, ExperimentInput};
use crate::inventory::Inventory;
use crate::table::{Table, Value};

/// Configuration and provenance.
pub struct Provenance;

impl Study for Provenance {
    const NAME: &'static str = "provenance";
    type Findings<'a> = &'a Inputs<'a>;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        Ok(inputs)
    }

    fn write(b: &mut Builder<'_>, inputs: &Self::Findings<'_>) -> Result<(), ReportError> {
        write(b, inputs.experiment, inputs.inventory);
        Ok(())
    }
}

fn write(b: &mut Builder<'_>, input: &ExperimentInput, inventory: &Inventory<'_>) {
    let mut stages: Vec<(&str, &str)> = input
        .cells
        .iter()
        .map(|c| (c.stage.as_str(), c.kind.as_str()))
        .collect();
    stages.sort();
    stages.dedup();

    b.heading(2, "Configuration");
    let mut config = Table::new(
        "configuration",
        "Resolved configuration per stage",
        &["stage", "key", "value(s)", "cells"],
    )
    .with_note("A key with several values differs between cells (e.g. an axis of the grid).");
    for (stage, _) in &stages {
        let mut values: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
        let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
        for cell in input.cells.iter().filter(|c| c.stage == *stage) {
            for (k, v) in &cell.config_summary {
                values.entry(k).or_default().insert(v);
                *counts.entry(k).or_default() += 1;
            }
        }
        for (k, v) in values {
            config.push(vec![
                Value::text(*stage),
                Value::text(k),
                Value::text(v.into_iter().collect::<Vec<_>>().join(", ")),
                Value::Count(counts[k]),
            ]);
        }
    }
    if config.rows.is_empty() {
        b.paragraph("The runner supplied no configuration summary.");
    } else {
        b.table(config);
    }

    b.heading(2, "Provenance");
    b.paragraph(format!(
        "Git revision `{}`; machine: {}; {}. Rendered by {}.",
        input.git_revision,
        if input.machine.is_empty() {
            "not stated"
        } else {
            &input.machine
        },
        super::overview::timing(input),
        crate::RENDERER,
    ));
    let mut timing = Table::new(
        "stage_wall_time",
        "Wall time per stage (sum over its cells, from their manifests)",
        &[
            "stage",
            "kind",
            "cells",
            "complete",
            "wall time (s)",
            "wall time",
            "mean per cell (s)",
        ],
    );
    for (stage, kind) in &stages {
        let cells: Vec<&CellInput> = input.cells.iter().filter(|c| c.stage == *stage).collect();
        let timed: Vec<f64> = cells.iter().filter_map(|c| c.wall_seconds).collect();
        let total: f64 = if timed.is_empty() {
            f64::NAN
        } else {
            timed.iter().sum()
        };
        timing.push(vec![
            Value::text(*stage),
            Value::text(*kind),
            Value::Count(cells.len()),
            Value::Count(cells.iter().filter(|c| c.complete).count()),
            Value::Num(total),
            Value::text(duration(total)),
            Value::Num(total / timed.len() as f64),
        ]);
    }
    b.table(timing);

    let mut cells = Table::new(
        "cells",
        "Every cell",
        &[
            "cell",
            "stage",
            "kind",
            "axes",
            "status",
            "config hash",
            "wall time (s)",
            "steps",
            "steps/s",
        ],
    )
    .with_note(
        "Steps: low-level steps the cell simulated (its training episodes or evaluation \
         scenarios), learning and I/O included in the wall time; steps/s per cell shows \
         which sheep counts the simulator handles slowly.",
    );
    for cell in &input.cells {
        let status = inventory
            .missing
            .iter()
            .find(|m| m.cell_id == cell.cell_id && m.stage == cell.stage)
            .map_or_else(
                || {
                    if inventory.other.iter().any(|o| std::ptr::eq(*o, cell)) {
                        "not reported (unknown kind)".to_string()
                    } else {
                        "used".to_string()
                    }
                },
                |m| format!("missing: {}", m.reason),
            );
        let axes: Vec<String> = cell.axes.iter().map(|(k, v)| format!("{k}={v}")).collect();
        let steps = simulated_steps(cell).unwrap_or(f64::NAN);
        cells.push(vec![
            Value::text(cell.cell_id.clone()),
            Value::text(cell.stage.clone()),
            Value::text(cell.kind.clone()),
            Value::text(axes.join(" ")),
            Value::text(status),
            Value::text(cell.config_hash.clone()),
            Value::Num(cell.wall_seconds.unwrap_or(f64::NAN)),
            Value::Num(steps),
            Value::Num(steps / cell.wall_seconds.unwrap_or(f64::NAN)),
        ]);
    }
    b.table(cells);
}

/// Low-level steps a cell simulated: the sum of `steps` (mode selection, the Strömbom dog)
/// or `length` (pushing) over its `episodes` or `evaluation` table.
fn simulated_steps(cell: &CellInput) -> Option<f64> {
    ["episodes", "evaluation"].iter().find_map(|table| {
        let frame = cell.tables.get(*table)?;
        let reader = TableReader::new(&cell.cell_id, table, frame);
        ["steps", "length"]
            .iter()
            .find_map(|column| reader.numbers(column).ok())
            .map(|v| v.iter().sum())
    })
}
