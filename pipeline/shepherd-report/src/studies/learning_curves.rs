//! The learning-curves study: how fast each group learns, from the `learning_curve` tables
//! of training cells run with `eval_every = K` (the frozen policy scored every K episodes
//! on a fixed scenario set: push greedy at D = D_max, mode selection sampled in the main
//! env). Per group: the mean curve over runs with a 95 % bootstrap band over runs; per run,
//! the episodes to reach [`THRESHOLD`] evaluation success (a run that never does is
//! censored at the horizon and counted) and the area under its success curve; curriculum
//! against non-curriculum of the same variant compared with runs as the unit.
//!
//! `analyse` reads and computes, `write` renders: one study, one file (about 600 lines, the
//! longest study: the push and mode curves share its censoring, AUC and band code, so they
//! are not split into two files).

use statrs::distribution::{ContinuousCDF, StudentsT};
use statrs::statistics::Statistics;

use super::ledger::Claim;
use super::{Adjusted, Builder, Inputs, Study, Tested};
use crate::contract::{
    TableReader, MODE_LEARNING_CURVE, MODE_TRAIN, PUSH_LEARNING_CURVE, PUSH_TRAIN,
};
use crate::error::ReportError;
use crate::figures::{CurvePanel, TrainingCurves};
use crate::group::{Group, Grouping, Variant, Who};
use crate::input::{CellInput, ReportOptions};
use crate::inventory::Inventory;
use crate::run_level::RunLevel;
use crate::stats::{
    bootstrap_mean_ci, mann_whitney_u, tost_welch, welch_difference, Better, BootstrapSpec,
};
use crate::table::{Table, Value};
use crate::training::Curve;

/// Evaluation success (%) a run must reach at a checkpoint to count as learned.
pub const THRESHOLD: f64 = 90.0;

/// One training run's checkpoints, in episode order.
#[derive(Debug, Clone)]
pub struct CurveRun {
    pub group: Group,
    pub episode: Vec<f64>,
    /// Evaluation success at each checkpoint, percent.
    pub success: Vec<f64>,
    pub mean_steps: Vec<f64>,
    /// Algorithm 1's bound D⁰_aβ + D⁰_ab in force (push only).
    pub bound: Option<Vec<f64>>,
    /// The checkpoints' simulated steps over the training's own (the curve's cost, free of
    /// machine load); NaN when the eval set's size is not in the cell's config.
    pub cost: f64,
}

/// A group's curve and its runs' speed over the variant's common horizon.
#[derive(Debug, Clone)]
pub struct GroupCurve {
    pub curve: Curve,
    /// Per checkpoint: mean steps over runs, and the mean bound (push) if recorded.
    pub mean_steps: Vec<f64>,
    pub bound: Option<Vec<f64>>,
    /// Per run: episodes to [`THRESHOLD`] (the horizon if never), and whether reached.
    pub to_threshold: Vec<(f64, bool)>,
    /// Per run: mean evaluation success over [0, horizon] (area under the curve / horizon).
    pub auc: Vec<f64>,
    /// The horizon: the last checkpoint every run of the variant (both conditions) has.
    pub horizon: f64,
    /// Mean over runs of [`CurveRun::cost`].
    pub cost: f64,
}

/// Curriculum against non-curriculum of one variant, on one per-run measure: the
/// report's run-level comparison of two learned groups (Welch over runs, with its TOST),
/// registered in the report's one test family.
#[derive(Debug, Clone)]
pub struct Contrast {
    pub variant: Variant,
    pub measure: Measure,
    pub curriculum: Vec<f64>,
    pub non_curriculum: Vec<f64>,
    pub run_level: RunLevel,
    pub tested: Tested,
    /// Mann–Whitney U two-sided p over runs, descriptive (on episodes to threshold, with
    /// every censored run tied at the horizon, Gehan's censored rank test).
    pub rank_p: f64,
}

/// A per-run measure of learning speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Episodes to [`THRESHOLD`] (censored at the horizon): fewer is faster.
    ToThreshold,
    /// Mean success over [0, horizon]: higher is faster.
    Auc,
}

