//! The learning-curves study's rows of the claims ledger: per push basis, curriculum
//! against non-curriculum learning speed (§7: the curriculum "was necessary to enable the
//! efficient learning of the pushing sub-task"), and for mode selection Fig. 2's
//! non-curriculum "slightly faster"; each the study's registered run-level contrast.

use super::learning_curves::{Contrast, Findings, Measure};
use super::ledger::{Claim, ClaimVerdict, TestedClaim};
use super::Adjusted;
use crate::stats::Verdict;

/// The curriculum faster (A better): the push claim.
fn curriculum_faster(v: Verdict) -> ClaimVerdict {
    match v {
        Verdict::Better => ClaimVerdict::Reproduced,
        Verdict::Worse => ClaimVerdict::Opposite,
        Verdict::Equivalent => ClaimVerdict::NotReproduced,
        _ => ClaimVerdict::Inconclusive,
    }
}

/// The non-curriculum faster (A worse): the mode-selection claim.
fn non_curriculum_faster(v: Verdict) -> ClaimVerdict {
    match v {
        Verdict::Worse => ClaimVerdict::Reproduced,
        Verdict::Better => ClaimVerdict::Opposite,
        Verdict::Equivalent => ClaimVerdict::NotReproduced,
        _ => ClaimVerdict::Inconclusive,
    }
}

fn variant_label(c: &Contrast) -> String {
    if c.variant.is_empty() {
        String::new()
    } else {
        format!(" · {}", c.variant.label())
    }
}

/// The rows, in the study's order of contrasts.
pub fn rows(findings: &Findings, family: &Adjusted) -> Vec<Claim> {
    findings
        .contrasts
        .iter()
        .map(|(subtask, c)| {
            let (claim, section, reading): (_, _, fn(Verdict) -> ClaimVerdict) =
                if *subtask == "push" {
                    (
                    "curriculum learning was necessary to enable the efficient learning of the \
                     pushing sub-task",
                    "§7",
                    curriculum_faster,
                )
                } else {
                    (
                        "mode selection learns slightly faster without the curriculum",
                        "§6.2.1, Fig. 2",
                        non_curriculum_faster,
                    )
                };
            let row = TestedClaim {
                claim,
                section,
                label: c.measure.label(),
                better: c.measure.better(),
                result: c.run_level,
                tested: c.tested,
                sides: (
                    format!("curriculum{}", variant_label(c)),
                    format!("non-curriculum{}", variant_label(c)),
                ),
                source: "learning_speed_contrasts",
                reading,
                herding: *subtask == "mode",
            }
            .row(family);
            // Every run of both conditions at the threshold from its first checkpoint on:
            // the curves cannot show who learns faster.
            let curves = if *subtask == "push" {
                &findings.push
            } else {
                &findings.mode
            };
            let first = curves
                .iter()
                .find(|g| g.curve.group.variant == c.variant)
                .and_then(|g| g.curve.episode.first().copied());
            let at_once = c.measure == Measure::ToThreshold
                && first.is_some_and(|f| {
                    c.curriculum
                        .iter()
                        .chain(&c.non_curriculum)
                        .all(|&e| e <= f)
                });
            if at_once {
                Claim {
                    verdict: ClaimVerdict::NotTestable(
                        "every run meets the 90 % threshold at its first checkpoint, before \
                         training can show a speed"
                            .to_string(),
                    ),
                    ..row
                }
            } else {
                row
            }
        })
        .collect()
}
