//! The trained policies a stage reads from its inputs: the policy files of upstream cells,
//! each read naming the file in any error, and the push-train cell behind a push-eval one.

use crate::stage::InputCell;
use anyhow::Context;
use shepherd_learn::PushPolicy;
use shepherd_mode::ModePolicy;
use std::path::Path;

/// Reads a push policy file, naming it in any error.
pub fn read_push_policy(path: &Path) -> anyhow::Result<PushPolicy> {
    read_policy(path, PushPolicy::from_bytes)
}

/// Reads a mode policy file, naming it in any error.
pub fn read_mode_policy(path: &Path) -> anyhow::Result<ModePolicy> {
    read_policy(path, ModePolicy::from_bytes)
}

/// The file at `path` read and parsed by `parse`, the path named in any error.
fn read_policy<P, E>(path: &Path, parse: impl FnOnce(&[u8]) -> Result<P, E>) -> anyhow::Result<P>
where
    E: std::error::Error + Send + Sync + 'static,
{
    let reading = || format!("while reading {}", path.display());
    let bytes = std::fs::read(path).with_context(reading)?;
    parse(&bytes).with_context(reading)
}

/// The push-train cell behind a `push_policy` input (a push-eval cell).
pub fn push_training_cell(evaluated: &InputCell) -> anyhow::Result<&InputCell> {
    evaluated
        .inputs
        .first()
        .ok_or_else(|| anyhow::anyhow!("push-eval cell {} lists no trained policy", evaluated.id))
}