impl Measure {
    pub fn label(self) -> &'static str {
        match self {
            Measure::ToThreshold => "episodes to 90 % success",
            Measure::Auc => "mean success over training (AUC, %)",
        }
    }

    pub fn better(self) -> Better {
        match self {
            Measure::ToThreshold => Better::Lower,
            Measure::Auc => Better::Higher,
        }
    }

    /// The equivalence margin: ±2 points of success (as the report's success metric), ±5 %
    /// of the non-curriculum mean episodes (as its step counts).
    fn margin(self, mean_non_curriculum: f64) -> f64 {
        match self {
            Measure::ToThreshold => 0.05 * mean_non_curriculum.abs(),
            Measure::Auc => 2.0,
        }
    }
}

/// What the study found, per sub-task (`push`, `mode`).
#[derive(Debug, Default)]
pub struct Findings {
    pub push: Vec<GroupCurve>,
    pub mode: Vec<GroupCurve>,
    pub contrasts: Vec<(&'static str, Contrast)>,
}

/// The learning-curves study.
pub struct LearningCurves;

impl Study for LearningCurves {
    const NAME: &'static str = "learning-curves";
    type Findings<'a> = Findings;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Findings, ReportError> {
        analyse(inputs)
    }

    fn write(b: &mut Builder<'_>, findings: &Findings) -> Result<(), ReportError> {
        write(b, findings)
    }

    fn claims(findings: &Findings, family: &Adjusted) -> Vec<Claim> {
        super::learning_claims::rows(findings, family)
    }
}

fn analyse(inputs: &Inputs<'_>) -> Result<Findings, ReportError> {
    let (inventory, options) = (inputs.inventory, inputs.options);
    let grouping = Grouping::of(&inputs.experiment.cells);
    let push = read(inventory, &grouping, PUSH_TRAIN, true)?;
    let mode = read(inventory, &grouping, MODE_TRAIN, false)?;
    let mut findings = Findings {
        push: summarise(&push, options, "push"),
        mode: summarise(&mode, options, "mode"),
        contrasts: Vec::new(),
    };
    for (subtask, groups) in [("push", &findings.push), ("mode", &findings.mode)] {
        let found = contrasts(groups, inputs);
        findings
            .contrasts
            .extend(found.into_iter().map(|c| (subtask, c)));
    }
    Ok(findings)
}

fn read(
    inventory: &Inventory<'_>,
    grouping: &Grouping,
    kind: &str,
    push: bool,
) -> Result<Vec<CurveRun>, ReportError> {
    let spec = if push {
        &PUSH_LEARNING_CURVE
    } else {
        &MODE_LEARNING_CURVE
    };
    let mut runs = Vec::new();
    for cell in inventory.cells(kind) {
        if let Some(run) = read_cell(cell, grouping.group(cell), spec, push)? {
            runs.push(run);
        }
    }
    Ok(runs)
}

fn read_cell(
    cell: &CellInput,
    group: Group,
    spec: &crate::contract::TableSpec,
    push: bool,
) -> Result<Option<CurveRun>, ReportError> {
    let Some((name, frame)) = spec.find(cell) else {
        return Ok(None);
    };
    let t = TableReader::new(&cell.cell_id, name, frame);
    let episode = t.numbers("episode")?;
    let mut order: Vec<usize> = (0..episode.len()).collect();
    order.sort_by(|a, b| episode[*a].total_cmp(&episode[*b]));
    let pick = |v: Vec<f64>| order.iter().map(|i| v[*i]).collect::<Vec<f64>>();
    let bound = if push {
        let (ab, a_dog) = (t.numbers("bound_d_ab")?, t.numbers("bound_d_a_dog")?);
        Some(pick(ab.iter().zip(&a_dog).map(|(x, y)| x + y).collect()))
    } else {
        t.texts("env")?;
        None
    };
    let mean_steps = pick(t.numbers("mean_steps")?);
    Ok(Some(CurveRun {
        group,
        success: pick(t.numbers("success")?.iter().map(|s| 100.0 * s).collect()),
        cost: checkpoint_cost(cell, &mean_steps, if push { "length" } else { "steps" })?,
        mean_steps,
        episode: pick(episode),
        bound,
    }))
}

