//! Sub-task 2, mode selection (docs/model.md §3): training in the main env (Fig 2), the evaluation
//! per env with the Strömbom dog beside the learned policies (Fig 3), and the collect /
//! drive decisions over scenario time (Fig 4).

use super::common::{
    absent, comparison_table, left_out, per_run_table, summary_table, training_row, TRAINING_HEADER,
};
use super::push::evaluation_bars;
use super::behaviour_claims::{self, Fig4Claims};
use super::ledger::{Claim, TestedClaim};
use super::{paper_claims, Adjusted, Builder, Inputs, Study};
use crate::choices::{choice_stats, ChoiceStats};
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
use crate::runs::{DecisionLog, EvalRun, ModeTrainRun, Runs};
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
    /// Fig 4's shares of the learned groups and the reference selectors.
    pub shares: Vec<ModeShares>,
    /// How the learned selectors' choices run (one-step options, repeats, limits).
    pub choices: Vec<ChoiceStats>,
}

/// Learned mode policies, reference selectors and the Strömbom dog evaluated in `env`.
pub fn eval_in<'r>(runs: &'r Runs, env: &str) -> Vec<&'r EvalRun> {
    runs.mode_eval
        .iter()
        .chain(&runs.selector_eval)
        .chain(&runs.strombom_eval)
        .filter(|r| r.env.as_deref() == Some(env))
        .collect()
}

/// Sub-task 2: mode selection.
pub struct Mode;

impl Study for Mode {
    const NAME: &'static str = "mode";
    /// The inputs (with the shared evaluation), the claims' tests and Fig. 4's claims.
    type Findings<'a> = (&'a Inputs<'a>, Vec<TestedClaim>, Fig4Claims);

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        inputs.mode();
        Ok((
            inputs,
            paper_claims::mode(inputs),
            behaviour_claims::fig4(inputs),
        ))
    }

    fn write(
        b: &mut Builder<'_>,
        (inputs, _, fig4): &Self::Findings<'_>,
    ) -> Result<(), ReportError> {
        write(b, inputs.inventory, inputs.runs, inputs.mode())?;
        behaviour_claims::write_runs(b, fig4);
        Ok(())
    }

    fn claims((_, claims, fig4): &Self::Findings<'_>, family: &Adjusted) -> Vec<Claim> {
        claims
            .iter()
            .chain(&fig4.tested)
            .map(|c| c.row(family))
            .chain(fig4.untested.iter().cloned())
            .collect()
    }
}

/// The mode-selection evaluation per env, Fig 4's shares and the choices (shared through
/// [`Inputs::mode`]).
pub fn evaluation(runs: &Runs, options: &ReportOptions) -> ModeAnalysis {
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
    let logs: Vec<DecisionLog> = runs
        .mode_decisions
        .iter()
        .chain(&runs.selector_decisions)
        .cloned()
        .collect();
    ModeAnalysis {
        envs,
        shares: mode_shares(&logs, options.mode_intervals),
        choices: choice_stats(&runs.mode_decisions),
    }
}

fn write(
    b: &mut Builder<'_>,
    inventory: &Inventory<'_>,
    runs: &Runs,
    analysis: &ModeAnalysis,
) -> Result<(), ReportError> {
    b.heading(2, "Sub-task 2: mode selection (docs/model.md §3)");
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
        "Every trained mode policy on the same scenarios, its modes sampled from the frozen \
         softmax unless its variant says actions=greedy (docs/model.md §3); the reference selectors \
         (one run per push policy) and the Strömbom dog on the same scenarios of each env \
         beside them. Task time is in low-level steps; a failed scenario counts at the \
         steps it ran. The simplified env holds the curriculum policies as they stood after \
         the simplified episodes.",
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
        let bars = evaluation_bars(
            &format!("Mode selection: evaluation in the {} env", env.env),
            &eval,
            &env.summaries,
            "task time (low-level steps)",
        );
        let key = bars.key().map(|k| format!(" {k}")).unwrap_or_default();
        b.figure(
            &bars,
            &fig_stem,
            format!(
                "{label}mode selection, evaluation in the {} env: bars at the mean over runs, \
                 whiskers the 95% bootstrap interval of that mean, dots one run each.{key}",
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
                    "Mode selection, {} env: curriculum vs non-curriculum within each variant \
                     (over runs), learned vs Strömbom (over scenarios)",
                    env.env
                ),
                &env.comparisons,
            ));
        }
    }
    write_decisions(b, &analysis.shares)?;
    write_choices(b, &analysis.choices);
    Ok(())
}

