//! The critic `V(s) = wᵀφ(s)` over binary features, learned by TD(λ) (Sutton & Barto §12.2;
//! λ = 0 is TD(0)). The step size is divided by the number of active features, so it means
//! the same for any number of tilings.

use crate::traces::{TraceKind, TracedWeights};
use ndarray::Array1;
use serde::{Deserialize, Serialize};

/// The critic's learning parameters.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CriticConfig {
    /// α_w, per step, before division by the number of active features.
    pub step_size: f64,
    /// λ_w of the critic's traces (0 = TD(0)).
    pub lambda: f64,
}

impl Default for CriticConfig {
    fn default() -> Self {
        CriticConfig {
            step_size: 0.15,
            lambda: 0.8,
        }
    }
}

/// A linear state-value function with its eligibility traces.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearCritic {
    /// w and z_w.
    weights: TracedWeights,
}

impl LinearCritic {
    pub fn new(features: usize, kind: TraceKind, cutoff: f64) -> Self {
        LinearCritic {
            weights: TracedWeights::new(features, 1, kind, cutoff),
        }
    }

    /// w, up to date.
    pub fn weights(&self) -> Array1<f64> {
        self.weights.to_array().column(0).to_owned()
    }

    /// `v̂(s, w) = wᵀφ(s)` for binary φ given by its active indices.
    pub fn value(&self, active: &[usize]) -> f64 {
        let mut v = [0.0];
        self.weights.dot(active, &mut v);
        v[0]
    }

    pub fn begin_episode(&mut self) {
        self.weights.clear_traces();
    }

    /// `z_w ← γλ_w z_w + ∇v̂(S, w)` (∇v̂ = φ(S)).
    pub fn update_traces(&mut self, gamma_lambda: f64, active: &[usize]) {
        self.weights.decay_and_add(gamma_lambda, active, &[1.0]);
    }

    /// `w ← w + α_w δ z_w`.
    pub fn learn(&mut self, step_size: f64, delta: f64) {
        self.weights.apply(step_size * delta);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn td0_moves_the_value_towards_the_target() {
        let mut c = LinearCritic::new(4, TraceKind::Accumulating, 1e-9);
        c.begin_episode();
        for _ in 0..200 {
            // A terminal transition with reward 1 from the state {0, 2}.
            let delta = 1.0 - c.value(&[0, 2]);
            c.update_traces(0.0, &[0, 2]);
            c.learn(0.1 / 2.0, delta);
        }
        assert!((c.value(&[0, 2]) - 1.0).abs() < 1e-6);
        assert_eq!(c.value(&[1, 3]), 0.0);
    }
}
