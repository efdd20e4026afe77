//! The table contract between the stages and the report: which kind writes which table with
//! which columns, and typed reading of those columns out of a polars DataFrame.
//!
//! | kind | table | columns (optional ones marked `?`) |
//! |---|---|---|
//! | `push-train` | `episodes` | episode, reward, normalized_reward, success, length, d_ab, d_a_dog, bound_d_ab, bound_d_a_dog |
//! | `push-eval` | `evaluation` | scenario, success, length |
//! | `push-train` | `learning_curve`? | episode, success, mean_steps, bound_d_ab, bound_d_a_dog |
//! | `mode-train` | `episodes` | episode, env, reward, success, decisions, steps, collect, drive |
//! | `mode-train` | `learning_curve`? | episode, env, success, mean_steps |
//! | `mode-eval` | `evaluation` | scenario, env, success, steps, decisions, ended_by?, initial_clusters? |
//! | `mode-eval` | `decisions` | scenario, env, index, start_step, mode, tau, held_at_start? |
//! | `selector-eval` | `evaluation` | the mode-eval columns and push_policy |
//! | `selector-eval` | `decisions` | the mode-eval decision columns and push_policy |
//! | `push-strombom` | `evaluation` | the push-eval columns (the Strömbom dog pushing one sheep) |
//! | `strombom-eval` | `evaluation` | scenario, success, steps, ended_by?, initial_clusters? |
//! | `strombom-2014` | `runs` | run, scenario_seed, success, steps, final_distance, collect_share |
//! | `strombom-2014` | `tracks`? | run, success, step, index, x, y (`tracks = true`) |
//!
//! A table marked `?` is written only by cells that ask for it (`eval_every > 0`): one row
//! per checkpoint, the frozen policy scored on a fixed eval set (success a share in [0, 1],
//! mean steps over all scenarios, a failure counted at the steps it ran).
//!
//! `ended_by` is `success`, `decisions` (T_max decisions reached) or `steps` (the
//! 3,500-step budget ran out); `initial_clusters` counts the clusters (connected components
//! of "distance < R_Λ") of the scenario's start; `held_at_start` says the option's Eq. 4
//! already held when it started (a one-step option); `push_policy` is the rank (0, 1, 2) of
//! the push policy a reference selector drove (learned mode run k uses rank k mod 3). The
//! optional columns may be absent (older or synthetic tables); the sections that need them
//! then say "not recorded". A `selector-eval` cell is three runs, one per `push_policy`.
//!
//! Cell axes carry the grid: `condition` and `seed`, and parameter axes (`actions`,
//! `options.drive_offset`, `selector`, `sheep.preset`, `sheep.respond`, `basis.kind`,
//! `env.preset`, ...), values as strings; an `each` stage inherits its upstream cell's
//! axes. How axes make groups is in [`crate::group`]. A kind not listed here is named in
//! the report as not analysed. `selector-eval`'s env is `main`; a `scenario_seed` (or
//! `seed`) column may sit beside `scenario` and is not read (the report pairs by
//! `scenario`).
//!
//! Besides the tables, the report reads a few keys of a cell's `config_summary` where the
//! cell has no axis of that name: `sheep.preset`, `sheep.respond`, `sheep.model`,
//! `basis.kind` and `selector`; and, of push-train cells, `sheep.r_dog` and `curriculum.d0` (Algorithm 1's
//! start `D⁰_aβ = R_πβ + d₀`, for the readings table).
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
    pub columns: &'static [(&'static str, ColumnType)],
    /// Columns read when present (see the module docs).
    pub optional: &'static [(&'static str, ColumnType)],
}

impl ColumnType {
    /// Whether a polars column of `dtype` carries this type.
    pub fn admits(self, dtype: &DataType) -> bool {
        match self {
            Integer => dtype.is_integer(),
            Float => dtype.is_float(),
            Bool => *dtype == DataType::Boolean,
            Text => *dtype == DataType::String,
        }
    }
}

impl TableSpec {
    /// Checks that `frame` has every required column, and every column of the spec it has
    /// (required or optional) typed as the spec says: what a writer checks before the
    /// table goes to disk. The error names the table and the column.
    pub fn check(&self, frame: &DataFrame) -> Result<(), String> {
        for (name, _) in self.columns {
            if frame.column(name).is_err() {
                return Err(format!(
                    "table `{}` lacks the contract column `{name}`",
                    self.table
                ));
            }
        }
        for (name, ty) in self.columns.iter().chain(self.optional) {
            if let Ok(column) = frame.column(name) {
                if !ty.admits(column.dtype()) {
                    return Err(format!(
                        "table `{}`: column `{name}` is {}, the contract says {ty:?}",
                        self.table,
                        column.dtype()
                    ));
                }
            }
        }
        Ok(())
    }

    /// The table's name and frame in `cell`.
    pub fn find<'a>(&self, cell: &'a CellInput) -> Option<(&'a str, &'a DataFrame)> {
        cell.tables
            .get_key_value(self.table)
            .map(|(name, frame)| (name.as_str(), frame))
    }
}

