//! Strömbom et al. (2014)'s own model (docs/model.md §9): the check that our Strömbom dog is
//! their algorithm, against their paper's results. The success map over (N, n) as a heat map
//! per reading with the table behind it (an exact binomial 95% interval per cell), where the
//! map crosses from failure to success, the open readings beside the default at the same
//! (N, n) and starts, the distance study (success and time to success against l, with the
//! least-squares line), and top views of one successful and one failed run. Descriptive
//! throughout: the model's runs are independent replicates of one fixed algorithm, and no
//! comparison here is a verdict. Written only when the experiment has `strombom-2014` cells.

use std::collections::BTreeMap;

use super::{Builder, Inputs, Study};
use crate::contract::{TableReader, STROMBOM_2014, STROMBOM_2014_RUNS, STROMBOM_2014_TRACKS};
use crate::error::ReportError;
use crate::figures::{DistancePlot, DistancePoint, MapPanel, SuccessMap, TrajectoryView};
use crate::input::{CellInput, TrajectoryInput};
use crate::stats::{clopper_pearson, describe, quantile_r8, BootstrapSpec};
use crate::table::{Table, Value};

/// The study.
pub struct Strombom2014;

/// The open readings and their defaults (docs/model.md §9): a cell's reading is named by
/// its preset and every option it sets otherwise.
const DEFAULTS: [(&str, &str); 6] = [
    ("success", "centre-of-mass"),
    ("grazing_step", "random-direction"),
    ("grazing_repulsion", "always"),
    ("standing_heading", "keep"),
    ("update_order", "shepherd-first"),
    ("max_steps", "8000"),
];

/// One cell: a (reading, N, n, start) and its runs.
pub struct ModelCell<'a> {
    input: &'a CellInput,
    reading: String,
    n_agents: usize,
    n_nearest: usize,
    /// l under the distance start; `None` for the paper's start.
    distance: Option<f64>,
    success: Vec<bool>,
    steps: Vec<f64>,
    collect_share: Vec<f64>,
}

impl ModelCell<'_> {
    fn successes(&self) -> usize {
        self.success.iter().filter(|s| **s).count()
    }

    fn rate(&self) -> f64 {
        self.successes() as f64 / self.success.len().max(1) as f64
    }

    fn solved_steps(&self) -> Vec<f64> {
        self.steps
            .iter()
            .zip(&self.success)
            .filter(|(_, s)| **s)
            .map(|(t, _)| *t)
            .collect()
    }
}

/// What the study finds.
pub struct Findings<'a> {
    map: Vec<ModelCell<'a>>,
    distance: Vec<ModelCell<'a>>,
    /// Top views: (herded, the run), a successful and a failed one where there are both.
    views: Vec<(bool, TrajectoryInput)>,
}

