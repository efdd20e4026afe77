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
    flipped_and_random(good, 16, |b| {
        let _ = parse(b);
    });
    count + 2 * cases() as usize
}

/// `cases()` copies of `good` with 1 to 7 flipped bytes anywhere, then `cases()` of random
/// bytes behind its first `keep` bytes (the magic, the version, a header length), each
/// handed to `each`.
fn flipped_and_random(good: &[u8], keep: usize, each: impl Fn(&[u8])) {
    let mut runner = TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    });
    let n = good.len();
    runner
        .run(
            &proptest::collection::vec((0..n, 1u8..=255), 1..8),
            |flips| {
                let mut b = good.to_vec();
                for (at, mask) in flips {
                    b[at] ^= mask;
                }
                each(&b);
                Ok(())
            },
        )
        .unwrap();
    runner
        .run(&proptest::collection::vec(any::<u8>(), 0..4096), |tail| {
            let mut b = good[..keep.min(n)].to_vec();
            b.extend_from_slice(&tail);
            each(&b);
            Ok(())
        })
        .unwrap();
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

/// The plan of [`SPEC`] in `case`, and its push-eval cell.
fn push_eval_cell(case: &Case) -> shepherd_runner::plan::CellPlan {
    let source = shepherd_runner::source::SpecSource::read(&case.spec).unwrap();
    let spec = shepherd_runner::load::load(&source).unwrap();
    let plan = shepherd_runner::plan::plan(&source, &spec).unwrap();
    plan.stage("push-eval").unwrap().cells[0].clone()
}

/// Damaged copies of `good` written to `path` one by one, each handed to `read` (which
/// must return, whatever it returns): cuts at every `stride`-th offset, flipped bytes, and
/// random bytes behind the first `keep` bytes. Returns how many cases ran.
fn each_damaged(path: &Path, good: &[u8], stride: usize, keep: usize, read: impl Fn()) -> usize {
    let mut count = 0;
    for cut in (0..good.len()).step_by(stride.max(1)) {
        std::fs::write(path, &good[..cut]).unwrap();
        read();
        count += 1;
    }
    flipped_and_random(good, keep, |b| {
        std::fs::write(path, b).unwrap();
        read();
    });
    std::fs::write(path, good).unwrap();
    count + 2 * cases() as usize
}

/// A claim or failure record that is damaged, of the wrong types or absurd (a claim from
/// the far future, a pid past any host's) reads as no claim or no recorded error, or as a
/// claimant whose staleness and description are computed without a panic.
#[test]
fn damaged_claims_and_failure_records_are_read_without_a_panic() {
    use shepherd_runner::claims::{claim_path, failure_path, holder, record_failure};
    let (case, root) = store();
    let cell = push_eval_cell(&case);
    let claim = claim_path(&root, &cell);
    std::fs::create_dir_all(claim.parent().unwrap()).unwrap();
    let good = serde_json::to_vec(&shepherd_runner::claims::Claimant::this_process()).unwrap();
    let read_claim = || {
        if let Some(by) = holder(&root, &cell) {
            let _ = (
                by.shown(),
                by.stale(None),
                by.stale(Some(std::time::Duration::MAX)),
            );
            let _ = by.stale(Some(std::time::Duration::ZERO));
        }
    };
    let mut claims = each_damaged(&claim, &good, 1, 1, read_claim);
    for text in [
        r#"{"host":"h","pid":"x","process_start":null,"claimed_unix_s":0}"#,
        r#"{"host":"h","pid":4294967295,"process_start":18446744073709551615,"claimed_unix_s":1e308}"#,
        r#"{"host":"h","pid":1,"process_start":null,"claimed_unix_s":-1e308}"#,
        r#"{"host":"","pid":0,"process_start":0,"claimed_unix_s":0,"slurm_job":""}"#,
        r#"[]"#,
        "\u{feff}{}",
        "null",
    ] {
        std::fs::write(&claim, text).unwrap();
        read_claim();
        claims += 1;
    }
    std::fs::write(&claim, [0xff, 0xfe, 0x00]).unwrap();
    read_claim();
    std::fs::remove_file(&claim).unwrap();

    let failure = failure_path(&root, &cell);
    record_failure(&failure, "boom: a cell failed").unwrap();
    let good = std::fs::read(&failure).unwrap();
    let read_failure = || {
        let _ = shepherd_runner::claims::recorded_failure(&root, &cell);
    };
    let failures = each_damaged(&failure, &good, 1, 0, read_failure);
    std::fs::write(&failure, [0xff, 0xfe, 0x00, b'\n']).unwrap();
    read_failure();
    // `status` reads both kinds for every cell that is not complete.
    let status = case.shepherd(&["status"]);
    assert!(status.status.success(), "{}", common::text(&status));
    eprintln!("claims: {claims} cases; failure records: {failures} cases");
}

