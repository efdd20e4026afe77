//! Embeds the git revision the binary is built from, and whether tracked files differed
//! from it, so a cell records the code that computed it rather than the checkout it was
//! run in (a stale binary would otherwise claim the newest commit). A build outside git
//! records `unknown`.

use std::path::Path;
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    let revision = git(&["rev-parse", "HEAD"]);
    let in_repository = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../.git")
        .exists();
    if revision.is_none() && in_repository {
        println!("cargo:warning=git rev-parse HEAD failed: this build records revision `unknown`");
    }
    let dirty = revision
        .as_ref()
        .and_then(|_| git(&["status", "--porcelain", "--untracked-files=no"]))
        .map(|s| if s.is_empty() { "false" } else { "true" });
    println!(
        "cargo:rustc-env=SHEPHERD_BUILD_REVISION={}",
        revision.as_deref().unwrap_or("unknown")
    );
    println!(
        "cargo:rustc-env=SHEPHERD_BUILD_DIRTY={}",
        dirty.unwrap_or("unknown")
    );
    // Rebuild the stamp when a commit, a checkout or the index changes, and when any
    // tracked source of the workspace may have (the dirty flag).
    if let Some(git_dir) = git(&["rev-parse", "--absolute-git-dir"]) {
        let git_dir = Path::new(&git_dir);
        for file in ["HEAD", "index", "packed-refs"] {
            println!("cargo:rerun-if-changed={}", git_dir.join(file).display());
        }
        if let Some(head) = git(&["symbolic-ref", "-q", "HEAD"]) {
            println!("cargo:rerun-if-changed={}", git_dir.join(head).display());
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for path in [
        "pipeline",
        "experiments",
        "tests",
        "Cargo.toml",
        "Cargo.lock",
    ] {
        println!("cargo:rerun-if-changed={}", root.join(path).display());
    }
}
