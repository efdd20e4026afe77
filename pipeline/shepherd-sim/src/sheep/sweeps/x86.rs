//! The x86_64 sweeps: SSE2 (four registers of two lanes), AVX (two registers of four) and
//! AVX-512F (one register of eight). Each performs the portable sweep's per-lane operations
//! in the same order, loads whole chunks and treats the lanes past the row as out of range
//! (+0 offsets, no R_ππ flag), and reduces the lanes in the same tree, so all give the
//! portable sweep's bits. Loads are plain ones: masked loads measured far slower here.

use super::{AwayUnits, GroupSweep, RowSums, Sweep, GROUP, GROUP_MASKS, LANES};
use crate::geometry::Vec2;
use std::arch::x86_64::*;

/// Lane masks of the last chunk: the eight entries from `LANES − t` select the first t lanes.
static VALID_LANES: [i64; 16] = [-1, -1, -1, -1, -1, -1, -1, -1, 0, 0, 0, 0, 0, 0, 0, 0];

/// The eight lane masks of a chunk whose first `t` lanes hold slots of the row (1 ≤ t ≤ 8).
fn valid_lanes(t: usize) -> &'static [i64] {
    &VALID_LANES[LANES - t..][..LANES]
}

/// The last step of the reduction, from `[(v0+v4)+(v2+v6), (v1+v5)+(v3+v7)]` of x and of y.
#[target_feature(enable = "sse2")]
#[inline]
fn finish(pairs_x: __m128d, pairs_y: __m128d, any: u8) -> RowSums {
    let both = _mm_add_pd(
        _mm_unpacklo_pd(pairs_x, pairs_y),
        _mm_unpackhi_pd(pairs_x, pairs_y),
    );
    RowSums {
        x: _mm_cvtsd_f64(both),
        y: _mm_cvtsd_f64(_mm_unpackhi_pd(both, both)),
        any_close: any != 0,
    }
}

/// `[v0+v4, v1+v5, v2+v6, v3+v7]` down to `[(v0+v4)+(v2+v6), (v1+v5)+(v3+v7)]` (called
/// from the AVX and AVX-512F sweeps only).
#[target_feature(enable = "avx")]
#[inline]
fn halve256(v: __m256d) -> __m128d {
    _mm_add_pd(_mm256_castpd256_pd128(v), _mm256_extractf128_pd::<1>(v))
}

