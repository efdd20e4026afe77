//! Pairs of points closer than a radius: a uniform-grid kernel for large swarms and a
//! brute-force kernel for small ones (faster below [`BRUTE_FORCE_MAX`] points, measured by
//! `cargo run --release -p shepherd-bench -- sim`).
//!
//! Every consumer (the sheep forces of Eq. 2, the clusters of docs/model.md §3, the neighbour counts
//! of Eq. 5) is written over unordered pairs, so each pair is visited once. No crate offers
//! a reusable, allocation-free fixed-radius pair iterator over a bounding-box grid, hence
//! this small hand-written one; it is checked against brute force in the tests below.

use crate::geometry::Vec2;
use crate::sheep::{flagged_pairs, unpair, LANES};
use crate::simd::SupportedSimd;
use std::ops::Range;

/// Up to this many points, testing every pair is cheaper than building the grid (measured
/// on compact and scattered flocks with `shepherd-bench sim`).
pub const BRUTE_FORCE_MAX: usize = 96;

/// A reusable uniform grid over the bounding box of a point set (cells at least `radius`
/// wide, so every pair closer than `radius` lies in the same or an adjacent cell). Points
/// are kept sorted by cell in structure-of-arrays form, so kernels can sweep a cell as
/// contiguous slices.
#[derive(Debug, Default, Clone)]
pub struct NeighbourGrid {
    cell_of: Vec<u32>,
    starts: Vec<u32>,
    fill: Vec<u32>,
    /// Point index at each sorted slot.
    pub order: Vec<u32>,
    /// x of each sorted slot.
    pub xs: Vec<f64>,
    /// y of each sorted slot.
    pub ys: Vec<f64>,
    cols: usize,
    rows: usize,
    flagged: Flagged,
}

/// The small flocks' search: every pair's close flag in vector registers (the Eq. 2
/// kernel's [`flagged_pairs`]), then the flagged pairs in (i, j) order. The scalar test
/// of every pair branched on the distance, and it was most of a step of Strömbom et al.
/// (2014)'s agents at N = 50 (docs/performance.md).
#[derive(Debug, Default, Clone)]
struct Flagged {
    simd: Option<SupportedSimd>,
    xs: Vec<f64>,
    ys: Vec<f64>,
    words: Vec<u64>,
    pairs: Vec<u64>,
}

impl Flagged {
    /// The pairs `(i, j)`, `i < j`, of `points` closer than √`r2`, by `i`, then by `j`:
    /// the first entries of `self.pairs`, how many returned.
    fn pairs_of(&mut self, points: &[Vec2], r2: f64) -> usize {
        let n = points.len();
        let padding = n.div_ceil(LANES) * LANES - n;
        self.xs.clear();
        self.ys.clear();
        self.xs.extend(points.iter().map(|p| p.x));
        self.ys.extend(points.iter().map(|p| p.y));
        self.xs.extend(std::iter::repeat_n(f64::NAN, padding));
        self.ys.extend(std::iter::repeat_n(f64::NAN, padding));
        let simd = *self.simd.get_or_insert_with(SupportedSimd::selected);
        flagged_pairs(
            simd,
            (&self.xs, &self.ys),
            n,
            r2,
            &mut self.words,
            &mut self.pairs,
            0,
        )
    }
}

impl NeighbourGrid {
    pub fn new() -> Self {
        NeighbourGrid::default()
    }

    /// Calls `visit(i, j, P_j − P_i, ‖P_j − P_i‖²)` once for every unordered pair `i ≠ j`
    /// with `‖P_i − P_j‖ < radius` (the pair's orientation is unspecified), in an order
    /// fixed by the points: up to [`BRUTE_FORCE_MAX`] points by `i`, then `j`, as
    /// [`for_each_pair_brute_force`] visits them; above it block after block of the grid.
    pub fn for_each_pair_within(
        &mut self,
        points: &[Vec2],
        radius: f64,
        mut visit: impl FnMut(usize, usize, Vec2, f64),
    ) {
        let n = points.len();
        if radius <= 0.0 || n < 2 {
            for_each_pair_brute_force(points, radius, visit);
            return;
        }
        let r2 = radius * radius;
        if n <= BRUTE_FORCE_MAX {
            let found = self.flagged.pairs_of(points, r2);
            for &p in &self.flagged.pairs[..found] {
                let (i, j) = unpair(p);
                let d = points[j] - points[i];
                visit(i, j, d, d.norm_squared());
            }
            return;
        }
        self.build(points, radius);
        let (xs, ys, order) = (&self.xs, &self.ys, &self.order);
        self.for_each_block(|a, b| {
            let same = a == b;
            for s in a.clone() {
                let from = if same { s + 1 } else { b.start };
                for t in from..b.end {
                    let d = Vec2::new(xs[t] - xs[s], ys[t] - ys[s]);
                    let d2 = d.norm_squared();
                    if d2 < r2 {
                        visit(order[s] as usize, order[t] as usize, d, d2);
                    }
                }
            }
        });
    }

