//! The learning-curves study: how fast each group learns, from the `learning_curve` tables
//! of training cells run with `eval_every = K` (the frozen policy scored every K episodes
//! on a fixed scenario set: push greedy at D = D_max, mode selection sampled in the main
//! env). Per group: the mean curve over runs with a 95 % bootstrap band over runs; per run,
//! the episodes to reach [`THRESHOLD`] evaluation success (a run that never does is
//! censored at the horizon and counted) and the area under its success curve; curriculum
//! against non-curriculum of the same variant compared with runs as the unit.
//!
//! `analyse` reads and computes, `write` renders: one study, one file.

use statrs::distribution::{ContinuousCDF, StudentsT};
use statrs::statistics::Statistics;

use super::{Builder, Inputs, Study};
use crate::contract::{
    TableReader, MODE_LEARNING_CURVE, MODE_TRAIN, PUSH_LEARNING_CURVE, PUSH_TRAIN,
};
use crate::error::ReportError;
use crate::figures::{CurvePanel, TrainingCurves};
use crate::group::{Group, Grouping, Variant, Who};
use crate::input::{CellInput, ReportOptions};
use crate::inventory::Inventory;
use crate::stats::{bootstrap_mean_ci, mann_whitney_u, BootstrapSpec};
use crate::table::{Table, Value};
use crate::training::Curve;

/// Evaluation success (%) a run must reach at a checkpoint to count as learned.
pub const THRESHOLD: f64 = 90.0;

/// Fewer runs than this in either condition: no test (the report's statistical rule).
const MIN_RUNS: usize = 5;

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
}

/// Curriculum against non-curriculum of one variant, on one per-run measure.
#[derive(Debug, Clone)]
pub struct Contrast {
    pub variant: Variant,
    pub measure: &'static str,
    pub curriculum: Vec<f64>,
    pub non_curriculum: Vec<f64>,
    /// Curriculum − non-curriculum mean, with Welch's 95 % interval.
    pub difference: f64,
    pub ci: (f64, f64),
    /// Mann–Whitney U two-sided p (NaN: fewer than [`MIN_RUNS`] runs), and Holm-adjusted
    /// over every contrast of the study.
    pub p: f64,
    pub p_holm: f64,
}

