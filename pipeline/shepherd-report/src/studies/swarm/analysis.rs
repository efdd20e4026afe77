//! The swarm-size study's numbers: every evaluation of the main env sorted by its world
//! ([`World`]: N and L) and its *family* — who produced it, for a learned selector also the
//! N it was trained at (from its training cell, the `each` input), and the variant's other
//! axes — then per (family, world) the success, task time and collect share, and the
//! paired tests of each learned family against the references of its world.
//!
//! Two groups of one family may meet in one world (N = 50 is both "constant density" and
//! "L = 200"): they ran the same configuration on the same scenarios, so the first in
//! report order stands for the family there and the others are not pooled with it.

use std::collections::BTreeMap;

use crate::evaluation::{Metric, LENGTH_SOLVED, SUCCESS};
use crate::imputation::{capped, step_budget, TIME_CAPPED};
use crate::run_level::{against_reference, between_learned, RunLevel};
use crate::group::{Group, Variant, Who};
use crate::input::{CellInput, ExperimentInput};
use crate::runs::{cell_of, DecisionLog, EvalRun};
use crate::stats::{describe, BootstrapSpec};
use crate::studies::family::{Family as Tests, Tested};
use crate::world::World;

/// Who, the training N of a learned selector, and the variant's axes other than the
/// world's.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Family {
    /// A reference selector or the Strömbom dog (learned families sort first).
    pub reference: bool,
    pub trained_at: Option<u64>,
    pub who: Who,
    pub rest: Variant,
}

impl Family {
    pub fn label(&self) -> String {
        let mut s = self.who.label();
        if let Some(n) = self.trained_at {
            s.push_str(&format!(", trained at N = {n}"));
        }
        if !self.rest.is_empty() {
            s.push_str(&format!(" · {}", self.rest.label()));
        }
        s
    }
}

/// Axes that set the world, not the family (`main.n_sheep`, `env.side_rule`, …).
fn is_world_axis(key: &str) -> bool {
    let field = key
        .strip_prefix("main.")
        .or_else(|| key.strip_prefix("env."));
    matches!(
        field,
        Some(
            "n_sheep"
                | "side"
                | "side_rule"
                | "goal_radius"
                | "goal_rule"
                | "t_max_decisions"
                | "budget_rule"
        )
    )
}

/// The N a learned evaluation's policy was trained at: `main.n_sheep` of its `each` input.
fn trained_at(cell: &CellInput, cells: &BTreeMap<&str, &CellInput>) -> Option<u64> {
    let upstream = cells.get(cell.each_input.as_deref()?)?;
    upstream.config_summary.get("main.n_sheep")?.parse().ok()
}

/// A value with its 95% interval, and over what the interval is drawn.
#[derive(Debug, Clone, Copy)]
pub struct Estimate {
    pub mean: f64,
    pub low: f64,
    pub high: f64,
}

/// One family in one world.
#[derive(Clone)]
pub struct Point<'r> {
    pub family: Family,
    pub world: World,
    pub group: Group,
    pub runs: Vec<&'r EvalRun>,
    /// The same runs, each failure at the step budget ([`TIME_CAPPED`]).
    pub capped: Vec<EvalRun>,
    /// Mean over runs with a bootstrap interval over runs; a family of one run (the
    /// Strömbom dog) over its scenarios instead.
    pub success: Estimate,
    pub time_solved: Estimate,
    /// [`TIME_CAPPED`].
    pub time_capped: Estimate,
    /// Share of collect decisions among all of the family's decisions (%), mean over runs.
    pub collect: Option<Estimate>,
    /// Scenarios per run.
    pub scenarios: usize,
}

/// A learned family against a reference (or another learned family) in one world.
#[derive(Clone)]
pub struct ScalingPair {
    pub world: World,
    pub a: Family,
    pub b: Family,
    pub metric: Metric,
    /// Run-level: a learned family's runs paired with a reference's per-scenario means, or
    /// two learned families' runs by Welch's test.
    pub result: RunLevel,
    /// Its place in the report's family of tests.
    pub tested: Tested,
}

