//! The readers of files the project writes, fed damaged copies of real ones: `policy.bin` in
//! both formats (push and mode selection) as every consumer parses it, and a cell's
//! `manifest.json` and `config.toml` as the store checks them. A damaged file is an error
//! (or, for a cell, a corrupt cell to recompute), never a panic: truncations at every
//! offset of the header and at a stride through the weights, flipped bytes, absurd length
//! fields and shapes, and random bytes behind a valid prefix.
//!
//! The case counts here are small, for the ordinary test run; `just fuzz` runs the same
//! properties with `PROPTEST_CASES` cases each (default here: 256).

mod common;

use common::{Case, BIN};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use shepherd_learn::PushPolicy;
use shepherd_mode::ModePolicy;
use shepherd_runner::store::{check_dir, CellState};
use std::path::{Path, PathBuf};
use std::process::Command;

/// A push-train, push-eval and mode-train cell of a few episodes each.
const SPEC: &str = r#"experiment = "fuzz"
[eval_sets.push]
scenarios = 1
[[stage]]
name = "push-train"
kind = "push-train"
params = { episodes = 20 }
[[stage]]
name = "push-eval"
kind = "push-eval"
params = { eval_set = "push" }
[[stage.inputs]]
name = "policy"
from = "push-train"
each = true
[[stage]]
name = "mode-train"
kind = "mode-train"
params = { simplified_episodes = 1, main_episodes = 1 }
[[stage.inputs]]
name = "push_policy"
from = "push-eval"
"#;

fn store() -> (Case, PathBuf) {
    let case = Case::new(SPEC);
    let out = Command::new(BIN)
        .args(["run", "--jobs", "1"])
        .arg(&case.spec)
        .arg("--artifacts")
        .arg(case.artifacts())
        .current_dir(case.dir.path())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", common::text(&out));
    let root = case.artifacts().join("fuzz");
    (case, root)
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(256)
}

/// The offsets a policy is cut at: every byte up to the end of its header (and 64 beyond),
/// then every 61st.
fn cuts(bytes: &[u8]) -> Vec<usize> {
    let header = 16 + u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let dense = (header + 64).min(bytes.len());
    (0..dense).chain((dense..bytes.len()).step_by(61)).collect()
}

/// Runs `parse` on damaged copies of `good`: it must return (Ok or Err) every time, and
/// Err for every truncation. Returns how many cases it ran.
fn damaged<T>(good: &[u8], parse: impl Fn(&[u8]) -> Result<T, String>) -> usize {
    assert!(parse(good).is_ok(), "the undamaged file reads");
    let mut count = 0;
    for cut in cuts(good) {
        assert!(
            parse(&good[..cut]).is_err(),
            "a cut at {cut} of {} read",
            good.len()
        );
        count += 1;
    }
    // Absurd header lengths.
    for len in [0u32, 1, 15, u32::MAX, u32::MAX / 2, good.len() as u32] {
        let mut b = good.to_vec();
        b[12..16].copy_from_slice(&len.to_le_bytes());
        let _ = parse(&b);
        count += 1;
    }
    let mut runner = TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    });
    let n = good.len();
    // Flipped bytes, anywhere.
    runner
        .run(
            &proptest::collection::vec((0..n, 1u8..=255), 1..8),
            |flips| {
                let mut b = good.to_vec();
                for (at, mask) in flips {
                    b[at] ^= mask;
                }
                let _ = parse(&b);
                Ok(())
            },
        )
        .unwrap();
    // Random bytes behind the magic, the version and a header length.
    runner
        .run(&proptest::collection::vec(any::<u8>(), 0..4096), |tail| {
            let mut b = good[..16].to_vec();
            b.extend_from_slice(&tail);
            let _ = parse(&b);
            Ok(())
        })
        .unwrap();
    count + 2 * cases() as usize
}

#[test]
fn damaged_policies_are_errors_never_panics() {
    let (_case, root) = store();
    let push = std::fs::read(root.join("push-train/single/policy.bin")).unwrap();
    let mode = std::fs::read(root.join("mode-train/single/policy.bin")).unwrap();
    let n_push = damaged(&push, |b| {
        PushPolicy::from_bytes(b).map_err(|e| e.to_string())
    });
    let n_mode = damaged(&mode, |b| {
        ModePolicy::from_bytes(b).map_err(|e| e.to_string())
    });
    eprintln!("policy.bin: {n_push} push and {n_mode} mode cases");
}

#[test]
fn absurd_shapes_are_refused_without_allocating_them() {
    let (_case, root) = store();
    let good = std::fs::read(root.join("push-train/single/policy.bin")).unwrap();
    let len = u32::from_le_bytes(good[12..16].try_into().unwrap()) as usize;
    let header = std::str::from_utf8(&good[16..16 + len]).unwrap();
    for shape in [
        "[4294967296, 4294967296]",
        "[1000000000000]",
        "[18446744073709551615, 2]",
    ] {
        let mut json: serde_json::Value = serde_json::from_str(header).unwrap();
        json["arrays"][0]["shape"] = serde_json::from_str(shape).unwrap();
        let text = serde_json::to_vec(&json).unwrap();
        let mut b = good[..12].to_vec();
        b.extend_from_slice(&(text.len() as u32).to_le_bytes());
        b.extend_from_slice(&text);
        b.extend_from_slice(&good[16 + len..]);
        assert!(PushPolicy::from_bytes(&b).is_err(), "shape {shape} read");
    }
}

/// A cell directory copied to `to`, with `file` replaced by `bytes`.
fn copy_with(cell: &Path, to: &Path, file: &str, bytes: &[u8]) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for f in std::fs::read_dir(cell).unwrap() {
        let f = f.unwrap();
        std::fs::copy(f.path(), to.join(f.file_name())).unwrap();
    }
    std::fs::write(to.join(file), bytes).unwrap();
}

#[test]
fn damaged_manifests_and_configs_make_a_corrupt_cell_never_a_panic() {
    let (case, root) = store();
    let cell = root.join("push-train/single");
    let hash = shepherd_runner::store::read_manifest(&cell)
        .unwrap()
        .config_hash;
    assert!(matches!(check_dir(&cell, &hash), CellState::Complete(_)));
    // Another (or a malformed) expected hash is a stale cell, whatever its length.
    for other in ["", "abc", "é", &"0".repeat(64)] {
        assert!(
            matches!(check_dir(&cell, other), CellState::Stale(_)),
            "{other:?}"
        );
    }
    let scratch = case.dir.path().join("scratch");
    let mut count = 0;
    for file in ["manifest.json", "config.toml"] {
        let good = std::fs::read(cell.join(file)).unwrap();
        for cut in (0..good.len()).step_by(7) {
            copy_with(&cell, &scratch, file, &good[..cut]);
            assert!(
                matches!(check_dir(&scratch, &hash), CellState::Corrupt(_)),
                "{file} cut at {cut}"
            );
            count += 1;
        }
        let mut runner = TestRunner::new(Config {
            cases: cases() / 4,
            failure_persistence: None,
            ..Config::default()
        });
        runner
            .run(&(0..good.len(), 1u8..=255), |(at, mask)| {
                let mut b = good.clone();
                b[at] ^= mask;
                copy_with(&cell, &scratch, file, &b);
                // A flip in the manifest's whitespace may leave it valid; anything else
                // is a corrupt (or, for another hash, stale) cell.
                let _ = check_dir(&scratch, &hash);
                Ok(())
            })
            .unwrap();
        count += (cases() / 4) as usize;
    }
    eprintln!("cell files: {count} cases");
}
