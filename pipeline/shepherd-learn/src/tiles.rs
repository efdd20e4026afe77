//! Tile coding (Sutton & Barto §9.5.4) over a clipped box: `tilings` overlapping grids, each
//! shifted by an asymmetric fraction of a tile (displacements 1, 3, 5, … per dimension, as
//! Miller & Glanz recommend), so a state activates exactly one tile per tiling. One tiling
//! is the tabular case. Features are binary and given as active indices, so a linear
//! function costs O(tilings) to evaluate and update.

use serde::{Deserialize, Serialize};
use std::fmt;

/// The most dimensions a tile coder takes (tile coding is for low-dimensional states).
pub const MAX_DIMS: usize = 8;

/// The layout of a tile coder. Part of a policy's feature layout: a policy is only ever
/// loaded against the same layout it was trained with.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TileCoding {
    /// Number of overlapping tilings; 1 is a plain grid (tabular).
    pub tilings: usize,
    /// Tiles per dimension, per tiling.
    pub tiles: Vec<usize>,
    /// `[low, high]` per dimension; inputs outside are clipped to the range.
    pub ranges: Vec<[f64; 2]>,
}

/// Why a [`TileCoding`] cannot be built.
#[derive(Debug, Clone, PartialEq)]
pub struct TileCodingError(pub String);

impl fmt::Display for TileCodingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid tile coding: {}", self.0)
    }
}

impl std::error::Error for TileCodingError {}

impl TileCoding {
    pub fn validate(&self) -> Result<(), TileCodingError> {
        let fail = |m: String| Err(TileCodingError(m));
        if self.tilings == 0 {
            return fail("tilings must be at least 1".into());
        }
        if self.tiles.is_empty() || self.tiles.len() != self.ranges.len() {
            return fail(format!(
                "{} tile counts for {} ranges (one of each per dimension, at least one dimension)",
                self.tiles.len(),
                self.ranges.len()
            ));
        }
        if let Some(j) = self.tiles.iter().position(|&t| t == 0) {
            return fail(format!("dimension {j} has 0 tiles"));
        }
        if let Some(j) = self
            .ranges
            .iter()
            .position(|[lo, hi]| !(lo.is_finite() && hi.is_finite() && lo < hi))
        {
            return fail(format!(
                "dimension {j} has range {:?}, which is not finite and increasing",
                self.ranges[j]
            ));
        }
        if self.tiles.len() > MAX_DIMS {
            return fail(format!(
                "{} dimensions; at most {MAX_DIMS} are supported",
                self.tiles.len()
            ));
        }
        let per_tiling =
            (0..self.tiles.len()).try_fold(1usize, |n, j| n.checked_mul(self.cells(j)));
        match per_tiling.and_then(|n| n.checked_mul(self.tilings)) {
            Some(n) if n <= u32::MAX as usize => {}
            _ => return fail("too many features (more than 2³²)".into()),
        }
        Ok(())
    }

    /// Grid cells per dimension in one tiling: one more than `tiles` when tilings are
    /// shifted, so the shifted grids still cover the whole range.
    fn cells(&self, j: usize) -> usize {
        self.tiles[j] + usize::from(self.tilings > 1)
    }

    /// Features per tiling.
    pub fn features_per_tiling(&self) -> usize {
        (0..self.tiles.len()).map(|j| self.cells(j)).product()
    }

    /// The length of the feature vector.
    pub fn features(&self) -> usize {
        self.tilings * self.features_per_tiling()
    }
}

/// A built tile coder: precomputed widths, strides and per-tiling offsets.
#[derive(Debug, Clone, PartialEq)]
pub struct TileCoder {
    layout: TileCoding,
    /// Per dimension: low end, 1 / tile width, number of cells, stride.
    dims: Vec<Dim>,
    /// `offsets[k * dims + j]`: tiling k's shift along dimension j, in 1/tilings of a tile.
    offsets: Vec<usize>,
    per_tiling: usize,
    /// log₂ tilings when it is a power of two (the usual case): the division by `tilings`
    /// of [`TileCoder::push_active`] is then a shift.
    tilings_log2: Option<u32>,
}

