//! Eq. 2: the sheep update. Cohesion towards the local centre of mass within R_Λ,
//! separation from sheep within R_ππ, repulsion from the dog within R_πβ (magnitude 1/d),
//! weighted, capped at V_π, then clamped to the field. All sheep move synchronously from
//! the positions at `t` and the dog's new position.

use crate::field::Field;
use crate::geometry::{fallback_direction, unit_away, Vec2};
use crate::neighbours::{NeighbourGrid, BRUTE_FORCE_MAX};
use crate::params::SheepParams;
use std::ops::Range;

/// Below this distance the dog-repulsion magnitude `1/d` is taken at this distance, so a
/// dog standing on a sheep gives a huge but finite force (the velocity cap then applies).
const MIN_DOG_DISTANCE: f64 = 1e-9;

/// Reusable buffers for the sheep update, so a step allocates nothing. Accumulators are
/// indexed by sorted slot (the grid's order, or the identity for small flocks).
#[derive(Debug, Default, Clone)]
pub struct SheepKernel {
    grid: NeighbourGrid,
    xs: Vec<f64>,
    ys: Vec<f64>,
    identity: Vec<u32>,
    cohesion_x: Vec<f64>,
    cohesion_y: Vec<f64>,
    separation: Vec<Vec2>,
    close_masks: Vec<u8>,
}

impl SheepKernel {
    pub fn new() -> Self {
        SheepKernel::default()
    }

    /// Moves every sheep one step (Eq. 2) given the dog's position (already updated).
    pub fn step(&mut self, params: &SheepParams, field: &Field, sheep: &mut [Vec2], dog: Vec2) {
        let n = sheep.len();
        let radius = params.r_cohesion.max(params.r_separation);
        let SheepKernel {
            grid,
            xs,
            ys,
            identity,
            cohesion_x,
            cohesion_y,
            separation,
            close_masks,
        } = self;
        let brute_force = n <= BRUTE_FORCE_MAX || radius <= 0.0;
        let (xs, ys, order): (&[f64], &[f64], &[u32]) = if brute_force {
            xs.clear();
            xs.extend(sheep.iter().map(|p| p.x));
            ys.clear();
            ys.extend(sheep.iter().map(|p| p.y));
            if identity.len() != n {
                identity.clear();
                identity.extend(0..n as u32);
            }
            (xs, ys, identity)
        } else {
            grid.build(sheep, radius);
            (&grid.xs, &grid.ys, &grid.order)
        };
        for acc in [&mut *cohesion_x, &mut *cohesion_y] {
            acc.clear();
            acc.resize(n, 0.0);
        }
        separation.clear();
        separation.resize(n, Vec2::ZERO);
        let mut pairs = PairForces {
            xs,
            ys,
            order,
            cohesion_x,
            cohesion_y,
            separation,
            close_masks,
            r_cohesion2: params.r_cohesion * params.r_cohesion,
            r_separation2: params.r_separation * params.r_separation,
        };
        if brute_force {
            pairs.block(0..n, 0..n);
        } else {
            grid.for_each_block(|a, b| pairs.block(a, b));
        }
        for (slot, &i) in order.iter().enumerate() {
            let i = i as usize;
            let p = sheep[i];
            if !params.responds(p, dog) {
                continue;
            }
            let f_cohesion = Vec2::new(cohesion_x[slot], cohesion_y[slot]).unit_or_zero();
            let f_separation = separation[slot].unit_or_zero();
            let f_dog = dog_repulsion(p, dog, params.r_dog, i, n);
            let v = f_cohesion * params.w_cohesion
                + f_separation * params.w_separation
                + f_dog * params.w_dog;
            sheep[i] = field.clamp(p + v.clamp_norm(params.v_sheep));
        }
    }
}

/// The pairwise sums of Eq. 2 over sorted slots. Cohesion, `unit(mean of neighbours − P_i)`,
/// is the unit of the summed offsets `Σ (P_j − P_i)`, so the mean's 1/count is never
/// needed; separation sums `unit(P_i − P_j)`. Each pair is visited once and adds to both
/// sheep with opposite signs.
struct PairForces<'a> {
    xs: &'a [f64],
    ys: &'a [f64],
    order: &'a [u32],
    cohesion_x: &'a mut [f64],
    cohesion_y: &'a mut [f64],
    separation: &'a mut [Vec2],
    /// Per chunk of [`LANES`] slots of the current row: which lanes are within R_ππ.
    close_masks: &'a mut Vec<u8>,
    r_cohesion2: f64,
    r_separation2: f64,
}

