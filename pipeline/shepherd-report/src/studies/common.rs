//! Table shapes shared by the studies: summaries over runs, per-run values, comparisons.

use crate::evaluation::{GroupComparison, GroupSummary};
use crate::group::Group;
use crate::runs::EvalRun;
use crate::stats::{describe, BootstrapSpec, Description};
use crate::table::{Table, Value};

use super::Builder;

pub const SUMMARY_HEADER: [&str; 12] = [
    "group",
    "metric",
    "runs",
    "scenarios",
    "mean",
    "SD",
    "SE",
    "median",
    "IQM",
    "95% CI low",
    "95% CI high",
    "SD over scenarios",
];

/// Summaries over runs, one row per (group, metric).
pub fn summary_table(stem: &str, title: &str, summaries: &[GroupSummary]) -> Table {
    let mut t = Table::new(stem, title, &SUMMARY_HEADER).with_note(
        "Statistics over runs (one value per run); the CI is a seeded percentile bootstrap \
         of the mean. SD over scenarios pools every scenario of every run.",
    );
    for s in summaries {
        let d = &s.over_runs;
        t.push(vec![
            Value::text(s.group.label()),
            Value::text(s.label),
            Value::Count(s.runs),
            Value::Count(s.scenarios),
            Value::Num(d.mean),
            Value::Num(d.sd),
            Value::Num(d.se),
            Value::Num(d.median),
            Value::Num(d.iqm),
            Value::Num(d.ci_low),
            Value::Num(d.ci_high),
            Value::Num(s.sd_over_scenarios),
        ]);
    }
    t
}

/// One row per run of an evaluation.
pub fn per_run_table(stem: &str, title: &str, runs: &[&EvalRun]) -> Table {
    let mut t = Table::new(
        stem,
        title,
        &[
            "cell",
            "group",
            "env",
            "scenarios",
            "success (%)",
            "steps, all",
            "steps, solved",
            "decisions",
        ],
    );
    for r in runs {
        t.push(vec![
            Value::text(r.cell_id.clone()),
            Value::text(r.group.label()),
            Value::text(r.env.clone().unwrap_or_else(|| "push".to_string())),
            Value::Count(r.success.len()),
            Value::Num(r.success_rate()),
            Value::Num(r.mean_length()),
            Value::Num(r.mean_length_solved()),
            Value::Num(r.mean_decisions().unwrap_or(f64::NAN)),
        ]);
    }
    t
}

/// Two-sample comparisons.
pub fn comparison_table(stem: &str, title: &str, comparisons: &[GroupComparison]) -> Table {
    let mut t = Table::new(
        stem,
        title,
        &[
            "A",
            "B",
            "metric",
            "unit",
            "n A",
            "n B",
            "mean A",
            "mean B",
            "Welch t",
            "Welch df",
            "Welch p",
            "Mann–Whitney U",
            "Mann–Whitney p",
            "Hedges' g",
            "P(A better than B)",
        ],
    )
    .with_note(
        "Welch's t-test (two-sided); Mann–Whitney U of A (normal approximation with tie and \
         continuity corrections, two-sided); Hedges' g of A − B; P(A better than B) counts \
         ties as half, 'better' being higher success and fewer steps. Rows over scenarios \
         pooled from runs are descriptive (the scenarios of one run are not independent \
         replications); the verdicts against the Strömbom dog are the run-level ones of \
         `tables/strombom_run_level.csv`.",
    );
    for c in comparisons {
        let r = &c.result;
        t.push(vec![
            Value::text(c.a.label()),
            Value::text(c.b.label()),
            Value::text(c.label),
            Value::text(c.unit.label()),
            Value::Count(r.n_a),
            Value::Count(r.n_b),
            Value::Num(r.mean_a),
            Value::Num(r.mean_b),
            Value::Num(r.welch.t),
            Value::Num(r.welch.df),
            Value::P(r.welch.p),
            Value::Num(r.mann_whitney.u),
            Value::P(r.mann_whitney.p),
            Value::Num(r.hedges_g),
            Value::Num(r.prob_improvement),
        ]);
    }
    t
}

pub const TRAINING_HEADER: [&str; 10] = [
    "group",
    "metric",
    "runs",
    "mean",
    "SD",
    "SE",
    "median",
    "IQM",
    "95% CI low",
    "95% CI high",
];

/// A training summary row: `values` has one entry per run.
pub fn training_row(
    b: &Builder<'_>,
    label: &str,
    group: &Group,
    metric: &str,
    values: &[f64],
) -> Vec<Value> {
    let mut spec = BootstrapSpec::new(
        &format!("{label}/{}/{metric}", group.label()),
        b.options.bootstrap_resamples,
    );
    spec.seed = b.options.bootstrap_seed;
    let d: Description = describe(values, &spec);
    vec![
        Value::text(group.label()),
        Value::text(metric),
        Value::Count(d.n),
        Value::Num(d.mean),
        Value::Num(d.sd),
        Value::Num(d.se),
        Value::Num(d.median),
        Value::Num(d.iqm),
        Value::Num(d.ci_low),
        Value::Num(d.ci_high),
    ]
}

/// The "not run yet" / "no complete cell" sentence for a stage kind, if it applies.
pub fn absent(inventory: &crate::inventory::Inventory<'_>, kind: &str) -> Option<String> {
    if !inventory.has_run(kind) {
        return Some(format!("Not run yet: the experiment has no `{kind}` cell."));
    }
    if inventory.cells(kind).is_empty() {
        return Some(format!(
            "No complete `{kind}` cell yet ({} missing, listed above); nothing is reported.",
            inventory.missing_of(kind).len()
        ));
    }
    None
}

/// The sentence naming missing cells of a kind that were left out, if any.
pub fn left_out(inventory: &crate::inventory::Inventory<'_>, kind: &str) -> Option<String> {
    let missing = inventory.missing_of(kind);
    if missing.is_empty() || inventory.cells(kind).is_empty() {
        return None;
    }
    let names: Vec<String> = missing.iter().map(|m| format!("`{}`", m.cell_id)).collect();
    Some(format!(
        "Left out of every statistic below (missing or incomplete): {}.",
        names.join(", ")
    ))
}
