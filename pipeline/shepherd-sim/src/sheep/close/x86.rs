//! The AVX-512F code of the close test: four slots at a time against chunks of slots, in
//! f64 ([`avx512_group`]) or in single precision where [`super::narrow`] proves that it
//! gives the f64 flags ([`narrow`]).

use super::super::pairs::GATHERED_FLAGS;
use super::super::sweeps::{groups, GROUP, LANES};
use super::narrow::{NarrowBounds, WIDE};
use super::words_per_slot;
use std::arch::x86_64::*;
use std::mem::MaybeUninit;

/// [`super::close_flags`] in AVX-512F: the single-precision test of [`narrow`] where it is used
/// (it leaves the groups it cannot decide to f64, [`avx512_group`]), f64 elsewhere.
///
/// # Safety
/// The CPU must support AVX-512F; `n ≥ GROUP`, and the lengths are those [`super::close_flags`]
/// asserts.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn avx512(xs: &[f64], ys: &[f64], n: usize, r_sep2: f64, words: &mut [u64]) {
    // SAFETY: as this function's.
    if n <= GATHERED_FLAGS && unsafe { narrow(xs, ys, n, r_sep2, words) } {
        return;
    }
    for (first, _) in groups(0..n) {
        // SAFETY: as this function's; first + GROUP ≤ n.
        unsafe { avx512_group(xs, ys, n, r_sep2, first, words) };
    }
}

/// The flags of the [`GROUP`] slots from `first` in f64: each slot against each chunk of
/// [`LANES`] slots from the chunk of `first`, each slot's flags gathered into its word in
/// a register and stored once (eight byte stores read back as one word would wait for all
/// of them to retire).
///
/// # Safety
/// As [`avx512`]'s, and `first + GROUP ≤ n`.
#[target_feature(enable = "avx512f")]
unsafe fn avx512_group(
    xs: &[f64],
    ys: &[f64],
    n: usize,
    r_sep2: f64,
    first: usize,
    words: &mut [u64],
) {
    let (per, chunks) = (words_per_slot(n), n.div_ceil(LANES));
    let rs2 = _mm512_set1_pd(r_sep2);
    // Loops, not array::from_fn, whose closure would not be compiled for AVX-512F.
    let (mut xi, mut yi) = ([_mm512_setzero_pd(); GROUP], [_mm512_setzero_pd(); GROUP]);
    for k in 0..GROUP {
        (xi[k], yi[k]) = (_mm512_set1_pd(xs[first + k]), _mm512_set1_pd(ys[first + k]));
    }
    let rows = &mut words[first * per..][..GROUP * per];
    let mut word = [0u64; GROUP];
    for c in first / LANES..chunks {
        let valid = (0xffu32 >> (LANES - (n - c * LANES).min(LANES))) as u8;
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
            let close = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(valid, d2, rs2);
            word[k] |= u64::from(close) << (8 * (c % 8));
        }
        if c % 8 == 7 || c + 1 == chunks {
            for k in 0..GROUP {
                rows[k * per + c / 8] = std::mem::take(&mut word[k]);
            }
        }
    }
}

/// Writes the flags of [`super::close_flags`], group by group of [`GROUP`] slots (the
/// groups of `sweeps::groups`), in f32 where that decides every pair of the group and in
/// f64 ([`super::avx512_group`]) where it does not; returns `false`, with nothing written,
/// where the prefilter is not used (`narrow`'s module docs).
///
/// # Safety
/// The CPU must support AVX-512F; `GROUP ≤ n ≤ GATHERED_FLAGS`, `xs`, `ys` readable up to
/// whole chunks of [`LANES`] past `n`, `words` of `n · words_per_slot(n)` words.
#[target_feature(enable = "avx512f")]
unsafe fn narrow(xs: &[f64], ys: &[f64], n: usize, r_sep2: f64, words: &mut [u64]) -> bool {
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

/// [`super::close_flags`] in AVX (four f64 lanes): each slot against the slots from its own
/// chunk of [`LANES`] on, two registers of four at a time, `dx·dx + dy·dy < R_ππ²` with each
/// product and sum rounded on its own as in the portable code, each word of a row built in
/// a register and stored once. Bits of slots `t ≤ s` in the slot's first chunk may be set
/// (the contract leaves them open); bits past `n` are cleared.
///
/// # Safety
/// The CPU must support AVX; the lengths are those [`super::close_flags`] asserts (every
/// slot up to whole chunks of [`LANES`] is readable).
#[target_feature(enable = "avx")]
pub(super) unsafe fn avx(xs: &[f64], ys: &[f64], n: usize, r_sep2: f64, words: &mut [u64]) {
    let per = words_per_slot(n);
    let rs2 = _mm256_set1_pd(r_sep2);
    for s in 0..n {
        let (xi, yi) = (_mm256_set1_pd(xs[s]), _mm256_set1_pd(ys[s]));
        let row = &mut words[s * per..][..per];
        let first = s / LANES * LANES;
        row[..first / 64].fill(0);
        for (w, word_out) in row.iter_mut().enumerate().skip(first / 64) {
            let end = n.min(64 * w + 64);
            let mut word = 0u64;
            let mut t = first.max(64 * w);
            while t < end {
                // SAFETY: t < n is a multiple of LANES, so t..t + LANES lies within the
                // readable whole chunks (caller's contract).
                let (x0, x1, y0, y1) = unsafe {
                    let (px, py) = (xs.as_ptr().add(t), ys.as_ptr().add(t));
                    (
                        _mm256_loadu_pd(px),
                        _mm256_loadu_pd(px.add(4)),
                        _mm256_loadu_pd(py),
                        _mm256_loadu_pd(py.add(4)),
                    )
                };
                let close = |x: __m256d, y: __m256d| {
                    let (dx, dy) = (_mm256_sub_pd(x, xi), _mm256_sub_pd(y, yi));
                    let d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
                    _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, rs2)) as u64
                };
                word |= (close(x0, y0) | close(x1, y1) << 4) << (t % 64);
                t += LANES;
            }
            let valid = end - 64 * w;
            *word_out = if valid == 64 {
                word
            } else {
                word & ((1u64 << valid) - 1)
            };
        }
    }
}
