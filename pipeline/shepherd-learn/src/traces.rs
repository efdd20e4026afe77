//! Linear functions of binary features with eligibility traces (Sutton & Barto §12.2) at
//! O(active features) per step, exactly.
//!
//! For binary features the update `z ← γλ z + ∇; w ← w + αδ z` can be deferred: write
//! `z = s · ẑ` with a running scale `s` (the product of the decays), and keep
//! `D = Σ_t α_t δ_t s_t`, the sum of every step size times the scale it was taken at. Then
//! each weight is `w_i = ŵ_i + ẑ_i · (D − D_i)`, where `D_i` is the value of `D` when `w_i`
//! was last brought up to date, because `ẑ_i` only changes when feature i is active. A
//! step touches only the active features; when `s` grows small the pending updates of every
//! touched feature are folded in and the scale restarts at 1, so no value ever becomes
//! tiny or huge. Accumulating and replacing traces (Singh & Sutton 1996) are both exact.

use ndarray::Array2;
use serde::{Deserialize, Serialize};

/// How an active feature's trace is refreshed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TraceKind {
    /// `z ← γλ z + ∇`.
    #[default]
    Accumulating,
    /// `z_i ← ∇_i` for the active features, `z ← γλ z` elsewhere.
    Replacing,
}

/// Below this scale the pending updates are folded in and the scale restarts at 1.
const FOLD_SCALE: f64 = 1e-3;

/// The weights `w[i, c]` of a linear function with `channels` outputs (1 for a critic, 2 for
/// a 2-D Gaussian mean, k for a k-action softmax) and their eligibility traces.
#[derive(Debug, Clone, PartialEq)]
pub struct TracedWeights {
    kind: TraceKind,
    /// Traces whose every channel is below this after a fold are dropped (0 keeps all).
    cutoff: f64,
    channels: usize,
    /// Per feature i, side by side so a step touches one cache line per feature:
    /// `[ŵ_i0 … ŵ_i(C−1), ẑ_i0 … ẑ_i(C−1), D_i]`, where ŵ are the weights as of D_i (the
    /// value of `sum` when they were last brought up to date) and ẑ the traces over `scale`.
    rows: Vec<f64>,
    scale: f64,
    /// D = Σ step · scale, since the last fold.
    sum: f64,
    live: Vec<usize>,
    is_live: Vec<bool>,
}

impl TracedWeights {
    /// Zero weights and traces.
    pub fn new(features: usize, channels: usize, kind: TraceKind, cutoff: f64) -> Self {
        TracedWeights {
            kind,
            cutoff,
            channels,
            rows: vec![0.0; features * (2 * channels + 1)],
            scale: 1.0,
            sum: 0.0,
            live: Vec::new(),
            is_live: vec![false; features],
        }
    }

    pub fn features(&self) -> usize {
        self.is_live.len()
    }

    pub fn channels(&self) -> usize {
        self.channels
    }

    #[inline]
    fn row(&self, i: usize) -> &[f64] {
        let stride = 2 * self.channels + 1;
        &self.rows[i * stride..(i + 1) * stride]
    }

    #[inline]
    fn row_mut(&mut self, i: usize) -> &mut [f64] {
        let stride = 2 * self.channels + 1;
        &mut self.rows[i * stride..(i + 1) * stride]
    }

    /// `w[i, c]`, up to date.
    #[inline]
    pub fn weight(&self, i: usize, c: usize) -> f64 {
        let (ch, row) = (self.channels, self.row(i));
        row[c] + row[ch + c] * (self.sum - row[2 * ch])
    }

    /// `Σ_{i active} w[i, c]` for every channel c, into `out`: the linear function at binary φ.
    #[inline]
    pub fn dot(&self, active: &[usize], out: &mut [f64]) {
        // The common channel counts get loops the compiler unrolls.
        match self.channels {
            1 => self.dot_n::<1>(active, out),
            2 => self.dot_n::<2>(active, out),
            _ => self.dot_n::<0>(active, out),
        }
    }

