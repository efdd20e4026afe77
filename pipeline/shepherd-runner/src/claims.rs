//! Per-cell claims, so that several runners (threads of one, processes on one machine,
//! Slurm array tasks on many nodes) share one experiment directory and never compute the
//! same cell twice. A runner computes a cell only while it holds the cell's claim:
//! `<experiment>/.claims/<stage>/<cell>.claim`, created with `O_EXCL` (atomic on local
//! file systems and on NFSv3+), holding the claimant's host, pid, the process's start time
//! and the claim's start time.
//!
//! A claim is stale when its process is gone (same host, and no process with that pid and
//! start time), or, with a lease, when it is older than the lease (the only test that works
//! across hosts: a node that died holds its claims until then). A stale claim is taken over
//! by renaming it away first (only one runner's rename succeeds), then claiming afresh; the
//! runner says so.

use crate::plan::CellPlan;
use serde::{Deserialize, Serialize};
use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// Who holds a claim.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Claimant {
    pub host: String,
    pub pid: u32,
    /// The process's start time in clock ticks since boot (`/proc/<pid>/stat` field 22), to
    /// tell a live claimant from a new process that reuses its pid.
    pub process_start: Option<u64>,
    /// When the claim was taken, seconds since the Unix epoch.
    pub claimed_unix_s: f64,
    /// The Slurm job and array task that holds it, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slurm_job: Option<String>,
}

impl Claimant {
    /// This process, now.
    pub fn this_process() -> Claimant {
        let pid = std::process::id();
        let slurm_job = std::env::var("SLURM_ARRAY_JOB_ID")
            .ok()
            .map(|job| match std::env::var("SLURM_ARRAY_TASK_ID") {
                Ok(task) => format!("{job}_{task}"),
                Err(_) => job,
            })
            .or_else(|| std::env::var("SLURM_JOB_ID").ok());
        Claimant {
            host: host_name(),
            pid,
            process_start: process_start(pid),
            claimed_unix_s: now_unix_s(),
            slurm_job,
        }
    }

    /// How the claimant reads in a message.
    pub fn shown(&self) -> String {
        let job = self
            .slurm_job
            .as_ref()
            .map_or_else(String::new, |j| format!(", Slurm job {j}"));
        format!("pid {} on {}{job}", self.pid, self.host)
    }

    /// Why this claim no longer holds, if it does not: its process is gone (same host) or
    /// it is older than `lease`.
    pub fn stale(&self, lease: Option<Duration>) -> Option<String> {
        if self.host == host_name() {
            let alive = match (process_start(self.pid), self.process_start) {
                (None, _) => false,
                (Some(now), Some(then)) => now == then,
                (Some(_), None) => true,
            };
            if !alive {
                return Some(format!("{} has exited", self.shown()));
            }
        }
        let age = now_unix_s() - self.claimed_unix_s;
        match lease {
            Some(lease) if age > lease.as_secs_f64() => Some(format!(
                "{} claimed it {age:.0} s ago, past the lease of {} s",
                self.shown(),
                lease.as_secs()
            )),
            _ => None,
        }
    }
}

/// A held claim; dropping it releases the claim (removes the file, if still ours).
#[derive(Debug)]
pub struct Claim {
    path: PathBuf,
    text: String,
}

