//! The learned mode selector against the reference selectors (`drive-only`,
//! `collect-only`, `uniform`, docs/model.md §3) and the Strömbom dog in the main env: every policy
//! met the same scenarios, so each learned run's mean is set against the reference's mean
//! (over its runs, the three push policies of a selector) on the same scenarios, a
//! run-level paired test ([`crate::run_level`]); task time with a failure at the full step
//! budget ([`crate::imputation`]). Then the plain verdicts by the report's rule, the summary
//! rows of every selector, and how much of the improved variant's gain is the drive offset
//! and how much mode selection.

use std::collections::BTreeMap;

use super::common::absent;
use super::mode::{eval_in, ModeAnalysis};
use super::{Builder, Inputs, Study};
use crate::error::ReportError;
use crate::contract::{MODE_EVAL, SELECTOR_EVAL};
use super::family::Tested;
use super::ledger::{Claim, ClaimVerdict, TestedClaim};
use super::Adjusted;
use crate::evaluation::{groups, scenario_means, Metric, LENGTH, LENGTH_SOLVED, SUCCESS};
use crate::imputation::{capped_runs, TIME_CAPPED};
use crate::run_level::{against_reference, RunLevel};
use crate::group::{same_value, Group, Who};
use crate::inventory::Inventory;
use crate::runs::EvalRun;
use crate::stats::Verdict;
use crate::table::{Table, Value};

/// A learned group's drive offset (0 when the variant has none).
fn offset(g: &Group) -> f64 {
    g.variant
        .get_or_default("options.drive_offset")
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.0)
}

/// One run-level comparison of a learned group with a reference on one metric.
pub struct Paired {
    pub learned: Group,
    pub reference: Group,
    pub metric: Metric,
    pub result: RunLevel,
    pub tested: Tested,
}

/// The learned groups of the main env, by drive offset, then actions, then condition.
fn learned_groups(main: &[&EvalRun]) -> Vec<Group> {
    let mut learned: Vec<Group> = groups(main)
        .into_iter()
        .filter(|g| matches!(g.who, Who::Curriculum | Who::NonCurriculum))
        .collect();
    learned.sort_by(|a, b| {
        offset(a)
            .total_cmp(&offset(b))
            .then_with(|| {
                a.variant
                    .get_or_default("actions")
                    .cmp(&b.variant.get_or_default("actions"))
            })
            .then_with(|| a.cmp(b))
    });
    learned
}

/// Every learned group against every reference of a compatible variant, on success and
/// task time (`main`: the main env's runs, each failure at the step budget), each
/// registered in the report's family of tests.
fn paired_comparisons(main: &[&EvalRun], family: &super::Family) -> Vec<Paired> {
    let present = groups(main);
    let references: Vec<&Group> = present
        .iter()
        .filter(|g| matches!(g.who, Who::Selector(_) | Who::Strombom))
        .collect();
    let of = |g: &Group| -> Vec<&EvalRun> {
        main.iter().copied().filter(|r| &r.group == g).collect()
    };
    let mut out = Vec::new();
    for learned in learned_groups(main) {
        for reference in references.iter().filter(|r| learned.meets(r)) {
            for metric in [SUCCESS, TIME_CAPPED] {
                let Some(result) = against_reference(&of(&learned), &of(reference), &metric)
                else {
                    continue;
                };
                out.push(Paired {
                    learned: learned.clone(),
                    reference: (*reference).clone(),
                    metric,
                    tested: family.register(&result),
                    result,
                });
            }
        }
    }
    out
}

/// The learned selectors against the reference selectors and the Strömbom dog.
pub struct Selectors;

/// The main env's evaluations, its learned groups and their paired comparisons.
pub struct SelectorFindings<'a> {
    inventory: &'a Inventory<'a>,
    mode: &'a ModeAnalysis,
    /// The main env's runs, each failure at the step budget.
    main: Vec<EvalRun>,
    learned: Vec<Group>,
    paired: Vec<Paired>,
}

impl Study for Selectors {
    const NAME: &'static str = "selectors";
    type Findings<'a> = SelectorFindings<'a>;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        let main = capped_runs(inputs.experiment, &eval_in(inputs.runs, "main"));
        let refs: Vec<&EvalRun> = main.iter().collect();
        let learned = learned_groups(&refs);
        let paired = if learned.is_empty() {
            Vec::new()
        } else {
            paired_comparisons(&refs, &inputs.family)
        };
        Ok(SelectorFindings {
            inventory: inputs.inventory,
            mode: inputs.mode(),
            main,
            learned,
            paired,
        })
    }

    fn write(b: &mut Builder<'_>, findings: &Self::Findings<'_>) -> Result<(), ReportError> {
        write(b, findings);
        Ok(())
    }

    fn claims(findings: &Self::Findings<'_>, family: &Adjusted) -> Vec<Claim> {
        adaptation_claims(findings, family)
    }
}

