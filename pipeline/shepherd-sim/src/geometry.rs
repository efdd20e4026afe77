//! Plane geometry: a small `Vec2`, the `unit` map with `unit(0) = 0`, and the deterministic
//! fallback direction used wherever two points coincide (docs/model.md, Eq. 2: never a NaN).

use crate::simd::{SimdPath, SupportedSimd};
use serde::{Deserialize, Serialize};
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

#[cfg(target_arch = "x86_64")]
mod x86;

/// A point or displacement in the field, in field units. `repr(C)`: a slice of them is
/// the f64 sequence x, y, x, y, …, which the SIMD sheep update loads whole.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vec2 {
    pub x: f64,
    pub y: f64,
}

/// The golden angle in radians: successive multiples spread directions evenly around the
/// circle, so fallback directions of different pairs rarely line up.
const GOLDEN_ANGLE: f64 = 2.399_963_229_728_653;

impl Vec2 {
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    pub const fn new(x: f64, y: f64) -> Self {
        Vec2 { x, y }
    }

    /// The unit vector at `angle` radians from the x axis.
    pub fn from_angle(angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        Vec2::new(c, s)
    }

    pub fn dot(self, other: Vec2) -> f64 {
        self.x * other.x + self.y * other.y
    }

    /// The z component of the cross product `self × other`.
    pub fn cross(self, other: Vec2) -> f64 {
        self.x * other.y - self.y * other.x
    }

    pub fn norm_squared(self) -> f64 {
        self.dot(self)
    }

    /// `√(x² + y²)`. Not `hypot`: coordinates here are bounded by the field, so the
    /// overflow guard is not needed, and libm's `hypot` cost a third of a step (measured).
    pub fn norm(self) -> f64 {
        self.norm_squared().sqrt()
    }

    pub fn distance(self, other: Vec2) -> f64 {
        (self - other).norm()
    }

    pub fn distance_squared(self, other: Vec2) -> f64 {
        (self - other).norm_squared()
    }

    /// `unit(v) = v / ‖v‖`, and `unit(0) = 0` (docs/model.md, Eq. 2).
    pub fn unit_or_zero(self) -> Vec2 {
        let n2 = self.norm_squared();
        if n2 > 0.0 {
            self * (1.0 / n2.sqrt())
        } else {
            Vec2::ZERO
        }
    }

    /// `v` scaled down to norm `max` when it is longer; unchanged otherwise.
    pub fn clamp_norm(self, max: f64) -> Vec2 {
        let n2 = self.norm_squared();
        if n2 > max * max {
            self * (max / n2.sqrt())
        } else {
            self
        }
    }

    /// This vector expressed in the frame whose x axis is the unit vector `axis`.
    pub fn to_frame(self, axis: Vec2) -> Vec2 {
        Vec2::new(self.dot(axis), axis.cross(self))
    }

    /// The inverse of [`Vec2::to_frame`]: a vector given in the frame of `axis`, back in field axes.
    pub fn from_frame(self, axis: Vec2) -> Vec2 {
        Vec2::new(
            self.x * axis.x - self.y * axis.y,
            self.x * axis.y + self.y * axis.x,
        )
    }

    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite()
    }
}

/// The direction that stands in for `unit(P_i − P_j)` when `P_i = P_j`: a fixed direction of
/// the unordered pair, pointing one way for the lower index and the opposite way for the
/// higher, so coincident agents separate instead of producing NaN or staying stuck.
pub fn fallback_direction(i: usize, j: usize) -> Vec2 {
    let (lo, hi) = if i < j { (i, j) } else { (j, i) };
    let pair = (lo as f64) + 0.618_033_988_749_895 * (hi as f64);
    let direction = Vec2::from_angle(GOLDEN_ANGLE * pair);
    if i < j {
        direction
    } else {
        -direction
    }
}

/// Whether every pair of `points` is closer than √`r2` as the kernels measure it (the
/// squared distance `dx·dx + dy·dy` of `dx = x_j − x_i`, `dy = y_j − y_i`, each rounded),
/// decided from the bounding box alone. Exact, not approximate: rounding is monotone, so
/// `|dx|` never exceeds the box's rounded width `w`, nor `dx·dx` the rounded `w·w`, nor the
/// pair's squared distance the box's `w·w + h·h`; when that is below `r2`, every pair's is.
/// False when a coordinate is not finite. Every `path` gives the same answer (minima and
/// maxima are exact); AVX-512F takes four points a register.
pub fn all_within(simd: SupportedSimd, points: &[Vec2], r2: f64) -> bool {
    match simd.path() {
        // SAFETY: a SupportedSimd names AVX-512F only when the CPU supports it.
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx512 => unsafe { x86::all_within_avx512(points, r2) },
        _ => all_within_portable(points, r2),
    }
}

