//! Eq. 2: the sheep update. Cohesion towards the local centre of mass within R_Λ,
//! separation from sheep within R_ππ, repulsion from the dog within R_πβ (magnitude 1/d),
//! weighted, capped at V_π, then clamped to the field. All sheep move synchronously from
//! the positions at `t` and the dog's new position.
//!
//! Two implementations of the same equation: [`reference_sheep_step`], written the way the
//! paper states it, and [`SheepKernel::step`], the one the simulator runs, which visits only
//! nearby sheep (a neighbour grid for large flocks), sweeps rows of them in SIMD lanes four
//! sheep at a time (`sweeps`; the sheep of a grid cell share their rows), takes the close
//! pairs once each (`separation`), and moves eight sheep at a time (`motion`). A gathered
//! flock, every pair within R_Λ (the usual case once the dog has collected it), skips the
//! sweeps: its cohesion comes from one total (`centroid`) and its close pairs from flags
//! alone (`close`); which of these a step takes is one decision, `Strategy::choose`
//! (`strategy`). Both implementations end in `eq2_move`, the weighted sum, speed cap and
//! clamp, which the vector motion path follows lane by lane. The tests below hold the fast
//! one to the reference, and every SIMD path to the portable bits (docs/model.md, Eq. 2).

mod centroid;
mod close;
mod motion;
mod pairs;
mod reference;
mod separation;
mod strategy;
mod sweeps;

pub(crate) use pairs::flagged_pairs;
pub use reference::reference_sheep_step;
pub(crate) use sweeps::{unpair, LANES};

use crate::field::Field;
use crate::geometry::{all_within, unit_away, Vec2};
use crate::neighbours::NeighbourGrid;
use crate::params::SheepParams;
use crate::simd::SupportedSimd;
use motion::Motion;
use pairs::PairForces;
use strategy::Strategy;
use sweeps::{GROUP, GROUP_MASKS};

/// Rows a sheep sweeps: one for small flocks, the three of its 3 × 3 cells otherwise.
const ROWS: usize = 3;

/// Below this distance the dog-repulsion magnitude `1/d` is taken at this distance, so a
/// dog standing on a sheep gives a huge but finite force (the velocity cap then applies).
const MIN_DOG_DISTANCE: f64 = 1e-9;

/// Reusable buffers for the sheep update, so a step allocates nothing.
#[derive(Debug, Clone)]
pub struct SheepKernel {
    grid: NeighbourGrid,
    identity: Vec<u32>,
    /// Positions by sorted slot (the grid's order, or the identity for small flocks), then
    /// [`LANES`] NaN.
    xs: Vec<f64>,
    ys: Vec<f64>,
    /// Per sorted slot: the summed cohesion offsets and separation directions.
    offsets: Vec<Vec2>,
    away: Vec<Vec2>,
    close_masks: Vec<u8>,
    close_words: Vec<u64>,
    close_pairs: Vec<u64>,
    /// The SIMD path of the sweeps, close tests and motion (all give the same bits).
    simd: SupportedSimd,
}

/// A kernel on the path [`crate::simd::selected`] names.
///
/// # Panics
/// When `SHEPHERD_SIMD` names no path or one this CPU lacks (programs check
/// [`crate::simd::selected`] at start to report it instead).
impl Default for SheepKernel {
    fn default() -> Self {
        SheepKernel {
            grid: NeighbourGrid::default(),
            xs: Vec::new(),
            ys: Vec::new(),
            identity: Vec::new(),
            offsets: Vec::new(),
            away: Vec::new(),
            close_masks: Vec::new(),
            close_words: Vec::new(),
            close_pairs: Vec::new(),
            simd: SupportedSimd::selected(),
        }
    }
}

impl SheepKernel {
    /// A kernel on the path [`crate::simd::selected`] names (see [`SheepKernel::default`]).
    pub fn new() -> Self {
        SheepKernel::default()
    }

    /// A kernel on the path `simd`, to test every path in a full step.
    #[cfg(test)]
    fn with_simd(simd: SupportedSimd) -> Self {
        SheepKernel {
            simd,
            ..SheepKernel::default()
        }
    }

