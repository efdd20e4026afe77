//! The n nearest neighbours of a point among a flock, and their mean: the local centre of
//! mass (LCM) each agent of Strömbom et al. (2014) is attracted to (docs/model.md §9).
//! Topological, not metric: always exactly n others, however far.
//!
//! The neighbours of agent i are the n smallest of its others under the order
//! (squared distance, index): equal distances are broken by the lower index first, so the
//! set is unique. Their mean is summed in ascending index order, so every method below
//! gives the same bits for the same set, and the choice between them (made by speed
//! alone) never changes a trajectory. The one exception is n = N − 1, where the set is
//! everyone else and the mean is taken from the flock's total minus the agent itself: O(1)
//! per agent instead of O(N), its last bits those of a different summation.
//!
//! Methods: a uniform grid searched in expanding rings of cells until the n-th candidate is
//! provably nearer than any unvisited cell (cost per agent O(n log n), flat in N for fixed
//! n), and a selection over the distances to every other agent (`select_nth_unstable`,
//! O(N) per agent), cheaper when n is a large share of N. [`brute_force_nearest`] is the
//! reference both are tested against: a full sort.

mod select;

use crate::geometry::Vec2;
use std::cmp::Ordering;

/// The grid is used while `n · GRID_SHARE < N`; above it the selection over all distances
/// is as fast or faster (measured with `shepherd-bench strombom-2014`, N = 20 to 1,000:
/// the two cross near n = N/3 to N/2; docs/performance.md).
pub const GRID_SHARE: usize = 3;

/// Below this many agents the selection is used (the smallest N measured is 20).
pub const GRID_MIN_AGENTS: usize = 20;

/// Average number of agents per grid cell the build aims at.
const AGENTS_PER_CELL: f64 = 2.0;

/// How [`NearestKernel`] finds the neighbours (every method gives the same set).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NearestMethod {
    /// The faster of the two for (n, N): the grid while `n · GRID_SHARE < N` and N is at
    /// least [`GRID_MIN_AGENTS`], the selection otherwise.
    Auto,
    /// Expanding rings of grid cells.
    Grid,
    /// `select_nth_unstable` over the distances to every other agent.
    Selection,
}

/// The (squared distance, index) order that defines the neighbours.
fn closer(a: &(f64, u32), b: &(f64, u32)) -> Ordering {
    a.0.total_cmp(&b.0).then(a.1.cmp(&b.1))
}

/// A candidate as one integer in the order of [`closer`]: a squared distance is never
/// negative, and the bits of non-negative floats order as the floats do (`total_cmp`), so
/// `bits << 32 | index` compares as (squared distance, index). One integer comparison
/// instead of `total_cmp` and a tie test: the selections fell from 36 % to 26 % of the
/// profile at N = 150, n = 29 (docs/performance.md).
type Key = u128;

fn key(d2: f64, j: u32) -> Key {
    debug_assert!(d2.is_sign_positive(), "{d2}");
    Key::from(d2.to_bits()) << 32 | Key::from(j)
}

fn key_distance2(k: Key) -> f64 {
    f64::from_bits((k >> 32) as u64)
}

fn key_index(k: Key) -> u32 {
    k as u32
}

/// The mean of `points[idx]`, summed in the order of `idx`.
fn mean_of(points: &[Vec2], idx: impl ExactSizeIterator<Item = u32>) -> Vec2 {
    let n = idx.len() as f64;
    idx.fold(Vec2::ZERO, |s, j| s + points[j as usize]) / n
}

/// The reference: the indices of the `n` nearest others of `points[i]` under the
/// (squared distance, index) order, in ascending index order, by a full sort.
pub fn brute_force_nearest(points: &[Vec2], i: usize, n: usize) -> Vec<u32> {
    let mut all: Vec<(f64, u32)> = (0..points.len())
        .filter(|&j| j != i)
        .map(|j| (points[j].distance_squared(points[i]), j as u32))
        .collect();
    all.sort_by(closer);
    let mut chosen: Vec<u32> = all[..n].iter().map(|c| c.1).collect();
    chosen.sort_unstable();
    chosen
}

/// The reference LCM of `points[i]`: the mean of [`brute_force_nearest`].
pub fn brute_force_local_centre(points: &[Vec2], i: usize, n: usize) -> Vec2 {
    mean_of(points, brute_force_nearest(points, i, n).into_iter())
}