impl Sweep<'_> {
    /// The sweep in SSE2, part of the x86_64 baseline (no detection needed, but the
    /// function names the feature so the intrinsics inline): register r of x and of y
    /// holds lanes 2r and 2r + 1.
    #[target_feature(enable = "sse2")]
    pub(super) fn sse2(self) -> RowSums {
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
        let padded = masks.len() * LANES;
        assert!(xs.len() >= padded && ys.len() >= padded);
        let (xi2, yi2) = (_mm_set1_pd(xi), _mm_set1_pd(yi));
        let (rc2, rs2) = (_mm_set1_pd(r_coh2), _mm_set1_pd(r_sep2));
        let (mut sx, mut sy) = ([_mm_setzero_pd(); 4], [_mm_setzero_pd(); 4]);
        let mut any = 0u8;
        for (c, mask) in masks.iter_mut().enumerate() {
            let at = c * LANES;
            let valid = valid_lanes((len - at).min(LANES));
            let mut close = 0;
            for r in 0..4 {
                let k = at + 2 * r;
                // SAFETY: k + 1 < padded, within both slices (asserted above); the lane
                // masks are two i64 of a 16-array.
                unsafe {
                    let lanes = _mm_castsi128_pd(_mm_loadu_si128(valid[2 * r..].as_ptr().cast()));
                    let dx = _mm_sub_pd(_mm_loadu_pd(xs.as_ptr().add(k)), xi2);
                    let dy = _mm_sub_pd(_mm_loadu_pd(ys.as_ptr().add(k)), yi2);
                    let d2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
                    let inside = _mm_and_pd(lanes, _mm_cmplt_pd(d2, rc2));
                    sx[r] = _mm_add_pd(sx[r], _mm_and_pd(inside, dx));
                    sy[r] = _mm_add_pd(sy[r], _mm_and_pd(inside, dy));
                    let near = _mm_and_pd(lanes, _mm_cmplt_pd(d2, rs2));
                    close |= _mm_movemask_pd(near) << (2 * r);
                }
            }
            *mask = close as u8;
            any |= close as u8;
        }
        let pairs = |s: [__m128d; 4]| _mm_add_pd(_mm_add_pd(s[0], s[2]), _mm_add_pd(s[1], s[3]));
        finish(pairs(sx), pairs(sy), any)
    }

    /// The sweep in AVX: `lo` registers hold lanes 0–3, `hi` lanes 4–7.
    ///
    /// # Safety
    /// The CPU must support AVX, and `xs`, `ys` must hold `masks.len() * LANES` elements.
    #[target_feature(enable = "avx")]
    pub(super) unsafe fn avx(self) -> RowSums {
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
        let (xi4, yi4) = (_mm256_set1_pd(xi), _mm256_set1_pd(yi));
        let (rc2, rs2) = (_mm256_set1_pd(r_coh2), _mm256_set1_pd(r_sep2));
        // x lanes 0–3, x lanes 4–7, y lanes 0–3, y lanes 4–7.
        let mut s = [_mm256_setzero_pd(); 4];
        let mut any = 0u8;
        for (c, mask) in masks.iter_mut().enumerate() {
            let at = c * LANES;
            let valid = valid_lanes((len - at).min(LANES));
            let mut close = 0;
            for half in 0..2 {
                let k = at + 4 * half;
                // SAFETY: k + 3 < masks.len() * LANES, within both slices (caller's
                // contract); the lane masks are four i64 of a 16-array.
                unsafe {
                    let lanes =
                        _mm256_castsi256_pd(_mm256_loadu_si256(valid[4 * half..].as_ptr().cast()));
                    let dx = _mm256_sub_pd(_mm256_loadu_pd(xs.as_ptr().add(k)), xi4);
                    let dy = _mm256_sub_pd(_mm256_loadu_pd(ys.as_ptr().add(k)), yi4);
                    let d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
                    let inside = _mm256_and_pd(lanes, _mm256_cmp_pd::<_CMP_LT_OQ>(d2, rc2));
                    s[half] = _mm256_add_pd(s[half], _mm256_and_pd(inside, dx));
                    s[2 + half] = _mm256_add_pd(s[2 + half], _mm256_and_pd(inside, dy));
                    let near = _mm256_and_pd(lanes, _mm256_cmp_pd::<_CMP_LT_OQ>(d2, rs2));
                    close |= _mm256_movemask_pd(near) << (4 * half);
                }
            }
            *mask = close as u8;
            any |= close as u8;
        }
        let pairs = |lo: __m256d, hi: __m256d| halve256(_mm256_add_pd(lo, hi));
        finish(pairs(s[0], s[1]), pairs(s[2], s[3]), any)
    }

    /// The sweep in AVX-512F: all eight lanes in one register, the lanes past the row
    /// masked off in the comparisons. A lane outside R_Λ keeps its sum instead of adding
    /// +0: the same bits, since a lane sum starts at +0 and so is never −0 (the one value
    /// that adding +0 changes).
    ///
    /// # Safety
    /// The CPU must support AVX-512F, and `xs`, `ys` must hold `masks.len() * LANES`
    /// elements.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn avx512(self) -> RowSums {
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
        let (xi8, yi8) = (_mm512_set1_pd(xi), _mm512_set1_pd(yi));
        let (rc2, rs2) = (_mm512_set1_pd(r_coh2), _mm512_set1_pd(r_sep2));
        let (mut sx, mut sy) = (_mm512_setzero_pd(), _mm512_setzero_pd());
        let mut any = 0u8;
        for (c, mask) in masks.iter_mut().enumerate() {
            let at = c * LANES;
            let valid: __mmask8 = (0xffu32 >> (LANES - (len - at).min(LANES))) as u8;
            // SAFETY: at + 7 < masks.len() * LANES, within both slices (caller's contract).
            let (lx, ly) = unsafe { load_chunk(xs, ys, c) };
            let dx = _mm512_sub_pd(lx, xi8);
            let dy = _mm512_sub_pd(ly, yi8);
            let d2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
            let inside = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(valid, d2, rc2);
            sx = _mm512_mask_add_pd(sx, inside, sx, dx);
            sy = _mm512_mask_add_pd(sy, inside, sy, dy);
            let close = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(valid, d2, rs2);
            *mask = close;
            any |= close;
        }
        finish(halve512(sx), halve512(sy), any)
    }
}

/// `[(v0+v4)+(v2+v6), (v1+v5)+(v3+v7)]` of the eight lanes of `v` (AVX-512F sweeps).
#[target_feature(enable = "avx512f")]
#[inline]
fn halve512(v: __m512d) -> __m128d {
    halve256(_mm256_add_pd(
        _mm512_castpd512_pd256(v),
        _mm512_extractf64x4_pd::<1>(v),
    ))
}

