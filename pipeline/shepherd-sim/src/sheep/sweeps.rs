//! The cohesion sweep of Eq. 2, the hot loop of the whole simulator: one sheep against a
//! row of sorted slots, adding the offsets `P_j − P_i` within R_Λ to the sheep's sum (and
//! subtracting them from slot j) and flagging the slots within R_ππ for the separation pass.
//!
//! Written three ways: portable Rust, SSE2 and AVX. LLVM leaves the portable loop scalar
//! (seen with perf annotate), and this loop is most of a step for a compact flock, hence the
//! intrinsics. All three perform the same per-lane operations in the same order, so they give
//! the same bits (tested below) and a result never depends on the machine it ran on.

/// Lanes of the sweep: four independent partial sums in a fixed order, which map to SIMD
/// registers while the result stays the same on every machine.
pub(super) const LANES: usize = 4;

/// The per-lane sums of x and y offsets a sweep returns.
pub(super) type LaneSums = ([f64; LANES], [f64; LANES]);

/// One sweep: sheep i at `(xi, yi)` against whole chunks of [`LANES`] slots. The slices all
/// hold `masks.len() * LANES` elements.
pub(super) struct Sweep<'a> {
    pub xi: f64,
    pub yi: f64,
    /// Positions of the row's slots.
    pub xs: &'a [f64],
    pub ys: &'a [f64],
    /// The row's cohesion accumulators: each slot within R_Λ loses the offset sheep i gains.
    pub cx: &'a mut [f64],
    pub cy: &'a mut [f64],
    /// Per chunk, which lanes are within R_ππ (bit l for lane l).
    pub masks: &'a mut [u8],
    /// R_Λ² and R_ππ².
    pub r_coh2: f64,
    pub r_sep2: f64,
}

/// Which implementation of the sweep runs. A path exists only if this CPU can run it, which
/// is what makes running the AVX one sound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct SweepPath(Kind);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    // On x86_64 the portable sweep runs only in tests, as the reference for the SIMD ones.
    #[cfg_attr(all(target_arch = "x86_64", not(test)), allow(dead_code))]
    Portable,
    #[cfg(target_arch = "x86_64")]
    Sse2,
    #[cfg(target_arch = "x86_64")]
    Avx,
}

impl SweepPath {
    /// The fastest path this CPU runs: AVX when detected, else SSE2 (part of the x86_64
    /// baseline), else portable.
    pub fn fastest() -> SweepPath {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx") {
                return SweepPath(Kind::Avx);
            }
            SweepPath(Kind::Sse2)
        }
        #[cfg(not(target_arch = "x86_64"))]
        SweepPath(Kind::Portable)
    }

    /// Every path this CPU runs, portable first.
    #[cfg(test)]
    pub fn available() -> Vec<SweepPath> {
        let mut paths = vec![SweepPath(Kind::Portable)];
        #[cfg(target_arch = "x86_64")]
        {
            paths.push(SweepPath(Kind::Sse2));
            if std::arch::is_x86_feature_detected!("avx") {
                paths.push(SweepPath(Kind::Avx));
            }
        }
        paths
    }

    #[cfg(test)]
    pub fn portable() -> SweepPath {
        SweepPath(Kind::Portable)
    }
}

/// The kernel's default is the fastest path.
impl Default for SweepPath {
    fn default() -> Self {
        SweepPath::fastest()
    }
}

