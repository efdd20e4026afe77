//! "Other stages": the kinds of the contract without a section of their own
//! ([`Role::Summarised`]). Per kind, per group (who and variant, as everywhere) and per
//! contract table: the cells, the rows, and the mean over all rows of every numeric and
//! Boolean contract column (Booleans as the share of `true`, in %). A new stage kind is
//! reported here as soon as it has an entry in [`crate::contract::CONTRACT`]; a section
//! of its own can follow when it earns one.

use std::collections::BTreeMap;

use super::{Builder, Inputs, Study};
use crate::contract::{ColumnType, KindContract, Role, TableReader, CONTRACT};
use crate::error::ReportError;
use crate::group::{Group, Grouping};
use crate::input::CellInput;
use crate::inventory::Inventory;
use crate::table::{Table, Value};

/// The summarised kinds (tables the report does not analyse further).
pub struct Summarised;

impl Study for Summarised {
    const NAME: &'static str = "summarised";
    type Findings<'a> = (&'a Inventory<'a>, Grouping);

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        Ok((inputs.inventory, Grouping::of(&inputs.experiment.cells)))
    }

    fn write(b: &mut Builder<'_>, (inventory, grouping): &Self::Findings<'_>) -> Result<(), ReportError> {
        write(b, inventory, grouping)
    }
}

fn write(
    b: &mut Builder<'_>,
    inventory: &Inventory<'_>,
    grouping: &Grouping,
) -> Result<(), ReportError> {
    write_kinds(b, inventory, grouping, CONTRACT)
}

/// The section over the [`Role::Summarised`] kinds of `contract` that have usable cells.
fn write_kinds(
    b: &mut Builder<'_>,
    inventory: &Inventory<'_>,
    grouping: &Grouping,
    contract: &[KindContract],
) -> Result<(), ReportError> {
    let kinds: Vec<&KindContract> = contract
        .iter()
        .filter(|k| k.role == Role::Summarised && !inventory.cells(k.kind).is_empty())
        .collect();
    if kinds.is_empty() {
        return Ok(());
    }
    b.heading(2, "Other stages");
    b.paragraph(
        "Kinds without a section of their own: per group and contract table, the cells, the \
         rows and the mean over all rows of each numeric column (Boolean columns as the \
         share of true, %).",
    );
    for kind in kinds {
        for spec in kind.tables {
            let columns: Vec<(&str, ColumnType)> = spec
                .columns
                .iter()
                .copied()
                .filter(|(_, ty)| *ty != ColumnType::Text)
                .collect();
            let mut header = vec!["group", "cells", "rows"];
            header.extend(columns.iter().map(|(name, _)| *name));
            let stem = crate::output::file_stem(&format!("{}_{}", kind.kind, spec.table));
            let mut table = Table::new(
                &stem,
                &format!("`{}`: table `{}`", kind.kind, spec.table),
                &header,
            );
            let mut groups: BTreeMap<Group, Vec<&CellInput>> = BTreeMap::new();
            for cell in inventory.cells(kind.kind) {
                groups.entry(grouping.group(cell)).or_default().push(cell);
            }
            for (group, cells) in groups {
                let mut sums = vec![0.0; columns.len()];
                let mut rows = 0usize;
                for cell in &cells {
                    let (name, frame) = spec
                        .find(cell)
                        .expect("usable cells have every contract table");
                    let reader = TableReader::new(&cell.cell_id, name, frame);
                    rows += frame.height();
                    for (sum, (column, ty)) in sums.iter_mut().zip(&columns) {
                        *sum += if *ty == ColumnType::Bool {
                            let flags = reader.flags(column)?;
                            100.0 * flags.iter().filter(|&&f| f).count() as f64
                        } else {
                            reader.numbers(column)?.iter().sum::<f64>()
                        };
                    }
                }
                let mut row = vec![
                    Value::text(group.label()),
                    Value::Count(cells.len()),
                    Value::Count(rows),
                ];
                row.extend(sums.iter().map(|s| Value::Num(s / rows as f64)));
                table.push(row);
            }
            b.table(table);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contract::TableSpec;
    use crate::document::Block;
    use crate::input::{ExperimentInput, ReportOptions};
    use polars::prelude::*;

    /// A kind the report has no section for, as a new one would be declared.
    const NOISE_EVAL: KindContract = KindContract {
        kind: "push-noise-eval",
        tables: &[TableSpec {
            table: "evaluation",
            columns: &[
                ("scenario", ColumnType::Integer),
                ("success", ColumnType::Bool),
                ("length", ColumnType::Integer),
                ("noise", ColumnType::Text),
            ],
            optional: &[],
        }],
        role: Role::Summarised,
    };

    fn cell(seed: u32, success: [bool; 2], length: [u32; 2]) -> CellInput {
        let frame = df!(
            "scenario" => [0u32, 1],
            "success" => success,
            "length" => length,
            "noise" => ["0.1", "0.1"],
        )
        .unwrap();
        CellInput {
            stage: "noise".into(),
            kind: NOISE_EVAL.kind.into(),
            cell_id: format!("noise/seed-{seed}"),
            axes: [
                ("condition".to_string(), "curriculum".to_string()),
                ("seed".to_string(), seed.to_string()),
            ]
            .into_iter()
            .collect(),
            complete: true,
            tables: [("evaluation".to_string(), frame)].into_iter().collect(),
            ..CellInput::default()
        }
    }

    #[test]
    fn a_summarised_kind_gets_a_table_of_means_per_group() {
        let input = ExperimentInput {
            cells: vec![
                cell(0, [true, false], [10, 30]),
                cell(1, [true, true], [20, 40]),
            ],
            ..ExperimentInput::default()
        };
        // The test kind is not in CONTRACT: its cells are sorted in by hand.
        let inventory = Inventory {
            usable: [(NOISE_EVAL.kind, input.cells.iter().collect())]
                .into_iter()
                .collect(),
            missing: Vec::new(),
            not_run: Vec::new(),
            other: Vec::new(),
        };
        let grouping = Grouping::of(&input.cells);
        let options = ReportOptions::default();
        let mut b = Builder::new("test", &options, Default::default());

        write_kinds(&mut b, &inventory, &grouping, &[NOISE_EVAL]).unwrap();
        let [table] = b.tables.as_slice() else {
            panic!("one table, got {}", b.tables.len())
        };
        assert_eq!(table.stem, "push-noise-eval_evaluation");
        assert_eq!(
            table.to_csv().lines().collect::<Vec<_>>(),
            [
                "group,cells,rows,scenario,success,length",
                "curriculum,2,4,0.5,75,25"
            ]
        );
        assert!(matches!(&b.doc.blocks[0], Block::Heading(2, h) if h == "Other stages"));
    }
}