fn write_decisions(b: &mut Builder<'_>, shares: &[ModeShares]) -> Result<(), ReportError> {
    b.heading(4, "Collect and drive over scenario time");
    if shares.is_empty() {
        b.paragraph("No decision was logged.");
        return Ok(());
    }
    let intervals = b.options.mode_intervals;
    let learned: Vec<ModeShares> = shares
        .iter()
        .filter(|s| s.group.is_learned())
        .cloned()
        .collect();
    let drawn = if learned.is_empty() {
        shares.to_vec()
    } else {
        learned
    };
    b.figure(
        &DecisionBars { shares: drawn },
        "fig4_mode_decisions",
        format!(
            "Fig 4 — share of collect and drive decisions in {intervals} equal intervals of \
             scenario time (0 to the longest task time of any evaluation episode in that env), \
             in percent of all episodes, so the bars shrink as episodes finish; the black line \
             is the share of episodes still running; one panel per env and learned group \
             (variants apart), the reference selectors in the table below. (Paper: Fig 4.)"
        ),
    )?;
    let mut t = Table::new(
        "mode_decisions",
        "Collect and drive decisions per interval of scenario time (% of all episodes), \
         learned selectors and reference selectors",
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
            t.push(vec![
                Value::text(s.env.clone()),
                Value::text(s.group.label()),
                Value::Count(k + 1),
                Value::Num(i.start),
                Value::Num(i.end),
                Value::Num(i.collect),
                Value::Num(i.drive),
                Value::Num(i.running),
                Value::Num(i.collect_share()),
            ]);
        }
    }
    b.table(t);
    Ok(())
}

fn percent_or_not_recorded(x: Option<f64>) -> String {
    match x {
        None => "not recorded".to_string(),
        Some(v) if v.is_nan() => "–".to_string(),
        Some(v) => format!("{v:.1} %"),
    }
}

fn count_or_not_recorded(x: Option<usize>) -> String {
    x.map_or("not recorded".to_string(), |v| v.to_string())
}

/// One factual sentence on a group's choices.
fn choices_sentence(c: &ChoiceStats) -> String {
    format!(
        "one-step options (Eq. 4 held at the start) {} of {} options; longest run of \
         identical choices {:.1} decisions per episode on average, {} at most; decisions \
         repeating the previous one {}; failed episodes {}, ended at T_max decisions {}, on \
         the step budget {}",
        percent_or_not_recorded(c.one_step_share),
        c.decisions,
        c.longest_run_mean,
        c.longest_run_max,
        percent_or_not_recorded(Some(c.repeat_share)),
        c.failed,
        count_or_not_recorded(c.failed_by("decisions")),
        count_or_not_recorded(c.failed_by("steps")),
    )
}

/// The variant of the same selector with the other `actions` value.
fn with_actions(g: &Group, actions: &str) -> Group {
    let mut variant = g.variant.without(&["actions"]);
    variant
        .axes
        .push(("actions".to_string(), actions.to_string()));
    variant.axes.sort();
    Group {
        variant,
        ..g.clone()
    }
}

/// "Why greedy fails": one-step options, repeated choices and the limits that ended the
/// failed episodes, per learned variant, greedy beside sampled.
fn write_choices(b: &mut Builder<'_>, choices: &[ChoiceStats]) {
    b.heading(4, "Why greedy fails: one-step options and repeated choices");
    if choices.is_empty() {
        b.paragraph("No decision was logged.");
        return;
    }
    let mut t = Table::new(
        "mode_choices",
        "How the learned selectors' choices run, per env and variant",
        &[
            "env",
            "group",
            "runs",
            "episodes",
            "options",
            "one-step options (%)",
            "longest identical run, mean",
            "longest identical run, max",
            "decisions repeating the previous (%)",
            "failed episodes",
            "failed: T_max decisions",
            "failed: step budget",
        ],
    )
    .with_note(
        "A one-step option is one whose Eq. 4 already held when it started \
         (`held_at_start`); the longest identical run is counted per episode over its \
         consecutive choices; the last two columns count failed episodes by the limit that \
         ended them (`ended_by`). Empty where the tables do not record the column.",
    );
    let optional = |x: Option<f64>| Value::Num(x.unwrap_or(f64::NAN));
    for c in choices {
        t.push(vec![
            Value::text(c.env.clone()),
            Value::text(c.group.label()),
            Value::Count(c.runs),
            Value::Count(c.episodes),
            Value::Count(c.decisions),
            optional(c.one_step_share),
            Value::Num(c.longest_run_mean),
            Value::Count(c.longest_run_max),
            Value::Num(c.repeat_share),
            Value::Count(c.failed),
            optional(c.failed_by("decisions").map(|n| n as f64)),
            optional(c.failed_by("steps").map(|n| n as f64)),
        ]);
    }
    b.table(t);
    let find = |env: &str, g: &Group| choices.iter().find(|c| c.env == env && &c.group == g);
    let mut sentences = Vec::new();
    for c in choices {
        let actions = c.group.variant.get_or_default("actions");
        let partner = match actions {
            Some("greedy") => find(&c.env, &with_actions(&c.group, "sample")),
            Some("sample") => find(&c.env, &with_actions(&c.group, "greedy")),
            _ => None,
        };
        match (actions, partner) {
            // Said with its greedy partner.
            (Some("sample"), Some(_)) => {}
            (Some("greedy"), Some(sample)) => sentences.push(format!(
                "{} env, {}: greedy, {}; sampled ({}), {}.",
                c.env,
                c.group.label(),
                choices_sentence(c),
                sample.group.label(),
                choices_sentence(sample)
            )),
            _ => sentences.push(format!(
                "{} env, {}: {}.",
                c.env,
                c.group.label(),
                choices_sentence(c)
            )),
        }
    }
    b.bullets(sentences);
}
