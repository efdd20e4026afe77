//! The separation sums of Eq. 2 from the close pairs the sweeps found: for each pair
//! `(s, t)` in the order found, `unit(P_s − P_t)` (the pair's fallback direction for
//! coincident sheep) added to `away[s]` and subtracted from `away[t]`. The square roots and
//! divisions, the costly part, run [`LANES`] pairs at a time (`AwayUnits`); the sums are
//! then taken pair after pair, so their order does not depend on the batching.
//!
//! The pairs of one `s` are consecutive and every `t` is above it, so `away[s]` is held in
//! a register for its run of pairs and stored once: the same additions in the same order as
//! adding to memory pair by pair, without each one waiting on the previous one's store.

use super::pairs::PairForces;
use super::sweeps::{unpair, AwayUnits, LANES};
use crate::geometry::{fallback_direction, Vec2};

impl PairForces<'_> {
    /// Adds every close pair's separation directions to `away`.
    pub(super) fn add_separation(&mut self) {
        // The slot whose run of pairs is under way, and its sum so far.
        let (mut run, mut sum) = (usize::MAX, Vec2::ZERO);
        for batch in self.close_pairs[..self.pairs_found].chunks(LANES) {
            // Lanes past the batch get a harmless unit offset.
            let (mut dx, mut dy) = ([1.0; LANES], [1.0; LANES]);
            for (l, &pair) in batch.iter().enumerate() {
                let (s, t) = unpair(pair);
                dx[l] = self.xs[s] - self.xs[t];
                dy[l] = self.ys[s] - self.ys[t];
            }
            let units = AwayUnits::of(self.sweep_path, &dx, &dy);
            for (l, &pair) in batch.iter().enumerate() {
                let (s, t) = unpair(pair);
                let unit = if units.d2[l] > 0.0 {
                    Vec2::new(units.x[l], units.y[l])
                } else {
                    fallback_direction(self.order[s] as usize, self.order[t] as usize)
                };
                if s != run {
                    if run != usize::MAX {
                        self.away[run] = sum;
                    }
                    (run, sum) = (s, self.away[s]);
                }
                sum += unit;
                self.away[t] -= unit;
            }
        }
        if run != usize::MAX {
            self.away[run] = sum;
        }
    }
}
