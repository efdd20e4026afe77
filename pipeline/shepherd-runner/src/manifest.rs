//! A cell's `manifest.json`: what produced it (config hash, seed, inputs, git revision,
//! package version), how long it took, and the SHA-256 of every file. Written last; a cell
//! is complete only when its manifest exists and every checksum verifies. Timings live
//! here and nowhere else, so every other file is byte-identical between runs.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The manifest format this runner writes and reads.
pub const FORMAT: u32 = 1;

/// The file name.
pub const FILE: &str = "manifest.json";

/// A cell's manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`FORMAT`].
    pub format: u32,
    /// The experiment.
    pub experiment: String,
    /// The stage.
    pub stage: String,
    /// The cell id.
    pub cell: String,
    /// The stage kind.
    pub kind: String,
    /// SHA-256 of the cell's resolved `config.toml`.
    pub config_hash: String,
    /// The cell's seed.
    pub seed: u64,
    /// The upstream cells it read, per input rule, in the order it was given them.
    pub inputs: Vec<ManifestInput>,
    /// Every file of the cell but this one: name → size and SHA-256.
    pub files: BTreeMap<String, FileEntry>,
    /// SHA-256 over the sorted `name sha256` lines of `files`: what downstream cells record.
    pub outputs_digest: String,
    /// Where the code came from.
    pub provenance: Provenance,
    /// When and how fast.
    pub timings: Timings,
}

/// The cells given for one input rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManifestInput {
    /// The rule's name.
    pub name: String,
    /// The cells, best first when ranked.
    pub cells: Vec<InputRef>,
}

/// One upstream cell as read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputRef {
    /// Its id.
    pub cell: String,
    /// Its [`Manifest::outputs_digest`] when read.
    pub outputs_digest: String,
    /// The value it was ranked by, if ranked.
    pub score: Option<f64>,
}

/// One file's checksum.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileEntry {
    /// Size in bytes.
    pub bytes: u64,
    /// SHA-256, lowercase hex.
    pub sha256: String,
}

/// Where the code that produced a cell came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// `shepherd-runner`'s version.
    pub package_version: String,
    /// The git revision the runner binary was built from (embedded at build time), if it
    /// was built in a repository.
    pub git_revision: Option<String>,
    /// Whether tracked files differed from that revision when the binary was built.
    pub git_dirty: Option<bool>,
    /// The SIMD path of Eq. 2's pair sweep the cell ran on (`shepherd_sim::simd`); every
    /// path gives the same bits. Absent in manifests written before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simd: Option<String>,
}

/// When the cell ran.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timings {
    /// Start, seconds since the Unix epoch.
    pub started_unix_s: f64,
    /// Wall time of the cell, seconds.
    pub wall_s: f64,
    /// Episodes (work units) done.
    pub episodes: u64,
    /// Episodes per second.
    pub episodes_per_s: f64,
}

/// The digest of a file list (see [`Manifest::outputs_digest`]).
pub fn outputs_digest(files: &BTreeMap<String, FileEntry>) -> String {
    let lines: String = files
        .iter()
        .map(|(name, f)| format!("{name} {}\n", f.sha256))
        .collect();
    crate::hash::sha256_hex(lines.as_bytes())
}
