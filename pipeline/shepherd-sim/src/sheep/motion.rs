//! The last lines of Eq. 2, once the neighbour sums are known: each sheep's cohesion and
//! separation units, the dog's repulsion, the weighted sum capped at V_π, and the clamp to
//! the field. Per sheep this is three square roots and five divisions, the costliest part of
//! a step after the sweep, and independent between sheep, so the AVX-512F path takes
//! [`LANES`] sheep at a time. Square roots and divisions are correctly rounded in every
//! lane, and the lanes do the scalar code's operations in its order (no FMA), so both give
//! the same bits (tested through the kernel's property test on every path).

use super::sweeps::LANES;
use super::{dog_repulsion, eq2_move, MIN_DOG_DISTANCE};
use crate::field::Field;
use crate::geometry::Vec2;
use crate::params::SheepParams;
use crate::simd::{SimdPath, SupportedSimd};

#[cfg(target_arch = "x86_64")]
mod x86;

/// Everything the update of one sheep reads, by sorted slot.
pub(super) struct Motion<'a> {
    pub params: &'a SheepParams,
    pub field: &'a Field,
    pub dog: Vec2,
    /// Positions before the step by sorted slot (at least `offsets.len()` of them).
    pub xs: &'a [f64],
    pub ys: &'a [f64],
    /// The summed cohesion offsets and separation directions, one per slot.
    pub offsets: &'a [Vec2],
    pub away: &'a [Vec2],
}

impl Motion<'_> {
    /// Moves sheep `order[slot]` for every slot, on `path`; `order` `None` is the identity
    /// (small flocks keep their own order), which spares the look-ups.
    pub fn apply(&self, path: SupportedSimd, order: Option<&[u32]>, sheep: &mut [Vec2]) {
        let n = self.offsets.len();
        assert!(order.is_none_or(|o| o.len() == n) && sheep.len() == n);
        assert!(self.away.len() == n && self.xs.len() >= n && self.ys.len() >= n);
        let sheep_at = |slot: usize| order.map_or(slot, |o| o[slot] as usize);
        let mut done = 0;
        #[cfg(target_arch = "x86_64")]
        if path.path() == SimdPath::Avx512 && n >= LANES {
            while done < n {
                // The last block ends at n and repeats slots before `done`, which it leaves
                // alone: each lane reads only its own slot's old position.
                let at = done.min(n - LANES);
                // SAFETY: a SupportedSimd names AVX-512F only when the CPU supports it; the
                // slots at..at + LANES exist in every slice (asserted above).
                match unsafe { self.avx512(at) } {
                    Some((x, y)) => {
                        for l in done - at..LANES {
                            sheep[sheep_at(at + l)] = Vec2::new(x[l], y[l]);
                        }
                    }
                    None => self.scalar(done..at + LANES, order, sheep),
                }
                done = at + LANES;
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = path;
        self.scalar(done..n, order, sheep);
    }

    /// The update of the sheep in `slots`, one after the other: the definition the lanes
    /// follow.
    fn scalar(&self, slots: std::ops::Range<usize>, order: Option<&[u32]>, sheep: &mut [Vec2]) {
        let (params, dog, n) = (self.params, self.dog, self.offsets.len());
        for slot in slots {
            let i = order.map_or(slot, |o| o[slot] as usize);
            let p = sheep[i];
            if !params.responds(p, dog) {
                continue;
            }
            let f_cohesion = self.offsets[slot].unit_or_zero();
            let f_separation = self.away[slot].unit_or_zero();
            let f_dog = dog_repulsion(p, dog, params.r_dog, i, n);
            sheep[i] = eq2_move(params, self.field, p, f_cohesion, f_separation, f_dog);
        }
    }
}
