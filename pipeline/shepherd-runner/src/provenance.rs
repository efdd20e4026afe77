//! The code a run comes from: the package version and the git revision the binary was
//! built from (embedded by `build.rs`; `None` for a build outside git), with whether
//! tracked files differed from that revision; and the SIMD path the simulator runs.

use crate::manifest::Provenance;

/// The revision this binary was built from.
pub const BUILD_REVISION: &str = env!("SHEPHERD_BUILD_REVISION");

/// `"true"`, `"false"` or `"unknown"`.
const BUILD_DIRTY: &str = env!("SHEPHERD_BUILD_DIRTY");

/// The provenance of cells computed by this binary.
pub fn current() -> Provenance {
    let known = BUILD_REVISION != "unknown";
    Provenance {
        package_version: env!("CARGO_PKG_VERSION").to_string(),
        git_revision: known.then(|| BUILD_REVISION.to_string()),
        git_dirty: match BUILD_DIRTY {
            "true" => Some(true),
            "false" => Some(false),
            _ => None,
        },
        simd: shepherd_sim::simd::selected()
            .ok()
            .map(|p| p.name().to_string()),
    }
}

/// How a provenance reads in a note: the short revision, `(dirty)` if so.
pub fn shown(p: &Provenance) -> String {
    match (&p.git_revision, p.git_dirty) {
        (Some(r), Some(true)) => format!("{} (dirty)", &r[..12.min(r.len())]),
        (Some(r), _) => r[..12.min(r.len())].to_string(),
        (None, _) => "unknown".to_string(),
    }
}

/// Whether a cell made under `made` came from other code than this binary's.
pub fn differs(made: &Provenance, now: &Provenance) -> bool {
    made.git_revision != now.git_revision || made.git_dirty != now.git_dirty
}

/// What tells one build of the binary at `path` from another without reading its bytes:
/// the revision it was built from, its size and its modification time (the name of its
/// staged copy on a cluster, and part of the plan index's key).
pub fn binary_identity(path: &std::path::Path) -> std::io::Result<String> {
    let meta = std::fs::metadata(path)?;
    let modified = meta
        .modified()
        .ok()
        .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
        .map_or(0, |d| d.as_nanos());
    Ok(format!("{BUILD_REVISION} {} {modified}", meta.len()))
}
