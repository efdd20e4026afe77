//! How every number of the report is computed, stated for the reader.

use super::{Builder, Inputs, Study};
use crate::error::ReportError;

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
        "Learned vs reference selectors: paired per scenario (the learned group's mean over \
         its runs against the reference's mean over its runs), Wilcoxon signed-rank test \
         as `scipy.stats.wilcoxon(zero_method=\"wilcox\", correction=False, \
         method=\"approx\")`, two-sided; the mean paired difference with a seeded \
         percentile-bootstrap 95% interval; better or worse when p < 0.05, by the sign of \
         the mean difference, else no detectable difference."
            .to_string(),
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
