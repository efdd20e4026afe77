//! Episodes that play: the learned selector, drive-only and the Strömbom dog side by side on
//! the same scenarios, animated in `report.html` from the recordings their cells wrote (a
//! frame strip of each for the Markdown report).
//!
//! The rule that picks them, stated in the section: the learned selector is the run of the
//! first curriculum group (sampled modes, drive offset 0, main env) whose mean task time is
//! the group's median (the lower middle run, ties by cell id); beside it drive-only with the
//! best-ranked push policy (the one its cell records) and the Strömbom dog in the same
//! world. The scenarios are those all three cells recorded, at most [`MAX_SCENES`], in
//! scenario order.

use super::{Builder, Inputs, Study};
use crate::document::Player;
use crate::error::ReportError;
use crate::figures::{EpisodeStrip, StripLane};
use crate::group::{same_value, Who};
use crate::input::{ExperimentInput, RecordedEpisode};
use crate::runs::{cell_of, EvalRun, Runs};
use crate::table::{Table, Value};

/// The most scenarios played.
pub const MAX_SCENES: usize = 3;

/// The most frames a lane carries into the page (evenly spaced, the first and the last
/// kept): a few hundred kB of page per scenario at 50 sheep.
pub const MAX_FRAMES: usize = 400;

/// Positions are written in units of 1/[`SCALE`] field units (integers in the page).
pub const SCALE: f64 = 10.0;

/// The episodes section.
pub struct Episodes;

/// The three dogs' evaluation runs.
struct Dogs<'a> {
    learned: &'a EvalRun,
    drive: &'a EvalRun,
    strombom: &'a EvalRun,
    /// Runs in the learned group.
    group_runs: usize,
}

impl Dogs<'_> {
    fn lanes(&self) -> [(&'static str, &EvalRun); 3] {
        [
            ("learned selector", self.learned),
            ("drive-only", self.drive),
            ("Strömbom dog", self.strombom),
        ]
    }
}

fn is_main(run: &EvalRun) -> bool {
    run.env.as_deref() == Some("main")
}

fn axis_is(run: &EvalRun, key: &str, value: &str) -> bool {
    run.group
        .variant
        .get_or_default(key)
        .is_some_and(|v| same_value(v, value))
}

/// The three runs the rule picks, if the experiment has all three.
fn choose(runs: &Runs) -> Option<Dogs<'_>> {
    let learned: Vec<&EvalRun> = runs
        .mode_eval
        .iter()
        .filter(|r| {
            is_main(r)
                && r.group.who == Who::Curriculum
                && axis_is(r, "actions", "sample")
                && axis_is(r, "options.drive_offset", "0")
        })
        .collect();
    let group = learned.iter().map(|r| &r.group).min()?;
    let mut members: Vec<&EvalRun> = learned.into_iter().filter(|r| r.group == *group).collect();
    members.sort_by(|a, b| {
        a.mean_length()
            .total_cmp(&b.mean_length())
            .then_with(|| a.cell_id.cmp(&b.cell_id))
    });
    let learned = members[(members.len() - 1) / 2];
    let drive = runs
        .selector_eval
        .iter()
        .filter(|r| {
            r.group.who == Who::Selector("drive-only".into())
                && r.group.world == group.world
                && axis_is(r, "options.drive_offset", "0")
        })
        .min_by_key(|r| (r.push_policy.unwrap_or(0), r.cell_id.clone()))?;
    let strombom = runs
        .strombom_eval
        .iter()
        .find(|r| is_main(r) && r.group.world == group.world)?;
    Some(Dogs {
        learned,
        drive,
        strombom,
        group_runs: members.len(),
    })
}

/// The cells whose recordings the episodes section plays (none when the experiment lacks
/// one of the three dogs): the runner reads only these.
pub fn wanted(runs: &Runs) -> Vec<String> {
    choose(runs).map_or_else(Vec::new, |dogs| {
        dogs.lanes()
            .iter()
            .map(|(_, r)| cell_of(&r.cell_id).to_owned())
            .collect()
    })
}

/// One dog on one scenario.
pub struct Lane<'a> {
    pub label: &'static str,
    pub cell: String,
    pub success: bool,
    pub steps: f64,
    pub episode: &'a RecordedEpisode,
}

/// One scenario, three dogs.
pub struct Scene<'a> {
    pub scenario: u32,
    pub lanes: Vec<Lane<'a>>,
}

