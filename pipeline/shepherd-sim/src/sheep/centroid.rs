//! Cohesion of a gathered flock. When every pair of sheep is within R_Λ
//! ([`crate::geometry::all_within`], decided exactly), every sheep's neighbours are all the
//! others, and its summed offsets `Σ_j (P_j − P_i)` are `Σ_j u_j − n·u_i` with
//! `u = P − P_0`, the positions relative to slot 0: one total for the whole flock instead
//! of a sweep per sheep. This is the usual case (a flock the dog has gathered), and it is
//! what makes a 50-sheep step cheap; the sweeps then only look for the close pairs.
//!
//! The order of the operations is part of the simulator's results (every path runs this
//! code, so every path gives its bits): `u_k = x_k − x_0` for every slot; slot `k` adds to
//! lane `k mod 8` (each lane from +0), the lanes reduced in the sweep's tree; then
//! `total − n·u_i`, the product rounded before the difference. Centring on slot 0 keeps the
//! rounding of the total to the flock's size, not its distance from the origin.

use super::sweeps::{row_total, LANES};
use crate::geometry::Vec2;

/// The summed cohesion offsets of each of the first `n` slots (`n ≥ 1`) of `xs`, `ys` when
/// every pair is within R_Λ, written to `offsets`.
pub(super) fn gathered_offsets(xs: &[f64], ys: &[f64], n: usize, offsets: &mut [Vec2]) {
    let (xs, ys, offsets) = (&xs[..n], &ys[..n], &mut offsets[..n]);
    let (x0, y0) = (xs[0], ys[0]);
    let total = |v: &[f64], v0: f64| {
        let mut lanes = [0.0; LANES];
        let mut chunks = v.chunks_exact(LANES);
        for chunk in &mut chunks {
            for (lane, &p) in lanes.iter_mut().zip(chunk) {
                *lane += p - v0;
            }
        }
        for (lane, &p) in lanes.iter_mut().zip(chunks.remainder()) {
            *lane += p - v0;
        }
        row_total(lanes)
    };
    let (tx, ty) = (total(xs, x0), total(ys, y0));
    let count = n as f64;
    for ((offset, &x), &y) in offsets.iter_mut().zip(xs).zip(ys) {
        *offset = Vec2::new(tx - count * (x - x0), ty - count * (y - y0));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        /// The offsets are every sheep's `Σ_j (P_j − P_i)` up to rounding.
        #[test]
        fn gathered_offsets_are_the_sums_of_offsets(
            pts in proptest::collection::vec((0.0f64..40.0, 0.0f64..40.0), 1..120),
            at in (0.0f64..3000.0, 0.0f64..3000.0),
        ) {
            let xs: Vec<f64> = pts.iter().map(|p| at.0 + p.0).collect();
            let ys: Vec<f64> = pts.iter().map(|p| at.1 + p.1).collect();
            let mut offsets = vec![Vec2::ZERO; pts.len()];
            gathered_offsets(&xs, &ys, pts.len(), &mut offsets);
            for (i, offset) in offsets.iter().enumerate() {
                let sum = (0..pts.len()).fold(Vec2::ZERO, |s, j| {
                    s + Vec2::new(xs[j] - xs[i], ys[j] - ys[i])
                });
                // Rounding scales with the flock's extent and size, not with `at`.
                proptest::prop_assert!((*offset - sum).norm() < 1e-10, "{offset:?} vs {sum:?}");
            }
        }
    }

    #[test]
    fn the_total_follows_the_lanes_and_the_tree() {
        // Slot 8 joins lane 0 (after slot 0's +0); the tree is the sweep's.
        let xs = [0.0, 1e16, 1.0, -1e16, 1.0, 3.0, 1.0, -3.0, 0.5];
        let ys = [0.0; 9];
        let mut offsets = [Vec2::ZERO; 9];
        gathered_offsets(&xs, &ys, 9, &mut offsets);
        let v: [f64; 8] = [0.0 + 0.5, 1e16, 1.0, -1e16, 1.0, 3.0, 1.0, -3.0];
        let tree = ((v[0] + v[4]) + (v[2] + v[6])) + ((v[1] + v[5]) + (v[3] + v[7]));
        assert_eq!(offsets[0].x.to_bits(), tree.to_bits());
        assert_eq!(offsets[2].x.to_bits(), (tree - 9.0 * 1.0).to_bits());
    }
}
