//! The ledger rows of the push and mode-selection studies: the paper's numbers (docs/model.md §7,
//! [`crate::paper`]) and its comparisons of curriculum with non-curriculum, each tested
//! run by run and registered in the report's family while the studies analyse.

use super::ledger::{ClaimVerdict, TestedClaim};
use super::mode::eval_in;
use super::paper::Role;
use super::push::DEFAULT_PUSH_EVAL_STAGE;
use super::Inputs;
use crate::evaluation::{run_values, Metric, SUCCESS};
use crate::group::{Group, Who};
use crate::imputation::{capped_runs, TIME_CAPPED};
use crate::paper;
use crate::run_level::{against_number, between_learned};
use crate::runs::EvalRun;
use crate::stats::Verdict;

/// A published level met: equivalent, or better than it.
fn at_least(v: Verdict) -> ClaimVerdict {
    match v {
        Verdict::Better | Verdict::Equivalent => ClaimVerdict::Reproduced,
        Verdict::Worse => ClaimVerdict::NotReproduced,
        _ => ClaimVerdict::Inconclusive,
    }
}

/// A published number met: equivalent within the margin.
pub fn matches(v: Verdict) -> ClaimVerdict {
    match v {
        Verdict::Equivalent => ClaimVerdict::Reproduced,
        Verdict::Better | Verdict::Worse => ClaimVerdict::NotReproduced,
        _ => ClaimVerdict::Inconclusive,
    }
}

/// Curriculum (A) better than non-curriculum (B).
fn curriculum_better(v: Verdict) -> ClaimVerdict {
    match v {
        Verdict::Better => ClaimVerdict::Reproduced,
        Verdict::Worse | Verdict::Equivalent => ClaimVerdict::Opposite,
        _ => ClaimVerdict::Inconclusive,
    }
}

/// Curriculum (A) no better than non-curriculum (B): equivalent, or worse.
fn curriculum_no_help(v: Verdict) -> ClaimVerdict {
    match v {
        Verdict::Equivalent | Verdict::Worse => ClaimVerdict::Reproduced,
        Verdict::Better => ClaimVerdict::Opposite,
        _ => ClaimVerdict::Inconclusive,
    }
}

fn of<'r>(runs: &[&'r EvalRun], who: Who) -> Vec<&'r EvalRun> {
    runs.iter()
        .copied()
        .filter(|r| r.group.who == who)
        .collect()
}

/// The distinct groups of `runs`, in their order.
fn groups_of<'r>(runs: &[&'r EvalRun]) -> Vec<&'r Group> {
    let mut groups: Vec<&Group> = runs.iter().map(|r| &r.group).collect();
    groups.sort();
    groups.dedup();
    groups
}

/// One row per group of `runs` (a variant of the experiment is a claim of its own: runs of
/// different variants are never pooled).
fn number_claim(
    inputs: &Inputs<'_>,
    claim: &'static str,
    number: paper::PaperNumber,
    runs: &[&EvalRun],
    metric: Metric,
    source: &'static str,
    reading: fn(Verdict) -> ClaimVerdict,
) -> Vec<TestedClaim> {
    let mut out = Vec::new();
    for group in groups_of(runs) {
        let values = run_values(runs, group, &metric);
        if values.is_empty() {
            continue;
        }
        let result = against_number(&values, number.mean, &metric);
        out.push(TestedClaim {
            claim,
            section: number.source,
            label: metric.label,
            better: metric.better,
            tested: inputs.family.register(&result),
            result,
            sides: (group.label(), "the paper's".to_string()),
            source,
            reading,
            // The push claims rest on push tables, over Eq. 2's one sheep everywhere.
            herding: !source.starts_with("push_"),
        });
    }
    out
}

