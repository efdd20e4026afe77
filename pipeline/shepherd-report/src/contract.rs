//! The table contract between the stages and the report: which kind writes which table with
//! which columns, and typed reading of those columns out of a polars DataFrame.
//!
//! Integer columns may arrive as any integer type (Parquet round trips keep u32 but a
//! producer may write i64); they are read as f64. Booleans must be Boolean and text
//! columns String; anything else is a contract violation and an error naming the column.

use polars::prelude::{DataFrame, DataType};

use crate::error::ReportError;
use crate::input::CellInput;

/// How a contract column is typed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnType {
    Integer,
    Float,
    Bool,
    Text,
}

/// One table a stage kind writes.
#[derive(Debug, Clone, Copy)]
pub struct TableSpec {
    pub table: &'static str,
    /// Another name the same table may carry (the runner's `strombom-eval` writes its
    /// per-scenario table as `scenarios`); `table` is looked up first.
    pub alias: Option<&'static str>,
    pub columns: &'static [(&'static str, ColumnType)],
}

impl TableSpec {
    /// The table's name and frame in `cell`, under its name or its alias.
    pub fn find<'a>(&self, cell: &'a CellInput) -> Option<(&'a str, &'a DataFrame)> {
        [Some(self.table), self.alias]
            .into_iter()
            .flatten()
            .find_map(|name| cell.tables.get_key_value(name))
            .map(|(name, frame)| (name.as_str(), frame))
    }
}

use ColumnType::{Bool, Float, Integer, Text};

pub const PUSH_TRAIN: &str = "push-train";
pub const PUSH_EVAL: &str = "push-eval";
pub const MODE_TRAIN: &str = "mode-train";
pub const MODE_EVAL: &str = "mode-eval";
pub const STROMBOM_EVAL: &str = "strombom-eval";

/// The stage kinds the report knows, in report order.
pub const KINDS: [&str; 5] = [PUSH_TRAIN, PUSH_EVAL, MODE_TRAIN, MODE_EVAL, STROMBOM_EVAL];

/// `push-train` → `episodes`: one row per training episode (SPEC §2, Eq. 6).
pub const PUSH_EPISODES: TableSpec = TableSpec {
    table: "episodes",
    alias: None,
    columns: &[
        ("episode", Integer),
        ("reward", Float),
        ("normalized_reward", Float),
        ("success", Bool),
        ("length", Integer),
        ("d_ab", Float),
        ("d_a_dog", Float),
        ("bound_d_ab", Float),
        ("bound_d_a_dog", Float),
    ],
};

/// `push-eval` → `evaluation`: one row per evaluation scenario.
pub const PUSH_EVALUATION: TableSpec = TableSpec {
    table: "evaluation",
    alias: Some("scenarios"),
    columns: &[
        ("scenario", Integer),
        ("success", Bool),
        ("length", Integer),
    ],
};

/// `mode-train` → `episodes`: one row per training episode, in either env.
pub const MODE_EPISODES: TableSpec = TableSpec {
    table: "episodes",
    alias: None,
    columns: &[
        ("episode", Integer),
        ("env", Text),
        ("reward", Float),
        ("success", Bool),
        ("decisions", Integer),
        ("steps", Integer),
        ("collect", Integer),
        ("drive", Integer),
    ],
};

/// `mode-eval` → `evaluation`: one row per scenario and env.
pub const MODE_EVALUATION: TableSpec = TableSpec {
    table: "evaluation",
    alias: Some("scenarios"),
    columns: &[
        ("scenario", Integer),
        ("env", Text),
        ("success", Bool),
        ("steps", Integer),
        ("decisions", Integer),
    ],
};

/// `mode-eval` → `decisions`: one row per mode decision.
pub const MODE_DECISIONS: TableSpec = TableSpec {
    table: "decisions",
    alias: None,
    columns: &[
        ("scenario", Integer),
        ("env", Text),
        ("index", Integer),
        ("start_step", Integer),
        ("mode", Text),
        ("tau", Integer),
    ],
};