/// Steps the checkpoints simulated (mean steps × the eval set's scenarios, summed) over the
/// steps of the training episodes (`column` of the `episodes` table).
fn checkpoint_cost(cell: &CellInput, mean_steps: &[f64], column: &str) -> Result<f64, ReportError> {
    let scenarios = cell
        .config_summary
        .get("curve_eval_set")
        .and_then(|set| cell.config_summary.get(&format!("eval_sets.{}.scenarios", set.trim_matches('"'))))
        .and_then(|n| n.parse::<f64>().ok());
    let Some(frame) = cell.tables.get("episodes") else {
        return Ok(f64::NAN);
    };
    let training: f64 = TableReader::new(&cell.cell_id, "episodes", frame)
        .numbers(column)?
        .iter()
        .sum();
    Ok(scenarios.map_or(f64::NAN, |n| n * mean_steps.iter().sum::<f64>() / training))
}

/// The groups in report order, each with its runs.
fn by_group(runs: &[CurveRun]) -> Vec<(Group, Vec<&CurveRun>)> {
    let mut groups: Vec<Group> = runs.iter().map(|r| r.group.clone()).collect();
    groups.sort();
    groups.dedup();
    groups
        .into_iter()
        .map(|g| {
            let members = runs.iter().filter(|r| r.group == g).collect();
            (g, members)
        })
        .collect()
}

fn summarise(runs: &[CurveRun], options: &ReportOptions, subtask: &str) -> Vec<GroupCurve> {
    by_group(runs)
        .into_iter()
        .map(|(group, members)| {
            // The variant's common horizon, so both conditions are measured over the same
            // episodes (a curriculum mode run trains 500 simplified episodes more).
            let horizon = runs
                .iter()
                .filter(|r| r.group.variant == group.variant)
                .filter_map(|r| r.episode.last().copied())
                .fold(f64::INFINITY, f64::min);
            group_curve(group, &members, horizon, options, subtask)
        })
        .collect()
}

fn group_curve(
    group: Group,
    runs: &[&CurveRun],
    horizon: f64,
    options: &ReportOptions,
    subtask: &str,
) -> GroupCurve {
    // Checkpoints every run has (runs of one stage share them).
    let episode: Vec<f64> = runs[0]
        .episode
        .iter()
        .copied()
        .filter(|e| runs.iter().all(|r| r.episode.contains(e)))
        .collect();
    let at = |r: &CurveRun, values: &[f64], e: f64| {
        let i = r
            .episode
            .iter()
            .position(|x| *x == e)
            .expect("a common checkpoint");
        values[i]
    };
    let column = |e: f64, of: &dyn Fn(&CurveRun) -> &[f64]| -> Vec<f64> {
        runs.iter().map(|r| at(r, of(r), e)).collect()
    };
    let mut curve = Curve {
        group: group.clone(),
        runs: runs.len(),
        episode: episode.clone(),
        mean: Vec::new(),
        se: Vec::new(),
        band: Some((Vec::new(), Vec::new())),
    };
    let (mut mean_steps, mut bound) = (Vec::new(), Vec::new());
    for &e in &episode {
        let success = column(e, &|r| &r.success);
        let spec = BootstrapSpec {
            resamples: options.bootstrap_resamples,
            seed: options.bootstrap_seed,
            label: format!("learning-curve/{subtask}/{}/{e}", group.label()),
            confidence: 0.95,
        };
        let (lo, hi) = bootstrap_mean_ci(&success, &spec);
        let mean = success.iter().mean();
        curve.se.push(standard_error(&success));
        curve.mean.push(mean);
        if let Some((low, high)) = curve.band.as_mut() {
            low.push(lo);
            high.push(hi);
        }
        mean_steps.push(column(e, &|r| &r.mean_steps).iter().mean());
        if runs.iter().all(|r| r.bound.is_some()) {
            bound.push(
                column(e, &|r| r.bound.as_deref().unwrap_or_default())
                    .iter()
                    .mean(),
            );
        }
    }
    GroupCurve {
        curve,
        mean_steps,
        bound: (!bound.is_empty()).then_some(bound),
        to_threshold: runs
            .iter()
            .map(|r| episodes_to(&r.episode, &r.success, THRESHOLD, horizon))
            .collect(),
        auc: runs
            .iter()
            .map(|r| mean_over(&r.episode, &r.success, horizon))
            .collect(),
        horizon,
        cost: runs.iter().map(|r| r.cost).mean(),
    }
}

