//! Worlds where collecting matters (`experiments/split-starts.toml`): the main env's flock
//! starting as k separated groups (k = 1 is the paper's square). Per world, every selector's
//! success and task time; the learned selectors against drive-only and the Strömbom dog by a
//! run-level test (one value per training run, paired with the reference on the same
//! scenarios); and whether refusing an option whose Eq. 4 already holds (`options.held =
//! "refuse"`) closes the greedy gap, greedy against greedy on the same training runs. The
//! behaviours the paper describes are in [`super::split_behaviour`]. Written only when an
//! evaluation ran in a world of more than one group.

use std::collections::BTreeMap;

use super::family::Tested;
use super::ledger::{Claim, ClaimVerdict, TestedClaim};
use super::paper::Role;
use super::{Adjusted, Builder, Inputs, Study};
use crate::error::ReportError;
use crate::evaluation::{groups, Metric, SUCCESS};
use crate::group::{Group, Who};
use crate::imputation::{capped_runs, TIME_CAPPED};
use crate::run_level::{against_reference, margin, RunLevel};
use crate::runs::EvalRun;
use crate::stats::{paired_t_test, tost_paired, Verdict};
use crate::table::{Table, Value};

/// k of a run's world (1: the paper's square, or no world stated).
pub fn world_groups(g: &Group) -> u64 {
    g.world.map_or(1, |w| w.groups)
}

/// The main-env evaluations of an experiment that has a world of more than one group.
pub fn split_runs<'a>(inputs: &'a Inputs<'a>) -> Option<Vec<&'a EvalRun>> {
    let main = super::mode::eval_in(inputs.runs, "main");
    main.iter()
        .any(|r| world_groups(&r.group) > 1)
        .then_some(main)
}

/// A learned group's `options.held` (`run` when it has no such axis).
pub fn held(g: &Group) -> &str {
    g.variant.get("options.held").unwrap_or("run")
}

/// The training run's seed index of a learned run (`…/seed-05/…`).
fn seed_of(cell_id: &str) -> Option<u64> {
    cell_id
        .split('/')
        .find_map(|part| part.strip_prefix("seed-"))
        .and_then(|s| s.parse().ok())
}

/// One registered run-level comparison.
pub struct Compared {
    pub learned: Group,
    pub reference: Group,
    pub metric: Metric,
    pub result: RunLevel,
    pub tested: Tested,
}

/// `a` against `b` on the same training runs (matched by seed, each run's mean over all
/// its scenarios): a paired t-test over runs, with its TOST.
fn same_runs(a: &[&EvalRun], b: &[&EvalRun], metric: &Metric) -> Option<RunLevel> {
    let of = |runs: &[&EvalRun]| -> BTreeMap<u64, (f64, usize)> {
        runs.iter()
            .filter_map(|r| Some((seed_of(&r.cell_id)?, ((metric.per_run)(r), r.scenario.len()))))
            .collect()
    };
    let (ma, mb) = (of(a), of(b));
    let pairs: Vec<(f64, f64, usize)> = ma
        .iter()
        .filter_map(|(seed, (x, n))| mb.get(seed).map(|(y, _)| (*x, *y, *n)))
        .filter(|(x, y, _)| !x.is_nan() && !y.is_nan())
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let n = pairs.len() as f64;
    let d: Vec<f64> = pairs.iter().map(|(x, y, _)| x - y).collect();
    let mean_b = pairs.iter().map(|p| p.1).sum::<f64>() / n;
    let m = margin(metric, mean_b);
    Some(RunLevel {
        units: pairs.len(),
        scenarios: pairs.iter().map(|p| p.2).max().unwrap_or(0),
        mean_a: pairs.iter().map(|p| p.0).sum::<f64>() / n,
        mean_b,
        test: paired_t_test(&d),
        margin: m,
        tost: tost_paired(&d, -m, m),
    })
}

/// What the study finds: the runs (failures' time at the full budget), the learned
/// selectors against drive-only and the Strömbom dog, greedy-refuse against greedy-run.
pub struct SplitFindings {
    main: Vec<EvalRun>,
    against: Vec<Compared>,
    held: Vec<Compared>,
}

pub struct SplitStarts;

