//! What can go wrong while encoding a recording (a bug or an unrepresentable value); the
//! runner writes the bytes and names the file when that fails.

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("while encoding the MCAP recording: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("while reading the MCAP recording: {0}")]
    Decode(String),
    #[error("while encoding the Rerun recording: {0}")]
    Rerun(String),
}
