//! Descriptive statistics of one sample of per-run values: mean, SD, SE, median, IQM and
//! a percentile-bootstrap 95% interval of the mean.

use statrs::statistics::{Data, OrderStatistics, Statistics};

use super::bootstrap::{bootstrap_mean_ci, BootstrapSpec};

/// Summary of a sample (one value per run). Undefined entries are NaN (SD, SE with fewer
/// than two values; everything with none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Description {
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator, as `numpy.std(ddof=1)`).
    pub sd: f64,
    /// Standard error of the mean, `sd / √n` (as `scipy.stats.sem`).
    pub se: f64,
    pub median: f64,
    /// Interquartile mean: `scipy.stats.trim_mean(x, 0.25)`.
    pub iqm: f64,
    /// Percentile-bootstrap 95% interval of the mean (lower, upper).
    pub ci_low: f64,
    pub ci_high: f64,
}

/// Describes `values`, with the bootstrap interval drawn as `bootstrap` says.
pub fn describe(values: &[f64], bootstrap: &BootstrapSpec) -> Description {
    let n = values.len();
    if n == 0 {
        return Description {
            n,
            mean: f64::NAN,
            sd: f64::NAN,
            se: f64::NAN,
            median: f64::NAN,
            iqm: f64::NAN,
            ci_low: f64::NAN,
            ci_high: f64::NAN,
        };
    }
    let mean = values.mean();
    let sd = if n > 1 { values.std_dev() } else { f64::NAN };
    let (ci_low, ci_high) = bootstrap_mean_ci(values, bootstrap);
    Description {
        n,
        mean,
        sd,
        se: sd / (n as f64).sqrt(),
        median: Data::new(values.to_vec()).median(),
        iqm: interquartile_mean(values),
        ci_low,
        ci_high,
    }
}

/// The interquartile mean, exactly `scipy.stats.trim_mean(x, proportiontocut=0.25)`:
/// drop `⌊0.25·n⌋` values from each end of the sorted sample, average the rest.
/// (Hand-written: statrs has no trimmed mean.)
pub fn interquartile_mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let cut = sorted.len() / 4;
    sorted[cut..sorted.len() - cut].iter().mean()
}

/// Quantile by Hyndman & Fan's definition 8 (statrs' `quantile`; numpy's
/// `quantile(..., method="median_unbiased")`).
pub fn quantile_r8(values: &[f64], tau: f64) -> f64 {
    Data::new(values.to_vec()).quantile(tau)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_run_has_a_mean_but_no_spread() {
        let d = describe(&[0.9], &BootstrapSpec::new("one", 100));
        assert_eq!(d.n, 1);
        assert_eq!(d.mean, 0.9);
        assert!(d.sd.is_nan() && d.se.is_nan());
        assert_eq!((d.ci_low, d.ci_high), (0.9, 0.9));
    }

    #[test]
    fn no_runs_describe_as_undefined() {
        let d = describe(&[], &BootstrapSpec::new("none", 100));
        assert_eq!(d.n, 0);
        assert!(d.mean.is_nan() && d.median.is_nan() && d.ci_low.is_nan());
    }

    #[test]
    fn iqm_ignores_the_outer_quarters() {
        assert_eq!(
            interquartile_mean(&[100.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, -50.0]),
            3.5
        );
    }
}
