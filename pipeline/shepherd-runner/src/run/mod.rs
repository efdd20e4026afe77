//! `run`: cells in dependency order on a rayon pool of `--jobs` threads. A stage starts
//! when every stage it depends on is complete; its inputs are chosen then, each of its
//! cells is checked against the store (complete with the same config hash and inputs →
//! skipped; changed, corrupt or incomplete → recomputed, saying why), and its pending
//! cells join one queue of ready cells. Each free thread takes the longest cell of the
//! queue (its last wall time when the store holds one, else its work times the kind's
//! per-episode hint), so a run does not end with one thread busy on a long cell that
//! started last. Results depend on the cell's config and seed only, never on the
//! schedule.

mod cell;

use crate::claims;
use crate::error::RunnerError;
use crate::manifest::{ManifestInput, Provenance};
use crate::plan::{CellPlan, Plan};
use crate::progress::Reporter;
use crate::provenance;
use crate::select::{self, RuleChoice};
use crate::shard::Shard;
use crate::stage::GivenInputs;
use crate::store::{CellState, Store};
use cell::Settled;
use std::collections::HashMap;
use std::sync::Mutex;
use std::time::Duration;

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Worker threads.
    pub jobs: usize,
    /// Recompute complete cells too.
    pub force: bool,
    /// Only this shard's cells.
    pub shard: Option<Shard>,
    /// Only this cell: (stage, index of the cell in its stage), as a Slurm array task runs.
    pub only: Option<(String, usize)>,
    /// A claim older than this is stale even when its runner may live (another host).
    pub lease: Option<Duration>,
}

impl RunOptions {
    /// Whether this run computes `cell`, the cell at plan position `position`.
    fn owns(&self, plan: &Plan, cell: &CellPlan, position: usize) -> bool {
        let in_shard = self.shard.is_none_or(|s| s.owns(position));
        let selected = self.only.as_ref().is_none_or(|(stage, index)| {
            plan.stage(stage)
                .and_then(|s| s.cells.get(*index))
                .is_some_and(|c| c.id == cell.id)
        });
        in_shard && selected
    }
}

/// What a run did.
#[derive(Debug, Default)]
pub struct RunSummary {
    /// Cells computed.
    pub computed: usize,
    /// Complete cells skipped.
    pub skipped: usize,
    /// Cells another runner completed while this one waited for them.
    pub by_others: usize,
    /// Cells (or stages) that failed, with the error.
    pub failed: Vec<(String, String)>,
    /// Stages left waiting: on other shards, or on a failed upstream stage.
    pub waiting: Vec<String>,
    /// Seconds from the first cell to the last, and the sum of the computed cells' wall
    /// times: the idle share of the pool is `1 − busy / (elapsed · jobs)`.
    pub elapsed_seconds: f64,
    pub busy_seconds: f64,
}

impl RunSummary {
    /// The share of the pool's thread time no cell ran, when cells were computed.
    pub fn idle_share(&self, jobs: usize) -> Option<f64> {
        let capacity = self.elapsed_seconds * jobs as f64;
        (self.computed > 0 && capacity > 0.0).then(|| (1.0 - self.busy_seconds / capacity).max(0.0))
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Status {
    Waiting,
    Running {
        remaining: usize,
        others: usize,
        failed: bool,
    },
    OtherShards,
    Complete,
    Failed,
}

/// What a `--cell-index` task looks at, so that its start-up work grows with its inputs,
/// not with the experiment: its own cell, and of each stage it takes inputs from only the
/// cells it may take (the one upstream cell of an `each` input; every cell of a stage it
/// ranks, or needs whole); every other stage is taken as complete unseen (the task's
/// stages must be complete, as Slurm's dependencies see to).
struct TaskScope<'a> {
    /// The task's stage and cell.
    stage: &'a str,
    cell: &'a CellPlan,
    /// Per upstream stage it reads: `Some(id)` for the one cell of an `each` input, `None`
    /// for the whole stage.
    upstream: HashMap<&'a str, Option<&'a str>>,
}

impl<'a> TaskScope<'a> {
    fn of(plan: &'a Plan, opts: &RunOptions) -> Option<Self> {
        let (stage, index) = opts.only.as_ref()?;
        let target = plan.stage(stage)?;
        let cell = target.cells.get(*index)?;
        let mut upstream: HashMap<&str, Option<&str>> = target
            .depends_on
            .iter()
            .map(|d| (d.as_str(), None))
            .collect();
        for d in &target.depends_on {
            let rules: Vec<_> = target.inputs.iter().filter(|r| &r.from == d).collect();
            if !rules.is_empty() && rules.iter().all(|r| r.each) {
                upstream.insert(d.as_str(), cell.each_input.as_deref());
            }
        }
        Some(TaskScope {
            stage: &target.name,
            cell,
            upstream,
        })
    }
}

struct Shared<'a> {
    plan: &'a Plan,
    /// `Some` for a `--cell-index` task.
    scope: Option<TaskScope<'a>>,
    store: &'a Store,
    opts: &'a RunOptions,
    provenance: &'a Provenance,
    reporter: &'a Reporter,
    positions: HashMap<&'a str, usize>,
    state: Mutex<State<'a>>,
}

