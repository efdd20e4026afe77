//! How every number of the report is computed, stated for the reader.

use super::{Builder, Inputs, Study};
use crate::error::ReportError;
use crate::stats::{ALPHA, MIN_UNITS};

/// The methods section.
pub struct Methods;

impl Study for Methods {
    const NAME: &'static str = "methods";
    type Findings<'a> = ();

    fn analyse<'a>(_: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        Ok(())
    }

    fn write(b: &mut Builder<'_>, _: &Self::Findings<'_>) -> Result<(), ReportError> {
        write(b);
        Ok(())
    }
}

fn write(b: &mut Builder<'_>) {
    let o = b.options;
    b.heading(2, "Methods");
    b.bullets(vec![
        "A run is one cell: one seed of one condition. Statistics 'over runs' take one value \
         per run (its success rate over its scenarios, its mean steps); missing or incomplete \
         cells are never among them."
            .to_string(),
        "Mean; SD with n − 1; SE = SD/√n; median; IQM = the mean of the middle half \
         (`scipy.stats.trim_mean(x, 0.25)`)."
            .to_string(),
        format!(
            "95% CI: percentile bootstrap of the mean over runs, {} resamples, quantiles by \
             Hyndman & Fan's definition 8, ChaCha8 stream seeded with {:#x} mixed with the \
             quantity's name (deterministic).",
            o.bootstrap_resamples, o.bootstrap_seed
        ),
        "Curriculum vs non-curriculum: over runs. Learned vs Strömbom: over scenarios pooled \
         from all runs of the learned group (the Strömbom dog is one deterministic run on the \
         same scenarios)."
            .to_string(),
        "Welch's t-test as `scipy.stats.ttest_ind(equal_var=False)`; Mann–Whitney U as \
         `scipy.stats.mannwhitneyu(method=\"asymptotic\", use_continuity=True)`, two-sided, \
         U of the first group; Hedges' g with the exact small-sample correction; probability \
         of improvement P(A better than B) + ½P(tie) over all pairs. Checked against scipy in \
         the crate's golden tests."
            .to_string(),
        "Groups: who produced a result (curriculum, non-curriculum, a reference selector, \
         the Strömbom dog) and its variant (the cell's parameter axes, and the stage where \
         an experiment has several of a kind); every table and figure keeps variants \
         apart, and curriculum is compared with non-curriculum within a variant."
            .to_string(),
        format!(
            "Verdicts, one rule everywhere: a comparison involving trained policies is decided \
             by a run-level test, the training run being the unit (each run's mean over the \
             scenarios; against a reference on the same scenarios, paired with the reference's \
             mean there: Student's paired t-test over runs as `scipy.stats.ttest_rel`; two \
             learned groups of independent runs: Welch's test over runs), with the 95% t \
             interval of the mean difference. The report's tests form one family, \
             Holm–Bonferroni adjusted (as `statsmodels` `multipletests(method=\"holm\")`): \
             {} tests in this report. \"Better\" or \"worse\" only when the adjusted p < \
             {ALPHA} and the interval excludes 0; \"equivalent\" (a transfer that \"holds\") \
             only from the two one-sided tests of equivalence (TOST, as `statsmodels` \
             `ttost_paired` / `ttost_ind(usevar=\"unequal\")`, adjusted in the same family) \
             within a margin of ±2 points of a percentage (success, a share of decisions) \
             or ±5% of the reference's steps; \
             otherwise \"no detectable difference\". A comparison of fewer than {MIN_UNITS} \
             runs gets no test. A failed scenario's task time counts at the full step budget \
             T_max·τ_max in every verdict; time over the solved scenarios only is a labelled \
             secondary column. Scenario-level tests (pooled over runs) are descriptive.",
            b.family.size()
        ),
        match o.smoothing_window {
            Some(w) => format!("Training curves: trailing moving average of {w} episodes per run, then mean ± SE over runs."),
            None => "Training curves: trailing moving average per run of clamp(episodes/50, 1, 100) \
                     episodes (stated in each caption), then mean ± SE over runs."
                .to_string(),
        },
        "Units: steps are simulation time steps (Δt = 1); distances are in field units \
         (the field is [0, L]²)."
            .to_string(),
    ]);
}
