//! Sub-task 2, mode selection (SPEC §3): training in the main env (Fig 2), the evaluation
//! per env with the Strömbom dog beside the learned policies (Fig 3), and the collect /
//! drive decisions over scenario time (Fig 4).

use super::common::{
    absent, comparison_table, left_out, per_run_table, summary_table, training_row, TRAINING_HEADER,
};
use super::push::evaluation_bars;
use super::Builder;
use crate::contract::{MODE_EVAL, MODE_TRAIN};
use crate::error::ReportError;
use crate::evaluation::{
    comparisons, summarise, GroupComparison, GroupSummary, DECISIONS, LENGTH, LENGTH_SOLVED,
    SUCCESS,
};
use crate::figures::{CurvePanel, DecisionBars, TrainingCurves};
use crate::group::Group;
use crate::input::ReportOptions;
use crate::inventory::Inventory;
use crate::mode_shares::{mode_shares, ModeShares};
use crate::runs::{EvalRun, ModeTrainRun, Runs};
use crate::table::{Table, Value};
use crate::training::{final_tenth_mean, mean_curve, percent};

/// One env's evaluation as statistics.
pub struct EnvAnalysis {
    pub env: String,
    pub summaries: Vec<GroupSummary>,
    pub comparisons: Vec<GroupComparison>,
}

pub struct ModeAnalysis {
    pub envs: Vec<EnvAnalysis>,
    pub shares: Vec<ModeShares>,
}

/// Learned mode policies and the Strömbom dog evaluated in `env`.
pub fn eval_in<'r>(runs: &'r Runs, env: &str) -> Vec<&'r EvalRun> {
    runs.mode_eval
        .iter()
        .chain(&runs.strombom_eval)
        .filter(|r| r.env.as_deref() == Some(env))
        .collect()
}

pub fn analyse(runs: &Runs, options: &ReportOptions) -> ModeAnalysis {
    let envs = runs
        .mode_envs()
        .into_iter()
        .filter(|env| runs.mode_eval.iter().any(|r| r.env.as_deref() == Some(env)))
        .map(|env| {
            let eval = eval_in(runs, &env);
            let summaries = summarise(
                &eval,
                &[SUCCESS, LENGTH, LENGTH_SOLVED, DECISIONS],
                &format!("mode-eval/{env}"),
                options.bootstrap_resamples,
                options.bootstrap_seed,
            )
            .into_iter()
            .filter(|s| s.runs > 0 || s.metric != DECISIONS.key)
            .collect();
            let comparisons = comparisons(&eval, &[SUCCESS, LENGTH, LENGTH_SOLVED]);
            EnvAnalysis {
                env,
                summaries,
                comparisons,
            }
        })
        .collect();
    ModeAnalysis {
        envs,
        shares: mode_shares(&runs.mode_decisions, options.mode_intervals),
    }
}

pub fn write(
    b: &mut Builder<'_>,
    inventory: &Inventory<'_>,
    runs: &Runs,
    analysis: &ModeAnalysis,
) -> Result<(), ReportError> {
    b.heading(2, "Sub-task 2: mode selection (SPEC §3)");
    b.heading(3, "Training");
    match absent(inventory, MODE_TRAIN) {
        Some(sentence) => b.paragraph(sentence),
        None => write_training(b, inventory, &runs.mode_train)?,
    }
    b.heading(3, "Evaluation");
    match absent(inventory, MODE_EVAL) {
        Some(sentence) => b.paragraph(sentence),
        None => write_evaluation(b, inventory, runs, analysis)?,
    }
    Ok(())
}

fn write_training(
    b: &mut Builder<'_>,
    inventory: &Inventory<'_>,
    runs: &[ModeTrainRun],
) -> Result<(), ReportError> {
    if let Some(sentence) = left_out(inventory, MODE_TRAIN) {
        b.paragraph(sentence);
    }
    let mut groups: Vec<Group> = runs.iter().map(|r| r.group.clone()).collect();
    groups.sort();
    groups.dedup();
    let episodes = runs.iter().map(|r| r.main_reward.len()).max().unwrap_or(0);
    let window = b.window(episodes);
    let curves = |pick: fn(&ModeTrainRun) -> Vec<f64>| {
        groups
            .iter()
            .map(|g| {
                let series: Vec<Vec<f64>> =
                    runs.iter().filter(|r| &r.group == g).map(pick).collect();
                mean_curve(g.clone(), &series, window)
            })
            .collect::<Vec<_>>()
    };
    let figure = TrainingCurves {
        x_label: "training episode in the main env".to_string(),
        panels: vec![
            CurvePanel {
                title: "Mode selection: episode reward in the main env".to_string(),
                y_label: "episode reward".to_string(),
                curves: curves(|r| r.main_reward.clone()),
            },
            CurvePanel {
                title: "Mode selection: training success in the main env".to_string(),
                y_label: "success (% of episodes)".to_string(),
                curves: curves(|r| percent(&r.main_success)),
            },
        ],
    };
    b.figure(
        &figure,
        "fig2_mode_training",
        format!(
            "Fig 2 — mode selection, training in the main env (the curriculum's simplified \
             episodes come before episode 1 and are not drawn). Lines are the mean over runs \
             of each run's trailing {window}-episode moving average, bands ± one standard \
             error over runs. (Paper: Fig 2, top panel only.)"
        ),
    )?;
    let mut t = Table::new(
        "mode_training",
        "Mode selection, end of training (per run, then over runs)",
        &TRAINING_HEADER,
    )
    .with_note("Last tenth: the final 10% of a run's main-env training episodes.");
    for g in &groups {
        let members: Vec<&ModeTrainRun> = runs.iter().filter(|r| &r.group == g).collect();
        let values = |f: &dyn Fn(&ModeTrainRun) -> f64| -> Vec<f64> {
            members.iter().map(|r| f(r)).collect()
        };
        let rows = [
            (
                "simplified-env episodes",
                values(&|r| r.simplified_episodes as f64),
            ),
            ("main-env episodes", values(&|r| r.main_reward.len() as f64)),
            (
                "success, last tenth (%)",
                values(&|r| final_tenth_mean(&percent(&r.main_success))),
            ),
            (
                "reward, last tenth",
                values(&|r| final_tenth_mean(&r.main_reward)),
            ),
        ];
        for (metric, v) in rows {
            t.push(training_row(b, "mode-train", g, metric, &v));
        }
    }
    b.table(t);
    Ok(())
}