pub struct Found<'a> {
    dogs: Dogs<'a>,
    scenes: Vec<Scene<'a>>,
    record_every: u32,
}

fn outcome(run: &EvalRun, scenario: u32) -> Option<(bool, f64)> {
    let i = run.scenario.iter().position(|&s| s == u64::from(scenario))?;
    Some((run.success[i], run.length[i]))
}

fn scenes<'a>(experiment: &'a ExperimentInput, dogs: &Dogs<'_>) -> Vec<Scene<'a>> {
    let recorded = |run: &EvalRun| -> Vec<&'a RecordedEpisode> {
        experiment
            .recordings
            .get(cell_of(&run.cell_id))
            .map_or_else(Vec::new, |episodes| {
                episodes.iter().filter(|e| e.env == "main").collect()
            })
    };
    let lanes = dogs.lanes();
    let by_dog: Vec<Vec<&RecordedEpisode>> = lanes.iter().map(|(_, r)| recorded(r)).collect();
    let mut out = Vec::new();
    for first in &by_dog[0] {
        let k = first.scenario_index;
        let lanes: Option<Vec<Lane<'a>>> = lanes
            .iter()
            .zip(&by_dog)
            .map(|((label, run), episodes)| {
                let episode = *episodes.iter().find(|e| e.scenario_index == k)?;
                let (success, steps) = outcome(run, k)?;
                Some(Lane {
                    label,
                    cell: cell_of(&run.cell_id).to_owned(),
                    success,
                    steps,
                    episode,
                })
            })
            .collect();
        if let Some(lanes) = lanes {
            out.push(Scene { scenario: k, lanes });
        }
        if out.len() == MAX_SCENES {
            break;
        }
    }
    out
}

/// The step between recorded frames (the second frame's step; 1 for a one-frame episode).
fn record_every(episode: &RecordedEpisode) -> u32 {
    episode.frames.get(1).map_or(1, |f| f.step.max(1))
}

impl Study for Episodes {
    const NAME: &'static str = "episodes";
    type Findings<'a> = Option<Found<'a>>;

    fn analyse<'a>(inputs: &'a Inputs<'a>) -> Result<Self::Findings<'a>, ReportError> {
        let Some(dogs) = choose(inputs.runs) else {
            return Ok(None);
        };
        let scenes = scenes(inputs.experiment, &dogs);
        let Some(first) = scenes.first() else {
            return Ok(None);
        };
        let record_every = record_every(first.lanes[0].episode);
        Ok(Some(Found {
            dogs,
            scenes,
            record_every,
        }))
    }

    fn write(b: &mut Builder<'_>, found: &Self::Findings<'_>) -> Result<(), ReportError> {
        match found {
            Some(found) => write(b, found),
            None => Ok(()),
        }
    }
}

fn steps_text(success: bool, steps: f64) -> String {
    if success {
        format!("herded in {steps:.0} steps")
    } else {
        format!("not herded ({steps:.0} steps)")
    }
}

