//! The separation sums of Eq. 2 from the close pairs the sweeps found: for each pair
//! `(s, t)` in the order found, `unit(P_s − P_t)` (the pair's fallback direction for
//! coincident sheep) added to `away[s]` and subtracted from `away[t]`. The square roots and
//! divisions, the costly part, run [`LANES`] pairs at a time (`AwayUnits`); the sums are
//! then taken pair after pair, so their order does not depend on the batching.
//!
//! Each pair adds to memory directly. A slot has one or two pairs in a gathered flock of 50,
//! so its additions seldom wait on each other's stores, and holding `away[s]` in a register
//! over its run of pairs cost a branch per pair that the processor could not predict (the
//! register version was measured slower: docs/performance.md).

use super::pairs::PairForces;
use super::sweeps::{unpair, AwayUnits, LANES};
use crate::geometry::{fallback_direction, Vec2};

impl PairForces<'_> {
    /// Adds every close pair's separation directions to `away`.
    pub(super) fn add_separation(&mut self) {
        for batch in self.close_pairs[..self.pairs_found].chunks(LANES) {
            // Lanes past the batch get a harmless unit offset.
            let (mut dx, mut dy) = ([1.0; LANES], [1.0; LANES]);
            for (l, &pair) in batch.iter().enumerate() {
                let (s, t) = unpair(pair);
                dx[l] = self.xs[s] - self.xs[t];
                dy[l] = self.ys[s] - self.ys[t];
            }
            let units = AwayUnits::of(self.simd, &dx, &dy);
            for (l, &pair) in batch.iter().enumerate() {
                let (s, t) = unpair(pair);
                let unit = if units.d2[l] > 0.0 {
                    Vec2::new(units.x[l], units.y[l])
                } else {
                    fallback_direction(self.order[s] as usize, self.order[t] as usize)
                };
                self.away[s] += unit;
                self.away[t] -= unit;
            }
        }
    }
}
