//! Push training (docs/model.md §2, §5.2.1): linear actor-critic with eligibility traces on the
//! pushing sub-task, with Algorithm 1's curriculum or without it. A pure function of the
//! configuration and the seed: episode k draws its scenario and every action from the
//! stream `derive_indexed(derive_seed(seed, "push-train"), k)`. With [`Checkpoints`], the
//! policy as it stands every K episodes is scored greedily on unrestricted (D = D_max)
//! scenarios: the learning curve.

use crate::checkpoints::Checkpoints;
use crate::critic::CriticConfig;
use crate::error::ConfigError;
use crate::gaussian::{GaussianActor, MeanSquash, SigmaConfig, SigmaMode};
use crate::policy_bytes::fnv1a_hex;
use crate::push_basis::{PushBasis, PushBasisConfig, PushFeatureLayout, PushObservation, PushView};
use crate::push_eval::{evaluate_push, summarise};
use crate::push_policy::{PushPolicy, PushPolicyMeta};
use crate::traces::TraceKind;
use serde::{Deserialize, Serialize};
use shepherd_sim::curriculum::{Algorithm1Curriculum, CurriculumParams};
use shepherd_sim::params::SheepParams;
use shepherd_sim::push::{
    draw_push_scenario, normalized_reward, PushBounds, PushEnv, PushEnvParams,
};
use shepherd_sim::streams::{derive_indexed, derive_seed, stream};
use shepherd_sim::Vec2;

/// Whether scenarios follow Algorithm 1 or are drawn unrestricted from the start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PushCondition {
    #[default]
    Curriculum,
    NonCurriculum,
}

/// The actor's learning parameters.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActorConfig {
    /// α_θ, per step, before division by the number of active features.
    pub step_size: f64,
    /// λ_θ of the actor's traces.
    pub lambda: f64,
    /// How the linear mean is kept in [−1, 1]: `"tanh"` or `"clip"`.
    pub squash: MeanSquash,
    /// Scale actor updates by `I = γ^t` as Sutton & Barto's episodic box does; off by
    /// default because it all but stops learning late in 250-step episodes.
    pub discount_updates: bool,
    /// Scale the mean's score by σ² (the natural gradient of the mean: the inverse Fisher
    /// information is σ²), so the step size means the same whatever σ the schedule is at.
    pub natural_gradient: bool,
}

impl Default for ActorConfig {
    fn default() -> Self {
        ActorConfig {
            step_size: 0.4,
            lambda: 0.8,
            squash: MeanSquash::Tanh,
            discount_updates: false,
            natural_gradient: true,
        }
    }
}

/// The learner: discount, critic, actor, exploration and traces.
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PushLearnerConfig {
    /// γ (docs/model.md, Learning core: 0.98).
    pub gamma: f64,
    /// The critic's step size and λ.
    pub critic: CriticConfig,
    /// The actor's step size, λ and mean squashing.
    pub actor: ActorConfig,
    /// The exploration noise σ of the Gaussian actor.
    pub sigma: SigmaConfig,
    /// `"accumulating"` or `"replacing"` traces, for the critic and the actor.
    pub traces: TraceKind,
    /// Trace entries smaller than this are dropped (keeps a step O(live entries)).
    pub trace_cutoff: f64,
    /// Both step sizes fall linearly from their value at the first episode to this
    /// fraction of it at the last (1 = constant).
    pub final_step_fraction: f64,
    /// The policy returned is the mean of the actor's weights at the end of each of the
    /// last this-many episodes (Polyak–Ruppert averaging; 0 = the final weights).
    pub average_last_episodes: usize,
}

impl Default for PushLearnerConfig {
    fn default() -> Self {
        PushLearnerConfig {
            gamma: 0.98,
            critic: CriticConfig::default(),
            actor: ActorConfig::default(),
            sigma: SigmaConfig::default(),
            traces: TraceKind::Accumulating,
            trace_cutoff: 1e-3,
            final_step_fraction: 1.0,
            average_last_episodes: 0,
        }
    }
}