/// What the study found, per sub-task (`push`, `mode`).
#[derive(Debug, Default)]
pub struct Findings {
    pub push: Vec<GroupCurve>,
    pub mode: Vec<GroupCurve>,
    pub contrasts: Vec<(&'static str, Contrast)>,
}

const TO_THRESHOLD: &str = "episodes to 90 % success";
const AUC: &str = "mean success over training (AUC, %)";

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
        findings
            .contrasts
            .extend(contrasts(groups).into_iter().map(|c| (subtask, c)));
    }
    let p: Vec<f64> = findings.contrasts.iter().map(|(_, c)| c.p).collect();
    for ((_, c), adjusted) in findings.contrasts.iter_mut().zip(family_adjust(&p)) {
        c.p_holm = adjusted;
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
    Ok(Some(CurveRun {
        group,
        success: pick(t.numbers("success")?.iter().map(|s| 100.0 * s).collect()),
        mean_steps: pick(t.numbers("mean_steps")?),
        episode: pick(episode),
        bound,
    }))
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

/// Curriculum against non-curriculum of every variant that has both.
fn contrasts(groups: &[GroupCurve]) -> Vec<Contrast> {
    let mut out = Vec::new();
    for c in groups
        .iter()
        .filter(|g| g.curve.group.who == Who::Curriculum)
    {
        let variant = &c.curve.group.variant;
        let Some(n) = groups
            .iter()
            .find(|g| g.curve.group.who == Who::NonCurriculum && g.curve.group.variant == *variant)
        else {
            continue;
        };
        let firsts = |g: &GroupCurve| g.to_threshold.iter().map(|t| t.0).collect::<Vec<_>>();
        for (measure, a, b) in [
            (TO_THRESHOLD, firsts(c), firsts(n)),
            (AUC, c.auc.clone(), n.auc.clone()),
        ] {
            out.push(contrast(variant.clone(), measure, a, b));
        }
    }
    out
}

/// A run-level contrast: Mann–Whitney U (runs censored at a common horizon tie above every
/// reached value, so on episodes-to-threshold it is Gehan's censored rank test) and the
/// difference of means with Welch's interval.
fn contrast(variant: Variant, measure: &'static str, a: Vec<f64>, b: Vec<f64>) -> Contrast {
    let enough = a.len() >= MIN_RUNS && b.len() >= MIN_RUNS;
    let difference = a.iter().mean() - b.iter().mean();
    let ci = if enough {
        welch_interval(&a, &b)
    } else {
        (f64::NAN, f64::NAN)
    };
    let p = if enough {
        mann_whitney_u(&a, &b).p
    } else {
        f64::NAN
    };
    Contrast {
        variant,
        measure,
        curriculum: a,
        non_curriculum: b,
        difference,
        ci,
        p,
        p_holm: f64::NAN,
    }
}

/// Welch's 95 % interval of mean(a) − mean(b); the point itself when neither varies.
fn welch_interval(a: &[f64], b: &[f64]) -> (f64, f64) {
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (va, vb) = (a.variance() / na, b.variance() / nb);
    let d = a.iter().mean() - b.iter().mean();
    if va + vb == 0.0 {
        return (d, d);
    }
    let df = (va + vb).powi(2) / (va.powi(2) / (na - 1.0) + vb.powi(2) / (nb - 1.0));
    let t = StudentsT::new(0.0, 1.0, df)
        .expect("positive degrees of freedom")
        .inverse_cdf(0.975);
    let half = t * (va + vb).sqrt();
    (d - half, d + half)
}

/// The report's verdict rule: a direction only when the Holm-adjusted p < 0.05 and the
/// interval excludes 0.
pub fn verdict(c: &Contrast, lower_is_faster: bool) -> &'static str {
    if c.p_holm.is_nan() {
        return "no test (fewer than 5 runs in a condition)";
    }
    let excludes_zero = c.ci.0 > 0.0 || c.ci.1 < 0.0;
    if c.p_holm >= 0.05 || !excludes_zero {
        return "no detectable difference";
    }
    match (c.difference < 0.0) == lower_is_faster {
        true => "curriculum faster",
        false => "non-curriculum faster",
    }
}