/// Reusable buffers for the local centres of one flock: [`NearestKernel::prepare`] once
/// per step, then [`NearestKernel::local_centre`] for each agent that needs one.
#[derive(Debug, Clone)]
pub struct NearestKernel {
    method: NearestMethod,
    /// The method `prepare` chose for the current flock (never `Auto`).
    chosen: NearestMethod,
    n: usize,
    total: Vec2,
    candidates: Vec<Key>,
    /// Per agent, a key just above its n-th neighbour's at its last local centre: where
    /// [`select::smallest`] guesses this step's split.
    guesses: Vec<Key>,
    scratch: Vec<Key>,
    /// The chosen neighbours as a bitmap over the flock: read word by word, it gives them in
    /// ascending index order without sorting them (the sort was a tenth of the cost at
    /// N = 150, n = 29).
    chosen_bits: Vec<u64>,
    grid: RingGrid,
}

impl Default for NearestKernel {
    fn default() -> Self {
        NearestKernel::new(NearestMethod::Auto)
    }
}

impl NearestKernel {
    pub fn new(method: NearestMethod) -> Self {
        NearestKernel {
            method,
            chosen: NearestMethod::Selection,
            n: 0,
            total: Vec2::ZERO,
            candidates: Vec::new(),
            guesses: Vec::new(),
            scratch: Vec::new(),
            chosen_bits: Vec::new(),
            grid: RingGrid::default(),
        }
    }

    /// Readies the kernel for `points` and `n` neighbours (`1 ≤ n ≤ N − 1`, checked by the
    /// caller's parameters).
    pub fn prepare(&mut self, points: &[Vec2], n: usize) {
        let agents = points.len();
        debug_assert!(n >= 1 && n < agents, "n = {n}, N = {agents}");
        if self.n != n || self.guesses.len() != agents {
            self.guesses.clear();
            self.guesses.resize(agents, Key::MAX);
        }
        self.n = n;
        self.chosen = match self.method {
            NearestMethod::Auto if agents >= GRID_MIN_AGENTS && n * GRID_SHARE < agents => {
                NearestMethod::Grid
            }
            NearestMethod::Auto => NearestMethod::Selection,
            m => m,
        };
        if n + 1 == agents {
            self.total = points.iter().fold(Vec2::ZERO, |s, &p| s + p);
        } else if self.chosen == NearestMethod::Grid {
            self.grid.build(points);
        }
    }

    /// The LCM of `points[i]`: the mean position of its n nearest others. `points` must be
    /// the slice given to the last [`NearestKernel::prepare`].
    pub fn local_centre(&mut self, points: &[Vec2], i: usize) -> Vec2 {
        let n = self.n;
        if n + 1 == points.len() {
            return (self.total - points[i]) / n as f64;
        }
        self.candidates.clear();
        match self.chosen {
            NearestMethod::Grid => {
                self.grid.nearest(points, i, n, &mut self.candidates);
                self.guesses[i] =
                    select::smallest(&mut self.candidates, n, self.guesses[i], &mut self.scratch);
            }
            _ => {
                let p = points[i];
                self.candidates.extend(
                    points
                        .iter()
                        .enumerate()
                        .filter(|&(j, _)| j != i)
                        .map(|(j, q)| key(q.distance_squared(p), j as u32)),
                );
                // With n a third of N or more, the guessed split is off by too many.
                self.candidates.select_nth_unstable(n - 1);
            }
        }
        self.chosen_bits.clear();
        self.chosen_bits.resize(points.len().div_ceil(64), 0);
        for j in self.candidates[..n].iter().map(|&k| key_index(k)) {
            self.chosen_bits[j as usize / 64] |= 1 << (j % 64);
        }
        // The same sum as `mean_of` over the indices in ascending order.
        let mut sum = Vec2::ZERO;
        for (w, &word) in self.chosen_bits.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                sum += points[64 * w + bits.trailing_zeros() as usize];
                bits &= bits - 1;
            }
        }
        sum / n as f64
    }
}

/// A uniform grid over the flock's bounding box, points sorted by cell (counting sort),
/// searched in square rings of cells around a point's own cell.
#[derive(Debug, Clone, Default)]
struct RingGrid {
    lo: Vec2,
    cell: f64,
    cols: usize,
    rows: usize,
    cell_of: Vec<u32>,
    starts: Vec<u32>,
    fill: Vec<u32>,
    order: Vec<u32>,
}

impl RingGrid {
    fn cell_coords(&self, p: Vec2) -> (usize, usize) {
        let cx = (((p.x - self.lo.x) / self.cell) as usize).min(self.cols - 1);
        let cy = (((p.y - self.lo.y) / self.cell) as usize).min(self.rows - 1);
        (cx, cy)
    }

