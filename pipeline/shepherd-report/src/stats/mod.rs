//! Statistics over runs: descriptive summaries with a bootstrap interval, and the
//! two-sample comparisons of SPEC §6 (Welch's t-test, Mann–Whitney U, Hedges' g,
//! probability of improvement).
//!
//! Distributions, order statistics and ranks come from `statrs`; only the thin formulas
//! no crate offers (Welch–Satterthwaite degrees of freedom, the Mann–Whitney tie-corrected
//! normal approximation, Hedges' correction, the trimmed mean) are written here, each
//! mirroring the scipy.stats function it is checked against in `tests/golden_stats.rs`.

mod bootstrap;
mod compare;
mod describe;

pub use bootstrap::{bootstrap_mean_ci, BootstrapSpec};
pub use compare::{
    compare, hedges_g, mann_whitney_u, probability_of_improvement, welch_t_test, Better,
    Comparison, MannWhitney, Welch,
};
pub use describe::{describe, interquartile_mean, quantile_r8, Description};
