//! Eq. 2: the sheep update. Cohesion towards the local centre of mass within R_Λ,
//! separation from sheep within R_ππ, repulsion from the dog within R_πβ (magnitude 1/d),
//! weighted, capped at V_π, then clamped to the field. All sheep move synchronously from
//! the positions at `t` and the dog's new position.
//!
//! Two implementations of the same equation: [`reference_sheep_step`], written the way the
//! paper states it, and [`SheepKernel::step`], the one the simulator runs, which visits only
//! nearby sheep (a neighbour grid for large flocks), sweeps rows of them in SIMD lanes four
//! sheep at a time (`sweeps`; the sheep of a grid cell share their rows), takes the close
//! pairs once each (`separation`), and moves eight sheep at a time (`motion`). The tests
//! below hold the fast one to the reference, and every SIMD path to the portable bits.

mod motion;
mod reference;
mod separation;
mod sweeps;

pub use reference::reference_sheep_step;

use crate::field::Field;
use crate::geometry::{unit_away, Vec2};
use crate::neighbours::{NeighbourGrid, BRUTE_FORCE_MAX};
use crate::params::SheepParams;
use motion::Motion;
use std::ops::Range;
use sweeps::{pair, GroupSweep, RowSums, Sweep, SweepPath, GROUP, GROUP_MASKS, LANES};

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
    close_pairs: Vec<u64>,
    /// The cohesion sweep's implementation (all give the same bits).
    sweep_path: SweepPath,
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
            close_pairs: Vec::new(),
            sweep_path: SweepPath::selected(),
        }
    }
}

impl SheepKernel {
    /// A kernel on the path [`crate::simd::selected`] names (see [`SheepKernel::default`]).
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
        if n == 1 {
            // No pairs: cohesion and separation are zero, only the dog moves the sheep (the
            // sums below would give the same +0 offsets).
            let p = sheep[0];
            if params.responds(p, dog) {
                let f_dog = dog_repulsion(p, dog, params.r_dog, 0, 1);
                // The general sum's terms, zeros included, so the bits are its bits.
                let v = Vec2::ZERO * params.w_cohesion
                    + Vec2::ZERO * params.w_separation
                    + f_dog * params.w_dog;
                sheep[0] = field.clamp(p + v.clamp_norm(params.v_sheep));
            }
            return;
        }
        let radius = params.r_cohesion.max(params.r_separation);
        let SheepKernel {
            grid,
            xs,
            ys,
            identity,
            offsets,
            away,
            close_masks,
            close_pairs,
            sweep_path,
        } = self;
        let brute_force = n <= BRUTE_FORCE_MAX || radius <= 0.0;
        let order: &[u32] = if brute_force {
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
        close_masks.clear();
        close_masks.resize((ROWS * GROUP * GROUP_MASKS).max(n.div_ceil(LANES)), 0);
        away.clear();
        away.resize(n, Vec2::ZERO);
        let mut forces = PairForces {
            xs,
            ys,
            order,
            away,
            close_masks,
            close_pairs,
            pairs_found: 0,
            r_cohesion2: params.r_cohesion * params.r_cohesion,
            r_separation2: params.r_separation * params.r_separation,
            all_within: slots_within(*sweep_path, xs, ys, n, params.r_cohesion),
            sweep_path: *sweep_path,
        };
        offsets.clear();
        offsets.resize(n, Vec2::ZERO);
        if brute_force && n >= GROUP && n.div_ceil(LANES) <= GROUP_MASKS {
            // Every sheep sweeps the one row of all slots.
            forces.grouped(0..n, |forces, first, skip| {
                forces.of_group_in_row(first, skip, n, offsets)
            });
        } else if brute_force {
            for (slot, offset) in offsets.iter_mut().enumerate() {
                *offset = forces.of_slot(slot, std::iter::once(0..n));
            }
        } else {
            // The sheep of a cell share their three rows.
            for cell in grid.cells() {
                let rows = grid.stencil_rows(cell.start);
                forces.of_cell(cell, &rows, offsets);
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
        .apply(*sweep_path, (!brute_force).then_some(order), sheep);
    }
}

/// The neighbour sums of Eq. 2 for one sheep over rows of sorted slots that hold every
/// sheep within reach (and the sheep itself, which adds nothing). Cohesion,
/// `unit(mean of neighbours − P_i)`, is the unit of the summed offsets `Σ (P_j − P_i)`, so
/// the mean's 1/count is never needed; each sheep sweeps its whole neighbourhood and writes
/// nothing shared, so the sweeps never wait on each other's stores. Separation sums
/// `unit(P_i − P_j)`; its square root and division are the costly part, so each close pair
/// is taken once, from its lower slot, and adds to both sheep with opposite signs.
struct PairForces<'a> {
    /// Positions by sorted slot, padded as [`SheepKernel`]'s.
    xs: &'a [f64],
    ys: &'a [f64],
    order: &'a [u32],
    /// Per sorted slot: the summed separation directions.
    away: &'a mut [Vec2],
    /// Per chunk of [`LANES`] slots of the current row: which lanes are within R_ππ (room
    /// for [`GROUP`] sweeps of the longest row, sheep after sheep).
    close_masks: &'a mut [u8],
    /// The close pairs `(s, t)`, `s < t` ([`sweeps::pair`]), in the order the sweeps found
    /// them: by `s`, so the pairs of one slot are consecutive. The first `pairs_found`
    /// entries; the buffer only grows, so a step neither allocates nor clears it.
    close_pairs: &'a mut Vec<u64>,
    pairs_found: usize,
    r_cohesion2: f64,
    r_separation2: f64,
    /// Every pair within R_Λ ([`all_within`]), known before the sweeps.
    all_within: bool,
    sweep_path: SweepPath,
}

impl PairForces<'_> {
    /// The summed cohesion offsets of slot `s` over `rows`, row after row; the close pairs
    /// of `s` with higher slots go to `close_pairs`.
    #[inline]
    fn of_slot(&mut self, s: usize, rows: impl IntoIterator<Item = Range<usize>>) -> Vec2 {
        let mut offsets = Vec2::ZERO;
        for row in rows {
            if row.is_empty() {
                continue;
            }
            let sums = self.cohesion_row(s, row.clone());
            offsets += Vec2::new(sums.x, sums.y);
            if sums.any_close && row.end > s + 1 {
                self.separation_row(s, row);
            }
        }
        offsets
    }

