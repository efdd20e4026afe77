//! Mode-selection training (docs/model.md §3): curriculum = 500 episodes in the simplified env, then
//! 10,000 in the main env, the policy and value carried over; non-curriculum = 10,000 in
//! the main env. One row per training episode. With [`Checkpoints`], the policy as it
//! stands every K episodes is scored on main-env scenarios, its modes sampled from the
//! frozen softmax (the paper's evaluation): the learning curve.

use crate::episode::{run_mode_episode, Chooser, Pusher};
use crate::eval::{evaluate_mode, Actions, ModeEvaluation, Selector};
use crate::learner::{ModeLearner, ModeLearnerConfig};
use crate::options::{OptionConfig, OptionRunner};
use crate::policy::ModePolicy;
use serde::{Deserialize, Serialize};
use shepherd_learn::policy_bytes::fnv1a_hex;
use shepherd_learn::{Checkpoints, ConfigError, PushController};
use shepherd_sim::herding::{draw_herding_scenario, HerdingEnv, HerdingEnvParams, HerdingPreset};
use shepherd_sim::params::SheepParams;
use shepherd_sim::streams::{derive_indexed, derive_seed, stream};

/// Which training schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ModeCondition {
    /// Simplified env first, then main.
    #[default]
    Curriculum,
    /// Main env only.
    NonCurriculum,
}

/// One mode-selection training run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModeTrainConfig {
    /// `"curriculum"` or `"non-curriculum"`.
    pub condition: ModeCondition,
    /// Episodes in the simplified env (curriculum only; docs/model.md §3: 500).
    pub simplified_episodes: usize,
    /// Episodes in the main env (docs/model.md §3: 10,000).
    pub main_episodes: usize,
    /// Table 3, simplified row (all fields, if given).
    pub simplified: HerdingEnvParams,
    /// Table 3, main row (all fields, if given).
    pub main: HerdingEnvParams,
    /// Table 1.
    pub sheep: SheepParams,
    pub options: OptionConfig,
    pub learner: ModeLearnerConfig,
}

impl Default for ModeTrainConfig {
    fn default() -> Self {
        ModeTrainConfig {
            condition: ModeCondition::Curriculum,
            simplified_episodes: 500,
            main_episodes: 10_000,
            simplified: HerdingEnvParams::preset(HerdingPreset::Simplified),
            main: HerdingEnvParams::preset(HerdingPreset::Main),
            sheep: SheepParams::default(),
            options: OptionConfig::default(),
            learner: ModeLearnerConfig::default(),
        }
    }
}

impl ModeTrainConfig {
    /// FNV-1a of the configuration's JSON: stored in every policy it trains.
    pub fn hash(&self) -> String {
        fnv1a_hex(&serde_json::to_vec(self).expect("the configuration serialises"))
    }
}

/// One training episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeEpisodeRow {
    /// Index over the whole run (simplified episodes first).
    pub episode: u32,
    /// `"simplified"` or `"main"`.
    pub env: &'static str,
    pub reward: f64,
    pub success: bool,
    pub decisions: u32,
    pub steps: u32,
    pub collect: u32,
    pub drive: u32,
}

/// One learning-curve checkpoint: the policy after `episode` training episodes, its modes
/// sampled, on the checkpoint scenarios of the main env.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeCurveRow {
    /// Training episodes done, simplified ones included (0 = the untrained policy).
    pub episode: u32,
    /// The env of the last episode trained (`"simplified"` or `"main"`; at episode 0 the
    /// first phase's).
    pub env: &'static str,
    /// Share of the scenarios solved (Eq. 1) within the budgets.
    pub success: f64,
    /// Mean low-level steps over all scenarios (a failure counts the steps it took).
    pub mean_steps: f64,
}

/// What a run produces.
#[derive(Debug, Clone)]
pub struct ModeTrainOutput {
    pub policy: ModePolicy,
    /// The policy as it stood after the simplified episodes (curriculum only).
    pub after_simplified: Option<ModePolicy>,
    pub episodes: Vec<ModeEpisodeRow>,
    /// One row per checkpoint, in order (empty without checkpoints).
    pub curve: Vec<ModeCurveRow>,
}

/// Trains a mode selector on top of a fixed pushing policy `push` (trained with field side
/// `trained_side`). Every draw comes from streams derived from `seed`.
pub fn train_mode<P: PushController>(
    config: &ModeTrainConfig,
    push: &mut P,
    trained_side: f64,
    seed: u64,
) -> Result<ModeTrainOutput, ConfigError> {
    train_mode_observed(config, push, trained_side, seed, |_| {})
}

/// [`train_mode`], calling `on_episode` with each episode's row as it finishes (progress).
pub fn train_mode_observed<P: PushController>(
    config: &ModeTrainConfig,
    push: &mut P,
    trained_side: f64,
    seed: u64,
    on_episode: impl FnMut(&ModeEpisodeRow),
) -> Result<ModeTrainOutput, ConfigError> {
    train_mode_checkpointed(
        config,
        push,
        trained_side,
        seed,
        &Checkpoints::off(),
        on_episode,
    )
}

