//! The Gaussian actor for 2-D continuous actions (Sutton & Barto §13.7): the mean is linear
//! in binary features, optionally squashed by tanh; σ is scheduled over episodes or learned.
//! The environment clips the sampled action to [−1, 1]², so with `clip` the score is that
//! of the unclipped sample.

use crate::approx::tanh;
use crate::traces::{TraceKind, TracedWeights};
use ndarray::{Array1, Array2};
use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// The channel of the critic in an actor built [`GaussianActor::with_critic`].
const CRITIC: usize = 2;

/// How the linear mean is mapped into [−1, 1].
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum MeanSquash {
    /// `μ = θᵀφ`; the action is clipped to [−1, 1] after sampling (and when greedy).
    Clip,
    /// `μ = tanh(θᵀφ)`.
    #[default]
    Tanh,
}

/// Whether σ follows a schedule or is learned.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SigmaMode {
    /// σ falls linearly from `start` to `end` over `decay_episodes`, then stays at `end`.
    #[default]
    Scheduled,
    /// One log σ per action component, learned by the policy gradient with `step_size`,
    /// starting at `start` and kept within [`end`, `start`].
    Learned,
}

/// The exploration noise σ of the Gaussian actor.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SigmaConfig {
    /// `"scheduled"` or `"learned"`.
    pub mode: SigmaMode,
    /// σ at the first episode (and the upper bound when learned).
    pub start: f64,
    /// σ after `decay_episodes` (and the lower bound when learned).
    pub end: f64,
    /// `scheduled`: episodes over which σ falls from `start` to `end`.
    pub decay_episodes: usize,
    /// `learned`: step size of log σ.
    pub step_size: f64,
}

impl Default for SigmaConfig {
    fn default() -> Self {
        SigmaConfig {
            mode: SigmaMode::Scheduled,
            start: 0.5,
            end: 0.1,
            decay_episodes: 10_000,
            step_size: 1e-4,
        }
    }
}

impl SigmaConfig {
    /// The scheduled σ of `episode` (0-based).
    pub fn scheduled(&self, episode: usize) -> f64 {
        if episode >= self.decay_episodes {
            return self.end;
        }
        let f = episode as f64 / self.decay_episodes as f64;
        self.start + (self.end - self.start) * f
    }
}

/// A linear-mean Gaussian policy over `[−1, 1]²` with its eligibility traces; built
/// [`GaussianActor::with_critic`], it also holds a critic `V(s) = wᵀφ(s)` over the same
/// features, with its own trace decay and step size, as a third channel of the same table,
/// so one pass over the active features reads or updates both.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianActor {
    /// θ (`θ[i, c]`: feature i's weight in component c of the mean) and z_θ; with a critic,
    /// w and z_w as channel [`CRITIC`].
    theta: TracedWeights,
    /// How the linear mean is kept in [−1, 1].
    pub squash: MeanSquash,
    /// σ per component.
    pub sigma: [f64; 2],
}

/// A sample and what its gradient needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianSample {
    /// The action as sampled (before the environment clips it).
    pub action: [f64; 2],
    /// μ(S, θ) it was drawn around.
    pub mean: [f64; 2],
}

impl GaussianActor {
    pub fn new(
        features: usize,
        squash: MeanSquash,
        sigma: f64,
        kind: TraceKind,
        cutoff: f64,
    ) -> Self {
        Self::with_channels(2, features, squash, sigma, kind, cutoff)
    }

    /// An actor with a critic beside it (see the type's docs).
    pub fn with_critic(
        features: usize,
        squash: MeanSquash,
        sigma: f64,
        kind: TraceKind,
        cutoff: f64,
    ) -> Self {
        Self::with_channels(3, features, squash, sigma, kind, cutoff)
    }

    fn with_channels(
        channels: usize,
        features: usize,
        squash: MeanSquash,
        sigma: f64,
        kind: TraceKind,
        cutoff: f64,
    ) -> Self {
        GaussianActor {
            theta: TracedWeights::new(features, channels, kind, cutoff),
            squash,
            sigma: [sigma; 2],
        }
    }

    /// θ as a `[features, 2]` array, up to date.
    pub fn theta(&self) -> Array2<f64> {
        self.theta.channels_to_array(0..2)
    }

