//! The swarm study's row of the claims ledger.

use super::analysis::Scaling;
use crate::stats::Verdict;
use crate::studies::ledger::{Claim, ClaimVerdict, TestedClaim};
use crate::studies::Adjusted;

/// "A single agent can handle large swarms": at the largest N evaluated, each learned
/// family's success against the Strömbom dog there, by the report's rule; better or
/// equivalent reads as reproduced only where the learned family herds at least one
/// scenario.
pub fn large_swarms(s: &Scaling<'_>, family: &Adjusted) -> Vec<Claim> {
    let Some(largest) = s.worlds().into_iter().map(|w| w.n_sheep).max() else {
        return Vec::new();
    };
    let reading = |v: Verdict| match v {
        Verdict::Better | Verdict::Equivalent => ClaimVerdict::Reproduced,
        Verdict::Worse => ClaimVerdict::NotReproduced,
        _ => ClaimVerdict::Inconclusive,
    };
    s.against_references
        .iter()
        .filter(|p| {
            p.world.n_sheep == largest
                && p.b.who == crate::group::Who::Strombom
                && p.metric.key == crate::evaluation::SUCCESS.key
        })
        .map(|p| {
            let mut row = TestedClaim {
                claim: "a single agent can handle large swarms by driving smaller sub-clusters",
                section: "discussion (beyond the evaluated N = 50)",
                label: p.metric.label,
                better: p.metric.better,
                result: p.result,
                tested: p.tested,
                sides: (
                    format!("{} at {}", p.a.label(), p.world.label()),
                    "the Strömbom dog's".to_string(),
                ),
                source: "swarm_paired",
                reading,
                herding: true,
            }
            .row(family);
            // Matching a dog that herds nothing is not handling a swarm: where the learned
            // family herds no scenario, no verdict supports the claim.
            if row.verdict == ClaimVerdict::Reproduced && p.result.mean_a <= 0.0 {
                row.verdict = ClaimVerdict::NotReproduced;
                row.test.push_str("; the learned dog herds no scenario");
            }
            row
        })
        .collect()
}
