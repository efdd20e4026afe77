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
//! uncertain band is a few millionths of R_ππ wide, so the f64 fallback is rare (its
//! measured rate is in docs/performance.md).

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
