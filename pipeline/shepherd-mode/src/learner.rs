//! The semi-MDP actor-critic of mode selection (docs/model.md §3–4): a softmax actor over two
//! linear preferences and a linear critic, updated once per option. For an option of τ
//! steps with reward R from S to S′ (Sutton & Barto §13.5 with the SMDP discount γ^τ):
//!
//! `δ = R + γ^τ v̂(S′) − v̂(S)` (v̂(terminal) = 0; the T_max limit still bootstraps),
//! `z_w ← λ_w γ^τ′ z_w + ∇v̂(S)`, `z_θ ← λ_θ γ^τ′ z_θ + ∇ln π(A|S)` (τ′ the previous
//! option's length), `w ← w + α_w δ z_w`, `θ ← θ + α_θ δ z_θ`.

use crate::features::{ModeFeatureConfig, ModeFeatures};
use crate::options::Mode;
use crate::policy::{ModePolicy, ModePolicyMeta};
use rand::Rng;
use serde::{Deserialize, Serialize};
use shepherd_learn::critic::{CriticConfig, LinearCritic};
use shepherd_learn::softmax::SoftmaxActor;
use shepherd_learn::traces::TraceKind;
use shepherd_learn::ConfigError;

/// Learning parameters of mode selection.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModeLearnerConfig {
    /// γ per low-level step (docs/model.md, Sub-task 2: 0.999); an option of τ steps
    /// discounts by γ^τ.
    pub gamma: f64,
    pub critic: CriticConfig,
    /// α_θ per option, before division by the number of active features.
    pub actor_step_size: f64,
    /// λ_θ, per decision.
    pub actor_lambda: f64,
    /// `"accumulating"` or `"replacing"` traces.
    pub traces: TraceKind,
    /// Trace entries smaller than this are dropped (keeps a step O(live entries)).
    pub trace_cutoff: f64,
    /// The tile-coded features of the mode state (Eq. 5).
    pub features: ModeFeatureConfig,
}

impl Default for ModeLearnerConfig {
    fn default() -> Self {
        ModeLearnerConfig {
            gamma: 0.999,
            critic: CriticConfig {
                step_size: 0.1,
                lambda: 0.8,
            },
            actor_step_size: 0.05,
            actor_lambda: 0.8,
            traces: TraceKind::Accumulating,
            trace_cutoff: 1e-4,
            features: ModeFeatureConfig::default(),
        }
    }
}

impl ModeLearnerConfig {
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |parameter: &str, rule: &str| {
            Err(ConfigError::Learner {
                parameter: parameter.into(),
                rule: rule.into(),
            })
        };
        if !(self.gamma > 0.0 && self.gamma <= 1.0) {
            return bad(
                "learner.gamma",
                &format!("must lie in (0, 1], got {}", self.gamma),
            );
        }
        for (name, v) in [
            ("learner.critic.step_size", self.critic.step_size),
            ("learner.actor_step_size", self.actor_step_size),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, &format!("must be a finite number > 0, got {v}"));
            }
        }
        for (name, v) in [
            ("learner.critic.lambda", self.critic.lambda),
            ("learner.actor_lambda", self.actor_lambda),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return bad(name, &format!("must lie in [0, 1], got {v}"));
            }
        }
        if !(self.trace_cutoff.is_finite() && self.trace_cutoff >= 0.0) {
            return bad(
                "learner.trace_cutoff",
                &format!("must be a finite number >= 0, got {}", self.trace_cutoff),
            );
        }
        Ok(())
    }
}

/// The learning mode selector.
#[derive(Debug, Clone)]
pub struct ModeLearner {
    pub config: ModeLearnerConfig,
    features: ModeFeatures,
    actor: SoftmaxActor,
    critic: LinearCritic,
    probabilities: Vec<f64>,
    scratch: Vec<f64>,
    /// τ of the previous option this episode (0 at the start: traces are empty anyway).
    last_tau: u32,
}

impl ModeLearner {
    pub fn new(config: ModeLearnerConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let features = ModeFeatures::new(config.features.clone())?;
        let n = features.features();
        Ok(ModeLearner {
            actor: SoftmaxActor::new(n, 2, config.traces, config.trace_cutoff),
            critic: LinearCritic::new(n, config.traces, config.trace_cutoff),
            features,
            config,
            probabilities: Vec::new(),
            scratch: Vec::new(),
            last_tau: 0,
        })
    }

