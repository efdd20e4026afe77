//! `selector-eval`: a fixed reference selector (docs/model.md §3) — `drive-only`, `collect-only` or
//! `uniform` — driving each of its `push_policy` inputs (the same three push policies
//! mode training uses, by the same rule) on the shared main-env scenarios, under the same
//! budgets as the learned selector. A learned selector is compared with it scenario by
//! scenario. Writes the tables of [`super::mode_tables`] with a `push_policy` column (the
//! input's rank: learned run k uses rank k mod 3), and records the first `record`
//! scenarios of the best push policy ([`super::recording`]). The uniform selector's draws
//! for scenario k derive from its seed and the push policy's cell id.

use crate::stage::{CellRun, CellWork, PlanContext, StageKind};
use crate::stages::mode_tables::ModeTables;
use crate::stages::policies::{push_training_cell, read_push_policy};
use crate::stages::{recording, trained_world};
use crate::world_config::{HerdingEnvConfig, SheepConfig};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use shepherd_mode::episode::Pusher;
use shepherd_mode::options::OptionConfig;
use shepherd_mode::{
    evaluate_mode_observed, EvalObserver, ModeEvaluation, ReferenceSelector, Selector,
};
use shepherd_sim::params::SheepModel;
use shepherd_sim::ParamError;

/// The stage kind.
pub struct SelectorEval;

/// `[stage.params]` of a `selector-eval` stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SelectorEvalParams {
    /// The shared evaluation scenarios: a name declared under `[eval_sets]`.
    pub eval_set: String,
    /// `"drive-only"`, `"collect-only"` or `"uniform"`.
    pub selector: ReferenceSelector,
    /// Table 3, main row.
    #[serde(default)]
    pub main: HerdingEnvConfig,
    /// Table 1 (must be the push policies' own).
    #[serde(default)]
    pub sheep: SheepConfig,
    /// Retargeting rule, push-state normalisation, drive offset.
    #[serde(default)]
    pub options: OptionConfig,
    /// K: record the first K scenarios of the best push policy (0: none).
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

impl StageKind for SelectorEval {
    const NAME: &'static str = shepherd_report::contract::SELECTOR_EVAL;
    const SECONDS_PER_EPISODE: f64 = 1e-2;
    const POLICIES: bool = true;
    const INPUTS: &'static [&'static str] = &["push_policy"];
    type Params = SelectorEvalParams;

    fn plan(p: &SelectorEvalParams, ctx: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        p.sheep.params.validate()?;
        p.main.validate_with("main", &p.sheep)?;
        p.options.validate()?;
        recording::validate(p.record_every)?;
        let set = ctx.eval_set("eval_set", &p.eval_set)?;
        Ok(CellWork {
            // The number of push policies is known at run time; count one policy's worth.
            episodes: u64::from(set.scenarios),
            eval_sets: vec![set.name.clone()],
        })
    }

    fn run(p: &SelectorEvalParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let candidates = cell.inputs("push_policy");
        anyhow::ensure!(
            !candidates.is_empty(),
            "cell {} has no push_policy input",
            cell.id
        );
        let seeds = cell.eval_set(&p.eval_set)?.scenario_seeds();
        let mut tables = ModeTables::new(p.options.held, p.geometry);
        let mut recorder = recording::ModeRecorder::new(p.record, "main", |k| {
            recording::meta(
                cell,
                (k, seeds[k as usize]),
                &candidates[0].id,
                p.record_every,
            )
        });
        for (rank, evaluated) in candidates.iter().enumerate() {
            let trained = push_training_cell(evaluated)?;
            // Push policies are trained over one Eq. 2 sheep. Over Strömbom's agents, whose
            // push sub-task does not exist (one agent has no neighbour), the selectors push
            // with those policies, as `mode-train`'s do; only an Eq. 2 world is held to its
            // push policies' world.
            if p.sheep.params.model == SheepModel::Eq2 {
                trained_world::check(
                    cell.id,
                    trained,
                    &[("sheep", trained_world::value(&p.sheep)?)],
                )?;
            }
            let mut push = read_push_policy(&trained.file("policy.bin"))?;
            let side = push.meta.layout.scale;
            let mut pusher = Pusher {
                policy: &mut push,
                trained_side: side,
                options: p.options,
            };
            let eval = ModeEvaluation {
                selector: Selector::Reference(p.selector),
                stream_label: &evaluated.id,
                env_params: &p.main.params,
                env_name: "main",
                sheep: &p.sheep.params,
            };
            let observer: &mut dyn EvalObserver = if rank == 0 { &mut recorder } else { &mut () };
            let evaluated = evaluate_mode_observed(&eval, &mut pusher, &seeds, observer)?;
            tables.extend(evaluated, Some(rank as u32));
            // The plan counted one set's worth of work for all the policies together.
            let share = |r: usize| (r * seeds.len() / candidates.len()) as u64;
            cell.advance(share(rank + 1) - share(rank));
        }
        tables.write(cell, &seeds)?;
        recording::write(cell, &recorder.trajectories)
    }
}
