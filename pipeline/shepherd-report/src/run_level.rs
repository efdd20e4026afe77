//! Comparisons whose unit is the training run (the report's rule,
//! [`crate::stats::verdict`]): a learned group's value is one number per run, its mean
//! over the scenarios it shares with the group it is compared with. Against a reference
//! (a reference selector, whose runs are its push policies, or the one deterministic
//! Strömbom run), each learned run is paired with the reference's per-scenario mean on the
//! same scenarios: a paired t-test over runs. Two learned groups (independent training
//! runs) are compared by Welch's test over runs. Each comparison carries its equivalence
//! test (TOST) against the margin of its metric.

use std::collections::BTreeMap;

use crate::evaluation::{Metric, SUCCESS};
use crate::runs::EvalRun;
use crate::stats::{paired_t_test, tost_paired, tost_welch, welch_difference, TTest, Tost};

/// The equivalence margin of a percentage (success, a share of decisions): ±2 points.
pub const POINTS_MARGIN: f64 = 2.0;

/// The equivalence margin of a metric: ±[`POINTS_MARGIN`] of success, ±5% of the
/// reference's (or `b`'s) mean steps.
pub fn margin(metric: &Metric, mean_b: f64) -> f64 {
    if metric.key == SUCCESS.key {
        POINTS_MARGIN
    } else {
        0.05 * mean_b.abs()
    }
}

/// A run-level comparison of `a` against `b` on one metric.
#[derive(Debug, Clone, Copy)]
pub struct RunLevel {
    /// Runs of `a` in the test (the units; for two learned groups, the smaller side).
    pub units: usize,
    /// Scenarios the two share.
    pub scenarios: usize,
    pub mean_a: f64,
    pub mean_b: f64,
    /// The test of a difference, with its mean difference (a − b) and 95% t interval.
    pub test: TTest,
    /// The half-width of the equivalence margin, and the TOST within ±it.
    pub margin: f64,
    pub tost: Tost,
}

/// Per scenario, the mean of `metric` over `runs`.
fn per_scenario_mean(runs: &[&EvalRun], metric: &Metric) -> BTreeMap<u64, f64> {
    let mut sums: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
    for r in runs {
        for (s, v) in r.scenario.iter().zip((metric.per_scenario)(r)) {
            let e = sums.entry(*s).or_insert((0.0, 0.0));
            e.0 += v;
            e.1 += 1.0;
        }
    }
    sums.into_iter().map(|(s, (sum, n))| (s, sum / n)).collect()
}

