//! Eq. 2: the sheep update. Cohesion towards the local centre of mass within R_Λ,
//! separation from sheep within R_ππ, repulsion from the dog within R_πβ (magnitude 1/d),
//! weighted, capped at V_π, then clamped to the field. All sheep move synchronously from
//! the positions at `t` and the dog's new position.
//!
//! Two implementations of the same equation: [`reference_sheep_step`], written the way the
//! paper states it, and [`SheepKernel::step`], the one the simulator runs, which visits each
//! pair of nearby sheep once (a neighbour grid for large flocks) and sweeps rows of sheep in
//! SIMD lanes (`sweeps`). The tests below hold the fast one to the reference.

mod reference;
mod sweeps;

pub use reference::reference_sheep_step;

use crate::field::Field;
use crate::geometry::{fallback_direction, unit_away, Vec2};
use crate::neighbours::{NeighbourGrid, BRUTE_FORCE_MAX};
use crate::params::SheepParams;
use std::ops::Range;
use sweeps::{Sweep, SweepPath, LANES};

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
    /// The cohesion sweep's implementation: the fastest this CPU runs (all give the same bits).
    sweep_path: SweepPath,
}

impl SheepKernel {
    pub fn new() -> Self {
        SheepKernel::default()
    }

    /// A kernel that runs the cohesion sweep on `path`, to test every path in a full step.
    #[cfg(test)]
    fn with_sweep_path(sweep_path: SweepPath) -> Self {
        SheepKernel {
            sweep_path,
            ..SheepKernel::default()
        }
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
            sweep_path,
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
            sweep_path: *sweep_path,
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
    sweep_path: SweepPath,
}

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
        let tail = chunk_count * LANES;
        let sweep = Sweep {
            xi,
            yi,
            xs: &xs[..tail],
            ys: &ys[..tail],
            cx: &mut cx[..tail],
            cy: &mut cy[..tail],
            masks: &mut masks[..chunk_count],
            r_coh2,
            r_sep2,
        };
        let (mut sum_x, mut sum_y) = sweep.run(self.sweep_path);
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

    /// FNV-1a over the bits of every sheep and the dog after a seeded Strömbom episode of
    /// 300 steps: the simulator's output, pinned to the bit.
    fn strombom_episode_bits(n_sheep: usize) -> u64 {
        use crate::evaluate::DogPolicy;
        use crate::herding::{draw_herding_scenario, HerdingEnv, HerdingEnvParams, HerdingPreset};
        use crate::strombom::StrombomDog;
        let env_params = HerdingEnvParams {
            n_sheep,
            ..HerdingEnvParams::preset(HerdingPreset::Main)
        };
        let scenario = draw_herding_scenario(&env_params, &mut crate::streams::stream(2022));
        let mut env = HerdingEnv::new(env_params, SheepParams::default(), &scenario).unwrap();
        let mut dog = StrombomDog::default();
        dog.reset(&env);
        for _ in 0..300 {
            let action = dog.act(&env);
            env.step(action);
        }
        let world = &env.world;
        let words = world
            .sheep
            .iter()
            .chain([&world.dog])
            .flat_map(|p| [p.x, p.y]);
        words.fold(0xcbf2_9ce4_8422_2325, |h, v| {
            v.to_bits()
                .to_le_bytes()
                .iter()
                .fold(h, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
        })
    }

    /// The project's reference results depend on the simulator's exact bits, so a change to
    /// the kernel must leave these episodes identical (a 50-sheep flock takes the
    /// brute-force pairs, a 300-sheep one the neighbour grid).
    #[test]
    fn a_seeded_strombom_episode_keeps_its_bits() {
        assert_eq!(strombom_episode_bits(50), 0x4606_eee9_54f4_a009);
        assert_eq!(strombom_episode_bits(300), 0x0421_f47b_0a5a_359d);
    }

    /// A flock of `pts` (unit square) spread over `spread` units, the dog, and the sheep
    /// parameters: the inputs both kernel-vs-reference properties draw.
    fn drawn_step(
        pts: &[(f64, f64)],
        spread: f64,
        dog: (f64, f64),
        gated: bool,
        preset: SheepPreset,
    ) -> (SheepParams, Vec<Vec2>, Vec2) {
        let p = SheepParams {
            respond: if gated {
                Respond::DogInRange
            } else {
                Respond::Always
            },
            respond_range: 30.0,
            ..SheepParams::preset(preset)
        };
        let start = pts
            .iter()
            .map(|&(x, y)| Vec2::new(10.0 + x * spread, 10.0 + y * spread))
            .collect();
        (p, start, Vec2::new(dog.0, dog.1))
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(150))]
        /// The kernel as dispatched, and each sweep path this CPU runs (portable, SSE2, AVX
        /// when detected), in a full step: close to the reference, and the paths
        /// bit-identical to the dispatched kernel.
        #[test]
        fn fast_kernel_and_every_sweep_path_match_the_reference(
            pts in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0), 1..260),
            spread in proptest::sample::select(vec![2.0, 8.0, 40.0, 100.0]),
            dog in (0.0f64..100.0, 0.0f64..100.0),
            gated in proptest::bool::ANY,
            preset in proptest::sample::select(vec![SheepPreset::Paper45_5, SheepPreset::Paper]),
        ) {
            let f = field();
            let (p, start, dog) = drawn_step(&pts, spread, dog, gated, preset);
            let expected = reference_sheep_step(&p, &f, &start, dog);
            let mut dispatched = start.clone();
            SheepKernel::new().step(&p, &f, &mut dispatched, dog);
            for (a, b) in dispatched.iter().zip(&expected) {
                proptest::prop_assert!((*a - *b).norm() < 1e-9, "{a:?} vs {b:?}");
            }
            let bits = |v: &[Vec2]| v.iter().map(|q| (q.x.to_bits(), q.y.to_bits())).collect::<Vec<_>>();
            for path in SweepPath::available() {
                let mut moved = start.clone();
                SheepKernel::with_sweep_path(path).step(&p, &f, &mut moved, dog);
                for (a, b) in moved.iter().zip(&expected) {
                    proptest::prop_assert!((*a - *b).norm() < 1e-9, "{path:?}: {a:?} vs {b:?}");
                }
                proptest::prop_assert_eq!(bits(&moved), bits(&dispatched), "{:?}", path);
            }
        }
    }
}
