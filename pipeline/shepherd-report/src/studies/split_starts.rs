//! Worlds where collecting matters (`experiments/split-starts.toml`): the main env's flock
//! starting as k separated groups (k = 1 is the paper's square). Per world, every selector's
//! success and task time; the learned selectors against drive-only and the Strömbom dog by a
//! run-level test (one value per training run, paired by push policy with a reference
//! selector); and whether refusing an option whose Eq. 4 already holds (`options.held =
//! "refuse"`) closes the greedy gap, greedy against greedy on the same training runs. The
//! behaviours the paper describes are in [`super::split_behaviour`]. Written only when an
//! evaluation ran in a world of more than one group.

use std::collections::BTreeMap;

use super::{Builder, Inputs, Study};
use crate::error::ReportError;
use crate::evaluation::{groups, Metric, LENGTH, SUCCESS};
use crate::group::{Group, Who};
use crate::runs::EvalRun;
use crate::stats::{compare_paired, BootstrapSpec, PairedComparison};
use crate::table::{Table, Value};

/// The level of every verdict, after the family's correction.
const ALPHA: f64 = 0.05;
/// Fewer paired units than this get no test.
const MIN_PAIRS: usize = 5;

/// k of a run's world (1: the paper's square, or no world stated).
pub fn world_groups(g: &Group) -> u64 {
    g.world.map_or(1, |w| w.groups)
}

/// The main-env evaluations of an experiment that has a world of more than one group.
pub fn split_runs<'a>(inputs: &'a Inputs<'a>) -> Option<Vec<&'a EvalRun>> {
    let main = super::mode::eval_in(inputs.runs, "main");
    main.iter()
        .any(|r| world_groups(&r.group) > 1)
        .then_some(main)
}

/// A learned group's `options.held` (`run` when it has no such axis).
pub fn held(g: &Group) -> &str {
    g.variant.get("options.held").unwrap_or("run")
}

/// The training run's seed index of a learned run (`…/seed-05/…`).
fn seed_of(cell_id: &str) -> Option<u64> {
    cell_id
        .split('/')
        .find_map(|part| part.strip_prefix("seed-"))
        .and_then(|s| s.parse().ok())
}

/// One run-level comparison: per training run, the learned value against the reference's.
pub struct RunLevel {
    pub learned: Group,
    pub reference: Group,
    pub metric: Metric,
    pub result: PairedComparison,
    /// The family-corrected p of the Wilcoxon test on the per-run differences.
    pub corrected_p: f64,
}

impl RunLevel {
    pub fn verdict(&self) -> &'static str {
        let (lo, hi) = self.result.ci;
        let excludes_zero = lo > 0.0 || hi < 0.0;
        if self.corrected_p >= ALPHA || !excludes_zero {
            return "no detectable difference";
        }
        let higher = self.result.mean_difference > 0.0;
        match (higher, self.metric.better) {
            (true, crate::stats::Better::Higher) | (false, crate::stats::Better::Lower) => {
                "better"
            }
            _ => "worse",
        }
    }
}

/// The family correction of the study's tests. Bonferroni (p·m, at most 1) until the
/// report's shared Holm–Bonferroni lands in `stats`; Holm rejects at least what this does.
fn corrected(ps: &[f64]) -> Vec<f64> {
    let m = ps.iter().filter(|p| !p.is_nan()).count() as f64;
    ps.iter().map(|p| (p * m).min(1.0)).collect()
}

/// The reference's value for the learned run of training seed `seed`: a reference selector
/// run with the push policy that run used (rank `seed mod policies`, SPEC §3), else the
/// reference's mean over its runs (the Strömbom dog: one run).
fn reference_value(runs: &[&EvalRun], reference: &Group, metric: &Metric, seed: u64) -> f64 {
    let of: Vec<&&EvalRun> = runs.iter().filter(|r| &r.group == reference).collect();
    let policies = of.iter().filter(|r| r.push_policy.is_some()).count() as u64;
    if policies > 0 {
        let rank = (seed % policies) as u32;
        if let Some(r) = of.iter().find(|r| r.push_policy == Some(rank)) {
            return (metric.per_run)(r);
        }
    }
    let values: Vec<f64> = of.iter().map(|r| (metric.per_run)(r)).collect();
    values.iter().sum::<f64>() / values.len().max(1) as f64
}

