//! The separation sums of Eq. 2 from the close pairs the sweeps found: for each pair
//! `(s, t)` in the order found, `unit(P_s − P_t)` (the pair's fallback direction for
//! coincident sheep) added to `away[s]` and subtracted from `away[t]`. The square roots and
//! divisions, the costly part, run [`LANES`] pairs at a time (`AwayUnits`); the sums are
//! then taken pair after pair, so their order does not depend on the batching.

use super::sweeps::{AwayUnits, LANES};
use super::PairForces;
use crate::geometry::{fallback_direction, Vec2};

impl PairForces<'_> {
    /// Adds every close pair's separation directions to `away`.
    pub(super) fn add_separation(&mut self) {
        for batch in self.close_pairs.chunks(LANES) {
            // Lanes past the batch get a harmless unit offset.
            let (mut dx, mut dy) = ([1.0; LANES], [1.0; LANES]);
            for (l, &(s, t)) in batch.iter().enumerate() {
                let (s, t) = (s as usize, t as usize);
                dx[l] = self.xs[s] - self.xs[t];
                dy[l] = self.ys[s] - self.ys[t];
            }
            let units = AwayUnits::of(self.sweep_path, &dx, &dy);
            for (l, &(s, t)) in batch.iter().enumerate() {
                let (s, t) = (s as usize, t as usize);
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
