//! The close pairs of a gathered flock. Its cohesion comes from one total (`centroid`), so
//! the only pairwise work left is finding the pairs within R_ππ: for every slot `s`, the
//! slots `t ≥ s` with `(x_t − x_s)² + (y_t − y_s)² < R_ππ²` (each product and sum rounded
//! on its own, as the sweeps compute it), as flags that [`super::pairs`] turns into pairs
//! in slot order. A flag is a comparison, not a sum, so every path gives the same flags;
//! AVX-512F computes them four slots at a time against chunks of [`LANES`] slots.

use super::sweeps::{SweepPath, GROUP, LANES};
use crate::simd::SimdPath;

/// Bytes of flags per slot for a flock of `n`: one per chunk of [`LANES`] slots, padded to
/// whole 64-bit words.
pub(super) fn stride(n: usize) -> usize {
    n.div_ceil(64) * 8
}

/// Writes the flags of each of the first `n` slots of `xs`, `ys` to its [`stride`] bytes of
/// `masks` (slot after slot): byte `c`, bit `l` says whether slot `t = c·LANES + l` is
/// within R_ππ (`r_sep2` = R_ππ²) and `t < n`. The bytes of chunks wholly below the slot's
/// own chunk are left as they were (pairs are taken from their lower slot); the others,
/// padding included, are written.
///
/// `xs`, `ys` hold `n` slots and are readable up to whole chunks.
pub(super) fn close_flags(
    path: SweepPath,
    xs: &[f64],
    ys: &[f64],
    n: usize,
    r_sep2: f64,
    masks: &mut [u8],
) {
    let padded = n.div_ceil(LANES) * LANES;
    assert!(xs.len() >= padded && ys.len() >= padded && masks.len() >= n * stride(n));
    match path.simd() {
        // SAFETY: a SweepPath names AVX-512F only when the CPU supports it; lengths
        // asserted above.
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx512 if n >= GROUP => unsafe { avx512(xs, ys, n, r_sep2, masks) },
        _ => portable(xs, ys, n, r_sep2, masks),
    }
}

/// [`close_flags`] slot by slot, lane by lane.
fn portable(xs: &[f64], ys: &[f64], n: usize, r_sep2: f64, masks: &mut [u8]) {
    let stride = stride(n);
    for s in 0..n {
        let row = &mut masks[s * stride..][..stride];
        for (c, mask) in row.iter_mut().enumerate().skip(s / LANES) {
            let mut m = 0u8;
            for l in 0..LANES {
                let t = c * LANES + l;
                if t < n {
                    let (dx, dy) = (xs[t] - xs[s], ys[t] - ys[s]);
                    m |= u8::from(dx * dx + dy * dy < r_sep2) << l;
                }
            }
            *mask = m;
        }
    }
}

/// [`close_flags`] in AVX-512F: [`GROUP`] slots against each chunk from their first one's
/// (the last group ends at `n`, repeating slots before it, which rewrites their flags with
/// the same values).
///
/// # Safety
/// The CPU must support AVX-512F; `n ≥ GROUP`, and the lengths are those [`close_flags`]
/// asserts.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn avx512(xs: &[f64], ys: &[f64], n: usize, r_sep2: f64, masks: &mut [u8]) {
    use std::arch::x86_64::*;
    let (stride, chunks, whole) = (stride(n), n.div_ceil(LANES), n / LANES);
    let rs2 = _mm512_set1_pd(r_sep2);
    let mut next = 0;
    while next < n {
        let first = next.min(n - GROUP);
        next = first + GROUP;
        let xi: [__m512d; GROUP] = std::array::from_fn(|k| _mm512_set1_pd(xs[first + k]));
        let yi: [__m512d; GROUP] = std::array::from_fn(|k| _mm512_set1_pd(ys[first + k]));
        let rows = &mut masks[first * stride..][..GROUP * stride];
        let mut chunk = |c: usize, valid: __mmask8| {
            // SAFETY: c < chunks, so slots c·LANES .. c·LANES + LANES are readable.
            let (lx, ly) = unsafe {
                (
                    _mm512_loadu_pd(xs.as_ptr().add(c * LANES)),
                    _mm512_loadu_pd(ys.as_ptr().add(c * LANES)),
                )
            };
            for k in 0..GROUP {
                let dx = _mm512_sub_pd(lx, xi[k]);
                let dy = _mm512_sub_pd(ly, yi[k]);
                let d2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
                rows[k * stride + c] = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(valid, d2, rs2);
            }
        };
        for c in first / LANES..whole {
            chunk(c, 0xff);
        }
        if whole < chunks {
            chunk(whole, (0xffu32 >> (LANES - (n - whole * LANES))) as u8);
        }
        for c in chunks..stride {
            for k in 0..GROUP {
                rows[k * stride + c] = 0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// Every path's flags are the portable ones, and those are every pair's comparison.
        #[test]
        fn every_path_flags_the_close_pairs(
            pts in proptest::collection::vec((0.0f64..3.0, 0.0f64..3.0), 1..140),
        ) {
            let n = pts.len();
            let pad = |v: Vec<f64>| v.into_iter().chain(std::iter::repeat(f64::NAN)).take(n + LANES).collect::<Vec<_>>();
            let xs = pad(pts.iter().map(|p| p.0).collect());
            let ys = pad(pts.iter().map(|p| p.1).collect());
            let r_sep2 = 0.4 * 0.4;
            let stride = stride(n);
            let flags = |path: SweepPath| {
                let mut masks = vec![0xA5u8; n * stride];
                close_flags(path, &xs, &ys, n, r_sep2, &mut masks);
                // Only the bytes from each slot's own chunk on are defined.
                let defined = |s: usize| masks[s * stride..][s / LANES..stride].to_vec();
                (0..n).flat_map(defined).collect::<Vec<u8>>()
            };
            let portable = flags(SweepPath::portable());
            let mut at = 0;
            for s in 0..n {
                for c in s / LANES..stride {
                    for l in 0..LANES {
                        let t = c * LANES + l;
                        let close = t < n && {
                            let (dx, dy) = (pts[t].0 - pts[s].0, pts[t].1 - pts[s].1);
                            dx * dx + dy * dy < r_sep2
                        };
                        proptest::prop_assert_eq!(portable[at] >> l & 1 == 1, close, "slot {} of {}", t, s);
                    }
                    at += 1;
                }
            }
            for path in SweepPath::available() {
                proptest::prop_assert_eq!(&flags(path), &portable, "{:?}", path);
            }
        }
    }
}
