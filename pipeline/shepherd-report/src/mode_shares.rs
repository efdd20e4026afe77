//! Fig 4's numbers: the share of collect and drive decisions in equal intervals of scenario
//! time, as a fraction of all episodes, so the bars shrink as episodes finish (§6.2.2).
//!
//! Our reading of the paper: the intervals split `[0, T)` into equal parts, with T the
//! longest task time of any learned policy's evaluation episode in that env (the same T for
//! every group of an env, reference selectors included; with no learned group, the longest
//! of any). Groups are (who, variant), so variants keep their own bars. An episode still running at an interval's start contributes its share of
//! collect and drive among the decisions it starts there (the decision in force if it
//! starts none); a finished episode contributes nothing. Each bar is the mean over all
//! episodes, in percent, so collect + drive = the percentage of episodes still running.

use std::collections::BTreeMap;

use crate::group::Group;
use crate::runs::{logs_by_env_and_group, DecisionLog};

/// One interval of scenario time.
#[derive(Debug, Clone, PartialEq)]
pub struct IntervalShare {
    pub start: f64,
    pub end: f64,
    /// Percent of all episodes.
    pub collect: f64,
    pub drive: f64,
    /// Percent of episodes still running at the interval's start.
    pub running: f64,
}

/// The intervals of one group in one env.
#[derive(Debug, Clone)]
pub struct ModeShares {
    pub group: Group,
    pub env: String,
    pub runs: usize,
    pub episodes: usize,
    pub intervals: Vec<IntervalShare>,
}

/// Per env, the horizon T of its intervals: the longest task time of any learned episode
/// among `logs` (of any episode, where no group of the env is learned).
fn horizons(logs: &[DecisionLog]) -> BTreeMap<&str, f64> {
    let mut horizon: BTreeMap<&str, f64> = BTreeMap::new();
    let any_learned = |env: &str| logs.iter().any(|l| l.env == env && l.group.is_learned());
    for log in logs {
        if !log.group.is_learned() && any_learned(&log.env) {
            continue;
        }
        let longest = log.episodes.iter().map(|e| e.steps).fold(0.0, f64::max);
        let h = horizon.entry(log.env.as_str()).or_insert(0.0);
        *h = h.max(longest);
    }
    horizon
}

/// Shares for every (env, group) among `logs`.
pub fn mode_shares(logs: &[DecisionLog], intervals: usize) -> Vec<ModeShares> {
    let horizon = horizons(logs);
    logs_by_env_and_group(logs)
        .into_iter()
        .map(|(env, group, members)| {
            shares_of(
                group,
                env.clone(),
                &members,
                horizon[env.as_str()],
                intervals,
            )
        })
        .collect()
}

/// Shares of each log (one run) on its own, over the same intervals as [`mode_shares`]
/// of all `logs`, in the order of `logs`.
pub fn run_shares(logs: &[DecisionLog], intervals: usize) -> Vec<ModeShares> {
    let horizon = horizons(logs);
    logs.iter()
        .map(|l| {
            shares_of(
                l.group.clone(),
                l.env.clone(),
                &[l],
                horizon[l.env.as_str()],
                intervals,
            )
        })
        .collect()
}

impl IntervalShare {
    /// Collect / (collect + drive) in percent: the collect share of the decisions in force
    /// among the episodes still running; NaN when none runs.
    pub fn collect_share(&self) -> f64 {
        let total = self.collect + self.drive;
        if total > 0.0 {
            100.0 * self.collect / total
        } else {
            f64::NAN
        }
    }
}

fn shares_of(
    group: Group,
    env: String,
    logs: &[&DecisionLog],
    horizon: f64,
    intervals: usize,
) -> ModeShares {
    let episodes: Vec<_> = logs.iter().flat_map(|l| &l.episodes).collect();
    let n = episodes.len().max(1) as f64;
    let width = horizon / intervals as f64;
    let intervals = (0..intervals)
        .map(|k| {
            let (start, end) = (k as f64 * width, (k + 1) as f64 * width);
            let (mut collect, mut drive, mut running) = (0.0, 0.0, 0.0);
            for e in &episodes {
                if e.steps <= start || e.decisions.is_empty() {
                    continue;
                }
                running += 1.0;
                let inside: Vec<bool> = e
                    .decisions
                    .iter()
                    .filter(|(s, _)| *s >= start && *s < end)
                    .map(|(_, c)| *c)
                    .collect();
                let (c, d) = if inside.is_empty() {
                    // No decision starts here: the one in force (the last before `start`).
                    let in_force = e.decisions.iter().rev().find(|(s, _)| *s < start);
                    match in_force {
                        Some((_, true)) => (1.0, 0.0),
                        Some((_, false)) => (0.0, 1.0),
                        None => (0.0, 0.0),
                    }
                } else {
                    let c = inside.iter().filter(|c| **c).count() as f64 / inside.len() as f64;
                    (c, 1.0 - c)
                };
                collect += c;
                drive += d;
            }
            IntervalShare {
                start,
                end,
                collect: 100.0 * collect / n,
                drive: 100.0 * drive / n,
                running: 100.0 * running / n,
            }
        })
        .collect();
    ModeShares {
        group,
        env,
        runs: logs.len(),
        episodes: episodes.len(),
        intervals,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::EpisodeDecisions;

    fn log(episodes: Vec<EpisodeDecisions>) -> DecisionLog {
        DecisionLog {
            cell_id: "m".into(),
            group: Group::CURRICULUM,
            env: "main".into(),
            episodes,
        }
    }

    #[test]
    fn bars_shrink_as_episodes_finish() {
        // Horizon 100 → intervals of 20 steps. Episode A runs 100 steps: collect, then
        // drive from step 40. Episode B runs 30 steps, driving throughout.
        let a = EpisodeDecisions {
            steps: 100.0,
            success: true,
            ended_by: None,
            decisions: vec![(0.0, true), (10.0, true), (40.0, false), (70.0, false)],
            held_at_start: None,
            refused: None,
            geometry: None,
        };
        let b = EpisodeDecisions {
            steps: 30.0,
            success: true,
            ended_by: None,
            decisions: vec![(0.0, false), (10.0, false), (20.0, false)],
            held_at_start: None,
            refused: None,
            geometry: None,
        };
        let s = &mode_shares(&[log(vec![a, b])], 5)[0];
        let got: Vec<(f64, f64, f64)> = s
            .intervals
            .iter()
            .map(|i| (i.collect, i.drive, i.running))
            .collect();
        // Interval 1 (20–40): A starts no decision, its collect from step 10 is in force.
        assert_eq!(
            got,
            vec![
                (50.0, 50.0, 100.0),
                (50.0, 50.0, 100.0),
                (0.0, 50.0, 50.0),
                (0.0, 50.0, 50.0),
                (0.0, 50.0, 50.0),
            ]
        );
    }
}