/// Per training run of `learned` (by seed), `(learned value, other value)`.
fn per_run_pairs(
    runs: &[&EvalRun],
    learned: &Group,
    metric: &Metric,
    other: impl Fn(u64) -> Option<f64>,
) -> (Vec<f64>, Vec<f64>) {
    let mut by_seed: BTreeMap<u64, f64> = BTreeMap::new();
    for r in runs.iter().filter(|r| &r.group == learned) {
        if let Some(seed) = seed_of(&r.cell_id) {
            by_seed.insert(seed, (metric.per_run)(r));
        }
    }
    by_seed
        .into_iter()
        .filter_map(|(seed, a)| other(seed).map(|b| (a, b)))
        .filter(|(a, b)| !a.is_nan() && !b.is_nan())
        .unzip()
}

fn test(
    a: &[f64],
    b: &[f64],
    metric: &Metric,
    label: &str,
    (resamples, seed): (usize, u64),
) -> Option<PairedComparison> {
    if a.len() < MIN_PAIRS {
        return None;
    }
    let mut spec = BootstrapSpec::new(label, resamples);
    spec.seed = seed;
    Some(compare_paired(a, b, metric.better, &spec))
}

/// What the study finds.
pub struct SplitFindings<'a> {
    main: Vec<&'a EvalRun>,
    /// Learned against drive-only and the Strömbom dog, then greedy-refuse against
    /// greedy-run: one family.
    against: Vec<RunLevel>,
    held: Vec<RunLevel>,
}

pub struct SplitStarts;

impl Study for SplitStarts {
    const NAME: &'static str = "split-starts";
    type Findings<'a> = Option<SplitFindings<'a>>;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        let Some(main) = split_runs(inputs) else {
            return Ok(None);
        };
        let boot = (
            inputs.options.bootstrap_resamples,
            inputs.options.bootstrap_seed,
        );
        let present = groups(&main);
        let learned: Vec<&Group> = present
            .iter()
            .filter(|g| g.is_learned() && held(g) == "run")
            .collect();
        let mut against = Vec::new();
        for l in &learned {
            let references = present.iter().filter(|r| {
                matches!(&r.who, Who::Strombom)
                    || matches!(&r.who, Who::Selector(s) if s == "drive-only")
            });
            for r in references.filter(|r| l.meets(r)) {
                for metric in [SUCCESS, LENGTH] {
                    let (a, b) = per_run_pairs(&main, l, &metric, |seed| {
                        Some(reference_value(&main, r, &metric, seed))
                    });
                    let label = format!("split/{}/{}/{}", l.label(), r.label(), metric.key);
                    if let Some(result) = test(&a, &b, &metric, &label, boot) {
                        against.push(RunLevel {
                            learned: (*l).clone(),
                            reference: r.clone(),
                            metric,
                            result,
                            corrected_p: f64::NAN,
                        });
                    }
                }
            }
        }
        // Greedy with refusals against greedy without, on the same training runs.
        let mut held_tests = Vec::new();
        for refuse in present.iter().filter(|g| {
            g.is_learned()
                && held(g) == "refuse"
                && g.variant.get_or_default("actions") == Some("greedy")
        }) {
            let Some(run) = present.iter().find(|g| {
                g.who == refuse.who
                    && g.world == refuse.world
                    && held(g) == "run"
                    && g.variant.without(&["options.held"]) == refuse.variant.without(&["options.held"])
            }) else {
                continue;
            };
            for metric in [SUCCESS, LENGTH] {
                let (a, b) = per_run_pairs(&main, refuse, &metric, |seed| {
                    main.iter()
                        .find(|r| &r.group == run && seed_of(&r.cell_id) == Some(seed))
                        .map(|r| (metric.per_run)(r))
                });
                let label = format!("split/held/{}/{}", refuse.label(), metric.key);
                if let Some(result) = test(&a, &b, &metric, &label, boot) {
                    held_tests.push(RunLevel {
                        learned: refuse.clone(),
                        reference: run.clone(),
                        metric,
                        result,
                        corrected_p: f64::NAN,
                    });
                }
            }
        }
        let ps: Vec<f64> = against
            .iter()
            .chain(&held_tests)
            .map(|t| t.result.wilcoxon.p)
            .collect();
        let adjusted = corrected(&ps);
        for (t, p) in against.iter_mut().chain(held_tests.iter_mut()).zip(adjusted) {
            t.corrected_p = p;
        }
        Ok(Some(SplitFindings {
            main,
            against,
            held: held_tests,
        }))
    }

    fn write(b: &mut Builder<'_>, findings: &Self::Findings<'_>) -> Result<(), ReportError> {
        if let Some(f) = findings {
            write(b, f);
        }
        Ok(())
    }
}

