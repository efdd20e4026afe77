//! The paper's behavioural claims as measurements, per selector and world of
//! `experiments/split-starts.toml`: the collect share per fifth of scenario time (Fig. 4;
//! the paper: about 60 % collect in the first fifth in the main env, its simplified-env
//! policies "rarely" collect), and, over the decisions taken while the flock is split, the
//! share of drive decisions by the largest cluster's distance to the goal and by the
//! distance between clusters (the paper: its policies "drive sub-clusters without collecting
//! them when at least one is very close to the goal or when sub-clusters are very distant
//! from each other", §6.2.2). Decision-level shares are descriptive (decisions of one
//! episode are not independent). Written only where [`super::split_starts`] is.

use super::behaviour_claims::{SUB_CLUSTERS_FAR_APART, SUB_CLUSTERS_NEAR_GOAL, SUB_CLUSTERS_SECTION};
use super::ledger::{Claim, ClaimVerdict, TestedClaim};
use super::paper::Role;
use super::split_starts::{held, split_runs, world_groups};
use super::{Adjusted, Builder, Inputs, Study};
use crate::run_level::{against_number_within, POINTS_MARGIN};
use crate::stats::{Better, Verdict};
use crate::error::ReportError;
use crate::mode_shares::{mode_shares, ModeShares};
use crate::runs::DecisionLog;
use crate::table::{Table, Value};

/// Fig. 4's intervals.
const FIFTHS: usize = 5;
/// Bins of ‖LCCM − P_G‖ (upper bounds; L = 200, R_G = 15.8): at the goal, near, mid-field,
/// far. Chosen before any split-world result was seen.
const GOAL_BINS: [f64; 4] = [25.0, 50.0, 100.0, f64::INFINITY];
/// Bins of the LCCM's distance to the nearest other cluster's centroid (upper bounds; two
/// groups start at least 60 + 30 apart, R_Λ = 55).
const GAP_BINS: [f64; 4] = [75.0, 100.0, 150.0, f64::INFINITY];

/// Drive share of split decisions in one bin.
struct Bin {
    upper: f64,
    decisions: usize,
    drive: usize,
}

/// One selector's split decisions, binned.
struct SplitDrive {
    k: u64,
    label: String,
    by_goal: Vec<Bin>,
    by_gap: Vec<Bin>,
    refused: Option<(usize, usize)>,
}

pub struct SplitFindings {
    shares: Vec<(u64, ModeShares)>,
    split: Vec<SplitDrive>,
    claims: Vec<TestedClaim>,
}

pub struct SplitBehaviour;

fn bins(uppers: &[f64]) -> Vec<Bin> {
    uppers
        .iter()
        .map(|&upper| Bin {
            upper,
            decisions: 0,
            drive: 0,
        })
        .collect()
}

fn add(bins: &mut [Bin], value: f64, drive: bool) {
    if let Some(b) = bins.iter_mut().find(|b| value < b.upper) {
        b.decisions += 1;
        b.drive += usize::from(drive);
    }
}

/// The split decisions of one group's logs, binned; and its refusals, if logged.
fn split_drive(k: u64, label: String, logs: &[&DecisionLog]) -> SplitDrive {
    let (mut by_goal, mut by_gap) = (bins(&GOAL_BINS), bins(&GAP_BINS));
    let (mut refused, mut decisions, mut logged_refusals) = (0, 0, false);
    for e in logs.iter().flat_map(|l| &l.episodes) {
        if let Some(r) = &e.refused {
            logged_refusals = true;
            refused += r.iter().filter(|&&x| x).count();
            decisions += r.len();
        }
        let Some(geometry) = &e.geometry else {
            continue;
        };
        for (g, &(_, collect)) in geometry.iter().zip(&e.decisions) {
            if g.clusters >= 2.0 {
                add(&mut by_goal, g.lccm_goal, !collect);
                add(&mut by_gap, g.cluster_gap, !collect);
            }
        }
    }
    SplitDrive {
        k,
        label,
        by_goal,
        by_gap,
        refused: logged_refusals.then_some((refused, decisions)),
    }
}