    fn build(&mut self, points: &[Vec2]) {
        let agents = points.len();
        let (mut lo, mut hi) = (points[0], points[0]);
        for p in points {
            lo.x = lo.x.min(p.x);
            lo.y = lo.y.min(p.y);
            hi.x = hi.x.max(p.x);
            hi.y = hi.y.max(p.y);
        }
        let (w, h) = (hi.x - lo.x, hi.y - lo.y);
        // About AGENTS_PER_CELL agents a cell; a flat box (a line of agents) still gets
        // cells along its length, and a single point one cell.
        let cell = (w * h * AGENTS_PER_CELL / agents as f64)
            .sqrt()
            .max(w.max(h) * AGENTS_PER_CELL / agents as f64)
            .max(1e-9);
        self.lo = lo;
        self.cell = cell;
        self.cols = (w / cell) as usize + 1;
        self.rows = (h / cell) as usize + 1;
        let cells = self.cols * self.rows;
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        self.cell_of.clear();
        for &p in points {
            let (cx, cy) = self.cell_coords(p);
            let c = (cy * self.cols + cx) as u32;
            self.cell_of.push(c);
            self.starts[c as usize + 1] += 1;
        }
        for c in 0..cells {
            self.starts[c + 1] += self.starts[c];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.starts[..cells]);
        self.order.clear();
        self.order.resize(agents, 0);
        for (j, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.fill[c as usize];
            self.order[*slot as usize] = j as u32;
            *slot += 1;
        }
    }

    /// Fills `out` with candidates among which are the n nearest others of `points[i]`.
    fn nearest(&self, points: &[Vec2], i: usize, n: usize, out: &mut Vec<Key>) {
        let p = points[i];
        let (cx, cy) = self.cell_coords(p);
        let (cx, cy) = (cx as isize, cy as isize);
        let (cols, rows) = (self.cols as isize, self.rows as isize);
        let add_row = |out: &mut Vec<Key>, y: isize, x0: isize, x1: isize| {
            if y < 0 || y >= rows {
                return;
            }
            let (x0, x1) = (x0.max(0), x1.min(cols - 1));
            if x0 > x1 {
                return;
            }
            let row = (y * cols) as usize;
            let slots = self.starts[row + x0 as usize]..self.starts[row + x1 as usize + 1];
            for &j in &self.order[slots.start as usize..slots.end as usize] {
                if j as usize != i {
                    out.push(key(points[j as usize].distance_squared(p), j));
                }
            }
        };
        let mut r: isize = 0;
        loop {
            if r == 0 {
                add_row(out, cy, cx, cx);
            } else {
                add_row(out, cy - r, cx - r, cx + r);
                add_row(out, cy + r, cx - r, cx + r);
                for y in cy - r + 1..cy + r {
                    add_row(out, y, cx - r, cx - r);
                    add_row(out, y, cx + r, cx + r);
                }
            }
            let covers_all = cx - r <= 0 && cy - r <= 0 && cx + r >= cols - 1 && cy + r >= rows - 1;
            if out.len() >= n {
                // The n-th nearest candidate is nearer than every unvisited cell exactly when
                // n candidates are: counted without a branch, selected once at the end
                // rather than at every ring.
                let done = covers_all || {
                    let bound = self.unvisited_bound_squared(p, cx, cy, r);
                    out.iter()
                        .map(|&c| usize::from(key_distance2(c) < bound))
                        .sum::<usize>()
                        >= n
                };
                if done {
                    return;
                }
            } else if covers_all {
                unreachable!("n < N, so the whole grid holds n others");
            }
            r += 1;
        }
    }