/// Everything the section draws.
pub struct Scaling<'r> {
    pub points: Vec<Point<'r>>,
    /// Learned families against every reference family of their world.
    pub against_references: Vec<ScalingPair>,
    /// A learned family trained at N against the same family trained at another N, in the
    /// worlds where both were evaluated.
    pub transfer: Vec<ScalingPair>,
}

impl Scaling<'_> {
    pub fn families(&self) -> Vec<Family> {
        let mut f: Vec<Family> = self.points.iter().map(|p| p.family.clone()).collect();
        f.sort();
        f.dedup();
        f
    }

    pub fn worlds(&self) -> Vec<World> {
        let mut w: Vec<World> = self.points.iter().map(|p| p.world).collect();
        w.sort();
        w.dedup();
        w
    }

    pub fn point(&self, family: &Family, world: World) -> Option<&Point<'_>> {
        self.points
            .iter()
            .find(|p| &p.family == family && p.world == world)
    }
}

fn estimate(values: &[f64], label: &str, resamples: usize, seed: u64) -> Estimate {
    let mut spec = BootstrapSpec::new(label, resamples);
    spec.seed = seed;
    let d = describe(values, &spec);
    Estimate {
        mean: d.mean,
        low: d.ci_low,
        high: d.ci_high,
    }
}

/// Over runs when there are several, else over the one run's scenarios.
fn over_runs_or_scenarios(
    runs: &[&EvalRun],
    metric: &Metric,
    label: &str,
    (resamples, seed): (usize, u64),
) -> Estimate {
    let values: Vec<f64> = if runs.len() > 1 {
        runs.iter()
            .map(|r| (metric.per_run)(r))
            .filter(|v| !v.is_nan())
            .collect()
    } else {
        runs.iter().flat_map(|r| (metric.per_scenario)(r)).collect()
    };
    estimate(&values, label, resamples, seed)
}

/// The share of collect decisions of one decision log, in percent (NaN without decisions).
fn collect_share(log: &DecisionLog) -> f64 {
    let (collect, all) = log
        .episodes
        .iter()
        .flat_map(|e| &e.decisions)
        .fold((0usize, 0usize), |(c, a), (_, is_collect)| {
            (c + usize::from(*is_collect), a + 1)
        });
    if all == 0 {
        f64::NAN
    } else {
        100.0 * collect as f64 / all as f64
    }
}

/// A point's runs as evaluated, or with every failure at the step budget.
fn runs_of<'a>(p: &'a Point<'_>, capped: bool) -> Vec<&'a EvalRun> {
    if capped {
        p.capped.iter().collect()
    } else {
        p.runs.to_vec()
    }
}

