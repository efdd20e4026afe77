//! The report's one family of tests: every test whose p-value decides a verdict word is
//! registered while the studies analyse ([`Family::register`]); before the first study
//! writes, the family is Holm-adjusted as a whole ([`Adjusted`]), and each verdict reads its
//! adjusted p-values through the rule of [`crate::stats::verdict`]. Tests of fewer than
//! [`MIN_UNITS`] units are not members (they get no test at all).

use std::cell::RefCell;

use crate::run_level::RunLevel;
use crate::stats::{holm, verdict, Better, Evidence, Verdict, MIN_UNITS};

/// A run-level comparison's place in the family: its test of a difference and its
/// equivalence test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tested {
    difference: usize,
    equivalence: usize,
}

/// The tests registered so far, in registration (report) order.
#[derive(Default)]
pub struct Family {
    p: RefCell<Vec<f64>>,
}

impl Family {
    /// Registers the comparison's two tests (as untestable when it has too few units).
    pub fn register(&self, r: &RunLevel) -> Tested {
        let testable = r.units >= MIN_UNITS;
        let mut p = self.p.borrow_mut();
        let mut push = |x: f64| {
            p.push(if testable { x } else { f64::NAN });
            p.len() - 1
        };
        Tested {
            difference: push(r.test.p),
            equivalence: push(r.tost.p),
        }
    }

    /// The family, Holm-adjusted.
    pub fn adjust(&self) -> Adjusted {
        Adjusted(holm(&self.p.borrow()))
    }
}

/// The Holm-adjusted p-values of the whole family.
#[derive(Debug, Clone, Default)]
pub struct Adjusted(Vec<f64>);

impl Adjusted {
    /// Tests in the family (those that could be computed).
    pub fn size(&self) -> usize {
        self.0.iter().filter(|p| !p.is_nan()).count()
    }

    /// The adjusted p of the comparison's test of a difference.
    pub fn p(&self, t: Tested) -> f64 {
        self.0[t.difference]
    }

    /// The adjusted p of its equivalence test.
    pub fn tost_p(&self, t: Tested) -> f64 {
        self.0[t.equivalence]
    }

    /// The verdict of a registered comparison, `better` orienting it.
    pub fn verdict(&self, r: &RunLevel, t: Tested, better: Better) -> Verdict {
        verdict(&Evidence {
            units: r.units,
            difference: r.test.mean_difference,
            ci: r.test.ci,
            p_adjusted: self.p(t),
            tost_p_adjusted: self.tost_p(t),
            better,
        })
    }
}