fn all_within_portable(points: &[Vec2], r2: f64) -> bool {
    // Eight lanes of running minima and maxima over the coordinates x, y, x, y, … of four
    // points at a time, as selects LLVM turns into vector min / max (f64::min's NaN rules
    // cost a fifth of a step here, measured).
    const LANES: usize = 8;
    let (mut lo, mut hi) = ([f64::INFINITY; LANES], [f64::NEG_INFINITY; LANES]);
    let mut finite = [true; LANES];
    let mut fold = |l: usize, v: f64| {
        lo[l] = if v < lo[l] { v } else { lo[l] };
        hi[l] = if v > hi[l] { v } else { hi[l] };
        finite[l] &= v.is_finite();
    };
    let mut quads = points.chunks_exact(LANES / 2);
    for quad in &mut quads {
        for (k, p) in quad.iter().enumerate() {
            fold(2 * k, p.x);
            fold(2 * k + 1, p.y);
        }
    }
    for (k, p) in quads.remainder().iter().enumerate() {
        fold(2 * k, p.x);
        fold(2 * k + 1, p.y);
    }
    let reduce = |v: &[f64; LANES], axis: usize, pick: fn(f64, f64) -> f64| {
        (axis..LANES).step_by(2).map(|l| v[l]).fold(v[axis], pick)
    };
    let (x_lo, y_lo) = (reduce(&lo, 0, f64::min), reduce(&lo, 1, f64::min));
    let (x_hi, y_hi) = (reduce(&hi, 0, f64::max), reduce(&hi, 1, f64::max));
    finite.iter().all(|&f| f) && box_within(Vec2::new(x_lo, y_lo), Vec2::new(x_hi, y_hi), r2)
}

/// The test of [`all_within`] on the bounding box `lo`–`hi` of finite points.
pub(crate) fn box_within(lo: Vec2, hi: Vec2, r2: f64) -> bool {
    let (w, h) = (hi.x - lo.x, hi.y - lo.y);
    w * w + h * h < r2
}

/// `unit(from − to)` with the pair's fallback direction when the points coincide.
pub fn unit_away(from: Vec2, to: Vec2, i: usize, j: usize) -> Vec2 {
    let d = from - to;
    let n = d.norm();
    if n > 0.0 {
        d / n
    } else {
        fallback_direction(i, j)
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x + o.x, self.y + o.y)
    }
}

impl AddAssign for Vec2 {
    fn add_assign(&mut self, o: Vec2) {
        self.x += o.x;
        self.y += o.y;
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2::new(self.x - o.x, self.y - o.y)
    }
}

impl SubAssign for Vec2 {
    fn sub_assign(&mut self, o: Vec2) {
        self.x -= o.x;
        self.y -= o.y;
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2::new(self.x * k, self.y * k)
    }
}

impl Div<f64> for Vec2 {
    type Output = Vec2;
    fn div(self, k: f64) -> Vec2 {
        Vec2::new(self.x / k, self.y / k)
    }
}

impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2::new(-self.x, -self.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_of_zero_is_zero() {
        assert_eq!(Vec2::ZERO.unit_or_zero(), Vec2::ZERO);
        let u = Vec2::new(3.0, 4.0).unit_or_zero();
        assert!((u.x - 0.6).abs() < 1e-15 && (u.y - 0.8).abs() < 1e-15);
    }

    #[test]
    fn fallback_directions_are_opposite_unit_vectors() {
        for (i, j) in [(0, 1), (3, 7), (10, 2)] {
            let a = fallback_direction(i, j);
            let b = fallback_direction(j, i);
            assert!((a.norm() - 1.0).abs() < 1e-12);
            assert!((a + b).norm() < 1e-12);
        }
    }

    proptest::proptest! {
        /// The bounding-box test never claims a pair the direct test would refuse.
        #[test]
        fn all_within_agrees_with_every_pair(
            pts in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 1..40),
            scale in proptest::sample::select(vec![1e-3, 1.0, 7.0, 55.0, 1e6]),
            r in proptest::sample::select(vec![0.0, 0.4, 5.0, 55.0, 100.0]),
        ) {
            let points: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(100.0 + x * scale, 50.0 + y * scale)).collect();
            let r2 = r * r;
            let answer = all_within(SupportedSimd::portable(), &points, r2);
            if answer {
                for a in &points {
                    for b in &points {
                        proptest::prop_assert!((*b - *a).norm_squared() < r2);
                    }
                }
            }
            for path in SupportedSimd::available() {
                proptest::prop_assert_eq!(all_within(path, &points, r2), answer, "{}", path);
            }
        }
    }

    #[test]
    fn all_within_decides_from_the_box() {
        let square = [
            Vec2::new(0.0, 0.0),
            Vec2::new(3.0, 4.0),
            Vec2::new(1.0, 1.0),
        ];
        for path in SupportedSimd::available() {
            assert!(all_within(path, &square, 25.000001));
            assert!(!all_within(path, &square, 25.0));
            assert!(all_within(path, &[Vec2::new(2.0, 2.0)], 1e-9));
            // A coordinate not finite, in every lane of a register and in a masked tail.
            for at in 0..9 {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut points = vec![Vec2::ZERO; 9];
                    points[at] = Vec2::new(0.0, bad);
                    assert!(!all_within(path, &points, 1e9), "{path}: {bad} at {at}");
                    points[at] = Vec2::new(bad, 0.0);
                    assert!(!all_within(path, &points, 1e9), "{path}: {bad} at {at}");
                }
            }
        }
    }

    #[test]
    fn frame_round_trip() {
        let axis = Vec2::new(1.0, 2.0).unit_or_zero();
        let v = Vec2::new(-0.3, 5.0);
        let back = v.to_frame(axis).from_frame(axis);
        assert!((back - v).norm() < 1e-12);
        // The axis itself is (1, 0) in its own frame.
        let a = axis.to_frame(axis);
        assert!((a.x - 1.0).abs() < 1e-12 && a.y.abs() < 1e-12);
    }

    #[test]
    fn clamp_norm_only_shrinks() {
        assert_eq!(Vec2::new(0.3, 0.4).clamp_norm(1.0), Vec2::new(0.3, 0.4));
        let c = Vec2::new(3.0, 4.0).clamp_norm(1.0);
        assert!((c.norm() - 1.0).abs() < 1e-12);
    }
}
