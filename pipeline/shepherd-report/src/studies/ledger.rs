//! The claims ledger that opens every report: each claim of the paper the report bears on,
//! quoted with its section, our measurement, the test, the verdict and the table it comes
//! from. A study adds rows by returning them from [`super::Study::claims`] (its tests
//! registered in the report's family while it analysed); the ledger is written right after
//! the opening, before any study, and `tables/claims.csv` gathers the rows for
//! `reports/CLAIMS.md`.

use super::family::{Adjusted, Tested};
use super::Builder;
use crate::run_level::RunLevel;
use crate::stats::{Better, Verdict};
use crate::table::{Table, Value};

/// How a claim fares here.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ClaimVerdict {
    Reproduced,
    NotReproduced,
    /// The test shows neither the claimed effect nor its absence (no difference and no
    /// equivalence detectable).
    Inconclusive,
    Opposite,
    /// Not testable here, and why (or where it is tested instead).
    NotTestable(String),
}

impl ClaimVerdict {
    pub fn word(&self) -> String {
        match self {
            ClaimVerdict::Reproduced => "reproduced".to_string(),
            ClaimVerdict::NotReproduced => "not reproduced".to_string(),
            ClaimVerdict::Inconclusive => {
                "not reproduced (inconclusive: no difference and no equivalence shown)".to_string()
            }
            ClaimVerdict::Opposite => "opposite".to_string(),
            ClaimVerdict::NotTestable(why) => format!("not testable here: {why}"),
        }
    }
}

/// One row of the ledger.
#[derive(Debug, Clone)]
pub struct Claim {
    /// The paper's words, quoted.
    pub claim: &'static str,
    /// Where in the paper.
    pub section: &'static str,
    pub measurement: String,
    pub test: String,
    pub verdict: ClaimVerdict,
    /// The table (`tables/<stem>.csv`) the measurement comes from.
    pub source: String,
    /// Whether the claim is about herding the paper's sheep (mode selection, Eq. 2): where
    /// the herding envs ran over another sheep model, [`over_other_sheep`] makes it not
    /// testable here.
    pub herding: bool,
}

/// The herding claims of `claims` made not testable: the herding envs' sheep were
/// `sheep.model = model`, not the paper's (their measurements stay, for the record).
pub fn over_other_sheep(claims: &mut [Claim], model: &str) {
    for c in claims.iter_mut().filter(|c| c.herding) {
        c.verdict = ClaimVerdict::NotTestable(format!(
            "the herding envs' sheep are `sheep.model = {model}`, not the paper's Eq. 2 sheep; \
             the claim is tested over Eq. 2 sheep in experiments/paper.toml"
        ));
    }
}

/// A claim tested by a registered run-level comparison: what each verdict of the rule
/// means for the claim is `reading`.
pub struct TestedClaim {
    pub claim: &'static str,
    pub section: &'static str,
    /// What is measured (a metric's label), and which direction is better.
    pub label: &'static str,
    pub better: Better,
    pub result: RunLevel,
    pub tested: Tested,
    /// "A" and "B" of the comparison, for the measurement.
    pub sides: (String, String),
    pub source: &'static str,
    pub reading: fn(Verdict) -> ClaimVerdict,
    /// See [`Claim::herding`].
    pub herding: bool,
}

impl TestedClaim {
    /// The ledger row, the verdict by the report's rule.
    pub fn row(&self, family: &Adjusted) -> Claim {
        let r = &self.result;
        let v = family.verdict(r, self.tested, self.better);
        let num = |x: f64| Value::Num(x).display();
        let p = |x: f64| Value::P(x).display();
        Claim {
            claim: self.claim,
            section: self.section,
            measurement: format!(
                "{} {}: {} against {} {}; difference {} (95% CI {} to {}), {} runs",
                self.label,
                self.sides.0,
                num(r.mean_a),
                self.sides.1,
                num(r.mean_b),
                num(r.test.mean_difference),
                num(r.test.ci.0),
                num(r.test.ci.1),
                r.units
            ),
            test: format!(
                "run-level t-test, Holm p {}; TOST within ±{}, Holm p {}: {}",
                p(family.p(self.tested)),
                num(r.margin),
                p(family.tost_p(self.tested)),
                v.word()
            ),
            verdict: if v == Verdict::NotTested {
                ClaimVerdict::NotTestable("fewer than 5 runs".to_string())
            } else {
                (self.reading)(v)
            },
            source: format!("tables/{}.csv", self.source),
            herding: self.herding,
        }
    }
}

/// The ledger's section and table.
pub fn write(b: &mut Builder<'_>, claims: &[Claim]) {
    b.heading(2, "Claims of the paper, and how they fare here");
    if claims.is_empty() {
        b.paragraph("This experiment bears on none of the claims the ledger tracks.");
        return;
    }
    let mut t = Table::new(
        "claims",
        "Claims ledger",
        &[
            "claim",
            "paper §",
            "our measurement",
            "test",
            "verdict",
            "source table",
        ],
    )
    .with_note(
        "Verdicts by the rule in Methods: reproduced only where the test supports the claim \
         (a difference by the run-level test with its Holm-adjusted p, an equivalence by \
         TOST); inconclusive where neither a difference nor an equivalence is shown.",
    );
    for c in claims {
        t.push(vec![
            Value::text(format!("\"{}\"", c.claim)),
            Value::text(c.section),
            Value::text(c.measurement.clone()),
            Value::text(c.test.clone()),
            Value::text(c.verdict.word()),
            Value::text(c.source.clone()),
        ]);
    }
    b.table(t);
}