    /// [`TracedWeights::dot`] with `C` channels (0: any number).
    #[inline(always)]
    fn dot_n<const C: usize>(&self, active: &[usize], out: &mut [f64]) {
        let ch = if C == 0 { self.channels } else { C };
        let stride = 2 * ch + 1;
        out.fill(0.0);
        for &i in active {
            let row = &self.rows[i * stride..(i + 1) * stride];
            let pending = self.sum - row[2 * ch];
            for (c, o) in out.iter_mut().enumerate().take(ch) {
                *o += row[c] + row[ch + c] * pending;
            }
        }
    }

    /// Brings ŵ of a row up to date (D_i ← D), so its ẑ may change.
    #[inline]
    fn settle(row: &mut [f64], channels: usize, sum: f64) {
        let pending = sum - row[2 * channels];
        for c in 0..channels {
            row[c] += row[channels + c] * pending;
        }
        row[2 * channels] = sum;
    }

    /// `z ← decay · z + ∇`, where the gradient is `coefficient[c]` on every active binary
    /// feature and 0 elsewhere (the gradient of a linear function of binary features).
    pub fn decay_and_add(&mut self, decay: f64, active: &[usize], coefficient: &[f64]) {
        debug_assert_eq!(coefficient.len(), self.channels);
        if self.scale * decay < FOLD_SCALE {
            self.fold(decay);
        } else {
            self.scale *= decay;
        }
        match self.channels {
            1 => self.add_n::<1>(active, coefficient),
            2 => self.add_n::<2>(active, coefficient),
            _ => self.add_n::<0>(active, coefficient),
        }
    }

    /// `z_i ← z_i + ∇_i` (or `∇_i`) on the active rows, with `C` channels (0: any number).
    #[inline(always)]
    fn add_n<const C: usize>(&mut self, active: &[usize], coefficient: &[f64]) {
        let ch = if C == 0 { self.channels } else { C };
        let stride = 2 * ch + 1;
        let (inv_scale, sum, kind) = (1.0 / self.scale, self.sum, self.kind);
        for &i in active {
            if !self.is_live[i] {
                self.is_live[i] = true;
                self.live.push(i);
            }
            let row = &mut self.rows[i * stride..(i + 1) * stride];
            let pending = sum - row[2 * ch];
            for c in 0..ch {
                row[c] += row[ch + c] * pending;
                let g = coefficient[c] * inv_scale;
                row[ch + c] = match kind {
                    TraceKind::Accumulating => row[ch + c] + g,
                    TraceKind::Replacing => g,
                };
            }
            row[2 * ch] = sum;
        }
    }

    /// `w ← w + step · z`.
    #[inline]
    pub fn apply(&mut self, step: f64) {
        self.sum += step * self.scale;
    }

    /// Folds every pending update into ŵ, makes ẑ the true traces times `decay`, restarts
    /// the scale at 1 and drops the traces below the cutoff. Only live features are visited:
    /// every other trace is 0, so its D_i does not matter.
    fn fold(&mut self, decay: f64) {
        let (factor, cutoff, ch, sum) = (self.scale * decay, self.cutoff, self.channels, self.sum);
        let stride = 2 * ch + 1;
        let (rows, is_live) = (&mut self.rows, &mut self.is_live);
        self.live.retain(|&i| {
            let row = &mut rows[i * stride..(i + 1) * stride];
            Self::settle(row, ch, sum);
            let mut keep = false;
            for z in &mut row[ch..2 * ch] {
                *z *= factor;
                keep |= z.abs() > cutoff;
            }
            row[2 * ch] = 0.0;
            if !keep {
                row[ch..2 * ch].fill(0.0);
                is_live[i] = false;
            }
            keep
        });
        self.scale = 1.0;
        self.sum = 0.0;
    }

    /// Zero traces (the start of an episode); the weights keep every update so far.
    pub fn clear_traces(&mut self) {
        let (ch, sum) = (self.channels, self.sum);
        let live = std::mem::take(&mut self.live);
        for &i in &live {
            let row = self.row_mut(i);
            Self::settle(row, ch, sum);
            row[ch..].fill(0.0);
            self.is_live[i] = false;
        }
        self.live = live;
        self.live.clear();
        self.scale = 1.0;
        self.sum = 0.0;
    }

