//! `strombom-2014`: Strömbom et al. (2014)'s shepherd on their own agents (docs/model.md
//! §9), the check that our Strömbom dog is their algorithm. A cell is one (N, n, reading)
//! of the model run once per scenario of an eval set: scenario `i`'s seed draws the start
//! and the motion, so cells of the same N share their starts across n and readings
//! (paired). One row per run in `runs.parquet` (the contract's `STROMBOM_2014_RUNS`); with
//! `tracks = true`, the paths of the first successful and the first failed run in
//! `tracks.parquet`, for the report's top views.

use crate::stage::{CellRun, CellWork, PlanContext, StageKind};
use polars::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use shepherd_report::contract;
use shepherd_sim::streams::{derive_seed, stream};
use shepherd_sim::strombom2014::{
    draw_start, draw_start_at_distance, run_episode_from, GrazingRepulsion, GrazingStep,
    ShepherdMode, StandingHeading, Strombom2014Params, Strombom2014Preset, Strombom2014World,
    SuccessCriterion, UpdateOrder,
};
use shepherd_sim::{ParamError, Vec2};

/// The stage kind.
pub struct Strombom2014;

/// Where a run starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema, Default)]
#[serde(rename_all = "kebab-case")]
pub enum StartRule {
    /// The paper's: agents uniform in the upper-right quarter of the 150 × 150 initial
    /// field, the shepherd in the lower-left one, the target at the corner.
    #[default]
    Quarter,
    /// The distance study's: a collected flock (the disc of radius f(N)) whose centre is
    /// `distance` from the target, the shepherd at the driving distance beside it.
    Distance,
}

/// `[stage.params]` of a `strombom-2014` stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Strombom2014StageParams {
    /// The runs: a name declared under `[eval_sets]`, one run per scenario.
    pub eval_set: String,
    /// Table 1's values: `"table1"` (r_s = 65) or `"fig3-rs45"` (r_s = 45).
    #[serde(default)]
    pub preset: Strombom2014Preset,
    /// r_s, the shepherd detection distance, instead of the preset's (positive).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub r_s: Option<f64>,
    /// N: the number of agents.
    #[serde(default = "default_agents")]
    pub n_agents: usize,
    /// n: the nearest neighbours each agent is attracted to, 1 ≤ n ≤ N − 1.
    #[serde(default = "default_nearest")]
    pub n_nearest: usize,
    /// When the flock counts as herded: `"centre-of-mass"` or `"every-agent"` within 10.
    #[serde(default)]
    pub success: SuccessCriterion,
    /// A grazing step's direction: `"random-direction"` or `"inertial"`.
    #[serde(default)]
    pub grazing_step: GrazingStep,
    /// Repulsion between agents beyond r_s: `"always"`, `"when-grazing"` or `"off"`.
    #[serde(default)]
    pub grazing_repulsion: GrazingRepulsion,
    /// The heading an agent keeps after standing: `"keep"` or `"clear"`.
    #[serde(default)]
    pub standing_heading: StandingHeading,
    /// Who moves first in a step: `"shepherd-first"` or `"agents-first"`.
    #[serde(default)]
    pub update_order: UpdateOrder,
    /// The time limit in steps.
    #[serde(default = "default_max_steps")]
    pub max_steps: u32,
    /// `"quarter"` (the paper's start) or `"distance"` (the distance study's).
    #[serde(default)]
    pub start: StartRule,
    /// l: the flock's distance from the target under `start = "distance"` (positive).
    #[serde(default)]
    pub distance: f64,
    /// Write the paths of the first successful and the first failed run (`tracks.parquet`).
    #[serde(default)]
    pub tracks: bool,
    /// The paths' stride in steps (and the last step).
    #[serde(default = "default_track_every")]
    pub track_every: u32,
}

fn default_agents() -> usize {
    46
}

fn default_nearest() -> usize {
    45
}

fn default_max_steps() -> u32 {
    8_000
}

fn default_track_every() -> u32 {
    20
}

impl Strombom2014StageParams {
    /// The model's parameters: the preset with this cell's N, n, readings and time limit.
    pub fn model(&self) -> Strombom2014Params {
        let preset = Strombom2014Params::preset(self.preset, self.n_agents, self.n_nearest);
        Strombom2014Params {
            r_s: self.r_s.unwrap_or(preset.r_s),
            success: self.success,
            grazing_step: self.grazing_step,
            grazing_repulsion: self.grazing_repulsion,
            standing_heading: self.standing_heading,
            update_order: self.update_order,
            max_steps: self.max_steps,
            ..preset
        }
    }
}

/// A model key as the spec writes it (`strombom_2014.n_nearest` → `n_nearest`).
fn unprefixed(e: ParamError) -> ParamError {
    match e.parameter.strip_prefix("strombom_2014.") {
        Some(key) => ParamError {
            parameter: key.to_string(),
            ..e
        },
        None => e,
    }
}

impl StageKind for Strombom2014 {
    const NAME: &'static str = contract::STROMBOM_2014;
    const SECONDS_PER_EPISODE: f64 = 0.1;
    type Params = Strombom2014StageParams;

