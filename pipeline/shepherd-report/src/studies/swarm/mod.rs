//! Swarm size and density, beyond the paper (it trains and evaluates at N = 50 only): the
//! learned selectors, the reference selectors and the Strömbom dog in every world (N, L)
//! the experiment evaluated, on the shared scenarios of each; the paired tests per world;
//! whether a selector trained at N = 50 does as well as one trained at the world's N. See
//! [`analysis`] for how the evaluations are sorted.

mod analysis;
mod claim;

use super::mode::eval_in;
use super::ledger::Claim;
use super::{Builder, Inputs, Study};
use crate::error::ReportError;
use crate::figures::{ScalingPanel, ScalingPlot, ScalingSeries};
use crate::input::ExperimentInput;
use analysis::{analyse, Estimate, Family, Point, Scaling, ScalingPair};
use crate::stats::Verdict;
use crate::studies::Adjusted;
use crate::table::{Table, Value};
use crate::world::World;

/// The scenario set the comparisons use: the Strömbom dog's (the baseline defines it), else
/// the most used one.
fn eval_set(input: &ExperimentInput) -> Option<String> {
    let mut counts: std::collections::BTreeMap<&str, (bool, usize)> = Default::default();
    for c in &input.cells {
        if let Some(set) = c.config_summary.get("eval_set") {
            let e = counts.entry(set.as_str()).or_default();
            e.0 |= c.kind == crate::contract::STROMBOM_EVAL;
            e.1 += 1;
        }
    }
    counts
        .into_iter()
        .max_by_key(|(name, (strombom, n))| (*strombom, *n, std::cmp::Reverse(*name)))
        .map(|(name, _)| name.to_string())
}

/// Swarm size and density.
pub struct Swarm;

impl Study for Swarm {
    const NAME: &'static str = "swarm";
    /// The scenario set of the comparisons and the scaling analysis over it; `None` when
    /// the experiment does not span two sheep counts.
    type Findings<'a> = Option<(String, Scaling<'a>)>;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        let Some(set) = eval_set(inputs.experiment) else {
            return Ok(None);
        };
        let main = eval_in(inputs.runs, "main");
        let boot = (
            inputs.options.bootstrap_resamples,
            inputs.options.bootstrap_seed,
        );
        Ok(analyse(
            inputs.experiment,
            &main,
            &inputs.runs.mode_decisions,
            &set,
            boot,
            &inputs.family,
        )
        .map(|s| (set, s)))
    }

    fn write(b: &mut Builder<'_>, findings: &Self::Findings<'_>) -> Result<(), ReportError> {
        match findings {
            Some((set, s)) => write(b, set, s),
            None => Ok(()),
        }
    }

    fn claims(findings: &Self::Findings<'_>, family: &Adjusted) -> Vec<Claim> {
        findings
            .as_ref()
            .map_or_else(Vec::new, |(_, s)| claim::large_swarms(s, family))
    }
}

fn write(b: &mut Builder<'_>, set: &str, s: &Scaling<'_>) -> Result<(), ReportError> {
    b.heading(2, "Swarm size and density (beyond the paper)");
    b.paragraph(format!(
        "The paper trains and evaluates at N = 50 only. Here every policy met the same \
         scenarios of the set `{set}` in each world (N sheep, field side L; the scenario of a \
         seed depends on both), so each world pairs them scenario by scenario. Worlds at \
         Table 3's density have L = 200·√(N/50); the others keep L = 200, so the density \
         rises with N. Success and task time are means over runs with a 95% bootstrap \
         interval over runs (a single run, the Strömbom dog: over its scenarios); task time \
         counts low-level steps of the solved scenarios; the paired tests of time use every \
         scenario with a failure at the full step budget T_max·τ_max (the time to the goal, \
         capped: a failure that ran out of decisions early does not count as fast)."
    ));
    write_summary(b, s);
    write_figures(b, s)?;
    write_paired(b, s);
    write_transfer(b, s);
    Ok(())
}

