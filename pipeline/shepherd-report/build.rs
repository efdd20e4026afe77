//! Stamps the report crate with a digest of its own sources (`src/**`), so a report names
//! the rendering code that wrote it and `shepherd report` rewrites a report whenever that
//! code differs from the code now compiled (`RENDERER` in `lib.rs`). FNV-1a 64 over each
//! file's path and bytes in sorted order: stable across platforms, and no dependency.

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            files(&path, out);
        } else {
            out.push(path);
        }
    }
}

fn main() {
    println!("cargo:rerun-if-changed=src");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut paths = Vec::new();
    files(&root.join("src"), &mut paths);
    paths.sort();
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for b in bytes {
            hash ^= u64::from(*b);
            hash = hash.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for path in &paths {
        let relative = path.strip_prefix(root).unwrap_or(path);
        // Forward slashes, so the digest does not depend on the platform's separator.
        feed(relative.to_string_lossy().replace('\\', "/").as_bytes());
        feed(&[0]);
        feed(&std::fs::read(path).unwrap_or_default());
        feed(&[0]);
    }
    println!("cargo:rustc-env=SHEPHERD_REPORT_SOURCES={hash:016x}");
}
