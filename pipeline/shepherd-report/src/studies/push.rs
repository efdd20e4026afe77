//! Sub-task 1, pushing (docs/model.md §2): training curves (Fig 1), the end of training, the
//! evaluation over runs, and the comparisons.

use super::common::{
    absent, comparison_table, left_out, per_run_table, summary_table, training_row, TRAINING_HEADER,
};
use super::ledger::{Claim, TestedClaim};
use super::{paper_claims, Adjusted, Builder, Inputs, Study};
use crate::contract::{PUSH_EVAL, PUSH_TRAIN};
use crate::error::ReportError;
use crate::evaluation::{
    comparisons, summarise, GroupComparison, GroupSummary, LENGTH, LENGTH_SOLVED, SUCCESS,
};
use crate::figures::{CurvePanel, EvaluationBars, GroupBar, TrainingCurves};
use crate::group::Group;
use crate::input::ReportOptions;
use crate::inventory::Inventory;
use crate::runs::{EvalRun, PushTrainRun, Runs};
use crate::table::Table;
use crate::training::{final_tenth_mean, mean_curve, percent};

/// The push evaluation as statistics.
pub struct PushAnalysis {
    pub summaries: Vec<GroupSummary>,
    pub comparisons: Vec<GroupComparison>,
    /// The learned groups of the default push evaluation, the stage named `push-eval`
    /// (the paper comparison uses these only).
    pub default_groups: Vec<Group>,
}

/// The stage name of the default push evaluation (paper.toml's).
pub const DEFAULT_PUSH_EVAL_STAGE: &str = "push-eval";

/// Sub-task 1: pushing.
pub struct Push;

impl Study for Push {
    const NAME: &'static str = "push";
    /// The inputs (with the shared evaluation) and the claims' tests.
    type Findings<'a> = (&'a Inputs<'a>, Vec<TestedClaim>);

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        inputs.push();
        Ok((inputs, paper_claims::push(inputs)))
    }

    fn write(b: &mut Builder<'_>, (inputs, _): &Self::Findings<'_>) -> Result<(), ReportError> {
        write(b, inputs.inventory, inputs.runs, inputs.push())
    }

    fn claims((_, claims): &Self::Findings<'_>, family: &Adjusted) -> Vec<Claim> {
        claims.iter().map(|c| c.row(family)).collect()
    }
}

/// The push evaluation's summaries and comparisons (shared through [`Inputs::push`]).
pub fn evaluation(runs: &Runs, options: &ReportOptions) -> PushAnalysis {
    let eval: Vec<&EvalRun> = runs.push_eval.iter().collect();
    let metrics = [SUCCESS, LENGTH, LENGTH_SOLVED];
    PushAnalysis {
        summaries: summarise(
            &eval,
            &metrics,
            "push-eval",
            options.bootstrap_resamples,
            options.bootstrap_seed,
        ),
        comparisons: comparisons(&eval, &metrics),
        default_groups: crate::evaluation::groups(
            &eval
                .iter()
                .copied()
                .filter(|r| r.group.is_learned() && r.settings.stage == DEFAULT_PUSH_EVAL_STAGE)
                .collect::<Vec<_>>(),
        ),
    }
}

fn write(
    b: &mut Builder<'_>,
    inventory: &Inventory<'_>,
    runs: &Runs,
    analysis: &PushAnalysis,
) -> Result<(), ReportError> {
    b.heading(2, "Sub-task 1: pushing (docs/model.md §2)");
    b.heading(3, "Training");
    match absent(inventory, PUSH_TRAIN) {
        Some(sentence) => b.paragraph(sentence),
        None => write_training(b, inventory, &runs.push_train)?,
    }
    b.heading(3, "Evaluation");
    match absent(inventory, PUSH_EVAL) {
        Some(sentence) => b.paragraph(sentence),
        None => write_evaluation(b, inventory, runs, analysis)?,
    }
    Ok(())
}