struct State<'a> {
    status: Vec<Status>,
    summary: RunSummary,
    /// Cells whose stage has started, waiting for a thread.
    queue: ReadyQueue<Pending<'a>>,
}

/// A cell to compute, with its inputs.
struct Pending<'a> {
    stage: usize,
    cell: &'a CellPlan,
    given: GivenInputs,
    recorded: Vec<ManifestInput>,
    /// Its expected wall time, seconds (see the module docs).
    cost: f64,
    /// The start time of the complete cell the store held when the stage started (a cell
    /// recomputed by `--force`): only a completion after it is another runner's.
    complete_before: Option<f64>,
}

/// The ready cells, longest first and the first planned among equals: a binary heap,
/// so that taking one costs O(log n) (a scan of the queue for every cell made a stage of
/// 50,000 cells quadratic).
struct ReadyQueue<T> {
    heap: std::collections::BinaryHeap<Ready<T>>,
}

/// A queued item with its cost and plan position.
struct Ready<T> {
    cost: f64,
    position: usize,
    item: T,
}

impl<T> Ord for Ready<T> {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        // The heap's greatest is taken first: the larger cost, then the smaller position.
        self.cost
            .total_cmp(&other.cost)
            .then_with(|| other.position.cmp(&self.position))
    }
}

impl<T> PartialOrd for Ready<T> {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl<T> PartialEq for Ready<T> {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other).is_eq()
    }
}

impl<T> Eq for Ready<T> {}

impl<T> ReadyQueue<T> {
    fn new() -> Self {
        ReadyQueue {
            heap: std::collections::BinaryHeap::new(),
        }
    }

    fn push(&mut self, cost: f64, position: usize, item: T) {
        self.heap.push(Ready {
            cost,
            position,
            item,
        });
    }

    /// The item with the largest cost, the first planned among equals.
    fn take_longest(&mut self) -> T {
        self.heap
            .pop()
            .expect("one spawned task per queued cell")
            .item
    }
}

/// Runs `plan` into `store`.
pub fn run(
    plan: &Plan,
    store: &Store,
    opts: &RunOptions,
    provenance: &Provenance,
) -> Result<RunSummary, RunnerError> {
    std::fs::create_dir_all(&store.root)
        .map_err(|e| RunnerError::io("create the artifacts directory", &store.root, e))?;
    // Other runners may share the directory: each cell is computed under its claim, and a
    // cell's partial directory is cleared when it is claimed.
    check_writable(&store.root)?;

    let positions: HashMap<&str, usize> = plan
        .cells()
        .enumerate()
        .map(|(i, c)| (c.id.as_str(), i))
        .collect();
    let total = plan
        .stages
        .iter()
        .flat_map(|s| s.cells.iter())
        .filter(|c| opts.owns(plan, c, positions[c.id.as_str()]))
        .map(|c| c.work.episodes)
        .sum();
    let reporter = Reporter::new(total);
    let shared = Shared {
        plan,
        scope: TaskScope::of(plan, opts),
        store,
        opts,
        provenance,
        reporter: &reporter,
        positions,
        state: Mutex::new(State {
            status: vec![Status::Waiting; plan.stages.len()],
            summary: RunSummary::default(),
            queue: ReadyQueue::new(),
        }),
    };
    let started = std::time::Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .map_err(|e| RunnerError::BadInput(format!("cannot start {} threads: {e}", opts.jobs)))?;
    pool.scope(|s| start_ready(s, &shared));
    let elapsed_seconds = started.elapsed().as_secs_f64();
    reporter.finish();
    if !claims::any_held(&store.root) {
        for dir in [".partial", ".claims"] {
            remove_empty_dirs(&store.root.join(dir));
        }
    }

    let mut state = shared
        .state
        .into_inner()
        .expect("no thread panicked holding the lock");
    state.summary.elapsed_seconds = elapsed_seconds;
    for (stage, status) in plan.stages.iter().zip(&state.status) {
        if matches!(status, Status::Waiting | Status::OtherShards) {
            state.summary.waiting.push(stage.name.clone());
        }
    }
    Ok(state.summary)
}

