//! How a step of the sheep kernel finds the neighbour sums of Eq. 2: which sheep each sheep
//! visits and in what layout. Every strategy gives the bits the others would (the sums run
//! in one order, `sweeps`), so the choice is for speed alone, and it is made in one place,
//! [`Strategy::choose`].

use super::pairs::GATHERED_FLAGS;
use super::sweeps::{GROUP, GROUP_MASKS, LANES};
use crate::neighbours::BRUTE_FORCE_MAX;

/// The layout of one step's neighbour sums.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Strategy {
    /// One sheep: no pairs, only the dog moves it.
    Lone,
    /// A gathered flock (every pair within R_Λ) of at most [`GATHERED_FLAGS`]: cohesion
    /// from one total (`centroid`), the close pairs from flags alone (`close`).
    GatheredFlags,
    /// A larger gathered flock: cohesion from one total, and each slot sweeps the row of all
    /// slots for its close pairs only.
    GatheredSweeps,
    /// A flock in the sheep's own order (small, or without a positive radius) of at least
    /// [`GROUP`] sheep whose row fits [`GROUP_MASKS`] chunks: [`GROUP`] sheep at a time
    /// sweep the one row of all slots.
    GroupSweeps,
    /// Any other flock in the sheep's own order (fewer than [`GROUP`] sheep, or a row too
    /// long for the group's masks): each sheep sweeps the one row of all slots.
    SlotSweeps,
    /// A large, spread flock: slots sorted by a neighbour grid, and the sheep of a cell
    /// share the three rows of its 3 × 3 cells.
    Grid,
}

impl Strategy {
    /// The strategy for `n` sheep with interaction radius `radius` (the larger of R_Λ and
    /// R_ππ); `gathered` says whether every pair is within R_Λ, asked only when `n > 1`.
    ///
    /// Small flocks (`n ≤ BRUTE_FORCE_MAX`), and any flock without a positive radius, take
    /// the one row of all slots, faster than building a grid; a gathered flock needs no
    /// cohesion sweep at all.
    pub fn choose(n: usize, radius: f64, gathered: impl FnOnce() -> bool) -> Strategy {
        if n == 1 {
            Strategy::Lone
        } else if gathered() {
            if n <= GATHERED_FLAGS {
                Strategy::GatheredFlags
            } else {
                Strategy::GatheredSweeps
            }
        } else if n > BRUTE_FORCE_MAX && radius > 0.0 {
            Strategy::Grid
        } else if n >= GROUP && n.div_ceil(LANES) <= GROUP_MASKS {
            Strategy::GroupSweeps
        } else {
            Strategy::SlotSweeps
        }
    }

    /// Whether every pair is within R_Λ, so that cohesion comes from one total.
    pub fn gathered(self) -> bool {
        matches!(self, Strategy::GatheredFlags | Strategy::GatheredSweeps)
    }

    /// Whether the slots are the sheep in their own order (every strategy but the grid's).
    pub fn in_sheep_order(self) -> bool {
        self != Strategy::Grid
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_strategy_has_its_flocks() {
        let spread = || false;
        assert_eq!(Strategy::choose(1, 5.0, || true), Strategy::Lone);
        assert_eq!(Strategy::choose(2, 5.0, spread), Strategy::SlotSweeps);
        assert_eq!(Strategy::choose(GROUP, 5.0, spread), Strategy::GroupSweeps);
        assert_eq!(
            Strategy::choose(BRUTE_FORCE_MAX, 5.0, spread),
            Strategy::GroupSweeps
        );
        assert_eq!(
            Strategy::choose(BRUTE_FORCE_MAX + 1, 5.0, spread),
            Strategy::Grid
        );
        assert_eq!(
            Strategy::choose(BRUTE_FORCE_MAX + 1, 0.0, spread),
            Strategy::GroupSweeps
        );
        let too_long = GROUP_MASKS * LANES + 1;
        assert_eq!(
            Strategy::choose(too_long, 0.0, spread),
            Strategy::SlotSweeps
        );
        assert_eq!(
            Strategy::choose(GATHERED_FLAGS, 5.0, || true),
            Strategy::GatheredFlags
        );
        assert_eq!(
            Strategy::choose(GATHERED_FLAGS + 1, 5.0, || true),
            Strategy::GatheredSweeps
        );
    }
}