/// One push training run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PushTrainConfig {
    /// Training episodes (docs/model.md, Sub-task 1: 10,000).
    pub episodes: usize,
    /// `"curriculum"` (Algorithm 1) or `"non-curriculum"` (unrestricted scenarios).
    pub condition: PushCondition,
    /// Table 2 and the reward.
    pub env: PushEnvParams,
    /// Table 1.
    pub sheep: SheepParams,
    /// Algorithm 1's d₀, θ, ω, δ (used by the curriculum condition).
    pub curriculum: CurriculumParams,
    /// What the actor and critic see.
    pub basis: PushBasisConfig,
    /// Discount, step sizes, λ, σ and traces.
    pub learner: PushLearnerConfig,
}

impl Default for PushTrainConfig {
    fn default() -> Self {
        PushTrainConfig {
            episodes: 10_000,
            condition: PushCondition::Curriculum,
            env: PushEnvParams::default(),
            sheep: SheepParams::default(),
            curriculum: CurriculumParams::default(),
            basis: PushBasisConfig::default(),
            learner: PushLearnerConfig::default(),
        }
    }
}

impl PushTrainConfig {
    /// FNV-1a of the configuration's JSON: stored in every policy it trains.
    pub fn hash(&self) -> String {
        fnv1a_hex(&serde_json::to_vec(self).expect("the configuration serialises"))
    }

    /// Checks every value before training (errors name the field as in the config),
    /// including that the feature layout can be built.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.env.validate()?;
        self.sheep.validate_flock(1)?;
        self.curriculum.validate()?;
        PushBasis::new(PushFeatureLayout {
            basis: self.basis.clone(),
            scale: self.env.side,
        })?;
        let l = &self.learner;
        let fail = |parameter: &str, rule: &str| {
            Err(ConfigError::Learner {
                parameter: parameter.to_owned(),
                rule: rule.to_owned(),
            })
        };
        let unit = |v: f64| (0.0..=1.0).contains(&v);
        if !unit(l.gamma) {
            return fail("learner.gamma", "must lie in [0, 1]");
        }
        if !unit(l.critic.lambda) || !unit(l.actor.lambda) {
            return fail("learner.*.lambda", "must lie in [0, 1]");
        }
        if !(l.critic.step_size >= 0.0 && l.actor.step_size >= 0.0 && l.sigma.step_size >= 0.0) {
            return fail("learner.*.step_size", "must be >= 0");
        }
        if !(l.sigma.end > 0.0 && l.sigma.start >= l.sigma.end) {
            return fail("learner.sigma", "needs start >= end > 0");
        }
        if l.trace_cutoff.is_nan() || l.trace_cutoff < 0.0 {
            return fail("learner.trace_cutoff", "must be >= 0");
        }
        if !(0.0..=1.0).contains(&l.final_step_fraction) {
            return fail("learner.final_step_fraction", "must lie in [0, 1]");
        }
        Ok(())
    }
}

/// One training episode, as the runner records it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PushEpisodeRow {
    /// 0-based.
    pub episode: u32,
    /// The return R (undiscounted).
    pub reward: f64,
    /// R̂ of Eq. 6.
    pub normalized_reward: f64,
    /// Eq. 4 was reached.
    pub success: bool,
    /// Steps taken.
    pub length: u32,
    /// Initial D_ab.
    pub d_ab: f64,
    /// Initial D_aβ.
    pub d_a_dog: f64,
    /// Algorithm 1's bound D⁰_ab in force (D_max without curriculum).
    pub bound_d_ab: f64,
    /// Algorithm 1's bound D⁰_aβ in force.
    pub bound_d_a_dog: f64,
}

