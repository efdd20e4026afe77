//! `shepherd`: the experiment runner's command line — `expand`, `run`, `slurm`, `status`,
//! `verify` and `report` over an experiment spec (see the `shepherd_runner` crate docs for the format).

#![forbid(unsafe_code)]

use clap::{Parser, Subcommand};
use shepherd_runner::error::RunnerError;
use shepherd_runner::plan::Plan;
use shepherd_runner::run::{run, RunOptions};
use shepherd_runner::shard::Shard;
use shepherd_runner::source::SpecSource;
use shepherd_runner::store::Store;
use shepherd_runner::{
    expand, load, parameters, plan, plan_index, provenance, report, stages, verify,
};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `shepherd --version`: the package version and the build stamp (revision, and whether the
/// compiled sources differed from it).
const VERSION: &str = concat!(
    env!("CARGO_PKG_VERSION"),
    " (revision ",
    env!("SHEPHERD_BUILD_REVISION"),
    ", sources dirty: ",
    env!("SHEPHERD_BUILD_DIRTY"),
    ")"
);

#[derive(Parser)]
#[command(
    name = "shepherd",
    version = VERSION,
    about = "Runs the shepherding reproduction's experiments from TOML specs."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print every cell (id, config hash, axis values) and the counts per stage.
    Expand {
        /// The experiment spec.
        spec: PathBuf,
        /// Also print each cell's resolved config.toml.
        #[arg(long)]
        configs: bool,
    },
    /// Print the parameter reference: every stage kind's `[stage.params]` keys with type,
    /// default and meaning, as Markdown (`shepherd kinds > docs/parameters.md` regenerates
    /// that file).
    Kinds {
        /// Only this kind (e.g. `strombom-eval`).
        kind: Option<String>,
    },
    /// Run the experiment's cells, skipping complete ones.
    Run {
        /// The experiment spec.
        spec: PathBuf,
        /// Worker threads (default: the number of cores).
        #[arg(long, short)]
        jobs: Option<usize>,
        /// Recompute complete cells too.
        #[arg(long)]
        force: bool,
        /// Run only shard K of N (cells i with i mod N = K − 1, in plan order).
        #[arg(long, value_name = "K/N")]
        shard: Option<Shard>,
        /// With --cell-index: the stage of the one cell to run.
        #[arg(long, value_name = "NAME", requires = "cell_index")]
        stage: Option<String>,
        /// With --stage: run only the stage's cell at this index (0-based, plan order), as
        /// a Slurm array task does; the stages it needs must be complete.
        #[arg(long, value_name = "I", requires = "stage")]
        cell_index: Option<usize>,
        /// Treat a cell's claim older than this many seconds as abandoned, even if its
        /// runner (on another host) may live [default: only claims of exited processes on
        /// this host are abandoned].
        #[arg(long, value_name = "SECONDS")]
        lease: Option<u64>,
        /// The artifacts directory.
        #[arg(long, default_value = "artifacts")]
        artifacts: PathBuf,
    },
    /// Submit the experiment to Slurm: one job array per stage with work left, chained by
    /// afterok dependencies (settings from the spec's [slurm] table, overridden by flags).
    Slurm {
        /// The experiment spec.
        spec: PathBuf,
        /// The artifacts directory (on a file system every node shares).
        #[arg(long, default_value = "artifacts")]
        artifacts: PathBuf,
        /// Print the scripts and the sbatch commands; submit and write nothing.
        #[arg(long)]
        dry_run: bool,
        /// `#SBATCH --partition`.
        #[arg(long)]
        partition: Option<String>,
        /// `#SBATCH --time` (also the claims' lease).
        #[arg(long)]
        time: Option<String>,
        /// `#SBATCH --cpus-per-task`, and each task's --jobs.
        #[arg(long)]
        cpus_per_task: Option<u32>,
        /// `#SBATCH --account`.
        #[arg(long)]
        account: Option<String>,
        /// At most K tasks of an array at once (`--array=…%K`).
        #[arg(long, value_name = "K")]
        max_parallel: Option<u32>,
        /// A further `#SBATCH` line, e.g. `--sbatch-line=--mem=4G` (repeatable).
        #[arg(long = "sbatch-line", value_name = "OPTION")]
        sbatch_lines: Vec<String>,
        /// The sbatch command.
        #[arg(long, default_value = "sbatch")]
        sbatch: String,
    },
    /// Per stage: cells complete, claimed (by whom), failed (with the error), not started;
    /// and the Slurm job ids of the last `shepherd slurm`.
    Status {
        /// The experiment spec.
        spec: PathBuf,
        /// The artifacts directory.
        #[arg(long, default_value = "artifacts")]
        artifacts: PathBuf,
    },
    /// Check every cell's checksums, config hash and inputs; report every mismatch.
    Verify {
        /// The experiment spec.
        spec: PathBuf,
        /// The artifacts directory.
        #[arg(long, default_value = "artifacts")]
        artifacts: PathBuf,
    },
    /// Write the experiment's report (report.md, report.html, tables/*.csv, figures/*)
    /// from its complete cells, naming every missing one.
    Report {
        /// The experiment spec.
        spec: PathBuf,
        /// The artifacts directory.
        #[arg(long, default_value = "artifacts")]
        artifacts: PathBuf,
        /// The directory to write the report into [default: reports/<experiment> beside the
        /// artifacts directory: reports/<experiment> for the default artifacts].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write reports/CLAIMS.md and README.md's results block from the committed reports'
    /// claims ledgers (`--check`: write nothing, fail when either is stale).
    Summary {
        /// The repository root (holding README.md and reports/).
        #[arg(long, default_value = ".")]
        root: PathBuf,
        /// Compare only: exit with status 2 when a generated file is stale.
        #[arg(long)]
        check: bool,
    },
    /// Open a recording in the Rerun viewer: an evaluation cell's directory or its
    /// trajectories.mcap (turned into a .rrd under the temporary directory, after the
    /// file is checked against the cell's manifest), or a .rrd file. Without `rerun` on the
    /// PATH, prints the command that installs the matching viewer and opens the .rrd.
    View {
        /// A cell directory, a .rrd or a .mcap file.
        target: PathBuf,
    },
}

/// Writes a command's whole output to stdout; a reader that closed the pipe early
/// (`shepherd expand … | head`) has what it wanted, so that is not an error (`print!` would
/// panic).
fn emit(text: &str) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("error: cannot write the output: {e}");
        }
    }
}

