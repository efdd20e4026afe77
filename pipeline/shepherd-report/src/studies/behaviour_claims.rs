//! The ledger rows of the paper's behavioural claims (Fig. 4 and §6.2.2, §7) in the paper's
//! world, each run by run: the collect share of the first fifth of scenario time against
//! its "about 60 %", the simplified env's "rarely" collect, and the sub-clusters it drives,
//! which its world cannot show (the flock starts as one cluster; they are tested in the
//! worlds of [`super::split_behaviour`]). The per-run shares are the table
//! `mode_collect_runs`.

use super::ledger::{Claim, ClaimVerdict, TestedClaim};
use super::paper::Role;
use super::paper_claims::matches;
use super::split_starts::{held, world_groups};
use super::{Builder, Inputs};
use crate::group::Group;
use crate::mode_shares::run_shares;
use crate::paper;
use crate::run_level::{against_number_within, POINTS_MARGIN};
use crate::runs::{DecisionLog, EvalRun};
use crate::stats::{Better, Verdict};
use crate::table::{Table, Value};
use crate::world::World;

/// Fig. 4's intervals: fifths of scenario time.
const FIFTHS: usize = 5;

/// "Rarely" read as a number: fewer than one decision in ten collects. Fixed from the
/// word's ordinary sense, before any simplified-env share was looked at.
pub const RARELY: f64 = 10.0;

/// The table the rows come from.
const SOURCE: &str = "mode_collect_runs";

/// One evaluation run's collect shares.
pub struct RunShare {
    pub env: String,
    pub group: Group,
    pub cell_id: String,
    pub episodes: usize,
    /// Collect share (%) of the decisions in force in the first fifth.
    pub first_fifth: f64,
    /// Collect share (%) of all the run's decisions.
    pub overall: f64,
    /// Scenarios of the run that started as more than one cluster, and how many were
    /// recorded (`None` where the table has no `initial_clusters`).
    pub split_starts: Option<(usize, usize)>,
}

/// What the behavioural rows rest on.
pub struct Fig4Claims {
    pub runs: Vec<RunShare>,
    pub tested: Vec<TestedClaim>,
    pub untested: Vec<Claim>,
}

/// A learned group of the paper's world and protocol: Table 3's main world started as one
/// square (k = 1), modes sampled, no drive offset, held options run.
fn paper_protocol(g: &Group) -> bool {
    g.is_learned()
        && World::is_table3_main(g.world)
        && world_groups(g) == 1
        && Role::of(g) == Some(Role::Faithful)
        && held(g) == "run"
}

/// The collect share (%) of all decisions in `log`; NaN without decisions.
fn overall_collect(log: &DecisionLog) -> f64 {
    let (mut collect, mut all) = (0usize, 0usize);
    for e in &log.episodes {
        all += e.decisions.len();
        collect += e.decisions.iter().filter(|(_, c)| *c).count();
    }
    if all == 0 {
        f64::NAN
    } else {
        100.0 * collect as f64 / all as f64
    }
}

fn split_starts_of(eval: Option<&EvalRun>) -> Option<(usize, usize)> {
    let clusters = eval?.initial_clusters.as_ref()?;
    Some((
        clusters.iter().filter(|c| **c > 1.0).count(),
        clusters.len(),
    ))
}

/// "Rarely": below [`RARELY`] (lower is the claim's direction).
fn rarely(v: Verdict) -> ClaimVerdict {
    match v {
        Verdict::Better => ClaimVerdict::Reproduced,
        Verdict::Worse | Verdict::Equivalent => ClaimVerdict::NotReproduced,
        _ => ClaimVerdict::Inconclusive,
    }
}

/// The paper-world rows: per learned group of the paper's protocol, its runs' first-fifth
/// collect share (main env) against 60 %, its runs' collect share (simplified env) against
/// [`RARELY`] (each a one-sample run-level t-test with its TOST within ±2 points,
/// registered in the report's family), and the sub-cluster claim, not testable here.
pub fn fig4(inputs: &Inputs<'_>) -> Fig4Claims {
    let logs: Vec<DecisionLog> = inputs
        .runs
        .mode_decisions
        .iter()
        .filter(|l| paper_protocol(&l.group))
        .cloned()
        .collect();
    let eval_of = |cell: &str| inputs.runs.mode_eval.iter().find(|r| r.cell_id == cell);
    let runs: Vec<RunShare> = logs
        .iter()
        .zip(run_shares(&logs, FIFTHS))
        .map(|(l, s)| RunShare {
            env: l.env.clone(),
            group: l.group.clone(),
            cell_id: l.cell_id.clone(),
            episodes: s.episodes,
            first_fifth: s.intervals.first().map_or(f64::NAN, |i| i.collect_share()),
            overall: overall_collect(l),
            split_starts: split_starts_of(eval_of(&l.cell_id)),
        })
        .collect();
    let mut groups: Vec<(&str, &Group)> = runs.iter().map(|r| (r.env.as_str(), &r.group)).collect();
    groups.sort();
    groups.dedup();
    let mut tested = Vec::new();
    for (env, group) in groups {
        let of = |pick: fn(&RunShare) -> f64| -> Vec<f64> {
            runs.iter()
                .filter(|r| r.env == env && &r.group == group)
                .map(pick)
                .filter(|v| !v.is_nan())
                .collect()
        };
        let (claim, section, label, better, number, values, reading, against): (
            _,
            _,
            _,
            _,
            _,
            _,
            fn(Verdict) -> ClaimVerdict,
            _,
        ) = match env {
            "main" => (
                "about 60% of the decisions collect in the first fifth of scenario time (main env)",
                paper::MODE_MAIN_FIRST_INTERVAL_COLLECT.source,
                "collect share of the decisions in the first fifth (%)",
                Better::Higher,
                paper::MODE_MAIN_FIRST_INTERVAL_COLLECT.mean,
                of(|r| r.first_fifth),
                matches,
                "the paper's",
            ),
            "simplified" => (
                "in the simplified env the policies rarely collect",
                "§6.2.2, Fig. 4 (\"rarely\", read as below 10% of decisions)",
                "collect share of all decisions (%)",
                Better::Lower,
                RARELY,
                of(|r| r.overall),
                rarely,
                "\"rarely\" (10%)",
            ),
            _ => continue,
        };
        if values.is_empty() {
            continue;
        }
        let result = against_number_within(&values, number, POINTS_MARGIN);
        tested.push(TestedClaim {
            claim,
            section,
            label,
            better,
            tested: inputs.family.register(&result),
            result,
            sides: (group.label(), against.to_string()),
            source: SOURCE,
            reading,
            herding: true,
        });
    }
    let untested = sub_clusters_untestable(&runs).into_iter().collect();
    Fig4Claims {
        runs,
        tested,
        untested,
    }
}