/// Lanes of the cohesion sweep: four independent partial sums in a fixed order, which the
/// compiler maps to SIMD registers while the result stays the same on every machine.
const LANES: usize = 4;

impl PairForces<'_> {
    /// All pairs between slots `a` and `b` (`a == b`: the pairs within one block).
    fn block(&mut self, a: Range<usize>, b: Range<usize>) {
        let same = a == b;
        for s in a {
            let from = if same { s + 1 } else { b.start };
            if from >= b.end {
                continue;
            }
            let (sum_x, sum_y, close) = self.cohesion_row(s, from..b.end);
            self.cohesion_x[s] += sum_x;
            self.cohesion_y[s] += sum_y;
            if close {
                self.separation_row(s, from..b.end);
            }
        }
    }

    /// Cohesion between slot `s` and every slot of `row` (none equal to `s`): returns the
    /// offsets summed for `s` (and subtracts them from the others), and whether any slot
    /// of the row is within R_ππ (which ones: `close_masks`). Hand-unrolled into fixed
    /// lanes: the hot loop of the whole simulator.
    fn cohesion_row(&mut self, s: usize, row: Range<usize>) -> (f64, f64, bool) {
        let (xi, yi) = (self.xs[s], self.ys[s]);
        let (r_coh2, r_sep2) = (self.r_cohesion2, self.r_separation2);
        let xs = &self.xs[row.clone()];
        let ys = &self.ys[row.clone()];
        let cx = &mut self.cohesion_x[row.clone()];
        let cy = &mut self.cohesion_y[row];
        let chunk_count = xs.len() / LANES;
        let masks = &mut *self.close_masks;
        masks.clear();
        masks.resize(chunk_count + 1, 0);
        let (mut sum_x, mut sum_y) = cohesion_chunks(
            xi,
            yi,
            &xs[..chunk_count * LANES],
            &ys[..chunk_count * LANES],
            &mut cx[..chunk_count * LANES],
            &mut cy[..chunk_count * LANES],
            &mut masks[..chunk_count],
            r_coh2,
            r_sep2,
        );
        let tail = chunk_count * LANES;
        let mut tail_mask = 0u8;
        for k in tail..xs.len() {
            let (dx, dy) = (xs[k] - xi, ys[k] - yi);
            let d2 = dx * dx + dy * dy;
            if d2 < r_coh2 {
                sum_x[k - tail] += dx;
                sum_y[k - tail] += dy;
                cx[k] -= dx;
                cy[k] -= dy;
            }
            tail_mask |= u8::from(d2 < r_sep2) << (k - tail);
        }
        masks[chunk_count] = tail_mask;
        let any = masks.iter().fold(0u8, |a, &m| a | m);
        let total = |v: [f64; LANES]| (v[0] + v[1]) + (v[2] + v[3]);
        (total(sum_x), total(sum_y), any != 0)
    }

    /// Separation between slot `s` and the slots of `row` flagged by the last
    /// [`Self::cohesion_row`], with the pair's fallback direction for coincident sheep.
    fn separation_row(&mut self, s: usize, row: Range<usize>) {
        let (xi, yi) = (self.xs[s], self.ys[s]);
        for (chunk, &mask) in self.close_masks.iter().enumerate() {
            let mut mask = mask;
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let t = row.start + chunk * LANES + lane;
                let d = Vec2::new(self.xs[t] - xi, self.ys[t] - yi);
                let d2 = d.norm_squared();
                let away = if d2 > 0.0 {
                    -d / d2.sqrt()
                } else {
                    fallback_direction(self.order[s] as usize, self.order[t] as usize)
                };
                self.separation[s] += away;
                self.separation[t] -= away;
            }
        }
    }
}

/// The cohesion sweep over whole chunks of [`LANES`] slots (all slices the same length, a
/// multiple of `LANES`): per lane, the offsets `P_j − P_i` of slots within R_Λ are added to
/// the lane's sum and subtracted from slot j; `masks` gets the lanes within R_ππ. Returns
/// the lane sums. The AVX, SSE2 and portable versions perform the same per-lane operations
/// in the same order, so they give the same bits (tested below); the fastest available runs.
#[allow(clippy::too_many_arguments)]
#[inline]
fn cohesion_chunks(
    xi: f64,
    yi: f64,
    xs: &[f64],
    ys: &[f64],
    cx: &mut [f64],
    cy: &mut [f64],
    masks: &mut [u8],
    r_coh2: f64,
    r_sep2: f64,
) -> ([f64; LANES], [f64; LANES]) {
    let n = masks.len() * LANES;
    assert!(xs.len() == n && ys.len() == n && cx.len() == n && cy.len() == n);
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            // SAFETY: the CPU supports AVX (checked just above); lengths asserted above.
            return unsafe { cohesion_chunks_avx(xi, yi, xs, ys, cx, cy, masks, r_coh2, r_sep2) };
        }
        cohesion_chunks_sse2(xi, yi, xs, ys, cx, cy, masks, r_coh2, r_sep2)
    }
    #[cfg(not(target_arch = "x86_64"))]
    cohesion_chunks_portable(xi, yi, xs, ys, cx, cy, masks, r_coh2, r_sep2)
}