fn standard_error(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return 0.0;
    }
    values.std_dev() / (values.len() as f64).sqrt()
}

/// The first checkpoint (at most `horizon`) whose value reaches `threshold`, and `true`;
/// else `(horizon, false)`: censored at the horizon.
pub fn episodes_to(episode: &[f64], value: &[f64], threshold: f64, horizon: f64) -> (f64, bool) {
    episode
        .iter()
        .zip(value)
        .find(|(e, v)| **e <= horizon && **v >= threshold)
        .map_or((horizon, false), |(e, _)| (*e, true))
}

/// The trapezoidal area under `value` over [first checkpoint, horizon] divided by its
/// width: the curve's mean (linear between checkpoints; a horizon between two checkpoints
/// is interpolated).
pub fn mean_over(episode: &[f64], value: &[f64], horizon: f64) -> f64 {
    let (mut area, mut width) = (0.0, 0.0);
    for i in 1..episode.len() {
        let (e0, e1) = (episode[i - 1], episode[i]);
        if e0 >= horizon {
            break;
        }
        let end = e1.min(horizon);
        let v_end = value[i - 1] + (value[i] - value[i - 1]) * (end - e0) / (e1 - e0);
        area += 0.5 * (value[i - 1] + v_end) * (end - e0);
        width += end - e0;
    }
    if width > 0.0 {
        area / width
    } else {
        value.first().copied().unwrap_or(f64::NAN)
    }
}

/// Curriculum against non-curriculum of every variant that has both, each registered in
/// the report's test family.
fn contrasts(groups: &[GroupCurve], inputs: &Inputs<'_>) -> Vec<Contrast> {
    let mut out = Vec::new();
    for c in groups.iter().filter(|g| g.curve.group.who == Who::Curriculum) {
        let variant = &c.curve.group.variant;
        let Some(n) = groups
            .iter()
            .find(|g| g.curve.group.who == Who::NonCurriculum && g.curve.group.variant == *variant)
        else {
            continue;
        };
        let firsts = |g: &GroupCurve| g.to_threshold.iter().map(|t| t.0).collect::<Vec<_>>();
        // Runs that all never reach the threshold leave nothing to compare (not an
        // equivalence): that contrast is left out and said so.
        let reached = |g: &GroupCurve| g.to_threshold.iter().any(|t| t.1);
        let mut measures = vec![(Measure::Auc, c.auc.clone(), n.auc.clone())];
        if reached(c) || reached(n) {
            measures.insert(0, (Measure::ToThreshold, firsts(c), firsts(n)));
        }
        for (measure, a, b) in measures {
            let run_level = run_level(measure, &a, &b, c.curve.episode.len());
            out.push(Contrast {
                variant: variant.clone(),
                measure,
                rank_p: mann_whitney_u(&a, &b).p,
                tested: inputs.family.register(&run_level),
                run_level,
                curriculum: a,
                non_curriculum: b,
            });
        }
    }
    out
}

/// Welch's test over runs of curriculum (`a`) against non-curriculum (`b`), with its TOST.
fn run_level(measure: Measure, a: &[f64], b: &[f64], checkpoints: usize) -> RunLevel {
    let mean_b = b.iter().mean();
    let margin = measure.margin(mean_b);
    RunLevel {
        units: a.len().min(b.len()),
        scenarios: checkpoints,
        mean_a: a.iter().mean(),
        mean_b,
        test: welch_difference(a, b),
        margin,
        tost: tost_welch(a, b, -margin, margin),
    }
}

