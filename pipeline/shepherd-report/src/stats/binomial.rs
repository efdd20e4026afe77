//! The exact (Clopper–Pearson) 95% interval of a success rate, as
//! `scipy.stats.binomtest(k, n).proportion_ci(method="exact")`: the quantiles of
//! Beta(k, n − k + 1) and Beta(k + 1, n − k) at 2.5% and 97.5%, from `statrs`.

use statrs::distribution::{Beta, ContinuousCDF};

/// The exact 95% interval of `successes` in `trials` (NaN for no trials).
pub fn clopper_pearson(successes: usize, trials: usize) -> (f64, f64) {
    if trials == 0 || successes > trials {
        return (f64::NAN, f64::NAN);
    }
    let (k, n) = (successes as f64, trials as f64);
    let quantile =
        |a: f64, b: f64, q: f64| Beta::new(a, b).map_or(f64::NAN, |beta| beta.inverse_cdf(q));
    let low = if successes == 0 {
        0.0
    } else {
        quantile(k, n - k + 1.0, 0.025)
    };
    let high = if successes == trials {
        1.0
    } else {
        quantile(k + 1.0, n - k, 0.975)
    };
    (low, high)
}

#[cfg(test)]
mod tests {
    use super::*;
    use statrs::distribution::{Binomial, DiscreteCDF};

    /// The bound found the other way: bisection on the binomial tail itself.
    fn by_bisection(k: u64, n: u64, upper: bool) -> f64 {
        let tail = |p: f64| {
            let b = Binomial::new(p, n).unwrap();
            if upper {
                b.cdf(k) // P(X ≤ k), falls with p: the upper bound has it 2.5%
            } else {
                1.0 - if k == 0 { 0.0 } else { b.cdf(k - 1) } // P(X ≥ k), rises with p
            }
        };
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            let below = if upper {
                tail(mid) > 0.025
            } else {
                tail(mid) < 0.025
            };
            if below {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn the_interval_is_the_binomial_tails() {
        for (k, n) in [(1, 50), (7, 50), (25, 50), (49, 50), (3, 10), (60, 100)] {
            let (low, high) = clopper_pearson(k, n);
            assert!(
                (low - by_bisection(k as u64, n as u64, false)).abs() < 1e-9,
                "{k}/{n}"
            );
            assert!(
                (high - by_bisection(k as u64, n as u64, true)).abs() < 1e-9,
                "{k}/{n}"
            );
        }
        // The closed forms at the edges: 1 − 0.025^(1/n).
        let (low, high) = clopper_pearson(0, 50);
        assert_eq!(low, 0.0);
        assert!((high - (1.0 - 0.025f64.powf(1.0 / 50.0))).abs() < 1e-12);
        let (low, high) = clopper_pearson(50, 50);
        assert!((low - 0.025f64.powf(1.0 / 50.0)).abs() < 1e-12);
        assert_eq!(high, 1.0);
        assert!(clopper_pearson(0, 0).0.is_nan());
    }
}
