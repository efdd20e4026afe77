//! Writing the report's files (through the pipeline's one atomic writer) and naming them.

use std::fs;
use std::path::Path;

use crate::error::ReportError;

/// Writes `bytes` to `path` through the pipeline's one atomic writer (`shepherd_files`).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    shepherd_files::write_bytes(path, bytes)
        .map(|_| ())
        .map_err(|source| ReportError::Io {
            path: path.to_path_buf(),
            source,
        })
}

/// Creates a directory and its parents.
pub fn create_dir(path: &Path) -> Result<(), ReportError> {
    fs::create_dir_all(path).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// A name made safe for a file stem: ASCII letters, digits, `-` and `_`; others become `_`.
pub fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
