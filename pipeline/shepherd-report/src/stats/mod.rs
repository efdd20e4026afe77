//! Statistics over runs: descriptive summaries with a bootstrap interval, and the
//! two-sample comparisons of docs/model.md §6 (Welch's t-test, Mann–Whitney U, Hedges' g,
//! probability of improvement), and the paired comparison of two policies on the same
//! scenarios (Wilcoxon signed-rank test, mean difference with a bootstrap interval); the
//! run-level t-tests and equivalence tests (`ttest`), the Holm adjustment of a family
//! (`holm`), the one rule that turns them into verdicts (`rule`), and the exact interval of
//! a success rate (`binomial`).
//!
//! Distributions, order statistics and ranks come from `statrs`; only the thin formulas
//! no crate offers (Welch–Satterthwaite degrees of freedom, the Mann–Whitney tie-corrected
//! normal approximation, Hedges' correction, the trimmed mean, the Wilcoxon signed-rank
//! normal approximation) are written here, each
//! mirroring the scipy.stats (or statsmodels) function it is checked against in
//! `tests/golden_stats.rs`.

mod binomial;
mod bootstrap;
mod compare;
mod describe;
mod holm;
mod paired;
mod rule;
mod ttest;

pub use binomial::clopper_pearson;
pub use bootstrap::{bootstrap_mean_ci, BootstrapSpec};
pub use compare::{
    compare, hedges_g, mann_whitney_u, probability_of_improvement, welch_t_test, Better,
    Comparison, MannWhitney, Welch,
};
pub use describe::{describe, interquartile_mean, quantile_r8, Description};
pub use holm::holm;
pub use paired::{compare_paired, wilcoxon_signed_rank, PairedComparison, Wilcoxon};
pub use rule::{verdict, Evidence, Verdict, ALPHA, MIN_UNITS};
pub use ttest::{paired_t_test, tost_paired, tost_welch, welch_difference, TTest, Tost};