fn world_cells(w: World) -> Vec<Value> {
    vec![
        Value::Count(w.n_sheep as usize),
        Value::Num(w.side()),
        Value::Num(w.density()),
        Value::text(match (w.at_main_density(), w.at_main_side()) {
            (true, true) => "Table 3 (main)",
            (true, false) => "constant",
            (false, true) => "L = 200",
            (false, false) => "other",
        }),
    ]
}

fn estimate_cells(e: Option<Estimate>) -> [Value; 3] {
    let e = e.unwrap_or(Estimate {
        mean: f64::NAN,
        low: f64::NAN,
        high: f64::NAN,
    });
    [Value::Num(e.mean), Value::Num(e.low), Value::Num(e.high)]
}

fn write_summary(b: &mut Builder<'_>, s: &Scaling<'_>) {
    let mut t = Table::new(
        "swarm_size",
        "Every family in every world: success, task time and collect share",
        &[
            "family",
            "N",
            "L",
            "sheep per 10⁴ area",
            "density",
            "runs",
            "scenarios",
            "success (%)",
            "success CI low",
            "success CI high",
            "steps, solved",
            "steps CI low",
            "steps CI high",
            "steps, failures at budget",
            "budget CI low",
            "budget CI high",
            "collect share (%)",
            "collect CI low",
            "collect CI high",
        ],
    )
    .with_note(
        "Runs: evaluated policies (a reference selector: one per push policy it drove). \
         Steps, failures at budget: every scenario, a failure at the step budget \
         T_max·τ_max. Collect share: collect decisions among all decisions of the main env.",
    );
    for p in &s.points {
        let mut row = vec![Value::text(p.family.label())];
        row.extend(world_cells(p.world));
        row.push(Value::Count(p.runs.len()));
        row.push(Value::Count(p.scenarios));
        row.extend(estimate_cells(Some(p.success)));
        row.extend(estimate_cells(Some(p.time_solved)));
        row.extend(estimate_cells(Some(p.time_capped)));
        row.extend(estimate_cells(p.collect));
        t.push(row);
    }
    b.table(t);
}

/// Whether a world belongs to a density series.
type InSeries = fn(&World) -> bool;

/// The density series of the figures: Table 3's density, and L = 200.
const SERIES: [(&str, InSeries); 2] = [
    ("constant density: L = 200·√(N/50)", World::at_main_density),
    ("L = 200: density rising with N", World::at_main_side),
];

/// The colour of a family: who's colour, lighter for a training N other than 50.
fn colour(family: &Family, s: &Scaling<'_>) -> (u8, u8, u8) {
    let group = &s
        .points
        .iter()
        .find(|p| &p.family == family)
        .expect("a family has a point")
        .group;
    let (r, g, b) = group.colour();
    let t = match family.trained_at {
        Some(n) if n < 50 => 0.45,
        Some(n) if n > 50 => -0.35,
        _ => 0.0,
    };
    let lift = |c: u8| {
        let c = f64::from(c);
        if t >= 0.0 {
            (c + t * (255.0 - c)).round() as u8
        } else {
            (c * (1.0 + t)).round() as u8
        }
    };
    (lift(r), lift(g), lift(b))
}

fn plot(s: &Scaling<'_>, y_label: &str, value: fn(&Point<'_>) -> Option<Estimate>) -> ScalingPlot {
    let panels = SERIES
        .iter()
        .map(|(title, member)| ScalingPanel {
            title: title.to_string(),
            series: s
                .families()
                .iter()
                .filter_map(|f| {
                    let points: Vec<(f64, f64, f64, f64)> = s
                        .worlds()
                        .into_iter()
                        .filter(member)
                        .filter_map(|w| s.point(f, w))
                        .filter_map(|p| {
                            value(p).map(|e| (p.world.n_sheep as f64, e.mean, e.low, e.high))
                        })
                        .collect();
                    (points.len() > 1).then(|| ScalingSeries {
                        label: f.label(),
                        colour: colour(f, s),
                        points,
                    })
                })
                .collect(),
        })
        .collect();
    ScalingPlot {
        panels,
        y_label: y_label.to_string(),
    }
}