/// One learning-curve checkpoint: the policy after `episode` training episodes, scored
/// greedily on the checkpoint scenarios (unrestricted, D = D_max).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PushCurveRow {
    /// Training episodes done (0 = the untrained policy).
    pub episode: u32,
    /// Share of the scenarios where Eq. 4 was reached within T_max.
    pub success: f64,
    /// Mean episode length over all scenarios (a failure counts T_max).
    pub mean_steps: f64,
    /// Algorithm 1's bound D⁰_ab in force at the last episode trained (D_max without
    /// curriculum; the initial bound at episode 0).
    pub bound_d_ab: f64,
    /// Algorithm 1's bound D⁰_aβ in force.
    pub bound_d_a_dog: f64,
}

/// What a training run returns.
#[derive(Debug, Clone)]
pub struct PushTrainOutput {
    /// The trained policy (greedy when evaluated).
    pub policy: PushPolicy,
    /// One row per training episode, in order.
    pub episodes: Vec<PushEpisodeRow>,
    /// One row per checkpoint, in order (empty without checkpoints).
    pub curve: Vec<PushCurveRow>,
}

/// Trains a pushing policy (docs/model.md §2) with the linear actor-critic of docs/model.md §4.
pub fn train_push(config: &PushTrainConfig, seed: u64) -> Result<PushTrainOutput, ConfigError> {
    train_push_checkpointed(config, seed, &Checkpoints::off())
}

