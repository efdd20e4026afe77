//! The build stamp (`pipeline/shepherd-runner/build.rs`) is rebuilt only when the revision
//! or a compiled source changes: rewriting a committed report, editing an experiment spec
//! and refreshing git's index (as `git status` does) compile nothing, so the run, verify
//! and report steps of `just experiment` use one binary and record one build.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `cargo build` of the runner's binary in the test profile; its stderr.
fn build_runner() -> String {
    let out = Command::new(env!("CARGO"))
        .args([
            "build",
            "--locked",
            "-p",
            "shepherd-runner",
            "--bin",
            "shepherd",
        ])
        .current_dir(root())
        .output()
        .expect("cargo runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "cargo build failed:\n{stderr}");
    stderr
}

/// Rewrites `path` with its own bytes through a rename, as the report writer does, so a
/// concurrent reader never sees it half-written; the content stays what git has.
fn rewrite_in_place(path: &Path) {
    let bytes = std::fs::read(path).expect("the file exists");
    let temporary = path.with_extension("stamp-test.tmp");
    std::fs::write(&temporary, &bytes).expect("writable checkout");
    std::fs::rename(&temporary, path).expect("rename in place");
}

#[test]
fn a_rewritten_report_compiles_nothing() {
    let root = root();
    let git_status = || {
        Command::new("git")
            .args(["status", "--porcelain"])
            .current_dir(&root)
            .output()
    };
    if !root.join(".git").exists() || !git_status().is_ok_and(|o| o.status.success()) {
        eprintln!("skipped: {} is not a git checkout", root.display());
        return;
    }
    build_runner();
    rewrite_in_place(&root.join("reports/paper/report.md"));
    rewrite_in_place(&root.join("experiments/quick.toml"));
    git_status().expect("git status runs");
    let second = build_runner();
    assert!(
        !second.contains("Compiling"),
        "a rewritten report and a refreshed index recompiled the runner:\n{second}"
    );
}
