//! The last lines of Eq. 2, once the neighbour sums are known: each sheep's cohesion and
//! separation units, the dog's repulsion, the weighted sum capped at V_π, and the clamp to
//! the field. Per sheep this is three square roots and five divisions, the costliest part of
//! a step after the sweep, and independent between sheep, so the AVX-512F path takes
//! [`LANES`] sheep at a time. Square roots and divisions are correctly rounded in every
//! lane, and the lanes do the scalar code's operations in its order (no FMA), so both give
//! the same bits (tested through the kernel's property test on every path).

use super::sweeps::{SweepPath, LANES};
use super::{dog_repulsion, MIN_DOG_DISTANCE};
use crate::field::Field;
use crate::geometry::Vec2;
use crate::params::SheepParams;
use crate::simd::SimdPath;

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
    pub fn apply(&self, path: SweepPath, order: Option<&[u32]>, sheep: &mut [Vec2]) {
        let n = self.offsets.len();
        assert!(order.is_none_or(|o| o.len() == n) && sheep.len() == n);
        assert!(self.away.len() == n && self.xs.len() >= n && self.ys.len() >= n);
        let sheep_at = |slot: usize| order.map_or(slot, |o| o[slot] as usize);
        let mut done = 0;
        #[cfg(target_arch = "x86_64")]
        if path.simd() == SimdPath::Avx512 && n >= LANES {
            while done < n {
                // The last block ends at n and repeats slots before `done`, which it leaves
                // alone: each lane reads only its own slot's old position.
                let at = done.min(n - LANES);
                // SAFETY: a SweepPath names AVX-512F only when the CPU supports it; the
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
            let v = f_cohesion * params.w_cohesion
                + f_separation * params.w_separation
                + f_dog * params.w_dog;
            sheep[i] = self.field.clamp(p + v.clamp_norm(params.v_sheep));
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{Motion, LANES, MIN_DOG_DISTANCE};
    use crate::geometry::Vec2;
    use crate::params::Respond;
    use std::arch::x86_64::*;

    /// `unit_or_zero` of eight vectors: `v · (1/√(v·v))`, and +0 where `v·v > 0` fails.
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn unit_or_zero(x: __m512d, y: __m512d) -> (__m512d, __m512d) {
        let n2 = _mm512_add_pd(_mm512_mul_pd(x, x), _mm512_mul_pd(y, y));
        let positive = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(n2, _mm512_setzero_pd());
        let inv = _mm512_div_pd(_mm512_set1_pd(1.0), _mm512_sqrt_pd(n2));
        (
            _mm512_maskz_mul_pd(positive, x, inv),
            _mm512_maskz_mul_pd(positive, y, inv),
        )
    }

    /// The x and the y of eight consecutive vectors.
    ///
    /// # Safety
    /// `v` must hold at least eight vectors.
    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn split(v: &[Vec2]) -> (__m512d, __m512d) {
        debug_assert!(v.len() >= LANES);
        let p: *const f64 = v.as_ptr().cast();
        // SAFETY: Vec2 is repr(C) {x, y}, so eight of them are sixteen f64 (caller's contract).
        let (lo, hi) = unsafe { (_mm512_loadu_pd(p), _mm512_loadu_pd(p.add(LANES))) };
        let even = _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14);
        let odd = _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15);
        (
            _mm512_permutex2var_pd(lo, even, hi),
            _mm512_permutex2var_pd(lo, odd, hi),
        )
    }

    /// `x.clamp(0, side)` lane by lane: below 0 gives 0, then above `side` gives `side`.
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn clamp(x: __m512d, side: __m512d) -> __m512d {
        let zero = _mm512_setzero_pd();
        let x = _mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_LT_OQ>(x, zero), x, zero);
        _mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(x, side), x, side)
    }

    impl Motion<'_> {
        /// The new positions of the [`LANES`] slots from `at`, each lane doing
        /// [`Motion::scalar`]'s operations; `None` when a lane's dog stands within
        /// `MIN_DOG_DISTANCE` (or its distance is not a number), which the scalar code
        /// handles with the sheep's own fallback direction.
        ///
        /// # Safety
        /// The CPU must support AVX-512F, and every slice must hold the slots
        /// `at..at + LANES`.
        #[target_feature(enable = "avx512f")]
        pub(super) unsafe fn avx512(&self, at: usize) -> Option<([f64; LANES], [f64; LANES])> {
            let params = self.params;
            // SAFETY: the slots at..at + LANES exist in every slice (caller's contract).
            let (px, py, (ox, oy), (sx, sy)) = unsafe {
                (
                    _mm512_loadu_pd(self.xs.as_ptr().add(at)),
                    _mm512_loadu_pd(self.ys.as_ptr().add(at)),
                    split(&self.offsets[at..]),
                    split(&self.away[at..]),
                )
            };
            let ax = _mm512_sub_pd(px, _mm512_set1_pd(self.dog.x));
            let ay = _mm512_sub_pd(py, _mm512_set1_pd(self.dog.y));
            let d2 = _mm512_add_pd(_mm512_mul_pd(ax, ax), _mm512_mul_pd(ay, ay));
            let far =
                _mm512_cmp_pd_mask::<_CMP_GE_OQ>(d2, _mm512_set1_pd(params.r_dog * params.r_dog));
            let apart = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(
                d2,
                _mm512_set1_pd(MIN_DOG_DISTANCE * MIN_DOG_DISTANCE),
            );
            if (far | apart) != 0xff {
                return None;
            }
            // Usually no sheep of the eight is within R_πβ: then no division either.
            let (dx, dy) = if far == 0xff {
                (_mm512_setzero_pd(), _mm512_setzero_pd())
            } else {
                (
                    _mm512_maskz_div_pd(!far, ax, d2),
                    _mm512_maskz_div_pd(!far, ay, d2),
                )
            };
            let (cx, cy) = unit_or_zero(ox, oy);
            let (sx, sy) = unit_or_zero(sx, sy);
            let weighted = |c: __m512d, s: __m512d, d: __m512d| {
                _mm512_add_pd(
                    _mm512_add_pd(
                        _mm512_mul_pd(c, _mm512_set1_pd(params.w_cohesion)),
                        _mm512_mul_pd(s, _mm512_set1_pd(params.w_separation)),
                    ),
                    _mm512_mul_pd(d, _mm512_set1_pd(params.w_dog)),
                )
            };
            let (vx, vy) = (weighted(cx, sx, dx), weighted(cy, sy, dy));
            // clamp_norm(V_π): v · (V_π/‖v‖) where ‖v‖² > V_π².
            let v2 = _mm512_add_pd(_mm512_mul_pd(vx, vx), _mm512_mul_pd(vy, vy));
            let max = params.v_sheep;
            let over = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(v2, _mm512_set1_pd(max * max));
            let scale = _mm512_div_pd(_mm512_set1_pd(max), _mm512_sqrt_pd(v2));
            let (vx, vy) = (
                _mm512_mask_mul_pd(vx, over, vx, scale),
                _mm512_mask_mul_pd(vy, over, vy, scale),
            );
            let side = _mm512_set1_pd(self.field.side);
            let nx = clamp(_mm512_add_pd(px, vx), side);
            let ny = clamp(_mm512_add_pd(py, vy), side);
            // A sheep that does not respond keeps its position.
            let moves = match params.respond {
                Respond::Always => 0xff,
                Respond::DogInRange => {
                    let range = if params.respond_range > 0.0 {
                        params.respond_range
                    } else {
                        params.r_dog
                    };
                    _mm512_cmp_pd_mask::<_CMP_LT_OQ>(_mm512_sqrt_pd(d2), _mm512_set1_pd(range))
                }
            };
            let (mut x, mut y) = ([0.0; LANES], [0.0; LANES]);
            // SAFETY: both arrays hold LANES f64.
            unsafe {
                _mm512_storeu_pd(x.as_mut_ptr(), _mm512_mask_blend_pd(moves, px, nx));
                _mm512_storeu_pd(y.as_mut_ptr(), _mm512_mask_blend_pd(moves, py, ny));
            }
            Some((x, y))
        }
    }
}
