//! `shepherd`: the experiment runner's command line — `expand`, `run`, `verify` and
//! `report` over an experiment spec (see the `shepherd_runner` crate docs for the format).

#![forbid(unsafe_code)]

use clap::{Parser, Subcommand};
use shepherd_runner::error::RunnerError;
use shepherd_runner::lock::{self, Access};
use shepherd_runner::plan::Plan;
use shepherd_runner::run::{run, RunOptions};
use shepherd_runner::shard::Shard;
use shepherd_runner::source::SpecSource;
use shepherd_runner::store::Store;
use shepherd_runner::{expand, load, plan, provenance, report, verify};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "shepherd",
    version,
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
        /// The directory to write the report into [default: reports/<experiment>].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Open a recording in the Rerun viewer: an evaluation cell's directory, its
    /// trajectories.rrd, or the .rrd beside a trajectories.mcap. Without `rerun` on the
    /// PATH, prints the command that installs the matching viewer.
    View {
        /// A cell directory, a .rrd or a .mcap file.
        target: PathBuf,
    },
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

fn load_plan(spec: &Path) -> Result<Plan, RunnerError> {
    let source = SpecSource::read(spec)?;
    let parsed = load::load(&source)?;
    Ok(plan::plan(&source, &parsed)?)
}

fn execute(command: Command) -> Result<(), RunnerError> {
    match command {
        Command::View { target } => match shepherd_record::view::view(&target) {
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
            Err(e) => Err(RunnerError::BadInput(e.to_string())),
        },
        Command::Expand { spec, configs } => {
            print!("{}", expand::render(&load_plan(&spec)?, configs));
            Ok(())
        }
        Command::Run {
            spec,
            jobs,
            force,
            shard,
            artifacts,
        } => {
            let plan = load_plan(&spec)?;
            let store = Store::new(&artifacts, &plan.experiment);
            let jobs = jobs.unwrap_or_else(|| {
                std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
            });
            if jobs == 0 {
                return Err(RunnerError::BadInput("--jobs must be at least 1".into()));
            }
            // A SHEPHERD_SIMD the simulator cannot honour stops the run before any cell.
            shepherd_sim::simd::selected().map_err(|e| RunnerError::BadInput(e.to_string()))?;
            let provenance = provenance::current();
            let options = RunOptions { jobs, force, shard };
            let summary = run(&plan, &store, &options, &provenance)?;
            println!(
                "{}: computed {} cells, skipped {} complete cells{}",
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
        Command::Verify { spec, artifacts } => {
            let plan = load_plan(&spec)?;
            let store = Store::new(&artifacts, &plan.experiment);
            print!("{}", verify::verify(&plan, &store)?);
            Ok(())
        }
        Command::Report {
            spec,
            artifacts,
            out,
        } => {
            let plan = load_plan(&spec)?;
            let store = Store::new(&artifacts, &plan.experiment);
            let out = out.unwrap_or_else(|| report::default_dir(&plan.experiment));
            // Nothing run yet: no directory to lock, and every cell is missing.
            let _lock = if store.root.is_dir() {
                Some(lock::acquire(&store.root, Access::Read)?)
            } else {
                None
            };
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
    if let Some(s) = outcome.summed_cell_wall_seconds {
        text.push_str(&format!(
            "total wall time in the report: {s:.1} s, the sum of the cells' wall times \
             (from their manifests), not the elapsed time of a run\n"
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
