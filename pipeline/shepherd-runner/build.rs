//! Embeds the git revision the binary is built from, and whether the sources that go into
//! it differed from that revision, so a cell records the code that computed it rather than
//! the checkout it was run in (a stale binary would otherwise claim the newest commit). A
//! build outside git records `unknown`.
//!
//! The stamp is rebuilt only when what it says can change: the commit (HEAD and the ref it
//! names) or a compiled source. Nothing else in the checkout counts — a rewritten report, an
//! edited experiment spec or a refreshed git index leave both the stamp and the binary as
//! they are, so the run, verify and report steps of one experiment record one build. Git is
//! read with `--no-optional-locks`, so the build never rewrites the index (which `git
//! status` otherwise refreshes under its lock).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Git's output in the workspace root, trimmed; `None` when git fails or is missing.
fn git<S: AsRef<std::ffi::OsStr>>(root: &Path, args: &[S]) -> Option<String> {
    let out = Command::new("git")
        .arg("--no-optional-locks")
        .args(args)
        .current_dir(root)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The workspace files compiled into the binary, relative to the workspace root: every
/// crate's sources, manifest and build script, and the workspace manifest and lock file.
/// (The bench crate and the crates' tests are not in the binary; tests are left out, the
/// bench's few sources are an over-approximation that costs nothing.)
fn compiled_sources(root: &Path) -> Vec<PathBuf> {
    let mut paths = vec![PathBuf::from("Cargo.toml"), PathBuf::from("Cargo.lock")];
    let mut crates: Vec<PathBuf> = std::fs::read_dir(root.join("pipeline"))
        .map(|dir| dir.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    crates.sort();
    for dir in crates.into_iter().filter(|d| d.join("Cargo.toml").exists()) {
        let name = Path::new("pipeline").join(dir.file_name().expect("a crate directory"));
        for part in ["src", "Cargo.toml", "build.rs"] {
            if dir.join(part).exists() {
                paths.push(name.join(part));
            }
        }
    }
    paths
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let sources = compiled_sources(&root);
    let revision = git(&root, &["rev-parse", "HEAD"]);
    if revision.is_none() && root.join(".git").exists() {
        println!("cargo:warning=git rev-parse HEAD failed: this build records revision `unknown`");
    }
    let dirty = revision
        .as_ref()
        .and_then(|_| {
            let mut args = ["status", "--porcelain", "--untracked-files=no", "--"]
                .map(std::ffi::OsString::from)
                .to_vec();
            args.extend(sources.iter().map(|p| p.as_os_str().to_owned()));
            git(&root, &args)
        })
        .map(|s| if s.is_empty() { "false" } else { "true" });
    println!(
        "cargo:rustc-env=SHEPHERD_BUILD_REVISION={}",
        revision.as_deref().unwrap_or("unknown")
    );
    println!(
        "cargo:rustc-env=SHEPHERD_BUILD_DIRTY={}",
        dirty.unwrap_or("unknown")
    );
    // What names the revision: HEAD, the ref it points to, loose or packed. `--git-path`
    // resolves them in a linked worktree too, where HEAD is the worktree's own. Only paths
    // that exist are watched (cargo counts a missing one as changed on every build): a ref
    // with no loose file yet is watched through the nearest existing directory above it,
    // which its creation by the next commit touches.
    let git_path = |name: &str| {
        let args = ["rev-parse", "--path-format=absolute", "--git-path", name];
        git(&root, &args).map(PathBuf::from)
    };
    let mut watched: Vec<PathBuf> = ["HEAD", "packed-refs"]
        .into_iter()
        .filter_map(git_path)
        .filter(|p| p.exists())
        .collect();
    if let Some(head) = git(&root, &["symbolic-ref", "-q", "HEAD"]).and_then(|r| git_path(&r)) {
        watched.extend(head.ancestors().find(|p| p.exists()).map(Path::to_path_buf));
    }
    for path in watched {
        println!("cargo:rerun-if-changed={}", path.display());
    }
    for path in &sources {
        println!("cargo:rerun-if-changed={}", root.join(path).display());
    }
}
