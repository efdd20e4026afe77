//! The Strömbom dog (docs/model.md §5) on its own, and the learned policies against it: run by run
//! (each learned run's mean against the dog's on the same scenarios, the verdicts by the
//! report's rule), and scenario by scenario as a description (the figure, which is faster).

use std::collections::BTreeMap;

use super::family::Tested;
use super::{Builder, Inputs, Study};
use crate::contract::STROMBOM_EVAL;
use crate::evaluation::{Metric, SUCCESS};
use crate::imputation::{capped_runs, TIME_CAPPED};
use crate::run_level::{against_reference, RunLevel};
use crate::error::ReportError;
use crate::figures::{PairedPanel, PairedScatter};
use crate::group::{Group, Who};
use crate::inventory::Inventory;
use crate::runs::{EvalRun, Runs};
use crate::table::{Table, Value};

/// The Strömbom dog and the learned policies against it.
pub struct Strombom;

/// A learned group against the Strömbom dog of its variant, run by run, on one metric.
pub struct AgainstDog {
    evaluation: String,
    learned: Group,
    metric: Metric,
    result: RunLevel,
    tested: Tested,
}

impl Study for Strombom {
    const NAME: &'static str = "strombom";
    type Findings<'a> = (&'a Inputs<'a>, Vec<AgainstDog>);

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        Ok((inputs, against_dog(inputs)))
    }

    fn write(
        b: &mut Builder<'_>,
        (inputs, tests): &Self::Findings<'_>,
    ) -> Result<(), ReportError> {
        write(b, inputs.inventory, inputs.runs, tests)
    }
}

/// Every learned group of the push evaluation and of each mode env against the Strömbom
/// runs it meets, on success and task time (a failure at the full step budget), registered
/// in the report's family.
fn against_dog(inputs: &Inputs<'_>) -> Vec<AgainstDog> {
    let runs = inputs.runs;
    let mut sets: Vec<(String, Vec<&EvalRun>, Vec<&EvalRun>)> = vec![(
        "push (one sheep)".to_string(),
        runs.push_eval.iter().filter(|r| r.group.is_learned()).collect(),
        runs.push_eval
            .iter()
            .filter(|r| r.group.who == Who::Strombom)
            .collect(),
    )];
    for env in runs.mode_envs() {
        let in_env = |r: &&EvalRun| r.env.as_deref() == Some(env.as_str());
        sets.push((
            format!("herding, {env} env"),
            runs.mode_eval.iter().filter(in_env).collect(),
            runs.strombom_eval.iter().filter(in_env).collect(),
        ));
    }
    let mut out = Vec::new();
    for (evaluation, learned, dog) in sets {
        let (learned, dog) = (
            capped_runs(inputs.experiment, &learned),
            capped_runs(inputs.experiment, &dog),
        );
        for g in crate::evaluation::groups(&learned.iter().collect::<Vec<_>>()) {
            let members: Vec<&EvalRun> = learned.iter().filter(|r| r.group == g).collect();
            let reference: Vec<&EvalRun> = dog.iter().filter(|r| g.meets(&r.group)).collect();
            if reference.is_empty() {
                continue;
            }
            for metric in [SUCCESS, TIME_CAPPED] {
                if let Some(result) = against_reference(&members, &reference, &metric) {
                    out.push(AgainstDog {
                        evaluation: evaluation.clone(),
                        learned: g.clone(),
                        metric,
                        tested: inputs.family.register(&result),
                        result,
                    });
                }
            }
        }
    }
    out
}

fn write_run_level(b: &mut Builder<'_>, tests: &[AgainstDog]) {
    if tests.is_empty() {
        return;
    }
    let mut t = Table::new(
        "strombom_run_level",
        "Learned policies against the Strömbom dog, run by run",
        &[
            "evaluation",
            "learned group",
            "metric",
            "runs",
            "scenarios",
            "mean learned",
            "mean Strömbom",
            "mean difference",
            "95% CI low",
            "95% CI high",
            "p",
            "Holm p",
            "equivalence margin ±",
            "TOST Holm p",
            "verdict",
        ],
    )
    .with_note(
        "The unit is the learned group's training run: each run's mean over the shared \
         scenarios against the Strömbom dog's mean over the same scenarios; paired t-test \
         over runs with its 95% t interval; task time with a failure at the full step \
         budget. Verdicts by the rule in Methods; the scenario-level comparisons elsewhere \
         are descriptive.",
    );
    for d in tests {
        let r = &d.result;
        t.push(vec![
            Value::text(d.evaluation.clone()),
            Value::text(d.learned.label()),
            Value::text(d.metric.label),
            Value::Count(r.units),
            Value::Count(r.scenarios),
            Value::Num(r.mean_a),
            Value::Num(r.mean_b),
            Value::Num(r.test.mean_difference),
            Value::Num(r.test.ci.0),
            Value::Num(r.test.ci.1),
            Value::P(r.test.p),
            Value::P(b.family.p(d.tested)),
            Value::Num(r.margin),
            Value::P(b.family.tost_p(d.tested)),
            Value::text(
                b.family
                    .verdict(r, d.tested, d.metric.better)
                    .word(),
            ),
        ]);
    }
    b.table(t);
}