use ColumnType::{Bool, Float, Integer, Text};

pub const PUSH_TRAIN: &str = "push-train";
pub const PUSH_EVAL: &str = "push-eval";
pub const MODE_TRAIN: &str = "mode-train";
pub const MODE_EVAL: &str = "mode-eval";
pub const STROMBOM_EVAL: &str = "strombom-eval";
pub const SELECTOR_EVAL: &str = "selector-eval";
pub const PUSH_STROMBOM: &str = "push-strombom";
pub const STROMBOM_2014: &str = "strombom-2014";

/// How the report treats a kind of the contract.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A stage of the paper's protocol with its own section; an experiment without a cell
    /// of it is told "not run yet".
    Protocol,
    /// A kind with its own section, analysed when an experiment has it.
    Optional,
    /// A kind without a section of its own: the report's "Other stages" section summarises
    /// its tables per group (cells, rows, the mean of every numeric and Boolean contract
    /// column). A new kind starts here, with one entry in [`CONTRACT`].
    Summarised,
}

/// One kind of the contract: its name, the tables its cells must provide, and its role.
#[derive(Debug, Clone, Copy)]
pub struct KindContract {
    pub kind: &'static str,
    pub tables: &'static [TableSpec],
    pub role: Role,
}

/// Every kind the report reads, in report order.
pub const CONTRACT: &[KindContract] = &[
    KindContract {
        kind: PUSH_TRAIN,
        tables: &[PUSH_EPISODES],
        role: Role::Protocol,
    },
    KindContract {
        kind: PUSH_EVAL,
        tables: &[PUSH_EVALUATION],
        role: Role::Protocol,
    },
    KindContract {
        kind: MODE_TRAIN,
        tables: &[MODE_EPISODES],
        role: Role::Protocol,
    },
    KindContract {
        kind: MODE_EVAL,
        tables: &[MODE_EVALUATION, MODE_DECISIONS],
        role: Role::Protocol,
    },
    KindContract {
        kind: STROMBOM_EVAL,
        tables: &[STROMBOM_EVALUATION],
        role: Role::Protocol,
    },
    KindContract {
        kind: SELECTOR_EVAL,
        tables: &[SELECTOR_EVALUATION, SELECTOR_DECISIONS],
        role: Role::Optional,
    },
    KindContract {
        kind: PUSH_STROMBOM,
        tables: &[PUSH_EVALUATION],
        role: Role::Optional,
    },
    KindContract {
        kind: STROMBOM_2014,
        tables: &[STROMBOM_2014_RUNS],
        role: Role::Optional,
    },
];

/// The contract entry of `kind`, if the report reads it.
pub fn of_kind(kind: &str) -> Option<&'static KindContract> {
    CONTRACT.iter().find(|k| k.kind == kind)
}

/// The kinds of the paper's protocol ([`Role::Protocol`]), in report order.
pub fn protocol_kinds() -> impl Iterator<Item = &'static str> {
    CONTRACT
        .iter()
        .filter(|k| k.role == Role::Protocol)
        .map(|k| k.kind)
}

/// Every kind the report analyses.
pub fn known_kind(kind: &str) -> Option<&'static str> {
    of_kind(kind).map(|k| k.kind)
}

/// `push-train` → `episodes`: one row per training episode (docs/model.md §2, Eq. 6).
pub const PUSH_EPISODES: TableSpec = TableSpec {
    table: "episodes",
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
    optional: &[],
};

/// `push-train` → `learning_curve` (cells with `eval_every > 0`): one row per checkpoint.
pub const PUSH_LEARNING_CURVE: TableSpec = TableSpec {
    table: "learning_curve",
    columns: &[
        ("episode", Integer),
        ("success", Float),
        ("mean_steps", Float),
        ("bound_d_ab", Float),
        ("bound_d_a_dog", Float),
    ],
    optional: &[],
};

/// `push-eval` and `push-strombom` → `evaluation`: one row per evaluation scenario.
pub const PUSH_EVALUATION: TableSpec = TableSpec {
    table: "evaluation",
    columns: &[
        ("scenario", Integer),
        ("success", Bool),
        ("length", Integer),
    ],
    optional: &[("scenario_seed", Integer)],
};

/// `mode-train` → `episodes`: one row per training episode, in either env.
pub const MODE_EPISODES: TableSpec = TableSpec {
    table: "episodes",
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
    optional: &[],
};

/// `mode-train` → `learning_curve` (cells with `eval_every > 0`): one row per checkpoint.
pub const MODE_LEARNING_CURVE: TableSpec = TableSpec {
    table: "learning_curve",
    columns: &[
        ("episode", Integer),
        ("env", Text),
        ("success", Float),
        ("mean_steps", Float),
    ],
    optional: &[],
};