/// The reference version of [`cohesion_chunks`] in plain Rust. LLVM leaves it scalar
/// (seen with perf annotate), and this loop is most of a step for a compact flock, hence
/// the SIMD versions.
#[allow(clippy::too_many_arguments, dead_code)]
fn cohesion_chunks_portable(
    xi: f64,
    yi: f64,
    xs: &[f64],
    ys: &[f64],
    cx: &mut [f64],
    cy: &mut [f64],
    masks: &mut [u8],
    r_coh2: f64,
    r_sep2: f64,
) -> ([f64; LANES], [f64; LANES]) {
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

/// [`cohesion_chunks`] in SSE2, part of the x86_64 baseline (no detection needed).
#[cfg(target_arch = "x86_64")]
#[allow(clippy::too_many_arguments)]
fn cohesion_chunks_sse2(
    xi: f64,
    yi: f64,
    xs: &[f64],
    ys: &[f64],
    cx: &mut [f64],
    cy: &mut [f64],
    masks: &mut [u8],
    r_coh2: f64,
    r_sep2: f64,
) -> ([f64; LANES], [f64; LANES]) {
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
            {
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
        }
        let (mut sum_x, mut sum_y) = ([0.0; LANES], [0.0; LANES]);
        {
            _mm_storeu_pd(sum_x.as_mut_ptr(), sx_lo);
            _mm_storeu_pd(sum_x.as_mut_ptr().add(2), sx_hi);
            _mm_storeu_pd(sum_y.as_mut_ptr(), sy_lo);
            _mm_storeu_pd(sum_y.as_mut_ptr().add(2), sy_hi);
        }
        (sum_x, sum_y)
    }
}

