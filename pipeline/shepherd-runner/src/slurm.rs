//! `shepherd slurm SPEC`: the experiment as Slurm job arrays, one per stage that has work
//! left, chained with `--dependency=afterok:` in the order of the stage DAG. Task `i` of a
//! stage's array runs `shepherd run SPEC --stage NAME --cell-index i`; the cells' claims
//! keep tasks (and any other runner on the same artifacts directory) from computing a cell
//! twice. The tasks run a copy of the submitting binary in `.slurm/bin/` (see
//! [`SlurmOptions::binary`]). The scripts go to `<experiment>/.slurm/<stage>.sbatch`, the
//! tasks' logs to
//! `.slurm/logs/`, the submitted job ids to `.slurm/jobs.json` (read by `status`).
//!
//! Slurm refuses array indices of `MaxArraySize` (1001 by default) or more, so a stage of
//! more cells is submitted as several arrays of at most [`ARRAY_SPAN`] indices each, task `t`
//! of part `k` running the cell `base_k + t`; the stages after it wait for every part.
//!
//! Submitting again submits only what is not complete: a stage with every cell complete and
//! nothing upstream resubmitted gets no job; otherwise its array lists the cells that are
//! not complete (all of them below a resubmitted stage, whose inputs may change — a task
//! whose cell is still complete with the same inputs then exits at once).

use crate::error::RunnerError;
use crate::plan::Plan;
use crate::spec::SlurmSpec;
use crate::store::{CellState, Store};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What `shepherd slurm` is given beyond the plan.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    /// The settings: the spec's `[slurm]` with the flags laid over it.
    pub settings: SlurmSpec,
    /// The `shepherd` binary (this one, by absolute path); the tasks run a copy of it in
    /// the artifacts directory.
    pub binary: PathBuf,
    /// The spec and the artifacts directory, as absolute paths.
    pub spec: PathBuf,
    pub artifacts: PathBuf,
    /// The directory the tasks run in (where a `report` stage writes `reports/`).
    pub workdir: PathBuf,
    /// The `sbatch` command.
    pub sbatch: String,
    /// Print the scripts and the commands; submit nothing, write nothing.
    pub dry_run: bool,
}

/// The array indices one job uses at most: Slurm's default `MaxArraySize` is 1001.
pub const ARRAY_SPAN: usize = 1000;

/// One job array: a stage's cells, or a part of them.
#[derive(Debug, Clone, PartialEq)]
pub struct StageJob {
    pub stage: String,
    /// Which part of the stage (0 for a stage of one array).
    pub part: usize,
    /// The first cell index of the part: task `t` runs cell `base + t`.
    pub base: usize,
    /// The cell indices the array runs.
    pub indices: Vec<usize>,
    /// The stages (with jobs of this submission) it waits for.
    pub after: Vec<String>,
    /// The sbatch script.
    pub script: String,
}

/// The job arrays of `plan`'s unfinished work, in submission order.
pub fn jobs(plan: &Plan, store: &Store, opts: &SlurmOptions) -> Result<Vec<StageJob>, RunnerError> {
    let lease = opts
        .settings
        .time
        .as_deref()
        .map(time_seconds)
        .transpose()?;
    let mut submitted: Vec<&str> = Vec::new();
    let mut jobs = Vec::new();
    for stage in &plan.stages {
        let after: Vec<String> = stage
            .depends_on
            .iter()
            .filter(|d| submitted.contains(&d.as_str()))
            .cloned()
            .collect();
        let indices: Vec<usize> = stage
            .cells
            .iter()
            .enumerate()
            .filter(|(_, c)| !after.is_empty() || !matches!(store.check(c), CellState::Complete(_)))
            .map(|(i, _)| i)
            .collect();
        if indices.is_empty() {
            continue;
        }
        submitted.push(&stage.name);
        for (part, (base, indices)) in parts(indices).into_iter().enumerate() {
            let script = script(plan, store, opts, &stage.name, base, &indices, lease);
            jobs.push(StageJob {
                stage: stage.name.clone(),
                part,
                base,
                indices,
                after: after.clone(),
                script,
            });
        }
    }
    Ok(jobs)
}

/// Sorted cell indices split into arrays of at most [`ARRAY_SPAN`] indices: (base, cells).
fn parts(indices: Vec<usize>) -> Vec<(usize, Vec<usize>)> {
    let mut parts: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for i in indices {
        parts
            .entry(i / ARRAY_SPAN * ARRAY_SPAN)
            .or_default()
            .push(i);
    }
    parts.into_iter().collect()
}