    pub fn features(&self) -> &ModeFeatures {
        &self.features
    }

    pub fn begin_episode(&mut self) {
        self.actor.begin_episode();
        self.critic.begin_episode();
        self.last_tau = 0;
    }

    /// `A ~ π(·|S)`.
    pub fn sample<R: Rng>(&mut self, active: &[usize], rng: &mut R) -> Mode {
        self.actor.probabilities(active, &mut self.probabilities);
        Mode::from_index(SoftmaxActor::sample(&self.probabilities, rng))
    }

    /// The update after an option: `next` is S′'s features, or `None` when S′ is terminal.
    pub fn learn(
        &mut self,
        active: &[usize],
        mode: Mode,
        reward: f64,
        tau: u32,
        next: Option<&[usize]>,
    ) {
        let c = &self.config;
        let n_active = self.features.active_per_state() as f64;
        let v_next = next.map_or(0.0, |s| self.critic.value(s));
        let delta = smdp_td_error(reward, c.gamma, tau, v_next, self.critic.value(active));
        let carry = c.gamma.powi(self.last_tau as i32);
        self.critic.update_traces(c.critic.lambda * carry, active);
        self.actor.probabilities(active, &mut self.probabilities);
        self.actor.update_traces(
            c.actor_lambda * carry,
            active,
            &self.probabilities,
            mode.index(),
            1.0,
            &mut self.scratch,
        );
        self.critic.learn(c.critic.step_size / n_active, delta);
        self.actor.learn(c.actor_step_size / n_active, delta);
        self.last_tau = tau;
    }

    /// The weights as a frozen policy.
    pub fn snapshot(&self, training_config_hash: &str, seed: u64, episodes: usize) -> ModePolicy {
        let meta = ModePolicyMeta {
            features: self.config.features.clone(),
            training_config_hash: training_config_hash.to_owned(),
            seed,
            episodes,
        };
        ModePolicy::new(meta, self.actor.theta(), self.critic.weights())
            .expect("the learner's weights fit its own layout")
    }
}

/// The semi-MDP TD error `δ = R + γ^τ v̂(S′) − v̂(S)` of an option of τ steps.
pub fn smdp_td_error(reward: f64, gamma: f64, tau: u32, v_next: f64, v: f64) -> f64 {
    reward + gamma.powi(tau as i32) * v_next - v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_discount_by_gamma_to_the_tau() {
        // Three options of 10, 4 and 1 steps: a return seen from the start discounts the
        // later rewards by γ^10 and γ^14, as per-step discounting would.
        let g: f64 = 0.999;
        let (r1, r2, r3) = (-0.05, -0.02, 30.0);
        let v3 = smdp_td_error(r3, g, 1, 0.0, 0.0); // terminal after the third option
        let v2 = smdp_td_error(r2, g, 4, v3, 0.0);
        let v1 = smdp_td_error(r1, g, 10, v2, 0.0);
        let expected = r1 + g.powi(10) * r2 + g.powi(14) * r3;
        assert!((v1 - expected).abs() < 1e-12);
        assert!((smdp_td_error(1.0, 0.5, 3, 8.0, 2.0) - 0.0).abs() < 1e-15);
    }

    #[test]
    fn learning_moves_preferences_towards_rewarded_modes() {
        let mut l = ModeLearner::new(ModeLearnerConfig::default()).unwrap();
        let mut active = Vec::new();
        l.features()
            .observe(&[0.2, 0.1, 0.3, 0.4, 0.3, 0.2], &mut active);
        for _ in 0..200 {
            l.begin_episode();
            l.learn(&active, Mode::Drive, 30.0, 5, None);
            l.begin_episode();
            l.learn(&active, Mode::Collect, -0.05, 10, None);
        }
        assert_eq!(l.snapshot("h", 0, 400).greedy(&active), Mode::Drive);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let c = ModeLearnerConfig {
            gamma: 1.5,
            ..ModeLearnerConfig::default()
        };
        assert!(ModeLearner::new(c)
            .unwrap_err()
            .to_string()
            .contains("learner.gamma"));
    }
}
