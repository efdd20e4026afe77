//! The last lines of Eq. 2, once the neighbour sums are known: each sheep's cohesion and
//! separation units, the dog's repulsion, the weighted sum capped at V_π, and the clamp to
//! the field. Per sheep this is three square roots and five divisions, the costliest part of
//! a step after the sweep, and independent between sheep, so the AVX-512F path takes
//! [`LANES`] sheep at a time. Square roots and divisions are correctly rounded in every
//! lane, and the lanes do the scalar code's operations in its order (no FMA), so both give
//! the same bits (tested through the kernel's property test on every path).

use super::sweeps::LANES;

/// The lanes of the AVX path: four f64.
#[cfg(target_arch = "x86_64")]
const AVX_LANES: usize = 4;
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
        let mut done = 0;
        #[cfg(target_arch = "x86_64")]
        match path.path() {
            SimdPath::Avx512 if n >= LANES => {
                // SAFETY: a SupportedSimd names AVX-512F only when the CPU supports it.
                done = self.in_blocks::<LANES>(order, sheep, |at| unsafe { self.avx512(at) });
            }
            SimdPath::Avx if n >= AVX_LANES => {
                // SAFETY: a SupportedSimd names AVX only when the CPU supports it.
                done = self.in_blocks::<AVX_LANES>(order, sheep, |at| unsafe { self.avx(at) });
            }
            _ => {}
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = path;
        self.scalar(done..n, order, sheep);
    }

    /// Moves every sheep `L` slots at a time with `lanes` (the new positions of the `L`
    /// slots from `at`, or `None` where the scalar code must decide); returns the slots done
    /// (all of them: the caller needs `n ≥ L`). `lanes` may be handed any `at ≤ n − L`;
    /// the slices hold every slot below `n`, asserted by [`Motion::apply`].
    #[cfg(target_arch = "x86_64")]
    fn in_blocks<const L: usize>(
        &self,
        order: Option<&[u32]>,
        sheep: &mut [Vec2],
        lanes: impl Fn(usize) -> Option<([f64; L], [f64; L])>,
    ) -> usize {
        let n = self.offsets.len();
        let mut done = 0;
        while done < n {
            // The last block ends at n and repeats slots before `done`, which it leaves
            // alone: each lane reads only its own slot's old position.
            let at = done.min(n - L);
            match lanes(at) {
                Some((x, y)) => {
                    for l in done - at..L {
                        let i = order.map_or(at + l, |o| o[at + l] as usize);
                        sheep[i] = Vec2::new(x[l], y[l]);
                    }
                }
                None => self.scalar(done..at + L, order, sheep),
            }
            done = at + L;
        }
        done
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
