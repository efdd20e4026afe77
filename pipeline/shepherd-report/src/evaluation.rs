//! Evaluation results as statistics: per-run metrics, their summaries over runs per group,
//! and the comparisons of docs/model.md §6 — curriculum vs non-curriculum over runs, learned vs
//! Strömbom over the shared scenarios.

use std::collections::BTreeMap;

use crate::group::{Group, Who};
use crate::runs::EvalRun;
use crate::stats::{compare, describe, Better, BootstrapSpec, Comparison, Description};

/// One evaluation metric: how to read it per run and per scenario.
#[derive(Clone, Copy)]
pub struct Metric {
    pub key: &'static str,
    pub label: &'static str,
    pub better: Better,
    /// The run's value (NaN when the run has none, e.g. no solved scenario).
    pub per_run: fn(&EvalRun) -> f64,
    /// The run's per-scenario values (for the scenario-level comparisons).
    pub per_scenario: fn(&EvalRun) -> Vec<f64>,
}

fn success_per_scenario(r: &EvalRun) -> Vec<f64> {
    r.success
        .iter()
        .map(|s| if *s { 100.0 } else { 0.0 })
        .collect()
}

fn solved_lengths(r: &EvalRun) -> Vec<f64> {
    r.length
        .iter()
        .zip(&r.success)
        .filter(|(_, s)| **s)
        .map(|(l, _)| *l)
        .collect()
}

/// Success rate, in percent of scenarios.
pub const SUCCESS: Metric = Metric {
    key: "success",
    label: "success rate (%)",
    better: Better::Higher,
    per_run: EvalRun::success_rate,
    per_scenario: success_per_scenario,
};

/// Episode length / task time over all scenarios, in steps (failures at their full length).
pub const LENGTH: Metric = Metric {
    key: "length",
    label: "steps, all scenarios",
    better: Better::Lower,
    per_run: EvalRun::mean_length,
    per_scenario: |r| r.length.clone(),
};

/// Episode length / task time over solved scenarios, in steps.
pub const LENGTH_SOLVED: Metric = Metric {
    key: "length_solved",
    label: "steps, solved scenarios",
    better: Better::Lower,
    per_run: EvalRun::mean_length_solved,
    per_scenario: solved_lengths,
};

/// Mode decisions per scenario.
pub const DECISIONS: Metric = Metric {
    key: "decisions",
    label: "decisions per scenario",
    better: Better::Lower,
    per_run: |r| r.mean_decisions().unwrap_or(f64::NAN),
    per_scenario: |r| r.decisions.clone().unwrap_or_default(),
};

/// The groups present among `runs`, in report order.
pub fn groups(runs: &[&EvalRun]) -> Vec<Group> {
    let mut g: Vec<Group> = runs.iter().map(|r| r.group.clone()).collect();
    g.sort();
    g.dedup();
    g
}

/// Per-run values of a metric for one group, undefined runs dropped.
pub fn run_values(runs: &[&EvalRun], group: &Group, metric: &Metric) -> Vec<f64> {
    runs.iter()
        .filter(|r| &r.group == group)
        .map(|r| (metric.per_run)(r))
        .filter(|v| !v.is_nan())
        .collect()
}

/// Per-scenario values of a metric for one group, pooled over its runs.
pub fn scenario_values(runs: &[&EvalRun], group: &Group, metric: &Metric) -> Vec<f64> {
    runs.iter()
        .filter(|r| &r.group == group)
        .flat_map(|r| (metric.per_scenario)(r))
        .collect()
}

/// Per scenario, the mean of a metric over the runs of `group` that have the scenario.
/// For metrics with one value per scenario ([`SUCCESS`], [`LENGTH`]); this is what the
/// paired comparisons pair.
pub fn scenario_means(runs: &[&EvalRun], group: &Group, metric: &Metric) -> BTreeMap<u64, f64> {
    let mut sums: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
    for r in runs.iter().filter(|r| &r.group == group) {
        for (s, v) in r.scenario.iter().zip((metric.per_scenario)(r)) {
            let e = sums.entry(*s).or_insert((0.0, 0.0));
            e.0 += v;
            e.1 += 1.0;
        }
    }
    sums.into_iter().map(|(s, (sum, n))| (s, sum / n)).collect()
}

/// A metric of one group summarised over runs.
#[derive(Debug, Clone)]
pub struct GroupSummary {
    pub group: Group,
    pub metric: &'static str,
    pub label: &'static str,
    pub runs: usize,
    pub scenarios: usize,
    pub over_runs: Description,
    /// SD over all scenarios pooled (the paper's SD may be this one).
    pub sd_over_scenarios: f64,
}

