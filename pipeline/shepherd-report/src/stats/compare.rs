//! Two-sample comparisons (docs/model.md §6): Welch's t-test, Mann–Whitney U, Hedges' g and the
//! probability of improvement, each matching the scipy.stats definition named on it.

use statrs::distribution::{ContinuousCDF, Normal, StudentsT};
use statrs::function::gamma::ln_gamma;
use statrs::statistics::{Data, OrderStatistics, RankTieBreaker, Statistics};

/// Welch's unequal-variance t-test, as `scipy.stats.ttest_ind(a, b, equal_var=False)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Welch {
    pub t: f64,
    /// Welch–Satterthwaite degrees of freedom.
    pub df: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// Mann–Whitney U, as `scipy.stats.mannwhitneyu(a, b, alternative="two-sided",
/// method="asymptotic", use_continuity=True)`: the normal approximation with the tie
/// correction and a continuity correction of ½. (scipy's default `method="auto"` picks
/// the same approximation whenever a sample has more than 8 values or there are ties,
/// which covers 15 runs per condition and every success-rate sample.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MannWhitney {
    /// U of the first sample (scipy's returned statistic, `U₁ = R₁ − n₁(n₁+1)/2`).
    pub u: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// Which direction of a metric is an improvement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Better {
    Higher,
    Lower,
}

/// Every comparison of docs/model.md §6 of sample `a` against sample `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    pub n_a: usize,
    pub n_b: usize,
    pub mean_a: f64,
    pub mean_b: f64,
    pub welch: Welch,
    pub mann_whitney: MannWhitney,
    /// Hedges' g of `a − b` (positive when `a` is larger).
    pub hedges_g: f64,
    /// P(a value of `a` is better than one of `b`), ties counting half.
    pub prob_improvement: f64,
}

/// All comparisons of `a` against `b`; `better` orients the probability of improvement.
pub fn compare(a: &[f64], b: &[f64], better: Better) -> Comparison {
    Comparison {
        n_a: a.len(),
        n_b: b.len(),
        mean_a: if a.is_empty() { f64::NAN } else { a.mean() },
        mean_b: if b.is_empty() { f64::NAN } else { b.mean() },
        welch: welch_t_test(a, b),
        mann_whitney: mann_whitney_u(a, b),
        hedges_g: hedges_g(a, b),
        prob_improvement: probability_of_improvement(a, b, better),
    }
}

/// Welch's t-test; all NaN with fewer than two values in a sample or no variance at all
/// (where scipy, too, returns NaN degrees of freedom and p).
pub fn welch_t_test(a: &[f64], b: &[f64]) -> Welch {
    let undefined = Welch {
        t: f64::NAN,
        df: f64::NAN,
        p: f64::NAN,
    };
    if a.len() < 2 || b.len() < 2 {
        return undefined;
    }
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (va, vb) = (a.variance() / na, b.variance() / nb);
    let se2 = va + vb;
    // Zero spread, or an undefined value among the samples: no test.
    if se2 == 0.0 || !se2.is_finite() {
        return undefined;
    }
    let t = (a.mean() - b.mean()) / se2.sqrt();
    // Welch–Satterthwaite (hand-written: statrs has no two-sample tests).
    let df = se2 * se2 / (va * va / (na - 1.0) + vb * vb / (nb - 1.0));
    let dist = StudentsT::new(0.0, 1.0, df).expect("df > 0 for two samples of two or more");
    Welch {
        t,
        df,
        p: (2.0 * dist.sf(t.abs())).min(1.0),
    }
}

