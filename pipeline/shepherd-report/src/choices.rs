//! How a mode selector's choices run, per (env, group): the share of one-step options (the
//! option's Eq. 4 already held when it started, `held_at_start`), the longest run of
//! identical consecutive choices per episode, the share of decisions that repeat the
//! previous one, and which limit ended the failed episodes (`ended_by`). These are the
//! numbers behind "why greedy fails"; the optional columns they need may be absent, and
//! the figures computed from them are then `None`.

use std::collections::BTreeMap;

use crate::group::Group;
use crate::runs::{logs_by_env_and_group, DecisionLog};

#[derive(Debug, Clone, PartialEq)]
pub struct ChoiceStats {
    pub group: Group,
    pub env: String,
    pub runs: usize,
    pub episodes: usize,
    pub decisions: usize,
    /// Percent of options whose Eq. 4 held at their start; `None` if not recorded.
    pub one_step_share: Option<f64>,
    /// Longest run of identical consecutive choices, mean over episodes with a decision.
    pub longest_run_mean: f64,
    /// The longest such run of any episode.
    pub longest_run_max: usize,
    /// Percent of decisions (after each episode's first) that repeat the previous choice.
    pub repeat_share: f64,
    pub failed: usize,
    /// Failed episodes by the limit that ended them (`decisions`, `steps`, ...); `None`
    /// if `ended_by` was not recorded.
    pub failed_by: Option<BTreeMap<String, usize>>,
}

impl ChoiceStats {
    /// Failed episodes that one limit ended (0 when recorded and absent).
    pub fn failed_by(&self, limit: &str) -> Option<usize> {
        self.failed_by
            .as_ref()
            .map(|m| m.get(limit).copied().unwrap_or(0))
    }
}

/// The longest run of equal consecutive values (0 for none).
pub fn longest_run(choices: &[bool]) -> usize {
    let mut best = 0;
    let mut current = 0;
    for (i, c) in choices.iter().enumerate() {
        current = if i > 0 && choices[i - 1] == *c {
            current + 1
        } else {
            1
        };
        best = best.max(current);
    }
    best
}

/// Statistics for every (env, group) among `logs`, in report order.
pub fn choice_stats(logs: &[DecisionLog]) -> Vec<ChoiceStats> {
    logs_by_env_and_group(logs)
        .into_iter()
        .map(|(env, group, members)| stats_of(group, env, &members))
        .collect()
}

fn stats_of(group: Group, env: String, logs: &[&DecisionLog]) -> ChoiceStats {
    let episodes: Vec<_> = logs.iter().flat_map(|l| &l.episodes).collect();
    let decisions: usize = episodes.iter().map(|e| e.decisions.len()).sum();
    let held_recorded = episodes.iter().all(|e| e.held_at_start.is_some());
    let one_step_share = (held_recorded && decisions > 0).then(|| {
        let held = episodes
            .iter()
            .flat_map(|e| e.held_at_start.iter().flatten())
            .filter(|h| **h)
            .count();
        100.0 * held as f64 / decisions as f64
    });
    let (mut runs_sum, mut runs_max, mut with_decisions) = (0usize, 0usize, 0usize);
    let (mut repeats, mut followers) = (0usize, 0usize);
    for e in &episodes {
        let choices: Vec<bool> = e.decisions.iter().map(|(_, c)| *c).collect();
        if choices.is_empty() {
            continue;
        }
        let run = longest_run(&choices);
        runs_sum += run;
        runs_max = runs_max.max(run);
        with_decisions += 1;
        followers += choices.len() - 1;
        repeats += choices.windows(2).filter(|w| w[0] == w[1]).count();
    }
    let failed: Vec<_> = episodes.iter().filter(|e| !e.success).collect();
    let failed_by = episodes.iter().all(|e| e.ended_by.is_some()).then(|| {
        let mut by: BTreeMap<String, usize> = BTreeMap::new();
        for e in &failed {
            *by.entry(e.ended_by.clone().unwrap_or_default())
                .or_default() += 1;
        }
        by
    });
    ChoiceStats {
        group,
        env,
        runs: logs.len(),
        episodes: episodes.len(),
        decisions,
        one_step_share,
        longest_run_mean: if with_decisions > 0 {
            runs_sum as f64 / with_decisions as f64
        } else {
            f64::NAN
        },
        longest_run_max: runs_max,
        repeat_share: if followers > 0 {
            100.0 * repeats as f64 / followers as f64
        } else {
            f64::NAN
        },
        failed: failed.len(),
        failed_by,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runs::EpisodeDecisions;

    fn episode(choices: &[bool], held: &[bool], success: bool, ended_by: &str) -> EpisodeDecisions {
        EpisodeDecisions {
            steps: 10.0 * choices.len() as f64,
            success,
            ended_by: Some(ended_by.to_string()),
            decisions: choices
                .iter()
                .enumerate()
                .map(|(i, c)| (10.0 * i as f64, *c))
                .collect(),
            held_at_start: Some(held.to_vec()),
            refused: None,
            geometry: None,
        }
    }

    #[test]
    fn runs_repeats_one_step_options_and_limits_are_counted() {
        let (c, d) = (true, false);
        let log = DecisionLog {
            cell_id: "m".into(),
            group: Group::CURRICULUM,
            env: "main".into(),
            episodes: vec![
                // Runs d,d,d | c: longest 3; repeats 2 of 3.
                episode(
                    &[d, d, d, c],
                    &[true, true, false, false],
                    false,
                    "decisions",
                ),
                // Runs c | d | c: longest 1; repeats 0 of 2.
                episode(&[c, d, c], &[false, false, false], true, "success"),
                episode(&[c], &[true], false, "steps"),
            ],
        };
        let s = &choice_stats(&[log])[0];
        assert_eq!((s.episodes, s.decisions, s.failed), (3, 8, 2));
        assert_eq!(s.one_step_share, Some(100.0 * 3.0 / 8.0));
        assert_eq!((s.longest_run_mean, s.longest_run_max), (5.0 / 3.0, 3));
        assert_eq!(s.repeat_share, 100.0 * 2.0 / 5.0);
        assert_eq!(
            (s.failed_by("decisions"), s.failed_by("steps")),
            (Some(1), Some(1))
        );
    }

    #[test]
    fn missing_columns_are_not_recorded() {
        let mut e = episode(&[true, true], &[false, false], false, "steps");
        e.held_at_start = None;
        e.ended_by = None;
        let log = DecisionLog {
            cell_id: "m".into(),
            group: Group::CURRICULUM,
            env: "main".into(),
            episodes: vec![e],
        };
        let s = &choice_stats(&[log])[0];
        assert_eq!((s.one_step_share, s.failed_by("steps")), (None, None));
        assert_eq!(s.repeat_share, 100.0);
    }
}
