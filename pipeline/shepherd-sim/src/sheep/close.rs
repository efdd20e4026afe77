//! The close pairs of a gathered flock. Its cohesion comes from one total (`centroid`), so
//! the only pairwise work left is finding the pairs within R_ππ: for every slot `s`, the
//! slots `t ≥ s` with `(x_t − x_s)² + (y_t − y_s)² < R_ππ²` (each product and sum rounded
//! on its own, as the sweeps compute it), as flags that [`super::pairs`] turns into pairs
//! in slot order. A flag is a comparison, not a sum, so every path gives the same flags;
//! AVX-512F computes them four slots at a time against chunks of slots, in single
//! precision where that provably gives the f64 flags (`narrow`), in f64 elsewhere; AVX
//! (the widest path of AVX2 machines) one slot at a time against four, in f64.

mod narrow;
#[cfg(target_arch = "x86_64")]
mod x86;

use super::sweeps::{GROUP, LANES};
use crate::simd::{SimdPath, SupportedSimd};

/// 64-bit words of flags per slot for a flock of `n`.
pub(super) fn words_per_slot(n: usize) -> usize {
    n.div_ceil(64)
}

/// Writes the flags of each of the first `n` slots of `xs`, `ys` to its [`words_per_slot`]
/// words of `words` (slot after slot): bit `b` of word `w` says whether slot
/// `t = 64·w + b` is within R_ππ (`r_sep2` = R_ππ²) and `t < n`. Only the bits of slots
/// `t > s` are defined (pairs are taken from their lower slot); the others may hold
/// anything.
///
/// `xs`, `ys` hold `n` slots and are readable up to whole chunks of [`LANES`].
pub(super) fn close_flags(
    path: SupportedSimd,
    xs: &[f64],
    ys: &[f64],
    n: usize,
    r_sep2: f64,
    words: &mut [u64],
) {
    let padded = n.div_ceil(LANES) * LANES;
    assert!(xs.len() >= padded && ys.len() >= padded && words.len() >= n * words_per_slot(n));
    match path.path() {
        // SAFETY: a SupportedSimd names AVX-512F only when the CPU supports it; lengths
        // asserted above.
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx512 if n >= GROUP => unsafe { x86::avx512(xs, ys, n, r_sep2, words) },
        // SAFETY: a SupportedSimd names AVX only when the CPU supports it; lengths asserted
        // above.
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx => unsafe { x86::avx(xs, ys, n, r_sep2, words) },
        _ => portable(xs, ys, n, r_sep2, words),
    }
}

/// [`close_flags`] slot by slot, pair by pair (bits of slots `t ≤ s` left 0).
fn portable(xs: &[f64], ys: &[f64], n: usize, r_sep2: f64, words: &mut [u64]) {
    let per = words_per_slot(n);
    for s in 0..n {
        let row = &mut words[s * per..][..per];
        row.fill(0);
        for t in s + 1..n {
            let (dx, dy) = (xs[t] - xs[s], ys[t] - ys[s]);
            row[t / 64] |= u64::from(dx * dx + dy * dy < r_sep2) << (t % 64);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::test_runner::TestCaseError;

    /// Every path flags exactly the pairs of `pts` within `r_sep2` above each slot, and
    /// nothing past the flock.
    fn every_path_flags_exactly(pts: &[(f64, f64)], r_sep2: f64) -> Result<(), TestCaseError> {
        let n = pts.len();
        let pad = |v: Vec<f64>| {
            v.into_iter()
                .chain(std::iter::repeat(f64::NAN))
                .take(n + LANES)
                .collect::<Vec<_>>()
        };
        let xs = pad(pts.iter().map(|p| p.0).collect());
        let ys = pad(pts.iter().map(|p| p.1).collect());
        let per = words_per_slot(n);
        for path in SupportedSimd::available() {
            let mut words = vec![0xA5A5_A5A5_A5A5_A5A5u64; n * per];
            close_flags(path, &xs, &ys, n, r_sep2, &mut words);
            for s in 0..n {
                for t in s + 1..n {
                    let (dx, dy) = (pts[t].0 - pts[s].0, pts[t].1 - pts[s].1);
                    let flagged = words[s * per + t / 64] >> (t % 64) & 1 == 1;
                    proptest::prop_assert_eq!(
                        flagged,
                        dx * dx + dy * dy < r_sep2,
                        "{:?}: {} of {}",
                        path,
                        t,
                        s
                    );
                }
                let past = |w: usize| (n - 64 * w).min(64);
                for w in (s + 1) / 64..per {
                    let beyond = if past(w) == 64 {
                        0
                    } else {
                        u64::MAX << past(w)
                    };
                    proptest::prop_assert_eq!(words[s * per + w] & beyond, 0, "{:?}", path);
                }
            }
        }
        Ok(())
    }

    /// A coordinate that is not finite (which the single-precision test leaves to f64)
    /// is never within R_ππ, in any slot and on every path.
    #[test]
    fn coordinates_not_finite_are_never_close() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for at in [0, 5, 19] {
                let mut pts: Vec<(f64, f64)> = (0..20).map(|k| (0.1 * k as f64, 0.05)).collect();
                pts[at].0 = bad;
                every_path_flags_exactly(&pts, 0.4 * 0.4).unwrap();
                pts[at] = (0.05, bad);
                every_path_flags_exactly(&pts, 0.4 * 0.4).unwrap();
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// Every path flags exactly the pairs within R_ππ above each slot.
        #[test]
        fn every_path_flags_the_close_pairs(
            pts in proptest::collection::vec((0.0f64..3.0, 0.0f64..3.0), 1..140),
        ) {
            every_path_flags_exactly(&pts, 0.4 * 0.4)?;
        }

        /// Pairs R_ππ apart give or take a few units in the last place, far from slot 0 (so
        /// the single-precision coordinates are coarse) and in flocks of every size the
        /// prefilter takes: each must get its f64 flag.
        #[test]
        fn pairs_at_the_radius_get_their_f64_flags(
            pairs in proptest::collection::vec((0.0f64..std::f64::consts::TAU, -6i32..=6), 2..80),
            far in proptest::sample::select(vec![0.0, 3.0, 55.0, 1e4, 1e7]),
            r in proptest::sample::select(vec![0.4, 0.44, 1.0, 3e-9]),
        ) {
            // Slot 0 at the origin, then pairs along a line: a at (far + k, far), b one
            // R_ππ (scaled by 1 + j ulps) away from a.
            let mut pts = vec![(0.0, 0.0)];
            for (k, &(angle, ulps)) in pairs.iter().enumerate() {
                let a = (far + 3.0 * r * k as f64, far);
                let d = r * (1.0 + f64::from(ulps) * f64::EPSILON);
                pts.push(a);
                pts.push((a.0 + d * angle.cos(), a.1 + d * angle.sin()));
            }
            every_path_flags_exactly(&pts, r * r)?;
        }
    }
}