/// The study's family of p-values adjusted (Holm–Bonferroni). The one call to switch to
/// the report's shared multiplicity rule once `stats` has it.
fn family_adjust(p: &[f64]) -> Vec<f64> {
    // As statsmodels' `multipletests(method="holm")`: ascending, the i-th (from 0) times
    // m − i, made non-decreasing, capped at 1; an undefined p stays out of the family.
    let mut order: Vec<usize> = (0..p.len()).filter(|&i| !p[i].is_nan()).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut adjusted = vec![f64::NAN; p.len()];
    let mut running = 0.0_f64;
    for (rank, &i) in order.iter().enumerate() {
        running = running.max(((order.len() - rank) as f64 * p[i]).min(1.0));
        adjusted[i] = running;
    }
    adjusted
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
        &["group", "runs", "horizon", "reached", "episodes to 90 %: median", "mean (censored at horizon)", "AUC: mean success (%)", "AUC 95% CI low", "AUC 95% CI high", "success at horizon (%)"],
    )
    .with_note("A run that never reaches the threshold counts at the horizon (censored); 'reached' counts those that did. The AUC interval is Welch's over runs.");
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
    let family = findings
        .contrasts
        .iter()
        .filter(|(_, c)| !c.p.is_nan())
        .count();
    let mut t = Table::new(
        "learning_speed_contrasts",
        "Curriculum against non-curriculum, runs as the unit",
        &["sub-task", "variant", "measure", "runs (C / NC)", "curriculum: mean", "non-curriculum: mean", "C − NC", "95% CI low", "95% CI high", "Mann–Whitney p", "Holm p", "verdict"],
    )
    .with_note(&format!("Each run is one value (no pooling of scenarios). p: two-sided Mann–Whitney U over runs (on episodes to threshold, with every censored run tied at the horizon, Gehan's censored rank test); Holm–Bonferroni over the family of the {family} tests in this table. Interval: Welch's 95 % for the difference of means (censored runs at the horizon, so a lower bound on their time). A direction only when the Holm p < 0.05 and the interval excludes 0; fewer than 5 runs in a condition: no test."));
    for (subtask, c) in &findings.contrasts {
        t.push(vec![
            Value::text(*subtask),
            Value::text(if c.variant.is_empty() {
                "–".to_string()
            } else {
                c.variant.label()
            }),
            Value::text(c.measure),
            Value::text(format!(
                "{} / {}",
                c.curriculum.len(),
                c.non_curriculum.len()
            )),
            Value::Num(c.curriculum.iter().mean()),
            Value::Num(c.non_curriculum.iter().mean()),
            Value::Num(c.difference),
            Value::Num(c.ci.0),
            Value::Num(c.ci.1),
            Value::P(c.p),
            Value::P(c.p_holm),
            Value::text(verdict(c, c.measure == TO_THRESHOLD)),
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
    fn the_family_is_holm_adjusted_and_undefined_p_values_stay_out() {
        // Worked by hand: sorted 0.005·4, 0.01·3, 0.03·2, 0.04·1 → running maximum.
        let adjusted = family_adjust(&[0.01, 0.04, 0.03, 0.005]);
        for (a, b) in adjusted.iter().zip([0.03, 0.06, 0.06, 0.02]) {
            assert!((a - b).abs() < 1e-12, "{adjusted:?}");
        }
        let with_gap = family_adjust(&[0.02, f64::NAN, 0.5]);
        assert_eq!((with_gap[0], with_gap[2]), (0.04, 0.5));
        assert!(with_gap[1].is_nan());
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

    #[test]
    fn verdicts_need_the_adjusted_p_and_an_interval_that_excludes_zero() {
        let c = |difference: f64, ci: (f64, f64), p_holm: f64| Contrast {
            variant: Variant::NONE,
            measure: TO_THRESHOLD,
            curriculum: Vec::new(),
            non_curriculum: Vec::new(),
            difference,
            ci,
            p: p_holm,
            p_holm,
        };
        assert_eq!(
            verdict(&c(-300.0, (-500.0, -100.0), 0.01), true),
            "curriculum faster"
        );
        assert_eq!(
            verdict(&c(300.0, (100.0, 500.0), 0.01), true),
            "non-curriculum faster"
        );
        assert_eq!(
            verdict(&c(5.0, (1.0, 9.0), 0.01), false),
            "curriculum faster"
        );
        assert_eq!(
            verdict(&c(-300.0, (-500.0, 10.0), 0.01), true),
            "no detectable difference"
        );
        assert_eq!(
            verdict(&c(-300.0, (-500.0, -100.0), 0.2), true),
            "no detectable difference"
        );
        assert!(verdict(&c(-3.0, (-5.0, -1.0), f64::NAN), true).starts_with("no test"));
    }

    #[test]
    fn welch_interval_bounds_are_where_welch_s_test_reaches_p_0_05() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0];
        let b = [2.0, 4.0, 6.0, 8.0, 10.0, 12.0];
        let (lo, hi) = welch_interval(&a, &b);
        for bound in [lo, hi] {
            let shifted: Vec<f64> = b.iter().map(|x| x + bound).collect();
            let p = crate::stats::welch_t_test(&a, &shifted).p;
            assert!((p - 0.05).abs() < 1e-9, "{lo} {hi} {p}");
        }
        assert!(lo < -4.0 && -4.0 < hi);
    }
}