impl Study for SplitBehaviour {
    const NAME: &'static str = "split-behaviour";
    type Findings<'a> = Option<SplitFindings>;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        if split_runs(inputs).is_none() {
            return Ok(None);
        }
        let logs: Vec<&DecisionLog> = inputs
            .runs
            .mode_decisions
            .iter()
            .chain(&inputs.runs.selector_decisions)
            .collect();
        let mut worlds: Vec<u64> = logs.iter().map(|l| world_groups(&l.group)).collect();
        worlds.sort_unstable();
        worlds.dedup();
        let (mut shares, mut split) = (Vec::new(), Vec::new());
        for &k in &worlds {
            // Fig. 4's horizon per world: the longest learned episode of that world.
            let of_world: Vec<DecisionLog> = logs
                .iter()
                .filter(|l| world_groups(&l.group) == k && held(&l.group) == "run")
                .map(|l| (*l).clone())
                .collect();
            shares.extend(mode_shares(&of_world, FIFTHS).into_iter().map(|s| (k, s)));
            let mut labels: Vec<(String, String)> = logs
                .iter()
                .filter(|l| world_groups(&l.group) == k && l.env == "main")
                .map(|l| (l.group.label(), l.env.clone()))
                .collect();
            labels.sort();
            labels.dedup();
            for (label, _) in labels {
                let members: Vec<&DecisionLog> = logs
                    .iter()
                    .filter(|l| {
                        world_groups(&l.group) == k && l.env == "main" && l.group.label() == label
                    })
                    .copied()
                    .collect();
                split.push(split_drive(k, label, &members));
            }
        }
        let claims = sub_cluster_claims(inputs, &logs);
        Ok(Some(SplitFindings {
            shares,
            split,
            claims,
        }))
    }

    fn claims(findings: &Self::Findings<'_>, family: &Adjusted) -> Vec<Claim> {
        findings
            .iter()
            .flat_map(|f| &f.claims)
            .map(|c| c.row(family))
            .collect()
    }

    fn write(b: &mut Builder<'_>, findings: &Self::Findings<'_>) -> Result<(), ReportError> {
        if let Some(f) = findings {
            write(b, f);
        }
        Ok(())
    }
}

/// The drive share (%) of the decisions in `bins[pick]` minus that of the other bins; NaN
/// where either side has no decision.
fn drive_contrast(bins: &[Bin], pick: usize) -> f64 {
    let share = |drive: usize, decisions: usize| {
        if decisions == 0 {
            f64::NAN
        } else {
            100.0 * drive as f64 / decisions as f64
        }
    };
    let (mut drive, mut decisions) = (0, 0);
    for (_, b) in bins.iter().enumerate().filter(|(k, _)| *k != pick) {
        drive += b.drive;
        decisions += b.decisions;
    }
    share(bins[pick].drive, bins[pick].decisions) - share(drive, decisions)
}

/// More driving where the claim says: reproduced; less: opposite.
fn drives_more(v: Verdict) -> ClaimVerdict {
    match v {
        Verdict::Better => ClaimVerdict::Reproduced,
        Verdict::Worse => ClaimVerdict::Opposite,
        Verdict::Equivalent => ClaimVerdict::NotReproduced,
        _ => ClaimVerdict::Inconclusive,
    }
}

/// Per split world (k ≥ 2) and learned group of the paper's protocol (sampled, no drive
/// offset, held = run), main env: each run's drive share of its split decisions in the
/// nearest goal bin (and the farthest gap bin) minus its share elsewhere, against 0 by a
/// one-sample run-level t-test with its TOST within ±2 points, registered in the family.
/// The extreme bins, because the paper says "very" close and "very" distant.
fn sub_cluster_claims(inputs: &Inputs<'_>, logs: &[&DecisionLog]) -> Vec<TestedClaim> {
    let mut keys: Vec<(u64, crate::group::Group)> = logs
        .iter()
        .filter(|l| {
            l.env == "main"
                && world_groups(&l.group) > 1
                && l.group.is_learned()
                && held(&l.group) == "run"
                && Role::of(&l.group) == Some(Role::Faithful)
        })
        .map(|l| (world_groups(&l.group), l.group.clone()))
        .collect();
    keys.sort();
    keys.dedup();
    let mut out = Vec::new();
    for (k, group) in keys {
        let per_run: Vec<SplitDrive> = logs
            .iter()
            .filter(|l| l.env == "main" && l.group == group)
            .map(|l| split_drive(k, group.label(), &[l]))
            .collect();
        for (claim, label, source, values) in [
            (
                SUB_CLUSTERS_NEAR_GOAL,
                "drive share of split decisions with ‖LCCM − P_G‖ < 25, minus elsewhere (points)",
                "split_drive_by_goal",
                per_run.iter().map(|s| drive_contrast(&s.by_goal, 0)).collect::<Vec<_>>(),
            ),
            (
                SUB_CLUSTERS_FAR_APART,
                "drive share of split decisions with a cluster gap ≥ 150, minus elsewhere (points)",
                "split_drive_by_gap",
                per_run
                    .iter()
                    .map(|s| drive_contrast(&s.by_gap, GAP_BINS.len() - 1))
                    .collect(),
            ),
        ] {
            let values: Vec<f64> = values.into_iter().filter(|v| !v.is_nan()).collect();
            if values.is_empty() {
                continue;
            }
            let result = against_number_within(&values, 0.0, POINTS_MARGIN);
            out.push(TestedClaim {
                claim,
                section: SUB_CLUSTERS_SECTION,
                label,
                better: Better::Higher,
                tested: inputs.family.register(&result),
                result,
                sides: (format!("{} at k = {k}", group.label()), "no difference".to_string()),
                source,
                reading: drives_more,
                herding: true,
            });
        }
    }
    out
}