fn write(b: &mut Builder<'_>, found: &Found<'_>) -> Result<(), ReportError> {
    let d = &found.dogs;
    let world = d
        .learned
        .group
        .world
        .map_or_else(String::new, |w| format!(", {}", w.label()));
    b.heading(2, "Episodes side by side");
    b.paragraph(format!(
        "Three dogs on the same scenarios of the main env{world}, from the recordings their \
         cells wrote (every {}th step). Chosen by rule: the learned selector is the run of \
         the curriculum group (sampled modes, drive offset 0) whose mean task time is the \
         median of the group's {} runs, `{}`; beside it drive-only with the best-ranked push \
         policy, `{}`, and the Strömbom dog, `{}`. The scenarios are those all three cells \
         recorded, at most {MAX_SCENES}, in scenario order. In `report.html` each plays with \
         the three dogs in sync (play/pause, a step slider, speed); sheep are coloured by \
         cluster, the dog is red with its trail, and the option running is the arrow \
         P_a → P_b (orange: collect, blue: drive).",
        found.record_every,
        d.group_runs,
        cell_of(&d.learned.cell_id),
        cell_of(&d.drive.cell_id),
        cell_of(&d.strombom.cell_id),
    ));
    let mut table = Table::new(
        "episodes",
        "The scenarios played: each dog's outcome",
        &["scenario", "learned selector", "drive-only", "Strömbom dog"],
    );
    for scene in &found.scenes {
        let mut row = vec![Value::Count(scene.scenario as usize)];
        row.extend(
            scene
                .lanes
                .iter()
                .map(|l| Value::Text(steps_text(l.success, l.steps))),
        );
        table.push(row);
    }
    table.note = Some(
        "Task time in low-level steps; an episode not herded ran until its budget ended it."
            .into(),
    );
    b.table(table);
    for scene in &found.scenes {
        let stem = format!("episode_scenario_{}", scene.scenario);
        let title = format!("Scenario {}", scene.scenario);
        b.heading(3, &title);
        b.player(Player {
            id: format!("player-{}", scene.scenario),
            title: title.clone(),
            data_json: player_json(scene),
            strip: stem.clone(),
        });
        let lanes: Vec<StripLane> = scene
            .lanes
            .iter()
            .map(|l| StripLane {
                label: format!("{}: {}", l.label, steps_text(l.success, l.steps)),
                episode: l.episode.clone(),
            })
            .collect();
        b.figure(
            &EpisodeStrip { lanes },
            &stem,
            format!(
                "{title} at five moments (columns: step 0, a quarter, half and three quarters \
                 of the longest episode, and its end), one row per dog; a dog that finished \
                 earlier stays at its last frame. Sheep coloured by cluster, the dog red, the \
                 running option's P_a → P_b as an arrow."
            ),
        )?;
    }
    Ok(())
}

/// Indices of at most `max` of `n` frames, evenly spaced, the first and the last included
/// (as the recording crate thins its top views).
pub fn spread(n: usize, max: usize) -> Vec<usize> {
    if n <= max {
        return (0..n).collect();
    }
    let max = max.max(2);
    (0..max).map(|j| j * (n - 1) / (max - 1)).collect()
}

/// A position in the page's integer units.
fn q(v: f32) -> i64 {
    (f64::from(v) * SCALE).round() as i64
}

fn push_list(out: &mut String, items: impl Iterator<Item = i64>) {
    out.push('[');
    for (i, v) in items.enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str(&v.to_string());
    }
    out.push(']');
}

fn json_text(s: &str) -> String {
    serde_json::to_string(s).expect("a string serialises")
}

/// The player's data: the world, and per lane its frames' steps, dog, sheep, cluster labels
/// (0 where they did not change) and running option, positions in 1/[`SCALE`] units.
pub fn player_json(scene: &Scene<'_>) -> String {
    let world = scene.lanes[0].episode;
    let mut out = format!(
        "{{\"scale\":{SCALE},\"field\":{},\"goal\":[{},{},{}],\"lanes\":[",
        world.field_size, world.goal.0, world.goal.1, world.goal_radius
    );
    for (k, lane) in scene.lanes.iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        let frames: Vec<_> =
            spread(lane.episode.frames.len(), MAX_FRAMES)
                .into_iter()
                .map(|i| &lane.episode.frames[i])
                .collect();
        out += &format!(
            "{{\"label\":{},\"cell\":{},\"outcome\":{},\"steps\":",
            json_text(lane.label),
            json_text(&lane.cell),
            json_text(&steps_text(lane.success, lane.steps))
        );
        push_list(&mut out, frames.iter().map(|f| i64::from(f.step)));
        out += ",\"dog\":";
        push_list(&mut out, frames.iter().flat_map(|f| [q(f.dog.0), q(f.dog.1)]));
        out += ",\"sheep\":[";
        for (i, f) in frames.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            push_list(&mut out, f.sheep.iter().flat_map(|p| [q(p.0), q(p.1)]));
        }
        out += "],\"clusters\":[";
        let mut previous: Option<&Vec<u32>> = None;
        for (i, f) in frames.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            if previous == Some(&f.clusters) {
                out.push('0');
            } else {
                push_list(&mut out, f.clusters.iter().map(|&c| i64::from(c)));
            }
            previous = Some(&f.clusters);
        }
        out += "],\"option\":[";
        for (i, f) in frames.iter().enumerate() {
            if i > 0 {
                out.push(',');
            }
            match f.option {
                None => out.push('0'),
                Some(o) => push_list(
                    &mut out,
                    [i64::from(o.collect), q(o.p_a.0), q(o.p_a.1), q(o.p_b.0), q(o.p_b.1)]
                        .into_iter(),
                ),
            }
        }
        out += "]}";
    }
    out + "]}"
}
