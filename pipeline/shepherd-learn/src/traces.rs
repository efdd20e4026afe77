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
//!
//! Each channel keeps its own scale and sum, so one table can hold functions with different
//! decays and step sizes over the same features (push training keeps the critic and the
//! actor's mean side by side: one pass over the active features updates both).

use ndarray::Array2;
use serde::{Deserialize, Serialize};

/// How an active feature's trace is refreshed.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TraceKind {
    /// `z ← γλ z + ∇`.
    #[default]
    Accumulating,
    /// `z_i ← ∇_i` for the active features, `z ← γλ z` elsewhere.
    Replacing,
}

/// Below this scale the pending updates are folded in and the scale restarts at 1. A fold
/// visits every live trace, so it is kept rare: at 1e-6 a push run folds half as often as
/// at 1e-3, and the sums `D` still keep ten of their sixteen digits.
const FOLD_SCALE: f64 = 1e-6;

/// The weights `w[i, c]` of a linear function with `channels` outputs (1 for a critic, 2 for
/// a 2-D Gaussian mean, k for a k-action softmax) and their eligibility traces.
#[derive(Debug, Clone, PartialEq)]
pub struct TracedWeights {
    kind: TraceKind,
    /// Traces whose every channel is below this after a fold are dropped (0 keeps all).
    cutoff: f64,
    channels: usize,
    /// Per feature i, side by side so a step touches one or two cache lines per feature:
    /// `[ŵ_i0 … ŵ_i(C−1), ẑ_i0 … ẑ_i(C−1), D_i0 … D_i(C−1)]`, where ŵ_ic is the weight as of
    /// D_ic (the value of `sum[c]` when it was last brought up to date) and ẑ_ic the trace
    /// over `scale[c]`.
    rows: Vec<f64>,
    /// Per channel: the product of its decays since the last fold.
    scale: Vec<f64>,
    /// Per channel: D = Σ step · scale, since the last fold.
    sum: Vec<f64>,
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
            rows: vec![0.0; features * 3 * channels],
            scale: vec![1.0; channels],
            sum: vec![0.0; channels],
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
        let stride = 3 * self.channels;
        &self.rows[i * stride..(i + 1) * stride]
    }

    /// `w[i, c]`, up to date.
    #[inline]
    pub fn weight(&self, i: usize, c: usize) -> f64 {
        let (ch, row) = (self.channels, self.row(i));
        row[c] + row[ch + c] * (self.sum[c] - row[2 * ch + c])
    }

    /// `Σ_{i active} w[i, c]` for every channel c, into `out`: the linear function at binary φ.
    #[inline]
    pub fn dot(&self, active: &[usize], out: &mut [f64]) {
        self.dot_first(active, out);
    }

    /// [`TracedWeights::dot`] of the first `out.len()` channels only.
    #[inline]
    pub fn dot_first(&self, active: &[usize], out: &mut [f64]) {
        debug_assert!(out.len() <= self.channels);
        // The common channel counts get loops the compiler unrolls.
        match (self.channels, out.len()) {
            (1, 1) => self.dot_n::<1, 1>(active, out),
            (2, 2) => self.dot_n::<2, 2>(active, out),
            (3, 2) => self.dot_n::<3, 2>(active, out),
            (3, 3) => self.dot_n::<3, 3>(active, out),
            _ => self.dot_n::<0, 0>(active, out),
        }
    }

    /// `Σ_{i active} w[i, c]` of channel c alone.
    #[inline]
    pub fn dot_channel(&self, active: &[usize], c: usize) -> f64 {
        let (ch, sum) = (self.channels, self.sum[c]);
        let stride = 3 * ch;
        let mut out = 0.0;
        for &i in active {
            let row = &self.rows[i * stride..(i + 1) * stride];
            out += row[c] + row[ch + c] * (sum - row[2 * ch + c]);
        }
        out
    }

    /// The first `K` of `C` channels (0: any number).
    #[inline(always)]
    fn dot_n<const C: usize, const K: usize>(&self, active: &[usize], out: &mut [f64]) {
        let ch = if C == 0 { self.channels } else { C };
        let k = if K == 0 { out.len() } else { K };
        let stride = 3 * ch;
        let sum = &self.sum[..k];
        out.fill(0.0);
        for &i in active {
            let row = &self.rows[i * stride..(i + 1) * stride];
            for c in 0..k {
                out[c] += row[c] + row[ch + c] * (sum[c] - row[2 * ch + c]);
            }
        }
    }

    /// `z ← decay · z + ∇`, where the gradient is `coefficient[c]` on every active binary
    /// feature and 0 elsewhere (the gradient of a linear function of binary features).
    pub fn decay_and_add(&mut self, decay: f64, active: &[usize], coefficient: &[f64]) {
        if self.channels <= MAX_SAME_DECAY {
            let decays = [decay; MAX_SAME_DECAY];
            self.decay_and_add_each(&decays[..self.channels], active, coefficient);
        } else {
            let decays = vec![decay; self.channels];
            self.decay_and_add_each(&decays, active, coefficient);
        }
    }

    /// `z_c ← decay[c] · z_c + ∇_c` per channel c, as [`TracedWeights::decay_and_add`].
    pub fn decay_and_add_each(&mut self, decay: &[f64], active: &[usize], coefficient: &[f64]) {
        debug_assert_eq!(coefficient.len(), self.channels);
        debug_assert_eq!(decay.len(), self.channels);
        if (0..self.channels).any(|c| self.scale[c] * decay[c] < FOLD_SCALE) {
            self.fold(decay);
        } else {
            for (s, d) in self.scale.iter_mut().zip(decay) {
                *s *= d;
            }
        }
        match self.channels {
            1 => self.add_n::<1>(active, coefficient),
            2 => self.add_n::<2>(active, coefficient),
            3 => self.add_n::<3>(active, coefficient),
            _ => self.add_n::<0>(active, coefficient),
        }
    }

    /// `z_i ← z_i + ∇_i` (or `∇_i`) on the active rows, with `C` channels (0: any number).
    #[inline(always)]
    fn add_n<const C: usize>(&mut self, active: &[usize], coefficient: &[f64]) {
        let ch = if C == 0 { self.channels } else { C };
        let stride = 3 * ch;
        let kind = self.kind;
        let mut g = [0.0; MAX_SAME_DECAY];
        let mut sum = [0.0; MAX_SAME_DECAY];
        let wide = ch > MAX_SAME_DECAY;
        if !wide {
            for c in 0..ch {
                g[c] = coefficient[c] * (1.0 / self.scale[c]);
                sum[c] = self.sum[c];
            }
        }
        for &i in active {
            if !self.is_live[i] {
                self.is_live[i] = true;
                self.live.push(i);
            }
            let row = &mut self.rows[i * stride..(i + 1) * stride];
            for c in 0..ch {
                let (g, sum) = if wide {
                    (coefficient[c] * (1.0 / self.scale[c]), self.sum[c])
                } else {
                    (g[c], sum[c])
                };
                row[c] += row[ch + c] * (sum - row[2 * ch + c]);
                row[ch + c] = match kind {
                    TraceKind::Accumulating => row[ch + c] + g,
                    TraceKind::Replacing => g,
                };
                row[2 * ch + c] = sum;
            }
        }
    }

    /// `w ← w + step · z`.
    #[inline]
    pub fn apply(&mut self, step: f64) {
        for (sum, scale) in self.sum.iter_mut().zip(&self.scale) {
            *sum += step * scale;
        }
    }

    /// `w_c ← w_c + step[c] · z_c` per channel c.
    #[inline]
    pub fn apply_each(&mut self, step: &[f64]) {
        debug_assert_eq!(step.len(), self.channels);
        for ((sum, scale), step) in self.sum.iter_mut().zip(&self.scale).zip(step) {
            *sum += step * scale;
        }
    }

    /// Brings ŵ of a row up to date (D_ic ← D_c), so its ẑ may change.
    #[inline]
    fn settle(row: &mut [f64], sum: &[f64]) {
        let ch = sum.len();
        for c in 0..ch {
            row[c] += row[ch + c] * (sum[c] - row[2 * ch + c]);
            row[2 * ch + c] = sum[c];
        }
    }

    /// Folds every pending update into ŵ, makes ẑ the true traces times `decay`, restarts
    /// the scales at 1 and drops the traces below the cutoff. Only live features are
    /// visited: every other trace is 0, so its D_i does not matter.
    fn fold(&mut self, decay: &[f64]) {
        let (cutoff, ch) = (self.cutoff, self.channels);
        let factor: Vec<f64> = self.scale.iter().zip(decay).map(|(s, d)| s * d).collect();
        let stride = 3 * ch;
        let (rows, is_live, sum) = (&mut self.rows, &mut self.is_live, &self.sum);
        self.live.retain(|&i| {
            let row = &mut rows[i * stride..(i + 1) * stride];
            Self::settle(row, sum);
            let mut keep = false;
            for (z, f) in row[ch..2 * ch].iter_mut().zip(&factor) {
                *z *= f;
                keep |= z.abs() > cutoff;
            }
            row[2 * ch..].fill(0.0);
            if !keep {
                row[ch..2 * ch].fill(0.0);
                is_live[i] = false;
            }
            keep
        });
        self.scale.fill(1.0);
        self.sum.fill(0.0);
    }

    /// Zero traces (the start of an episode); the weights keep every update so far.
    pub fn clear_traces(&mut self) {
        let stride = 3 * self.channels;
        for &i in &self.live {
            let row = &mut self.rows[i * stride..(i + 1) * stride];
            Self::settle(row, &self.sum);
            row[self.channels..].fill(0.0);
            self.is_live[i] = false;
        }
        self.live.clear();
        self.scale.fill(1.0);
        self.sum.fill(0.0);
    }

    /// Number of features with a live trace (for tests and benchmarks).
    pub fn live(&self) -> usize {
        self.live.len()
    }

    /// The up-to-date weights as a `[features, channels]` array.
    pub fn to_array(&self) -> Array2<f64> {
        Array2::from_shape_fn((self.features(), self.channels), |(i, c)| self.weight(i, c))
    }

    /// The up-to-date weights of channels `range` as a `[features, range.len()]` array.
    pub fn channels_to_array(&self, range: std::ops::Range<usize>) -> Array2<f64> {
        Array2::from_shape_fn((self.features(), range.len()), |(i, c)| {
            self.weight(i, range.start + c)
        })
    }

    /// Replaces the weights (traces cleared), e.g. to continue from a saved policy.
    pub fn set_weights(&mut self, weights: &Array2<f64>) {
        assert_eq!(weights.dim(), (self.features(), self.channels));
        self.clear_traces();
        let stride = 3 * self.channels;
        for ((i, c), &v) in weights.indexed_iter() {
            self.rows[i * stride + c] = v;
        }
    }
}

