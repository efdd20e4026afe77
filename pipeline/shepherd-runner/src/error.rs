//! The runner's errors and the exit status each maps to: 2 for bad input (a spec, an
//! argument, an artifacts directory that cannot be used, a held lock), 1 for a run or a
//! verification that failed.

use std::fmt;
use std::path::PathBuf;

/// A problem with something the user wrote, located as precisely as possible.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecError {
    /// The file it is in.
    pub file: PathBuf,
    /// 1-based line and column, where the problem has a place in the file.
    pub location: Option<(usize, usize)>,
    /// The key path, e.g. `stage[1].params.env.n_sheep`.
    pub path: Option<String>,
    /// The offending value as written, where there is one.
    pub value: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some((line, column)) = self.location {
            write!(f, ":{line}:{column}")?;
        }
        write!(f, ": ")?;
        match (&self.path, &self.value) {
            (Some(path), Some(value)) => write!(f, "`{path}` = {value}: ")?,
            (Some(path), None) => write!(f, "`{path}`: ")?,
            _ => {}
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for SpecError {}

/// Everything that stops a command.
#[derive(Debug, thiserror::Error)]
pub enum RunnerError {
    /// The spec is invalid.
    #[error("{0}")]
    Spec(#[from] SpecError),
    /// Another bad input: an argument, an unusable artifacts directory, a held lock.
    #[error("{0}")]
    BadInput(String),
    /// Cells failed while running.
    #[error("{0}")]
    RunFailed(String),
    /// `verify` found mismatches, missing or incomplete cells.
    #[error("{0}")]
    VerifyFailed(String),
}

impl RunnerError {
    /// The process exit status for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            RunnerError::Spec(_) | RunnerError::BadInput(_) => 2,
            RunnerError::RunFailed(_) | RunnerError::VerifyFailed(_) => 1,
        }
    }

    /// An I/O failure on a path the user chose (the artifacts directory).
    pub fn io(what: &str, path: &std::path::Path, err: std::io::Error) -> Self {
        RunnerError::BadInput(format!("cannot {what} {}: {err}", path.display()))
    }
}