/// The run's mean of `metric` over the scenarios `keep` admits; NaN when none.
fn run_mean(run: &EvalRun, metric: &Metric, keep: impl Fn(u64) -> bool) -> f64 {
    let values: Vec<f64> = run
        .scenario
        .iter()
        .zip((metric.per_scenario)(run))
        .filter(|(s, _)| keep(**s))
        .map(|(_, v)| v)
        .collect();
    if values.is_empty() {
        f64::NAN
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}

fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        f64::NAN
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

/// The learned runs `learned` against the reference `reference` (paired per run on the
/// shared scenarios). `None` when they share no scenario.
pub fn against_reference(
    learned: &[&EvalRun],
    reference: &[&EvalRun],
    metric: &Metric,
) -> Option<RunLevel> {
    let b = per_scenario_mean(reference, metric);
    let (mut a_means, mut b_means, mut d) = (Vec::new(), Vec::new(), Vec::new());
    let mut shared: std::collections::BTreeSet<u64> = Default::default();
    for r in learned {
        let ma = run_mean(r, metric, |s| b.contains_key(&s));
        if ma.is_nan() {
            continue;
        }
        let mine: Vec<f64> = r
            .scenario
            .iter()
            .filter_map(|s| b.get(s).copied())
            .collect();
        shared.extend(r.scenario.iter().filter(|s| b.contains_key(s)));
        let mb = mean(&mine);
        a_means.push(ma);
        b_means.push(mb);
        d.push(ma - mb);
    }
    if d.is_empty() {
        return None;
    }
    let mean_b = mean(&b_means);
    let m = margin(metric, mean_b);
    Some(RunLevel {
        units: d.len(),
        scenarios: shared.len(),
        mean_a: mean(&a_means),
        mean_b,
        test: paired_t_test(&d),
        margin: m,
        tost: tost_paired(&d, -m, m),
    })
}

/// A learned group's per-run values against a published number (the paper's): the paired
/// t-test of the differences over runs, and the TOST within the metric's margin around it.
pub fn against_number(values: &[f64], number: f64, metric: &Metric) -> RunLevel {
    against_number_within(values, number, margin(metric, number))
}

/// Per-run values against a number, the equivalence margin ±`m` given (for a quantity that
/// is no [`Metric`], e.g. a share of decisions in points).
pub fn against_number_within(values: &[f64], number: f64, m: f64) -> RunLevel {
    let d: Vec<f64> = values.iter().map(|v| v - number).collect();
    RunLevel {
        units: values.len(),
        scenarios: 0,
        mean_a: mean(values),
        mean_b: number,
        test: paired_t_test(&d),
        margin: m,
        tost: tost_paired(&d, -m, m),
    }
}

/// Two learned groups of independent runs, each run's mean over the scenarios both groups
/// have. `None` when they share no scenario.
pub fn between_learned(a: &[&EvalRun], b: &[&EvalRun], metric: &Metric) -> Option<RunLevel> {
    let (sa, sb) = (per_scenario_mean(a, metric), per_scenario_mean(b, metric));
    let both = |s: u64| sa.contains_key(&s) && sb.contains_key(&s);
    let shared = sa.keys().filter(|s| sb.contains_key(s)).count();
    if shared == 0 {
        return None;
    }
    let means = |runs: &[&EvalRun]| -> Vec<f64> {
        runs.iter()
            .map(|r| run_mean(r, metric, both))
            .filter(|v| !v.is_nan())
            .collect()
    };
    let (va, vb) = (means(a), means(b));
    let mean_b = mean(&vb);
    let m = margin(metric, mean_b);
    Some(RunLevel {
        units: va.len().min(vb.len()),
        scenarios: shared,
        mean_a: mean(&va),
        mean_b,
        test: welch_difference(&va, &vb),
        margin: m,
        tost: tost_welch(&va, &vb, -m, m),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::group::Group;
    use crate::stats::paired_t_test;

    fn run(id: &str, group: Group, success: &[bool]) -> EvalRun {
        EvalRun {
            cell_id: id.into(),
            group,
            settings: Default::default(),
            env: None,
            scenario: (0..success.len() as u64).collect(),
            success: success.to_vec(),
            length: vec![100.0; success.len()],
            decisions: None,
            ended_by: None,
            initial_clusters: None,
            push_policy: None,
        }
    }

    #[test]
    fn the_unit_is_the_run_not_the_scenario() {
        // Five learned runs of 100 scenarios against one reference run: five units, however
        // many scenarios (not 500 pooled values against 100). Run k fails k + 1 scenarios.
        let learned: Vec<EvalRun> = (0..5)
            .map(|k| {
                let s: Vec<bool> = (0..100).map(|i| i > k).collect();
                run(&format!("l{k}"), Group::CURRICULUM, &s)
            })
            .collect();
        let reference = run("s", Group::STROMBOM, &[true; 100]);
        let l: Vec<&EvalRun> = learned.iter().collect();
        let c = against_reference(&l, &[&reference], &SUCCESS).expect("shared scenarios");
        assert_eq!((c.units, c.scenarios), (5, 100));
        assert_eq!((c.mean_a, c.mean_b), (97.0, 100.0));
        // The differences −1 … −5 points: the paired t-test over the five runs.
        let d = [-1.0, -2.0, -3.0, -4.0, -5.0];
        assert_eq!(c.test, paired_t_test(&d));
        assert_eq!(c.test.df, 4.0);
        assert_eq!(c.margin, 2.0);
    }
}