#[derive(Debug, Clone, PartialEq)]
struct Dim {
    low: f64,
    high: f64,
    inv_width: f64,
    last_cell: usize,
    stride: usize,
}

impl TileCoder {
    pub fn new(layout: TileCoding) -> Result<Self, TileCodingError> {
        layout.validate()?;
        let n = layout.tiles.len();
        let mut stride = 1;
        let mut dims = Vec::with_capacity(n);
        for j in 0..n {
            let [low, high] = layout.ranges[j];
            dims.push(Dim {
                low,
                high,
                inv_width: layout.tiles[j] as f64 / (high - low),
                last_cell: layout.cells(j) - 1,
                stride,
            });
            stride *= layout.cells(j);
        }
        let t = layout.tilings;
        let offsets = (0..t)
            .flat_map(|k| (0..n).map(move |j| (k * (2 * j + 1)) % t))
            .collect();
        Ok(TileCoder {
            per_tiling: layout.features_per_tiling(),
            tilings_log2: t.is_power_of_two().then(|| t.trailing_zeros()),
            layout,
            dims,
            offsets,
        })
    }

    pub fn layout(&self) -> &TileCoding {
        &self.layout
    }

    pub fn tilings(&self) -> usize {
        self.layout.tilings
    }

    pub fn features(&self) -> usize {
        self.per_tiling * self.layout.tilings
    }

    /// Appends the `tilings` active feature indices of `x` (clipped into the ranges) to
    /// `active`, each shifted by `base` so several coders can share one feature vector.
    ///
    /// Tiling k's cell along dimension j is `⌊u + m/t⌋` for the input `u` in tile widths, t
    /// tilings and the shift m = k(2j + 1) mod t; it is computed as `(⌊u·t⌋ + m) div t`, the
    /// same integer, with one float-to-integer conversion per dimension instead of one per
    /// tiling (and exact: u·t is a power-of-two scaling). `reference_active` in the tests
    /// is the formula as written.
    #[inline]
    pub fn push_active(&self, x: &[f64], base: usize, active: &mut Vec<usize>) {
        match self.tilings_log2 {
            Some(shift) => self.push_active_with(x, base, active, |q| q >> shift),
            None => {
                let t = self.layout.tilings;
                self.push_active_with(x, base, active, |q| q / t)
            }
        }
    }