/// `strombom-eval` → `evaluation` (or `scenarios`): the rule-based dog on the shared
/// scenarios. A scenario seed column (`seed` or `scenario_seed`) may be present; the
/// report pairs by `scenario` and does not read it.
pub const STROMBOM_EVALUATION: TableSpec = TableSpec {
    table: "evaluation",
    alias: Some("scenarios"),
    columns: &[("scenario", Integer), ("success", Bool), ("steps", Integer)],
};

/// The tables a kind must provide for its cell to count.
pub fn required_tables(kind: &str) -> &'static [TableSpec] {
    match kind {
        PUSH_TRAIN => &[PUSH_EPISODES],
        PUSH_EVAL => &[PUSH_EVALUATION],
        MODE_TRAIN => &[MODE_EPISODES],
        MODE_EVAL => &[MODE_EVALUATION, MODE_DECISIONS],
        STROMBOM_EVAL => &[STROMBOM_EVALUATION],
        _ => &[],
    }
}

/// Reads contract columns of one table of one cell, with errors that name both.
pub struct TableReader<'a> {
    cell: &'a str,
    table: &'a str,
    frame: &'a DataFrame,
}

impl<'a> TableReader<'a> {
    pub fn new(cell: &'a str, table: &'a str, frame: &'a DataFrame) -> Self {
        Self { cell, table, frame }
    }

    fn error(&self, problem: String) -> ReportError {
        ReportError::Table {
            cell: self.cell.to_string(),
            table: self.table.to_string(),
            problem,
        }
    }

    fn column(&self, name: &str) -> Result<&polars::prelude::Column, ReportError> {
        self.frame.column(name).map_err(|_| {
            let present: Vec<String> = self
                .frame
                .get_column_names()
                .iter()
                .map(|n| n.to_string())
                .collect();
            self.error(format!(
                "column `{name}` is missing (columns present: {})",
                present.join(", ")
            ))
        })
    }

    fn no_nulls(&self, name: &str, nulls: usize) -> Result<(), ReportError> {
        if nulls > 0 {
            return Err(self.error(format!("column `{name}` has {nulls} null value(s)")));
        }
        Ok(())
    }

    /// A numeric column (integer or float) as f64.
    pub fn numbers(&self, name: &str) -> Result<Vec<f64>, ReportError> {
        let column = self.column(name)?;
        if !column.dtype().is_primitive_numeric() {
            return Err(self.error(format!(
                "column `{name}` should be numeric, is {}",
                column.dtype()
            )));
        }
        self.no_nulls(name, column.null_count())?;
        let cast = column
            .cast(&DataType::Float64)
            .map_err(|e| self.error(format!("column `{name}`: {e}")))?;
        let values = cast
            .f64()
            .map_err(|e| self.error(format!("column `{name}`: {e}")))?;
        // Null-free, checked above.
        Ok(values.no_null_iter().collect())
    }

    /// A Boolean column.
    pub fn flags(&self, name: &str) -> Result<Vec<bool>, ReportError> {
        let column = self.column(name)?;
        let values = column.bool().map_err(|_| {
            self.error(format!(
                "column `{name}` should be Boolean, is {}",
                column.dtype()
            ))
        })?;
        self.no_nulls(name, values.null_count())?;
        // Null-free, checked above.
        Ok(values.no_null_iter().collect())
    }

    /// A String column.
    pub fn texts(&self, name: &str) -> Result<Vec<String>, ReportError> {
        let column = self.column(name)?;
        let values = column.str().map_err(|_| {
            self.error(format!(
                "column `{name}` should be String, is {}",
                column.dtype()
            ))
        })?;
        self.no_nulls(name, values.null_count())?;
        Ok(values.no_null_iter().map(str::to_string).collect())
    }
}