fn write(b: &mut Builder<'_>, findings: &Findings) -> Result<(), ReportError> {
    if findings.push.is_empty() && findings.mode.is_empty() {
        return Ok(());
    }
    b.heading(2, "Learning curves: how fast each group learns");
    b.paragraph(format!(
        "Training cells run with `eval_every = K` score their frozen policy every K episodes on a fixed scenario set apart from the evaluation set (push: greedy, unrestricted D = D_max scenarios; mode selection: modes sampled, main env; episode 0 is the untrained policy). The training itself is the same bytes with and without checkpoints. Curves are the mean over runs with a 95 % percentile bootstrap band over runs. Per run: the episodes to reach {THRESHOLD} % evaluation success (a run that never does is censored at the horizon and counted), and the curve's mean over [0, horizon] (the area under it divided by the horizon). The horizon is the last checkpoint every run of the variant has, the same for both conditions; mode-selection episodes count the curriculum's simplified ones."
    ));
    for (subtask, title, groups) in [
        ("push", "Pushing", &findings.push),
        ("mode", "Mode selection", &findings.mode),
    ] {
        if groups.is_empty() {
            continue;
        }
        b.heading(3, title);
        write_figure(b, subtask, title, groups)?;
        b.table(speed_table(subtask, title, groups));
        b.tables.push(curve_table(subtask, title, groups));
    }
    write_contrasts(b, findings);
    Ok(())
}

fn write_figure(
    b: &mut Builder<'_>,
    subtask: &str,
    title: &str,
    groups: &[GroupCurve],
) -> Result<(), ReportError> {
    let mut variants: Vec<&Variant> = groups.iter().map(|g| &g.curve.group.variant).collect();
    variants.dedup();
    let panels = variants
        .iter()
        .map(|v| CurvePanel {
            title: if v.is_empty() {
                title.to_string()
            } else {
                v.label()
            },
            y_label: "evaluation success (%)".to_string(),
            curves: groups
                .iter()
                .filter(|g| g.curve.group.variant == **v)
                .map(|g| g.curve.clone())
                .collect(),
        })
        .collect();
    let figure = TrainingCurves {
        panels,
        x_label: "training episodes".to_string(),
    };
    b.figure(
        &figure,
        &format!("learning_curve_{subtask}"),
        format!("{title}: evaluation success of the frozen policy at each checkpoint, mean over runs, band the 95 % bootstrap interval over runs (`tables/learning_curve_{subtask}.csv` holds every point, with mean steps{}).", if subtask == "push" { " and the curriculum bound in force" } else { "" }),
    )
}

fn speed_table(subtask: &str, title: &str, groups: &[GroupCurve]) -> Table {
    let mut t = Table::new(
        &format!("learning_speed_{subtask}"),
        &format!("{title}: episodes to {THRESHOLD} % evaluation success and the area under the curve, per group"),
        &["group", "runs", "horizon", "reached", "episodes to 90 %: median", "mean (censored at horizon)", "AUC: mean success (%)", "AUC 95% CI low", "AUC 95% CI high", "success at horizon (%)", "checkpoint steps / training steps"],
    )
    .with_note("A run that never reaches the threshold counts at the horizon (censored); 'reached' counts those that did. The AUC interval is the t interval over runs. The last column is the curve's cost: the steps its checkpoints simulated over the training's own (free of machine load).");
    for g in groups {
        let firsts: Vec<f64> = g.to_threshold.iter().map(|x| x.0).collect();
        let reached = g.to_threshold.iter().filter(|x| x.1).count();
        let ci = t_interval(&g.auc);
        let last = g.curve.episode.iter().rposition(|e| *e <= g.horizon);
        t.push(vec![
            Value::text(g.curve.group.label()),
            Value::Count(g.curve.runs),
            Value::Num(g.horizon),
            Value::Count(reached),
            Value::Num(crate::stats::quantile_r8(&firsts, 0.5)),
            Value::Num(firsts.iter().mean()),
            Value::Num(g.auc.iter().mean()),
            Value::Num(ci.0),
            Value::Num(ci.1),
            Value::Num(last.map_or(f64::NAN, |i| g.curve.mean[i])),
            Value::Num(g.cost),
        ]);
    }
    t
}

fn t_interval(values: &[f64]) -> (f64, f64) {
    if values.len() < 2 {
        return (f64::NAN, f64::NAN);
    }
    let half = StudentsT::new(0.0, 1.0, values.len() as f64 - 1.0)
        .expect("positive degrees of freedom")
        .inverse_cdf(0.975)
        * standard_error(values);
    let mean = values.iter().mean();
    (mean - half, mean + half)
}

