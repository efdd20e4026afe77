//! The run-level tests: Student's paired t-test of per-unit differences (as
//! `scipy.stats.ttest_rel(a, b)` = `ttest_1samp(a − b, 0)`) and Welch's test of two
//! independent samples (`ttest_ind(a, b, equal_var=False)`), each with the 95% t interval
//! of its mean difference (so the test and the interval cannot disagree); and the two
//! one-sided tests of equivalence (TOST) against a margin, as
//! `statsmodels.stats.weightstats.ttost_paired(a, b, low, upp)` and
//! `ttost_ind(a, b, low, upp, usevar="unequal")`.
//!
//! A unit is what is replicated: a training run for a learned group (its mean over the
//! scenarios), never a scenario pooled over runs.

use statrs::distribution::{ContinuousCDF, StudentsT};
use statrs::statistics::Statistics;

/// A mean difference with its t statistic (against 0), degrees of freedom, two-sided
/// p-value and 95% t interval; all NaN when undefined (fewer than two values in a sample).
/// Without any variance, as scipy: a non-zero difference has t = ±∞ and p = 0 (its interval
/// the point), a zero one t and p NaN.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TTest {
    pub mean_difference: f64,
    pub t: f64,
    pub df: f64,
    pub p: f64,
    pub ci: (f64, f64),
}

/// The coverage of [`TTest::ci`].
pub const CONFIDENCE: f64 = 0.95;

fn students_t(df: f64) -> StudentsT {
    StudentsT::new(0.0, 1.0, df).expect("positive degrees of freedom")
}

/// A mean difference with its standard error and degrees of freedom.
#[derive(Clone, Copy)]
struct Estimate {
    diff: f64,
    se: f64,
    df: f64,
}

impl Estimate {
    /// Of paired differences `d`: mean, SD/√n, n − 1.
    fn paired(d: &[f64]) -> Option<Self> {
        if d.len() < 2 {
            return None;
        }
        let se = (d.variance() / d.len() as f64).sqrt();
        (se >= 0.0).then(|| Estimate {
            diff: d.mean(),
            se,
            df: d.len() as f64 - 1.0,
        })
    }

    /// Of `mean(a) − mean(b)`, two independent samples: Welch's standard error and
    /// Welch–Satterthwaite degrees of freedom.
    fn welch(a: &[f64], b: &[f64]) -> Option<Self> {
        if a.len() < 2 || b.len() < 2 {
            return None;
        }
        let (na, nb) = (a.len() as f64, b.len() as f64);
        let (va, vb) = (a.variance() / na, b.variance() / nb);
        let se = (va + vb).sqrt();
        (se >= 0.0).then(|| Estimate {
            diff: a.mean() - b.mean(),
            se,
            df: (va + vb).powi(2) / (va * va / (na - 1.0) + vb * vb / (nb - 1.0)),
        })
    }

    fn test(self) -> TTest {
        if self.se == 0.0 {
            let t = if self.diff == 0.0 {
                f64::NAN
            } else {
                self.diff.signum() * f64::INFINITY
            };
            return TTest {
                mean_difference: self.diff,
                t,
                df: self.df,
                p: if t.is_nan() { f64::NAN } else { 0.0 },
                ci: (self.diff, self.diff),
            };
        }
        let dist = students_t(self.df);
        let t = self.diff / self.se;
        let half = dist.inverse_cdf(0.5 + CONFIDENCE / 2.0) * self.se;
        TTest {
            mean_difference: self.diff,
            t,
            df: self.df,
            p: (2.0 * dist.cdf(-t.abs())).min(1.0),
            ci: (self.diff - half, self.diff + half),
        }
    }