/// A damaged Parquet table, read as the report and the ranking of upstream cells read
/// tables: behind the cell's checksums, it makes its cell corrupt (to be recomputed) and is
/// never decoded. polars' decoder itself, given the damaged bytes directly, returns an error
/// naming the file or panics (caught by `read_parquet` and returned as that error) for every
/// cut and absurd footer length; flipped bytes inside a page are not fed to it: at 40,000
/// cases one made polars-parquet 0.55 reserve 2^61 bytes for a page's validity and abort the
/// process, which no caller can catch, so no reader of the project decodes a table before
/// its SHA-256 matched its manifest. A table of the wrong schema is an error naming the
/// column.
#[test]
fn damaged_parquet_tables_make_a_corrupt_cell_never_a_panic() {
    use shepherd_runner::tables::{column_mean, read_parquet};
    let (case, root) = store();
    let cell = push_eval_cell(&case);
    let dir = root.join("push-eval").join(&cell.rel);
    let table = dir.join("evaluation.parquet");
    let good = std::fs::read(&table).unwrap();
    let scratch = case.dir.path().join("scratch");
    let copy = scratch.join("evaluation.parquet");
    copy_with(&dir, &scratch, "evaluation.parquet", &good);
    assert!(matches!(
        check_dir(&scratch, &cell.config_hash),
        CellState::Complete(_)
    ));
    let through_the_store = || {
        assert!(
            !matches!(
                check_dir(&scratch, &cell.config_hash),
                CellState::Complete(_)
            ),
            "a damaged table passed its cell's checksums"
        );
    };
    let mut count = each_damaged(&copy, &good, 13, 4, through_the_store);
    let decode = || {
        if let Err(e) = read_parquet(&copy) {
            assert!(e.to_string().contains("evaluation.parquet"), "{e}");
        }
        let _ = column_mean(&copy, "success");
    };
    for cut in (0..good.len()).step_by(3) {
        std::fs::write(&copy, &good[..cut]).unwrap();
        decode();
        count += 1;
    }
    // Absurd footer lengths (the 4 bytes before the closing magic).
    for len in [0u32, 1, 7, u32::MAX, u32::MAX / 2, good.len() as u32] {
        let mut b = good.clone();
        let at = b.len() - 8;
        b[at..at + 4].copy_from_slice(&len.to_le_bytes());
        std::fs::write(&copy, &b).unwrap();
        decode();
        count += 1;
    }
    // The wrong schema: a column of strings where a number is asked for.
    let mut df = polars::df!("success" => ["yes", "no"]).unwrap();
    let mut file = std::fs::File::create(&copy).unwrap();
    shepherd_runner::tables::write_parquet(&mut file, &mut df).unwrap();
    let err = column_mean(&copy, "steps").unwrap_err().to_string();
    assert!(
        err.contains("steps") && err.contains("evaluation.parquet"),
        "{err}"
    );
    let _ = column_mean(&copy, "success");
    eprintln!("parquet tables: {count} cases");
}