fn of_group<'r>(runs: &'r [EvalRun], g: &Group) -> Vec<&'r EvalRun> {
    runs.iter().filter(|r| &r.group == g).collect()
}

impl Study for SplitStarts {
    const NAME: &'static str = "split-starts";
    type Findings<'a> = Option<SplitFindings>;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        let Some(main) = split_runs(inputs) else {
            return Ok(None);
        };
        let main = capped_runs(inputs.experiment, &main);
        let refs: Vec<&EvalRun> = main.iter().collect();
        let present = groups(&refs);
        let mut against = Vec::new();
        for l in present.iter().filter(|g| g.is_learned() && held(g) == "run") {
            let references = present.iter().filter(|r| {
                matches!(&r.who, Who::Strombom)
                    || matches!(&r.who, Who::Selector(s) if s == "drive-only")
            });
            for r in references.filter(|r| l.meets(r)) {
                for metric in [SUCCESS, TIME_CAPPED] {
                    let Some(result) =
                        against_reference(&of_group(&main, l), &of_group(&main, r), &metric)
                    else {
                        continue;
                    };
                    against.push(Compared {
                        learned: l.clone(),
                        reference: r.clone(),
                        metric,
                        tested: inputs.family.register(&result),
                        result,
                    });
                }
            }
        }
        let mut held_tests = Vec::new();
        for refuse in present.iter().filter(|g| {
            g.is_learned()
                && held(g) == "refuse"
                && g.variant.get_or_default("actions") == Some("greedy")
        }) {
            let unheld = refuse.variant.without(&["options.held"]);
            let Some(run) = present.iter().find(|g| {
                g.who == refuse.who
                    && g.world == refuse.world
                    && held(g) == "run"
                    && g.variant.without(&["options.held"]) == unheld
            }) else {
                continue;
            };
            for metric in [SUCCESS, TIME_CAPPED] {
                let Some(result) =
                    same_runs(&of_group(&main, refuse), &of_group(&main, run), &metric)
                else {
                    continue;
                };
                held_tests.push(Compared {
                    learned: refuse.clone(),
                    reference: run.clone(),
                    metric,
                    tested: inputs.family.register(&result),
                    result,
                });
            }
        }
        Ok(Some(SplitFindings {
            main,
            against,
            held: held_tests,
        }))
    }

    fn write(b: &mut Builder<'_>, findings: &Self::Findings<'_>) -> Result<(), ReportError> {
        if let Some(f) = findings {
            write(b, f);
        }
        Ok(())
    }

    /// The greedy explanation, per world: greedy success with refusals against without, on
    /// the same training runs (no drive offset).
    fn claims(findings: &Self::Findings<'_>, family: &Adjusted) -> Vec<Claim> {
        let stands = |v: Verdict| match v {
            Verdict::Better => ClaimVerdict::Reproduced,
            Verdict::Worse | Verdict::Equivalent => ClaimVerdict::NotReproduced,
            _ => ClaimVerdict::Inconclusive,
        };
        findings
            .iter()
            .flat_map(|f| &f.held)
            .filter(|c| c.metric.key == SUCCESS.key && Role::of(&c.learned) == Some(Role::Greedy))
            .map(|c| {
                TestedClaim {
                    claim: "greedy evaluation fails because the argmax keeps choosing an option \
                            whose Eq. 4 already holds (so refusing such options closes the gap)",
                    section: "this reproduction's explanation (mode selection, why greedy fails)",
                    label: c.metric.label,
                    better: c.metric.better,
                    result: c.result,
                    tested: c.tested,
                    sides: (
                        format!("{} at k = {}", c.learned.label(), world_groups(&c.learned)),
                        "held = run".to_string(),
                    ),
                    source: "split_held",
                    reading: stands,
                    herding: true,
                }
                .row(family)
            })
            .collect()
    }
}