    /// Calls `visit(A, B)` with the sorted-slot ranges of every non-empty cell paired with
    /// itself (`A == B`) and with each non-empty neighbour cell once (half stencil: E, NW,
    /// N, NE). Every pair closer than the build radius lies in exactly one visited block.
    pub fn for_each_block(&self, mut visit: impl FnMut(Range<usize>, Range<usize>)) {
        let (cols, rows) = (self.cols, self.rows);
        const FORWARD: [(isize, isize); 4] = [(1, 0), (-1, 1), (0, 1), (1, 1)];
        let range = |cell: usize| self.starts[cell] as usize..self.starts[cell + 1] as usize;
        for cy in 0..rows {
            for cx in 0..cols {
                let a = range(cy * cols + cx);
                if a.is_empty() {
                    continue;
                }
                visit(a.clone(), a.clone());
                for (dx, dy) in FORWARD {
                    let (nx, ny) = (cx as isize + dx, cy as isize + dy);
                    if nx < 0 || nx >= cols as isize || ny >= rows as isize {
                        continue;
                    }
                    let b = range(ny as usize * cols + nx as usize);
                    if !b.is_empty() {
                        visit(a.clone(), b);
                    }
                }
            }
        }
    }

    /// The sorted-slot range of every non-empty cell, in slot order. The slots of a cell
    /// share their [`Self::stencil_rows`].
    pub fn cells(&self) -> impl Iterator<Item = Range<usize>> + '_ {
        self.starts
            .windows(2)
            .map(|w| w[0] as usize..w[1] as usize)
            .filter(|cell| !cell.is_empty())
    }

    /// The sorted-slot ranges of the 3 × 3 cells around the cell of `slot`, one range per
    /// grid row (the cells of a grid row are consecutive in slot order), bottom to top;
    /// rows outside the grid are empty. Every point closer than the build radius to the
    /// slot's point lies in one of them, and so does the point itself.
    pub fn stencil_rows(&self, slot: usize) -> [Range<usize>; 3] {
        let cell = self.cell_of[self.order[slot] as usize] as usize;
        let (cx, cy) = (cell % self.cols, cell / self.cols);
        let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(self.cols - 1));
        std::array::from_fn(|k| match (cy + k).checked_sub(1) {
            Some(y) if y < self.rows => {
                self.starts[y * self.cols + x0] as usize
                    ..self.starts[y * self.cols + x1 + 1] as usize
            }
            _ => 0..0,
        })
    }

    /// Counting sort of the points into cells over their bounding box. The cell size is
    /// `radius`, enlarged when needed so the grid never has more than about 2N cells
    /// (a sparse swarm in a huge field must not cost memory proportional to the field).
    pub fn build(&mut self, points: &[Vec2], radius: f64) {
        let n = points.len();
        let (mut lo, mut hi) = (points[0], points[0]);
        for p in points {
            lo.x = lo.x.min(p.x);
            lo.y = lo.y.min(p.y);
            hi.x = hi.x.max(p.x);
            hi.y = hi.y.max(p.y);
        }
        let (w, h) = (hi.x - lo.x, hi.y - lo.y);
        let max_cells = (2 * n).max(16) as f64;
        let cell = radius.max(((w * h) / max_cells).sqrt());
        self.cols = (w / cell) as usize + 1;
        self.rows = (h / cell) as usize + 1;
        let cells = self.cols * self.rows;
        let inv = 1.0 / cell;

        self.cell_of.clear();
        self.cell_of.extend(points.iter().map(|p| {
            let cx = (((p.x - lo.x) * inv) as usize).min(self.cols - 1);
            let cy = (((p.y - lo.y) * inv) as usize).min(self.rows - 1);
            (cy * self.cols + cx) as u32
        }));
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        for &c in &self.cell_of {
            self.starts[c as usize + 1] += 1;
        }
        for c in 0..cells {
            self.starts[c + 1] += self.starts[c];
        }
        self.order.clear();
        self.order.resize(n, 0);
        self.xs.clear();
        self.xs.resize(n, 0.0);
        self.ys.clear();
        self.ys.resize(n, 0.0);
        // Fill each cell from its start, keeping ascending point index within a cell.
        self.fill.clear();
        self.fill.extend_from_slice(&self.starts[..cells]);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = self.fill[c as usize] as usize;
            self.fill[c as usize] += 1;
            self.order[slot] = i as u32;
            self.xs[slot] = points[i].x;
            self.ys[slot] = points[i].y;
        }
    }
}

