//! Mode-selection evaluation (docs/model.md §3): a selector — a frozen learned policy, its modes
//! sampled from its softmax or taken greedily, or a fixed reference selector (drive-only,
//! collect-only, uniform) — on the shared seeded scenarios of an env (the same ones the
//! Strömbom dog is scored on); one row per scenario and one per decision, for the
//! action-mode histogram of Fig 4. Every random draw of scenario k comes from a stream
//! derived from (the scenario's seed, a label naming the policy), so a comparison between
//! selectors stays paired and reproducible. An [`EvalObserver`] may watch the episodes
//! step by step (the runner records trajectories so); it cannot change them.

use crate::episode::{run_mode_episode, Chooser, Pusher};
use crate::options::{Mode, OptionRunner};
use crate::policy::ModePolicy;
use serde::{Deserialize, Serialize};
use shepherd_learn::PushController;
use shepherd_sim::evaluate::scenario_for_seed;
use shepherd_sim::herding::{HerdingEnv, HerdingEnvParams};
use shepherd_sim::params::SheepParams;
use shepherd_sim::streams::{derive_seed, stream};
use shepherd_sim::{ParamError, Vec2};

/// How a frozen learned policy picks its modes in evaluation (docs/model.md §3).
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Actions {
    /// Drawn from the frozen softmax: the paper comparison (its toolbox samples a PPO
    /// agent's actions in simulation unless told otherwise).
    #[default]
    Sample,
    /// The most preferred mode.
    Greedy,
}

/// A fixed selector a learned one is compared with (docs/model.md §3, reference selectors).
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReferenceSelector {
    /// Drive at every decision.
    DriveOnly,
    /// Collect at every decision.
    CollectOnly,
    /// Each mode with probability ½.
    Uniform,
}

/// Who selects the modes of an evaluation.
#[derive(Debug, Clone, Copy)]
pub enum Selector<'a> {
    Learned(&'a ModePolicy, Actions),
    Reference(ReferenceSelector),
}

/// One evaluation scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeEvalRow {
    pub scenario: u32,
    pub env: String,
    pub success: bool,
    /// Low-level steps: the task time when successful.
    pub steps: u32,
    pub decisions: u32,
    /// `"success"`, `"decisions"` (T_max decisions taken) or `"steps"` (budget spent).
    pub ended_by: &'static str,
    /// Clusters of the scenario's start.
    pub initial_clusters: u32,
}

/// One decision of an evaluation episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeDecisionRow {
    pub scenario: u32,
    pub env: String,
    /// Decision index within the episode.
    pub index: u32,
    /// Episode step at which the option started.
    pub start_step: u32,
    /// `"collect"` or `"drive"`.
    pub mode: &'static str,
    pub tau: u32,
    /// Eq. 4 already held when the option started (a one-step option).
    pub held_at_start: bool,
    /// The chooser's mode was refused under `options.held = "refuse"`.
    pub refused: bool,
    /// The flock when the decision was taken.
    pub clusters: u32,
    /// ‖LCCM − P_G‖ at the decision.
    pub lccm_goal: f64,
    /// The LCCM's distance to the nearest other cluster's centroid (0: one cluster).
    pub cluster_gap: f64,
}

/// One low-level step of an option, as an [`EvalObserver`] sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptionStep {
    /// The action the push policy took.
    pub action: Vec2,
    pub mode: Mode,
    /// P_a and P_b after the step.
    pub p_a: Vec2,
    pub p_b: Vec2,
    /// τ: steps spent in the option so far, this one included.
    pub tau: u32,
}

/// Watches an evaluation's episodes; every method does nothing unless overridden.
pub trait EvalObserver {
    /// Scenario `k` (its index in the seeds) is set up, before its first step.
    fn begin(&mut self, _k: u32, _env: &HerdingEnv) {}
    /// After each low-level step of scenario `k`.
    fn step(&mut self, _k: u32, _env: &HerdingEnv, _step: &OptionStep) {}
    /// Scenario `k`'s episode is over; `env` holds its last state.
    fn end(&mut self, _k: u32, _env: &HerdingEnv) {}
}

