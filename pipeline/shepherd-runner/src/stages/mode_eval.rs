//! `mode-eval`: each trained mode policy of its `policy` input (a `mode-train` cell), its
//! modes sampled from the frozen softmax (`actions = "sample"`, the default) or greedy, on
//! the shared shepherding scenarios of the main env, with the push policy it was trained
//! on; curriculum policies as they stood after the simplified episodes also on the same
//! scenarios of the simplified env (Fig 4, upper part). Writes the tables of
//! [`super::mode_tables`], every decision of every episode, and the trajectories of the
//! first `record` main-env scenarios as they are evaluated ([`super::recording`]). The
//! sampling stream of scenario k derives from its seed and the training cell's id.

use crate::stage::{CellRun, CellWork, PlanContext, StageKind};
use crate::stages::mode_tables::ModeTables;
use crate::stages::policies::{read_mode_policy, read_push_policy};
use crate::stages::{recording, trained_world};
use crate::world_config::{HerdingEnvConfig, SheepConfig};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use shepherd_mode::episode::Pusher;
use shepherd_mode::options::OptionConfig;
use shepherd_mode::{evaluate_mode_observed, Actions, EvalObserver, ModeEvaluation, Selector};
use shepherd_sim::herding::HerdingPreset;
use shepherd_sim::ParamError;

/// The stage kind.
pub struct ModeEval;

/// `[stage.params]` of a `mode-eval` stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModeEvalParams {
    /// The shared evaluation scenarios: a name declared under `[eval_sets]`.
    pub eval_set: String,
    /// `"sample"` (default: modes drawn from the frozen softmax) or `"greedy"`.
    #[serde(default)]
    pub actions: Actions,
    /// Table 3, main row.
    #[serde(default)]
    pub main: HerdingEnvConfig,
    /// Table 3, simplified row.
    #[serde(default = "simplified_env")]
    pub simplified: HerdingEnvConfig,
    /// Table 1.
    #[serde(default)]
    pub sheep: SheepConfig,
    /// Retargeting rule and push-state normalisation (as in training, by default).
    #[serde(default)]
    pub options: OptionConfig,
    /// K: record the first K main-env scenarios (0: none).
    #[serde(default = "recording::default_record")]
    pub record: u32,
    /// Record every this many steps (and the last step).
    #[serde(default = "recording::default_record_every")]
    pub record_every: u32,
    /// Log the flock's geometry at every decision (`clusters, lccm_goal, cluster_gap` in
    /// `decisions`); default false, the tables as before.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    #[schemars(extend("default" = false))]
    pub geometry: bool,
}

fn simplified_env() -> HerdingEnvConfig {
    HerdingEnvConfig::from_preset(HerdingPreset::Simplified)
}

impl StageKind for ModeEval {
    const NAME: &'static str = shepherd_report::contract::MODE_EVAL;
    const SECONDS_PER_EPISODE: f64 = 2e-3;
    const POLICIES: bool = true;
    const TAKES_CONDITION: bool = true;
    const INPUTS: &'static [&'static str] = &["policy"];
    type Params = ModeEvalParams;

    fn plan(p: &ModeEvalParams, ctx: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        p.sheep.params.validate()?;
        p.main.validate_with("main", &p.sheep)?;
        p.simplified.validate_with("simplified", &p.sheep)?;
        recording::validate(p.record_every)?;
        let set = ctx.eval_set("eval_set", &p.eval_set)?;
        let envs = if ctx.condition == Some(crate::spec::Condition::NonCurriculum) {
            1
        } else {
            2
        };
        Ok(CellWork {
            episodes: envs * u64::from(set.scenarios),
            eval_sets: vec![set.name.clone()],
        })
    }

    fn run(p: &ModeEvalParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let [trained] = cell.inputs("policy") else {
            anyhow::bail!(
                "cell {} needs exactly one `policy` input (each = true)",
                cell.id
            );
        };
        trained_world::check(
            cell.id,
            trained,
            &[
                ("sheep", trained_world::value(&p.sheep)?),
                ("options", trained_world::value(&p.options)?),
            ],
        )?;
        let seeds = cell.eval_set(&p.eval_set)?.scenario_seeds();
        let mut push = read_push_policy(&trained.file("push_policy.bin"))?;
        let side = push.meta.layout.scale;
        let mut pusher = Pusher {
            policy: &mut push,
            trained_side: side,
            options: p.options,
        };
        let mut tables = ModeTables::new(p.options.held, p.geometry);
        let mut recorder = recording::ModeRecorder::new(p.record, "main", |k| {
            let scenario = (k, seeds[k as usize]);
            recording::meta(cell, scenario, &trained.id, p.record_every)
        });
        // The policy after the simplified episodes (curriculum cells) in the simplified env,
        // then the final policy in the main env.
        let runs = [
            ("after-simplified.bin", &p.simplified.params, "simplified"),
            ("policy.bin", &p.main.params, "main"),
        ];
        for (file, env, env_name) in runs {
            let path = trained.file(file);
            if file != "policy.bin" && !path.exists() {
                continue;
            }
            let policy = read_mode_policy(&path)?;
            // Only the main env's episodes are recorded.
            let observer: &mut dyn EvalObserver = if env_name == "main" {
                &mut recorder
            } else {
                &mut ()
            };
            let label = format!("{}/{file}", trained.id);
            let eval = ModeEvaluation {
                selector: Selector::Learned(&policy, p.actions),
                stream_label: &label,
                env_params: env,
                env_name,
                sheep: &p.sheep.params,
            };
            tables.extend(
                evaluate_mode_observed(&eval, &mut pusher, &seeds, observer)?,
                None,
            );
            cell.advance(seeds.len() as u64);
        }
        tables.write(cell, &seeds)?;
        recording::write(cell, &recorder.trajectories)
    }
}