impl Study for Strombom2014 {
    const NAME: &'static str = "strombom-2014";
    type Findings<'a> = Findings<'a>;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Findings<'a>, ReportError> {
        let mut map = Vec::new();
        let mut distance = Vec::new();
        for cell in inputs.inventory.cells(STROMBOM_2014) {
            let c = read_cell(cell)?;
            if c.distance.is_some() {
                distance.push(c);
            } else {
                map.push(c);
            }
        }
        // The typical run of each regime, under the first reading: a success from the
        // tracked cell herded most often (ties: the largest n), a failure from the one herded
        // least often (ties: the smallest n).
        let first = map.first().map(|c| c.reading.clone());
        let tracked: Vec<&ModelCell<'_>> = map
            .iter()
            .filter(|c| Some(&c.reading) == first.as_ref())
            .filter(|c| STROMBOM_2014_TRACKS.find(c.input).is_some())
            .collect();
        let best = tracked.iter().max_by(|a, b| {
            (a.rate().total_cmp(&b.rate())).then(a.n_nearest.cmp(&b.n_nearest))
        });
        let worst = tracked.iter().min_by(|a, b| {
            (a.rate().total_cmp(&b.rate())).then(a.n_nearest.cmp(&b.n_nearest))
        });
        let mut views = Vec::new();
        for (cell, outcome) in [(best, true), (worst, false)] {
            if let Some(c) = cell {
                views.extend(read_views(c, outcome)?);
            }
        }
        Ok(Findings {
            map,
            distance,
            views,
        })
    }

    fn write(b: &mut Builder<'_>, f: &Findings<'_>) -> Result<(), ReportError> {
        if f.map.is_empty() && f.distance.is_empty() {
            return Ok(());
        }
        b.heading(
            2,
            "Strömbom et al. (2014)'s own model: the baseline against its paper (docs/model.md §9)",
        );
        b.paragraph(
            "Our Strömbom shepherd on Strömbom et al.'s own agents (topological attraction to \
             the n nearest neighbours, grazing beyond r_s, no walls; their Table 1), from \
             their start: agents in one quarter of a 150 × 150 field, the shepherd in the \
             opposite one, the target at the corner, 8,000 steps. Their paper reports a \
             region of large n/N where herding always succeeds, a transition, and a region \
             of small n where it rarely does (their Fig. 3); and, for a flock of N = 46, \
             n = 45 started at distance l, success unaffected by l and a time to success \
             growing linearly with it. Cells of the same N run the same starts (one per \
             scenario of the eval set). Everything below describes one fixed algorithm's \
             runs; intervals are exact binomial 95% intervals of a rate and bootstrap 95% \
             intervals of a mean over runs.",
        );
        if !f.map.is_empty() {
            write_map(b, &f.map)?;
        }
        if !f.distance.is_empty() {
            write_distance(b, &f.distance, b.options.bootstrap_resamples)?;
        }
        for (won, view) in &f.views {
            let chosen = if *won {
                "the first herded run of the tracked cell herded most often"
            } else {
                "the first failed run of the tracked cell herded least often"
            };
            let caption = format!(
                "Top view of {} ({chosen}): each agent's path from its start (hollow) to its \
                 end (filled), the shepherd's path from its start (triangle), the target disc \
                 (radius 10) at the origin; {} steps, drawn at {} frames. The legend's \
                 sheep are the agents, the dog the shepherd, the goal the target.",
                view.title,
                view.steps,
                view.dog.len()
            );
            let stem = if *won {
                "fig_strombom_2014_success"
            } else {
                "fig_strombom_2014_failure"
            };
            b.figure(
                &TrajectoryView {
                    trajectory: view.clone(),
                },
                stem,
                caption,
            )?;
        }
        Ok(())
    }
}

fn read_cell(cell: &CellInput) -> Result<ModelCell<'_>, ReportError> {
    let key = |k: &str| cell.config_summary.get(k).map(String::as_str);
    let number = |k: &str| key(k).and_then(|v| v.parse::<f64>().ok());
    let invalid = |problem: String| ReportError::Table {
        cell: cell.cell_id.clone(),
        table: "config.toml".to_string(),
        problem,
    };
    let count = |k: &str| {
        number(k)
            .filter(|v| *v >= 1.0 && v.fract() == 0.0)
            .map(|v| v as usize)
            .ok_or_else(|| invalid(format!("`{k}` is missing or not a count")))
    };
    let mut reading = key("preset").unwrap_or("table1").to_string();
    for (option, default) in DEFAULTS {
        if let Some(v) = key(option).filter(|v| *v != default) {
            reading.push_str(&format!(" · {option} = {v}"));
        }
    }
    if let Some(r_s) = key("r_s") {
        reading.push_str(&format!(" · r_s = {r_s}"));
    }
    let distance = (key("start") == Some("distance"))
        .then(|| number("distance").unwrap_or(f64::NAN));
    let (name, frame) = STROMBOM_2014_RUNS
        .find(cell)
        .ok_or_else(|| invalid("the cell has no `runs` table".to_string()))?;
    let reader = TableReader::new(&cell.cell_id, name, frame);
    Ok(ModelCell {
        input: cell,
        reading,
        n_agents: count("n_agents")?,
        n_nearest: count("n_nearest")?,
        distance,
        success: reader.flags("success")?,
        steps: reader.numbers("steps")?,
        collect_share: reader.numbers("collect_share")?,
    })
}