    /// [`Self::of_slot`] for each slot of a grid `cell`, whose slots share their `rows`, the
    /// sums written to `offsets`: [`GROUP`] slots at a time where every row fits a group
    /// sweep, one by one otherwise.
    fn of_cell(&mut self, cell: Range<usize>, rows: &[Range<usize>; ROWS], offsets: &mut [Vec2]) {
        let fits = rows.iter().all(|r| r.len().div_ceil(LANES) <= GROUP_MASKS);
        if !fits || cell.len() < GROUP {
            for s in cell {
                offsets[s] = self.of_slot(s, rows.iter().cloned());
            }
            return;
        }
        self.grouped(cell, |forces, first, skip| {
            forces.of_group(first, skip, rows, offsets)
        });
    }

    /// Calls `group(self, first, skip)` for groups of [`GROUP`] slots that cover `slots`
    /// (at least [`GROUP`] of them) in order, the last ending at `slots.end` and repeating
    /// the `skip` slots before it that the group before did (each sheep's sums are those of
    /// its own sweep, whatever group it is in).
    fn grouped(&mut self, slots: Range<usize>, mut group: impl FnMut(&mut Self, usize, usize)) {
        let mut next = slots.start;
        while next < slots.end {
            let first = next.min(slots.end - GROUP);
            group(self, first, next - first);
            next = first + GROUP;
        }
    }