/// The sbatch script of one stage's array.
fn script(
    plan: &Plan,
    store: &Store,
    opts: &SlurmOptions,
    stage: &str,
    base: usize,
    indices: &[usize],
    lease: Option<u64>,
) -> String {
    let s = &opts.settings;
    let logs = store.root.join(".slurm").join("logs");
    let offsets: Vec<usize> = indices.iter().map(|i| i - base).collect();
    let mut array = ranges(&offsets);
    if let Some(k) = s.max_parallel {
        array.push_str(&format!("%{k}"));
    }
    let mut out = String::from("#!/bin/bash\n");
    let mut line = |option: String| {
        let _ = writeln!(out, "#SBATCH {option}");
    };
    line(format!("--job-name={}-{stage}", plan.experiment));
    line(format!("--array={array}"));
    line(format!(
        "--output={}/{stage}-%A_%a.out",
        absolute(&logs).display()
    ));
    if let Some(p) = &s.partition {
        line(format!("--partition={p}"));
    }
    if let Some(t) = &s.time {
        line(format!("--time={t}"));
    }
    if let Some(c) = s.cpus_per_task {
        line(format!("--cpus-per-task={c}"));
    }
    if let Some(a) = &s.account {
        line(format!("--account={a}"));
    }
    for extra in &s.extra {
        line(extra.clone());
    }
    let lease = lease.map_or_else(String::new, |l| format!(" --lease {l}"));
    let _ = write!(
        out,
        "set -euo pipefail\ncd {workdir}\nexec {binary} run {spec} --artifacts {artifacts} \
         --stage {stage} --cell-index {index} --jobs {jobs}{lease}\n",
        index = if base == 0 {
            "\"$SLURM_ARRAY_TASK_ID\"".to_string()
        } else {
            format!("\"$(({base} + SLURM_ARRAY_TASK_ID))\"")
        },
        workdir = quoted(&opts.workdir),
        binary = quoted(&opts.binary),
        spec = quoted(&opts.spec),
        artifacts = quoted(&opts.artifacts),
        jobs = s.cpus_per_task.unwrap_or(1),
    );
    out
}

/// `0-3,5,7-8`: Slurm's array syntax for sorted indices.
fn ranges(indices: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let start = indices[i];
        let mut end = start;
        while i + 1 < indices.len() && indices[i + 1] == end + 1 {
            i += 1;
            end = indices[i];
        }
        parts.push(if end == start {
            start.to_string()
        } else {
            format!("{start}-{end}")
        });
        i += 1;
    }
    parts.join(",")
}

/// Why `value` cannot be an `#SBATCH` option's value (`--partition`, `--account`,
/// `--time`), if it cannot: one word of letters, digits and `._,:@+=%/-`. A newline would
/// end the `#SBATCH` line and put the rest of the value into the script as a command;
/// `;`, `$(…)`, quotes and spaces have no business in a partition or account name.
pub fn sbatch_word_error(value: &str) -> Option<String> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || "._,:@+=%/-".contains(c);
    if value.is_empty() {
        return Some("an empty value: leave the key out instead".to_string());
    }
    value.chars().find(|&c| !allowed(c)).map(|c| {
        format!(
            "{value:?} holds {c:?}: an #SBATCH value is one word of letters, digits and ._,:@+=%/-"
        )
    })
}

/// Why `line` cannot be a further `#SBATCH` line (`[slurm] extra`, `--sbatch-line`), if it
/// cannot: it must be one sbatch option (`--mem=4G`, `-C "a&b"`), with no control
/// character (a newline would start a script line of its own) and none of `;`, `` ` ``
/// or `$`, which a reader of the script would take for shell.
pub fn sbatch_option_error(line: &str) -> Option<String> {
    if !line.starts_with('-') {
        return Some(format!(
            "{line:?}: a further #SBATCH line is an sbatch option, starting with '-'"
        ));
    }
    line.chars()
        .find(|&c| c.is_control() || ";`$".contains(c))
        .map(|c| {
            format!(
                "{line:?} holds {c:?}: no control character, ';', '`' or '$' in an #SBATCH line"
            )
        })
}