    fn plan(p: &Strombom2014StageParams, ctx: &PlanContext<'_>) -> Result<CellWork, ParamError> {
        p.model().validate().map_err(unprefixed)?;
        match p.start {
            StartRule::Distance if !(p.distance.is_finite() && p.distance > 0.0) => {
                return Err(ParamError::new(
                    "distance",
                    p.distance,
                    "must be a positive distance under start = \"distance\"",
                ));
            }
            StartRule::Quarter if p.distance != 0.0 => {
                return Err(ParamError::new(
                    "distance",
                    p.distance,
                    "is read only under start = \"distance\"",
                ));
            }
            _ => {}
        }
        if p.track_every == 0 {
            return Err(ParamError::new("track_every", 0, "must be at least 1"));
        }
        let set = ctx.eval_set("eval_set", &p.eval_set)?;
        Ok(CellWork {
            episodes: u64::from(set.scenarios),
            eval_sets: vec![set.name.clone()],
        })
    }

    fn run(p: &Strombom2014StageParams, cell: &CellRun<'_>) -> anyhow::Result<()> {
        let seeds = cell.eval_set(&p.eval_set)?.scenario_seeds();
        let model = p.model();
        let mut rows = Runs::default();
        let mut tracks = Tracks::default();
        let mut tracked = [false, false];
        for (run, &seed) in seeds.iter().enumerate() {
            let mut rng = stream(derive_seed(seed, "strombom-2014/start"));
            let start = match p.start {
                StartRule::Quarter => draw_start(&model, &mut rng),
                StartRule::Distance => draw_start_at_distance(&model, p.distance, &mut rng),
            };
            let mut path = Vec::new();
            let (mut collecting, mut moving) = (0u32, 0u32);
            let mut step = 0u32;
            let outcome = run_episode_from(&model, &start, seed, |w: &Strombom2014World| {
                match w.mode {
                    ShepherdMode::Collect => (collecting, moving) = (collecting + 1, moving + 1),
                    ShepherdMode::Drive => moving += 1,
                    ShepherdMode::Stand => {}
                }
                if p.tracks && step.is_multiple_of(p.track_every) {
                    path.push((step, frame(w)));
                }
                step += 1;
            })?;
            if p.tracks && !tracked[usize::from(outcome.success)] {
                tracked[usize::from(outcome.success)] = true;
                if path.last().map(|(s, _)| *s) != Some(outcome.steps) {
                    let mut last = outcome.agents.clone();
                    last.push(outcome.shepherd);
                    path.push((outcome.steps, last));
                }
                tracks.push(run as u32, outcome.success, &path);
            }
            let centre = outcome.agents.iter().fold(Vec2::ZERO, |s, &a| s + a)
                * (1.0 / outcome.agents.len() as f64);
            rows.run.push(run as u32);
            rows.seed.push(seed);
            rows.success.push(outcome.success);
            rows.steps.push(outcome.steps);
            rows.final_distance.push(centre.distance(start.target));
            rows.collect_share.push(if moving == 0 {
                0.0
            } else {
                f64::from(collecting) / f64::from(moving)
            });
            cell.advance(1);
        }
        let mut table = df!(
            "run" => rows.run,
            "scenario_seed" => rows.seed,
            "success" => rows.success,
            "steps" => rows.steps,
            "final_distance" => rows.final_distance,
            "collect_share" => rows.collect_share,
        )?;
        cell.write_table(&contract::STROMBOM_2014_RUNS, &mut table)?;
        if p.tracks {
            let mut table = df!(
                "run" => tracks.run,
                "success" => tracks.success,
                "step" => tracks.step,
                "index" => tracks.index,
                "x" => tracks.x,
                "y" => tracks.y,
            )?;
            cell.write_table(&contract::STROMBOM_2014_TRACKS, &mut table)?;
        }
        Ok(())
    }
}

/// The agents' positions and then the shepherd's.
fn frame(w: &Strombom2014World) -> Vec<Vec2> {
    let mut f = w.agents.clone();
    f.push(w.shepherd);
    f
}

#[derive(Default)]
struct Runs {
    run: Vec<u32>,
    seed: Vec<u64>,
    success: Vec<bool>,
    steps: Vec<u32>,
    final_distance: Vec<f64>,
    collect_share: Vec<f64>,
}

#[derive(Default)]
struct Tracks {
    run: Vec<u32>,
    success: Vec<bool>,
    step: Vec<u32>,
    index: Vec<u32>,
    x: Vec<f64>,
    y: Vec<f64>,
}

impl Tracks {
    fn push(&mut self, run: u32, success: bool, path: &[(u32, Vec<Vec2>)]) {
        for (step, points) in path {
            for (index, p) in points.iter().enumerate() {
                self.run.push(run);
                self.success.push(success);
                self.step.push(*step);
                self.index.push(index as u32);
                self.x.push(p.x);
                self.y.push(p.y);
            }
        }
    }
}