    #[inline(always)]
    fn push_active_with(
        &self,
        x: &[f64],
        base: usize,
        active: &mut Vec<usize>,
        div_tilings: impl Fn(usize) -> usize,
    ) {
        debug_assert_eq!(x.len(), self.dims.len());
        debug_assert!(self.dims.len() <= MAX_DIMS);
        let n = self.dims.len();
        let t = self.layout.tilings as f64;
        // Each input in 1/t tile widths from the low end, clipped; NaN clips to the low
        // end, so a broken input still gets a valid feature.
        let mut q = [0usize; MAX_DIMS];
        for (j, dim) in self.dims.iter().enumerate() {
            let v = if x[j] >= dim.low {
                x[j].min(dim.high)
            } else {
                dim.low
            };
            q[j] = ((v - dim.low) * dim.inv_width * t) as usize;
        }
        active.reserve(self.layout.tilings);
        for (k, offsets) in self.offsets.chunks_exact(n).enumerate() {
            let mut index = base + k * self.per_tiling;
            for (j, dim) in self.dims.iter().enumerate() {
                let cell = div_tilings(q[j] + offsets[j]);
                index += cell.min(dim.last_cell) * dim.stride;
            }
            active.push(index);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;
    use shepherd_sim::streams::stream;

    fn coder(tilings: usize) -> TileCoder {
        TileCoder::new(TileCoding {
            tilings,
            tiles: vec![10, 4, 7],
            ranges: vec![[0.0, 1.0], [-2.0, 2.0], [0.0, std::f64::consts::PI]],
        })
        .unwrap()
    }

    #[test]
    fn activates_exactly_one_feature_per_tiling_all_in_range() {
        let mut rng = stream(1);
        for tilings in [1, 4, 8] {
            let c = coder(tilings);
            let per = c.features() / tilings;
            for _ in 0..2000 {
                // Well outside the ranges too, to exercise the clipping.
                let x: Vec<f64> = (0..3).map(|_| rng.random_range(-5.0..5.0)).collect();
                let mut active = Vec::new();
                c.push_active(&x, 0, &mut active);
                assert_eq!(active.len(), tilings);
                for (k, &i) in active.iter().enumerate() {
                    assert!(i < c.features());
                    assert_eq!(i / per, k, "feature {i} outside tiling {k}");
                }
            }
        }
    }

    /// Tile coding as the module docs describe it, one tiling at a time.
    fn reference_active(layout: &TileCoding, x: &[f64]) -> Vec<usize> {
        let t = layout.tilings;
        let cells: Vec<usize> = (0..x.len()).map(|j| layout.cells(j)).collect();
        (0..t)
            .map(|k| {
                let (mut index, mut stride) = (k * layout.features_per_tiling(), 1);
                for (j, &v) in x.iter().enumerate() {
                    let [lo, hi] = layout.ranges[j];
                    let v = if v >= lo { v.min(hi) } else { lo };
                    let u = (v - lo) / (hi - lo) * layout.tiles[j] as f64;
                    let shift = ((k * (2 * j + 1)) % t) as f64 / t as f64;
                    let cell = ((u + shift).floor() as usize).min(cells[j] - 1);
                    index += cell * stride;
                    stride *= cells[j];
                }
                index
            })
            .collect()
    }

    #[test]
    fn the_coder_matches_the_reference_formula() {
        let mut rng = stream(3);
        // Powers of two (the shift) and not (the division).
        for tilings in [1, 2, 3, 6, 8, 16] {
            let c = coder(tilings);
            for _ in 0..5000 {
                let x: Vec<f64> = (0..3).map(|_| rng.random_range(-3.0..4.0)).collect();
                let mut active = Vec::new();
                c.push_active(&x, 0, &mut active);
                assert_eq!(
                    active,
                    reference_active(c.layout(), &x),
                    "{tilings} at {x:?}"
                );
            }
        }
    }

    #[test]
    fn tabular_is_a_plain_grid() {
        let c = coder(1);
        assert_eq!(c.features(), 10 * 4 * 7);
        let mut a = Vec::new();
        c.push_active(&[0.05, -1.9, 0.1], 0, &mut a);
        c.push_active(&[1.0, 2.0, std::f64::consts::PI], 0, &mut a);
        assert_eq!(a, vec![0, 10 * 4 * 7 - 1]);
    }

    #[test]
    fn nearby_states_share_features_and_distant_ones_do_not() {
        let c = coder(8);
        let active = |x: &[f64]| {
            let mut a = Vec::new();
            c.push_active(x, 0, &mut a);
            a
        };
        let shared = |a: &[usize], b: &[usize]| a.iter().zip(b).filter(|(x, y)| x == y).count();
        let x = [0.43, 0.2, 1.0];
        let near = [0.435, 0.21, 1.01];
        let far = [0.9, -1.5, 2.9];
        assert!(shared(&active(&x), &active(&near)) >= 6);
        assert_eq!(shared(&active(&x), &active(&far)), 0);
    }

    #[test]
    fn nan_and_bad_layouts_are_handled() {
        let c = coder(4);
        let mut a = Vec::new();
        c.push_active(&[f64::NAN, 0.0, 0.0], 0, &mut a);
        assert!(a.iter().all(|&i| i < c.features()));
        let bad = TileCoding {
            tilings: 2,
            tiles: vec![3],
            ranges: vec![[1.0, 1.0]],
        };
        assert!(TileCoder::new(bad)
            .unwrap_err()
            .to_string()
            .contains("dimension 0"));
    }
}
