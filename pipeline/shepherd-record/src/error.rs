//! What can go wrong while recording: encoding (a bug or an unrepresentable value) and, more
//! likely, writing the file (permissions, disk full). Every I/O error names the path.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// Writing, syncing or renaming the file failed; nothing was left under `path`.
    #[error("could not write the recording {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("while encoding the MCAP recording: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("while encoding the Rerun recording: {0}")]
    Rerun(String),
}