    /// A lower bound on the squared distance from `p` to any point outside the
    /// (2r+1)² block of cells around (cx, cy): the distance to the nearest block side that
    /// has cells beyond it, less a margin for the rounding of the cell assignment.
    fn unvisited_bound_squared(&self, p: Vec2, cx: isize, cy: isize, r: isize) -> f64 {
        let (cols, rows) = (self.cols as isize, self.rows as isize);
        let c = self.cell;
        let mut bound = f64::INFINITY;
        if cx - r > 0 {
            bound = bound.min(p.x - (self.lo.x + (cx - r) as f64 * c));
        }
        if cx + r < cols - 1 {
            bound = bound.min(self.lo.x + (cx + r + 1) as f64 * c - p.x);
        }
        if cy - r > 0 {
            bound = bound.min(p.y - (self.lo.y + (cy - r) as f64 * c));
        }
        if cy + r < rows - 1 {
            bound = bound.min(self.lo.y + (cy + r + 1) as f64 * c - p.y);
        }
        let bound = (bound - 1e-9 * c).max(0.0);
        bound * bound
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::streams::stream;
    use rand::Rng;

    fn centres(method: NearestMethod, points: &[Vec2], n: usize) -> Vec<Vec2> {
        let mut k = NearestKernel::new(method);
        k.prepare(points, n);
        (0..points.len())
            .map(|i| k.local_centre(points, i))
            .collect()
    }

    fn bits(v: &[Vec2]) -> Vec<(u64, u64)> {
        v.iter().map(|p| (p.x.to_bits(), p.y.to_bits())).collect()
    }

    /// A random flock: uniform over a square, clumped in a few tight groups, or on a
    /// coarse lattice (many exactly equal distances, so ties decide the sets).
    fn flock(seed: u64, agents: usize) -> Vec<Vec2> {
        let mut rng = stream(seed);
        let shape = seed % 3;
        let groups: Vec<Vec2> = (0..3)
            .map(|_| Vec2::new(rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)))
            .collect();
        (0..agents)
            .map(|_| match shape {
                0 => Vec2::new(rng.random_range(0.0..150.0), rng.random_range(0.0..150.0)),
                1 => {
                    groups[rng.random_range(0..3)]
                        + Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0))
                }
                _ => Vec2::new(
                    f64::from(rng.random_range(0..6u8)),
                    f64::from(rng.random_range(0..6u8)),
                ),
            })
            .collect()
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
        /// Grid, selection and the automatic choice give the reference's neighbours on
        /// random flocks (ties included), to the bit for n < N − 1.
        #[test]
        fn every_method_matches_the_full_sort(
            seed in 0u64..1_000_000,
            agents in 2usize..300,
            share in 0.0f64..1.0,
        ) {
            let points = flock(seed, agents);
            let n = 1 + ((agents - 2) as f64 * share) as usize;
            let reference: Vec<Vec2> =
                (0..agents).map(|i| brute_force_local_centre(&points, i, n)).collect();
            for method in [NearestMethod::Grid, NearestMethod::Selection, NearestMethod::Auto] {
                let got = centres(method, &points, n);
                if n + 1 < agents {
                    proptest::prop_assert_eq!(bits(&got), bits(&reference), "{:?}, n = {}", method, n);
                } else {
                    for (a, b) in got.iter().zip(&reference) {
                        proptest::prop_assert!((*a - *b).norm() < 1e-9, "{method:?}: {a:?} vs {b:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn the_grid_finds_the_reference_sets_for_small_n_in_large_flocks() {
        for seed in 0..12 {
            let points = flock(seed, 700);
            for n in [1, 3, 10, 40] {
                let grid = centres(NearestMethod::Grid, &points, n);
                let reference: Vec<Vec2> = (0..points.len())
                    .map(|i| brute_force_local_centre(&points, i, n))
                    .collect();
                assert_eq!(bits(&grid), bits(&reference), "seed {seed}, n = {n}");
            }
        }
    }

    #[test]
    fn ties_go_to_the_lower_index() {
        // Agent 0 at the origin, four others at distance 1: the two nearest are 1 and 2.
        let points = [
            Vec2::ZERO,
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(-1.0, 0.0),
            Vec2::new(0.0, -1.0),
        ];
        assert_eq!(brute_force_nearest(&points, 0, 2), vec![1, 2]);
        for method in [NearestMethod::Grid, NearestMethod::Selection] {
            assert_eq!(centres(method, &points, 2)[0], Vec2::new(0.5, 0.5));
        }
    }

    #[test]
    fn n_is_everyone_else_at_n_minus_one() {
        let points = flock(7, 50);
        let all = centres(NearestMethod::Auto, &points, 49);
        for (i, c) in all.iter().enumerate() {
            assert_eq!(brute_force_nearest(&points, i, 49).len(), 49);
            assert!((*c - brute_force_local_centre(&points, i, 49)).norm() < 1e-9);
        }
        let coincident = vec![Vec2::new(3.0, 4.0); 80];
        for method in [NearestMethod::Grid, NearestMethod::Selection] {
            assert!(centres(method, &coincident, 5)
                .iter()
                .all(|c| *c == Vec2::new(3.0, 4.0)));
        }
    }
}