fn write_figures(b: &mut Builder<'_>, s: &Scaling<'_>) -> Result<(), ReportError> {
    let band = "Lines: mean over runs; bands: 95% bootstrap interval (over runs; the Strömbom \
                dog's over its scenarios); a family is drawn in a series where it has at \
                least two worlds.";
    b.figure(
        &plot(s, "success (% of scenarios)", |p| Some(p.success)),
        "fig_swarm_success",
        format!("Success against the number of sheep. {band}"),
    )?;
    b.figure(
        &plot(s, "task time, solved (steps)", |p| Some(p.time_solved)),
        "fig_swarm_time",
        format!("Task time of the solved scenarios against the number of sheep. {band}"),
    )?;
    b.figure(
        &plot(s, "collect decisions (%)", |p| p.collect),
        "fig_swarm_collect",
        format!("Share of collect decisions against the number of sheep (mode selectors). {band}"),
    )
}

fn verdict(f: &Adjusted, p: &ScalingPair) -> Verdict {
    f.verdict(&p.result, p.tested, p.metric.better)
}

fn pair_table(
    f: &Adjusted,
    stem: &str,
    title: &str,
    pairs: &[ScalingPair],
    note: &str,
) -> Table {
    let mut t = Table::new(
        stem,
        title,
        &[
            "family",
            "against",
            "N",
            "L",
            "metric",
            "runs",
            "scenarios",
            "mean difference",
            "CI low",
            "CI high",
            "t",
            "df",
            "p",
            "Holm p",
            "equivalence margin ±",
            "TOST Holm p",
            "verdict",
        ],
    )
    .with_note(note);
    for p in pairs {
        let r = &p.result;
        t.push(vec![
            Value::text(p.a.label()),
            Value::text(p.b.label()),
            Value::Count(p.world.n_sheep as usize),
            Value::Num(p.world.side()),
            Value::text(p.metric.label),
            Value::Count(r.units),
            Value::Count(r.scenarios),
            Value::Num(r.test.mean_difference),
            Value::Num(r.test.ci.0),
            Value::Num(r.test.ci.1),
            Value::Num(r.test.t),
            Value::Num(r.test.df),
            Value::P(r.test.p),
            Value::P(f.p(p.tested)),
            Value::Num(r.margin),
            Value::P(f.tost_p(p.tested)),
            Value::text(verdict(f, p).word()),
        ]);
    }
    t
}

/// "better at N = 200, 500; worse at N = 10, 20; …" for one family, reference, metric and
/// density series.
fn verdicts_along(f: &Adjusted, pairs: &[&ScalingPair]) -> String {
    let mut parts = Vec::new();
    for v in [
        Verdict::Better,
        Verdict::Worse,
        Verdict::Equivalent,
        Verdict::NoDetectableDifference,
        Verdict::NotTested,
    ] {
        let ns: Vec<String> = pairs
            .iter()
            .filter(|p| verdict(f, p) == v)
            .map(|p| p.world.n_sheep.to_string())
            .collect();
        if !ns.is_empty() {
            parts.push(format!("{} at N = {}", v.word(), ns.join(", ")));
        }
    }
    parts.join("; ")
}

/// Where, going up in N, the family starts or stops beating the reference.
fn crossing(f: &Adjusted, pairs: &[&ScalingPair]) -> String {
    let better: Vec<bool> = pairs
        .iter()
        .map(|p| verdict(f, p) == Verdict::Better)
        .collect();
    let n = |k: usize| pairs[k].world.n_sheep;
    match (better.first(), better.last()) {
        _ if better.iter().all(|b| *b) => "better at every N".to_string(),
        _ if better.iter().all(|b| !*b) => "better at no N".to_string(),
        (Some(false), Some(true)) => {
            let from = better.iter().rposition(|b| !*b).map_or(0, |k| k + 1);
            format!(
                "starts beating it at N = {} and beats it from there on",
                n(from)
            )
        }
        (Some(true), Some(false)) => {
            let upto = better.iter().position(|b| !*b).unwrap_or(0);
            format!("stops beating it at N = {}", n(upto))
        }
        _ => "beats it at some N only".to_string(),
    }
}