impl SlurmSpec {
    /// The settings after the flags are laid over the spec: every value that goes into a
    /// script checked, the first bad one named by its flag.
    pub fn check(&self) -> Result<(), RunnerError> {
        let words = [
            ("--partition", &self.partition),
            ("--time", &self.time),
            ("--account", &self.account),
        ];
        let word = words.iter().find_map(|(flag, v)| {
            let why = v.as_deref().and_then(sbatch_word_error)?;
            Some(format!("{flag}: {why}"))
        });
        let option = || {
            self.extra
                .iter()
                .find_map(|l| sbatch_option_error(l))
                .map(|why| format!("--sbatch-line (or [slurm] extra): {why}"))
        };
        match word.or_else(option) {
            Some(why) => Err(RunnerError::BadInput(why)),
            None => Ok(()),
        }
    }
}

/// A path in single quotes for the shell.
fn quoted(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', "'\\''"))
}

fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

/// Seconds of a Slurm time limit: `M`, `M:S`, `H:M:S`, `D-H`, `D-H:M`, `D-H:M:S`.
pub fn time_seconds(text: &str) -> Result<u64, RunnerError> {
    let bad = || {
        RunnerError::BadInput(format!(
            "slurm time {text:?}: expected M, M:S, H:M:S, D-H, D-H:M or D-H:M:S"
        ))
    };
    let number = |s: &str| s.parse::<u64>().map_err(|_| bad());
    let (days, rest) = match text.split_once('-') {
        Some((d, rest)) => (number(d)?, Some(rest)),
        None => (0, None),
    };
    let seconds = match rest {
        Some(rest) => {
            let parts: Vec<&str> = rest.split(':').collect();
            let hms: Vec<u64> = parts.iter().map(|p| number(p)).collect::<Result<_, _>>()?;
            match hms.as_slice() {
                [h] => h * 3600,
                [h, m] => h * 3600 + m * 60,
                [h, m, s] => h * 3600 + m * 60 + s,
                _ => return Err(bad()),
            }
        }
        None => {
            let parts: Vec<u64> = text.split(':').map(number).collect::<Result<_, _>>()?;
            match parts.as_slice() {
                [m] => m * 60,
                [m, s] => m * 60 + s,
                [h, m, s] => h * 3600 + m * 60 + s,
                _ => return Err(bad()),
            }
        }
    };
    Ok(days * 86_400 + seconds)
}