fn write(
    b: &mut Builder<'_>,
    inventory: &Inventory<'_>,
    runs: &Runs,
    tests: &[AgainstDog],
) -> Result<(), ReportError> {
    b.heading(
        2,
        "The Strömbom dog and the learned policies against it (docs/model.md §5)",
    );
    let push_reference: Vec<&EvalRun> = runs
        .push_eval
        .iter()
        .filter(|r| r.group.who == Who::Strombom)
        .collect();
    if runs.strombom_eval.is_empty() && push_reference.is_empty() {
        let sentence = super::common::absent(inventory, STROMBOM_EVAL).unwrap_or_default();
        b.paragraph(format!(
            "{sentence} No Strömbom reference row in the push evaluation either."
        ));
        return Ok(());
    }
    let mut t = Table::new(
        "strombom",
        "The Strömbom dog on the shared evaluation scenarios",
        &[
            "evaluation",
            "cells",
            "scenarios",
            "success (%)",
            "steps, all",
            "steps, solved",
        ],
    );
    let mut row = |name: String, members: &[&EvalRun]| {
        let success: Vec<bool> = members.iter().flat_map(|r| r.success.clone()).collect();
        let length: Vec<f64> = members.iter().flat_map(|r| r.length.clone()).collect();
        let pooled = EvalRun {
            cell_id: String::new(),
            group: Group::STROMBOM,
            settings: Default::default(),
            env: None,
            scenario: Vec::new(),
            success,
            length,
            decisions: None,
            ended_by: None,
            initial_clusters: None,
            push_policy: None,
        };
        t.push(vec![
            Value::text(name),
            Value::Count(members.len()),
            Value::Count(pooled.success.len()),
            Value::Num(pooled.success_rate()),
            Value::Num(pooled.mean_length()),
            Value::Num(pooled.mean_length_solved()),
        ]);
    };
    let named = |what: String, g: &Group| {
        if g.variant.is_empty() {
            what
        } else {
            format!("{what} · {}", g.variant.label())
        }
    };
    for g in crate::evaluation::groups(&push_reference) {
        let members: Vec<&EvalRun> = push_reference
            .iter()
            .copied()
            .filter(|r| r.group == g)
            .collect();
        row(named("push (one sheep)".to_string(), &g), &members);
    }
    for env in runs.mode_envs() {
        let in_env: Vec<&EvalRun> = runs
            .strombom_eval
            .iter()
            .filter(|r| r.env.as_deref() == Some(env.as_str()))
            .collect();
        for g in crate::evaluation::groups(&in_env) {
            let members: Vec<&EvalRun> = in_env.iter().copied().filter(|r| r.group == g).collect();
            row(named(format!("herding, {env} env"), &g), &members);
        }
    }
    b.table(t);
    write_run_level(b, tests);

    let mut panels = Vec::new();
    let push_learned: Vec<&EvalRun> = runs
        .push_eval
        .iter()
        .filter(|r| r.group.is_learned())
        .collect();
    if !push_reference.is_empty() && !push_learned.is_empty() {
        panels.extend(by_variant(
            "pushing: episode length",
            "push",
            paired(&push_learned, &push_reference),
        ));
    }
    for env in runs.mode_envs() {
        let reference: Vec<&EvalRun> = runs
            .strombom_eval
            .iter()
            .filter(|r| r.env.as_deref() == Some(env.as_str()))
            .collect();
        let learned: Vec<&EvalRun> = runs
            .mode_eval
            .iter()
            .filter(|r| r.env.as_deref() == Some(env.as_str()))
            .collect();
        if !reference.is_empty() && !learned.is_empty() {
            panels.extend(by_variant(
                &format!("mode selection, {env} env: task time"),
                &format!("mode, {env} env"),
                paired(&learned, &reference),
            ));
        }
    }
    if panels.is_empty() {
        b.paragraph("No learned evaluation shares scenarios with a Strömbom evaluation yet.");
        return Ok(());
    }
    let mut counts = Table::new(
        "strombom_paired",
        "Scenario by scenario: which is faster",
        &[
            "panel",
            "learned group",
            "scenarios paired",
            "learned faster (%)",
            "equal (%)",
            "Strömbom faster (%)",
        ],
    )
    .with_note(
        "Per scenario, the learned group's mean steps over its runs against the Strömbom \
         dog's of the same Table 1 reading; failed scenarios count at the steps they ran.",
    );
    for panel in &panels {
        let mut groups: Vec<Group> = panel.points.iter().map(|p| p.0.clone()).collect();
        groups.sort();
        groups.dedup();
        for g in groups {
            let pts: Vec<&(Group, f64, f64)> = panel.points.iter().filter(|p| p.0 == g).collect();
            let n = pts.len() as f64;
            let share = |f: &dyn Fn(f64, f64) -> bool| {
                100.0 * pts.iter().filter(|(_, x, y)| f(*x, *y)).count() as f64 / n
            };
            counts.push(vec![
                Value::text(panel.title.clone()),
                Value::text(g.label()),
                Value::Count(pts.len()),
                Value::Num(share(&|x, y| y < x)),
                Value::Num(share(&|x, y| y == x)),
                Value::Num(share(&|x, y| y > x)),
            ]);
        }
    }
    b.figure(
        &PairedScatter { panels },
        "fig6_learned_vs_strombom",
        "Learned policies against the Strömbom dog: each point is one shared evaluation \
         scenario, the Strömbom dog's steps on x, the learned group's mean steps over its \
         runs on y (episode length for pushing, task time for mode selection; one panel per \
         variant); points below the diagonal are scenarios where the learned policy is \
         faster. Failed scenarios count at the steps they ran."
            .to_string(),
    )?;
    b.table(counts);
    Ok(())
}