/// The cell's tracked run of one outcome (`herded`) as a top view, if it has one.
fn read_views(
    c: &ModelCell<'_>,
    herded: bool,
) -> Result<Vec<(bool, TrajectoryInput)>, ReportError> {
    let Some((name, frame)) = STROMBOM_2014_TRACKS.find(c.input) else {
        return Ok(Vec::new());
    };
    let r = TableReader::new(&c.input.cell_id, name, frame);
    let (run, success, step, index) = (
        r.numbers("run")?,
        r.flags("success")?,
        r.numbers("step")?,
        r.numbers("index")?,
    );
    let (x, y) = (r.numbers("x")?, r.numbers("y")?);
    let mut by_run: BTreeMap<u64, (bool, Vec<usize>)> = BTreeMap::new();
    for k in 0..run.len() {
        by_run.entry(run[k] as u64).or_insert((success[k], Vec::new())).1.push(k);
    }
    let mut views = Vec::new();
    for (run_index, (won, rows)) in by_run {
        let outcome = if won { "success" } else { "failure" };
        if won != herded {
            continue;
        }
        let n = c.n_agents;
        let mut sheep = vec![Vec::new(); n];
        let mut dog = Vec::new();
        let mut last = 0.0f64;
        for k in rows {
            let i = index[k] as usize;
            last = last.max(step[k]);
            if i < n {
                sheep[i].push((x[k], y[k]));
            } else {
                dog.push((x[k], y[k]));
            }
        }
        let all = sheep.iter().flatten().chain(&dog).copied();
        let (lo, hi) = all.fold((-12.0f64, 12.0f64), |(lo, hi), (px, py)| {
            (lo.min(px).min(py), hi.max(px).max(py))
        });
        views.push((won, TrajectoryInput {
            title: format!(
                "{}, N = {n}, n = {}, run {run_index} ({outcome})",
                c.reading, c.n_nearest
            ),
            field_size: hi - lo + 10.0,
            origin: lo - 5.0,
            goal: (0.0, 0.0),
            goal_radius: 10.0,
            steps: last as u32,
            dog,
            sheep,
        }));
    }
    Ok(views)
}

fn readings<'c, 'a: 'c>(cells: impl IntoIterator<Item = &'c ModelCell<'a>>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for c in cells {
        if !out.contains(&c.reading) {
            out.push(c.reading.clone());
        }
    }
    out
}

fn write_map(b: &mut Builder<'_>, cells: &[ModelCell<'_>]) -> Result<(), ReportError> {
    let mut t = Table::new(
        "strombom_2014_map",
        "The success map: success within 8,000 steps per (N, n)",
        &[
            "reading",
            "N",
            "n",
            "runs",
            "herded",
            "success (%)",
            "95% CI low (%)",
            "95% CI high (%)",
            "steps, solved (mean)",
            "steps, solved (median)",
            "collecting (% of moving steps)",
        ],
    )
    .with_note(
        "Exact (Clopper–Pearson) 95% interval of each cell's success rate; steps over the \
         runs that were herded; collecting is the share of the shepherd's moving steps spent \
         collecting rather than driving, over all runs.",
    );
    let mut sorted: Vec<&ModelCell<'_>> = cells.iter().collect();
    let order = readings(cells);
    sorted.sort_by_key(|c| {
        let r = order.iter().position(|x| *x == c.reading);
        (r, c.n_agents, c.n_nearest)
    });
    for c in &sorted {
        let (low, high) = clopper_pearson(c.successes(), c.success.len());
        let solved = c.solved_steps();
        let collect = c.collect_share.iter().sum::<f64>() / c.collect_share.len().max(1) as f64;
        t.push(vec![
            Value::text(c.reading.clone()),
            Value::Count(c.n_agents),
            Value::Count(c.n_nearest),
            Value::Count(c.success.len()),
            Value::Count(c.successes()),
            Value::Num(100.0 * c.rate()),
            Value::Num(100.0 * low),
            Value::Num(100.0 * high),
            Value::Num(mean(&solved)),
            Value::Num(quantile_r8(&solved, 0.5)),
            Value::Num(100.0 * collect),
        ]);
    }

    let mut panels = Vec::new();
    for reading in &order {
        let of: Vec<&&ModelCell<'_>> = sorted.iter().filter(|c| &c.reading == reading).collect();
        let mut ns: Vec<usize> = of.iter().map(|c| c.n_agents).collect();
        ns.dedup();
        if ns.len() < 2 {
            continue;
        }
        let mut ks: Vec<usize> = of.iter().map(|c| c.n_nearest).collect();
        ks.sort_unstable();
        ks.dedup();
        let at = |v: &[usize], x: usize| v.iter().position(|y| *y == x).unwrap_or(0);
        panels.push(MapPanel {
            title: reading.clone(),
            cells: of
                .iter()
                .map(|c| (at(&ns, c.n_agents), at(&ks, c.n_nearest), c.rate()))
                .collect(),
            n_agents: ns,
            n_nearest: ks,
        });
    }
    if !panels.is_empty() {
        b.figure(
            &SuccessMap { panels },
            "fig_strombom_2014_map",
            "The success map of Strömbom et al. (2014)'s model under our shepherd, as their \
             Fig. 3: per flock size N (columns) and number of nearest neighbours n (rows), the \
             share of runs herded within 8,000 steps (in %, white 0 to dark blue 100), one \
             panel per reading; n ≥ N is not a cell."
                .to_string(),
        )?;
    }
    b.table(t);
    write_boundary(b, &sorted, &order);
    describe_map(b, &sorted, &order);
    write_readings(b, &sorted);
    Ok(())
}