/// Writes the scripts and submits them (or, with `dry_run`, prints both); returns what to
/// print. A failed `sbatch` cancels the jobs this call already submitted, so a submission
/// is all or nothing.
pub fn submit(plan: &Plan, store: &Store, opts: &SlurmOptions) -> Result<String, RunnerError> {
    let staged = staged_binary(store, &opts.binary)?;
    let tasks_run = SlurmOptions {
        binary: staged.clone(),
        ..opts.clone()
    };
    let jobs = jobs(plan, store, &tasks_run)?;
    let mut out = String::new();
    if jobs.is_empty() {
        let _ = writeln!(
            out,
            "{}: every cell is complete; nothing to submit",
            plan.experiment
        );
        return Ok(out);
    }
    let dir = store.root.join(".slurm");
    let script_path = |job: &StageJob| match job.part {
        0 => dir.join(format!("{}.sbatch", job.stage)),
        k => dir.join(format!("{}.{k}.sbatch", job.stage)),
    };
    let command = |job: &StageJob, ids: &BTreeMap<String, Vec<String>>| -> Vec<String> {
        let mut args = vec!["--parsable".to_string()];
        if !job.after.is_empty() {
            let after: Vec<String> = job.after.iter().flat_map(|s| ids[s].clone()).collect();
            args.push(format!("--dependency=afterok:{}", after.join(":")));
        }
        args.push(script_path(job).display().to_string());
        args
    };
    let variable = |job: &StageJob| match job.part {
        0 => format!("JOB_{}", job.stage.replace('-', "_")),
        k => format!("JOB_{}_{k}", job.stage.replace('-', "_")),
    };
    if opts.dry_run {
        let mut ids: BTreeMap<String, Vec<String>> = BTreeMap::new();
        for job in &jobs {
            let _ = writeln!(out, "# {}\n{}", script_path(job).display(), job.script);
            let _ = writeln!(
                out,
                "{}=$({} {})\n",
                variable(job),
                opts.sbatch,
                command(job, &ids).join(" ")
            );
            ids.entry(job.stage.clone())
                .or_default()
                .push(format!("${}", variable(job)));
        }
        return Ok(out);
    }
    check_sbatch(&opts.sbatch)?;
    stage_binary(&opts.binary, &staged)?;
    let queued = still_queued(&submitted(store));
    if !queued.is_empty() {
        return Err(RunnerError::BadInput(format!(
            "jobs of the last submission are still queued ({}): wait for them, or `scancel \
             {}`, then submit again; nothing submitted",
            queued.join(", "),
            queued.join(" ")
        )));
    }
    std::fs::create_dir_all(dir.join("logs"))
        .map_err(|e| RunnerError::io("create", &dir.join("logs"), e))?;
    for job in &jobs {
        let path = script_path(job);
        shepherd_files::write_bytes(&path, job.script.as_bytes())
            .map_err(|e| RunnerError::io("write", &path, e))?;
    }
    let mut ids: BTreeMap<String, Vec<String>> = BTreeMap::new();
    // Stages not resubmitted keep the job of the submission that ran them.
    let mut record_ids = submitted(store);
    for job in &jobs {
        let args = command(job, &ids);
        let result = Command::new(&opts.sbatch).args(&args).output();
        let id = match result {
            Ok(o) if o.status.success() => String::from_utf8_lossy(&o.stdout)
                .trim()
                .split(';')
                .next()
                .unwrap_or_default()
                .to_string(),
            Ok(o) => {
                cancel(ids.values().flatten());
                return Err(RunnerError::BadInput(format!(
                    "sbatch refused the job of stage {} (nothing submitted): {}",
                    job.stage,
                    String::from_utf8_lossy(&o.stderr).trim()
                )));
            }
            Err(e) => {
                cancel(ids.values().flatten());
                return Err(RunnerError::BadInput(format!(
                    "cannot run {} (nothing submitted): {e}",
                    opts.sbatch
                )));
            }
        };
        let _ = writeln!(
            out,
            "submitted {:<20} job {id}  array {} ({} cells){}",
            job.stage,
            ranges(&job.indices.iter().map(|i| i - job.base).collect::<Vec<_>>()),
            job.indices.len(),
            if job.after.is_empty() {
                String::new()
            } else {
                format!("  after {}", job.after.join(", "))
            }
        );
        ids.entry(job.stage.clone()).or_default().push(id);
    }
    record_ids.extend(ids.into_iter().map(|(stage, ids)| (stage, ids.join(","))));
    let record = dir.join("jobs.json");
    let json = serde_json::to_vec_pretty(&record_ids).expect("ids serialise");
    shepherd_files::write_bytes(&record, &json)
        .map_err(|e| RunnerError::io("write", &record, e))?;
    let _ = writeln!(
        out,
        "scripts and logs in {}; `shepherd status` shows progress",
        dir.display()
    );
    Ok(out)
}

/// Where the tasks' copy of `binary` goes: `.slurm/bin/shepherd-<16 hex digits>`, inside
/// the artifacts directory every node shares, named by the build's revision and the file's
/// size and modification time (a rebuilt binary gets a new name without hashing hundreds of
/// megabytes). The tasks run this copy, so a rebuild while jobs wait cannot change the code
/// they run, and the nodes need no binary of their own.
fn staged_binary(store: &Store, binary: &Path) -> Result<PathBuf, RunnerError> {
    let identity = crate::provenance::binary_identity(binary)
        .map_err(|e| RunnerError::io("read", binary, e))?;
    let hash = crate::hash::sha256_hex(identity.as_bytes());
    Ok(absolute(&store.root)
        .join(".slurm")
        .join("bin")
        .join(format!("shepherd-{}", &hash[..16])))
}

/// Puts `binary` at `staged` unless it is there: a hard link where both are on one file
/// system (a rebuild replaces the build's file, never the linked one), else a copy with the
/// original's modification time (so the copy has the binary's identity, and the tasks find
/// the plan index the submission wrote: [`crate::plan_index`]); through a temporary name,
/// then renamed.
fn stage_binary(binary: &Path, staged: &Path) -> Result<(), RunnerError> {
    if staged.is_file() {
        return Ok(());
    }
    let dir = staged.parent().expect("a staged binary has a directory");
    std::fs::create_dir_all(dir).map_err(|e| RunnerError::io("create", dir, e))?;
    let temporary = staged.with_extension(format!("tmp-{}", std::process::id()));
    std::fs::hard_link(binary, &temporary)
        .or_else(|_| {
            std::fs::copy(binary, &temporary)?;
            let modified = std::fs::metadata(binary)?.modified()?;
            std::fs::File::options()
                .write(true)
                .open(&temporary)?
                .set_modified(modified)
        })
        .and_then(|()| std::fs::rename(&temporary, staged))
        .map_err(|e| {
            let _ = std::fs::remove_file(&temporary);
            RunnerError::io("copy the shepherd binary to", staged, e)
        })
}