fn main() -> ExitCode {
    match execute(Cli::parse().command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// `--stage NAME --cell-index I`, checked against the plan.
fn one_cell(plan: &Plan, stage: String, index: usize) -> Result<(String, usize), RunnerError> {
    let Some(s) = plan.stage(&stage) else {
        let names: Vec<&str> = plan.stages.iter().map(|s| s.name.as_str()).collect();
        return Err(RunnerError::BadInput(format!(
            "--stage {stage:?}: no such stage in {}; stages: {}",
            plan.experiment,
            names.join(", ")
        )));
    };
    if index >= s.cells.len() {
        return Err(RunnerError::BadInput(format!(
            "--cell-index {index}: stage {stage} has {} cell(s) (indices 0..{})",
            s.cells.len(),
            s.cells.len().saturating_sub(1)
        )));
    }
    Ok((stage, index))
}

fn load_plan(spec: &Path) -> Result<Plan, RunnerError> {
    let source = SpecSource::read(spec)?;
    let parsed = load::load(&source)?;
    Ok(plan::plan(&source, &parsed)?)
}

fn execute(command: Command) -> Result<(), RunnerError> {
    match command {
        Command::Summary { root, check } => {
            let stale = shepherd_runner::summary::run(&root, check)?;
            for path in &stale {
                println!("wrote {}", path.display());
            }
            if stale.is_empty() {
                println!("summary: README.md's results block and reports/CLAIMS.md are current");
            }
            Ok(())
        }
        Command::View { target } => match shepherd_runner::store::check_recording(&target)
            .map_err(RunnerError::BadInput)
            .and_then(|()| {
                shepherd_record::view::view(&target)
                    .map_err(|e| RunnerError::BadInput(e.to_string()))
            }) {
            Ok(viewer @ shepherd_record::view::Viewer::Missing { .. }) => {
                Err(RunnerError::BadInput(viewer.to_string()))
            }
            Ok(shepherd_record::view::Viewer::Started { rrd, mut child }) => {
                println!("opened {} in the Rerun viewer", rrd.display());
                child
                    .wait()
                    .map_err(|e| RunnerError::io("wait for the viewer of", &rrd, e))?;
                Ok(())
            }
            Err(e) => Err(e),
        },
        Command::Kinds { kind } => {
            let text = match kind {
                None => parameters::markdown(stages::registry()),
                Some(name) => match stages::find(&name) {
                    Some(kind) => parameters::kind_markdown(kind),
                    None => {
                        return Err(RunnerError::BadInput(format!(
                            "no stage kind {name:?}; kinds: {}",
                            stages::names().join(", ")
                        )))
                    }
                },
            };
            emit(&text);
            Ok(())
        }
        Command::Expand { spec, configs } => {
            emit(&expand::render(&load_plan(&spec)?, configs));
            Ok(())
        }
        Command::Run {
            spec,
            jobs,
            force,
            shard,
            stage,
            cell_index,
            lease,
            artifacts,
        } => {
            let source = SpecSource::read(&spec)?;
            let parsed = load::load(&source)?;
            let store = Store::new(&artifacts, &parsed.experiment);
            let key = plan_index::key(&source.text);
            // A task reads its cell and inputs from the plan index when one is there; else
            // (and for every other run) the whole experiment is planned and indexed.
            let indexed = match (&stage, cell_index) {
                (Some(stage), Some(index)) => {
                    plan_index::task_plan(&store, &key, &source, &parsed, stage, index)?
                        .map(|plan| (plan, Some((stage.clone(), 0))))
                }
                _ => None,
            };
            let planned_in_full = indexed.is_none();
            let (plan, only) = match indexed {
                Some(scoped) => scoped,
                None => {
                    let plan = plan::plan(&source, &parsed)?;
                    let only = match (stage, cell_index) {
                        (Some(stage), Some(index)) => Some(one_cell(&plan, stage, index)?),
                        _ => None,
                    };
                    (plan, only)
                }
            };
            let jobs = jobs.unwrap_or_else(|| {
                std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
            });
            if jobs == 0 {
                return Err(RunnerError::BadInput("--jobs must be at least 1".into()));
            }
            // A SHEPHERD_SIMD the simulator cannot honour stops the run before any cell.
            shepherd_sim::simd::selected().map_err(|e| RunnerError::BadInput(e.to_string()))?;
            let provenance = provenance::current();
            let options = RunOptions {
                jobs,
                force,
                shard,
                only: only.clone(),
                lease: lease.map(std::time::Duration::from_secs),
            };
            if planned_in_full {
                // Written once the arguments are known good: a refused run writes nothing.
                plan_index::ensure(&store, &key, &plan);
            }
            let summary = run(&plan, &store, &options, &provenance)?;
            let by_others = match summary.by_others {
                0 => String::new(),
                n => format!(", {n} completed by other runners"),
            };
            println!(
                "{}: computed {} cells, skipped {} complete cells{by_others}{}",
                plan.experiment,
                summary.computed,
                summary.skipped,
                shard.map(|s| format!(" (shard {s})")).unwrap_or_default()
            );
            if let Some(idle) = summary.idle_share(jobs) {
                println!(
                    "elapsed {:.1} s; cells ran {:.1} s in all on {jobs} thread(s); idle share {:.1} %",
                    summary.elapsed_seconds,
                    summary.busy_seconds,
                    100.0 * idle
                );
            }
            for stage in &summary.waiting {
                println!(
                    "waiting: stage {stage} (cells of other shards or a failed upstream stage)"
                );
            }
            if let Some((stage, index)) = &only {
                let cell = &plan.stage(stage).expect("checked").cells[*index];
                if summary.failed.is_empty()
                    && !matches!(
                        store.check(cell),
                        shepherd_runner::store::CellState::Complete(_)
                    )
                {
                    return Err(RunnerError::RunFailed(format!(
                        "cell {} did not run: a stage it needs is not complete ({})",
                        cell.id,
                        summary.waiting.join(", ")
                    )));
                }
            }
            if summary.failed.is_empty() {
                Ok(())
            } else {
                let lines: Vec<String> = summary
                    .failed
                    .iter()
                    .map(|(what, e)| format!("  {what}: {e}"))
                    .collect();
                Err(RunnerError::RunFailed(format!(
                    "{} failed:\n{}",
                    summary.failed.len(),
                    lines.join("\n")
                )))
            }
        }
        Command::Slurm {
            spec,
            artifacts,
            dry_run,
            partition,
            time,
            cpus_per_task,
            account,
            max_parallel,
            sbatch_lines,
            sbatch,
        } => {
            let source = SpecSource::read(&spec)?;
            let plan = plan::plan(&source, &load::load(&source)?)?;
            let store = Store::new(&artifacts, &plan.experiment);
            if !dry_run {
                // The array's tasks read their cells from the index, not from a plan each.
                plan_index::ensure(&store, &plan_index::key(&source.text), &plan);
            }
            let base = plan.slurm.clone();
            let mut extra = base.extra;
            extra.extend(sbatch_lines);
            let settings = shepherd_runner::spec::SlurmSpec {
                partition: partition.or(base.partition),
                time: time.or(base.time),
                cpus_per_task: cpus_per_task.or(base.cpus_per_task),
                account: account.or(base.account),
                max_parallel: max_parallel.or(base.max_parallel),
                extra,
            };
            settings.check()?;
            let absolute =
                |p: &Path| std::path::absolute(p).map_err(|e| RunnerError::io("resolve", p, e));
            let binary = std::env::current_exe()
                .map_err(|e| RunnerError::io("locate", Path::new("the shepherd binary"), e))?;
            let options = shepherd_runner::slurm::SlurmOptions {
                settings,
                binary,
                spec: absolute(&spec)?,
                artifacts: absolute(&artifacts)?,
                workdir: absolute(Path::new("."))?,
                sbatch,
                dry_run,
            };
            print!(
                "{}",
                shepherd_runner::slurm::submit(&plan, &store, &options)?
            );
            Ok(())
        }
        Command::Status { spec, artifacts } => {
            let plan = load_plan(&spec)?;
            let store = Store::new(&artifacts, &plan.experiment);
            emit(&shepherd_runner::status::render(&plan, &store));
            Ok(())
        }
        Command::Verify { spec, artifacts } => {
            let plan = load_plan(&spec)?;
            let store = Store::new(&artifacts, &plan.experiment);
            emit(&verify::verify(&plan, &store)?);
            Ok(())
        }
        Command::Report {
            spec,
            artifacts,
            out,
        } => {
            let plan = load_plan(&spec)?;
            let store = Store::new(&artifacts, &plan.experiment);
            let out = out.unwrap_or_else(|| report::default_dir(&store, &plan.experiment));
            print!(
                "{}",
                describe_report(&report::write(&plan, &store, &out, true)?)
            );
            Ok(())
        }
    }
}

/// What `report` prints: where, from how many cells, and every missing cell with why.
fn describe_report(outcome: &report::ReportOutcome) -> String {
    let r = &outcome.record;
    let mut text = match &outcome.written_by_stage {
        Some(cell) => format!(
            "{}: report in {} is current (written by stage cell {cell}); kept\n",
            r.experiment, r.out_dir
        ),
        None => format!(
            "{}: report written to {}: {} files; {} cells used\n",
            r.experiment,
            r.out_dir,
            r.files.len(),
            outcome.cells_used
        ),
    };
    if let (Some(elapsed), Some(summed)) = (
        outcome.elapsed_wall_seconds,
        outcome.summed_cell_wall_seconds,
    ) {
        text.push_str(&format!(
            "elapsed wall time in the report: {elapsed:.1} s (the first cell's start to the \
             last cell's end); cell time summed {summed:.1} s, {:.3} core-hours\n",
            summed / 3600.0
        ));
    }
    text.push_str(&format!("{} cells missing\n", r.missing.len()));
    for m in &r.missing {
        text.push_str(&format!("missing  {}: {}\n", m.cell, m.reason));
    }
    if !r.kinds_not_run.is_empty() {
        text.push_str(&format!(
            "kinds without cells: {}\n",
            r.kinds_not_run.join(", ")
        ));
    }
    text
}
