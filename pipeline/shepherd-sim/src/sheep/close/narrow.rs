//! The close test of a gathered flock in single precision, exact by construction: sixteen
//! f32 lanes test twice the pairs of eight f64 ones per operation, and a pair's f32
//! squared distance decides its flag only where it cannot disagree with the f64 test
//! (`(x_t − x_s)² + (y_t − y_s)² < R_ππ²`, each operation rounded on its own). A group of
//! slots with any pair too near R_ππ to tell is tested again in f64, so the flags are the
//! f64 flags, bit for bit, on every input (tested in `close`).
//!
//! Why the bounds hold. The f32 coordinates are `a_i = f32(x_i − x_0)` (the difference
//! rounded in f64, then to f32), so with `S` the largest magnitude of those differences as
//! f64 computes them (for x and y; the true ones are at most `S(1 + 2u)`), `u = 2⁻⁵³` and
//! `v = 2⁻²⁴`, `|a_i − (x_i − x_0)| ≤ vS + uS(1 + 2u)` and the real difference
//! vector `A = (a_t − a_s, b_t − b_s)` lies within `E = √2 · 2 (v + u(1 + 2u)) S < 3vS` of
//! the true one, `P = P_t − P_s`. The f32 subtraction, squares and fused sum round `|A|²`
//! by at most `(1 ± v)⁴`, so the f32 value `D` lies in `[(|P| − E)² (1 − v)⁴, (|P| + E)²
//! (1 + v)⁴]`. The f64 value rounds `|P|²` by at most `(1 ± u)⁴`, so a pair the f64 test
//! calls close has `|P| < r⁺ = R_ππ (1 + 2⁻⁴⁸)` and one it does not has `|P| ≥ r⁻ = R_ππ
//! (1 − 2⁻⁴⁸)` (these include the f64 square root of R_ππ²). Hence `D < sure = (r⁻ − E)²
//! (1 − 6v)` proves close and `D ≥ maybe = (r⁺ + E)² (1 + 6v)` proves not close; the
//! factors 6v, not 4v, absorb the rounding of these bounds themselves, and each is rounded
//! outward to f32. Subnormal f32 values add at most `2⁻¹⁴⁹` per operation, far inside the
//! slack while `sure ≥ 2⁻¹⁰⁰` (else it is 0, and no pair is called close without f64).
//! The prefilter is not used for R_ππ² outside `[2⁻¹⁰⁰, 2¹⁰⁰]` (so f64 underflow, at
//! `2⁻¹⁰⁷⁴`, cannot matter either), a non-finite position, or `S > 2⁶⁰` (where f32 squares
//! could overflow). All of this assumes the default floating-point environment (round to
//! nearest, no flush to zero), as Rust does.
//!
//! In a gathered flock of the paper's preset (R_ππ = 0.4, a span of a few units) the
//! uncertain band is a few millionths of R_ππ wide: 1,351 of 50.3 million groups fell back
//! to f64 in `shepherd-bench mode --simplified 100 --main 6000 --seed 1` (one step in
//! three thousand).

/// f32 lanes per chunk of the prefilter.
pub(super) const WIDE: usize = 16;

/// Thresholds on a pair's f32 squared distance (module docs): below `sure` the pair is
/// within R_ππ, at or above `maybe` it is not, in between only f64 can tell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct NarrowBounds {
    pub sure: f32,
    pub maybe: f32,
}