fn percent(part: usize, whole: usize) -> Value {
    Value::Num(if whole == 0 {
        f64::NAN
    } else {
        100.0 * part as f64 / whole as f64
    })
}

fn write(b: &mut Builder<'_>, f: &SplitFindings) {
    b.heading(3, "The paper's behaviours, measured in each world");
    let mut t = Table::new(
        "split_collect_fifths",
        "Collect share (%) of the decisions in force, per fifth of scenario time (Fig. 4), per world",
        &[
            "k", "env", "group", "episodes", "1st fifth", "2nd", "3rd", "4th", "5th",
        ],
    )
    .with_note(
        "The paper: about 60 % collect in the first fifth (main env); its simplified-env \
         policies \"rarely\" collect. Collect / (collect + drive) among the episodes still \
         running in the interval; the horizon is the longest learned episode of the world; \
         held = run only.",
    );
    for (k, s) in &f.shares {
        let mut row = vec![
            Value::Count(*k as usize),
            Value::text(s.env.clone()),
            Value::text(s.group.label()),
            Value::Count(s.episodes),
        ];
        row.extend(s.intervals.iter().map(|i| Value::Num(i.collect_share())));
        t.push(row);
    }
    b.table(t);
    let header = |what: &str, uppers: &[f64]| -> Vec<String> {
        let mut h = vec!["k".to_string(), "group".to_string()];
        let mut lower = 0.0;
        for u in uppers {
            let range = if u.is_finite() {
                format!("{lower}–{u}")
            } else {
                format!("≥ {lower}")
            };
            h.push(format!("{what} {range}: drive (%)"));
            h.push(format!("{what} {range}: decisions"));
            lower = *u;
        }
        h
    };
    for (stem, title, what, uppers, pick) in [
        (
            "split_drive_by_goal",
            "Drive share of the decisions taken while the flock is split, by the largest cluster's distance to the goal",
            "‖LCCM − P_G‖",
            &GOAL_BINS[..],
            (|s: &SplitDrive| &s.by_goal) as fn(&SplitDrive) -> &Vec<Bin>,
        ),
        (
            "split_drive_by_gap",
            "Drive share of the decisions taken while the flock is split, by the distance between clusters",
            "cluster gap",
            &GAP_BINS[..],
            |s: &SplitDrive| &s.by_gap,
        ),
    ] {
        let h = header(what, uppers);
        let h: Vec<&str> = h.iter().map(String::as_str).collect();
        let mut t = Table::new(stem, title, &h).with_note(
            "Descriptive (decisions, not runs, are counted). The paper: sub-clusters are \
             driven without collecting when one is very close to the goal or they are far \
             apart, so the drive share should rise in the first bins of the goal distance \
             and the last bins of the gap. Cluster gap: the LCCM's distance to the nearest \
             other cluster's centroid.",
        );
        for s in f.split.iter().filter(|s| pick(s).iter().any(|b| b.decisions > 0)) {
            let mut row = vec![Value::Count(s.k as usize), Value::text(s.label.clone())];
            for bin in pick(s) {
                row.push(percent(bin.drive, bin.decisions));
                row.push(Value::Count(bin.decisions));
            }
            t.push(row);
        }
        b.table(t);
    }
    let mut t = Table::new(
        "split_refusals",
        "Decisions refused under `options.held = \"refuse\"` (the chosen option's Eq. 4 already held)",
        &["k", "group", "decisions", "refused", "refused (%)"],
    );
    for s in &f.split {
        if let Some((refused, decisions)) = s.refused {
            t.push(vec![
                Value::Count(s.k as usize),
                Value::text(s.label.clone()),
                Value::Count(decisions),
                Value::Count(refused),
                percent(refused, decisions),
            ]);
        }
    }
    b.table(t);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_contrast_is_the_bin_s_drive_share_minus_the_rest_s() {
        let mut b = bins(&GOAL_BINS);
        // Near the goal: 3 of 4 drive; elsewhere 1 of 4 (75 − 25 = 50 points).
        for (value, drive) in [
            (10.0, true),
            (10.0, true),
            (20.0, true),
            (20.0, false),
            (60.0, true),
            (60.0, false),
            (120.0, false),
            (300.0, false),
        ] {
            add(&mut b, value, drive);
        }
        assert_eq!(drive_contrast(&b, 0), 50.0);
        assert!(drive_contrast(&bins(&GOAL_BINS), 0).is_nan());
        assert_eq!(drives_more(Verdict::Worse), ClaimVerdict::Opposite);
    }
}