/// Sorts the main-env evaluations (`main`: mode, selector and Strömbom runs of the main
/// env) of the scenario set `eval_set` by family and world. `None` unless they span at least
/// two sheep counts.
pub fn analyse<'r>(
    input: &ExperimentInput,
    main: &[&'r EvalRun],
    logs: &[DecisionLog],
    eval_set: &str,
    (resamples, seed): (usize, u64),
    tests: &Tests,
) -> Option<Scaling<'r>> {
    let cells: BTreeMap<&str, &CellInput> = input
        .cells
        .iter()
        .map(|c| (c.cell_id.as_str(), c))
        .collect();
    let in_set = |r: &&&EvalRun| {
        cells
            .get(cell_of(&r.cell_id))
            .and_then(|c| c.config_summary.get("eval_set"))
            .is_some_and(|s| s == eval_set)
    };
    let mut by_group: BTreeMap<Group, Vec<&'r EvalRun>> = BTreeMap::new();
    for r in main.iter().filter(in_set) {
        if r.group.world.is_some() {
            by_group.entry(r.group.clone()).or_default().push(r);
        }
    }
    let mut sheep: Vec<u64> = by_group
        .keys()
        .filter_map(|g| g.world)
        .map(|w| w.n_sheep)
        .collect();
    sheep.sort_unstable();
    sheep.dedup();
    if sheep.len() < 2 {
        return None;
    }
    let mut points: Vec<Point<'r>> = Vec::new();
    for (group, members) in by_group {
        let world = group.world.expect("filtered above");
        let cell = cells.get(cell_of(&members[0].cell_id));
        let learned = group.is_learned();
        let family = Family {
            reference: !learned,
            trained_at: if learned {
                cell.and_then(|c| trained_at(c, &cells))
            } else {
                None
            },
            who: group.who.clone(),
            rest: Variant {
                stage: None,
                axes: group
                    .variant
                    .axes
                    .iter()
                    .filter(|(k, _)| !is_world_axis(k))
                    .cloned()
                    .collect(),
            },
        };
        // The first group of a family in a world stands for it (see the module's note).
        if points
            .iter()
            .any(|p| p.family == family && p.world == world)
        {
            continue;
        }
        let label = |what: &str| format!("scaling/{}/{}/{what}", family.label(), world.label());
        let boot = (resamples, seed);
        let budget = cell.and_then(|c| step_budget(c)).unwrap_or(f64::NAN);
        let capped: Vec<EvalRun> = members.iter().map(|r| capped(r, budget)).collect();
        let capped_refs: Vec<&EvalRun> = capped.iter().collect();
        let time_capped =
            over_runs_or_scenarios(&capped_refs, &TIME_CAPPED, &label("capped"), boot);
        let ids: Vec<&str> = members.iter().map(|r| r.cell_id.as_str()).collect();
        let shares: Vec<f64> = logs
            .iter()
            .filter(|l| l.env == "main" && l.group == group && ids.contains(&l.cell_id.as_str()))
            .map(collect_share)
            .filter(|v| !v.is_nan())
            .collect();
        points.push(Point {
            success: over_runs_or_scenarios(&members, &SUCCESS, &label("success"), boot),
            time_solved: over_runs_or_scenarios(&members, &LENGTH_SOLVED, &label("solved"), boot),
            time_capped,
            collect: (!shares.is_empty())
                .then(|| estimate(&shares, &label("collect"), resamples, seed)),
            scenarios: members[0].scenario.len(),
            family,
            world,
            group,
            runs: members,
            capped,
        });
    }
    points.sort_by(|a, b| (&a.family, a.world).cmp(&(&b.family, b.world)));
    let pair = |a: &Point<'_>, b: &Point<'_>, metric: Metric| -> Option<ScalingPair> {
        let capped = metric.key == TIME_CAPPED.key;
        let (ra, rb) = (runs_of(a, capped), runs_of(b, capped));
        let result = if b.family.reference {
            against_reference(&ra, &rb, &metric)
        } else {
            between_learned(&ra, &rb, &metric)
        }?;
        Some(ScalingPair {
            world: a.world,
            a: a.family.clone(),
            b: b.family.clone(),
            metric,
            tested: tests.register(&result),
            result,
        })
    };
    let mut against_references = Vec::new();
    let mut transfer = Vec::new();
    for a in points.iter().filter(|p| !p.family.reference) {
        for b in points
            .iter()
            .filter(|b| b.world == a.world && a.group.meets(&b.group))
        {
            let reference = b.family.reference;
            let other_training = !b.family.reference
                && b.family.who == a.family.who
                && b.family.rest == a.family.rest
                && b.family.trained_at != a.family.trained_at
                // Own-N training first: "trained at the world's N" against the others.
                && a.family.trained_at == Some(a.world.n_sheep);
            if !(reference || other_training) {
                continue;
            }
            for metric in [SUCCESS, TIME_CAPPED] {
                if let Some(p) = pair(a, b, metric) {
                    if reference {
                        against_references.push(p);
                    } else {
                        transfer.push(p);
                    }
                }
            }
        }
    }
    Some(Scaling {
        points,
        against_references,
        transfer,
    })
}