impl NarrowBounds {
    /// The thresholds for coordinates within `span` of slot 0's (as f64 computes the
    /// differences) and R_ππ² = `r_sep2`; `None` where the prefilter is not used.
    pub(super) fn new(span: f64, r_sep2: f64) -> Option<NarrowBounds> {
        let (lowest, highest) = (2f64.powi(-100), 2f64.powi(100));
        if !(lowest..=highest).contains(&r_sep2) || !(0.0..=2f64.powi(60)).contains(&span) {
            return None;
        }
        let v = 2f64.powi(-24);
        let e = 3.0 * v * span;
        let r = r_sep2.sqrt();
        let (r_minus, r_plus) = (r * (1.0 - 2f64.powi(-48)), r * (1.0 + 2f64.powi(-48)));
        let below = (r_minus - e).max(0.0);
        let sure = below * below * (1.0 - 6.0 * v);
        let maybe = (r_plus + e) * (r_plus + e) * (1.0 + 6.0 * v);
        let sure = if sure < lowest { 0.0 } else { round_down(sure) };
        Some(NarrowBounds {
            sure,
            maybe: round_up(maybe),
        })
    }
}

/// The largest f32 at most `x` (finite, positive, within f32's range).
fn round_down(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 > x {
        f.next_down()
    } else {
        f
    }
}

/// The smallest f32 at least `x` (finite, positive, within f32's range).
fn round_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x {
        f.next_up()
    } else {
        f
    }
}

