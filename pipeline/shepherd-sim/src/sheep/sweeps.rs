//! The cohesion sweep of Eq. 2, the hot loop of the whole simulator: one sheep against a
//! row of sorted slots, summing the offsets `P_j − P_i` within R_Λ and flagging the slots
//! within R_ππ for the separation pass. It only reads the row, so the sweeps of different
//! sheep never wait on each other's stores.
//!
//! Written four ways (`crate::simd`): portable Rust here, SSE2, AVX and AVX-512F in `x86`.
//! LLVM leaves the portable loop scalar, and this loop is most of a step for a flock that
//! is not gathered (a gathered one, every pair within R_Λ, takes its cohesion from
//! `centroid` instead), hence the intrinsics. All four share one summation order, so they
//! give the same bits (tested below) and a result never depends on the machine it ran on:
//!
//! - the row is cut into chunks of [`LANES`] slots, the last one partial; slot `k` belongs
//!   to lane `k mod 8`;
//! - each lane's sum starts at +0 and adds, chunk after chunk, the slot's offset when it is
//!   within R_Λ and +0 otherwise (and +0 for the missing slots of the last chunk);
//! - the row's total is `((v0 + v4) + (v2 + v6)) + ((v1 + v5) + (v3 + v7))` over the lane
//!   sums `v`, the order in which one AVX-512 register halves down to a scalar.
//!
//! No operation is fused (no FMA): each product and sum is rounded on its own, as in the
//! portable code.

use crate::geometry::Vec2;
use crate::simd::{SimdPath, SupportedSimd};

#[cfg(target_arch = "x86_64")]
mod x86;

/// Lanes of the sweep: eight independent partial sums in a fixed order, which map to SIMD
/// registers while the result stays the same on every machine.
pub(crate) const LANES: usize = 8;

/// One sweep: sheep i at `(xi, yi)` against a row of `len` slots.
pub(super) struct Sweep<'a> {
    pub xi: f64,
    pub yi: f64,
    /// Positions of the row's slots, then whatever follows them up to a whole number of
    /// chunks (`masks.len() * LANES` elements): the SIMD paths load whole chunks and ignore
    /// the lanes past the row.
    pub xs: &'a [f64],
    pub ys: &'a [f64],
    pub len: usize,
    /// Per chunk of [`LANES`] slots (the last one partial), which lanes are within R_ππ
    /// (bit l for lane l): `len.div_ceil(LANES)` entries.
    pub masks: &'a mut [u8],
    /// R_Λ² and R_ππ².
    pub r_coh2: f64,
    pub r_sep2: f64,
}

/// [`GROUP`] sweeps of one row by different sheep, run side by side: each sheep's lane
/// sums are chains of dependent additions, and interleaving the chains of several sheep
/// keeps the adder busy. Each sheep's result is the one its own [`Sweep`] gives.
pub(super) struct GroupSweep<'a> {
    /// The group's positions, in the slot arrays (written at the step's start, so loads
    /// from them never wait on a store).
    pub xi: &'a [f64; GROUP],
    pub yi: &'a [f64; GROUP],
    /// As [`Sweep::xs`], `ys` and `len`.
    pub xs: &'a [f64],
    pub ys: &'a [f64],
    pub len: usize,
    /// Per sheep, as [`Sweep::masks`]: [`GROUP_MASKS`] entries per sheep, sheep after sheep,
    /// of which the first `len.div_ceil(LANES)` are written, and 0 up to a multiple of 8
    /// (so a sheep's masks read as whole 64-bit words of flags).
    pub masks: &'a mut [u8],
    pub r_coh2: f64,
    pub r_sep2: f64,
    /// Only slots from `from` on need flags: the masks of chunks wholly below it are set to
    /// 0 (the caller's pairs `(s, t)` have `t > s ≥ from`), on every path.
    pub from: usize,
}

/// Sheep per [`GroupSweep`].
pub(super) const GROUP: usize = 4;

/// Groups of [`GROUP`] slots that cover `slots` (at least [`GROUP`] of them) in order, as
/// `(first, skip)`: every [`GROUP`]-th slot from `slots.start`, the last group ending at
/// `slots.end` and repeating the `skip` slots before it that the group before covered.
pub(super) fn groups(slots: std::ops::Range<usize>) -> impl Iterator<Item = (usize, usize)> {
    let last = slots.end - GROUP;
    (0..slots.len().div_ceil(GROUP)).map(move |g| {
        let nominal = slots.start + g * GROUP;
        (nominal.min(last), nominal - nominal.min(last))
    })
}