/// Summaries of every metric for every group of `runs`.
pub fn summarise(
    runs: &[&EvalRun],
    metrics: &[Metric],
    label: &str,
    resamples: usize,
    seed: u64,
) -> Vec<GroupSummary> {
    let mut out = Vec::new();
    for group in groups(runs) {
        for metric in metrics {
            let values = run_values(runs, &group, metric);
            let pooled = scenario_values(runs, &group, metric);
            let mut spec = BootstrapSpec::new(
                &format!("{label}/{}/{}", group.label(), metric.key),
                resamples,
            );
            spec.seed = seed;
            out.push(GroupSummary {
                group: group.clone(),
                metric: metric.key,
                label: metric.label,
                runs: values.len(),
                scenarios: pooled.len(),
                over_runs: describe(&values, &spec),
                sd_over_scenarios: describe(&pooled, &BootstrapSpec::new("", 0)).sd,
            });
        }
    }
    out
}

/// Which unit a comparison treats as one observation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    Runs,
    Scenarios,
}

impl Unit {
    pub fn label(self) -> &'static str {
        match self {
            Unit::Runs => "runs",
            Unit::Scenarios => "scenarios (pooled over runs)",
        }
    }
}

/// One comparison of two groups on one metric.
#[derive(Debug, Clone)]
pub struct GroupComparison {
    pub a: Group,
    pub b: Group,
    pub metric: &'static str,
    pub label: &'static str,
    pub unit: Unit,
    pub result: Comparison,
}

/// Curriculum vs non-curriculum over runs within each variant, and every learned group
/// vs each Strömbom group of a compatible variant (the same Table 1 reading, say) over
/// scenarios (the Strömbom dog is one deterministic run, so runs cannot be compared).
/// Reference selectors are compared in their own, paired section.
pub fn comparisons(runs: &[&EvalRun], metrics: &[Metric]) -> Vec<GroupComparison> {
    let present = groups(runs);
    let mut pairs = Vec::new();
    for a in present.iter().filter(|g| g.who == Who::Curriculum) {
        let b = Group {
            who: Who::NonCurriculum,
            ..a.clone()
        };
        if present.contains(&b) {
            pairs.push((a.clone(), b, Unit::Runs));
        }
    }
    for s in present.iter().filter(|g| g.who == Who::Strombom) {
        for g in present.iter().filter(|g| g.is_learned() && g.meets(s)) {
            pairs.push((g.clone(), s.clone(), Unit::Scenarios));
        }
    }
    let mut out = Vec::new();
    for (a, b, unit) in pairs {
        for metric in metrics {
            let values = |g: &Group| match unit {
                Unit::Runs => run_values(runs, g, metric),
                Unit::Scenarios => scenario_values(runs, g, metric),
            };
            let (va, vb) = (values(&a), values(&b));
            if va.is_empty() && vb.is_empty() {
                continue;
            }
            out.push(GroupComparison {
                a: a.clone(),
                b: b.clone(),
                metric: metric.key,
                label: metric.label,
                unit,
                result: compare(&va, &vb, metric.better),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(group: Group, success: &[bool], length: &[f64]) -> EvalRun {
        EvalRun {
            cell_id: "c".into(),
            group,
            settings: Default::default(),
            env: None,
            scenario: (0..success.len() as u64).collect(),
            success: success.to_vec(),
            length: length.to_vec(),
            decisions: None,
            ended_by: None,
            initial_clusters: None,
            push_policy: None,
        }
    }

    #[test]
    fn a_run_without_solved_scenarios_drops_out_of_the_solved_length_only() {
        let a = run(Group::CURRICULUM, &[true, false], &[10.0, 250.0]);
        let b = run(Group::CURRICULUM, &[false, false], &[250.0, 250.0]);
        let runs = [&a, &b];
        let s = summarise(&runs, &[SUCCESS, LENGTH, LENGTH_SOLVED], "t", 100, 1);
        assert_eq!((s[0].runs, s[0].over_runs.mean), (2, 25.0));
        assert_eq!((s[1].runs, s[1].over_runs.mean), (2, 190.0));
        assert_eq!((s[2].runs, s[2].over_runs.mean), (1, 10.0));
    }

    #[test]
    fn strombom_is_compared_per_scenario_and_conditions_per_run() {
        let c = run(Group::CURRICULUM, &[true, true], &[10.0, 20.0]);
        let n = run(Group::NON_CURRICULUM, &[false, true], &[250.0, 30.0]);
        let s = run(Group::STROMBOM, &[true, false], &[15.0, 250.0]);
        let cmp = comparisons(&[&c, &n, &s], &[SUCCESS]);
        let units: Vec<(Group, Group, Unit, usize)> = cmp
            .iter()
            .map(|c| (c.a.clone(), c.b.clone(), c.unit, c.result.n_a))
            .collect();
        assert_eq!(
            units,
            vec![
                (Group::CURRICULUM, Group::NON_CURRICULUM, Unit::Runs, 1),
                (Group::CURRICULUM, Group::STROMBOM, Unit::Scenarios, 2),
                (Group::NON_CURRICULUM, Group::STROMBOM, Unit::Scenarios, 2),
            ]
        );
    }
}