/// [`train_push`], scoring the policy at each of `checkpoints` (the learning curve). The
/// policy scored is the one training would return if it stopped there: the current actor,
/// or the running average once averaging has begun.
pub fn train_push_checkpointed(
    config: &PushTrainConfig,
    seed: u64,
    checkpoints: &Checkpoints,
) -> Result<PushTrainOutput, ConfigError> {
    config.validate()?;
    let env_params = config.env;
    let layout = PushFeatureLayout {
        basis: config.basis.clone(),
        scale: env_params.side,
    };
    let basis = PushBasis::new(layout.clone())?;
    let l = &config.learner;
    let (features, active_count) = (basis.features(), basis.active_per_observation() as f64);
    // The critic shares the actor's table: one pass over the active features serves both.
    let mut actor = GaussianActor::with_critic(
        features,
        l.actor.squash,
        l.sigma.start,
        l.traces,
        l.trace_cutoff,
    );
    // Step sizes per active feature, so they mean the same for any number of tilings.
    let (alpha_w0, alpha_theta0) = (
        l.critic.step_size / active_count,
        l.actor.step_size / active_count,
    );
    let average_from = config.episodes.saturating_sub(l.average_last_episodes);
    let mut average: Option<ndarray::Array2<f64>> = None;
    let mut curriculum = match config.condition {
        PushCondition::Curriculum => Some(Algorithm1Curriculum::new(
            config.curriculum,
            config.sheep.r_dog,
            env_params.goal_radius,
            env_params.side,
        )?),
        PushCondition::NonCurriculum => None,
    };
    let unrestricted = PushBounds::unrestricted(env_params.side);
    let run = derive_seed(seed, "push-train");
    let first = draw_push_scenario(&env_params, unrestricted, &mut stream(run));
    let mut env = PushEnv::new(env_params, config.sheep, &first)?;
    let (mut s, mut s_next) = (PushObservation::default(), PushObservation::default());
    let mut rows = Vec::with_capacity(config.episodes);
    let mut curve = Vec::new();
    let meta = |episodes: usize, sigma: [f64; 2]| PushPolicyMeta {
        layout: layout.clone(),
        squash: l.actor.squash,
        sigma,
        training_config_hash: config.hash(),
        seed,
        episodes,
    };
    let mut score = |done: usize,
                     actor: &GaussianActor,
                     average: &Option<ndarray::Array2<f64>>,
                     bounds: PushBounds|
     -> Result<(), ConfigError> {
        if !checkpoints.due(done, config.episodes) {
            return Ok(());
        }
        let theta = average.clone().unwrap_or_else(|| actor.theta());
        let mut frozen = PushPolicy::new(meta(done, actor.sigma), theta, actor.critic_weights())
            .expect("the weights fit their own layout");
        let scored = evaluate_push(&mut frozen, &env_params, &config.sheep, &checkpoints.seeds)?;
        let (success, mean_steps) = summarise(&scored);
        curve.push(PushCurveRow {
            episode: done as u32,
            success,
            mean_steps,
            bound_d_ab: bounds.d_ab,
            bound_d_a_dog: bounds.d_a_dog,
        });
        Ok(())
    };
    let in_force = |curriculum: &Option<Algorithm1Curriculum>| {
        curriculum
            .as_ref()
            .map_or(unrestricted, Algorithm1Curriculum::bounds)
    };

    for episode in 0..config.episodes {
        score(episode, &actor, &average, in_force(&curriculum))?;
        let bounds = curriculum
            .as_mut()
            .map_or(unrestricted, Algorithm1Curriculum::bounds_for_next_episode);
        let mut rng = stream(derive_indexed(run, episode as u64));
        let scenario = draw_push_scenario(&env_params, bounds, &mut rng);
        env.reset(&scenario);
        if l.sigma.mode == SigmaMode::Scheduled {
            actor.sigma = [l.sigma.scheduled(episode); 2];
        }
        actor.begin_episode();
        basis.observe(&view(&env), &mut s);
        let anneal = if config.episodes > 1 {
            1.0 - (1.0 - l.final_step_fraction) * episode as f64 / (config.episodes - 1) as f64
        } else {
            1.0
        };
        let (alpha_w, alpha_theta) = (alpha_w0 * anneal, alpha_theta0 * anneal);
        let mut importance = 1.0;
        let mut episode_return = 0.0;
        let reached = loop {
            // A ~ π(·|S, θ) and v̂(S, w); take A, observe R, S′.
            let (a, v) = actor.sample_and_value(&s.active, &mut rng);
            let step = env.step(s.frame.to_field(Vec2::new(a.action[0], a.action[1])));
            episode_return += step.reward;
            basis.observe(&view(&env), &mut s_next);
            // δ ← R + γ v̂(S′, w) − v̂(S, w), with v̂(terminal) = 0. T_max is a time limit,
            // not a state of the task, so a timed-out S′ still bootstraps.
            let v_next = if step.reached {
                0.0
            } else {
                actor.value(&s_next.active)
            };
            let delta = step.reward + l.gamma * v_next - v;
            // z_θ ← γλ_θ z_θ + I ∇ln π(A|S, θ);  z_w ← γλ_w z_w + ∇v̂(S, w)
            actor.update_traces_with_critic(
                l.gamma * l.actor.lambda,
                l.gamma * l.critic.lambda,
                &s.active,
                &a,
                importance,
                l.actor.natural_gradient,
            );
            // θ ← θ + α_θ δ z_θ;  w ← w + α_w δ z_w
            actor.learn_with_critic(alpha_theta, alpha_w, delta);
            if l.sigma.mode == SigmaMode::Learned {
                actor.learn_sigma(l.sigma.step_size, delta, &a, l.sigma.end, l.sigma.start);
            }
            // I ← γ I
            if l.actor.discount_updates {
                importance *= l.gamma;
            }
            std::mem::swap(&mut s, &mut s_next);
            if step.done {
                break step.reached;
            }
        };
        if let Some(c) = curriculum.as_mut() {
            c.record(reached);
        }
        if episode >= average_from {
            let theta = actor.theta();
            let k = (episode - average_from + 1) as f64;
            match average.as_mut() {
                // θ̄ ← θ̄ + (θ − θ̄)/k
                Some(mean) => mean.zip_mut_with(&theta, |m, &t| *m += (t - *m) / k),
                None => average = Some(theta),
            }
        }
        rows.push(PushEpisodeRow {
            episode: episode as u32,
            reward: episode_return,
            normalized_reward: normalized_reward(episode_return, &env_params, &scenario),
            success: reached,
            length: env.steps,
            d_ab: scenario.sheep.distance(scenario.target),
            d_a_dog: scenario.sheep.distance(scenario.dog),
            bound_d_ab: bounds.d_ab,
            bound_d_a_dog: bounds.d_a_dog,
        });
    }

    score(config.episodes, &actor, &average, in_force(&curriculum))?;
    let theta = average.unwrap_or_else(|| actor.theta());
    let policy = PushPolicy::new(
        meta(config.episodes, actor.sigma),
        theta,
        actor.critic_weights(),
    )
    .expect("the trained weights fit their own layout");
    Ok(PushTrainOutput {
        policy,
        episodes: rows,
        curve,
    })
}