/// Writes the flags of [`super::close_flags`], group by group of [`GROUP`] slots (the
/// groups of `sweeps::groups`), in f32 where that decides every pair of the group and in
/// f64 ([`super::avx512_group`]) where it does not; returns `false`, with nothing written,
/// where the prefilter is not used (module docs).
///
/// # Safety
/// The CPU must support AVX-512F; `GROUP ≤ n ≤ GATHERED_FLAGS`, `xs`, `ys` readable up to
/// whole chunks of [`LANES`] past `n`, `words` of `n · words_per_slot(n)` words.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn avx512(
    xs: &[f64],
    ys: &[f64],
    n: usize,
    r_sep2: f64,
    words: &mut [u64],
) -> bool {
    use super::super::pairs::GATHERED_FLAGS;
    use super::super::sweeps::{groups, GROUP, LANES};
    use super::{avx512_group, words_per_slot};
    use std::arch::x86_64::*;
    use std::mem::MaybeUninit;
    const CAP: usize = GATHERED_FLAGS + WIDE + LANES;
    assert!((GROUP..=GATHERED_FLAGS).contains(&n));
    // The f32 offsets from slot 0, and past `n` anything up to a chunk of WIDE (only lanes
    // the tests mask off); uninitialised, as zeroing 4 KiB a step would cost more than
    // the conversion.
    let mut fx = [const { MaybeUninit::<f32>::uninit() }; CAP];
    let mut fy = [const { MaybeUninit::<f32>::uninit() }; CAP];
    let (fxp, fyp) = (fx.as_mut_ptr() as *mut f32, fy.as_mut_ptr() as *mut f32);
    let (x0, y0) = (_mm512_set1_pd(xs[0]), _mm512_set1_pd(ys[0]));
    let (mut span, mut nan) = (_mm512_setzero_pd(), 0u8);
    for c in 0..(n + WIDE).div_ceil(LANES) {
        let valid = (0xffu32 >> (LANES - n.saturating_sub(c * LANES).min(LANES))) as u8;
        // SAFETY: chunks below n.div_ceil(LANES) are readable; past them only lanes the
        // tests mask off are written, with anything.
        let (u, w) = if c < n.div_ceil(LANES) {
            unsafe {
                (
                    _mm512_sub_pd(_mm512_loadu_pd(xs.as_ptr().add(c * LANES)), x0),
                    _mm512_sub_pd(_mm512_loadu_pd(ys.as_ptr().add(c * LANES)), y0),
                )
            }
        } else {
            (_mm512_setzero_pd(), _mm512_setzero_pd())
        };
        nan |= _mm512_mask_cmp_pd_mask::<_CMP_UNORD_Q>(valid, u, w);
        let (au, aw) = (_mm512_abs_pd(u), _mm512_abs_pd(w));
        span = _mm512_mask_max_pd(span, valid, span, _mm512_max_pd(au, aw));
        // SAFETY: c · LANES + LANES ≤ n + WIDE + LANES ≤ CAP.
        unsafe {
            _mm256_storeu_ps(fxp.add(c * LANES), _mm512_cvtpd_ps(u));
            _mm256_storeu_ps(fyp.add(c * LANES), _mm512_cvtpd_ps(w));
        }
    }
    // An infinite coordinate makes the span infinite, a NaN one sets `nan`.
    let bounds = match NarrowBounds::new(_mm512_reduce_max_pd(span), r_sep2) {
        Some(bounds) if nan == 0 => bounds,
        _ => return false,
    };
    let (sure, maybe) = (_mm512_set1_ps(bounds.sure), _mm512_set1_ps(bounds.maybe));
    let per = words_per_slot(n);
    for (first, _) in groups(0..n) {
        let (mut xi, mut yi) = ([_mm512_setzero_ps(); GROUP], [_mm512_setzero_ps(); GROUP]);
        for k in 0..GROUP {
            // SAFETY: first + k < n, written above.
            unsafe {
                xi[k] = _mm512_set1_ps(*fxp.add(first + k));
                yi[k] = _mm512_set1_ps(*fyp.add(first + k));
            }
        }
        let rows = &mut words[first * per..][..GROUP * per];
        let mut word = [0u64; GROUP];
        let mut unsure: __mmask16 = 0;
        // Chunks of WIDE slots from the group's first slot when the flock's flags fit one
        // word (a chunk reaching past bit 63 has only lanes past n there), else from a
        // multiple of WIDE, so that no chunk straddles two words.
        let mut at = if per == 1 { first } else { first / WIDE * WIDE };
        while at < n {
            let valid = (0xffffu32 >> (WIDE - (n - at).min(WIDE))) as u16;
            // SAFETY: at < n, so slots at .. at + WIDE were written above.
            let (lx, ly) = unsafe { (_mm512_loadu_ps(fxp.add(at)), _mm512_loadu_ps(fyp.add(at))) };
            for k in 0..GROUP {
                let dx = _mm512_sub_ps(lx, xi[k]);
                let dy = _mm512_sub_ps(ly, yi[k]);
                let d2 = _mm512_fmadd_ps(dx, dx, _mm512_mul_ps(dy, dy));
                let close = _mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(valid, d2, sure);
                let near = _mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(valid, d2, maybe);
                unsure |= close ^ near;
                word[k] |= u64::from(close) << (at % 64);
            }
            let next = at + WIDE;
            if next / 64 != at / 64 || next >= n {
                for k in 0..GROUP {
                    rows[k * per + at / 64] = std::mem::take(&mut word[k]);
                }
            }
            at = next;
        }
        if unsure != 0 {
            // SAFETY: as this function's; first + GROUP ≤ n.
            unsafe { avx512_group(xs, ys, n, r_sep2, first, words) };
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_straddle_the_radius_and_widen_with_the_span() {
        let r2 = 0.4f64 * 0.4;
        let near = NarrowBounds::new(1.0, r2).unwrap();
        let far = NarrowBounds::new(1000.0, r2).unwrap();
        assert!((near.sure as f64) < r2 && (near.maybe as f64) > r2);
        assert!(far.sure < near.sure && far.maybe > near.maybe);
        // A few millionths of R_ππ² at a span of a unit.
        assert!((near.maybe - near.sure) as f64 / r2 < 1e-5);
    }

    #[test]
    fn the_prefilter_steps_aside_where_f32_cannot_carry_it() {
        assert_eq!(NarrowBounds::new(1.0, 0.0), None);
        assert_eq!(NarrowBounds::new(1.0, 1e-40), None);
        assert_eq!(NarrowBounds::new(1e30, 0.16), None);
        assert_eq!(NarrowBounds::new(f64::NAN, 0.16), None);
        assert_eq!(NarrowBounds::new(1.0, f64::INFINITY), None);
        // A span that swallows the radius: nothing is sure, f64 decides every close pair.
        assert_eq!(NarrowBounds::new(1e8, 0.16).unwrap().sure, 0.0);
    }
}
