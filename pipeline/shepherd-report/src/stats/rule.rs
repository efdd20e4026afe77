//! The one rule by which a comparison becomes a word in the report (stated for the reader
//! in the report's methods section):
//!
//! - a group of fewer than [`MIN_UNITS`] units (training runs of a learned group) gets no
//!   test: [`Verdict::NotTested`];
//! - "better" / "worse" only when the Holm-adjusted p of the run-level test is below
//!   [`ALPHA`] *and* the 95% interval of the difference excludes 0, the sign oriented by
//!   what is better;
//! - "equivalent" only from an equivalence test (TOST) against the margin stated beside it,
//!   its Holm-adjusted p below [`ALPHA`];
//! - otherwise "no detectable difference" — never "equivalent" or "holds".

use super::compare::Better;

/// The level of every test, after the Holm adjustment of its family.
pub const ALPHA: f64 = 0.05;

/// The fewest units (paired or per group) a test needs.
pub const MIN_UNITS: usize = 5;

/// How a comparison reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Better,
    Worse,
    Equivalent,
    NoDetectableDifference,
    NotTested,
}

impl Verdict {
    /// How a verdict reads in a table or a sentence.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Better => "better",
            Verdict::Worse => "worse",
            Verdict::Equivalent => "equivalent",
            Verdict::NoDetectableDifference => "no detectable difference",
            Verdict::NotTested => "not tested (fewer than 5 runs)",
        }
    }
}

/// One comparison's evidence, its p-values already Holm-adjusted in their family.
#[derive(Debug, Clone, Copy)]
pub struct Evidence {
    /// Units of the smaller side (runs; for a learned group against a fixed reference, its
    /// runs).
    pub units: usize,
    /// Mean difference (a − b) and its 95% interval.
    pub difference: f64,
    pub ci: (f64, f64),
    /// Holm-adjusted p of the test of a difference.
    pub p_adjusted: f64,
    /// Holm-adjusted p of the equivalence test (NaN when none was made).
    pub tost_p_adjusted: f64,
    pub better: Better,
}

/// The verdict of [`Evidence`] by the rule of the module. (A test without a p-value among
/// enough units — every difference zero — shows no difference, and may still be equivalent.)
pub fn verdict(e: &Evidence) -> Verdict {
    if e.units < MIN_UNITS {
        return Verdict::NotTested;
    }
    let (low, high) = e.ci;
    if e.p_adjusted < ALPHA && (low > 0.0 || high < 0.0) {
        let a_higher = low > 0.0;
        return match (e.better, a_higher) {
            (Better::Higher, true) | (Better::Lower, false) => Verdict::Better,
            _ => Verdict::Worse,
        };
    }
    if e.tost_p_adjusted < ALPHA {
        return Verdict::Equivalent;
    }
    Verdict::NoDetectableDifference
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evidence(p: f64, ci: (f64, f64), tost: f64) -> Evidence {
        Evidence {
            units: 15,
            difference: (ci.0 + ci.1) / 2.0,
            ci,
            p_adjusted: p,
            tost_p_adjusted: tost,
            better: Better::Lower,
        }
    }

    #[test]
    fn a_difference_whose_interval_crosses_zero_is_never_better() {
        // swarm_paired.csv's N = 200 row: p = 0.049, CI −57.9 to +44.4.
        let e = evidence(0.049, (-57.9, 44.4), f64::NAN);
        assert_eq!(verdict(&e), Verdict::NoDetectableDifference);
    }

    #[test]
    fn better_needs_the_adjusted_p_and_the_interval() {
        assert_eq!(
            verdict(&evidence(0.01, (-30.0, -5.0), 0.9)),
            Verdict::Better
        );
        assert_eq!(verdict(&evidence(0.01, (5.0, 30.0), 0.9)), Verdict::Worse);
        assert_eq!(
            verdict(&evidence(0.06, (-30.0, -5.0), 0.9)),
            Verdict::NoDetectableDifference
        );
    }

    #[test]
    fn equivalence_only_from_the_equivalence_test() {
        assert_eq!(
            verdict(&evidence(0.7, (-1.0, 1.0), 0.01)),
            Verdict::Equivalent
        );
        assert_eq!(
            verdict(&evidence(0.7, (-1.0, 1.0), 0.2)),
            Verdict::NoDetectableDifference
        );
    }

    #[test]
    fn fewer_than_five_units_get_no_test() {
        let mut e = evidence(0.001, (-30.0, -5.0), 0.9);
        e.units = 4;
        assert_eq!(verdict(&e), Verdict::NotTested);
        e.units = 1;
        assert_eq!(verdict(&e), Verdict::NotTested);
    }
}
