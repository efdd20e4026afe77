//! Deterministic approximations of the libm functions on the per-step path of push
//! training, each a fraction of libm's cost and tested against it: `atan2` and `ln_1p` in
//! the push features, `tanh` in the Gaussian actor's mean.

use std::f64::consts::PI;

/// `atan2(y, x)` in [−π, π] to within 2e-5 rad, from a polynomial (deterministic on every
/// platform, and a fraction of the cost of libm's in the per-step observation); 0 at the
/// origin.
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = (ax.min(ay), ax.max(ay));
    if hi == 0.0 {
        return 0.0;
    }
    let t = lo / hi;
    let s = t * t;
    // Minimax atan on [0, 1] (Abramowitz & Stegun 4.4.49 form).
    let mut r = t
        * (0.999_866_0
            + s * (-0.330_299_5 + s * (0.180_141_0 + s * (-0.085_133_0 + s * 0.020_835_1))));
    if ay > ax {
        r = std::f64::consts::FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 {
        -r
    } else {
        r
    }
}

/// `ln(1 + d)` for `d ≥ 0` to within 1e-12, like [`atan2`] a deterministic fraction of
/// libm's cost, and without a division (a division is the longest latency among the push
/// features): `1 + d = 2^e · m`, `m ∈ [1, 2)`,
/// is split at the cell `c` of `m`'s top 7 mantissa bits, `ln m = ln c + ln(1 + r)` with
/// `r = m/c − 1 ∈ [0, 1/128)`, and a 6-term series for `ln(1 + r)` (exactly 0 at `d = 0`).
pub fn ln_1p(d: f64) -> f64 {
    let x = 1.0 + d;
    if !(x.is_finite() && x > 0.0) {
        return d.ln_1p();
    }
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i64 - 1023;
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
    let (inverse, ln_c) = LN_CELLS[((bits >> 45) & 0x7f) as usize];
    let r = m * inverse - 1.0;
    let series =
        r * (1.0 + r * (-0.5 + r * (1.0 / 3.0 + r * (-0.25 + r * (0.2 - r * (1.0 / 6.0))))));
    e as f64 * std::f64::consts::LN_2 + ln_c + series
}

/// Cells of the mantissa for [`ln_1p`]: `(1/c, ln c)` for the low end `c` of each of 128
/// equal cells of [1, 2), computed at compile time.
const LN_CELLS: [(f64, f64); 128] = ln_cells();

const fn ln_cells() -> [(f64, f64); 128] {
    let mut cells = [(0.0, 0.0); 128];
    let mut k = 0;
    while k < 128 {
        let c = 1.0 + k as f64 / 128.0;
        cells[k] = (1.0 / c, ln_by_series(c));
        k += 1;
    }
    cells
}

/// `ln c = 2 atanh((c − 1)/(c + 1))` for `c ∈ [1, 2]` (`|z| ≤ 1/3`), summed to 1e-20.
const fn ln_by_series(c: f64) -> f64 {
    let z = (c - 1.0) / (c + 1.0);
    let z2 = z * z;
    let (mut term, mut sum, mut j) = (z, 0.0, 0);
    while j < 24 {
        sum += term / (2 * j + 1) as f64;
        term *= z2;
        j += 1;
    }
    2.0 * sum
}

/// `tanh(x)` to within 1e-15 absolute, as `(e − 1)/(e + 1)` with `e = exp(2x)`: one libm
/// `exp` instead of libm's `tanh` (which goes through the slower `expm1`). Absolute, not relative, accuracy is what the actor's mean
/// needs; beyond |x| = 20 the result is ±1 exactly.
pub fn tanh(x: f64) -> f64 {
    if x.abs() > 20.0 {
        return x.signum();
    }
    let e = (2.0 * x).exp();
    (e - 1.0) / (e + 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fast_atan2_and_ln_1p_are_close_to_libm() {
        let mut worst = 0.0f64;
        for i in 0..2000 {
            let a = i as f64 * 0.003_141_7 - PI;
            for r in [1e-3, 1.0, 37.0] {
                let (y, x) = (r * a.sin(), r * a.cos());
                worst = worst.max((atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst < 2e-5, "{worst}");
        assert_eq!(atan2(0.0, 0.0), 0.0);
        let worst = (0..5000)
            .map(|i| {
                let d = (i as f64 * 0.002).exp_m1();
                (ln_1p(d) - d.ln_1p()).abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "ln_1p off by {worst}");
        assert_eq!(ln_1p(0.0), 0.0);
        assert_eq!(atan2(0.0, -1.0), PI);
        assert!((atan2(-1.0, 0.0) + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn the_fast_tanh_is_close_to_libm() {
        let worst = (-40_000..=40_000)
            .map(|i| {
                let x = f64::from(i) * 1e-3;
                (tanh(x) - x.tanh()).abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-15, "tanh off by {worst}");
        assert_eq!(tanh(0.0), 0.0);
        assert_eq!(tanh(50.0), 1.0);
        assert_eq!(tanh(-50.0), -1.0);
        assert!(tanh(f64::NAN).is_nan());
    }
}
