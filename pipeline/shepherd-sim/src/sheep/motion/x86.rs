//! The AVX-512F and AVX code of the sheep's motion: [`Motion::scalar`]'s operations in eight
//! and in four lanes.

use super::{Motion, LANES, MIN_DOG_DISTANCE};
use crate::geometry::Vec2;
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
        let far = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(d2, _mm512_set1_pd(params.r_dog * params.r_dog));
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
        let moves = match params.detection_range() {
            None => 0xff,
            Some(range) => {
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

/// Four lanes of AVX, as [`AVX_LANES`].
const FOUR: usize = super::AVX_LANES;

/// `unit_or_zero` of four vectors, as [`unit_or_zero`]: +0 where `v·v > 0` fails.
#[target_feature(enable = "avx")]
#[inline]
fn unit_or_zero4(x: __m256d, y: __m256d) -> (__m256d, __m256d) {
    let n2 = _mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y));
    let positive = _mm256_cmp_pd::<_CMP_GT_OQ>(n2, _mm256_setzero_pd());
    let inv = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_sqrt_pd(n2));
    (
        _mm256_and_pd(positive, _mm256_mul_pd(x, inv)),
        _mm256_and_pd(positive, _mm256_mul_pd(y, inv)),
    )
}

/// The x and the y of four consecutive vectors.
///
/// # Safety
/// `v` must hold at least four vectors.
#[target_feature(enable = "avx")]
#[inline]
unsafe fn split4(v: &[Vec2]) -> (__m256d, __m256d) {
    debug_assert!(v.len() >= FOUR);
    let p: *const f64 = v.as_ptr().cast();
    // SAFETY: Vec2 is repr(C) {x, y}, so four of them are eight f64 (caller's contract).
    let (a, b) = unsafe { (_mm256_loadu_pd(p), _mm256_loadu_pd(p.add(FOUR))) };
    // a = x0 y0 x1 y1, b = x2 y2 x3 y3 → lo = x0 y0 x2 y2, hi = x1 y1 x3 y3.
    let lo = _mm256_permute2f128_pd::<0x20>(a, b);
    let hi = _mm256_permute2f128_pd::<0x31>(a, b);
    (_mm256_unpacklo_pd(lo, hi), _mm256_unpackhi_pd(lo, hi))
}

/// `x.clamp(0, side)` lane by lane, as [`clamp`].
#[target_feature(enable = "avx")]
#[inline]
fn clamp4(x: __m256d, side: __m256d) -> __m256d {
    let zero = _mm256_setzero_pd();
    let x = _mm256_blendv_pd(x, zero, _mm256_cmp_pd::<_CMP_LT_OQ>(x, zero));
    _mm256_blendv_pd(x, side, _mm256_cmp_pd::<_CMP_GT_OQ>(x, side))
}

impl Motion<'_> {
    /// [`Motion::avx512`] in four lanes of AVX: the new positions of the four slots from
    /// `at`, or `None` where a lane's dog stands within `MIN_DOG_DISTANCE`.
    ///
    /// # Safety
    /// The CPU must support AVX, and every slice must hold the slots `at..at + 4`.
    #[target_feature(enable = "avx")]
    pub(super) unsafe fn avx(&self, at: usize) -> Option<([f64; FOUR], [f64; FOUR])> {
        let params = self.params;
        // SAFETY: the slots at..at + 4 exist in every slice (caller's contract).
        let (px, py, (ox, oy), (sx, sy)) = unsafe {
            (
                _mm256_loadu_pd(self.xs.as_ptr().add(at)),
                _mm256_loadu_pd(self.ys.as_ptr().add(at)),
                split4(&self.offsets[at..]),
                split4(&self.away[at..]),
            )
        };
        let ax = _mm256_sub_pd(px, _mm256_set1_pd(self.dog.x));
        let ay = _mm256_sub_pd(py, _mm256_set1_pd(self.dog.y));
        let d2 = _mm256_add_pd(_mm256_mul_pd(ax, ax), _mm256_mul_pd(ay, ay));
        let far = _mm256_cmp_pd::<_CMP_GE_OQ>(d2, _mm256_set1_pd(params.r_dog * params.r_dog));
        let apart =
            _mm256_cmp_pd::<_CMP_GT_OQ>(d2, _mm256_set1_pd(MIN_DOG_DISTANCE * MIN_DOG_DISTANCE));
        if _mm256_movemask_pd(_mm256_or_pd(far, apart)) != 0xf {
            return None;
        }
        let far_bits = _mm256_movemask_pd(far);
        let (dx, dy) = if far_bits == 0xf {
            (_mm256_setzero_pd(), _mm256_setzero_pd())
        } else {
            (
                _mm256_andnot_pd(far, _mm256_div_pd(ax, d2)),
                _mm256_andnot_pd(far, _mm256_div_pd(ay, d2)),
            )
        };
        let (cx, cy) = unit_or_zero4(ox, oy);
        let (sx, sy) = unit_or_zero4(sx, sy);
        let weighted = |c: __m256d, s: __m256d, d: __m256d| {
            _mm256_add_pd(
                _mm256_add_pd(
                    _mm256_mul_pd(c, _mm256_set1_pd(params.w_cohesion)),
                    _mm256_mul_pd(s, _mm256_set1_pd(params.w_separation)),
                ),
                _mm256_mul_pd(d, _mm256_set1_pd(params.w_dog)),
            )
        };
        let (vx, vy) = (weighted(cx, sx, dx), weighted(cy, sy, dy));
        let v2 = _mm256_add_pd(_mm256_mul_pd(vx, vx), _mm256_mul_pd(vy, vy));
        let max = params.v_sheep;
        let over = _mm256_cmp_pd::<_CMP_GT_OQ>(v2, _mm256_set1_pd(max * max));
        let scale = _mm256_div_pd(_mm256_set1_pd(max), _mm256_sqrt_pd(v2));
        let (vx, vy) = (
            _mm256_blendv_pd(vx, _mm256_mul_pd(vx, scale), over),
            _mm256_blendv_pd(vy, _mm256_mul_pd(vy, scale), over),
        );
        let side = _mm256_set1_pd(self.field.side);
        let nx = clamp4(_mm256_add_pd(px, vx), side);
        let ny = clamp4(_mm256_add_pd(py, vy), side);
        let (mut x, mut y) = ([0.0; FOUR], [0.0; FOUR]);
        let (nx, ny) = match params.detection_range() {
            None => (nx, ny),
            Some(range) => {
                let moves = _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_sqrt_pd(d2), _mm256_set1_pd(range));
                (
                    _mm256_blendv_pd(px, nx, moves),
                    _mm256_blendv_pd(py, ny, moves),
                )
            }
        };
        // SAFETY: both arrays hold four f64.
        unsafe {
            _mm256_storeu_pd(x.as_mut_ptr(), nx);
            _mm256_storeu_pd(y.as_mut_ptr(), ny);
        }
        Some((x, y))
    }
}
