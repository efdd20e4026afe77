//! What the integration tests over the `shepherd` binary share: a temporary directory with
//! a spec in it, the binary run on it, and its output as text for assertion messages.

#![allow(dead_code)] // each test crate uses its own part of this module

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

pub const BIN: &str = env!("CARGO_BIN_EXE_shepherd");

/// A temporary directory with a spec file in it.
pub struct Case {
    pub dir: tempfile::TempDir,
    pub spec: PathBuf,
}

impl Case {
    pub fn new(spec_text: &str) -> Self {
        let dir = tempfile::tempdir().unwrap();
        let spec = dir.path().join("spec.toml");
        fs::write(&spec, spec_text).unwrap();
        Case { dir, spec }
    }

    pub fn artifacts(&self) -> PathBuf {
        self.dir.path().join("artifacts")
    }

    pub fn shepherd(&self, args: &[&str]) -> Output {
        let mut cmd = Command::new(BIN);
        cmd.args(args)
            .arg(&self.spec)
            .current_dir(self.dir.path())
            .stdin(Stdio::null());
        if args[0] != "expand" {
            cmd.arg("--artifacts").arg(self.artifacts());
        }
        cmd.output().unwrap()
    }

    pub fn run(&self, extra: &[&str]) -> Output {
        let mut args = vec!["run"];
        args.extend_from_slice(extra);
        let out = self.shepherd(&args);
        assert!(out.status.success(), "run failed: {}", text(&out));
        out
    }

    /// Runs the spec and expects a bad-input refusal mentioning every one of `needles`.
    pub fn refused(&self, needles: &[&str]) -> String {
        for command in ["expand", "run"] {
            let out = self.shepherd(&[command]);
            let err = String::from_utf8_lossy(&out.stderr).into_owned();
            assert_eq!(out.status.code(), Some(2), "{command}: {}", text(&out));
            assert!(err.contains("spec.toml"), "names the file: {err}");
            for needle in needles {
                assert!(
                    err.contains(needle),
                    "{command}: expected {needle:?} in: {err}"
                );
            }
            assert!(!self.artifacts().exists(), "{command} wrote artifacts");
        }
        String::from_utf8_lossy(&self.shepherd(&["run"]).stderr).into_owned()
    }
}

pub fn text(out: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Every file under `dir`, relative path → bytes.
pub fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                // The plan index is a cache keyed by the spec's text, not a result.
                if !path.ends_with(".plan") {
                    stack.push(path);
                }
            } else {
                let rel = path
                    .strip_prefix(dir)
                    .unwrap()
                    .to_string_lossy()
                    .into_owned();
                out.insert(rel, fs::read(&path).unwrap());
            }
        }
    }
    out
}

/// Asserts two artifact directories hold the same Parquet tables (more than `at_least`),
/// byte for byte, naming those that differ.
pub fn assert_same_tables(a: &Path, b: &Path, at_least: usize) {
    let tables = |dir: &Path| -> BTreeMap<String, Vec<u8>> {
        files(dir)
            .into_iter()
            .filter(|(name, _)| name.ends_with(".parquet"))
            .collect()
    };
    let (a, b) = (tables(a), tables(b));
    assert!(a.len() > at_least, "{} tables", a.len());
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    let differ: Vec<&String> = a.keys().filter(|k| a[*k] != b[*k]).collect();
    assert!(differ.is_empty(), "tables differ: {differ:?}");
}