/// [`cohesion_chunks`] with the four lanes in one AVX register: the same per-lane
/// operations in the same order as the SSE2 and portable versions, so the same bits.
///
/// # Safety
/// The CPU must support AVX, and all slices must hold `masks.len() * LANES` elements.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[allow(clippy::too_many_arguments)]
unsafe fn cohesion_chunks_avx(
    xi: f64,
    yi: f64,
    xs: &[f64],
    ys: &[f64],
    cx: &mut [f64],
    cy: &mut [f64],
    masks: &mut [u8],
    r_coh2: f64,
    r_sep2: f64,
) -> ([f64; LANES], [f64; LANES]) {
    use std::arch::x86_64::*;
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

/// `F_πβ = unit(P_i − P_β) / d` when `d = ‖P_i − P_β‖ < R_πβ`, else 0 (Eq. 2). The dog counts
/// as agent `n` for the fallback direction when it stands exactly on the sheep.
pub fn dog_repulsion(sheep: Vec2, dog: Vec2, r_dog: f64, i: usize, n: usize) -> Vec2 {
    let away = sheep - dog;
    let d2 = away.norm_squared();
    if d2 >= r_dog * r_dog {
        Vec2::ZERO
    } else if d2 > MIN_DOG_DISTANCE * MIN_DOG_DISTANCE {
        // unit(v)/d = v/d²: no square root needed.
        away / d2
    } else {
        unit_away(sheep, dog, i, n) / MIN_DOG_DISTANCE
    }
}

/// The dog's move: each action component clipped to [−1, 1] (NaN counts as 0), the
/// displacement `V_β · a` rescaled to length `V_β` when `‖a‖ > 1`, then clamped to the field.
pub fn dog_step(params: &SheepParams, field: &Field, dog: Vec2, action: Vec2) -> Vec2 {
    let clip = |v: f64| if v.is_nan() { 0.0 } else { v.clamp(-1.0, 1.0) };
    let a = Vec2::new(clip(action.x), clip(action.y)).clamp_norm(1.0);
    field.clamp(dog + a * params.v_dog)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{Respond, SheepPreset};

    /// The hand-made geometries below are sized for reading A's R_Λ = 5 and R_πβ = 45.
    fn params() -> SheepParams {
        SheepParams::preset(SheepPreset::Paper45_5)
    }

    fn field() -> Field {
        Field::new(100.0).unwrap()
    }

    fn far_dog() -> Vec2 {
        Vec2::new(1e6, 1e6)
    }

    #[test]
    fn cohesion_alone_moves_w_lambda_towards_the_neighbour() {
        // Two sheep 3 apart: within R_Λ = 5, outside R_ππ = 0.4; no dog in range.
        let mut sheep = vec![Vec2::new(10.0, 10.0), Vec2::new(13.0, 10.0)];
        SheepKernel::new().step(&params(), &field(), &mut sheep, far_dog());
        // W_Λ = 1.05 exceeds V_π = 1.0, so each moves exactly V_π towards the other.
        assert!((sheep[0] - Vec2::new(11.0, 10.0)).norm() < 1e-12);
        assert!((sheep[1] - Vec2::new(12.0, 10.0)).norm() < 1e-12);
    }

    #[test]
    fn separation_outweighs_cohesion_at_close_range() {
        let mut p = params();
        p.v_sheep = 10.0; // no cap, so the weights show
        let mut sheep = vec![Vec2::new(10.0, 10.0), Vec2::new(10.2, 10.0)];
        SheepKernel::new().step(&p, &field(), &mut sheep, far_dog());
        // v_0 = W_Λ·(+x) + W_ππ·(−x) = (1.05 − 2.0)·x = −0.95 x.
        assert!((sheep[0] - Vec2::new(10.0 - 0.95, 10.0)).norm() < 1e-12);
        assert!((sheep[1] - Vec2::new(10.2 + 0.95, 10.0)).norm() < 1e-12);
    }

    #[test]
    fn cohesion_targets_the_mean_of_neighbours_only() {
        let mut p = params();
        p.v_sheep = 10.0;
        // Neighbours at (+3, 0) and (0, +3); a third at distance 6 is outside R_Λ.
        let mut sheep = vec![
            Vec2::new(10.0, 10.0),
            Vec2::new(13.0, 10.0),
            Vec2::new(10.0, 13.0),
            Vec2::new(4.0, 10.0),
        ];
        SheepKernel::new().step(&p, &field(), &mut sheep, far_dog());
        let expected = Vec2::new(10.0, 10.0) + Vec2::new(1.0, 1.0).unit_or_zero() * 1.05;
        assert!((sheep[0] - expected).norm() < 1e-12);
    }

    #[test]
    fn dog_repulsion_is_inverse_to_distance() {
        let f = dog_repulsion(Vec2::new(10.0, 10.0), Vec2::new(6.0, 10.0), 45.0, 0, 1);
        assert!((f - Vec2::new(0.25, 0.0)).norm() < 1e-15);
        assert_eq!(
            dog_repulsion(Vec2::new(10.0, 10.0), Vec2::new(60.0, 10.0), 45.0, 0, 1),
            Vec2::ZERO
        );
        let mut sheep = vec![Vec2::new(10.0, 10.0)];
        SheepKernel::new().step(&params(), &field(), &mut sheep, Vec2::new(6.0, 10.0));
        // Lone sheep: v = W_πβ · 0.25 along +x.
        assert!((sheep[0] - Vec2::new(10.25, 10.0)).norm() < 1e-12);
    }

    #[test]
    fn coincident_sheep_and_dog_on_a_sheep_stay_finite() {
        let mut sheep = vec![Vec2::new(5.0, 5.0); 3];
        SheepKernel::new().step(&params(), &field(), &mut sheep, Vec2::new(5.0, 5.0));
        assert!(sheep.iter().all(|p| p.is_finite()));
        assert!(sheep[0] != sheep[1] && sheep[1] != sheep[2]);
    }

    #[test]
    fn dog_step_clips_and_rescales() {
        let (p, f) = (params(), field());
        let start = Vec2::new(50.0, 50.0);
        assert!(
            (dog_step(&p, &f, start, Vec2::new(0.5, 0.0)) - Vec2::new(50.75, 50.0)).norm() < 1e-12
        );
        let diag = dog_step(&p, &f, start, Vec2::new(3.0, 3.0)) - start;
        assert!((diag.norm() - p.v_dog).abs() < 1e-12);
        assert_eq!(dog_step(&p, &f, start, Vec2::new(f64::NAN, 0.0)), start);
        assert_eq!(
            dog_step(&p, &f, Vec2::new(0.0, 0.0), Vec2::new(-1.0, -1.0)),
            Vec2::ZERO
        );
    }

    /// A cohesion sweep over (cx, cy, masks), returning the lane sums.
    type Sweep<'a> = dyn Fn(&mut [f64], &mut [f64], &mut [u8]) -> ([f64; LANES], [f64; LANES]) + 'a;

    /// Eq. 2 written the obvious way, per sheep over every other sheep: the reference the
    /// fast kernel is checked against.
    fn reference_step(p: &SheepParams, field: &Field, sheep: &[Vec2], dog: Vec2) -> Vec<Vec2> {
        let n = sheep.len();
        (0..n)
            .map(|i| {
                if !p.responds(sheep[i], dog) {
                    return sheep[i];
                }
                let (mut offsets, mut away) = (Vec2::ZERO, Vec2::ZERO);
                for j in (0..n).filter(|&j| j != i) {
                    let d = sheep[i].distance(sheep[j]);
                    if d < p.r_cohesion {
                        offsets += sheep[j] - sheep[i];
                    }
                    if d < p.r_separation {
                        away += unit_away(sheep[i], sheep[j], i, j);
                    }
                }
                let v = offsets.unit_or_zero() * p.w_cohesion
                    + away.unit_or_zero() * p.w_separation
                    + dog_repulsion(sheep[i], dog, p.r_dog, i, n) * p.w_dog;
                field.clamp(sheep[i] + v.clamp_norm(p.v_sheep))
            })
            .collect()
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(150))]
        #[test]
        fn fast_kernel_matches_the_reference(
            pts in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0), 1..260),
            spread in proptest::sample::select(vec![2.0, 8.0, 40.0, 100.0]),
            dog in (0.0f64..100.0, 0.0f64..100.0),
            gated in proptest::bool::ANY,
            preset in proptest::sample::select(vec![SheepPreset::Paper45_5, SheepPreset::Paper]),
        ) {
            let f = field();
            let p = SheepParams {
                respond: if gated { Respond::DogInRange } else { Respond::Always },
                respond_range: 30.0,
                ..SheepParams::preset(preset)
            };
            let start: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(10.0 + x * spread, 10.0 + y * spread)).collect();
            let dog = Vec2::new(dog.0, dog.1);
            let expected = reference_step(&p, &f, &start, dog);
            let mut fast = start.clone();
            SheepKernel::new().step(&p, &f, &mut fast, dog);
            for (a, b) in fast.iter().zip(&expected) {
                proptest::prop_assert!((*a - *b).norm() < 1e-9, "{a:?} vs {b:?}");
            }
        }

        #[test]
        fn simd_and_portable_sweeps_give_the_same_bits(
            pts in proptest::collection::vec((0.0f64..12.0, 0.0f64..12.0), 4..200),
            centre in (0.0f64..12.0, 0.0f64..12.0),
        ) {
            let n = pts.len() / LANES * LANES;
            let xs: Vec<f64> = pts[..n].iter().map(|p| p.0).collect();
            let ys: Vec<f64> = pts[..n].iter().map(|p| p.1).collect();
            let run = |f: &Sweep<'_>| {
                let (mut cx, mut cy, mut m) = (vec![0.5; n], vec![-0.25; n], vec![0u8; n / LANES]);
                let sums = f(&mut cx, &mut cy, &mut m);
                (sums, cx, cy, m)
            };
            let (xi, yi) = centre;
            let portable = run(&|cx, cy, m| cohesion_chunks_portable(xi, yi, &xs, &ys, cx, cy, m, 25.0, 0.16));
            let dispatched = run(&|cx, cy, m| cohesion_chunks(xi, yi, &xs, &ys, cx, cy, m, 25.0, 0.16));
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            proptest::prop_assert_eq!(bits(&portable.0 .0), bits(&dispatched.0 .0));
            proptest::prop_assert_eq!(bits(&portable.0 .1), bits(&dispatched.0 .1));
            proptest::prop_assert_eq!(bits(&portable.1), bits(&dispatched.1));
            proptest::prop_assert_eq!(bits(&portable.2), bits(&dispatched.2));
            proptest::prop_assert_eq!(&portable.3, &dispatched.3);
            #[cfg(target_arch = "x86_64")]
            {
                let sse2 = run(&|cx, cy, m| cohesion_chunks_sse2(xi, yi, &xs, &ys, cx, cy, m, 25.0, 0.16));
                proptest::prop_assert_eq!(bits(&portable.1), bits(&sse2.1));
                proptest::prop_assert_eq!(bits(&portable.0 .0), bits(&sse2.0 .0));
                proptest::prop_assert_eq!(&portable.3, &sse2.3);
            }
        }
    }
}