/// The sheep model every one of `group`'s main-env runs ran over, if they agree.
fn sheep_model<'a>(main: &'a [EvalRun], group: &Group) -> Option<&'a str> {
    let mut models = main
        .iter()
        .filter(|r| &r.group == group)
        .map(|r| r.settings.sheep_model.as_deref().unwrap_or("eq2"));
    let first = models.next()?;
    models.all(|m| m == first).then_some(first)
}

/// "Learning-based algorithms are preferred due to their ability to adapt to changes in the
/// task" (§1), where the task did change: over another sheep model than the paper's
/// (`sheep.model`), each learned group trained there against the Strömbom dog (a fixed
/// rule) over the same sheep and scenarios, success by the report's rule. Better reads as reproduced, worse as
/// the opposite, an equivalence as not reproduced (no advantage from learning).
fn adaptation_claims(f: &SelectorFindings<'_>, family: &Adjusted) -> Vec<Claim> {
    let reading = |v: Verdict| match v {
        Verdict::Better => ClaimVerdict::Reproduced,
        Verdict::Worse => ClaimVerdict::Opposite,
        Verdict::Equivalent => ClaimVerdict::NotReproduced,
        _ => ClaimVerdict::Inconclusive,
    };
    f.paired
        .iter()
        .filter(|p| p.reference.who == Who::Strombom && p.metric.key == SUCCESS.key)
        .filter_map(|p| {
            // Both sides over the same other model: a learned dog over Strömbom's agents
            // set against a dog over Eq. 2 sheep would say nothing of a changed task.
            let model = sheep_model(&f.main, &p.learned).filter(|m| *m != "eq2")?;
            if sheep_model(&f.main, &p.reference) != Some(model) {
                return None;
            }
            Some(
                TestedClaim {
                    claim: "learning-based algorithms are preferred due to their ability to \
                            adapt to changes in the task",
                    section: "§1",
                    label: p.metric.label,
                    better: p.metric.better,
                    result: p.result,
                    tested: p.tested,
                    sides: (
                        format!("{}, trained over sheep.model = {model}", p.learned.label()),
                        "the Strömbom dog's (a fixed rule, not trained)".to_string(),
                    ),
                    source: "selector_paired",
                    reading,
                    herding: false,
                }
                .row(family),
            )
        })
        .collect()
}

fn write(b: &mut Builder<'_>, f: &SelectorFindings<'_>) {
    let SelectorFindings {
        inventory,
        mode,
        main,
        learned,
        paired,
    } = f;
    if !inventory.has_run(MODE_EVAL) && !inventory.has_run(SELECTOR_EVAL) {
        return;
    }
    b.heading(
        2,
        "Learned selectors against the reference selectors and the Strömbom dog (docs/model.md §3)",
    );
    if let Some(sentence) = absent(inventory, SELECTOR_EVAL) {
        b.paragraph(format!(
            "{sentence} The learned selectors are paired with the Strömbom dog only."
        ));
    }
    if learned.is_empty() {
        b.paragraph("No learned selector was evaluated in the main env.");
        return;
    }
    write_summary(b, mode);
    if paired.is_empty() {
        b.paragraph("No reference shares scenarios with a learned selector in the main env.");
        return;
    }
    write_paired(b, paired);
    write_verdicts(b, paired, learned);
    write_offset_gain(b, &main.iter().collect::<Vec<_>>());
    b.paragraph(
        "The collect share per fifth of scenario time of every selector, the reference \
         selectors included, is in the table of collect and drive decisions above \
         (`tables/mode_decisions.csv`).",
    );
}