fn write(b: &mut Builder<'_>, f: &SplitFindings<'_>) {
    b.heading(2, "Worlds where collecting matters: the flock starting as k groups");
    b.paragraph(
        "Beyond the paper. The main env's flock starts as k separated groups (k = 1: the \
         paper's square), each one cluster and no two within R_Λ, so every scenario starts as \
         exactly k clusters; the budget is k·T_max decisions (`budget_rule = \"per-group\"`). \
         Every selector meets the same scenarios of its world.",
    );
    let mut t = Table::new(
        "split_summary",
        "Every selector per world: success and task time (failures at their full length), mean over runs",
        &["k", "group", "runs", "success (%)", "steps, all"],
    );
    let mut present = groups(&f.main);
    present.sort_by_key(world_groups);
    for g in &present {
        let runs: Vec<&&EvalRun> = f.main.iter().filter(|r| &r.group == g).collect();
        let mean = |m: &Metric| {
            runs.iter().map(|r| (m.per_run)(r)).sum::<f64>() / runs.len().max(1) as f64
        };
        t.push(vec![
            Value::Count(world_groups(g) as usize),
            Value::text(g.label()),
            Value::Count(runs.len()),
            Value::Num(mean(&SUCCESS)),
            Value::Num(mean(&LENGTH)),
        ]);
    }
    b.table(t);
    let family = f.against.len() + f.held.len();
    b.paragraph(format!(
        "Run-level tests: the unit is the training run (its mean over the scenarios); a \
         learned run is paired with the drive-only run of its own push policy, or with the \
         Strömbom dog's mean. Wilcoxon signed-rank on the per-run differences, a percentile \
         bootstrap interval of their mean, one family of {family} tests corrected by \
         Bonferroni; \"better\"/\"worse\" only when the corrected p < {ALPHA} and the interval \
         excludes 0, else \"no detectable difference\"; fewer than {MIN_PAIRS} runs: no test."
    ));
    b.table(run_level_table(
        "split_paired",
        "Learned selectors (held = run) against drive-only and the Strömbom dog, per world, by training run",
        &f.against,
    ));
    b.table(run_level_table(
        "split_held",
        "Greedy with `options.held = \"refuse\"` against greedy with \"run\", the same training runs",
        &f.held,
    ));
}

fn run_level_table(stem: &str, title: &str, tests: &[RunLevel]) -> Table {
    let mut t = Table::new(
        stem,
        title,
        &[
            "k",
            "learned",
            "against",
            "metric",
            "runs",
            "mean difference",
            "95% CI low",
            "95% CI high",
            "Wilcoxon p",
            "corrected p",
            "verdict",
        ],
    );
    for r in tests {
        t.push(vec![
            Value::Count(world_groups(&r.learned) as usize),
            Value::text(r.learned.label()),
            Value::text(r.reference.label()),
            Value::text(r.metric.key),
            Value::Count(r.result.n),
            Value::Num(r.result.mean_difference),
            Value::Num(r.result.ci.0),
            Value::Num(r.result.ci.1),
            Value::P(r.result.wilcoxon.p),
            Value::P(r.corrected_p),
            Value::text(r.verdict()),
        ]);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_come_from_the_cell_id_and_the_correction_caps_at_one() {
        assert_eq!(
            seed_of("mode-eval/curriculum/main.groups-2/seed-07/actions-greedy"),
            Some(7)
        );
        assert_eq!(seed_of("strombom/env.groups-2"), None);
        let c = corrected(&[0.01, 0.5, f64::NAN]);
        assert_eq!(&c[..2], &[0.02, 1.0]);
        assert!(c[2].is_nan());
    }
}