/// Chunk masks per sheep of a [`GroupSweep`]: rows of up to 512 slots (a multiple of 8, so
/// a sheep's masks read as 64-bit words of flags).
pub(super) const GROUP_MASKS: usize = 64;

/// What a sweep returns: the row's summed offsets, and whether any slot is within R_ππ.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct RowSums {
    pub x: f64,
    pub y: f64,
    pub any_close: bool,
}

/// The lane sums' reduction, the same on every path.
#[inline]
pub(super) fn row_total(v: [f64; LANES]) -> f64 {
    ((v[0] + v[4]) + (v[2] + v[6])) + ((v[1] + v[5]) + (v[3] + v[7]))
}

impl Sweep<'_> {
    /// Runs the sweep on `path`: the offsets of slots within R_Λ summed for sheep i (in the
    /// order the module docs give); `masks` gets the slots within R_ππ.
    #[inline]
    pub fn run(self, path: SupportedSimd) -> RowSums {
        let padded = self.masks.len() * LANES;
        assert!(
            self.masks.len() == self.len.div_ceil(LANES)
                && self.xs.len() >= padded
                && self.ys.len() >= padded
        );
        match path.path() {
            // SAFETY: SSE2 is part of every x86_64 CPU.
            #[cfg(target_arch = "x86_64")]
            SimdPath::Sse2 => unsafe { self.sse2() },
            // SAFETY: a SupportedSimd names AVX only when the CPU supports it; lengths asserted
            // above (whole chunks readable).
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx => unsafe { self.avx() },
            // SAFETY: as above, for AVX-512F.
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => unsafe { self.avx512() },
            _ => self.portable(),
        }
    }

    /// The sweep in plain Rust: the reference the SIMD versions follow operation by operation.
    fn portable(self) -> RowSums {
        let Sweep {
            xi,
            yi,
            xs,
            ys,
            len,
            masks,
            r_coh2,
            r_sep2,
        } = self;
        let (mut sum_x, mut sum_y) = ([0.0; LANES], [0.0; LANES]);
        let mut any = 0u8;
        for (c, mask) in masks.iter_mut().enumerate() {
            let mut m = 0u8;
            for l in 0..LANES {
                let k = c * LANES + l;
                let (mx, my) = if k < len {
                    let (dx, dy) = (xs[k] - xi, ys[k] - yi);
                    let d2 = dx * dx + dy * dy;
                    m |= u8::from(d2 < r_sep2) << l;
                    if d2 < r_coh2 {
                        (dx, dy)
                    } else {
                        (0.0, 0.0)
                    }
                } else {
                    (0.0, 0.0)
                };
                sum_x[l] += mx;
                sum_y[l] += my;
            }
            *mask = m;
            any |= m;
        }
        RowSums {
            x: row_total(sum_x),
            y: row_total(sum_y),
            any_close: any != 0,
        }
    }
}

/// Separation directions of [`LANES`] close pairs at once, lane by lane as the scalar
/// `unit` computes them from the pair's offset `d`: `d2 = d·d`, then `d · (1/√d2)`. Only
/// lanes with `d2 > 0` hold a direction (the caller takes a fallback for the others).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct AwayUnits {
    pub x: [f64; LANES],
    pub y: [f64; LANES],
    pub d2: [f64; LANES],
}

impl AwayUnits {
    /// The directions of the offsets `(dx[l], dy[l])` on `path`: square roots and
    /// divisions are correctly rounded on every path, so all give the same bits.
    #[inline]
    pub fn of(path: SupportedSimd, dx: &[f64; LANES], dy: &[f64; LANES]) -> AwayUnits {
        match path.path() {
            // SAFETY: a SupportedSimd names AVX-512F only when the CPU supports it.
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => unsafe { AwayUnits::avx512(dx, dy) },
            _ => AwayUnits::portable(dx, dy),
        }
    }

    fn portable(dx: &[f64; LANES], dy: &[f64; LANES]) -> AwayUnits {
        let mut u = AwayUnits {
            x: [0.0; LANES],
            y: [0.0; LANES],
            d2: [0.0; LANES],
        };
        for l in 0..LANES {
            let d2 = dx[l] * dx[l] + dy[l] * dy[l];
            let inv = 1.0 / d2.sqrt();
            (u.x[l], u.y[l], u.d2[l]) = (dx[l] * inv, dy[l] * inv, d2);
        }
        u
    }
}

/// A close pair `(s, t)` of sorted slots, `s < t`, packed as `s | t << 32`.
pub(super) fn pair(s: usize, t: usize) -> u64 {
    s as u64 | (t as u64) << 32
}