/// Refuses early, naming the command, when `sbatch` cannot be run at all.
fn check_sbatch(sbatch: &str) -> Result<(), RunnerError> {
    match Command::new(sbatch).arg("--version").output() {
        Ok(_) => Ok(()),
        Err(e) => Err(RunnerError::BadInput(format!(
            "cannot run {sbatch:?} ({e}): `shepherd slurm` needs Slurm's sbatch on the PATH \
             (or --sbatch PATH); nothing submitted"
        ))),
    }
}

/// The jobs among `ids` that `squeue` still lists (none when squeue cannot be run).
fn still_queued(ids: &BTreeMap<String, String>) -> Vec<String> {
    if ids.is_empty() {
        return Vec::new();
    }
    // Every queued job, then ours among them: `squeue -j` fails outright on an id that
    // has left slurmctld's memory.
    Command::new("squeue")
        .args(["-h", "-o", "%F"])
        .output()
        .map(|o| {
            let mut jobs: Vec<String> = String::from_utf8_lossy(&o.stdout)
                .lines()
                .map(|l| l.trim().to_string())
                .filter(|l| ids.values().any(|id| id.split(',').any(|i| i == l)))
                .collect();
            jobs.sort();
            jobs.dedup();
            jobs
        })
        .unwrap_or_default()
}

/// Cancels jobs submitted by a call that then failed.
fn cancel<'a>(ids: impl Iterator<Item = &'a String>) {
    let ids: Vec<&String> = ids.collect();
    if !ids.is_empty() {
        let _ = Command::new("scancel").args(ids).output();
    }
}

/// The job ids of the last submission, by stage (empty if never submitted).
pub fn submitted(store: &Store) -> BTreeMap<String, String> {
    std::fs::read(store.root.join(".slurm").join("jobs.json"))
        .ok()
        .and_then(|b| serde_json::from_slice(&b).ok())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    #[test]
    fn sbatch_values_are_one_word_and_options_stay_on_their_line() {
        for ok in ["gpu", "gpu-a100,cpu", "1-00:00:00", "lab_01", "a.b@c"] {
            assert_eq!(super::sbatch_word_error(ok), None, "{ok}");
        }
        for bad in [
            "", "gpu\nrm", "a;b", "$(id)", "`id`", "a b", "a'b", "a\"b", "a\rb",
        ] {
            assert!(super::sbatch_word_error(bad).is_some(), "{bad:?}");
        }
        for ok in ["--mem=4G", "-C \"intel&avx512\"", "--constraint=a|b"] {
            assert_eq!(super::sbatch_option_error(ok), None, "{ok}");
        }
        for bad in [
            "mem=4G",
            "--mem=4G\nrm -rf ~",
            "--x=a;b",
            "--x=$(id)",
            "--x=`id`",
            "--x=\0",
        ] {
            assert!(super::sbatch_option_error(bad).is_some(), "{bad:?}");
        }
    }

    use super::*;

    #[test]
    fn indices_become_slurm_ranges() {
        assert_eq!(ranges(&[0, 1, 2, 3, 5, 7, 8]), "0-3,5,7-8");
        assert_eq!(ranges(&[4]), "4");
    }

    #[test]
    fn a_stage_beyond_max_array_size_becomes_several_arrays() {
        let indices: Vec<usize> = (0..2500).filter(|i| i % 7 != 3).collect();
        let split = parts(indices.clone());
        assert_eq!(
            split.iter().map(|(base, _)| *base).collect::<Vec<_>>(),
            [0, 1000, 2000]
        );
        assert!(split
            .iter()
            .all(|(base, cells)| cells.iter().all(|c| c - base < ARRAY_SPAN)));
        let joined: Vec<usize> = split.into_iter().flat_map(|(_, cells)| cells).collect();
        assert_eq!(joined, indices);
    }

    #[test]
    fn slurm_time_limits_in_seconds() {
        for (text, s) in [
            ("30", 1800),
            ("5:30", 330),
            ("1:00:00", 3600),
            ("2-0", 172_800),
            ("1-2:30", 95_400),
            ("1-0:0:5", 86_405),
        ] {
            assert_eq!(time_seconds(text).unwrap(), s, "{text}");
        }
        assert!(time_seconds("soon").is_err());
        assert!(time_seconds("1:2:3:4").is_err());
    }
}