impl Sweep<'_> {
    /// Runs the sweep on `path`: per lane, the offsets of slots within R_Λ are added to the
    /// lane's sum and subtracted from the slot; `masks` gets the lanes within R_ππ. Returns
    /// the lane sums.
    #[inline]
    pub fn run(self, path: SweepPath) -> LaneSums {
        let n = self.masks.len() * LANES;
        assert!(
            self.xs.len() == n && self.ys.len() == n && self.cx.len() == n && self.cy.len() == n
        );
        match path.0 {
            Kind::Portable => self.portable(),
            #[cfg(target_arch = "x86_64")]
            Kind::Sse2 => self.sse2(),
            // SAFETY: an Avx path exists only when the CPU supports AVX (`SweepPath`);
            // lengths asserted above.
            #[cfg(target_arch = "x86_64")]
            Kind::Avx => unsafe { self.avx() },
        }
    }

    /// The sweep in plain Rust: the reference the SIMD versions follow operation by operation.
    fn portable(self) -> LaneSums {
        let Sweep {
            xi,
            yi,
            xs,
            ys,
            cx,
            cy,
            masks,
            r_coh2,
            r_sep2,
        } = self;
        let (mut sum_x, mut sum_y) = ([0.0; LANES], [0.0; LANES]);
        for (c, mask) in masks.iter_mut().enumerate() {
            let mut m = 0u8;
            for l in 0..LANES {
                let k = c * LANES + l;
                let (dx, dy) = (xs[k] - xi, ys[k] - yi);
                let d2 = dx * dx + dy * dy;
                let (mx, my) = if d2 < r_coh2 { (dx, dy) } else { (0.0, 0.0) };
                sum_x[l] += mx;
                sum_y[l] += my;
                cx[k] -= mx;
                cy[k] -= my;
                m |= u8::from(d2 < r_sep2) << l;
            }
            *mask = m;
        }
        (sum_x, sum_y)
    }

    /// The sweep in SSE2, part of the x86_64 baseline (no detection needed): two registers
    /// of two lanes each.
    #[cfg(target_arch = "x86_64")]
    fn sse2(self) -> LaneSums {
        let Sweep {
            xi,
            yi,
            xs,
            ys,
            cx,
            cy,
            masks,
            r_coh2,
            r_sep2,
        } = self;
        let n = masks.len() * LANES;
        assert!(xs.len() == n && ys.len() == n && cx.len() == n && cy.len() == n);
        // SAFETY: SSE2 is statically enabled on every x86_64 target; every load and store
        // touches indices k..k+4 with k + 3 < n into slices of n elements (asserted above),
        // or a two-element window of a 4-array.
        unsafe {
            use std::arch::x86_64::*;
            let (xi2, yi2) = (_mm_set1_pd(xi), _mm_set1_pd(yi));
            let (rc2, rs2) = (_mm_set1_pd(r_coh2), _mm_set1_pd(r_sep2));
            let (mut sx_lo, mut sx_hi, mut sy_lo, mut sy_hi) = (
                _mm_setzero_pd(),
                _mm_setzero_pd(),
                _mm_setzero_pd(),
                _mm_setzero_pd(),
            );
            for (c, mask) in masks.iter_mut().enumerate() {
                let k = c * LANES;
                let dx_lo = _mm_sub_pd(_mm_loadu_pd(xs.as_ptr().add(k)), xi2);
                let dx_hi = _mm_sub_pd(_mm_loadu_pd(xs.as_ptr().add(k + 2)), xi2);
                let dy_lo = _mm_sub_pd(_mm_loadu_pd(ys.as_ptr().add(k)), yi2);
                let dy_hi = _mm_sub_pd(_mm_loadu_pd(ys.as_ptr().add(k + 2)), yi2);
                let d2_lo = _mm_add_pd(_mm_mul_pd(dx_lo, dx_lo), _mm_mul_pd(dy_lo, dy_lo));
                let d2_hi = _mm_add_pd(_mm_mul_pd(dx_hi, dx_hi), _mm_mul_pd(dy_hi, dy_hi));
                let in_lo = _mm_cmplt_pd(d2_lo, rc2);
                let in_hi = _mm_cmplt_pd(d2_hi, rc2);
                let (mx_lo, mx_hi) = (_mm_and_pd(in_lo, dx_lo), _mm_and_pd(in_hi, dx_hi));
                let (my_lo, my_hi) = (_mm_and_pd(in_lo, dy_lo), _mm_and_pd(in_hi, dy_hi));
                sx_lo = _mm_add_pd(sx_lo, mx_lo);
                sx_hi = _mm_add_pd(sx_hi, mx_hi);
                sy_lo = _mm_add_pd(sy_lo, my_lo);
                sy_hi = _mm_add_pd(sy_hi, my_hi);
                let pcx = cx.as_mut_ptr().add(k);
                let pcy = cy.as_mut_ptr().add(k);
                _mm_storeu_pd(pcx, _mm_sub_pd(_mm_loadu_pd(pcx), mx_lo));
                _mm_storeu_pd(pcx.add(2), _mm_sub_pd(_mm_loadu_pd(pcx.add(2)), mx_hi));
                _mm_storeu_pd(pcy, _mm_sub_pd(_mm_loadu_pd(pcy), my_lo));
                _mm_storeu_pd(pcy.add(2), _mm_sub_pd(_mm_loadu_pd(pcy.add(2)), my_hi));
                let close = _mm_movemask_pd(_mm_cmplt_pd(d2_lo, rs2))
                    | (_mm_movemask_pd(_mm_cmplt_pd(d2_hi, rs2)) << 2);
                *mask = close as u8;
            }
            let (mut sum_x, mut sum_y) = ([0.0; LANES], [0.0; LANES]);
            _mm_storeu_pd(sum_x.as_mut_ptr(), sx_lo);
            _mm_storeu_pd(sum_x.as_mut_ptr().add(2), sx_hi);
            _mm_storeu_pd(sum_y.as_mut_ptr(), sy_lo);
            _mm_storeu_pd(sum_y.as_mut_ptr().add(2), sy_hi);
            (sum_x, sum_y)
        }
    }

    /// The sweep with the four lanes in one AVX register.
    ///
    /// # Safety
    /// The CPU must support AVX, and all slices must hold `masks.len() * LANES` elements.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn avx(self) -> LaneSums {
        use std::arch::x86_64::*;
        let Sweep {
            xi,
            yi,
            xs,
            ys,
            cx,
            cy,
            masks,
            r_coh2,
            r_sep2,
        } = self;
        let (xi4, yi4) = (_mm256_set1_pd(xi), _mm256_set1_pd(yi));
        let (rc2, rs2) = (_mm256_set1_pd(r_coh2), _mm256_set1_pd(r_sep2));
        let (mut sx, mut sy) = (_mm256_setzero_pd(), _mm256_setzero_pd());
        for (c, mask) in masks.iter_mut().enumerate() {
            let k = c * LANES;
            // SAFETY: k + 3 < masks.len() * LANES, the length of every slice (caller's contract).
            unsafe {
                let dx = _mm256_sub_pd(_mm256_loadu_pd(xs.as_ptr().add(k)), xi4);
                let dy = _mm256_sub_pd(_mm256_loadu_pd(ys.as_ptr().add(k)), yi4);
                let d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
                let inside = _mm256_cmp_pd::<_CMP_LT_OQ>(d2, rc2);
                let (mx, my) = (_mm256_and_pd(inside, dx), _mm256_and_pd(inside, dy));
                sx = _mm256_add_pd(sx, mx);
                sy = _mm256_add_pd(sy, my);
                let (pcx, pcy) = (cx.as_mut_ptr().add(k), cy.as_mut_ptr().add(k));
                _mm256_storeu_pd(pcx, _mm256_sub_pd(_mm256_loadu_pd(pcx), mx));
                _mm256_storeu_pd(pcy, _mm256_sub_pd(_mm256_loadu_pd(pcy), my));
                *mask = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, rs2)) as u8;
            }
        }
        let (mut sum_x, mut sum_y) = ([0.0; LANES], [0.0; LANES]);
        // SAFETY: each store writes four f64 into a 4-array.
        unsafe {
            _mm256_storeu_pd(sum_x.as_mut_ptr(), sx);
            _mm256_storeu_pd(sum_y.as_mut_ptr(), sy);
        }
        (sum_x, sum_y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(150))]
        #[test]
        fn simd_and_portable_sweeps_give_the_same_bits(
            pts in proptest::collection::vec((0.0f64..12.0, 0.0f64..12.0), 4..200),
            centre in (0.0f64..12.0, 0.0f64..12.0),
        ) {
            let n = pts.len() / LANES * LANES;
            let xs: Vec<f64> = pts[..n].iter().map(|p| p.0).collect();
            let ys: Vec<f64> = pts[..n].iter().map(|p| p.1).collect();
            let (xi, yi) = centre;
            let run = |path: SweepPath| {
                let (mut cx, mut cy, mut m) = (vec![0.5; n], vec![-0.25; n], vec![0u8; n / LANES]);
                let sweep = Sweep {
                    xi,
                    yi,
                    xs: &xs,
                    ys: &ys,
                    cx: &mut cx,
                    cy: &mut cy,
                    masks: &mut m,
                    r_coh2: 25.0,
                    r_sep2: 0.16,
                };
                let sums = sweep.run(path);
                (sums, cx, cy, m)
            };
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let portable = run(SweepPath::portable());
            let dispatched = run(SweepPath::fastest());
            proptest::prop_assert_eq!(bits(&portable.0 .0), bits(&dispatched.0 .0));
            proptest::prop_assert_eq!(bits(&portable.0 .1), bits(&dispatched.0 .1));
            proptest::prop_assert_eq!(bits(&portable.1), bits(&dispatched.1));
            proptest::prop_assert_eq!(bits(&portable.2), bits(&dispatched.2));
            proptest::prop_assert_eq!(&portable.3, &dispatched.3);
            // Every path this CPU runs (SSE2, and AVX when detected), not only the fastest.
            for other in SweepPath::available() {
                let other = run(other);
                proptest::prop_assert_eq!(bits(&portable.0 .0), bits(&other.0 .0));
                proptest::prop_assert_eq!(bits(&portable.0 .1), bits(&other.0 .1));
                proptest::prop_assert_eq!(bits(&portable.1), bits(&other.1));
                proptest::prop_assert_eq!(bits(&portable.2), bits(&other.2));
                proptest::prop_assert_eq!(&portable.3, &other.3);
            }
        }
    }
}