/// The name of the sampling streams of a run's checkpoints: scenario k's modes come from
/// `derive_seed(seeds[k], label)`, the same at every checkpoint of the run (common random
/// numbers along the curve) and apart from every training stream.
pub fn checkpoint_stream_label(seed: u64) -> String {
    format!("mode-train-checkpoint/{seed}")
}

/// [`train_mode_observed`], scoring the policy at each of `checkpoints` in the main env.
pub fn train_mode_checkpointed<P: PushController>(
    config: &ModeTrainConfig,
    push: &mut P,
    trained_side: f64,
    seed: u64,
    checkpoints: &Checkpoints,
    mut on_episode: impl FnMut(&ModeEpisodeRow),
) -> Result<ModeTrainOutput, ConfigError> {
    config.simplified.validate()?;
    config.main.validate()?;
    config.sheep.validate()?;
    config.options.validate()?;
    let mut learner = ModeLearner::new(config.learner.clone())?;
    let hash = config.hash();
    let run = derive_seed(seed, "mode-train");
    let phases: Vec<(&'static str, HerdingEnvParams, usize)> = match config.condition {
        ModeCondition::Curriculum => vec![
            ("simplified", config.simplified, config.simplified_episodes),
            ("main", config.main, config.main_episodes),
        ],
        ModeCondition::NonCurriculum => vec![("main", config.main, config.main_episodes)],
    };
    let mut pusher = Pusher {
        policy: push,
        trained_side,
        options: config.options,
    };
    let mut runner = OptionRunner::default();
    let mut rows = Vec::with_capacity(phases.iter().map(|p| p.2).sum());
    let mut after_simplified = None;
    let mut episode = 0usize;
    let budget: usize = phases.iter().map(|p| p.2).sum();
    let label = checkpoint_stream_label(seed);
    let mut curve = Vec::new();
    let mut score = |done: usize,
                     env: &'static str,
                     learner: &ModeLearner,
                     pusher: &mut Pusher<'_, P>|
     -> Result<(), ConfigError> {
        if !checkpoints.due(done, budget) {
            return Ok(());
        }
        let frozen = learner.snapshot(&hash, seed, done);
        let eval = ModeEvaluation {
            selector: Selector::Learned(&frozen, Actions::Sample),
            stream_label: &label,
            env_params: &config.main,
            env_name: "main",
            sheep: &config.sheep,
        };
        let (rows, _) = evaluate_mode(&eval, pusher, &checkpoints.seeds)?;
        let n = rows.len().max(1) as f64;
        curve.push(ModeCurveRow {
            episode: done as u32,
            env,
            success: rows.iter().filter(|r| r.success).count() as f64 / n,
            mean_steps: rows.iter().map(|r| f64::from(r.steps)).sum::<f64>() / n,
        });
        Ok(())
    };
    let mut last_env = phases.first().map_or("main", |p| p.0);
    for (name, params, count) in phases {
        let mut env = HerdingEnv::new(
            params,
            config.sheep,
            &draw_herding_scenario(&params, &mut stream(run)),
        )?;
        for _ in 0..count {
            score(episode, last_env, &learner, &mut pusher)?;
            last_env = name;
            let mut rng = stream(derive_indexed(run, episode as u64));
            let scenario = draw_herding_scenario(&params, &mut rng);
            let ep = run_mode_episode(
                &mut env,
                &scenario,
                &mut pusher,
                Chooser::Learn(&mut learner, &mut rng),
                &mut runner,
                |_, _, _, _, _, _| {},
            );
            rows.push(ModeEpisodeRow {
                episode: episode as u32,
                env: name,
                reward: ep.reward,
                success: ep.success,
                decisions: ep.options.len() as u32,
                steps: ep.steps,
                collect: ep.count(crate::options::Mode::Collect),
                drive: ep.count(crate::options::Mode::Drive),
            });
            on_episode(rows.last().expect("just pushed"));
            episode += 1;
        }
        if name == "simplified" {
            after_simplified = Some(learner.snapshot(&hash, seed, episode));
        }
    }
    score(episode, last_env, &learner, &mut pusher)?;
    Ok(ModeTrainOutput {
        policy: learner.snapshot(&hash, seed, episode),
        after_simplified,
        episodes: rows,
        curve,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::{run_mode_episode, Chooser, Pusher};
    use crate::eval::{evaluate_mode, Actions, ModeEvaluation, Selector};
    use shepherd_learn::StrombomPush;
    use shepherd_sim::evaluate::scenario_for_seed;
    use shepherd_sim::params::{SheepParams, SheepPreset};

    /// Under reading A (R_Λ = 5) the simplified flock falls apart unless collected, so
    /// mode choice matters; under the default reading B a uniform choice already solves
    /// every simplified scenario and there is nothing to learn.
    fn short_config() -> ModeTrainConfig {
        ModeTrainConfig {
            simplified_episodes: 200,
            main_episodes: 0,
            sheep: SheepParams::preset(SheepPreset::Paper45_5),
            ..ModeTrainConfig::default()
        }
    }

    #[test]
    fn a_short_simplified_run_beats_a_uniformly_random_mode_choice() {
        let config = short_config();
        let mut push = StrombomPush {
            offset: 1.0,
            v_dog: config.sheep.v_dog,
        };
        let out = train_mode(&config, &mut push, 60.0, 7).unwrap();
        assert_eq!(out.episodes.len(), 200);
        let policy = out
            .after_simplified
            .expect("curriculum snapshots after the simplified env");
        let env = config.simplified;
        let seeds: Vec<u64> = (0..60)
            .map(|k| derive_indexed(derive_seed(1, "test-eval"), k))
            .collect();
        let mut pusher = Pusher {
            policy: &mut push,
            trained_side: 60.0,
            options: config.options,
        };
        let eval = ModeEvaluation {
            selector: Selector::Learned(&policy, Actions::Greedy),
            stream_label: "test",
            env_params: &env,
            env_name: "simplified",
            sheep: &config.sheep,
        };
        let (rows, decisions) = evaluate_mode(&eval, &mut pusher, &seeds).unwrap();
        let learned = rows.iter().filter(|r| r.success).count();
        assert_eq!(
            decisions.len() as u32,
            rows.iter().map(|r| r.decisions).sum::<u32>()
        );

        let mut env_state =
            HerdingEnv::new(env, config.sheep, &scenario_for_seed(&env, seeds[0])).unwrap();
        let mut runner = OptionRunner::default();
        let random = seeds
            .iter()
            .filter(|&&s| {
                let scenario = scenario_for_seed(&env, s);
                let mut rng = stream(s);
                run_mode_episode(
                    &mut env_state,
                    &scenario,
                    &mut pusher,
                    Chooser::Uniform(&mut rng),
                    &mut runner,
                    |_, _, _, _, _, _| {},
                )
                .success
            })
            .count();
        assert!(
            learned > random,
            "learned {learned}/60 vs uniform random {random}/60"
        );
    }

    #[test]
    fn checkpoints_score_the_frozen_policy_without_changing_training() {
        // The simplified env stands in for main so the test stays fast.
        let config = ModeTrainConfig {
            simplified_episodes: 12,
            main_episodes: 9,
            main: HerdingEnvParams::preset(HerdingPreset::Simplified),
            ..ModeTrainConfig::default()
        };
        let mut push = StrombomPush {
            offset: 1.0,
            v_dog: config.sheep.v_dog,
        };
        let plain = train_mode(&config, &mut push, 60.0, 5).unwrap();
        let seeds: Vec<u64> = (0..4)
            .map(|k| derive_indexed(derive_seed(2, "test-curve"), k))
            .collect();
        let checkpoints = Checkpoints {
            every: 10,
            seeds: seeds.clone(),
        };
        let traced =
            train_mode_checkpointed(&config, &mut push, 60.0, 5, &checkpoints, |_| {}).unwrap();
        assert!(plain.curve.is_empty());
        assert_eq!(traced.policy.to_bytes(), plain.policy.to_bytes());
        assert_eq!(traced.episodes, plain.episodes);
        let at: Vec<(u32, &str)> = traced.curve.iter().map(|r| (r.episode, r.env)).collect();
        assert_eq!(
            at,
            [
                (0, "simplified"),
                (10, "simplified"),
                (20, "main"),
                (21, "main")
            ]
        );
        // The last checkpoint is the returned policy, sampled on the checkpoint streams.
        let mut pusher = Pusher {
            policy: &mut push,
            trained_side: 60.0,
            options: config.options,
        };
        let label = checkpoint_stream_label(5);
        let eval = ModeEvaluation {
            selector: Selector::Learned(&plain.policy, Actions::Sample),
            stream_label: &label,
            env_params: &config.main,
            env_name: "main",
            sheep: &config.sheep,
        };
        let (rows, _) = evaluate_mode(&eval, &mut pusher, &seeds).unwrap();
        let last = traced.curve.last().unwrap();
        let steps = rows.iter().map(|r| f64::from(r.steps)).sum::<f64>() / 4.0;
        let solved = rows.iter().filter(|r| r.success).count() as f64 / 4.0;
        assert_eq!((last.success, last.mean_steps), (solved, steps));
    }

    #[test]
    fn training_is_deterministic_and_saves_losslessly() {
        let config = ModeTrainConfig {
            simplified_episodes: 20,
            main_episodes: 0,
            ..ModeTrainConfig::default()
        };
        let mut push = StrombomPush {
            offset: 1.0,
            v_dog: config.sheep.v_dog,
        };
        let a = train_mode(&config, &mut push, 60.0, 3).unwrap();
        let b = train_mode(&config, &mut push, 60.0, 3).unwrap();
        assert_eq!(a.episodes, b.episodes);
        assert_eq!(a.policy, b.policy);
        let bytes = a.policy.to_bytes();
        let back = ModePolicy::from_bytes(&bytes).unwrap();
        assert_eq!(back, a.policy);
        assert_eq!(back.to_bytes(), bytes);
        assert!(ModePolicy::from_bytes(&bytes[..bytes.len() - 3]).is_err());
    }
}
