//! The softmax actor over k discrete actions (Sutton & Barto §13.2, Eq. 13.2–13.3):
//! preferences `h(s, a) = θ_aᵀφ(s)` linear in binary features, `π(a|s) ∝ exp h(s, a)`.
//! Used by the mode-selection sub-task (collect / drive).

use crate::traces::{TraceKind, TracedWeights};
use ndarray::Array2;
use rand::Rng;

/// A linear softmax policy with its eligibility traces.
#[derive(Debug, Clone, PartialEq)]
pub struct SoftmaxActor {
    /// θ (`θ[i, a]`: feature i's weight in the preference of action a) and z_θ.
    theta: TracedWeights,
}

impl SoftmaxActor {
    pub fn new(features: usize, actions: usize, kind: TraceKind, cutoff: f64) -> Self {
        SoftmaxActor {
            theta: TracedWeights::new(features, actions, kind, cutoff),
        }
    }

    pub fn actions(&self) -> usize {
        self.theta.channels()
    }

    /// θ as a `[features, actions]` array, up to date.
    pub fn theta(&self) -> Array2<f64> {
        self.theta.to_array()
    }

    /// Replaces θ (traces cleared), e.g. with a saved policy's weights.
    pub fn set_theta(&mut self, theta: &Array2<f64>) {
        self.theta.set_weights(theta);
    }

    /// `π(·|s)` into `probabilities` (resized to k), computed stably.
    pub fn probabilities(&self, active: &[usize], probabilities: &mut Vec<f64>) {
        probabilities.clear();
        probabilities.resize(self.actions(), 0.0);
        self.theta.dot(active, probabilities);
        let max = probabilities
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        let mut total = 0.0;
        for p in probabilities.iter_mut() {
            *p = (*p - max).exp();
            total += *p;
        }
        for p in probabilities.iter_mut() {
            *p /= total;
        }
    }

    /// `A ~ π(·|S)`, given the probabilities of [`SoftmaxActor::probabilities`].
    pub fn sample<R: Rng>(probabilities: &[f64], rng: &mut R) -> usize {
        let u: f64 = rng.random();
        let mut cumulative = 0.0;
        for (a, p) in probabilities.iter().enumerate() {
            cumulative += p;
            if u < cumulative {
                return a;
            }
        }
        probabilities.len() - 1
    }

    /// The most probable action (lowest index on ties).
    pub fn greedy(probabilities: &[f64]) -> usize {
        probabilities
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |best, (a, &p)| {
                if p > best.1 {
                    (a, p)
                } else {
                    best
                }
            })
            .0
    }

    pub fn begin_episode(&mut self) {
        self.theta.clear_traces();
    }

    /// `z_θ ← decay · z_θ + I ∇ln π(A|S, θ)`; for a semi-MDP option of τ steps the caller
    /// passes `decay = (γλ)^τ`.
    pub fn update_traces(
        &mut self,
        decay: f64,
        active: &[usize],
        probabilities: &[f64],
        action: usize,
        importance: f64,
        scratch: &mut Vec<f64>,
    ) {
        score(probabilities, action, scratch);
        for g in scratch.iter_mut() {
            *g *= importance;
        }
        self.theta.decay_and_add(decay, active, scratch);
    }

    /// `θ ← θ + α_θ δ z_θ`.
    pub fn learn(&mut self, step_size: f64, delta: f64) {
        self.theta.apply(step_size * delta);
    }
}

/// `∂ln π(a|s)/∂h(s, b) = 1[a = b] − π(b|s)` (Sutton & Barto Eq. 13.9 for a linear
/// preference: the gradient with respect to `θ[i, b]` is this on active features).
pub fn score(probabilities: &[f64], action: usize, out: &mut Vec<f64>) {
    out.clear();
    out.extend(
        probabilities
            .iter()
            .enumerate()
            .map(|(b, &p)| f64::from(u8::from(b == action)) - p),
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;

    #[test]
    fn score_matches_finite_differences() {
        let mut actor = SoftmaxActor::new(5, 3, TraceKind::Accumulating, 0.0);
        let theta =
            Array2::from_shape_fn((5, 3), |(i, a)| ((i * 3 + a) * 7 % 5) as f64 * 0.3 - 0.6);
        actor.set_theta(&theta);
        let active = [0, 3];
        let mut p = Vec::new();
        let mut g = Vec::new();
        for action in 0..3 {
            actor.probabilities(&active, &mut p);
            score(&p, action, &mut g);
            for &i in &active {
                for b in 0..3 {
                    let h = 1e-6;
                    let ln_pi = |d: f64| {
                        let mut a = actor.clone();
                        let mut t = theta.clone();
                        t[[i, b]] += d;
                        a.set_theta(&t);
                        let mut q = Vec::new();
                        a.probabilities(&active, &mut q);
                        q[action].ln()
                    };
                    let numeric = (ln_pi(h) - ln_pi(-h)) / (2.0 * h);
                    assert!(
                        (numeric - g[b]).abs() < 1e-7,
                        "θ[{i},{b}]: {numeric} vs {}",
                        g[b]
                    );
                }
            }
        }
    }

    #[test]
    fn learning_prefers_the_rewarded_action() {
        let mut actor = SoftmaxActor::new(2, 2, TraceKind::Replacing, 1e-9);
        let (mut p, mut scratch) = (Vec::new(), Vec::new());
        for _ in 0..200 {
            actor.begin_episode();
            actor.probabilities(&[1], &mut p);
            // Action 1 earns +1 and action 0 earns −1, as if δ were the reward.
            for (a, delta) in [(0, -1.0), (1, 1.0)] {
                actor.update_traces(0.0, &[1], &p, a, 1.0, &mut scratch);
                actor.learn(0.05, delta);
            }
        }
        actor.probabilities(&[1], &mut p);
        assert!(p[1] > 0.95 && SoftmaxActor::greedy(&p) == 1);
    }
}