    /// w, up to date (built [`GaussianActor::with_critic`]).
    pub fn critic_weights(&self) -> Array1<f64> {
        self.theta
            .channels_to_array(CRITIC..CRITIC + 1)
            .column(0)
            .to_owned()
    }

    /// `v̂(s, w) = wᵀφ(s)` (built [`GaussianActor::with_critic`]).
    pub fn value(&self, active: &[usize]) -> f64 {
        self.theta.dot_channel(active, CRITIC)
    }

    /// Replaces θ (traces cleared), e.g. with a saved policy's weights.
    pub fn set_theta(&mut self, theta: &Array2<f64>) {
        self.theta.set_weights(theta);
    }

    /// `μ(s, θ)`: the (squashed) mean for binary φ.
    pub fn mean(&self, active: &[usize]) -> [f64; 2] {
        let mut m = [0.0; 2];
        self.theta.dot_first(active, &mut m);
        self.squashed(m)
    }

    fn squashed(&self, m: [f64; 2]) -> [f64; 2] {
        match self.squash {
            MeanSquash::Clip => m,
            MeanSquash::Tanh => [tanh(m[0]), tanh(m[1])],
        }
    }

    /// The greedy action: the mean, clipped to [−1, 1].
    pub fn greedy(&self, active: &[usize]) -> [f64; 2] {
        self.mean(active).map(|m| m.clamp(-1.0, 1.0))
    }

    /// `A ~ π(·|S, θ) = N(μ, diag σ²)`.
    pub fn sample<R: Rng>(&self, active: &[usize], rng: &mut R) -> GaussianSample {
        self.sample_around(self.mean(active), rng)
    }

    /// `A ~ π(·|S, θ)` and `v̂(S, w)` from one pass over the active features (built
    /// [`GaussianActor::with_critic`]).
    pub fn sample_and_value<R: Rng>(&self, active: &[usize], rng: &mut R) -> (GaussianSample, f64) {
        let mut out = [0.0; 3];
        self.theta.dot_first(active, &mut out);
        let mean = self.squashed([out[0], out[1]]);
        (self.sample_around(mean, rng), out[CRITIC])
    }

    fn sample_around<R: Rng>(&self, mean: [f64; 2], rng: &mut R) -> GaussianSample {
        let (n0, n1) = standard_normal_pair(rng);
        GaussianSample {
            action: [mean[0] + self.sigma[0] * n0, mean[1] + self.sigma[1] * n1],
            mean,
        }
    }

    pub fn begin_episode(&mut self) {
        self.theta.clear_traces();
    }

    /// `z_θ ← γλ_θ z_θ + I ∇ln π(A|S, θ)`; with `natural`, each component's score is
    /// scaled by σ_c² (the inverse Fisher information of the mean).
    pub fn update_traces(
        &mut self,
        gamma_lambda: f64,
        active: &[usize],
        sample: &GaussianSample,
        importance: f64,
        natural: bool,
    ) {
        let g = self.trace_gradient(sample, importance, natural);
        self.theta.decay_and_add(gamma_lambda, active, &g);
    }

    /// `z_θ ← γλ_θ z_θ + I ∇ln π(A|S, θ)` as [`GaussianActor::update_traces`], and
    /// `z_w ← γλ_w z_w + ∇v̂(S, w)` (∇v̂ = φ(S)) in the same pass (built
    /// [`GaussianActor::with_critic`]).
    pub fn update_traces_with_critic(
        &mut self,
        gamma_lambda: f64,
        critic_gamma_lambda: f64,
        active: &[usize],
        sample: &GaussianSample,
        importance: f64,
        natural: bool,
    ) {
        let [g0, g1] = self.trace_gradient(sample, importance, natural);
        self.theta.decay_and_add_each(
            &[gamma_lambda, gamma_lambda, critic_gamma_lambda],
            active,
            &[g0, g1, 1.0],
        );
    }

    /// `I ∇ln π(A|S, θ)` per mean component; with `natural`, times σ_c².
    fn trace_gradient(&self, sample: &GaussianSample, importance: f64, natural: bool) -> [f64; 2] {
        let mut g = mean_score(self.squash, sample.mean, sample.action, self.sigma);
        if natural {
            for (g, s) in g.iter_mut().zip(self.sigma) {
                *g *= s * s;
            }
        }
        g.map(|g| importance * g)
    }