    /// [`Self::of_slot`] for the [`GROUP`] slots from `first` over their shared `rows`
    /// (each of at most [`GROUP_MASKS`] chunks), the offsets of those from `first + skip`
    /// on written to `offsets` (the others were done by the group before). The sweeps only
    /// read positions, so running them first leaves the close pairs in slot order.
    fn of_group(
        &mut self,
        first: usize,
        skip: usize,
        rows: &[Range<usize>; ROWS],
        offsets: &mut [Vec2],
    ) {
        // Per row, per sheep of the group (an empty row sums to nothing and flags nothing).
        let sums: [[RowSums; GROUP]; ROWS] = std::array::from_fn(|r| {
            if rows[r].is_empty() {
                [RowSums::default(); GROUP]
            } else {
                self.sweep_group(first, &rows[r], r)
            }
        });
        let reach: usize = rows.iter().map(|row| row.len()).sum();
        self.reserve_pairs(GROUP * reach);
        let (masks, found_pairs) = (&self.close_masks[..], &mut self.close_pairs[..]);
        let mut found = self.pairs_found;
        for (k, s) in (first..first + GROUP).enumerate().skip(skip) {
            let mut offset = Vec2::ZERO;
            for (r, (row, row_sums)) in rows.iter().zip(&sums).enumerate() {
                if !row.is_empty() {
                    offset += Vec2::new(row_sums[k].x, row_sums[k].y);
                    found = row_pairs(
                        masks,
                        (r * GROUP + k) * GROUP_MASKS,
                        s,
                        row,
                        found_pairs,
                        found,
                    );
                }
            }
            offsets[s] = offset;
        }
        self.pairs_found = found;
    }

    /// [`Self::of_group`] for a small flock: the one row `0..n` of all slots. Its own
    /// function, as the general one cost a tenth of a 50-sheep step more (measured).
    fn of_group_in_row(&mut self, first: usize, skip: usize, n: usize, offsets: &mut [Vec2]) {
        let sums = self.sweep_group(first, &(0..n), 0);
        self.reserve_pairs(GROUP * n);
        let (masks, found_pairs) = (&self.close_masks[..], &mut self.close_pairs[..]);
        let mut found = self.pairs_found;
        for (k, s) in (first..first + GROUP).enumerate().skip(skip) {
            offsets[s] = Vec2::ZERO + Vec2::new(sums[k].x, sums[k].y);
            found = row_pairs(masks, k * GROUP_MASKS, s, &(0..n), found_pairs, found);
        }
        self.pairs_found = found;
    }

    /// The [`GroupSweep`] of the [`GROUP`] slots from `first` over `row`, its masks in the
    /// `r`-th region of `close_masks`.
    #[inline]
    fn sweep_group(&mut self, first: usize, row: &Range<usize>, r: usize) -> [RowSums; GROUP] {
        let whole = row.start..row.start + row.len().div_ceil(LANES) * LANES;
        GroupSweep {
            xi: std::array::from_fn(|k| self.xs[first + k]),
            yi: std::array::from_fn(|k| self.ys[first + k]),
            xs: &self.xs[whole.clone()],
            ys: &self.ys[whole],
            len: row.len(),
            masks: &mut self.close_masks[r * GROUP * GROUP_MASKS..][..GROUP * GROUP_MASKS],
            r_coh2: self.r_cohesion2,
            r_sep2: self.r_separation2,
            all_within: self.all_within,
            // Pairs (s, t) have t > s ≥ first.
            from: first.saturating_sub(row.start),
        }
        .run(self.sweep_path)
    }

    /// Room for `more` pairs and the two spare stores of [`push_pairs`], checked once.
    #[inline]
    fn reserve_pairs(&mut self, more: usize) {
        let needed = self.pairs_found + more + 2;
        if self.close_pairs.len() < needed {
            self.close_pairs
                .resize(needed.max(2 * self.close_pairs.len()), 0);
        }
    }

    /// Cohesion between slot `s` and every slot of `row`: the offsets summed for `s`, and
    /// whether any slot of the row is within R_ππ (which ones: `close_masks`).
    #[inline]
    fn cohesion_row(&mut self, s: usize, row: Range<usize>) -> RowSums {
        let chunks = row.len().div_ceil(LANES);
        let whole = row.start..row.start + chunks * LANES;
        let sweep = Sweep {
            xi: self.xs[s],
            yi: self.ys[s],
            xs: &self.xs[whole.clone()],
            ys: &self.ys[whole],
            len: row.len(),
            masks: &mut self.close_masks[..chunks],
            r_coh2: self.r_cohesion2,
            r_sep2: self.r_separation2,
        };
        sweep.run(self.sweep_path)
    }