impl Drop for Claim {
    fn drop(&mut self) {
        // Only remove the file if it is still ours (a lease may have let another take it).
        if std::fs::read_to_string(&self.path).is_ok_and(|t| t == self.text) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// What trying to claim a cell gave.
#[derive(Debug)]
pub enum Attempt {
    /// Ours; with the reason when a stale claim was taken over.
    Claimed(Claim, Option<String>),
    /// Another live runner holds it.
    Held(Claimant),
}

/// The claim file of `cell` in the experiment directory `root`.
pub fn claim_path(root: &Path, cell: &CellPlan) -> PathBuf {
    root.join(".claims")
        .join(&cell.stage)
        .join(format!("{}.claim", cell.rel))
}

/// Who holds `cell`'s claim, if anyone (an unreadable claim file counts as held by nobody
/// known: `None`).
pub fn holder(root: &Path, cell: &CellPlan) -> Option<Claimant> {
    let text = std::fs::read_to_string(claim_path(root, cell)).ok()?;
    serde_json::from_str(&text).ok()
}

/// Tries to claim `cell`; a stale claim (see [`Claimant::stale`]) is taken over.
pub fn try_claim(
    root: &Path,
    cell: &CellPlan,
    lease: Option<Duration>,
) -> std::io::Result<Attempt> {
    let path = claim_path(root, cell);
    std::fs::create_dir_all(path.parent().expect("a claim has a directory"))?;
    let me = Claimant::this_process();
    let text = serde_json::to_string(&me).expect("a claimant serialises");
    let mut took_over = None;
    // Two rounds: claim; or find the claim stale, move it away, claim again.
    for _ in 0..2 {
        let created = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
            .or_else(|e| {
                // Another runner's clean-up may have removed the empty directory.
                if e.kind() != std::io::ErrorKind::NotFound {
                    return Err(e);
                }
                std::fs::create_dir_all(path.parent().expect("a claim has a directory"))?;
                OpenOptions::new().write(true).create_new(true).open(&path)
            });
        match created {
            Ok(mut file) => {
                file.write_all(text.as_bytes())?;
                file.sync_all()?;
                let claim = Claim {
                    path: path.clone(),
                    text: text.clone(),
                };
                return Ok(Attempt::Claimed(claim, took_over));
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(e),
        }
        let existing = std::fs::read_to_string(&path).unwrap_or_default();
        let Ok(holder) = serde_json::from_str::<Claimant>(&existing) else {
            // Being written this instant (created, not yet filled), or damaged: a damaged
            // claim is stale only by its age.
            let old = std::fs::metadata(&path)
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age > Duration::from_secs(60));
            if old && take_away(&path)? {
                took_over = Some("its claim file was unreadable".to_string());
                continue;
            }
            return Ok(Attempt::Held(Claimant {
                host: "(unknown)".into(),
                pid: 0,
                process_start: None,
                claimed_unix_s: 0.0,
                slurm_job: None,
            }));
        };
        match holder.stale(lease) {
            Some(why) if take_away(&path)? => took_over = Some(why),
            Some(_) => continue, // another runner moved it away first: race for it again
            None => return Ok(Attempt::Held(holder)),
        }
    }
    match holder(root, cell) {
        Some(holder) => Ok(Attempt::Held(holder)),
        None => Err(std::io::Error::other(format!(
            "cannot claim {}: it keeps changing hands",
            path.display()
        ))),
    }
}

/// Removes `cell`'s claim when its holder is stale ([`Claimant::stale`]): a runner killed
/// after committing the cell but before releasing its claim leaves one on a complete cell,
/// which nobody would claim again. Live holders' claims stay.
pub fn clear_stale(root: &Path, cell: &CellPlan, lease: Option<Duration>) -> std::io::Result<()> {
    if holder(root, cell).is_some_and(|h| h.stale(lease).is_some()) {
        take_away(&claim_path(root, cell))?;
    }
    Ok(())
}

/// Whether any claim file is present under `<root>/.claims` (some runner is computing).
pub fn any_held(root: &Path) -> bool {
    fn walk(dir: &Path) -> bool {
        std::fs::read_dir(dir).is_ok_and(|entries| {
            entries.flatten().any(|e| {
                let path = e.path();
                if path.is_dir() {
                    walk(&path)
                } else {
                    path.extension().is_some_and(|x| x == "claim")
                }
            })
        })
    }
    walk(&root.join(".claims"))
}

/// Where a cell's last failure is recorded: `<experiment>/.failed/<stage>/<cell>.txt`.
pub fn failure_path(root: &Path, cell: &CellPlan) -> PathBuf {
    root.join(".failed")
        .join(&cell.stage)
        .join(format!("{}.txt", cell.rel))
}

/// Records a cell's failure (who, when, the error), replacing an older record.
pub fn record_failure(path: &Path, error: &str) -> std::io::Result<()> {
    std::fs::create_dir_all(path.parent().expect("a failure record has a directory"))?;
    let by = Claimant::this_process();
    let text = format!(
        "{}\nfailed at {:.0} (Unix time) on {}\n",
        error,
        by.claimed_unix_s,
        by.shown()
    );
    shepherd_files::write_bytes(path, text.as_bytes()).map(|_| ())
}

/// The error a cell's failure record holds (its first line), if there is one.
pub fn recorded_failure(root: &Path, cell: &CellPlan) -> Option<String> {
    let text = std::fs::read_to_string(failure_path(root, cell)).ok()?;
    text.lines().next().map(str::to_string)
}

/// Renames a stale claim away (to a name of its own, then removes it): `false` when
/// another runner did so first.
fn take_away(path: &Path) -> std::io::Result<bool> {
    let aside = path.with_extension(format!("stale-{}-{}", std::process::id(), now_nanos()));
    match std::fs::rename(path, &aside) {
        Ok(()) => {
            let _ = std::fs::remove_file(&aside);
            Ok(true)
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(e),
    }
}

fn now_unix_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

fn now_nanos() -> u128 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos())
}

/// This machine's host name (`/proc/sys/kernel/hostname`, else `HOSTNAME`, else
/// `localhost`).
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_string())
        .ok()
        .filter(|h| !h.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "localhost".to_string())
}