/// Channel counts up to this take the unrolled paths with a stack copy of the decays.
const MAX_SAME_DECAY: usize = 4;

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
    fn channels_with_their_own_decays_and_steps_equal_separate_dense_updates() {
        let mut rng = stream(10);
        let (n, decays) = (10, [0.9, 0.9, 0.5]);
        let mut lazy = TracedWeights::new(n, 3, TraceKind::Accumulating, 0.0);
        let mut dense: Vec<Dense> = (0..3)
            .map(|_| Dense {
                w: vec![0.0; n],
                z: vec![0.0; n],
                kind: TraceKind::Accumulating,
            })
            .collect();
        for t in 0..500 {
            let a = rng.random_range(0..n - 2);
            let active = [a, a + 2];
            let g = [
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                1.0,
            ];
            let steps = [0.05, 0.05, rng.random_range(-0.1..0.1)];
            lazy.decay_and_add_each(&decays, &active, &g);
            lazy.apply_each(&steps);
            for c in 0..3 {
                dense[c].step(decays[c], &active, &[g[c]], steps[c]);
            }
            let mut sums = [0.0; 3];
            lazy.dot(&active, &mut sums);
            for c in 0..3 {
                for i in 0..n {
                    let (x, y) = (lazy.weight(i, c), dense[c].w[i]);
                    assert!((x - y).abs() < 1e-9 * (1.0 + y.abs()), "t {t} w[{i},{c}]");
                }
                let expected: f64 = active.iter().map(|&i| dense[c].w[i]).sum();
                assert!((sums[c] - expected).abs() < 1e-9 * (1.0 + expected.abs()));
                assert!((lazy.dot_channel(&active, c) - sums[c]).abs() < 1e-12);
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
        for _ in 0..20 {
            t.decay_and_add(0.5, &[2], &[1.0]);
        }
        // The scale 0.5²⁰ is below the fold scale, so a fold happened, and 0.5²⁰ < 0.01:
        // feature 0's trace went at it; feature 2 stays.
        assert_eq!(t.live(), 1);
        t.clear_traces();
        assert_eq!(t.live(), 0);
        t.apply(1.0);
        assert!((0..3).all(|i| t.weight(i, 0) == 0.0));
    }
}