/// Where one reading's map crosses at one N.
struct Crossing {
    n_agents: usize,
    /// The largest n such that it and every smaller n measured were herded in ≤ 10%.
    fails_to: Option<usize>,
    /// The smallest n such that it and every larger n measured were herded in ≥ 90%.
    succeeds_from: Option<usize>,
    /// Success at n = N − 1 (NaN when not measured).
    full: f64,
}

/// Per N of one reading's cells (sorted by N, then n), where the map crosses.
fn crossings(cells: &[&ModelCell<'_>]) -> Vec<Crossing> {
    let mut by_n: BTreeMap<usize, Vec<&ModelCell<'_>>> = BTreeMap::new();
    for c in cells {
        by_n.entry(c.n_agents).or_default().push(c);
    }
    by_n.into_iter()
        .map(|(n_agents, cells)| Crossing {
            n_agents,
            fails_to: cells
                .iter()
                .take_while(|c| c.rate() <= 0.1)
                .last()
                .map(|c| c.n_nearest),
            succeeds_from: cells
                .iter()
                .rev()
                .take_while(|c| c.rate() >= 0.9)
                .last()
                .map(|c| c.n_nearest),
            full: cells
                .iter()
                .find(|c| c.n_nearest + 1 == n_agents)
                .map_or(f64::NAN, |c| 100.0 * c.rate()),
        })
        .collect()
}

/// "4 at N = 10, 9 at N = 20, none at N = 30": a crossing per N in plain words.
fn per_n(crossings: &[Crossing], at: impl Fn(&Crossing) -> Option<usize>) -> String {
    crossings
        .iter()
        .map(|c| {
            let n = at(c).map_or("none".to_string(), |n| format!("n = {n}"));
            format!("{n} at N = {}", c.n_agents)
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The map of each reading in plain words: where herding always succeeds, where it fails.
fn describe_map(b: &mut Builder<'_>, sorted: &[&ModelCell<'_>], order: &[String]) {
    let mut lines = Vec::new();
    for reading in order {
        let cells: Vec<&ModelCell<'_>> =
            sorted.iter().copied().filter(|c| &c.reading == reading).collect();
        let found = crossings(&cells);
        if found.len() < 2 {
            continue;
        }
        let full: Vec<f64> = found.iter().map(|c| c.full).filter(|v| !v.is_nan()).collect();
        let (lo, hi) = full.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
        lines.push(format!(
            "`{reading}`: with every agent attracted to the whole flock (n = N − 1) {} % of \
             runs were herded; herding succeeded in at least 90 % of runs from {}; it failed \
             (at most 10 %) up to {}.",
            if lo == hi {
                Value::Num(lo).display()
            } else {
                format!("{} to {}", Value::Num(lo).display(), Value::Num(hi).display())
            },
            per_n(&found, |c| c.succeeds_from),
            per_n(&found, |c| c.fails_to),
        ));
    }
    if !lines.is_empty() {
        b.paragraph(
            "In plain words (from the boundary table: \"from n\" means that n and \
             every larger n measured; \"up to n\" that n and every smaller one):",
        );
        b.bullets(lines);
    }
}

/// Per reading and N: the smallest n from which every larger n measured is herded in at
/// least 90% of runs, and the largest n at or below which every cell is herded in at most
/// 10%.
fn write_boundary(b: &mut Builder<'_>, sorted: &[&ModelCell<'_>], order: &[String]) {
    let mut t = Table::new(
        "strombom_2014_boundary",
        "Where the map crosses from failure to success",
        &[
            "reading",
            "N",
            "n measured",
            "largest n with ≤ 10% below it",
            "smallest n with ≥ 90% above it",
            "success at n = N − 1 (%)",
        ],
    )
    .with_note(
        "Per N, the largest n such that it and every smaller n measured were herded in at \
         most 10% of runs, and the smallest n such that it and every larger n measured were \
         herded in at least 90% (– when none); n measured lists the grid.",
    );
    for reading in order {
        let cells: Vec<&ModelCell<'_>> =
            sorted.iter().copied().filter(|c| &c.reading == reading).collect();
        for c in crossings(&cells) {
            let measured: Vec<String> = cells
                .iter()
                .filter(|x| x.n_agents == c.n_agents)
                .map(|x| x.n_nearest.to_string())
                .collect();
            let count = |v: Option<usize>| v.map_or(Value::Num(f64::NAN), Value::Count);
            t.push(vec![
                Value::text(reading.clone()),
                Value::Count(c.n_agents),
                Value::text(measured.join(", ")),
                count(c.fails_to),
                count(c.succeeds_from),
                Value::Num(c.full),
            ]);
        }
    }
    b.table(t);
}

/// Every reading other than the first (the default) beside the first at the same (N, n).
fn write_readings(b: &mut Builder<'_>, sorted: &[&ModelCell<'_>]) {
    let Some(first) = sorted.first().map(|c| c.reading.clone()) else {
        return;
    };
    let base: BTreeMap<(usize, usize), &ModelCell<'_>> = sorted
        .iter()
        .filter(|c| c.reading == first)
        .map(|c| ((c.n_agents, c.n_nearest), *c))
        .collect();
    let mut t = Table::new(
        "strombom_2014_readings",
        &format!("The open readings beside `{first}`, on the same starts"),
        &[
            "reading",
            "N",
            "n",
            "runs",
            "success (%)",
            &format!("success, {first} (%)"),
            "difference (points)",
            "steps, solved (mean)",
            &format!("steps, solved, {first} (mean)"),
        ],
    )
    .with_note(
        "Each reading changes one open point of the record (docs/model.md §9) and runs the \
         same starts as the default; the difference is descriptive (one fixed algorithm, \
         no test).",
    );
    for c in sorted.iter().filter(|c| c.reading != first) {
        let Some(d) = base.get(&(c.n_agents, c.n_nearest)) else {
            continue;
        };
        t.push(vec![
            Value::text(c.reading.clone()),
            Value::Count(c.n_agents),
            Value::Count(c.n_nearest),
            Value::Count(c.success.len()),
            Value::Num(100.0 * c.rate()),
            Value::Num(100.0 * d.rate()),
            Value::Num(100.0 * (c.rate() - d.rate())),
            Value::Num(mean(&c.solved_steps())),
            Value::Num(mean(&d.solved_steps())),
        ]);
    }
    if t.rows.is_empty() {
        return;
    }
    b.table(t);
    let mut lines = Vec::new();
    let order = readings(sorted.iter().copied());
    for reading in order.iter().filter(|r| **r != first) {
        let pairs: Vec<(&ModelCell<'_>, &ModelCell<'_>)> = sorted
            .iter()
            .filter(|c| &c.reading == reading)
            .filter_map(|c| base.get(&(c.n_agents, c.n_nearest)).map(|d| (*c, *d)))
            .collect();
        if pairs.is_empty() {
            continue;
        }
        let diffs: Vec<f64> = pairs.iter().map(|(c, d)| 100.0 * (c.rate() - d.rate())).collect();
        let (lo, hi) = diffs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
        let mine: Vec<&ModelCell<'_>> = pairs.iter().map(|p| p.0).collect();
        let theirs: Vec<&ModelCell<'_>> = pairs.iter().map(|p| p.1).collect();
        let (a, d) = (crossings(&mine), crossings(&theirs));
        lines.push(format!(
            "`{reading}` against `{first}` over the {} cells both ran: success {} to {} \
             points apart (mean {}); at least 90 % from {} against {}.",
            pairs.len(),
            Value::Num(lo).display(),
            Value::Num(hi).display(),
            Value::Num(mean(&diffs)).display(),
            per_n(&a, |c| c.succeeds_from),
            per_n(&d, |c| c.succeeds_from),
        ));
    }
    if !lines.is_empty() {
        b.paragraph("How each open reading moves the map, in plain words:");
        b.bullets(lines);
    }
}

fn write_distance(
    b: &mut Builder<'_>,
    cells: &[ModelCell<'_>],
    resamples: usize,
) -> Result<(), ReportError> {
    let mut sorted: Vec<&ModelCell<'_>> = cells.iter().collect();
    sorted.sort_by(|a, c| a.distance.partial_cmp(&c.distance).unwrap_or(std::cmp::Ordering::Equal));
    let mut t = Table::new(
        "strombom_2014_distance",
        "The distance study: the flock started at distance l from the target",
        &[
            "reading",
            "N",
            "n",
            "l",
            "runs",
            "success (%)",
            "95% CI low (%)",
            "95% CI high (%)",
            "steps, solved (mean)",
            "95% CI low",
            "95% CI high",
        ],
    )
    .with_note(
        "The flock starts collected (uniform in the disc of radius f(N) about a centre at \
         distance l), the shepherd at the driving distance beside it (docs/model.md §9). \
         Exact 95% interval of the success rate; bootstrap 95% interval of the mean time \
         over the herded runs.",
    );
    let mut points = Vec::new();
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for c in &sorted {
        let l = c.distance.unwrap_or(f64::NAN);
        let (low, high) = clopper_pearson(c.successes(), c.success.len());
        let solved = c.solved_steps();
        let d = describe(
            &solved,
            &BootstrapSpec::new(&format!("{}/steps", c.input.cell_id), resamples),
        );
        for s in &solved {
            xs.push(l);
            ys.push(*s);
        }
        points.push(DistancePoint {
            distance: l,
            success: (c.rate(), low, high),
            steps: (d.mean, d.ci_low, d.ci_high),
        });
        t.push(vec![
            Value::text(c.reading.clone()),
            Value::Count(c.n_agents),
            Value::Count(c.n_nearest),
            Value::Num(l),
            Value::Count(c.success.len()),
            Value::Num(100.0 * c.rate()),
            Value::Num(100.0 * low),
            Value::Num(100.0 * high),
            Value::Num(d.mean),
            Value::Num(d.ci_low),
            Value::Num(d.ci_high),
        ]);
    }
    let fit = least_squares(&xs, &ys);
    b.figure(
        &DistancePlot {
            points,
            fit: fit.map(|(a, s, _)| (a, s)),
        },
        "fig_strombom_2014_distance",
        "The distance study: success (left, exact 95% intervals) and mean steps to success \
         over the herded runs (right, bootstrap 95% intervals, with the least-squares line \
         over every herded run) against the start distance l."
            .to_string(),
    )?;
    b.table(t);
    if let Some((a, slope, r2)) = fit {
        b.paragraph(format!(
            "Least squares over the {} herded runs: steps = {} + {} · l (R² = {}), that is \
             {} steps per unit of distance.",
            xs.len(),
            Value::Num(a).display(),
            Value::Num(slope).display(),
            Value::Num(r2).display(),
            Value::Num(slope).display(),
        ));
    }
    Ok(())
}

/// The mean (NaN for none).
fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// `y = a + b·x` by least squares, with R²; `None` without two distinct x.
fn least_squares(x: &[f64], y: &[f64]) -> Option<(f64, f64, f64)> {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let syy: f64 = y.iter().map(|v| (v - my).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    if x.len() < 2 || sxx <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    let r2 = if syy > 0.0 { sxy * sxy / (sxx * syy) } else { 1.0 };
    Some((my - slope * mx, slope, r2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_squares_recovers_a_line() {
        let x = [10.0, 50.0, 100.0, 200.0];
        let y: Vec<f64> = x.iter().map(|l| 300.0 + 2.5 * l).collect();
        let (a, b, r2) = least_squares(&x, &y).unwrap();
        assert!((a - 300.0).abs() < 1e-9 && (b - 2.5).abs() < 1e-12 && (r2 - 1.0).abs() < 1e-12);
        assert!(least_squares(&[1.0, 1.0], &[2.0, 3.0]).is_none());
    }
}