/// The start time of process `pid` in clock ticks since boot, `None` if there is no such
/// process (or no `/proc`).
fn process_start(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) may hold spaces and parentheses: fields after the last ')'.
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(19)?.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell(rel: &str) -> CellPlan {
        CellPlan {
            id: format!("s/{rel}"),
            stage: "s".into(),
            rel: rel.into(),
            ..CellPlan::default()
        }
    }

    #[test]
    fn a_claim_excludes_others_until_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let c = cell("seed-00");
        let Attempt::Claimed(claim, None) = try_claim(dir.path(), &c, None).unwrap() else {
            panic!("the first claim succeeds");
        };
        let Attempt::Held(by) = try_claim(dir.path(), &c, None).unwrap() else {
            panic!("a live claim is held");
        };
        assert_eq!(by.pid, std::process::id());
        assert!(by.stale(None).is_none());
        drop(claim);
        assert!(!claim_path(dir.path(), &c).exists());
        assert!(matches!(
            try_claim(dir.path(), &c, None).unwrap(),
            Attempt::Claimed(_, None)
        ));
    }

    /// A claim on `c` by a process that has exited; its path.
    fn write_dead_claim(root: &Path, c: &CellPlan) -> PathBuf {
        let path = claim_path(root, c);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        let dead = Claimant {
            pid: u32::MAX - 1,
            process_start: Some(1),
            ..Claimant::this_process()
        };
        std::fs::write(&path, serde_json::to_string(&dead).unwrap()).unwrap();
        path
    }

    #[test]
    fn a_dead_holder_s_claim_is_cleared_and_a_live_one_kept() {
        let dir = tempfile::tempdir().unwrap();
        let c = cell("nested/seed-02");
        let path = write_dead_claim(dir.path(), &c);
        clear_stale(dir.path(), &c, None).unwrap();
        assert!(!path.exists());
        let Attempt::Claimed(_claim, None) = try_claim(dir.path(), &c, None).unwrap() else {
            panic!("a free cell is claimed");
        };
        clear_stale(dir.path(), &c, None).unwrap();
        assert!(path.exists(), "a live holder's claim stays");
        // No claim at all: nothing to do.
        clear_stale(dir.path(), &cell("nested/seed-03"), None).unwrap();
    }

    #[test]
    fn a_dead_process_s_claim_or_one_past_its_lease_is_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let c = cell("nested/seed-01");
        let path = write_dead_claim(dir.path(), &c);
        let Attempt::Claimed(claim, Some(why)) = try_claim(dir.path(), &c, None).unwrap() else {
            panic!("a dead claimant's claim is taken over");
        };
        assert!(why.contains("has exited"), "{why}");
        drop(claim);
        let elsewhere = Claimant {
            host: "another-node".into(),
            claimed_unix_s: now_unix_s() - 100.0,
            ..Claimant::this_process()
        };
        std::fs::write(&path, serde_json::to_string(&elsewhere).unwrap()).unwrap();
        assert!(matches!(
            try_claim(dir.path(), &c, None).unwrap(),
            Attempt::Held(_)
        ));
        let lease = Some(Duration::from_secs(60));
        let Attempt::Claimed(_, Some(why)) = try_claim(dir.path(), &c, lease).unwrap() else {
            panic!("a claim past its lease is taken over");
        };
        assert!(why.contains("past the lease of 60 s"), "{why}");
    }
}