fn by_group(runs: &[PushTrainRun]) -> Vec<(Group, Vec<&PushTrainRun>)> {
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

fn write_training(
    b: &mut Builder<'_>,
    inventory: &Inventory<'_>,
    runs: &[PushTrainRun],
) -> Result<(), ReportError> {
    if let Some(sentence) = left_out(inventory, PUSH_TRAIN) {
        b.paragraph(sentence);
    }
    let groups = by_group(runs);
    let episodes = runs
        .iter()
        .map(|r| r.normalized_reward.len())
        .max()
        .unwrap_or(0);
    let window = b.window(episodes);
    let curves = |pick: fn(&PushTrainRun) -> Vec<f64>| {
        groups
            .iter()
            .map(|(g, members)| {
                let series: Vec<Vec<f64>> = members.iter().map(|r| pick(r)).collect();
                mean_curve(g.clone(), &series, window)
            })
            .collect::<Vec<_>>()
    };
    let figure = TrainingCurves {
        x_label: "training episode".to_string(),
        panels: vec![
            CurvePanel {
                title: "Normalised episode reward (Eq. 6)".to_string(),
                y_label: "normalised reward R̂".to_string(),
                curves: curves(|r| r.normalized_reward.clone()),
            },
            CurvePanel {
                title: "Scenario complexity D_aβ + D_ab".to_string(),
                y_label: "D_aβ + D_ab (field units)".to_string(),
                curves: curves(|r| r.complexity.clone()),
            },
        ],
    };
    b.figure(
        &figure,
        "fig1_push_training",
        format!(
            "Fig 1 — pushing, training. Top: mean normalised reward (Eq. 6) per episode; \
             bottom: mean initial scenario complexity D_aβ + D_ab. Lines are the mean over \
             runs of each run's trailing {window}-episode moving average, bands ± one \
             standard error over runs. (Paper: Fig 1.)"
        ),
    )?;

    let mut t = Table::new(
        "push_training",
        "Pushing, end of training (per run, then over runs)",
        &TRAINING_HEADER,
    )
    .with_note(
        "Last tenth: the final 10% of a run's training episodes. The bound is the \
         curriculum's D⁰_aβ + D⁰_ab in force at the last episode (Algorithm 1).",
    );
    for (g, members) in &groups {
        let values = |f: &dyn Fn(&PushTrainRun) -> f64| -> Vec<f64> {
            members.iter().map(|r| f(r)).collect()
        };
        let rows = [
            (
                "training episodes",
                values(&|r| r.normalized_reward.len() as f64),
            ),
            (
                "success, last tenth (%)",
                values(&|r| final_tenth_mean(&percent(&r.success))),
            ),
            (
                "normalised reward, last tenth",
                values(&|r| final_tenth_mean(&r.normalized_reward)),
            ),
            (
                "complexity D_aβ + D_ab, last tenth",
                values(&|r| final_tenth_mean(&r.complexity)),
            ),
            (
                "bound D⁰_aβ + D⁰_ab at the end",
                values(&|r| r.bound.last().copied().unwrap_or(f64::NAN)),
            ),
        ];
        for (metric, v) in rows {
            t.push(training_row(b, "push-train", g, metric, &v));
        }
    }
    b.table(t);
    Ok(())
}

fn write_evaluation(
    b: &mut Builder<'_>,
    inventory: &Inventory<'_>,
    runs: &Runs,
    analysis: &PushAnalysis,
) -> Result<(), ReportError> {
    if let Some(sentence) = left_out(inventory, PUSH_EVAL) {
        b.paragraph(sentence);
    }
    let eval: Vec<&EvalRun> = runs.push_eval.iter().collect();
    b.paragraph(
        "Every trained policy, greedy, on the same unrestricted scenarios (D = D_max); the \
         Strömbom dog's pushing behaviour on the same scenarios is the reference row. \
         Steps of a failed scenario count at the episode's full length (T_max).",
    );
    b.table(summary_table(
        "push_evaluation",
        "Pushing, evaluation over runs",
        &analysis.summaries,
    ));
    let bars = evaluation_bars(
        "Pushing: evaluation",
        &eval,
        &analysis.summaries,
        "episode length (steps)",
    );
    let key = bars.key().map(|k| format!(" {k}")).unwrap_or_default();
    b.figure(
        &bars,
        "fig5_push_evaluation",
        format!(
            "Pushing, evaluation: bars at the mean over runs, black whiskers the 95% bootstrap \
             interval of that mean, dots one run each. Episode length counts a failed \
             scenario at T_max.{key}"
        ),
    )?;
    b.table(per_run_table(
        "push_evaluation_runs",
        "Pushing, evaluation per run",
        &eval,
    ));
    if !analysis.comparisons.is_empty() {
        b.table(comparison_table(
            "push_comparisons",
            "Pushing: curriculum vs non-curriculum within each variant (over runs), learned vs \
             Strömbom (over scenarios)",
            &analysis.comparisons,
        ));
    }
    Ok(())
}

/// The Fig 3 view (success and steps per group with the spread over runs) of any
/// evaluation; means and intervals are those of the summary table.
pub fn evaluation_bars(
    title: &str,
    eval: &[&EvalRun],
    summaries: &[GroupSummary],
    length_label: &str,
) -> EvaluationBars {
    let mut groups: Vec<Group> = eval.iter().map(|r| r.group.clone()).collect();
    groups.sort();
    groups.dedup();
    let panel = |metric: &crate::evaluation::Metric| -> Vec<GroupBar> {
        groups
            .iter()
            .map(|g| {
                let summary = summaries
                    .iter()
                    .find(|s| &s.group == g && s.metric == metric.key)
                    .map(|s| s.over_runs);
                GroupBar {
                    group: g.clone(),
                    mean: summary.map_or(f64::NAN, |d| d.mean),
                    ci: summary.map_or((f64::NAN, f64::NAN), |d| (d.ci_low, d.ci_high)),
                    runs: crate::evaluation::run_values(eval, g, metric),
                }
            })
            .collect()
    };
    EvaluationBars {
        title: title.to_string(),
        panels: vec![
            (
                "success rate".to_string(),
                "success rate (% of scenarios)".to_string(),
                Some(100.0),
                panel(&SUCCESS),
            ),
            (
                "steps per scenario".to_string(),
                length_label.to_string(),
                None,
                panel(&LENGTH),
            ),
        ],
    }
}
