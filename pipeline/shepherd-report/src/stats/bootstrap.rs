//! Seeded percentile bootstrap of the mean. Deterministic: the resampling stream is a
//! ChaCha8 generator seeded from a fixed seed and the label of the quantity summarised, so
//! the same table gives the same interval on every machine and in every order.
//!
//! scipy's `bootstrap` uses numpy's generator, so its intervals cannot be matched draw for
//! draw; the tests check the quantile rule against numpy and the interval's properties.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use statrs::statistics::Statistics;

use super::describe::quantile_r8;

/// How to draw a bootstrap interval.
#[derive(Debug, Clone)]
pub struct BootstrapSpec {
    /// Number of resamples.
    pub resamples: usize,
    /// Seed of the resampling stream, before the label is mixed in.
    pub seed: u64,
    /// Names the quantity (e.g. `push-eval/curriculum/success`): distinct quantities get
    /// independent streams.
    pub label: String,
    /// Coverage of the interval (0.95 for a 95% interval).
    pub confidence: f64,
}

impl BootstrapSpec {
    /// A 95% interval from `resamples` resamples with the report's default seed.
    pub fn new(label: &str, resamples: usize) -> Self {
        Self {
            resamples,
            seed: 0x5EED_2022,
            label: label.to_string(),
            confidence: 0.95,
        }
    }

    fn stream(&self) -> ChaCha8Rng {
        // FNV-1a of the label: stable across platforms and Rust versions (unlike `Hash`).
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for byte in self.label.bytes() {
            h ^= u64::from(byte);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        ChaCha8Rng::seed_from_u64(self.seed ^ h)
    }
}

/// The percentile interval `(q_{α/2}, q_{1−α/2})` of the means of `resamples` resamples
/// (with replacement, same size as `values`), quantiles by [`quantile_r8`].
/// One value gives the degenerate interval at that value; none gives NaN.
pub fn bootstrap_mean_ci(values: &[f64], spec: &BootstrapSpec) -> (f64, f64) {
    let n = values.len();
    if n == 0 || spec.resamples == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mut rng = spec.stream();
    let means: Vec<f64> = (0..spec.resamples)
        .map(|_| {
            (0..n)
                .map(|_| values[rng.random_range(0..n)])
                .collect::<Vec<_>>()
                .mean()
        })
        .collect();
    let alpha = 1.0 - spec.confidence;
    (
        quantile_r8(&means, alpha / 2.0),
        quantile_r8(&means, 1.0 - alpha / 2.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: [f64; 8] = [0.91, 0.85, 0.97, 0.88, 0.93, 0.79, 0.95, 0.90];

    #[test]
    fn the_same_label_gives_the_same_interval() {
        let a = bootstrap_mean_ci(&SAMPLE, &BootstrapSpec::new("x", 2000));
        let b = bootstrap_mean_ci(&SAMPLE, &BootstrapSpec::new("x", 2000));
        assert_eq!(a, b);
        let c = bootstrap_mean_ci(&SAMPLE, &BootstrapSpec::new("y", 2000));
        assert_ne!(a, c);
    }

    #[test]
    fn the_interval_brackets_the_mean_within_the_sample_range() {
        let (lo, hi) = bootstrap_mean_ci(&SAMPLE, &BootstrapSpec::new("x", 5000));
        let mean = SAMPLE.iter().mean();
        assert!(lo < mean && mean < hi, "{lo} {mean} {hi}");
        assert!(lo >= 0.79 && hi <= 0.97);
        // The normal-theory half-width is 1.96·SE ≈ 0.0378; the bootstrap's is close to it.
        let se = SAMPLE.std_dev() / (SAMPLE.len() as f64).sqrt();
        assert!(((hi - lo) / 2.0 - 1.96 * se).abs() < 0.01, "{lo} {hi} {se}");
    }

    #[test]
    fn a_constant_sample_has_a_point_interval() {
        assert_eq!(
            bootstrap_mean_ci(&[2.0; 5], &BootstrapSpec::new("c", 100)),
            (2.0, 2.0)
        );
    }
}