fn write_summary(b: &mut Builder<'_>, mode: &ModeAnalysis) {
    let Some(main) = mode.envs.iter().find(|e| e.env == "main") else {
        return;
    };
    let mut t = Table::new(
        "selector_summary",
        "Every selector in the main env: success and task time, mean over runs",
        &[
            "group",
            "runs",
            "success (%)",
            "task time, solved (steps)",
            "task time, all (steps)",
        ],
    )
    .with_note(
        "A reference selector's runs are its push policies (three, those the learned \
         selectors were trained with); the Strömbom dog is one run.",
    );
    let mut present: Vec<&Group> = main.summaries.iter().map(|s| &s.group).collect();
    present.dedup();
    for g in present {
        let get = |metric: &str| {
            main.summaries
                .iter()
                .find(|s| &s.group == g && s.metric == metric)
        };
        let runs = get(SUCCESS.key).map_or(0, |s| s.runs);
        let mean = |metric: &str| get(metric).map_or(f64::NAN, |s| s.over_runs.mean);
        t.push(vec![
            Value::text(g.label()),
            Value::Count(runs),
            Value::Num(mean(SUCCESS.key)),
            Value::Num(mean(LENGTH_SOLVED.key)),
            Value::Num(mean(LENGTH.key)),
        ]);
    }
    b.table(t);
}

fn write_paired(b: &mut Builder<'_>, paired: &[Paired]) {
    let mut t = Table::new(
        "selector_paired",
        "Learned selectors against each reference, run by run on the main-env scenarios",
        &[
            "learned",
            "reference",
            "metric",
            "runs",
            "scenarios",
            "mean learned",
            "mean reference",
            "mean difference (learned − reference)",
            "95% CI low",
            "95% CI high",
            "t",
            "df",
            "p",
            "Holm p",
            "equivalence margin ±",
            "TOST Holm p",
            "verdict",
        ],
    )
    .with_note(
        "The unit is the learned group's training run: each run's mean over the scenarios, \
         against the reference's mean over the same scenarios (over its runs: a selector's \
         three push policies); success in percent, task time in steps with a failure at the \
         full step budget T_max·τ_max. Paired t-test over runs (two-sided) with its 95% t \
         interval; Holm p: adjusted over the report's family of tests; TOST: the two \
         one-sided tests of equivalence within ± the margin. Verdicts by the rule in Methods.",
    );
    for p in paired {
        let r = &p.result;
        t.push(vec![
            Value::text(p.learned.label()),
            Value::text(p.reference.label()),
            Value::text(p.metric.label),
            Value::Count(r.units),
            Value::Count(r.scenarios),
            Value::Num(r.mean_a),
            Value::Num(r.mean_b),
            Value::Num(r.test.mean_difference),
            Value::Num(r.test.ci.0),
            Value::Num(r.test.ci.1),
            Value::Num(r.test.t),
            Value::Num(r.test.df),
            Value::P(r.test.p),
            Value::P(b.family.p(p.tested)),
            Value::Num(r.margin),
            Value::P(b.family.tost_p(p.tested)),
            Value::text(verdict(b, p).word()),
        ]);
    }
    b.table(t);
}

fn verdict(b: &Builder<'_>, p: &Paired) -> Verdict {
    b.family.verdict(&p.result, p.tested, p.metric.better)
}

/// `better (mean difference −2.0 points, 95% CI −3.1 to −0.9, Holm p = 0.012)`.
fn verdict_phrase(b: &Builder<'_>, p: &Paired) -> String {
    let r = &p.result;
    let word = verdict(b, p).word();
    let adjusted = b.family.p(p.tested);
    let unit = if p.metric.key == SUCCESS.key {
        "points"
    } else {
        "steps"
    };
    let num = |x: f64| Value::Num(x).display();
    let shown = Value::P(adjusted).display();
    let p = match shown.strip_prefix('<') {
        Some(bound) => format!("p < {bound}"),
        None => format!("p = {shown}"),
    };
    let tested = if adjusted.is_nan() {
        String::new()
    } else {
        format!(", Holm {p}")
    };
    format!(
        "{word} (mean difference {} {unit}, 95% CI {} to {}{tested})",
        num(r.test.mean_difference),
        num(r.test.ci.0),
        num(r.test.ci.1),
    )
}