/// The slots of a [`pair`].
pub(crate) fn unpair(p: u64) -> (usize, usize) {
    ((p & 0xffff_ffff) as usize, (p >> 32) as usize)
}

impl GroupSweep<'_> {
    /// Runs the [`GROUP`] sweeps on `path`: each sheep's summed offsets and masks those of
    /// its own [`Sweep::run`].
    #[inline]
    pub fn run(self, path: SupportedSimd) -> [Vec2; GROUP] {
        let chunks = self.len.div_ceil(LANES);
        assert!(
            chunks <= GROUP_MASKS
                && self.masks.len() == GROUP * GROUP_MASKS
                && self.xs.len() >= chunks * LANES
                && self.ys.len() >= chunks * LANES
        );
        match path.path() {
            // SAFETY: a SupportedSimd names AVX-512F only when the CPU supports it; lengths
            // asserted above (whole chunks readable, one mask per chunk and sheep).
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => unsafe { self.avx512() },
            _ => self.one_by_one(path),
        }
    }

    /// The sweeps one after the other, each on `path`.
    fn one_by_one(self, path: SupportedSimd) -> [Vec2; GROUP] {
        let chunks = self.len.div_ceil(LANES);
        let mut masks = self.masks.chunks_exact_mut(GROUP_MASKS);
        std::array::from_fn(|k| {
            let masks = masks.next().expect("GROUP mask rows");
            masks[chunks..chunks.next_multiple_of(8)].fill(0);
            let masks = &mut masks[..chunks];
            let sums = Sweep {
                xi: self.xi[k],
                yi: self.yi[k],
                xs: self.xs,
                ys: self.ys,
                len: self.len,
                masks,
                r_coh2: self.r_coh2,
                r_sep2: self.r_sep2,
            }
            .run(path);
            masks[..(self.from / LANES).min(chunks)].fill(0);
            Vec2::new(sums.x, sums.y)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_cover_their_slots_in_order_the_last_ending_at_the_end() {
        for start in 0..5 {
            for len in GROUP..40 {
                let slots = start..start + len;
                let mut covered = start;
                for (first, skip) in groups(slots.clone()) {
                    assert!(first >= start && first + GROUP <= slots.end);
                    assert_eq!(first + skip, covered, "{slots:?}");
                    covered = first + GROUP;
                }
                assert_eq!(covered, slots.end, "{slots:?}");
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// Every path this CPU runs against the portable sweep, to the bit, on rows of every
        /// length (full chunks and a partial last one).
        #[test]
        fn every_sweep_path_gives_the_portable_bits(
            pts in proptest::collection::vec((0.0f64..12.0, 0.0f64..12.0), 0..120),
            centre in (0.0f64..12.0, 0.0f64..12.0),
            r_coh in proptest::sample::select(vec![0.0, 2.0, 5.0, 55.0]),
        ) {
            // The row is followed by other slots (in range, to be ignored) up to whole chunks.
            let n = pts.len();
            let padded = n.div_ceil(LANES) * LANES;
            let xs: Vec<f64> = pts.iter().map(|p| p.0).chain(std::iter::repeat(centre.0)).take(padded).collect();
            let ys: Vec<f64> = pts.iter().map(|p| p.1).chain(std::iter::repeat(centre.1)).take(padded).collect();
            let (xi, yi) = centre;
            let run = |path: SupportedSimd| {
                let mut masks = vec![0xAAu8; n.div_ceil(LANES)];
                let sweep = Sweep {
                    xi,
                    yi,
                    xs: &xs,
                    ys: &ys,
                    len: n,
                    masks: &mut masks,
                    r_coh2: r_coh * r_coh,
                    r_sep2: 4.0,
                };
                let sums = sweep.run(path);
                (sums, masks)
            };
            let portable = run(SupportedSimd::portable());
            for path in SupportedSimd::available() {
                let other = run(path);
                proptest::prop_assert_eq!(portable.0.x.to_bits(), other.0.x.to_bits(), "{:?}", path);
                proptest::prop_assert_eq!(portable.0.y.to_bits(), other.0.y.to_bits(), "{:?}", path);
                proptest::prop_assert_eq!(portable.0.any_close, other.0.any_close, "{:?}", path);
                proptest::prop_assert_eq!(&portable.1, &other.1, "{:?}", path);
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// A group sweep gives each sheep its own portable sweep's bits, on every path.
        #[test]
        fn every_group_sweep_gives_each_sheeps_portable_bits(
            pts in proptest::collection::vec((0.0f64..12.0, 0.0f64..12.0), 1..=300),
            sheep in proptest::collection::vec((0.0f64..12.0, 0.0f64..12.0), GROUP),
            r_coh in proptest::sample::select(vec![0.0, 2.0, 5.0, 55.0]),
            from in 0usize..310,
        ) {
            let n = pts.len();
            let chunks = n.div_ceil(LANES);
            let xs: Vec<f64> = pts.iter().map(|p| p.0).chain(std::iter::repeat(1.0)).take(chunks * LANES).collect();
            let ys: Vec<f64> = pts.iter().map(|p| p.1).chain(std::iter::repeat(1.0)).take(chunks * LANES).collect();
            for path in SupportedSimd::available() {
                let mut masks = vec![0xAAu8; GROUP * GROUP_MASKS];
                let sums = GroupSweep {
                    xi: &std::array::from_fn(|k| sheep[k].0),
                    yi: &std::array::from_fn(|k| sheep[k].1),
                    xs: &xs,
                    ys: &ys,
                    len: n,
                    masks: &mut masks,
                    r_coh2: r_coh * r_coh,
                    r_sep2: 4.0,
                    from,
                }
                .run(path);
                // Chunks wholly below `from` are not flagged.
                let flagged = from / LANES;
                for (k, &(xi, yi)) in sheep.iter().enumerate() {
                    let mut own = vec![0x55u8; chunks];
                    let one = Sweep { xi, yi, xs: &xs, ys: &ys, len: n, masks: &mut own, r_coh2: r_coh * r_coh, r_sep2: 4.0 }
                        .run(SupportedSimd::portable());
                    own[..flagged.min(chunks)].fill(0);
                    proptest::prop_assert_eq!(one.x.to_bits(), sums[k].x.to_bits(), "{:?}", path);
                    proptest::prop_assert_eq!(one.y.to_bits(), sums[k].y.to_bits(), "{:?}", path);
                    proptest::prop_assert_eq!(&own[..], &masks[k * GROUP_MASKS..][..chunks], "{:?}", path);
                    let padding = &masks[k * GROUP_MASKS + chunks..k * GROUP_MASKS + chunks.next_multiple_of(8)];
                    proptest::prop_assert!(padding.iter().all(|&m| m == 0), "{:?}", path);
                }
            }
        }
    }

    proptest::proptest! {
        /// Every path's separation directions are the scalar `unit` of the kernel, to the bit.
        #[test]
        fn every_path_gives_the_scalar_away_units(
            offsets in proptest::collection::vec((-0.5f64..0.5, -0.5f64..0.5), LANES),
        ) {
            let dx: [f64; LANES] = std::array::from_fn(|l| offsets[l].0);
            let dy: [f64; LANES] = std::array::from_fn(|l| offsets[l].1);
            for path in SupportedSimd::available() {
                let u = AwayUnits::of(path, &dx, &dy);
                for l in 0..LANES {
                    let d = crate::geometry::Vec2::new(dx[l], dy[l]);
                    let unit = d * (1.0 / d.norm_squared().sqrt());
                    proptest::prop_assert_eq!(u.d2[l].to_bits(), d.norm_squared().to_bits());
                    proptest::prop_assert_eq!(u.x[l].to_bits(), unit.x.to_bits(), "{:?}", path);
                    proptest::prop_assert_eq!(u.y[l].to_bits(), unit.y.to_bits(), "{:?}", path);
                }
            }
        }
    }

    #[test]
    fn every_path_reduces_the_lanes_in_the_documented_tree() {
        // Offsets whose sum depends on the order; slot k is lane k, and slot 8 joins lane 0.
        let mut v = [0.0; 16];
        v[..9].copy_from_slice(&[1e16, 1.0, -1e16, 1.0, 1.0, 3.0, 1.0, -3.0, 0.5]);
        let lane0 = v[0] + v[8];
        let tree = ((lane0 + v[4]) + (v[2] + v[6])) + ((v[1] + v[5]) + (v[3] + v[7]));
        let ys = [0.0; 16];
        for path in SupportedSimd::available() {
            let mut masks = [0u8; 2];
            let sums = Sweep {
                xi: 0.0,
                yi: 0.0,
                xs: &v,
                ys: &ys,
                len: 9,
                masks: &mut masks,
                r_coh2: f64::MAX,
                r_sep2: 0.0,
            }
            .run(path);
            assert_eq!(sums.x.to_bits(), tree.to_bits(), "{path:?}");
        }
    }
}