/// `mode-eval` → `evaluation`: one row per scenario and env.
pub const MODE_EVALUATION: TableSpec = TableSpec {
    table: "evaluation",
    columns: &[
        ("scenario", Integer),
        ("env", Text),
        ("success", Bool),
        ("steps", Integer),
        ("decisions", Integer),
    ],
    optional: &[("ended_by", Text), ("initial_clusters", Integer)],
};

/// `selector-eval` → `evaluation`: one row per scenario, env and push policy (env is
/// `main`); `push_policy` is required.
pub const SELECTOR_EVALUATION: TableSpec = TableSpec {
    table: "evaluation",
    columns: &[
        ("scenario", Integer),
        ("env", Text),
        ("success", Bool),
        ("steps", Integer),
        ("decisions", Integer),
        ("push_policy", Integer),
    ],
    optional: &[("ended_by", Text), ("initial_clusters", Integer)],
};

/// `selector-eval` → `decisions`: one row per decision, with its push policy.
pub const SELECTOR_DECISIONS: TableSpec = TableSpec {
    table: "decisions",
    columns: &[
        ("scenario", Integer),
        ("env", Text),
        ("index", Integer),
        ("start_step", Integer),
        ("mode", Text),
        ("tau", Integer),
        ("push_policy", Integer),
    ],
    optional: DECISION_OPTIONAL,
};

/// `mode-eval` → `decisions`: one row per mode decision.
pub const MODE_DECISIONS: TableSpec = TableSpec {
    table: "decisions",
    columns: &[
        ("scenario", Integer),
        ("env", Text),
        ("index", Integer),
        ("start_step", Integer),
        ("mode", Text),
        ("tau", Integer),
    ],
    optional: DECISION_OPTIONAL,
};

/// The optional columns of both `decisions` tables: Eq. 4 at the option's start, the
/// `options.held = "refuse"` log, the flock's geometry at the decision (`geometry = true`).
const DECISION_OPTIONAL: &[(&str, ColumnType)] = &[
    ("held_at_start", Bool),
    ("refused", Bool),
    ("clusters", Integer),
    ("lccm_goal", Float),
    ("cluster_gap", Float),
];

/// `strombom-eval` → `evaluation`: the rule-based dog on the shared
/// scenarios. A scenario seed column (`seed` or `scenario_seed`) may be present; the
/// report pairs by `scenario` and does not read it.
pub const STROMBOM_EVALUATION: TableSpec = TableSpec {
    table: "evaluation",
    columns: &[("scenario", Integer), ("success", Bool), ("steps", Integer)],
    optional: &[("ended_by", Text), ("initial_clusters", Integer)],
};

/// `strombom-2014` → `runs`: Strömbom et al. (2014)'s shepherd on their own agents
/// (docs/model.md §9), one row per run: `run` (index in the eval set), `scenario_seed`,
/// `success` (herded within the time limit), `steps` (to success, or the limit),
/// `final_distance` (of the agents' centre of mass from the target at the end) and
/// `collect_share` (the share of the shepherd's moving steps spent collecting).
pub const STROMBOM_2014_RUNS: TableSpec = TableSpec {
    table: "runs",
    columns: &[
        ("run", Integer),
        ("scenario_seed", Integer),
        ("success", Bool),
        ("steps", Integer),
        ("final_distance", Float),
        ("collect_share", Float),
    ],
    optional: &[],
};

/// `strombom-2014` → `tracks` (only with `tracks = true`): the paths of the cell's first
/// successful and first failed run, every `track_every` steps and the last: `run`,
/// `success`, `step`, `index` (0…N−1 an agent, N the shepherd), `x`, `y`.
pub const STROMBOM_2014_TRACKS: TableSpec = TableSpec {
    table: "tracks",
    columns: &[
        ("run", Integer),
        ("success", Bool),
        ("step", Integer),
        ("index", Integer),
        ("x", Float),
        ("y", Float),
    ],
    optional: &[],
};

/// The tables a kind must provide for its cell to count (none for a kind the report
/// does not read).
pub fn required_tables(kind: &str) -> &'static [TableSpec] {
    of_kind(kind).map_or(&[], |k| k.tables)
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

    /// Whether the table has the column (for the optional ones).
    pub fn has(&self, name: &str) -> bool {
        self.frame.column(name).is_ok()
    }

    /// An optional numeric column: `None` when absent, an error when present but broken.
    pub fn optional_numbers(&self, name: &str) -> Result<Option<Vec<f64>>, ReportError> {
        self.has(name).then(|| self.numbers(name)).transpose()
    }

    /// An optional Boolean column.
    pub fn optional_flags(&self, name: &str) -> Result<Option<Vec<bool>>, ReportError> {
        self.has(name).then(|| self.flags(name)).transpose()
    }

    /// An optional String column.
    pub fn optional_texts(&self, name: &str) -> Result<Option<Vec<String>>, ReportError> {
        self.has(name).then(|| self.texts(name)).transpose()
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