    /// Moves every sheep one step (Eq. 2) given the dog's position (already updated).
    pub fn step(&mut self, params: &SheepParams, field: &Field, sheep: &mut [Vec2], dog: Vec2) {
        let n = sheep.len();
        let radius = params.r_cohesion.max(params.r_separation);
        let strategy = Strategy::choose(n, radius, || {
            all_within(self.simd, sheep, params.r_cohesion * params.r_cohesion)
        });
        if strategy == Strategy::Lone {
            // No pairs: cohesion and separation are zero (the sums below would give the
            // same +0 units), only the dog moves the sheep.
            let p = sheep[0];
            if params.responds(p, dog) {
                let f_dog = dog_repulsion(p, dog, params.r_dog, 0, 1);
                sheep[0] = eq2_move(params, field, p, Vec2::ZERO, Vec2::ZERO, f_dog);
            }
            return;
        }
        let SheepKernel {
            grid,
            xs,
            ys,
            identity,
            offsets,
            away,
            close_masks,
            close_words,
            close_pairs,
            simd,
        } = self;
        // A gathered flock takes its cohesion from one total: the sweeps then only look
        // for close pairs.
        let gathered = strategy.gathered();
        let order: &[u32] = if strategy.in_sheep_order() {
            xs.clear();
            xs.extend(sheep.iter().map(|p| p.x));
            ys.clear();
            ys.extend(sheep.iter().map(|p| p.y));
            if identity.len() != n {
                identity.clear();
                identity.extend(0..n as u32);
            }
            identity
        } else {
            grid.build(sheep, radius);
            xs.clear();
            xs.extend_from_slice(&grid.xs);
            ys.clear();
            ys.extend_from_slice(&grid.ys);
            &grid.order
        };
        // Whole chunks of every row stay readable (the sweeps ignore the lanes past a row).
        xs.resize(n + LANES, f64::NAN);
        ys.resize(n + LANES, f64::NAN);
        // Every sweep writes the masks it is read back through, so the buffer only grows
        // (clearing it every step showed in mode training's profile).
        let masks = (ROWS * GROUP * GROUP_MASKS).max(n.div_ceil(LANES));
        if close_masks.len() < masks {
            close_masks.resize(masks, 0);
        }
        away.clear();
        away.resize(n, Vec2::ZERO);
        let mut forces = PairForces {
            xs,
            ys,
            order,
            away,
            close_masks,
            close_words,
            close_pairs,
            pairs_found: 0,
            r_cohesion2: params.r_cohesion * params.r_cohesion,
            r_separation2: params.r_separation * params.r_separation,
            simd: *simd,
        };
        // A gathered flock's offsets are all written below, so only the others start at 0.
        if !gathered {
            offsets.clear();
        }
        offsets.resize(n, Vec2::ZERO);
        if gathered {
            centroid::gathered_offsets(xs, ys, n, offsets);
        }
        match strategy {
            Strategy::Lone => unreachable!("handled above"),
            Strategy::GatheredFlags => forces.of_gathered(n),
            Strategy::GroupSweeps => forces.grouped(0..n, |forces, first, skip| {
                forces.of_group_in_row(first, skip, n, offsets)
            }),
            Strategy::GatheredSweeps | Strategy::SlotSweeps => {
                for (slot, offset) in offsets.iter_mut().enumerate() {
                    let sums = forces.of_slot(slot, std::iter::once(0..n));
                    if !gathered {
                        *offset = sums;
                    }
                }
            }
            Strategy::Grid => {
                // The sheep of a cell share their three rows.
                for cell in grid.cells() {
                    let rows = grid.stencil_rows(cell.start);
                    forces.of_cell(cell, &rows, offsets);
                }
            }
        }
        forces.add_separation();
        Motion {
            params,
            field,
            dog,
            xs,
            ys,
            offsets,
            away,
        }
        .apply(*simd, (!strategy.in_sheep_order()).then_some(order), sheep);
    }
}

/// The last step of Eq. 2 for the sheep at `p` (docs/model.md, Eq. 2): the weighted sum
/// `v = W_Λ F_Λ + W_ππ F_ππ + W_πβ F_πβ` of its three forces, scaled down to norm V_π when
/// longer, added to `p`, and the result clamped to the field. Every scalar path ends here
/// (the reference, the lone sheep, the kernel's motion); the AVX-512F motion does these
/// operations in this order in each lane, which the kernel's tests hold to the same bits.
#[inline]
pub(crate) fn eq2_move(
    params: &SheepParams,
    field: &Field,
    p: Vec2,
    f_cohesion: Vec2,
    f_separation: Vec2,
    f_dog: Vec2,
) -> Vec2 {
    let v =
        f_cohesion * params.w_cohesion + f_separation * params.w_separation + f_dog * params.w_dog;
    field.clamp(p + v.clamp_norm(params.v_sheep))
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
    /// the kernel must leave these episodes identical, on every SIMD path (`SHEPHERD_SIMD`);
    /// a 50-sheep flock takes the brute-force rows, a 300-sheep one the neighbour grid.
    #[test]
    fn a_seeded_strombom_episode_keeps_its_bits() {
        assert_eq!(strombom_episode_bits(50), 0xb233_1655_764c_9c81);
        assert_eq!(strombom_episode_bits(300), 0x5090_88b2_54b0_6643);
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
            for path in SupportedSimd::available() {
                let mut moved = start.clone();
                SheepKernel::with_simd(path).step(&p, &f, &mut moved, dog);
                for (a, b) in moved.iter().zip(&expected) {
                    proptest::prop_assert!((*a - *b).norm() < 1e-9, "{path:?}: {a:?} vs {b:?}");
                }
                proptest::prop_assert_eq!(bits(&moved), bits(&dispatched), "{:?}", path);
            }
        }
    }
}
