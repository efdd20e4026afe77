//! The AVX-512F code of the geometry helpers: [`super::all_within`]'s bounding box.

use super::{box_within, Vec2};
use std::arch::x86_64::*;

/// [`super::all_within`] in AVX-512F: the coordinates x, y, x, y, … eight at a time (the last
/// four points or fewer in masked lanes) into running minima and maxima, two of each so
/// that their chains of dependent operations are half as long, and a flag of any
/// coordinate not finite; the lanes then halve down to one x and one y. The portable code
/// compiles to SSE2, two lanes at a time, and showed in mode training's profile.
///
/// # Safety
/// The CPU must support AVX-512F.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn all_within_avx512(points: &[Vec2], r2: f64) -> bool {
    let infinity = _mm512_set1_pd(f64::INFINITY);
    let (mut lo, mut hi) = ([infinity; 2], [_mm512_set1_pd(f64::NEG_INFINITY); 2]);
    let mut not_finite = 0u8;
    let coordinates = 2 * points.len();
    let at = points.as_ptr() as *const f64;
    let mut fold = |k: usize, valid: u8, v: __m512d| {
        lo[k] = _mm512_mask_min_pd(lo[k], valid, v, lo[k]);
        hi[k] = _mm512_mask_max_pd(hi[k], valid, v, hi[k]);
        // |v| < ∞ fails for ±∞ and NaN alike.
        not_finite |= _mm512_mask_cmp_pd_mask::<_CMP_NLT_UQ>(valid, _mm512_abs_pd(v), infinity);
    };
    let whole = coordinates / 8;
    for c in 0..whole {
        // SAFETY: Vec2 is repr(C), two f64; chunk c lies below `coordinates`.
        fold(c % 2, 0xff, unsafe { _mm512_loadu_pd(at.add(8 * c)) });
    }
    if !coordinates.is_multiple_of(8) {
        let valid = (0xffu32 >> (8 - coordinates % 8)) as u8;
        // SAFETY: only the `valid` lanes, all below `coordinates`, are read.
        fold(whole % 2, valid, unsafe {
            _mm512_maskz_loadu_pd(valid, at.add(8 * whole))
        });
    }
    // Lane parity is the axis: halving keeps x in even lanes, y in odd ones.
    let lo = _mm512_min_pd(lo[0], lo[1]);
    let hi = _mm512_max_pd(hi[0], hi[1]);
    let lo = _mm256_min_pd(_mm512_castpd512_pd256(lo), _mm512_extractf64x4_pd::<1>(lo));
    let hi = _mm256_max_pd(_mm512_castpd512_pd256(hi), _mm512_extractf64x4_pd::<1>(hi));
    let lo = _mm_min_pd(_mm256_castpd256_pd128(lo), _mm256_extractf128_pd::<1>(lo));
    let hi = _mm_max_pd(_mm256_castpd256_pd128(hi), _mm256_extractf128_pd::<1>(hi));
    let pair = |v: __m128d| Vec2::new(_mm_cvtsd_f64(v), _mm_cvtsd_f64(_mm_unpackhi_pd(v, v)));
    not_finite == 0 && box_within(pair(lo), pair(hi), r2)
}
