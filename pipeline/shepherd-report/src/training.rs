//! Training curves (Figs 1 and 2): each run smoothed by a trailing moving average, then
//! the mean and standard error over runs at every episode; and the end-of-training
//! summaries per run.

use crate::group::Group;

/// The smoothing window used for `episodes` episodes when none is configured:
/// `clamp(episodes / 50, 1, 100)` (100 for the paper's 10,000 episodes).
pub fn auto_window(episodes: usize) -> usize {
    (episodes / 50).clamp(1, 100)
}

/// Trailing moving average: the mean of the last `window` values up to each episode
/// (fewer at the start).
pub fn trailing_mean(values: &[f64], window: usize) -> Vec<f64> {
    let window = window.max(1);
    let mut out = Vec::with_capacity(values.len());
    let mut sum = 0.0;
    for (i, v) in values.iter().enumerate() {
        sum += v;
        if i >= window {
            sum -= values[i - window];
        }
        out.push(sum / (i + 1).min(window) as f64);
    }
    out
}

/// A group's training curve: mean ± SE over runs of the smoothed per-run curves.
#[derive(Debug, Clone)]
pub struct Curve {
    pub group: Group,
    pub runs: usize,
    /// Episode number, from 1.
    pub episode: Vec<f64>,
    pub mean: Vec<f64>,
    /// Standard error over the runs present at that episode (0 with one run).
    pub se: Vec<f64>,
    /// A band drawn instead of mean ± SE (e.g. a bootstrap interval): (low, high).
    pub band: Option<(Vec<f64>, Vec<f64>)>,
}

impl Curve {
    /// The band at point `i`: [`Curve::band`] if given, else mean ± SE.
    pub fn band_at(&self, i: usize) -> (f64, f64) {
        match &self.band {
            Some((low, high)) => (low[i], high[i]),
            None => (self.mean[i] - self.se[i], self.mean[i] + self.se[i]),
        }
    }
}

/// Mean and SE over runs of each run's smoothed series. Runs of different lengths
/// contribute where they have episodes.
pub fn mean_curve(group: Group, runs: &[Vec<f64>], window: usize) -> Curve {
    let smoothed: Vec<Vec<f64>> = runs.iter().map(|r| trailing_mean(r, window)).collect();
    let longest = smoothed.iter().map(Vec::len).max().unwrap_or(0);
    let mut curve = Curve {
        group,
        runs: runs.len(),
        episode: Vec::with_capacity(longest),
        mean: Vec::with_capacity(longest),
        se: Vec::with_capacity(longest),
        band: None,
    };
    for i in 0..longest {
        let at: Vec<f64> = smoothed.iter().filter_map(|r| r.get(i).copied()).collect();
        let n = at.len() as f64;
        let mean = at.iter().sum::<f64>() / n;
        let se = if at.len() > 1 {
            let var = at.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
            (var / n).sqrt()
        } else {
            0.0
        };
        curve.episode.push((i + 1) as f64);
        curve.mean.push(mean);
        curve.se.push(se);
    }
    curve
}

/// Mean of the last tenth (at least one) of a series.
pub fn final_tenth_mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let k = (values.len() / 10).max(1);
    values[values.len() - k..].iter().sum::<f64>() / k as f64
}

/// Booleans as 0 / 100 (percent).
pub fn percent(flags: &[bool]) -> Vec<f64> {
    flags.iter().map(|f| if *f { 100.0 } else { 0.0 }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trailing_mean_uses_what_it_has_at_the_start() {
        assert_eq!(
            trailing_mean(&[1.0, 3.0, 5.0, 7.0], 2),
            vec![1.0, 2.0, 4.0, 6.0]
        );
    }

    #[test]
    fn curve_is_the_mean_and_se_over_runs() {
        let c = mean_curve(Group::CURRICULUM, &[vec![0.0, 2.0], vec![2.0, 4.0]], 1);
        assert_eq!(c.mean, vec![1.0, 3.0]);
        assert_eq!(c.se, vec![1.0, 1.0]);
        assert_eq!(c.episode, vec![1.0, 2.0]);
    }

    #[test]
    fn the_window_follows_the_run_length() {
        assert_eq!(auto_window(10_000), 100);
        assert_eq!(auto_window(500), 10);
        assert_eq!(auto_window(20), 1);
    }
}