/// The totals of eight registers of lane sums, each reduced in the tree of `row_total`
/// (the same additions, on the same operands, as [`halve512`] and [`finish`]), eight at a
/// time: 21 operations instead of five per register.
#[target_feature(enable = "avx512f")]
#[inline]
fn totals8(v: [__m512d; 8]) -> [f64; 8] {
    // [a0..a3 | b0..b3] + [a4..a7 | b4..b7]: per register the pairs v_l + v_(l+4), l < 4.
    let fours = |a: __m512d, b: __m512d| {
        _mm512_add_pd(
            _mm512_shuffle_f64x2::<0b01_00_01_00>(a, b),
            _mm512_shuffle_f64x2::<0b11_10_11_10>(a, b),
        )
    };
    // Per register, (v0+v4)+(v2+v6) and (v1+v5)+(v3+v7), as 128-bit lanes of four registers.
    let twos = |p: __m512d, q: __m512d| {
        _mm512_add_pd(
            _mm512_shuffle_f64x2::<0b10_00_10_00>(p, q),
            _mm512_shuffle_f64x2::<0b11_01_11_01>(p, q),
        )
    };
    let first = twos(fours(v[0], v[1]), fours(v[2], v[3]));
    let second = twos(fours(v[4], v[5]), fours(v[6], v[7]));
    // Lanes [t0, t4, t1, t5, t2, t6, t3, t7] of the totals t.
    let both = _mm512_add_pd(
        _mm512_unpacklo_pd(first, second),
        _mm512_unpackhi_pd(first, second),
    );
    let mut lanes = [0.0; 8];
    // SAFETY: eight f64.
    unsafe { _mm512_storeu_pd(lanes.as_mut_ptr(), both) };
    std::array::from_fn(|r| lanes[2 * (r % 4) + r / 4])
}

/// The state of a [`GroupSweep`] in AVX-512F: the group's sheep, the radii, and each
/// sheep's eight lane sums of x and of y.
struct Group {
    xi: [__m512d; GROUP],
    yi: [__m512d; GROUP],
    rc2: __m512d,
    rs2: __m512d,
    sx: [__m512d; GROUP],
    sy: [__m512d; GROUP],
}

impl Group {
    /// Chunk `c` of the row for every sheep of the group: the offsets of the `valid` lanes
    /// within R_Λ added to the lane sums, and (`FLAG`) the lanes within R_ππ stored in
    /// `masks`, else 0.
    ///
    /// # Safety
    /// The CPU must support AVX-512F; slots `c·LANES .. c·LANES + LANES` of `xs` and `ys`
    /// must exist, and `masks` hold `GROUP · GROUP_MASKS` entries with `c < GROUP_MASKS`.
    #[target_feature(enable = "avx512f")]
    #[inline]
    unsafe fn chunk<const FLAG: bool>(
        &mut self,
        xs: &[f64],
        ys: &[f64],
        c: usize,
        valid: __mmask8,
        masks: &mut [u8],
    ) {
        // SAFETY: the chunk's slots exist (caller's contract).
        let (lx, ly) = unsafe { load_chunk(xs, ys, c) };
        for k in 0..GROUP {
            let dx = _mm512_sub_pd(lx, self.xi[k]);
            let dy = _mm512_sub_pd(ly, self.yi[k]);
            let d2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
            let inside = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(valid, d2, self.rc2);
            self.sx[k] = _mm512_mask_add_pd(self.sx[k], inside, self.sx[k], dx);
            self.sy[k] = _mm512_mask_add_pd(self.sy[k], inside, self.sy[k], dy);
            masks[k * GROUP_MASKS + c] = if FLAG {
                _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(valid, d2, self.rs2)
            } else {
                0
            };
        }
    }
}

/// The positions of chunk `c`.
///
/// # Safety
/// The CPU must support AVX-512F, and slots `c·LANES .. c·LANES + LANES` of `xs` and `ys`
/// must exist.
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn load_chunk(xs: &[f64], ys: &[f64], c: usize) -> (__m512d, __m512d) {
    let at = c * LANES;
    debug_assert!(xs.len() >= at + LANES && ys.len() >= at + LANES);
    // SAFETY: the caller's contract.
    unsafe {
        (
            _mm512_loadu_pd(xs.as_ptr().add(at)),
            _mm512_loadu_pd(ys.as_ptr().add(at)),
        )
    }
}

