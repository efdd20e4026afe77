//! The code a run comes from: the package version and the git revision, looked up once
//! per command.

use crate::manifest::Provenance;
use std::path::Path;
use std::process::Command;

/// The provenance of cells computed now, with git asked in `dir`.
pub fn current(dir: &Path) -> Provenance {
    let git = |args: &[&str]| {
        Command::new("git")
            .arg("-C")
            .arg(dir)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let git_revision = git(&["rev-parse", "HEAD"]);
    let git_dirty = git_revision
        .as_ref()
        .and_then(|_| git(&["status", "--porcelain", "--untracked-files=no"]))
        .map(|s| !s.is_empty());
    Provenance {
        package_version: env!("CARGO_PKG_VERSION").to_string(),
        git_revision,
        git_dirty,
    }
}
