//! Mode-selection training (SPEC §3): curriculum = 500 episodes in the simplified env, then
//! 10,000 in the main env, the policy and value carried over; non-curriculum = 10,000 in
//! the main env. One row per training episode.

use crate::episode::{run_mode_episode, Chooser, Pusher};
use crate::learner::{ModeLearner, ModeLearnerConfig};
use crate::options::{OptionConfig, OptionRunner};
use crate::policy::ModePolicy;
use serde::{Deserialize, Serialize};
use shepherd_learn::policy_bytes::fnv1a_hex;
use shepherd_learn::{ConfigError, PushController};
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
    /// Episodes in the simplified env (curriculum only; SPEC §3: 500).
    pub simplified_episodes: usize,
    /// Episodes in the main env (SPEC §3: 10,000).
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

/// What a run produces.
#[derive(Debug, Clone)]
pub struct ModeTrainOutput {
    pub policy: ModePolicy,
    /// The policy as it stood after the simplified episodes (curriculum only).
    pub after_simplified: Option<ModePolicy>,
    pub episodes: Vec<ModeEpisodeRow>,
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
    for (name, params, count) in phases {
        let mut env = HerdingEnv::new(
            params,
            config.sheep,
            &draw_herding_scenario(&params, &mut stream(run)),
        )?;
        for _ in 0..count {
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
    Ok(ModeTrainOutput {
        policy: learner.snapshot(&hash, seed, episode),
        after_simplified,
        episodes: rows,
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