    /// TOST within `(low, upp)`: H0 diff ≤ low against > low, and diff ≥ upp against < upp.
    fn tost(self, low: f64, upp: f64) -> Tost {
        let (t_low, t_upp) = ((self.diff - low) / self.se, (self.diff - upp) / self.se);
        let (p_low, p_upp) = if self.se == 0.0 {
            // The limit of the one-sided tests: certain on the side the difference lies.
            (
                if self.diff > low { 0.0 } else { 1.0 },
                if self.diff < upp { 0.0 } else { 1.0 },
            )
        } else {
            let dist = students_t(self.df);
            (1.0 - dist.cdf(t_low), dist.cdf(t_upp))
        };
        Tost {
            t_low,
            p_low,
            t_upp,
            p_upp,
            df: self.df,
            p: p_low.max(p_upp),
        }
    }
}

const UNDEFINED: TTest = TTest {
    mean_difference: f64::NAN,
    t: f64::NAN,
    df: f64::NAN,
    p: f64::NAN,
    ci: (f64::NAN, f64::NAN),
};

/// The paired t-test of the differences `d` (one per unit) against 0, two-sided.
pub fn paired_t_test(d: &[f64]) -> TTest {
    Estimate::paired(d).map_or(UNDEFINED, Estimate::test)
}

/// Welch's t-test of `mean(a) − mean(b)`, two-sided, with its t interval.
pub fn welch_difference(a: &[f64], b: &[f64]) -> TTest {
    Estimate::welch(a, b).map_or(UNDEFINED, Estimate::test)
}

/// An equivalence test: both one-sided statistics and p-values, and the larger p
/// (equivalence within the margin when it is below the level).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tost {
    pub t_low: f64,
    pub p_low: f64,
    pub t_upp: f64,
    pub p_upp: f64,
    pub df: f64,
    pub p: f64,
}

const UNDEFINED_TOST: Tost = Tost {
    t_low: f64::NAN,
    p_low: f64::NAN,
    t_upp: f64::NAN,
    p_upp: f64::NAN,
    df: f64::NAN,
    p: f64::NAN,
};

/// TOST of paired differences `d` within `(low, upp)`.
pub fn tost_paired(d: &[f64], low: f64, upp: f64) -> Tost {
    Estimate::paired(d).map_or(UNDEFINED_TOST, |e| e.tost(low, upp))
}

/// TOST of `mean(a) − mean(b)` within `(low, upp)`, two independent samples (Welch).
pub fn tost_welch(a: &[f64], b: &[f64], low: f64, upp: f64) -> Tost {
    Estimate::welch(a, b).map_or(UNDEFINED_TOST, |e| e.tost(low, upp))
}

#[cfg(test)]
mod tests {
    use super::*;

    // As scipy.stats.ttest_rel([100]*5, [0]*5): t = inf, p = 0; and [1]*5 against itself:
    // NaN; statsmodels' ttost_paired of equal samples within ±2: p = 0.
    #[test]
    fn a_difference_without_variance_is_certain_and_one_value_is_no_test() {
        let t = paired_t_test(&[100.0; 5]);
        assert_eq!((t.t, t.p, t.ci), (f64::INFINITY, 0.0, (100.0, 100.0)));
        assert!(paired_t_test(&[0.0; 5]).p.is_nan());
        assert_eq!(tost_paired(&[0.0; 5], -2.0, 2.0).p, 0.0);
        assert_eq!(tost_paired(&[3.0; 5], -2.0, 2.0).p, 1.0);
        assert!(paired_t_test(&[1.0]).p.is_nan());
        assert!(welch_difference(&[1.0], &[2.0, 3.0]).p.is_nan());
        assert_eq!(welch_difference(&[50.0; 5], &[100.0; 5]).p, 0.0);
    }

    #[test]
    fn the_interval_excludes_zero_exactly_when_p_is_below_the_level() {
        for d in [
            vec![1.0, 2.0, 0.5, 3.0, -0.5],
            vec![0.1, -0.2, 0.05, 0.3, -0.1, 0.2],
            vec![5.0, 6.0, 7.0, 5.5, 6.5],
        ] {
            let t = paired_t_test(&d);
            let excludes = t.ci.0 > 0.0 || t.ci.1 < 0.0;
            assert_eq!(excludes, t.p < 1.0 - CONFIDENCE, "{d:?}: {t:?}");
        }
    }
}