/// Starts every waiting stage whose dependencies are all complete.
fn start_ready<'s, 'a: 's>(scope: &rayon::Scope<'s>, shared: &'s Shared<'a>) {
    let ready: Vec<usize> = {
        let mut state = shared.state.lock().unwrap();
        let plan = shared.plan;
        let ready: Vec<usize> = (0..plan.stages.len())
            .filter(|&i| {
                state.status[i] == Status::Waiting
                    && plan.stages[i].depends_on.iter().all(|d| {
                        let j = plan.stages.iter().position(|s| &s.name == d).unwrap();
                        state.status[j] == Status::Complete
                    })
            })
            .collect();
        for &i in &ready {
            state.status[i] = Status::Running {
                remaining: 0,
                others: 0,
                failed: false,
            };
        }
        ready
    };
    for i in ready {
        start_stage(scope, shared, i);
    }
}

/// In a `--cell-index` task, settles a stage other than the task's by what the task reads
/// of it ([`TaskScope`]): complete when those cells are; `false` for the task's own stage.
fn settle_for_task<'s, 'a: 's>(
    scope: &rayon::Scope<'s>,
    shared: &'s Shared<'a>,
    index: usize,
) -> bool {
    let Some(task) = &shared.scope else {
        return false;
    };
    let stage = &shared.plan.stages[index];
    if stage.name == task.stage {
        return false;
    }
    let complete = |cell: &CellPlan| matches!(shared.store.check(cell), CellState::Complete(_));
    let done = match task.upstream.get(stage.name.as_str()) {
        None => true,
        Some(Some(id)) => shared.plan.cell(id).is_some_and(complete),
        Some(None) => stage.cells.iter().all(complete),
    };
    shared.state.lock().unwrap().status[index] = if done {
        Status::Complete
    } else {
        Status::OtherShards
    };
    if done {
        start_ready(scope, shared);
    }
    true
}

/// Chooses a stage's inputs, sorts its cells into skipped, pending and other shards',
/// and spawns the pending ones.
fn start_stage<'s, 'a: 's>(scope: &rayon::Scope<'s>, shared: &'s Shared<'a>, index: usize) {
    if settle_for_task(scope, shared, index) {
        return;
    }
    let stage = &shared.plan.stages[index];
    let fail = |what: String, e: anyhow::Error| {
        let mut state = shared.state.lock().unwrap();
        state.status[index] = Status::Failed;
        state.summary.failed.push((what.clone(), format!("{e:#}")));
        shared.reporter.note(&format!("FAILED {what}: {e:#}"));
    };
    let choices: Vec<RuleChoice<'_>> = match select::choose(shared.plan, stage, shared.store) {
        Ok(c) => c,
        Err(e) => return fail(format!("stage {}", stage.name), e),
    };
    let mut pending = Vec::new();
    let mut others = 0;
    let mut skipped = 0;
    let cells: Vec<&CellPlan> = match &shared.scope {
        Some(task) => vec![task.cell],
        None => stage.cells.iter().collect(),
    };
    for cell in cells {
        let mine = shared
            .opts
            .owns(shared.plan, cell, shared.positions[cell.id.as_str()]);
        let (given, recorded) = match select::cell_inputs(shared.plan, shared.store, &choices, cell)
        {
            Ok(x) => x,
            Err(e) => return fail(format!("stage {}", stage.name), e),
        };
        let mut made_by = None;
        let mut complete_before = None;
        let reason = match shared.store.check(cell) {
            CellState::Complete(m) if m.inputs == recorded => {
                complete_before = Some(m.timings.started_unix_s);
                if provenance::differs(&m.provenance, shared.provenance) {
                    made_by = Some(provenance::shown(&m.provenance));
                }
                (mine && shared.opts.force).then(|| "--force".to_string())
            }
            CellState::Complete(_) => Some("its inputs changed".to_string()),
            CellState::Missing => Some(String::new()),
            CellState::Stale(why) | CellState::Corrupt(why) => Some(why),
        };
        match reason {
            None => {
                skipped += 1;
                if mine {
                    shared.reporter.skipped(cell.work.episodes);
                }
                if let Err(e) = claims::clear_stale(&shared.store.root, cell, shared.opts.lease) {
                    shared.reporter.note(&format!(
                        "cannot remove the stale claim of {}: {e}",
                        cell.id
                    ));
                }
                let by = made_by.map_or_else(String::new, |r| {
                    format!(
                        ", made by revision {r}; this binary: {}",
                        provenance::shown(shared.provenance)
                    )
                });
                shared
                    .reporter
                    .note(&format!("skip     {} (complete{by})", cell.id));
            }
            Some(_) if !mine => others += 1,
            Some(why) => {
                if !why.is_empty() {
                    shared
                        .reporter
                        .note(&format!("recompute {}: {why}", cell.id));
                }
                // Cells another runner holds go last: waiting for them keeps a thread.
                let held = claims::holder(&shared.store.root, cell)
                    .is_some_and(|h| h.stale(shared.opts.lease).is_none());
                let cost = if held {
                    -1.0
                } else {
                    shared.store.manifest(cell).map_or_else(
                        |_| cell.work.episodes as f64 * stage.kind.seconds_per_episode(),
                        |m| m.timings.wall_s,
                    )
                };
                pending.push(Pending {
                    stage: index,
                    cell,
                    given,
                    recorded,
                    cost,
                    complete_before,
                });
            }
        }
    }
    let queued = pending.len();
    let done = {
        let mut state = shared.state.lock().unwrap();
        for p in pending {
            let position = shared.positions[p.cell.id.as_str()];
            state.queue.push(p.cost, position, p);
        }
        state.summary.skipped += skipped;
        state.status[index] = match (queued, others) {
            (0, 0) => Status::Complete,
            (0, _) => Status::OtherShards,
            (remaining, others) => Status::Running {
                remaining,
                others,
                failed: false,
            },
        };
        state.status[index] == Status::Complete
    };
    if done {
        start_ready(scope, shared);
    }
    for _ in 0..queued {
        scope.spawn(move |scope| {
            let p = shared.state.lock().unwrap().queue.take_longest();
            finish_cell(scope, shared, p);
        });
    }
}