/// The basis' view of the push environment.
pub fn view(env: &PushEnv) -> PushView {
    PushView {
        dog: env.world.dog,
        sheep: env.sheep(),
        target: env.target,
        side: env.params.side,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::PushController;
    use crate::push_eval::{evaluate_push, evaluation_seeds, summarise};
    use rand::Rng;
    use shepherd_sim::streams::Stream;

    /// A small field where a run takes well under a second even in the test profile.
    fn small() -> PushTrainConfig {
        PushTrainConfig {
            episodes: 1500,
            env: PushEnvParams {
                side: 20.0,
                t_max: 120,
                ..PushEnvParams::default()
            },
            learner: PushLearnerConfig {
                sigma: SigmaConfig {
                    decay_episodes: 1500,
                    ..SigmaConfig::default()
                },
                ..PushLearnerConfig::default()
            },
            ..PushTrainConfig::default()
        }
    }

    /// The dog moving uniformly at random.
    struct RandomDog(Stream);

    impl PushController for RandomDog {
        fn act(&mut self, _: &PushView) -> Vec2 {
            Vec2::new(
                self.0.random_range(-1.0..1.0),
                self.0.random_range(-1.0..1.0),
            )
        }
    }

    #[test]
    fn a_small_curriculum_run_beats_a_random_dog() {
        let config = small();
        let out = train_push(&config, 7).unwrap();
        assert_eq!(out.episodes.len(), config.episodes);
        let seeds = evaluation_seeds(1, 100);
        let mut policy = out.policy;
        let (learned, _) =
            summarise(&evaluate_push(&mut policy, &config.env, &config.sheep, &seeds).unwrap());
        let mut random = RandomDog(stream(3));
        let (chance, _) =
            summarise(&evaluate_push(&mut random, &config.env, &config.sheep, &seeds).unwrap());
        assert!(
            learned > chance + 0.3,
            "learned {learned:.2} vs random {chance:.2}"
        );
    }

    #[test]
    fn training_is_a_function_of_config_and_seed() {
        let config = PushTrainConfig {
            episodes: 200,
            ..small()
        };
        let (a, b) = (
            train_push(&config, 5).unwrap(),
            train_push(&config, 5).unwrap(),
        );
        assert_eq!(a.episodes, b.episodes);
        assert_eq!(a.policy.to_bytes(), b.policy.to_bytes());
        let c = train_push(&config, 6).unwrap();
        assert_ne!(a.episodes, c.episodes);
    }

    #[test]
    fn checkpoints_score_the_frozen_policy_without_changing_training() {
        let config = PushTrainConfig {
            episodes: 250,
            ..small()
        };
        let plain = train_push(&config, 4).unwrap();
        let checkpoints = Checkpoints {
            every: 100,
            seeds: evaluation_seeds(11, 30),
        };
        let traced = train_push_checkpointed(&config, 4, &checkpoints).unwrap();
        assert!(plain.curve.is_empty());
        assert_eq!(traced.policy.to_bytes(), plain.policy.to_bytes());
        assert_eq!(traced.episodes, plain.episodes);
        let at: Vec<u32> = traced.curve.iter().map(|r| r.episode).collect();
        assert_eq!(at, [0, 100, 200, 250]);
        // The last checkpoint is the returned policy, scored on the same scenarios.
        let mut policy = plain.policy;
        let rows = evaluate_push(&mut policy, &config.env, &config.sheep, &checkpoints.seeds);
        let (success, mean_steps) = summarise(&rows.unwrap());
        let last = traced.curve.last().unwrap();
        assert_eq!((last.success, last.mean_steps), (success, mean_steps));
        // The bound in force is the one the last episode trained under.
        let first = traced.curve[0];
        assert!((first.bound_d_ab - 3.2).abs() < 1e-12);
        assert_eq!(last.bound_d_ab, plain.episodes[249].bound_d_ab);
        assert_eq!(
            traced.curve[1].bound_d_a_dog,
            plain.episodes[99].bound_d_a_dog
        );
    }

    #[test]
    fn checkpoints_score_the_running_average_once_averaging_begins() {
        let mut config = PushTrainConfig {
            episodes: 120,
            ..small()
        };
        config.learner.average_last_episodes = 50;
        let checkpoints = Checkpoints {
            every: 60,
            seeds: evaluation_seeds(12, 20),
        };
        let out = train_push_checkpointed(&config, 8, &checkpoints).unwrap();
        assert_eq!(
            out.policy.to_bytes(),
            train_push(&config, 8).unwrap().policy.to_bytes()
        );
        let mut policy = out.policy;
        let rows = evaluate_push(&mut policy, &config.env, &config.sheep, &checkpoints.seeds);
        let last = out.curve.last().unwrap();
        assert_eq!(last.episode, 120);
        assert_eq!((last.success, last.mean_steps), summarise(&rows.unwrap()));
    }

    #[test]
    fn rows_follow_algorithm_1_and_eq_6() {
        let config = PushTrainConfig {
            episodes: 300,
            ..small()
        };
        let out = train_push(&config, 2).unwrap();
        let first = out.episodes[0];
        // D⁰_ab = R_G + d₀, D⁰_aβ = R_πβ + d₀ (reading B: 4 + 1).
        assert!((first.bound_d_ab - 3.2).abs() < 1e-12);
        assert!((first.bound_d_a_dog - 5.0).abs() < 1e-12);
        for r in &out.episodes {
            assert!(r.d_ab <= r.bound_d_ab + 1e-12 && r.d_a_dog <= r.bound_d_a_dog + 1e-12);
            let expected_return = -0.06 * f64::from(r.length) + if r.success { 15.0 } else { 0.0 };
            assert!((r.reward - expected_return).abs() < 1e-9);
            let d_max = std::f64::consts::SQRT_2 * 20.0;
            let eq6 = (r.reward + 0.06 * 120.0) * (r.d_ab + r.d_a_dog) / (2.0 * d_max);
            assert!((r.normalized_reward - eq6).abs() < 1e-9);
        }
        let non = train_push(
            &PushTrainConfig {
                condition: PushCondition::NonCurriculum,
                ..config
            },
            2,
        )
        .unwrap();
        assert!(non
            .episodes
            .iter()
            .all(|r| r.bound_d_ab == 20.0 * std::f64::consts::SQRT_2));
    }

    #[test]
    fn a_learned_sigma_moves_within_its_bounds() {
        let mut config = PushTrainConfig {
            episodes: 300,
            ..small()
        };
        config.learner.sigma = SigmaConfig {
            mode: SigmaMode::Learned,
            start: 0.5,
            end: 0.05,
            step_size: 1e-3,
            ..SigmaConfig::default()
        };
        let sigma = train_push(&config, 3).unwrap().policy.meta.sigma;
        assert!(
            sigma.iter().all(|&s| (0.05..=0.5).contains(&s)),
            "{sigma:?}"
        );
        assert!(sigma.iter().any(|&s| s != 0.5), "σ never moved: {sigma:?}");
    }

    #[test]
    fn bad_learning_parameters_are_named() {
        let mut config = small();
        config.learner.gamma = 1.5;
        let e = train_push(&config, 0).unwrap_err();
        assert!(e.to_string().contains("learner.gamma"), "{e}");
        let mut config = small();
        config.basis.dog_walls.tiles = vec![4, 8];
        let e = config.validate().unwrap_err();
        assert!(e.to_string().contains("dog_walls"), "{e}");
    }
}