/// One panel per variant of the learned groups (curriculum and non-curriculum of a variant
/// share it), so many variants stay readable; one panel when there is no variant. A
/// variant's panel is titled `short · variant` to fit.
fn by_variant(title: &str, short: &str, points: Vec<(Group, f64, f64)>) -> Vec<PairedPanel> {
    let mut variants: Vec<&crate::group::Variant> = points.iter().map(|p| &p.0.variant).collect();
    variants.sort();
    variants.dedup();
    variants
        .into_iter()
        .map(|v| PairedPanel {
            title: if v.is_empty() {
                title.to_string()
            } else {
                format!("{short} · {}", v.label())
            },
            axis_unit: "steps".to_string(),
            points: points
                .iter()
                .filter(|p| &p.0.variant == v)
                .cloned()
                .collect(),
        })
        .collect()
}

/// Per scenario: (learned group, Strömbom mean steps, learned group's mean steps), each
/// learned group against the Strömbom runs of a compatible variant (its Table 1 reading).
fn paired(learned: &[&EvalRun], reference: &[&EvalRun]) -> Vec<(Group, f64, f64)> {
    let mut points = Vec::new();
    for g in crate::evaluation::groups(learned) {
        let strombom: Vec<&EvalRun> = reference
            .iter()
            .copied()
            .filter(|r| g.meets(&r.group))
            .collect();
        let x = mean_steps_by_scenario(&strombom);
        let members: Vec<&EvalRun> = learned.iter().copied().filter(|r| r.group == g).collect();
        for (s, y) in mean_steps_by_scenario(&members) {
            if let Some(x) = x.get(&s) {
                points.push((g.clone(), *x, y));
            }
        }
    }
    points
}

fn mean_steps_by_scenario(runs: &[&EvalRun]) -> BTreeMap<u64, f64> {
    let mut sums: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
    for r in runs {
        for (s, l) in r.scenario.iter().zip(&r.length) {
            let e = sums.entry(*s).or_insert((0.0, 0.0));
            e.0 += l;
            e.1 += 1.0;
        }
    }
    sums.into_iter().map(|(s, (sum, n))| (s, sum / n)).collect()
}