    /// `θ ← θ + α_θ δ z_θ`.
    pub fn learn(&mut self, step_size: f64, delta: f64) {
        self.theta.apply(step_size * delta);
    }

    /// `θ ← θ + α_θ δ z_θ;  w ← w + α_w δ z_w` (built [`GaussianActor::with_critic`]).
    pub fn learn_with_critic(&mut self, step_size: f64, critic_step_size: f64, delta: f64) {
        let actor = step_size * delta;
        self.theta
            .apply_each(&[actor, actor, critic_step_size * delta]);
    }

    /// `log σ ← log σ + α_σ δ ∂ln π/∂log σ`, kept in `[low, high]` (learned σ, without traces).
    pub fn learn_sigma(
        &mut self,
        step_size: f64,
        delta: f64,
        sample: &GaussianSample,
        low: f64,
        high: f64,
    ) {
        let g = log_sigma_score(sample.mean, sample.action, self.sigma);
        for (sigma, g) in self.sigma.iter_mut().zip(g) {
            *sigma = (sigma.ln() + step_size * delta * g).exp().clamp(low, high);
        }
    }
}

/// `ln N(a; μ, diag σ²)`.
pub fn log_prob(mean: [f64; 2], action: [f64; 2], sigma: [f64; 2]) -> f64 {
    (0..2)
        .map(|c| {
            let z = (action[c] - mean[c]) / sigma[c];
            -0.5 * z * z - sigma[c].ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
        })
        .sum()
}

/// `∂ln π/∂(θᵀφ)_c` per component: `(a − μ)/σ²`, times `1 − μ²` under tanh. The gradient
/// with respect to `θ[i, c]` is this on active features and 0 elsewhere (Sutton & Barto
/// Eq. 13.20 for a linear mean).
pub fn mean_score(
    squash: MeanSquash,
    mean: [f64; 2],
    action: [f64; 2],
    sigma: [f64; 2],
) -> [f64; 2] {
    let mut g = [0.0; 2];
    for c in 0..2 {
        g[c] = (action[c] - mean[c]) / (sigma[c] * sigma[c]);
        if squash == MeanSquash::Tanh {
            g[c] *= 1.0 - mean[c] * mean[c];
        }
    }
    g
}

/// `∂ln π/∂log σ_c = (a − μ)²/σ² − 1` (Sutton & Barto Eq. 13.21 for a scalar log σ).
pub fn log_sigma_score(mean: [f64; 2], action: [f64; 2], sigma: [f64; 2]) -> [f64; 2] {
    [0, 1].map(|c| {
        let z = (action[c] - mean[c]) / sigma[c];
        z * z - 1.0
    })
}

/// Two independent N(0, 1) draws, by rand_distr's ziggurat: mostly one 64-bit draw and a
/// table lookup each, where the Box–Muller transform took a logarithm, a square root and a
/// sine/cosine pair.
pub fn standard_normal_pair<R: Rng>(rng: &mut R) -> (f64, f64) {
    (rng.sample(StandardNormal), rng.sample(StandardNormal))
}

#[cfg(test)]
mod tests {
    use super::*;
    use shepherd_sim::streams::stream;

    /// `ln π(a|φ, θ, σ)` as a function of θ, for the finite differences.
    fn log_likelihood(actor: &GaussianActor, active: &[usize], action: [f64; 2]) -> f64 {
        log_prob(actor.mean(active), action, actor.sigma)
    }

