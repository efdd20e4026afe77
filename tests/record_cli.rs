//! Trajectory recordings over the real binary: `mode-eval` and `strombom-eval` cells record
//! their first K scenarios while evaluating them, as MCAP and top-view files beside their
//! tables, checksummed like any output, and `shepherd view` makes the Rerun recording from
//! the MCAP file; the tables are byte-identical with recording on and off; `record = 0` writes
//! no recording; a bad stride is refused before anything runs.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_shepherd");

const RECORDING_FILES: [&str; 2] = ["trajectories.mcap", "top_view.json"];

/// Push training and evaluation, mode training and evaluation (curriculum: both envs), and
/// the Strömbom dog, all tiny; `RECORD` is replaced by the evaluations' recording params.
const SPEC: &str = r#"
experiment = "rec"
[eval_sets.push]
scenarios = 2
[eval_sets.herding]
scenarios = 3

[[stage]]
name = "push-train"
kind = "push-train"
grid = { seeds = 1, conditions = ["curriculum"] }
params = { episodes = 3 }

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
grid = { seeds = 1, conditions = ["curriculum"] }
params.simplified_episodes = 2
params.main_episodes = 2
params.simplified = { preset = "simplified", t_max_decisions = 4 }
params.main = { t_max_decisions = 4 }
[[stage.inputs]]
name = "push_policy"
from = "push-eval"
rank_by = "evaluation.success"
top = 1

[[stage]]
name = "mode-eval"
kind = "mode-eval"
params = { eval_set = "herding", simplified = { preset = "simplified", t_max_decisions = 6 }, main = { t_max_decisions = 6 }, RECORD }
[[stage.inputs]]
name = "policy"
from = "mode-train"
each = true

[[stage]]
name = "strombom"
kind = "strombom-eval"
params = { eval_set = "herding", env = { preset = "simplified", t_max_decisions = 20 }, RECORD }
"#;

struct Case {
    dir: tempfile::TempDir,
}

impl Case {
    fn new(record: &str) -> Self {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("rec.toml"), SPEC.replace("RECORD", record)).unwrap();
        Case { dir }
    }

    fn shepherd(&self, command: &str) -> std::process::Output {
        Command::new(BIN)
            .arg(command)
            .arg(self.dir.path().join("rec.toml"))
            .arg("--artifacts")
            .arg(self.dir.path().join("artifacts"))
            .current_dir(self.dir.path())
            .stdin(Stdio::null())
            .output()
            .unwrap()
    }

    fn run(&self) {
        let out = self.shepherd("run");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }

    fn cell(&self, id: &str) -> PathBuf {
        self.dir.path().join("artifacts/rec").join(id)
    }
}

const MODE_CELL: &str = "mode-eval/curriculum/seed-00";
const STROMBOM_CELL: &str = "strombom/single";

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

#[test]
fn evaluations_record_their_first_k_scenarios_beside_their_tables() {
    let case = Case::new("record = 2, record_every = 1");
    case.run();
    for (cell, sheep) in [(MODE_CELL, 50), (STROMBOM_CELL, 15)] {
        let dir = case.cell(cell);
        let mcap = std::fs::read(dir.join("trajectories.mcap")).unwrap();
        assert_eq!(&mcap[..8], b"\x89MCAP0\r\n", "{cell}: MCAP magic");
        assert!(
            !dir.join("trajectories.rrd").exists(),
            "{cell}: no .rrd in the cell"
        );
        let top = read_json(&dir.join("top_view.json"));
        let tracks = top["sheep"].as_array().unwrap();
        assert_eq!(tracks.len(), sheep, "{cell}: one track per sheep");
        // Every step recorded: frames 0, 1, …, the last (at most 200 steps, so the top view
        // keeps them all).
        let steps = top["steps"].as_array().unwrap();
        assert!(steps.iter().enumerate().all(|(i, s)| s == i), "{cell}");
        // Listed with checksums in the manifest; verify re-checks them.
        let manifest = std::fs::read_to_string(dir.join("manifest.json")).unwrap();
        for file in RECORDING_FILES {
            assert!(manifest.contains(file), "{cell}: {file} in the manifest");
        }
    }
    // The mode cell records the main env (50 sheep), not the simplified one.
    let top = read_json(&case.cell(MODE_CELL).join("top_view.json"));
    assert!(top["title"].as_str().unwrap().contains("main env"), "{top}");
    let verify = case.shepherd("verify");
    assert!(
        verify.status.success(),
        "{}",
        String::from_utf8_lossy(&verify.stdout)
    );
}

#[test]
fn recording_changes_no_table_and_record_0_writes_no_recording() {
    let (on, off) = (
        Case::new("record = 3, record_every = 4"),
        Case::new("record = 0"),
    );
    on.run();
    off.run();
    for (cell, tables) in [
        (MODE_CELL, &["evaluation.parquet", "decisions.parquet"][..]),
        (STROMBOM_CELL, &["evaluation.parquet"][..]),
    ] {
        for table in tables {
            let read = |case: &Case| std::fs::read(case.cell(cell).join(table)).unwrap();
            assert!(read(&on) == read(&off), "{cell}/{table} differs");
        }
        for file in RECORDING_FILES {
            assert!(on.cell(cell).join(file).exists(), "{cell}/{file}");
            assert!(!off.cell(cell).join(file).exists(), "{cell}/{file}");
        }
        // Every 4th step and the last.
        let steps = read_json(&on.cell(cell).join("top_view.json"))["steps"].clone();
        let steps: Vec<u64> = steps
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_u64().unwrap())
            .collect();
        let (last, inner) = steps.split_last().unwrap();
        assert!(inner.iter().enumerate().all(|(i, &s)| s == 4 * i as u64));
        assert!(*last > *inner.last().unwrap() && *last <= inner.last().unwrap() + 4);
    }
}

#[test]
fn view_makes_the_rerun_recording_from_the_cell_s_mcap_and_refuses_a_damaged_one() {
    let case = Case::new("record = 2, record_every = 5");
    case.run();
    let view = |target: &Path| {
        Command::new(BIN)
            .arg("view")
            .arg(target)
            // No `rerun` on the PATH: the command names the .rrd and how to open it.
            .env("PATH", case.dir.path())
            .stdin(Stdio::null())
            .output()
            .unwrap()
    };
    let cell = case.cell(STROMBOM_CELL);
    let out = view(&cell);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    let rrd = err
        .split_whitespace()
        .find(|w| w.ends_with(".rrd"))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(err.contains("pip install rerun-sdk=="), "{err}");
    let bytes = std::fs::read(rrd).unwrap();
    assert!(!bytes.is_empty());
    assert!(
        !cell.join("trajectories.rrd").exists(),
        "the cell is left alone"
    );
    // A recording that differs from its manifest is refused, naming the file.
    let mcap = cell.join("trajectories.mcap");
    let mut damaged = std::fs::read(&mcap).unwrap();
    let middle = damaged.len() / 2;
    damaged[middle] ^= 0x40;
    std::fs::write(&mcap, damaged).unwrap();
    let out = view(&cell);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("trajectories.mcap") && err.contains("checksum"),
        "{err}"
    );
}

#[test]
fn a_zero_stride_is_refused_before_running() {
    let case = Case::new("record_every = 0");
    let out = case.shepherd("run");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("record_every") && err.contains("at least 1"),
        "{err}"
    );
    assert!(!case.dir.path().join("artifacts").exists());
}