/// Computes a cell, records the outcome, and starts what became ready.
fn finish_cell<'s, 'a: 's>(scope: &rayon::Scope<'s>, shared: &'s Shared<'a>, p: Pending<'a>) {
    let began = std::time::Instant::now();
    let settled = cell::settle(shared, &p);
    let busy = began.elapsed().as_secs_f64();
    let failed_here = matches!(settled, Settled::Failed(_));
    let stage_done = {
        let mut state = shared.state.lock().unwrap();
        match settled {
            Settled::Computed => {
                state.summary.computed += 1;
                state.summary.busy_seconds += busy;
            }
            Settled::ByOther => state.summary.by_others += 1,
            Settled::Failed(e) => {
                state.summary.busy_seconds += busy;
                state
                    .summary
                    .failed
                    .push((p.cell.id.clone(), format!("{e:#}")));
            }
        }
        let status = &mut state.status[p.stage];
        if let Status::Running {
            remaining,
            others,
            failed,
        } = status
        {
            *remaining -= 1;
            *failed |= failed_here;
            if *remaining == 0 {
                *status = if *failed {
                    Status::Failed
                } else if *others > 0 {
                    Status::OtherShards
                } else {
                    Status::Complete
                };
            }
        }
        *status == Status::Complete
    };
    if stage_done {
        start_ready(scope, shared);
    }
}

/// Refuses a directory this runner cannot write into, naming it (before any cell starts).
fn check_writable(dir: &std::path::Path) -> Result<(), RunnerError> {
    let probe = dir.join(format!(".write-test-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(|e| RunnerError::io("write into the artifacts directory", dir, e))
}

/// Removes `dir` and its subdirectories where they are empty (what commits leave behind).
fn remove_empty_dirs(dir: &std::path::Path) {
    if let Ok(entries) = std::fs::read_dir(dir) {
        for entry in entries.flatten() {
            if entry.file_type().is_ok_and(|t| t.is_dir()) {
                remove_empty_dirs(&entry.path());
            }
        }
        let _ = std::fs::remove_dir(dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_longest_queued_cell_goes_first_and_ties_keep_plan_order() {
        let mut queue = ReadyQueue::new();
        for (cost, position) in [(1.0, 0), (5.0, 1), (5.0, 2), (0.5, 3), (9.0, 4)] {
            queue.push(cost, position, position);
        }
        let order: Vec<usize> = (0..5).map(|_| queue.take_longest()).collect();
        assert_eq!(order, [4, 1, 2, 0, 3]);
    }

    #[test]
    fn the_idle_share_is_the_pool_time_no_cell_used() {
        let summary = RunSummary {
            computed: 3,
            elapsed_seconds: 10.0,
            busy_seconds: 15.0,
            ..RunSummary::default()
        };
        assert_eq!(summary.idle_share(2), Some(0.25));
        assert_eq!(RunSummary::default().idle_share(2), None);
    }
}
