//! One cell of a run, start to end: its claim (waiting while another runner holds it),
//! its computation in the partial directory, the commit into the store, and the record of a
//! failure (`.failed/<stage>/<cell>.txt`, which `status` shows and a success removes).

use super::{Pending, Shared};
use crate::claims::{self, Attempt};
use crate::manifest::{self, Manifest, Timings};
use crate::stage::{CellRun, EvalSet};
use crate::store::CellState;
use anyhow::Context;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// How often a runner looks again at a cell another runner holds.
const POLL: Duration = Duration::from_millis(200);

/// What became of a cell a thread took.
pub enum Settled {
    /// This runner computed it.
    Computed,
    /// Another runner completed it meanwhile.
    ByOther,
    /// It failed here.
    Failed(anyhow::Error),
}

/// Claims the cell and computes it, or waits while another runner holds it until that one
/// completes it (or gives it up, when this runner claims it in turn).
pub fn settle(shared: &Shared<'_>, p: &Pending<'_>) -> Settled {
    let root = &shared.store.root;
    let mut waiting = false;
    loop {
        match claims::try_claim(root, p.cell, shared.opts.lease) {
            Err(e) => {
                return Settled::Failed(anyhow::Error::new(e).context(format!(
                    "cannot claim the cell ({})",
                    claims::claim_path(root, p.cell).display()
                )))
            }
            Ok(Attempt::Claimed(claim, took_over)) => {
                if let Some(why) = took_over {
                    shared
                        .reporter
                        .note(&format!("take over {}: {why}", p.cell.id));
                }
                if complete_with_inputs(shared, p) {
                    return Settled::ByOther;
                }
                let result = compute(shared, p);
                let failure = claims::failure_path(root, p.cell);
                let recorded = match &result {
                    Ok(()) => std::fs::remove_file(&failure).or_else(ignore_missing),
                    Err(e) => claims::record_failure(&failure, &format!("{e:#}")),
                };
                if let Err(e) = recorded {
                    shared
                        .reporter
                        .note(&format!("cannot update {}: {e}", failure.display()));
                }
                drop(claim);
                return match result {
                    Ok(()) => Settled::Computed,
                    Err(e) => Settled::Failed(e),
                };
            }
            Ok(Attempt::Held(by)) => {
                // The holder releases its claim only after committing (or failing), and the
                // claim is then checked once above: no checksumming while it works.
                if !waiting {
                    waiting = true;
                    shared.reporter.note(&format!(
                        "wait     {}: claimed by {}",
                        p.cell.id,
                        by.shown()
                    ));
                }
                std::thread::sleep(POLL);
            }
        }
    }
}

fn ignore_missing(e: std::io::Error) -> std::io::Result<()> {
    if e.kind() == std::io::ErrorKind::NotFound {
        Ok(())
    } else {
        Err(e)
    }
}

/// Whether another runner completed the cell since the stage started, from the inputs this
/// runner chose.
fn complete_with_inputs(shared: &Shared<'_>, p: &Pending<'_>) -> bool {
    matches!(shared.store.check(p.cell), CellState::Complete(m)
        if m.inputs == p.recorded && Some(m.timings.started_unix_s) != p.complete_before)
}

/// Computes one cell into the store; the error with its chain of context.
fn compute(shared: &Shared<'_>, p: &Pending<'_>) -> anyhow::Result<()> {
    let cell = p.cell;
    let stage = &shared.plan.stages[p.stage];
    let partial = shared.store.begin(cell).with_context(|| {
        format!(
            "cannot set up the cell's directory {} (config.toml)",
            shared.store.partial_dir(cell).display()
        )
    })?;
    let eval_sets: Vec<EvalSet> = shared
        .plan
        .eval_sets
        .iter()
        .filter(|s| cell.work.eval_sets.contains(&s.name))
        .cloned()
        .collect();
    let progress = shared.reporter.start_cell(&cell.id, cell.work.episodes);
    let started_unix_s = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64());
    let run = CellRun {
        id: &cell.id,
        config_hash: &cell.config_hash,
        seed: cell.seed,
        condition: cell.condition,
        replicate: cell.replicate,
        eval_sets: &eval_sets,
        inputs: &p.given,
        dir: &partial,
        progress: &progress,
        plan: shared.plan,
        store: shared.store,
    };
    let outcome = match catch_unwind(AssertUnwindSafe(|| stage.kind.run(&cell.params(), &run))) {
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => Err(e),
        Err(panic) => Err(anyhow::anyhow!(
            "panicked: {}",
            panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)")
        )),
    };
    let committed = outcome.and_then(|()| {
        let wall_s = progress.elapsed().as_secs_f64();
        let episodes = progress.episodes();
        shared
            .store
            .commit(cell, &partial, |files| Manifest {
                format: manifest::FORMAT,
                experiment: shared.plan.experiment.clone(),
                stage: cell.stage.clone(),
                cell: cell.id.clone(),
                kind: stage.kind.name().to_string(),
                config_hash: cell.config_hash.clone(),
                seed: cell.seed,
                inputs: p.recorded.clone(),
                outputs_digest: manifest::outputs_digest(&files),
                files,
                provenance: shared.provenance.clone(),
                timings: Timings {
                    started_unix_s,
                    wall_s,
                    episodes,
                    episodes_per_s: if wall_s > 0.0 {
                        episodes as f64 / wall_s
                    } else {
                        0.0
                    },
                },
            })
            .context("cannot store the cell")
    });
    match committed {
        Ok(m) => {
            shared.reporter.finish_cell(
                &progress,
                &format!(
                    "done     {}  {} episodes in {:.2} s ({:.1} episodes/s)",
                    cell.id, m.timings.episodes, m.timings.wall_s, m.timings.episodes_per_s
                ),
            );
            Ok(())
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&partial);
            shared
                .reporter
                .finish_cell(&progress, &format!("FAILED   {}: {e:#}", cell.id));
            Err(e)
        }
    }
}