fn write_verdicts(b: &mut Builder<'_>, paired: &[Paired], learned: &[Group]) {
    let mut sentences = Vec::new();
    for g in learned {
        let against = |is_reference: &dyn Fn(&Group) -> bool, name: &str| -> String {
            let of = |metric: &str| {
                paired.iter().find(|p| {
                    &p.learned == g && is_reference(&p.reference) && p.metric.key == metric
                })
            };
            match (of(SUCCESS.key), of(TIME_CAPPED.key)) {
                (Some(s), Some(t)) => format!(
                    "against {name} ({}): success {}; task time {}",
                    s.reference.label(),
                    verdict_phrase(b, s),
                    verdict_phrase(b, t)
                ),
                _ => format!("against {name}: not in this experiment"),
            }
        };
        let drive_only = against(
            &|r: &Group| r.who == Who::Selector("drive-only".into()),
            "drive-only",
        );
        let strombom = against(&|r: &Group| r.who == Who::Strombom, "the Strömbom dog");
        sentences.push(format!("{}: {drive_only}; {strombom}.", g.label()));
    }
    b.paragraph(
        "Plainly, per learned selector, by the report's rule (Methods: better or worse only \
         when the Holm-adjusted p of the run-level test is below 0.05 and the 95% interval \
         excludes 0; equivalent only from the equivalence test; fewer than 5 runs: no test):",
    );
    b.bullets(sentences);
}

/// The improved variant's gain over the faithful one, split into the drive offset's part
/// (drive-only at k vs drive-only at 0) and mode selection's (learned at k vs drive-only
/// at k); the identity gain = offset + selection at k − selection at 0 holds exactly.
fn write_offset_gain(b: &mut Builder<'_>, main: &[&EvalRun]) {
    let present = groups(main);
    let drive_only = |g: &Group| {
        present
            .iter()
            .find(|r| r.who == Who::Selector("drive-only".into()) && g.meets(r))
            .cloned()
    };
    let mut t = Table::new(
        "selector_offset_gain",
        "The improved variant (drive offset k > 0): the offset's part and mode selection's",
        &[
            "learned at k",
            "learned at 0",
            "metric",
            "scenarios",
            "learned at 0",
            "learned at k",
            "drive-only at 0",
            "drive-only at k",
            "gain (learned k − learned 0)",
            "offset (drive-only k − drive-only 0)",
            "mode selection at k (learned k − drive-only k)",
            "mode selection at 0 (learned 0 − drive-only 0)",
        ],
    )
    .with_note(
        "Means over the scenarios all four share, of the per-scenario means over runs. \
         gain = offset + mode selection at k − mode selection at 0.",
    );
    let mut sentences = Vec::new();
    for lk in learned_groups(main)
        .into_iter()
        .filter(|g| offset(g) != 0.0)
    {
        let rest = lk.variant.without(&["options.drive_offset"]);
        let Some(l0) = present.iter().find(|g| {
            g.who == lk.who
                && g.variant.without(&["options.drive_offset"]) == rest
                && same_value(
                    g.variant
                        .get_or_default("options.drive_offset")
                        .unwrap_or("0"),
                    "0",
                )
        }) else {
            continue;
        };
        let (Some(dk), Some(d0)) = (drive_only(&lk), drive_only(l0)) else {
            continue;
        };
        for metric in [SUCCESS, TIME_CAPPED] {
            let means: Vec<BTreeMap<u64, f64>> = [l0, &lk, &d0, &dk]
                .iter()
                .map(|g| scenario_means(main, g, &metric))
                .collect();
            let common: Vec<u64> = means[0]
                .keys()
                .filter(|s| means[1..].iter().all(|m| m.contains_key(s)))
                .copied()
                .collect();
            if common.is_empty() {
                continue;
            }
            let avg = |m: &BTreeMap<u64, f64>| {
                common.iter().map(|s| m[s]).sum::<f64>() / common.len() as f64
            };
            let [a0, ak, x0, xk] = [0, 1, 2, 3].map(|i| avg(&means[i]));
            let (gain, off, sel_k, sel_0) = (ak - a0, xk - x0, ak - xk, a0 - x0);
            t.push(vec![
                Value::text(lk.label()),
                Value::text(l0.label()),
                Value::text(metric.label),
                Value::Count(common.len()),
                Value::Num(a0),
                Value::Num(ak),
                Value::Num(x0),
                Value::Num(xk),
                Value::Num(gain),
                Value::Num(off),
                Value::Num(sel_k),
                Value::Num(sel_0),
            ]);
            let unit = if metric.key == SUCCESS.key {
                "points of success"
            } else {
                "steps of task time"
            };
            let n = |x: f64| Value::Num(x).display();
            sentences.push(format!(
                "{} against {}: {} {unit}; the offset alone (drive-only at k against 0) \
                 accounts for {}, mode selection at k (learned against drive-only) for {}, \
                 against {} at offset 0.",
                lk.label(),
                l0.label(),
                n(gain),
                n(off),
                n(sel_k),
                n(sel_0)
            ));
        }
    }
    if t.rows.is_empty() {
        return;
    }
    b.table(t);
    b.bullets(sentences);
}