impl GroupSweep<'_> {
    /// The [`GROUP`] sweeps in AVX-512F, chunk by chunk: each chunk's positions loaded once,
    /// then each sheep's operations of [`Sweep::avx512`] on it.
    ///
    /// # Safety
    /// The CPU must support AVX-512F, `xs`, `ys` must hold `len.div_ceil(LANES) * LANES`
    /// elements and `masks` `GROUP` times `GROUP_MASKS` (at least `len.div_ceil(LANES)`).
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn avx512(self) -> [Vec2; GROUP] {
        // The scalars one load each: LLVM merged neighbouring fields into vector loads
        // that the caller's separate stores just before could not forward to (measured at
        // an eighth of the sweep's time, three times). A volatile read is never merged.
        // SAFETY: each pointer is a reference to a field of `self`.
        let (len, r_coh2, r_sep2, from) = unsafe {
            (
                std::ptr::read_volatile(&self.len),
                std::ptr::read_volatile(&self.r_coh2),
                std::ptr::read_volatile(&self.r_sep2),
                std::ptr::read_volatile(&self.from),
            )
        };
        let GroupSweep {
            xi,
            yi,
            xs,
            ys,
            masks,
            ..
        } = self;
        let chunks = len.div_ceil(LANES);
        assert!(chunks <= GROUP_MASKS && masks.len() == GROUP * GROUP_MASKS);
        assert!(xs.len() >= chunks * LANES && ys.len() >= chunks * LANES);
        // Loops, not array::from_fn: its closure is not compiled for AVX-512F, so it stayed
        // a call (2 % of a step, measured).
        let (mut xv, mut yv) = ([_mm512_setzero_pd(); GROUP], [_mm512_setzero_pd(); GROUP]);
        for k in 0..GROUP {
            (xv[k], yv[k]) = (_mm512_set1_pd(xi[k]), _mm512_set1_pd(yi[k]));
        }
        let mut group = Group {
            xi: xv,
            yi: yv,
            rc2: _mm512_set1_pd(r_coh2),
            rs2: _mm512_set1_pd(r_sep2),
            sx: [_mm512_setzero_pd(); GROUP],
            sy: [_mm512_setzero_pd(); GROUP],
        };
        // Three runs of chunks, so that no chunk computes a mask it does not need: whole
        // chunks wholly below `from` (no flags), the other whole chunks, and the partial
        // last one with its lanes masked. Every pair's operations are those of the loop
        // over all chunks that `Sweep::avx512` runs.
        let (whole, below) = (len / LANES, from.min(len) / LANES);
        // The partial last chunk: its valid lanes, and whether all of them lie below
        // `from` (then it is not flagged, as on every path).
        let last = if whole < chunks {
            let valid = (0xffu32 >> (LANES - (len - whole * LANES))) as u8;
            Some((valid, (whole + 1) * LANES > from))
        } else {
            None
        };
        // SAFETY (every call): c < chunks, so the chunk's slots are readable (asserted
        // above); `valid` masks the lanes past the row.
        unsafe {
            for c in 0..below {
                group.chunk::<false>(xs, ys, c, 0xff, masks);
            }
            for c in below..whole {
                group.chunk::<true>(xs, ys, c, 0xff, masks);
            }
            match last {
                Some((valid, true)) => group.chunk::<true>(xs, ys, whole, valid, masks),
                Some((valid, false)) => group.chunk::<false>(xs, ys, whole, valid, masks),
                None => {}
            }
        }
        // The masks up to whole 64-bit words of flags (byte stores: a fill here compiled
        // to four calls of memset per group, measured at a tenth of a step).
        for c in chunks..chunks.next_multiple_of(8) {
            for k in 0..GROUP {
                masks[k * GROUP_MASKS + c] = 0;
            }
        }
        let Group { sx, sy, .. } = group;
        let mut sums = [_mm512_setzero_pd(); 2 * GROUP];
        for k in 0..GROUP {
            (sums[2 * k], sums[2 * k + 1]) = (sx[k], sy[k]);
        }
        let totals = totals8(sums);
        let mut out = [Vec2::ZERO; GROUP];
        for (k, v) in out.iter_mut().enumerate() {
            *v = Vec2::new(totals[2 * k], totals[2 * k + 1]);
        }
        out
    }
}

impl AwayUnits {
    /// [`AwayUnits::portable`]'s lane operations in one AVX-512F register each.
    ///
    /// # Safety
    /// The CPU must support AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub(super) unsafe fn avx512(dx: &[f64; LANES], dy: &[f64; LANES]) -> AwayUnits {
        let mut u = AwayUnits {
            x: [0.0; LANES],
            y: [0.0; LANES],
            d2: [0.0; LANES],
        };
        // SAFETY: every pointer addresses an array of LANES = 8 f64.
        unsafe {
            let (dx, dy) = (_mm512_loadu_pd(dx.as_ptr()), _mm512_loadu_pd(dy.as_ptr()));
            let d2 = _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy));
            let inv = _mm512_div_pd(_mm512_set1_pd(1.0), _mm512_sqrt_pd(d2));
            _mm512_storeu_pd(u.x.as_mut_ptr(), _mm512_mul_pd(dx, inv));
            _mm512_storeu_pd(u.y.as_mut_ptr(), _mm512_mul_pd(dy, inv));
            _mm512_storeu_pd(u.d2.as_mut_ptr(), d2);
        }
        u
    }
}