/// Mann–Whitney U with the tie-corrected normal approximation and continuity correction
/// (scipy's `_get_mwu_z`, hand-written: statrs has the normal distribution and the ranks,
/// not the test). NaN when a sample is empty.
pub fn mann_whitney_u(a: &[f64], b: &[f64]) -> MannWhitney {
    if a.is_empty() || b.is_empty() {
        return MannWhitney {
            u: f64::NAN,
            p: f64::NAN,
        };
    }
    let (n1, n2) = (a.len() as f64, b.len() as f64);
    let pooled: Vec<f64> = a.iter().chain(b).copied().collect();
    let ranks = Data::new(pooled.clone()).ranks(RankTieBreaker::Average);
    let r1: f64 = ranks[..a.len()].iter().sum();
    let u1 = r1 - n1 * (n1 + 1.0) / 2.0;
    let u2 = n1 * n2 - u1;
    let u = u1.max(u2);

    let mut sorted = pooled;
    sorted.sort_by(f64::total_cmp);
    let mut tie_term = 0.0;
    let mut i = 0;
    while i < sorted.len() {
        let j = sorted[i..].iter().take_while(|&&v| v == sorted[i]).count();
        let t = j as f64;
        tie_term += t * t * t - t;
        i += j;
    }
    let n = n1 + n2;
    let sigma = (n1 * n2 / 12.0 * ((n + 1.0) - tie_term / (n * (n - 1.0)))).sqrt();
    let z = (u - n1 * n2 / 2.0 - 0.5) / sigma;
    let p = if sigma > 0.0 {
        2.0 * Normal::standard().sf(z)
    } else {
        // Every value tied: z = −∞ in scipy, so p = 1 after clipping.
        1.0
    };
    MannWhitney {
        u: u1,
        p: p.clamp(0.0, 1.0),
    }
}

/// Hedges' g of `a − b`: Cohen's d over the pooled SD times the exact small-sample
/// correction `J(ν) = Γ(ν/2) / (√(ν/2) Γ((ν−1)/2))`, ν = n₁ + n₂ − 2 (Hedges 1981).
/// Hand-written (no crate offers it); NaN without variance or with fewer than 3 values.
pub fn hedges_g(a: &[f64], b: &[f64]) -> f64 {
    if a.len() < 2 || b.len() < 2 {
        return f64::NAN;
    }
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let dof = na + nb - 2.0;
    let pooled_var = ((na - 1.0) * a.variance() + (nb - 1.0) * b.variance()) / dof;
    if pooled_var == 0.0 {
        return f64::NAN;
    }
    let d = (a.mean() - b.mean()) / pooled_var.sqrt();
    let j = (ln_gamma(dof / 2.0) - (dof / 2.0).sqrt().ln() - ln_gamma((dof - 1.0) / 2.0)).exp();
    j * d
}

/// P(X better than Y) + ½·P(X = Y) for X from `a`, Y from `b`, over all pairs: the
/// Mann–Whitney U of `a` over `n₁n₂` when higher is better (Agarwal et al. 2021's
/// "probability of improvement"), its complement when lower is better.
pub fn probability_of_improvement(a: &[f64], b: &[f64], better: Better) -> f64 {
    if a.is_empty() || b.is_empty() {
        return f64::NAN;
    }
    let mut wins = 0.0;
    for &x in a {
        for &y in b {
            let (x_better, y_better) = match better {
                Better::Higher => (x > y, y > x),
                Better::Lower => (x < y, y < x),
            };
            wins += if x_better {
                1.0
            } else if y_better {
                0.0
            } else {
                0.5
            };
        }
    }
    wins / (a.len() * b.len()) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identical_constant_samples_have_no_test() {
        let w = welch_t_test(&[1.0, 1.0], &[1.0, 1.0]);
        assert!(w.t.is_nan() && w.p.is_nan());
        let m = mann_whitney_u(&[1.0, 1.0], &[1.0, 1.0]);
        assert_eq!((m.u, m.p), (2.0, 1.0));
        assert!(hedges_g(&[1.0, 1.0], &[1.0, 1.0]).is_nan());
    }

    #[test]
    fn improvement_is_oriented_by_the_metric() {
        let (a, b) = ([1.0, 2.0], [3.0, 4.0]);
        assert_eq!(probability_of_improvement(&a, &b, Better::Higher), 0.0);
        assert_eq!(probability_of_improvement(&a, &b, Better::Lower), 1.0);
        assert_eq!(
            probability_of_improvement(&[1.0], &[1.0], Better::Lower),
            0.5
        );
    }
}