/// The claim of [`super::split_behaviour`]'s tests, quoted.
pub const SUB_CLUSTERS_NEAR_GOAL: &str =
    "sub-clusters are driven without collecting them when at least one is very close to the goal";
pub const SUB_CLUSTERS_FAR_APART: &str =
    "sub-clusters are driven without collecting them when they are very distant from each other";
pub const SUB_CLUSTERS_SECTION: &str = "§6.2.2, §7";

/// In the paper's world the flock does not start split: the sub-cluster claim cannot show.
fn sub_clusters_untestable(runs: &[RunShare]) -> Option<Claim> {
    let main: Vec<&RunShare> = runs.iter().filter(|r| r.env == "main").collect();
    if main.is_empty() {
        return None;
    }
    let recorded: Vec<(usize, usize)> = main.iter().filter_map(|r| r.split_starts).collect();
    let measurement = if recorded.is_empty() {
        "main env, the paper's start: initial clusters not recorded".to_string()
    } else {
        let split: usize = recorded.iter().map(|r| r.0).sum();
        let all: usize = recorded.iter().map(|r| r.1).sum();
        format!("main env, the paper's start: {split} of {all} evaluation episodes start as more than one cluster")
    };
    Some(Claim {
        claim: "sub-clusters are driven without collecting them when at least one is very close \
                to the goal or when they are very distant from each other",
        section: SUB_CLUSTERS_SECTION,
        measurement,
        test: "none: a run-level test needs decisions taken while the flock is split".to_string(),
        verdict: ClaimVerdict::NotTestable(
            "in the paper's world (k = 1) the flock starts as one square; tested in the \
             split-start worlds (k ≥ 2, experiments/split-starts.toml, the split_drive_by_goal \
             and split_drive_by_gap tables)"
                .to_string(),
        ),
        source: format!("tables/{SOURCE}.csv"),
        herding: true,
    })
}

/// The per-run shares the rows rest on.
pub fn write_runs(b: &mut Builder<'_>, f: &Fig4Claims) {
    if f.runs.is_empty() {
        return;
    }
    let mut t = Table::new(
        SOURCE,
        "Collect share per evaluation run, learned selectors of the paper's protocol in its world",
        &[
            "env",
            "group",
            "run",
            "episodes",
            "first fifth: collect (%)",
            "all decisions: collect (%)",
            "episodes starting split",
            "episodes with initial clusters recorded",
        ],
    )
    .with_note(
        "The claims ledger's unit: one value per run. First fifth as Fig. 4 (the decisions \
         in force among the episodes still running, the horizon the longest learned episode \
         of the env); all decisions: collect decisions over all decisions of the run.",
    );
    for r in &f.runs {
        let (split, recorded) = r
            .split_starts
            .map_or((f64::NAN, f64::NAN), |(s, n)| (s as f64, n as f64));
        t.push(vec![
            Value::text(r.env.clone()),
            Value::text(r.group.label()),
            Value::text(r.cell_id.clone()),
            Value::Count(r.episodes),
            Value::Num(r.first_fifth),
            Value::Num(r.overall),
            Value::Num(split),
            Value::Num(recorded),
        ]);
    }
    b.table(t);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::EpisodeDecisions;

    #[test]
    fn rarely_is_below_ten_percent_and_the_overall_share_counts_decisions() {
        assert_eq!(rarely(Verdict::Better), ClaimVerdict::Reproduced);
        assert_eq!(rarely(Verdict::Equivalent), ClaimVerdict::NotReproduced);
        assert_eq!(rarely(Verdict::Worse), ClaimVerdict::NotReproduced);
        assert_eq!(
            rarely(Verdict::NoDetectableDifference),
            ClaimVerdict::Inconclusive
        );
        let episode = |decisions: Vec<(f64, bool)>| EpisodeDecisions {
            steps: 100.0,
            success: true,
            ended_by: None,
            decisions,
            held_at_start: None,
            refused: None,
            geometry: None,
        };
        let log = DecisionLog {
            cell_id: "m".into(),
            group: Group::CURRICULUM,
            env: "simplified".into(),
            episodes: vec![
                episode(vec![(0.0, true), (10.0, false), (20.0, false)]),
                episode(vec![(0.0, false)]),
            ],
        };
        assert_eq!(overall_collect(&log), 25.0);
    }
}