    /// Number of features with a live trace (for tests and benchmarks).
    pub fn live(&self) -> usize {
        self.live.len()
    }

    /// The up-to-date weights as a `[features, channels]` array.
    pub fn to_array(&self) -> Array2<f64> {
        Array2::from_shape_fn((self.features(), self.channels), |(i, c)| self.weight(i, c))
    }

    /// Replaces the weights (traces cleared), e.g. to continue from a saved policy.
    pub fn set_weights(&mut self, weights: &Array2<f64>) {
        assert_eq!(weights.dim(), (self.features(), self.channels));
        self.clear_traces();
        for ((i, c), &v) in weights.indexed_iter() {
            self.row_mut(i)[c] = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;
    use shepherd_sim::streams::stream;

    /// The textbook dense update, for comparison.
    struct Dense {
        w: Vec<f64>,
        z: Vec<f64>,
        kind: TraceKind,
    }

    impl Dense {
        fn step(&mut self, decay: f64, active: &[usize], g: &[f64], alpha_delta: f64) {
            let ch = g.len();
            for v in &mut self.z {
                *v *= decay;
            }
            for &i in active {
                for (c, &g) in g.iter().enumerate() {
                    match self.kind {
                        TraceKind::Accumulating => self.z[i * ch + c] += g,
                        TraceKind::Replacing => self.z[i * ch + c] = g,
                    }
                }
            }
            for (w, z) in self.w.iter_mut().zip(&self.z) {
                *w += alpha_delta * z;
            }
        }
    }

    #[test]
    fn lazy_traces_equal_the_dense_update() {
        let mut rng = stream(9);
        for kind in [TraceKind::Accumulating, TraceKind::Replacing] {
            for decay in [0.0, 0.5, 0.9, 0.98] {
                let (n, ch) = (12, 2);
                let mut lazy = TracedWeights::new(n, ch, kind, 0.0);
                let mut dense = Dense {
                    w: vec![0.0; n * ch],
                    z: vec![0.0; n * ch],
                    kind,
                };
                for t in 0..600 {
                    if t % 250 == 0 {
                        lazy.clear_traces();
                        dense.z.iter_mut().for_each(|v| *v = 0.0);
                    }
                    let a = rng.random_range(0..n - 3);
                    let active = [a, a + 1, a + 3];
                    let g = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
                    let ad = rng.random_range(-0.1..0.1);
                    lazy.decay_and_add(decay, &active, &g);
                    lazy.apply(ad);
                    dense.step(decay, &active, &g, ad);
                    for i in 0..n {
                        for c in 0..ch {
                            let (x, y) = (lazy.weight(i, c), dense.w[i * ch + c]);
                            assert!(
                                (x - y).abs() < 1e-9 * (1.0 + y.abs()),
                                "{kind:?} decay {decay} t {t} w[{i},{c}]: {x} vs {y}"
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn accumulating_and_replacing_differ_on_revisits() {
        for (kind, expected) in [
            (TraceKind::Accumulating, 0.5 * 2.0 + 2.0),
            (TraceKind::Replacing, 2.0),
        ] {
            let mut t = TracedWeights::new(4, 1, kind, 0.0);
            t.decay_and_add(0.5, &[1, 2], &[2.0]);
            t.decay_and_add(0.5, &[1], &[2.0]);
            t.apply(1.0);
            let w: Vec<f64> = (0..4).map(|i| t.weight(i, 0)).collect();
            assert_eq!(w, vec![0.0, expected, 1.0, 0.0]);
        }
    }

    #[test]
    fn small_traces_are_dropped_at_folds_and_clear_resets() {
        let mut t = TracedWeights::new(3, 1, TraceKind::Accumulating, 0.01);
        t.decay_and_add(0.5, &[0], &[1.0]);
        for _ in 0..12 {
            t.decay_and_add(0.5, &[2], &[1.0]);
        }
        // 0.5¹² < 0.01: feature 0's trace went at the last fold; feature 2 stays.
        assert_eq!(t.live(), 1);
        t.clear_traces();
        assert_eq!(t.live(), 0);
        t.apply(1.0);
        assert!((0..3).all(|i| t.weight(i, 0) == 0.0));
    }
}