/// No observer.
impl EvalObserver for () {}

/// The evaluation of one selector in one env.
pub struct ModeEvaluation<'a> {
    pub selector: Selector<'a>,
    /// Names the policy (the runner: its training cell's id): scenario k's draws come
    /// from `derive_seed(seeds[k], stream_label)`.
    pub stream_label: &'a str,
    pub env_params: &'a HerdingEnvParams,
    pub env_name: &'a str,
    pub sheep: &'a SheepParams,
}

/// Runs the selector on the scenario of each seed.
pub fn evaluate_mode<P: PushController>(
    eval: &ModeEvaluation<'_>,
    pusher: &mut Pusher<'_, P>,
    seeds: &[u64],
) -> Result<(Vec<ModeEvalRow>, Vec<ModeDecisionRow>), ParamError> {
    evaluate_mode_observed(eval, pusher, seeds, &mut ())
}

/// [`evaluate_mode`], with `observer` watching every episode.
pub fn evaluate_mode_observed<P: PushController>(
    eval: &ModeEvaluation<'_>,
    pusher: &mut Pusher<'_, P>,
    seeds: &[u64],
    observer: &mut dyn EvalObserver,
) -> Result<(Vec<ModeEvalRow>, Vec<ModeDecisionRow>), ParamError> {
    let (env_params, env_name) = (eval.env_params, eval.env_name);
    pusher.options.validate()?;
    let (mut rows, mut decisions) = (Vec::new(), Vec::new());
    let Some(&first) = seeds.first() else {
        return Ok((rows, decisions));
    };
    let mut env = HerdingEnv::new(
        *env_params,
        *eval.sheep,
        &scenario_for_seed(env_params, first),
    )?;
    let mut runner = OptionRunner::default();
    for (k, &seed) in seeds.iter().enumerate() {
        let scenario = scenario_for_seed(env_params, seed);
        let k32 = k as u32;
        // `run_mode_episode` resets again; a reset is a pure function of the scenario.
        env.reset(&scenario);
        observer.begin(k32, &env);
        let mut rng = stream(derive_seed(seed, eval.stream_label));
        let chooser = match eval.selector {
            Selector::Learned(policy, Actions::Greedy) => Chooser::Greedy(policy),
            Selector::Learned(policy, Actions::Sample) => Chooser::Sample(policy, &mut rng),
            Selector::Reference(ReferenceSelector::DriveOnly) => Chooser::Only(Mode::Drive),
            Selector::Reference(ReferenceSelector::CollectOnly) => Chooser::Only(Mode::Collect),
            Selector::Reference(ReferenceSelector::Uniform) => Chooser::Uniform(&mut rng),
        };
        let ep = run_mode_episode(
            &mut env,
            &scenario,
            pusher,
            chooser,
            &mut runner,
            |e, action, mode, p_a, p_b, tau| {
                let step = OptionStep {
                    action,
                    mode,
                    p_a,
                    p_b,
                    tau,
                };
                observer.step(k32, e, &step);
            },
        );
        observer.end(k32, &env);
        rows.push(ModeEvalRow {
            scenario: k as u32,
            env: env_name.to_owned(),
            success: ep.success,
            steps: ep.steps,
            decisions: ep.options.len() as u32,
            ended_by: ep.ended_by.name(),
            initial_clusters: ep.initial_clusters,
        });
        let at = ep.options.iter().zip(&ep.geometry);
        decisions.extend(at.enumerate().map(|(i, (o, g))| ModeDecisionRow {
            scenario: k as u32,
            env: env_name.to_owned(),
            index: i as u32,
            start_step: o.start_step,
            mode: o.mode.name(),
            tau: o.tau,
            held_at_start: o.held_at_start,
            refused: o.refused,
            clusters: g.clusters,
            lccm_goal: g.lccm_goal,
            cluster_gap: g.cluster_gap,
        }));
    }
    Ok((rows, decisions))
}
