//! `shepherd slurm` on a real single-node Slurm cluster (`tools/slurm-local.sh`): quick.toml
//! submitted as job arrays gives byte-identical tables to a local run, a killed array task
//! is resubmitted without a corrupt cell, and bad input (no sbatch, an unknown partition)
//! is refused with exit 2 and nothing submitted. Where the script cannot start a cluster
//! (not root, no Debian packages) the test says so and passes: the rest of the suite runs.
//! `SHEPHERD_SLURM_TEST=skip` skips it too.

mod common;

use common::{assert_same_tables, text, BIN};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn script(action: &str) -> Output {
    Command::new(root().join("tools/slurm-local.sh"))
        .arg(action)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

/// The cluster for the test's lifetime: started if needed, stopped if this test started it.
struct Cluster {
    started_here: bool,
}

impl Cluster {
    fn start() -> Option<Cluster> {
        if std::env::var("SHEPHERD_SLURM_TEST").is_ok_and(|v| v == "skip") {
            eprintln!("slurm test skipped: SHEPHERD_SLURM_TEST=skip");
            return None;
        }
        let running =
            String::from_utf8_lossy(&script("status").stdout).contains("slurmctld running");
        let out = script("start");
        if !out.status.success() {
            eprintln!(
                "slurm test skipped: tools/slurm-local.sh cannot start a cluster here: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            );
            return None;
        }
        Some(Cluster {
            started_here: !running,
        })
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if self.started_here {
            script("stop");
        }
    }
}

fn shepherd(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .current_dir(dir)
        .env_remove("SHEPHERD_SIMD")
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

fn quick() -> String {
    root().join("experiments/quick.toml").display().to_string()
}

/// Polls `squeue` until no job of this user is queued (sbatch --wait polls far slower).
fn wait_for_queue(timeout: Duration) {
    let start = Instant::now();
    while start.elapsed() < timeout {
        let out = Command::new("squeue").arg("-h").output().unwrap();
        if out.stdout.is_empty() {
            return;
        }
        std::thread::sleep(Duration::from_millis(250));
    }
    panic!("jobs still queued after {timeout:?}");
}

fn queue_is_empty() -> bool {
    Command::new("squeue")
        .arg("-h")
        .output()
        .unwrap()
        .stdout
        .is_empty()
}

/// The pid of the first process whose command line contains `needle`.
fn wait_for_process(needle: &str, timeout: Duration) -> String {
    let start = Instant::now();
    while start.elapsed() < timeout {
        let out = Command::new("pgrep")
            .args(["-f", "--", needle])
            .output()
            .unwrap();
        if let Some(pid) = String::from_utf8_lossy(&out.stdout).lines().next() {
            return pid.to_string();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    panic!("no process {needle:?} after {timeout:?}");
}

#[test]
fn quick_through_slurm_matches_a_local_run_and_bad_input_submits_nothing() {
    let Some(_cluster) = Cluster::start() else {
        return;
    };
    let started = Instant::now();
    let (slurm, local) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let artifacts = slurm.path().join("artifacts").display().to_string();
    let spec = quick();

    // Bad input: no sbatch, an unknown partition. Exit 2, nothing submitted.
    for (flag, value, named) in [
        ("--sbatch", "/nonexistent/sbatch", "/nonexistent/sbatch"),
        ("--partition", "no-such-partition", "partition"),
    ] {
        let out = shepherd(
            slurm.path(),
            &["slurm", &spec, "--artifacts", &artifacts, flag, value],
        );
        assert_eq!(out.status.code(), Some(2), "{}", text(&out));
        let said = text(&out);
        assert!(
            said.contains("nothing submitted") && said.contains(named),
            "{said}"
        );
    }
    assert!(queue_is_empty(), "a refused submission left jobs queued");

    // The real thing.
    let out = shepherd(slurm.path(), &["slurm", &spec, "--artifacts", &artifacts]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("submitted report"), "{}", text(&out));
    // The tasks run the submitting binary's copy inside the shared artifacts directory.
    let script = std::fs::read_to_string(
        slurm
            .path()
            .join("artifacts/quick/.slurm/push-train.sbatch"),
    )
    .unwrap();
    assert!(script.contains("/quick/.slurm/bin/shepherd-"), "{script}");
    wait_for_queue(Duration::from_secs(300));
    let status = shepherd(slurm.path(), &["status", &spec, "--artifacts", &artifacts]);
    let said = text(&status);
    assert!(!said.contains("\n  failed  "), "{said}");
    let out = shepherd(slurm.path(), &["verify", &spec, "--artifacts", &artifacts]);
    assert!(out.status.success(), "{}", text(&out));
    // Everything is complete: a second submission submits nothing.
    let out = shepherd(slurm.path(), &["slurm", &spec, "--artifacts", &artifacts]);
    assert!(text(&out).contains("nothing to submit"), "{}", text(&out));

    let local_artifacts = local.path().join("artifacts").display().to_string();
    let out = shepherd(
        local.path(),
        &["run", &spec, "--artifacts", &local_artifacts, "--jobs", "2"],
    );
    assert!(out.status.success(), "{}", text(&out));
    assert_same_tables(
        &slurm.path().join("artifacts"),
        &local.path().join("artifacts"),
        50,
    );

    // kill -9 of an array task mid-cell: its stage and those after it do not complete; the
    // resubmission takes the abandoned claim over, and the tables are a local run's.
    let killed = tempfile::tempdir().unwrap();
    let artifacts = killed.path().join("artifacts").display().to_string();
    let out = shepherd(killed.path(), &["slurm", &spec, "--artifacts", &artifacts]);
    assert!(out.status.success(), "{}", text(&out));
    let task = wait_for_process("--stage mode-train --cell-index", Duration::from_secs(120));
    std::thread::sleep(Duration::from_millis(300));
    Command::new("kill").args(["-9", &task]).status().unwrap();
    wait_for_queue(Duration::from_secs(300));
    let status = text(&shepherd(
        killed.path(),
        &["status", &spec, "--artifacts", &artifacts],
    ));
    assert!(
        status.contains("abandoned:") && status.contains("has exited"),
        "{status}"
    );
    let out = shepherd(killed.path(), &["slurm", &spec, "--artifacts", &artifacts]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(
        !text(&out).contains("submitted push-train"),
        "{}",
        text(&out)
    );
    wait_for_queue(Duration::from_secs(300));
    let out = shepherd(killed.path(), &["verify", &spec, "--artifacts", &artifacts]);
    assert!(out.status.success(), "{}", text(&out));
    assert_same_tables(
        &killed.path().join("artifacts"),
        &local.path().join("artifacts"),
        50,
    );
    eprintln!(
        "quick.toml through the local Slurm and a local run: {:.1} s",
        started.elapsed().as_secs_f64()
    );
}