    /// Each slot t > s of `row` flagged in `close_masks` (by the sweep of `s` over `row`),
    /// in slot order, as the close pair `(s, t)`.
    fn separation_row(&mut self, s: usize, row: Range<usize>) {
        let first = (s + 1).max(row.start);
        let chunks = (first - row.start) / LANES..row.len().div_ceil(LANES);
        // At most one pair per slot of the row, and two spare stores.
        let needed = self.pairs_found + row.len() + 2;
        if self.close_pairs.len() < needed {
            self.close_pairs
                .resize(needed.max(2 * self.close_pairs.len()), 0);
        }
        let (masks, found_pairs) = (&self.close_masks[..], &mut self.close_pairs[..]);
        let mut found = self.pairs_found;
        for chunk in chunks {
            let at = row.start + chunk * LANES;
            // Lanes below `first` are s itself or pairs taken from the other side.
            let mask = masks[chunk] & (0xffu32 << first.saturating_sub(at).min(LANES)) as u8;
            found = push_pairs(found_pairs, found, s, at, u64::from(mask));
        }
        self.pairs_found = found;
    }
}

/// Stores the close pairs `(s, t)`, `t > s`, of a group sheep's sweep over `row`: its
/// masks from `masks[at]` as 64-bit words of flags (bit b of word w: slot row.start +
/// 64 w + b; 0 past the row's end), only the words that hold slots above s (bits of slots
/// t ≤ s are s itself or pairs taken from the other side). Returns the new count.
#[inline]
fn row_pairs(
    masks: &[u8],
    at: usize,
    s: usize,
    row: &Range<usize>,
    pairs: &mut [u64],
    mut found: usize,
) -> usize {
    let above_s = (s + 1).saturating_sub(row.start);
    for w in above_s / 64..row.len().div_ceil(64) {
        let bytes = &masks[at + 8 * w..][..8];
        let word = u64::from_le_bytes(bytes.try_into().expect("8 bytes"));
        let close = word & (u64::MAX << above_s.saturating_sub(64 * w));
        found = push_pairs(pairs, found, s, row.start + 64 * w, close);
    }
    found
}

/// Stores the pairs `(s, at + b)` for every bit `b` of `close` at `found`, in slot order,
/// and returns the new count. Most slots have no or one such pair and which ones is
/// random, so the first two are stored without a branch (a store past the last pair is
/// overwritten by the next one, or never counted): `pairs` has room for them.
#[inline]
fn push_pairs(pairs: &mut [u64], mut found: usize, s: usize, at: usize, mut close: u64) -> usize {
    for _ in 0..2 {
        pairs[found] = pair(s, at + close.trailing_zeros() as usize);
        found += usize::from(close != 0);
        close &= close.wrapping_sub(1);
    }
    while close != 0 {
        pairs[found] = pair(s, at + close.trailing_zeros() as usize);
        found += 1;
        close &= close - 1;
    }
    found
}

/// [`crate::geometry::all_within`] R_Λ of the first `n` slots, where the sweep can use it:
/// only the AVX-512F sweep skips its comparison (the others compare anyway, with the same
/// result), so the others are told false.
fn slots_within(path: SweepPath, xs: &[f64], ys: &[f64], n: usize, r_cohesion: f64) -> bool {
    match path.simd() {
        // SAFETY: a SweepPath names AVX-512F only when the CPU supports it; xs and ys hold
        // n + LANES slots (padded by the caller).
        #[cfg(target_arch = "x86_64")]
        crate::simd::SimdPath::Avx512 => unsafe {
            sweeps::all_within_avx512(xs, ys, n, r_cohesion * r_cohesion)
        },
        _ => false,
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
    /// the kernel must leave these episodes identical, on every SIMD path (`SHEPHERD_SIMD`);
    /// a 50-sheep flock takes the brute-force rows, a 300-sheep one the neighbour grid.
    #[test]
    fn a_seeded_strombom_episode_keeps_its_bits() {
        assert_eq!(strombom_episode_bits(50), 0x4f35_6f00_910e_0679);
        assert_eq!(strombom_episode_bits(300), 0x6119_34ed_e639_3d21);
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
