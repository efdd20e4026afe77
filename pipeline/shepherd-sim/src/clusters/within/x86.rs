//! The AVX-512F code of the cluster rows: eight points compared into a mask at once.

use super::CHUNK;
use crate::geometry::Vec2;
use std::arch::x86_64::*;

/// [`super::within_row`] in AVX-512F.
///
/// # Safety
/// The CPU must support AVX-512F; lengths as [`super::within_row`] asserts.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn avx512(xs: &[f64], ys: &[f64], p: Vec2, r2: f64, row: &mut [u64]) {
    let (px, py, r2) = (_mm512_set1_pd(p.x), _mm512_set1_pd(p.y), _mm512_set1_pd(r2));
    row.fill(0);
    for c in 0..xs.len() / CHUNK {
        let at = c * CHUNK;
        // SAFETY: at + 7 < xs.len() == ys.len() (whole chunks, asserted by the caller).
        let (x, y) = unsafe {
            (
                _mm512_loadu_pd(xs.as_ptr().add(at)),
                _mm512_loadu_pd(ys.as_ptr().add(at)),
            )
        };
        let (dx, dy) = (_mm512_sub_pd(x, px), _mm512_sub_pd(y, py));
        let d2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
        let close = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(d2, r2);
        row[at / 64] |= u64::from(close) << (at % 64);
    }
}
