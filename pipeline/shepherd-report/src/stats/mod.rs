//! Statistics over runs: descriptive summaries with a bootstrap interval, and the
//! two-sample comparisons of SPEC §6 (Welch's t-test, Mann–Whitney U, Hedges' g,
//! probability of improvement), and the paired comparison of two policies on the same
//! scenarios (Wilcoxon signed-rank test, mean difference with a bootstrap interval).
//!
//! Distributions, order statistics and ranks come from `statrs`; only the thin formulas
//! no crate offers (Welch–Satterthwaite degrees of freedom, the Mann–Whitney tie-corrected
//! normal approximation, Hedges' correction, the trimmed mean, the Wilcoxon signed-rank
//! normal approximation) are written here, each
//! mirroring the scipy.stats function it is checked against in `tests/golden_stats.rs`.

mod bootstrap;
mod compare;
mod describe;
mod paired;

pub use bootstrap::{bootstrap_mean_ci, BootstrapSpec};
pub use compare::{
    compare, hedges_g, mann_whitney_u, probability_of_improvement, welch_t_test, Better,
    Comparison, MannWhitney, Welch,
};
pub use describe::{describe, interquartile_mean, quantile_r8, Description};
pub use paired::{compare_paired, wilcoxon_signed_rank, PairedComparison, Verdict, Wilcoxon};
