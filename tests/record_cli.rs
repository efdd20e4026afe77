//! The `record` stage over the real binary: trajectory logs of the first K scenarios of
//! each evaluation cell, as MCAP and Rerun files in the record cell, checksummed like any
//! output; and a cell of a kind `record` cannot read is refused with a clear error.

use std::path::Path;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_shepherd");

const SPEC: &str = r#"
experiment = "rec"
[eval_sets.herding]
scenarios = 3

[[stage]]
name = "strombom"
kind = "strombom-eval"
params.eval_set = "herding"
params.env = { preset = "simplified", t_max_decisions = 12 }

[[stage]]
name = "record"
kind = "record"
params = { scenarios = 2 }
[[stage.inputs]]
name = "evaluated"
from = "strombom"
each = true
"#;

fn shepherd(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new(BIN)
        .args(args)
        .arg(dir.join("rec.toml"))
        .arg("--artifacts")
        .arg(dir.join("artifacts"))
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

#[test]
fn record_writes_mcap_and_rrd_for_the_first_k_scenarios() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("rec.toml"), SPEC).unwrap();
    let out = shepherd(dir.path(), &["run"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cell = dir.path().join("artifacts/rec/record/single");
    let mcap = std::fs::read(cell.join("trajectories.mcap")).unwrap();
    assert_eq!(&mcap[..8], b"\x89MCAP0\r\n", "MCAP magic");
    let rrd = std::fs::metadata(cell.join("trajectories.rrd")).unwrap();
    let top: serde_json::Value =
        serde_json::from_slice(&std::fs::read(cell.join("top_view.json")).unwrap()).unwrap();
    assert_eq!(
        top["sheep"].as_array().unwrap().len(),
        15,
        "one track per sheep"
    );
    assert!(rrd.len() > 0);
    // Both are listed, with checksums, in the cell's manifest; verify re-checks them.
    let manifest = std::fs::read_to_string(cell.join("manifest.json")).unwrap();
    assert!(manifest.contains("trajectories.mcap") && manifest.contains("trajectories.rrd"));
    let verify = shepherd(dir.path(), &["verify"]);
    assert!(
        verify.status.success(),
        "{}",
        String::from_utf8_lossy(&verify.stdout)
    );
}

#[test]
fn record_refuses_zero_scenarios_before_running() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("rec.toml"),
        SPEC.replace("scenarios = 2", "scenarios = 0"),
    )
    .unwrap();
    let out = shepherd(dir.path(), &["run"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("scenarios") && err.contains("at least 1"),
        "{err}"
    );
    assert!(!dir.path().join("artifacts").exists());
}
