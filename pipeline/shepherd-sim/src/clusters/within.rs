//! The bitset rows of the small-flock cluster analysis: which points lie within R_Λ of one
//! sheep. Comparisons of squared distances are exact, so every SIMD path gives the same
//! bits; AVX-512F compares eight points into a mask at once, the other paths run the
//! portable loop.

use crate::geometry::Vec2;
use crate::simd::{SimdPath, SupportedSimd};

#[cfg(target_arch = "x86_64")]
mod x86;

/// Points per comparison chunk; `xs` and `ys` are padded (with NaN) to whole chunks.
pub(super) const CHUNK: usize = 8;

/// Bit `b` of `row[w]` set when point `64 w + b` of `xs`, `ys` is closer to `p` than √`r2`,
/// the squared distance as `Vec2::norm_squared` of `P_j − p` computes it. `row` has one
/// word per 64 points; `xs`, `ys` hold whole chunks.
pub(super) fn within_row(
    simd: SupportedSimd,
    xs: &[f64],
    ys: &[f64],
    p: Vec2,
    r2: f64,
    row: &mut [u64],
) {
    assert!(xs.len() == ys.len() && xs.len().is_multiple_of(CHUNK) && row.len() * 64 >= xs.len());
    match simd.path() {
        // SAFETY: a SupportedSimd names AVX-512F only when the CPU supports it; lengths
        // asserted above.
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx512 => unsafe { x86::avx512(xs, ys, p, r2, row) },
        _ => portable(xs, ys, p, r2, row),
    }
}

fn portable(xs: &[f64], ys: &[f64], p: Vec2, r2: f64, row: &mut [u64]) {
    for (word, (cx, cy)) in row.iter_mut().zip(xs.chunks(64).zip(ys.chunks(64))) {
        let mut bits = 0u64;
        for (b, (&x, &y)) in cx.iter().zip(cy).enumerate() {
            let d = Vec2::new(x, y) - p;
            bits |= u64::from(d.norm_squared() < r2) << b;
        }
        *word = bits;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// Every path this CPU runs gives the portable rows.
        #[test]
        fn every_path_gives_the_portable_rows(
            pts in proptest::collection::vec((0u8..30, 0u8..30), 1..140),
            centre in (0u8..30, 0u8..30),
            r in proptest::sample::select(vec![0.0, 1.0, 3.0, 55.0]),
        ) {
            let padded = pts.len().div_ceil(CHUNK) * CHUNK;
            let coord = |v: u8| f64::from(v) * 0.5;
            let xs: Vec<f64> = pts.iter().map(|p| coord(p.0)).chain(std::iter::repeat(f64::NAN)).take(padded).collect();
            let ys: Vec<f64> = pts.iter().map(|p| coord(p.1)).chain(std::iter::repeat(f64::NAN)).take(padded).collect();
            let p = Vec2::new(coord(centre.0), coord(centre.1));
            let words = pts.len().div_ceil(64);
            let mut reference = vec![0u64; words];
            portable(&xs, &ys, p, r * r, &mut reference);
            for path in SupportedSimd::available() {
                let mut row = vec![u64::MAX; words];
                within_row(path, &xs, &ys, p, r * r, &mut row);
                proptest::prop_assert_eq!(&row, &reference, "{:?}", path);
            }
        }
    }
}