fn write_evaluation(
    b: &mut Builder<'_>,
    inventory: &Inventory<'_>,
    runs: &Runs,
    analysis: &ModeAnalysis,
) -> Result<(), ReportError> {
    if let Some(sentence) = left_out(inventory, MODE_EVAL) {
        b.paragraph(sentence);
    }
    b.paragraph(
        "Every trained mode policy, greedy, on the same scenarios; the Strömbom dog on the \
         same scenarios of each env beside them. Task time is in low-level steps; a failed \
         scenario counts at the steps it ran. The simplified env holds the curriculum \
         policies as they stood after the simplified episodes.",
    );
    for env in &analysis.envs {
        b.heading(4, &format!("The {} env", env.env));
        let eval = eval_in(runs, &env.env);
        let stem = crate::output::file_stem(&env.env);
        b.table(summary_table(
            &format!("mode_evaluation_{stem}"),
            &format!(
                "Mode selection, evaluation in the {} env, over runs",
                env.env
            ),
            &env.summaries,
        ));
        let (fig_stem, label) = if env.env == "main" {
            ("fig3_mode_evaluation_main".to_string(), "Fig 3 — ")
        } else {
            (format!("fig3_mode_evaluation_{stem}"), "")
        };
        b.figure(
            &evaluation_bars(
                &format!("Mode selection: evaluation in the {} env", env.env),
                &eval,
                &env.summaries,
                "task time (low-level steps)",
            ),
            &fig_stem,
            format!(
                "{label}mode selection, evaluation in the {} env: bars at the mean over runs, \
                 whiskers the 95% bootstrap interval of that mean, dots one run each.",
                env.env
            ),
        )?;
        b.table(per_run_table(
            &format!("mode_evaluation_runs_{stem}"),
            &format!("Mode selection, evaluation in the {} env, per run", env.env),
            &eval,
        ));
        if !env.comparisons.is_empty() {
            b.table(comparison_table(
                &format!("mode_comparisons_{stem}"),
                &format!(
                    "Mode selection, {} env: curriculum vs non-curriculum (over runs), learned \
                     vs Strömbom (over scenarios)",
                    env.env
                ),
                &env.comparisons,
            ));
        }
    }
    write_decisions(b, &analysis.shares)
}

fn write_decisions(b: &mut Builder<'_>, shares: &[ModeShares]) -> Result<(), ReportError> {
    b.heading(4, "Collect and drive over scenario time");
    if shares.is_empty() {
        b.paragraph("No decision was logged.");
        return Ok(());
    }
    let intervals = b.options.mode_intervals;
    b.figure(
        &DecisionBars {
            shares: shares.to_vec(),
        },
        "fig4_mode_decisions",
        format!(
            "Fig 4 — share of collect and drive decisions in {intervals} equal intervals of \
             scenario time (0 to the longest task time of any evaluation episode in that env), \
             in percent of all episodes, so the bars shrink as episodes finish; the black line \
             is the share of episodes still running. (Paper: Fig 4.)"
        ),
    )?;
    let mut t = Table::new(
        "mode_decisions",
        "Collect and drive decisions per interval of scenario time (% of all episodes)",
        &[
            "env",
            "group",
            "interval",
            "from step",
            "to step",
            "collect (%)",
            "drive (%)",
            "running (%)",
            "collect share of decisions (%)",
        ],
    );
    for s in shares {
        for (k, i) in s.intervals.iter().enumerate() {
            let total = i.collect + i.drive;
            t.push(vec![
                Value::text(s.env.clone()),
                Value::text(s.group.label()),
                Value::Count(k + 1),
                Value::Num(i.start),
                Value::Num(i.end),
                Value::Num(i.collect),
                Value::Num(i.drive),
                Value::Num(i.running),
                Value::Num(if total > 0.0 {
                    100.0 * i.collect / total
                } else {
                    f64::NAN
                }),
            ]);
        }
    }
    b.table(t);
    Ok(())
}