    #[test]
    fn the_shared_critic_learns_as_a_separate_one() {
        use crate::critic::LinearCritic;
        let mut rng = stream(12);
        let kind = TraceKind::Accumulating;
        let mut fused = GaussianActor::with_critic(8, MeanSquash::Tanh, 0.3, kind, 0.0);
        let mut actor = GaussianActor::new(8, MeanSquash::Tanh, 0.3, kind, 0.0);
        let mut critic = LinearCritic::new(8, kind, 0.0);
        for t in 0..300 {
            let a = rng.random_range(0..6);
            let active = [a, a + 2];
            let (s, v) = fused.sample_and_value(&active, &mut stream(t));
            let separate = actor.sample(&active, &mut stream(t));
            // The two fold at different times (each when its fastest-decaying channel
            // reaches the fold scale), so they agree to the digits a fold scale keeps.
            assert!((0..2).all(|c| (s.mean[c] - separate.mean[c]).abs() < 1e-10));
            assert!((v - critic.value(&active)).abs() < 1e-9);
            let delta = rng.random_range(-1.0..1.0);
            fused.update_traces_with_critic(0.7, 0.4, &active, &s, 1.0, true);
            fused.learn_with_critic(0.05, 0.1, delta);
            actor.update_traces(0.7, &active, &s, 1.0, true);
            actor.learn(0.05, delta);
            critic.update_traces(0.4, &active);
            critic.learn(0.1, delta);
        }
        let (theta, w) = (fused.theta(), fused.critic_weights());
        assert!((&theta - &actor.theta()).iter().all(|d| d.abs() < 1e-9));
        assert!((&w - &critic.weights()).iter().all(|d| d.abs() < 1e-9));
        assert!((fused.value(&[1, 3]) - critic.value(&[1, 3])).abs() < 1e-9);
    }

    #[test]
    fn score_matches_finite_differences() {
        let mut rng = stream(11);
        for squash in [MeanSquash::Clip, MeanSquash::Tanh] {
            let mut actor = GaussianActor::new(6, squash, 0.3, TraceKind::Accumulating, 0.0);
            let theta = Array2::from_shape_fn((6, 2), |(i, c)| 0.1 * ((2 * i + c) as f64 - 5.0));
            actor.set_theta(&theta);
            actor.sigma = [0.3, 0.45];
            let active = [1, 4];
            for _ in 0..20 {
                let s = actor.sample(&active, &mut rng);
                let g = mean_score(squash, s.mean, s.action, actor.sigma);
                for &i in &active {
                    for c in 0..2 {
                        let h = 1e-6;
                        let moved = |d: f64| {
                            let mut a = actor.clone();
                            let mut t = theta.clone();
                            t[[i, c]] += d;
                            a.set_theta(&t);
                            a
                        };
                        let (plus, minus) = (moved(h), moved(-h));
                        let numeric = (log_likelihood(&plus, &active, s.action)
                            - log_likelihood(&minus, &active, s.action))
                            / (2.0 * h);
                        assert!(
                            (numeric - g[c]).abs() < 1e-5 * (1.0 + g[c].abs()),
                            "{squash:?} θ[{i},{c}]: {numeric} vs {}",
                            g[c]
                        );
                    }
                }
                let gs = log_sigma_score(s.mean, s.action, actor.sigma);
                for c in 0..2 {
                    let h = 1e-6;
                    let at = |d: f64| {
                        let mut sigma = actor.sigma;
                        sigma[c] = (sigma[c].ln() + d).exp();
                        log_prob(s.mean, s.action, sigma)
                    };
                    let numeric = (at(h) - at(-h)) / (2.0 * h);
                    assert!((numeric - gs[c]).abs() < 1e-5 * (1.0 + gs[c].abs()));
                }
            }
        }
    }

    #[test]
    fn normal_draws_have_unit_moments() {
        let mut rng = stream(5);
        let n = 20_000;
        let (mut sum, mut sq) = (0.0, 0.0);
        for _ in 0..n {
            let (a, b) = standard_normal_pair(&mut rng);
            sum += a + b;
            sq += a * a + b * b;
        }
        let (mean, var) = (sum / (2 * n) as f64, sq / (2 * n) as f64);
        assert!(
            mean.abs() < 0.02 && (var - 1.0).abs() < 0.03,
            "{mean} {var}"
        );
    }

    #[test]
    fn the_sigma_schedule_is_linear_then_flat() {
        let s = SigmaConfig {
            start: 0.5,
            end: 0.1,
            decay_episodes: 100,
            ..SigmaConfig::default()
        };
        assert_eq!(s.scheduled(0), 0.5);
        assert!((s.scheduled(50) - 0.3).abs() < 1e-12);
        assert_eq!(s.scheduled(1000), 0.1);
    }
}