fn write_paired(b: &mut Builder<'_>, s: &Scaling<'_>) {
    b.heading(
        3,
        "Paired per world: learned selectors against the references",
    );
    if s.against_references.is_empty() {
        b.paragraph("No world holds both a learned selector and a reference.");
        return;
    }
    let mut lines = Vec::new();
    let references: Vec<Family> = s.families().into_iter().filter(|f| f.reference).collect();
    for learned in s.families().into_iter().filter(|f| !f.reference) {
        for reference in &references {
            for (series, member) in SERIES {
                for metric in ["success", "time_capped"] {
                    let along: Vec<&ScalingPair> = s
                        .against_references
                        .iter()
                        .filter(|p| {
                            p.a == learned
                                && &p.b == reference
                                && member(&p.world)
                                && p.metric.key == metric
                        })
                        .collect();
                    if along.len() < 2 {
                        continue;
                    }
                    lines.push(format!(
                        "{} against {} ({series}), {}: {} — {}.",
                        learned.label(),
                        reference.label(),
                        along[0].metric.label,
                        verdicts_along(&b.family, &along),
                        crossing(&b.family, &along)
                    ));
                }
            }
        }
    }
    b.paragraph(
        "Verdicts by the report's rule (Methods): the unit is the training run — each learned \
         run's mean over the world's scenarios, paired with the reference's mean over the \
         same scenarios (a reference selector's: over its push policies), by a paired t-test \
         over runs; \"better\" is higher success or fewer steps, and needs the Holm-adjusted \
         p below 0.05 and the 95% interval clear of 0.",
    );
    b.bullets(lines);
    let table = pair_table(
        &b.family,
        "swarm_paired",
        "Learned selectors against the references, paired per scenario in each world",
        &s.against_references,
        "Mean difference: learned minus reference, success in points, steps over every \
         scenario with a failure at the full step budget; 95% t interval over runs. Runs: \
         the learned family's (the test's units).",
    );
    b.table(table);
}

/// `= 0.037` or `< 0.001`.
fn p_text(p: f64) -> String {
    let shown = Value::P(p).display();
    match shown.strip_prefix('<') {
        Some(bound) => format!("< {bound}"),
        None => format!("= {shown}"),
    }
}

fn write_transfer(b: &mut Builder<'_>, s: &Scaling<'_>) {
    b.heading(3, "Does a selector trained at N = 50 transfer?");
    if s.transfer.is_empty() {
        b.paragraph(
            "No world holds selectors trained at its own N beside ones trained at another N.",
        );
        return;
    }
    let mut lines = Vec::new();
    for p in &s.transfer {
        let reading = match verdict(&b.family, p) {
            Verdict::Better => "training at the world's N does better: the transfer falls short",
            Verdict::Worse => "the transferred selector does better",
            Verdict::Equivalent => "equivalent within the margin: the transfer holds",
            Verdict::NoDetectableDifference => {
                "no detectable difference, and no equivalence shown: the transfer is not \
                 established either way"
            }
            Verdict::NotTested => "too few runs for a test",
        };
        let num = |x: f64| Value::Num(x).display();
        let r = &p.result;
        lines.push(format!(
            "{}, {}: {} against {} — mean difference {} (95% CI {} to {}), Holm p {}, \
             equivalence within ±{} Holm p {} — {reading}.",
            p.world.label(),
            p.metric.label,
            p.a.label(),
            p.b.label(),
            num(r.test.mean_difference),
            num(r.test.ci.0),
            num(r.test.ci.1),
            p_text(b.family.p(p.tested)),
            num(r.margin),
            p_text(b.family.tost_p(p.tested)),
        ));
    }
    b.bullets(lines);
    let table = pair_table(
        &b.family,
        "swarm_transfer",
        "Trained at the world's N against trained at another N, paired per scenario",
        &s.transfer,
        "Mean difference: trained at the world's N minus trained elsewhere, Welch's test \
         over the runs of the two (independent training runs); runs: the smaller side.",
    );
    b.table(table);
}