fn write(b: &mut Builder<'_>, f: &SplitFindings) {
    b.heading(2, "Worlds where collecting matters: the flock starting as k groups");
    b.paragraph(
        "Beyond the paper. The main env's flock starts as k separated groups (k = 1: the \
         paper's square), each one cluster and no two within R_Λ, so every scenario starts as \
         exactly k clusters; the budget is k·T_max decisions (`budget_rule = \"per-group\"`). \
         Every selector meets the same scenarios of its world.",
    );
    let mut t = Table::new(
        "split_summary",
        "Every selector per world: success and task time (a failure at the full budget), mean over runs",
        &["k", "group", "runs", "success (%)", "steps to the goal (failure = budget)"],
    );
    let refs: Vec<&EvalRun> = f.main.iter().collect();
    let mut present = groups(&refs);
    present.sort_by_key(world_groups);
    for g in &present {
        let runs = of_group(&f.main, g);
        let mean = |m: &Metric| {
            runs.iter().map(|r| (m.per_run)(r)).sum::<f64>() / runs.len().max(1) as f64
        };
        t.push(vec![
            Value::Count(world_groups(g) as usize),
            Value::text(g.label()),
            Value::Count(runs.len()),
            Value::Num(mean(&SUCCESS)),
            Value::Num(mean(&TIME_CAPPED)),
        ]);
    }
    b.table(t);
    b.paragraph(
        "Run-level tests (the report's rule, see the methods): the unit is the training \
         run, its mean over the scenarios, paired with the reference's mean on the same \
         scenarios (drive-only: over its push policies; the Strömbom dog: its one run); \
         greedy with refusals is paired with greedy without on the same training runs. \
         Paired t-test over runs, its 95 % interval, Holm-adjusted over the report's one \
         family of tests, TOST against the stated margin.",
    );
    let t = run_level_table(
        b,
        "split_paired",
        "Learned selectors (held = run) against drive-only and the Strömbom dog, per world, by training run",
        &f.against,
    );
    b.table(t);
    let t = run_level_table(
        b,
        "split_held",
        "Greedy with `options.held = \"refuse\"` against greedy with \"run\", the same training runs",
        &f.held,
    );
    b.table(t);
    b.paragraph(
        "What the tests say where the flock starts split (k ≥ 2), success: the learned \
         selectors against the Strömbom dog (a learned selector that does not beat it is a \
         result), and refusing held options against not refusing (if refusing closes the \
         greedy gap, the explanation of the gap stands).",
    );
    let said = |c: &Compared| {
        format!(
            "k = {}: {} against {}: {} ({:+.1} points)",
            world_groups(&c.learned),
            c.learned.label(),
            c.reference.label(),
            b.family
                .verdict(&c.result, c.tested, c.metric.better)
                .word(),
            c.result.mean_a - c.result.mean_b
        )
    };
    let split_success = |c: &&Compared| world_groups(&c.learned) > 1 && c.metric.key == SUCCESS.key;
    let lines: Vec<String> = f
        .against
        .iter()
        .filter(|c| matches!(c.reference.who, Who::Strombom))
        .chain(&f.held)
        .filter(split_success)
        .map(said)
        .collect();
    if !lines.is_empty() {
        b.bullets(lines);
    }
}

fn run_level_table(b: &Builder<'_>, stem: &str, title: &str, tests: &[Compared]) -> Table {
    let mut t = Table::new(
        stem,
        title,
        &[
            "k",
            "learned",
            "against",
            "metric",
            "runs",
            "mean learned",
            "mean against",
            "mean difference",
            "95% CI low",
            "95% CI high",
            "Holm p",
            "margin (±)",
            "TOST Holm p",
            "verdict",
        ],
    );
    for c in tests {
        let r = &c.result;
        t.push(vec![
            Value::Count(world_groups(&c.learned) as usize),
            Value::text(c.learned.label()),
            Value::text(c.reference.label()),
            Value::text(c.metric.key),
            Value::Count(r.units),
            Value::Num(r.mean_a),
            Value::Num(r.mean_b),
            Value::Num(r.test.mean_difference),
            Value::Num(r.test.ci.0),
            Value::Num(r.test.ci.1),
            Value::P(b.family.p(c.tested)),
            Value::Num(r.margin),
            Value::P(b.family.tost_p(c.tested)),
            Value::text(b.family.verdict(r, c.tested, c.metric.better).word()),
        ]);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_come_from_the_training_cell_s_id() {
        assert_eq!(
            seed_of("mode-eval/curriculum/main.groups-2/seed-07/actions-greedy"),
            Some(7)
        );
        assert_eq!(seed_of("strombom/env.groups-2"), None);
    }
}
