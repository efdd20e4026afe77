//! Paired comparisons: two policies on the same scenarios, one value each per scenario.
//! The Wilcoxon signed-rank test of the differences, their mean with a seeded bootstrap
//! interval, beside the two-sample comparisons of [`super::compare`].

use statrs::distribution::{ContinuousCDF, Normal};
use statrs::statistics::{Data, OrderStatistics, RankTieBreaker};

use super::bootstrap::{bootstrap_mean_ci, BootstrapSpec};
use super::compare::{compare, Better, Comparison};

/// The Wilcoxon signed-rank test, as `scipy.stats.wilcoxon(d, zero_method="wilcox",
/// correction=False, method="approx")`, two-sided: zero differences are dropped, the
/// absolute differences ranked with average ranks for ties, `T = min(R⁺, R⁻)`,
/// `z = (T − n(n+1)/4) / σ` with `σ² = (n(n+1)(2n+1) − ½ Σ t(t² − 1)) / 24` over the tie
/// groups t of the ranks, and `p = 2 Φ(−|z|)`. Hand-written: statrs has the normal
/// distribution and the ranks, not the test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wilcoxon {
    /// `min(R⁺, R⁻)`, scipy's returned statistic.
    pub statistic: f64,
    /// The sum of the ranks of the positive differences.
    pub r_plus: f64,
    pub z: f64,
    /// Two-sided p-value; NaN when every difference is zero (scipy gives NaN too).
    pub p: f64,
    /// Non-zero differences (the test's n).
    pub n: usize,
}

pub fn wilcoxon_signed_rank(differences: &[f64]) -> Wilcoxon {
    let d: Vec<f64> = differences.iter().copied().filter(|x| *x != 0.0).collect();
    let n = d.len();
    if n == 0 {
        return Wilcoxon {
            statistic: 0.0,
            r_plus: 0.0,
            z: f64::NAN,
            p: f64::NAN,
            n,
        };
    }
    let ranks =
        Data::new(d.iter().map(|x| x.abs()).collect::<Vec<_>>()).ranks(RankTieBreaker::Average);
    let r_plus: f64 = d
        .iter()
        .zip(&ranks)
        .filter(|(x, _)| **x > 0.0)
        .map(|(_, r)| r)
        .sum();
    let r_minus: f64 = d
        .iter()
        .zip(&ranks)
        .filter(|(x, _)| **x < 0.0)
        .map(|(_, r)| r)
        .sum();
    // An empty f64 sum is −0.0; adding 0.0 makes T print as 0 when no difference is negative.
    let t = r_plus.min(r_minus) + 0.0;
    let nf = n as f64;
    let mean = nf * (nf + 1.0) / 4.0;
    let mut sorted = ranks;
    sorted.sort_by(f64::total_cmp);
    let mut ties = 0.0;
    let mut i = 0;
    while i < sorted.len() {
        let k = sorted[i..].iter().take_while(|&&r| r == sorted[i]).count() as f64;
        ties += k * (k * k - 1.0);
        i += k as usize;
    }
    let sigma = ((nf * (nf + 1.0) * (2.0 * nf + 1.0) - 0.5 * ties) / 24.0).sqrt();
    let z = (t - mean) / sigma;
    Wilcoxon {
        statistic: t,
        r_plus,
        z,
        p: (2.0 * Normal::standard().cdf(-z.abs())).min(1.0),
        n,
    }
}

/// `a` against `b`, paired element by element (`a[i]` and `b[i]` are the same scenario).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairedComparison {
    /// Pairs compared.
    pub n: usize,
    /// The two-sample comparisons of the per-scenario values (ignoring the pairing).
    pub unpaired: Comparison,
    pub wilcoxon: Wilcoxon,
    /// Mean of `a[i] − b[i]`.
    pub mean_difference: f64,
    /// Seeded percentile-bootstrap interval of that mean.
    pub ci: (f64, f64),
}

/// Compares paired samples; `bootstrap` draws the interval of the mean difference.
pub fn compare_paired(
    a: &[f64],
    b: &[f64],
    better: Better,
    bootstrap: &BootstrapSpec,
) -> PairedComparison {
    assert_eq!(a.len(), b.len(), "paired samples have equal lengths");
    let diff: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let (mean_difference, ci) = if diff.is_empty() {
        (f64::NAN, (f64::NAN, f64::NAN))
    } else {
        (
            diff.iter().sum::<f64>() / diff.len() as f64,
            bootstrap_mean_ci(&diff, bootstrap),
        )
    };
    PairedComparison {
        n: diff.len(),
        unpaired: compare(a, b, better),
        wilcoxon: wilcoxon_signed_rank(&diff),
        mean_difference,
        ci,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[track_caller]
    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }

    // Expected values by hand: ranks, R⁺, T, σ and z as in the doc comment; p from
    // Python's `math.erfc(|z|/√2)`.
    #[test]
    fn wilcoxon_drops_zeros_and_uses_the_normal_approximation() {
        // Zero dropped: n = 5, |d| ranks 1..5, R⁺ = 1+3+4 = 8, R⁻ = 2+5 = 7, T = 7;
        // mean 7.5, σ² = 5·6·11/24 = 13.75.
        let w = wilcoxon_signed_rank(&[1.0, -2.0, 3.0, 4.0, -5.0, 0.0]);
        assert_eq!((w.n, w.statistic, w.r_plus), (5, 7.0, 8.0));
        close(w.z, -0.5 / 13.75f64.sqrt());
        assert!((w.p - 0.892738400944348).abs() < 1e-9, "{}", w.p);
    }

    #[test]
    fn wilcoxon_corrects_for_tied_ranks() {
        // |d| = 1,1,2,2,3 → ranks 1.5,1.5,3.5,3.5,5; R⁺ = 11.5, R⁻ = 3.5, T = 3.5;
        // σ² = (330 − ½(2·3 + 2·3))/24 = 13.5; z = −4/√13.5.
        let w = wilcoxon_signed_rank(&[1.0, 1.0, -2.0, 2.0, 3.0]);
        assert_eq!((w.n, w.statistic, w.r_plus), (5, 3.5, 11.5));
        close(w.z, -4.0 / 13.5f64.sqrt());
        assert!((w.p - 0.2763029173374835).abs() < 1e-9, "{}", w.p);
    }

    #[test]
    fn all_zero_differences_have_no_test() {
        let w = wilcoxon_signed_rank(&[0.0, 0.0]);
        assert_eq!(w.n, 0);
        assert!(w.p.is_nan());
    }
}