/// One row per group of `a`, against the runs of `b` of the same variant and world (the
/// variants of an experiment are compared within themselves, never pooled).
fn learned_claim(
    inputs: &Inputs<'_>,
    claim: &'static str,
    section: &'static str,
    (a, b): (&[&EvalRun], &[&EvalRun]),
    metric: Metric,
    source: &'static str,
    reading: fn(Verdict) -> ClaimVerdict,
) -> Vec<TestedClaim> {
    let mut out = Vec::new();
    for group in groups_of(a) {
        let same = |r: &&&EvalRun| r.group.variant == group.variant && r.group.world == group.world;
        let a_v: Vec<&EvalRun> = a.iter().filter(|r| r.group == *group).copied().collect();
        let b_v: Vec<&EvalRun> = b.iter().filter(same).copied().collect();
        let Some(gb) = b_v.first().map(|r| r.group.label()) else {
            continue;
        };
        let Some(result) = between_learned(&a_v, &b_v, &metric) else {
            continue;
        };
        out.push(TestedClaim {
            claim,
            section,
            label: metric.label,
            better: metric.better,
            tested: inputs.family.register(&result),
            result,
            sides: (group.label(), gb),
            source,
            reading,
            // The push claims rest on push tables, over Eq. 2's one sheep everywhere.
            herding: !source.starts_with("push_"),
        });
    }
    out
}

/// The push study's claims: the curriculum's success level, and the non-curriculum agent
/// that "could not learn".
pub fn push(inputs: &Inputs<'_>) -> Vec<TestedClaim> {
    let eval: Vec<&EvalRun> = inputs
        .runs
        .push_eval
        .iter()
        .filter(|r| r.group.is_learned() && r.settings.stage == DEFAULT_PUSH_EVAL_STAGE)
        .collect();
    let (c, n) = (of(&eval, Who::Curriculum), of(&eval, Who::NonCurriculum));
    let mut out = Vec::new();
    out.extend(number_claim(
        inputs,
        "success of 91.3% (SD 4.8) in the push evaluation with the curriculum",
        paper::PUSH_CURRICULUM_SUCCESS,
        &c,
        SUCCESS,
        "push_evaluation",
        at_least,
    ));
    out.extend(learned_claim(
        inputs,
        "without the curriculum the agent could not learn to push",
        "§6.1.1",
        (&c, &n),
        SUCCESS,
        "push_comparisons",
        curriculum_better,
    ));
    out
}

/// The mode-selection study's claims, on the faithful variant in the main env: the two
/// success rates, the task time, and that the curriculum does not help.
pub fn mode(inputs: &Inputs<'_>) -> Vec<TestedClaim> {
    let main: Vec<EvalRun> = capped_runs(inputs.experiment, &eval_in(inputs.runs, "main"));
    let faithful: Vec<&EvalRun> = main
        .iter()
        .filter(|r| r.group.is_learned() && Role::of(&r.group) == Some(Role::Faithful))
        .collect();
    let (c, n) = (
        of(&faithful, Who::Curriculum),
        of(&faithful, Who::NonCurriculum),
    );
    let mut out = Vec::new();
    for (runs, number, claim) in [
        (
            &c,
            paper::MODE_CURRICULUM_SUCCESS,
            "mode selection with the curriculum succeeds in 94.7% (SD 4.04)",
        ),
        (
            &n,
            paper::MODE_NON_CURRICULUM_SUCCESS,
            "mode selection without the curriculum succeeds in 95.9% (SD 2.12)",
        ),
    ] {
        out.extend(number_claim(
            inputs,
            claim,
            number,
            runs,
            SUCCESS,
            "mode_evaluation_main",
            matches,
        ));
    }
    out.extend(number_claim(
        inputs,
        "task time of 1,710 steps (SD 581) with the curriculum",
        paper::MODE_CURRICULUM_TASK_TIME,
        &c,
        TIME_CAPPED,
        "mode_evaluation_main",
        matches,
    ));
    out.extend(learned_claim(
        inputs,
        "the curriculum does not help mode selection (non-curriculum slightly faster)",
        "§6.2.2",
        (&c, &n),
        TIME_CAPPED,
        "mode_evaluation_main",
        curriculum_no_help,
    ));
    out
}