/// The reference kernel: every pair `i < j`, visited as `(i, j, P_j − P_i, d²)`.
pub fn for_each_pair_brute_force(
    points: &[Vec2],
    radius: f64,
    mut visit: impl FnMut(usize, usize, Vec2, f64),
) {
    let r2 = radius * radius;
    for (i, &pi) in points.iter().enumerate() {
        for (j, &pj) in points.iter().enumerate().skip(i + 1) {
            let d = pj - pi;
            let d2 = d.norm_squared();
            if d2 < r2 {
                visit(i, j, d, d2);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn pairs(mut v: Vec<(usize, usize)>) -> Vec<(usize, usize)> {
        for p in v.iter_mut() {
            if p.0 > p.1 {
                *p = (p.1, p.0);
            }
        }
        v.sort_unstable();
        v
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        #[test]
        fn grid_finds_exactly_the_brute_force_pairs(
            pts in prop::collection::vec((0.0f64..120.0, 0.0f64..120.0), 97..400),
            radius in 0.1f64..20.0,
            clump in any::<bool>(),
        ) {
            // Half the cases squeeze the points into a small corner to get dense cells.
            let scale = if clump { 0.05 } else { 1.0 };
            let points: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(x * scale, y * scale)).collect();
            let mut brute = Vec::new();
            for_each_pair_brute_force(&points, radius, |i, j, _, _| brute.push((i, j)));
            let mut grid = Vec::new();
            let mut g = NeighbourGrid::new();
            g.for_each_pair_within(&points, radius, |i, j, d, d2| {
                assert!((points[j] - points[i] - d).norm() < 1e-12);
                assert!((d.norm_squared() - d2).abs() < 1e-9);
                grid.push((i, j));
            });
            prop_assert_eq!(pairs(brute), pairs(grid));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(100))]
        #[test]
        fn the_stencil_rows_hold_every_point_within_the_radius(
            pts in prop::collection::vec((0.0f64..60.0, 0.0f64..60.0), 1..300),
            radius in 0.5f64..15.0,
        ) {
            let points: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
            let mut g = NeighbourGrid::new();
            g.build(&points, radius);
            for slot in 0..points.len() {
                let i = g.order[slot] as usize;
                let rows = g.stencil_rows(slot);
                let held = |j: usize| rows.iter().any(|r| r.clone().any(|t| g.order[t] as usize == j));
                prop_assert!(held(i));
                for (j, q) in points.iter().enumerate() {
                    if points[i].distance_squared(*q) < radius * radius {
                        prop_assert!(held(j), "slot {} misses point {}", slot, j);
                    }
                }
            }
        }
    }

    type Visit = (usize, usize, u64, u64, u64);

    /// Every visit `(i, j, d, d²)` of a search, in order, as bits.
    fn visits(search: impl FnOnce(&mut dyn FnMut(usize, usize, Vec2, f64))) -> Vec<Visit> {
        let mut seen = Vec::new();
        search(&mut |i, j, d: Vec2, d2: f64| {
            seen.push((i, j, d.x.to_bits(), d.y.to_bits(), d2.to_bits()))
        });
        seen
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// A small flock's flagged search visits exactly the pairs the test of every pair
        /// visits, in the same order with the same orientation: the order decides the bits
        /// of every sum over the pairs.
        #[test]
        fn small_flocks_visit_the_brute_force_pairs_in_its_order(
            pts in prop::collection::vec((0.0f64..120.0, 0.0f64..120.0), 0..=BRUTE_FORCE_MAX),
            radius in 0.1f64..20.0,
            clump in 0u8..3,
        ) {
            // Some flocks squeezed into a corner with a few strays, some on a lattice
            // (exact ties at the radius).
            let points: Vec<Vec2> = pts.iter().enumerate().map(|(k, &(x, y))| match clump {
                0 => Vec2::new(x, y),
                1 if k % 10 != 0 => Vec2::new(x * 0.05, y * 0.05),
                1 => Vec2::new(x, y),
                _ => Vec2::new((x / 10.0).floor(), (y / 10.0).floor()),
            }).collect();
            let mut grid = NeighbourGrid::new();
            let got = visits(|v| grid.for_each_pair_within(&points, radius, v));
            let want = visits(|v| for_each_pair_brute_force(&points, radius, v));
            prop_assert_eq!(got, want);
        }
    }

    #[test]
    fn coincident_points_are_pairs() {
        let points = vec![Vec2::new(1.0, 1.0); 60];
        let mut count = 0;
        NeighbourGrid::new().for_each_pair_within(&points, 0.5, |_, _, _, _| count += 1);
        assert_eq!(count, 60 * 59 / 2);
    }
}