fn curve_table(subtask: &str, title: &str, groups: &[GroupCurve]) -> Table {
    let mut t = Table::new(
        &format!("learning_curve_{subtask}"),
        &format!("{title}: the learning curves, every checkpoint"),
        &[
            "group",
            "runs",
            "episode",
            "success (%)",
            "95% CI low",
            "95% CI high",
            "mean steps",
            "curriculum bound D⁰_aβ + D⁰_ab",
        ],
    );
    for g in groups {
        let (low, high) = g.curve.band.clone().unwrap_or_default();
        for i in 0..g.curve.episode.len() {
            t.push(vec![
                Value::text(g.curve.group.label()),
                Value::Count(g.curve.runs),
                Value::Num(g.curve.episode[i]),
                Value::Num(g.curve.mean[i]),
                Value::Num(low[i]),
                Value::Num(high[i]),
                Value::Num(g.mean_steps[i]),
                Value::Num(g.bound.as_ref().map_or(f64::NAN, |b| b[i])),
            ]);
        }
    }
    t
}

fn write_contrasts(b: &mut Builder<'_>, findings: &Findings) {
    if findings.contrasts.is_empty() {
        return;
    }
    let mut t = Table::new(
        "learning_speed_contrasts",
        "Curriculum against non-curriculum, runs as the unit",
        &["sub-task", "variant", "measure", "runs (C / NC)", "curriculum: mean", "non-curriculum: mean", "C − NC", "95% CI low", "95% CI high", "Welch p (Holm)", "equivalence margin ±", "TOST p (Holm)", "Mann–Whitney p (descriptive)", "verdict for the curriculum"],
    )
    .with_note(&format!("Each run is one value (no pooling of scenarios). Welch's test over runs with its 95 % t interval and its equivalence test (TOST) within the margin beside it, both Holm-adjusted in the report's one family of {} tests; a direction only when the adjusted p < 0.05 and the interval excludes 0. Episodes to threshold: censored runs count at the horizon (so their mean is a lower bound), and a variant where no run of either condition reaches the threshold has no such row; the Mann–Whitney p beside it treats every censored run as tied at the horizon (Gehan's censored rank test), descriptive only.", b.family.size()));
    for (subtask, c) in &findings.contrasts {
        let r = &c.run_level;
        let verdict = b.family.verdict(r, c.tested, c.measure.better());
        t.push(vec![
            Value::text(*subtask),
            Value::text(if c.variant.is_empty() { "–".to_string() } else { c.variant.label() }),
            Value::text(c.measure.label()),
            Value::text(format!("{} / {}", c.curriculum.len(), c.non_curriculum.len())),
            Value::Num(r.mean_a),
            Value::Num(r.mean_b),
            Value::Num(r.test.mean_difference),
            Value::Num(r.test.ci.0),
            Value::Num(r.test.ci.1),
            Value::P(b.family.p(c.tested)),
            Value::Num(r.margin),
            Value::P(b.family.tost_p(c.tested)),
            Value::P(c.rank_p),
            Value::text(verdict.word()),
        ]);
    }
    b.heading(3, "Does the curriculum speed learning?");
    b.table(t);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_checkpoint_at_the_threshold_counts_and_a_run_that_never_reaches_it_is_censored() {
        let episode = [0.0, 100.0, 200.0, 300.0];
        assert_eq!(
            episodes_to(&episode, &[10.0, 95.0, 80.0, 99.0], 90.0, 300.0),
            (100.0, true)
        );
        assert_eq!(
            episodes_to(&episode, &[10.0, 50.0, 80.0, 99.0], 90.0, 200.0),
            (200.0, false)
        );
        assert_eq!(
            episodes_to(&episode, &[90.0, 0.0, 0.0, 0.0], 90.0, 300.0),
            (0.0, true)
        );
    }

    #[test]
    fn the_area_is_the_trapezoidal_mean_up_to_the_horizon() {
        let episode = [0.0, 100.0, 200.0];
        assert_eq!(mean_over(&episode, &[0.0, 100.0, 100.0], 200.0), 75.0);
        // A horizon inside the last interval is interpolated: [0, 150] → (50·100 + 100·50… )
        let m = mean_over(&episode, &[0.0, 100.0, 0.0], 150.0);
        assert!(
            (m - (5000.0 + 0.5 * (100.0 + 50.0) * 50.0) / 150.0).abs() < 1e-12,
            "{m}"
        );
    }

}
