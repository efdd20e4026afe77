//! The Rerun recording (`trajectories.rrd`, Rerun SDK 0.36): one recording per scenario in one
//! file, all under the application id [`APP_ID`], each on a `step` timeline.
//!
//! One recording per scenario rather than one entity subtree per scenario: the scenarios have
//! different goals and flocks on the same field, so subtrees would overlap in a single 2D view
//! (or need a hand-made blueprint per cell), and their `step` timelines would share one
//! slider. As separate recordings, the viewer's default layout shows each scenario alone —
//! a 2D view of the field and time-series plots of the metrics — with the same layout for
//! every scenario and the recording list to switch between them.
//!
//! Entities of every recording ([`ENTITY_PATHS`]):
//!
//! | path | archetype | rows |
//! |---|---|---|
//! | `field` | Boxes2D, static | the boundary `[0, L]²` |
//! | `goal` | Ellipses2D, static | the goal disc (P_G, R_G) |
//! | `sheep` | Points2D | one per frame, coloured by cluster label |
//! | `dog` | Points2D | one per frame |
//! | `dog/action` | Arrows2D | one per frame: the step the dog took, `V_β · a` |
//! | `option/push` | Arrows2D | one per frame: P_a → P_b, labelled `mode τ` (empty without an option) |
//! | `metrics/reward`, `metrics/return`, `metrics/sheep_in_goal` | Scalars | one per frame |
//!
//! Positions are the simulation's, in field units; Rerun's 2D views draw y downwards, so the
//! field appears mirrored top to bottom relative to the README figure.
//!
//! The data is sent in columns (one chunk per entity and recording) and encoded in memory, then
//! written atomically, so every I/O error comes back to the caller.

use crate::error::RecordError;
use crate::trajectory::{OptionMode, Trajectory};
use re_sdk::log::TimeColumn;
use re_sdk::sink::MemorySinkStorage;
use re_sdk::{RecordingStream, RecordingStreamBuilder};
use re_sdk_types::archetypes::{Arrows2D, Boxes2D, Ellipses2D, Points2D, Scalars};
use re_sdk_types::components::Color;

/// The application id of every recording (the viewer groups recordings by it).
pub const APP_ID: &str = "shepherd";

/// The timeline every temporal entity is logged on: low-level steps.
pub const TIMELINE: &str = "step";

/// The entity paths of each recording.
pub const ENTITY_PATHS: [&str; 9] = [
    "field",
    "goal",
    "sheep",
    "dog",
    "dog/action",
    "option/push",
    "metrics/reward",
    "metrics/return",
    "metrics/sheep_in_goal",
];

/// Cluster colours (Tableau 10); label `k` gets colour `k mod 10`.
const CLUSTER_COLOURS: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

fn cluster_colour(label: u32) -> Color {
    let (r, g, b) = CLUSTER_COLOURS[label as usize % CLUSTER_COLOURS.len()];
    Color::from_rgb(r, g, b)
}

fn mode_colour(mode: OptionMode) -> Color {
    match mode {
        OptionMode::Collect => Color::from_rgb(230, 85, 13),
        OptionMode::Drive => Color::from_rgb(49, 130, 189),
        OptionMode::Push => Color::from_rgb(117, 107, 177),
    }
}

fn rerun_error(e: impl std::fmt::Display) -> RecordError {
    RecordError::Rerun(e.to_string())
}

/// The viewer's name for a trajectory's recording.
pub fn recording_name(t: &Trajectory) -> String {
    format!(
        "{} · scenario {} (seed {}) · {}",
        t.meta.cell_id, t.meta.scenario_index, t.meta.scenario_seed, t.meta.policy
    )
}

/// Encodes `trajectories` as one .rrd file (one recording each) in memory.
pub fn encode_rrd(trajectories: &[Trajectory]) -> Result<Vec<u8>, RecordError> {
    let mut storages: Vec<MemorySinkStorage> = Vec::with_capacity(trajectories.len());
    for t in trajectories {
        let (rec, storage) = RecordingStreamBuilder::new(APP_ID)
            .recording_name(recording_name(t))
            // Ignore the `RERUN` environment variable: the caller asked for a file.
            .enabled(true)
            .memory()
            .map_err(rerun_error)?;
        log_trajectory(&rec, t)?;
        storages.push(storage);
    }
    let sinks: Vec<&MemorySinkStorage> = storages.iter().collect();
    MemorySinkStorage::concat_memory_sinks_as_bytes(&sinks).map_err(rerun_error)
}

fn log_trajectory(rec: &RecordingStream, t: &Trajectory) -> Result<(), RecordError> {
    let w = &t.world;
    let l = w.side as f32;
    // Sizes in field units, readable at L = 50 and at L = 200.
    let sheep_radius = (l / 200.0).max(0.3);
    rec.log_static(
        "field",
        &Boxes2D::from_mins_and_sizes([(0.0, 0.0)], [(l, l)])
            .with_colors([Color::from_rgb(90, 90, 90)])
            .with_labels(["field"]),
    )
    .map_err(rerun_error)?;
    let (gx, gy, r) = (
        w.goal.centre.x as f32,
        w.goal.centre.y as f32,
        w.goal.radius as f32,
    );
    rec.log_static(
        "goal",
        &Ellipses2D::from_centers_and_half_sizes([(gx, gy)], [(r, r)])
            .with_colors([Color::from_rgb(44, 160, 44)])
            .with_labels(["goal"]),
    )
    .map_err(rerun_error)?;
    rec.log_static(
        "sheep",
        &Points2D::update_fields().with_radii([sheep_radius]),
    )
    .map_err(rerun_error)?;
    rec.log_static(
        "dog",
        &Points2D::update_fields()
            .with_radii([2.0 * sheep_radius])
            .with_colors([Color::from_rgb(20, 20, 20)])
            .with_labels(["dog"]),
    )
    .map_err(rerun_error)?;

    let frames = &t.frames;
    let steps = || TimeColumn::new_sequence(TIMELINE, frames.iter().map(|f| i64::from(f.step)));
    let xy = |p: shepherd_sim::Vec2| (p.x as f32, p.y as f32);

    let sheep = Points2D::update_fields()
        .with_positions(frames.iter().flat_map(|f| f.sheep.iter().map(|&p| xy(p))))
        .with_colors(
            frames
                .iter()
                .flat_map(|f| f.clusters.iter().map(|&c| cluster_colour(c))),
        )
        .columns(frames.iter().map(|f| f.sheep.len()))
        .map_err(rerun_error)?;
    rec.send_columns("sheep", [steps()], sheep)
        .map_err(rerun_error)?;

    let dog = Points2D::update_fields()
        .with_positions(frames.iter().map(|f| xy(f.dog)))
        .columns_of_unit_batches()
        .map_err(rerun_error)?;
    rec.send_columns("dog", [steps()], dog)
        .map_err(rerun_error)?;

    let v_dog = w.v_dog;
    let action = Arrows2D::update_fields()
        .with_origins(frames.iter().map(|f| xy(f.dog - f.action * v_dog)))
        .with_vectors(frames.iter().map(|f| xy(f.action * v_dog)))
        .columns_of_unit_batches()
        .map_err(rerun_error)?;
    rec.send_columns("dog/action", [steps()], action)
        .map_err(rerun_error)?;

    let options = || frames.iter().filter_map(|f| f.option);
    let push = Arrows2D::update_fields()
        .with_origins(options().map(|o| xy(o.p_a)))
        .with_vectors(options().map(|o| xy(o.p_b - o.p_a)))
        .with_colors(options().map(|o| mode_colour(o.mode)))
        .with_labels(options().map(|o| format!("{} τ={}", o.mode.name(), o.tau)))
        .columns(frames.iter().map(|f| usize::from(f.option.is_some())))
        .map_err(rerun_error)?;
    rec.send_columns("option/push", [steps()], push)
        .map_err(rerun_error)?;

    let mut episode_return = 0.0;
    let returns: Vec<f64> = frames
        .iter()
        .map(|f| {
            episode_return += f.reward;
            episode_return
        })
        .collect();
    let series: [(&str, Vec<f64>); 3] = [
        ("metrics/reward", frames.iter().map(|f| f.reward).collect()),
        ("metrics/return", returns),
        (
            "metrics/sheep_in_goal",
            frames.iter().map(|f| f64::from(f.sheep_in_goal)).collect(),
        ),
    ];
    for (path, values) in series {
        let column = Scalars::update_fields()
            .with_scalars(values)
            .columns_of_unit_batches()
            .map_err(rerun_error)?;
        rec.send_columns(path, [steps()], column)
            .map_err(rerun_error)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_episodes::{small_env, strombom_trajectories};
    use re_log_encoding::DecoderApp;
    use re_sdk::log::{Chunk, LogMsg};
    use std::collections::{BTreeMap, BTreeSet};

    /// Temporal and static rows of one entity path.
    #[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
    struct Rows {
        temporal: usize,
        fixed: usize,
    }

    /// Rows per entity path, per recording (store id), as the SDK's own decoder reads them.
    fn rows_by_recording(bytes: &[u8]) -> BTreeMap<String, BTreeMap<String, Rows>> {
        let mut out: BTreeMap<String, BTreeMap<String, Rows>> = BTreeMap::new();
        for msg in DecoderApp::decode_lazy(bytes) {
            let msg = msg.expect("a valid .rrd stream");
            if let LogMsg::ArrowMsg(store, arrow) = msg {
                let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
                let rows = out
                    .entry(format!("{store:?}"))
                    .or_default()
                    .entry(chunk.entity_path().to_string())
                    .or_default();
                if chunk.is_static() {
                    rows.fixed += chunk.num_rows();
                } else {
                    assert!(chunk.timelines().keys().any(|t| t.as_str() == TIMELINE));
                    rows.temporal += chunk.num_rows();
                }
            }
        }
        out
    }

    #[test]
    fn decodes_with_the_sdk_decoder_into_one_recording_per_scenario() {
        let trajectories = strombom_trajectories(small_env(300), &[11, 12, 13]);
        let bytes = encode_rrd(&trajectories).unwrap();
        let recordings = rows_by_recording(&bytes);
        assert_eq!(recordings.len(), trajectories.len());

        let mut expected: Vec<usize> = trajectories.iter().map(|t| t.frames.len()).collect();
        let mut seen = Vec::new();
        for rows in recordings.values() {
            let paths: BTreeSet<&str> = rows.keys().map(String::as_str).collect();
            for path in ENTITY_PATHS {
                assert!(
                    paths.contains(format!("/{path}").as_str()),
                    "{path} in {paths:?}"
                );
            }
            let frames = rows["/sheep"].temporal;
            for path in ENTITY_PATHS {
                let r = rows[&format!("/{path}")];
                match path {
                    "field" | "goal" => assert_eq!(
                        r,
                        Rows {
                            temporal: 0,
                            fixed: 1
                        },
                        "{path}"
                    ),
                    "sheep" | "dog" => assert_eq!(
                        r,
                        Rows {
                            temporal: frames,
                            fixed: 1
                        },
                        "{path}"
                    ),
                    _ => assert_eq!(
                        r,
                        Rows {
                            temporal: frames,
                            fixed: 0
                        },
                        "{path}"
                    ),
                }
            }
            seen.push(frames);
        }
        expected.sort_unstable();
        seen.sort_unstable();
        assert_eq!(seen, expected);
    }

    #[test]
    fn recordings_are_named_after_the_cell_and_scenario() {
        let trajectories = strombom_trajectories(small_env(50), &[21]);
        assert_eq!(
            recording_name(&trajectories[0]),
            "baseline-eval/simplified · scenario 0 (seed 21) · strombom"
        );
        let bytes = encode_rrd(&trajectories).unwrap();
        let infos: Vec<_> = DecoderApp::decode_lazy(bytes.as_slice())
            .map(Result::unwrap)
            .filter_map(|m| match m {
                LogMsg::SetStoreInfo(info) => Some(info.info.application_id().to_string()),
                _ => None,
            })
            .collect();
        assert!(
            !infos.is_empty() && infos.iter().all(|a| a == APP_ID),
            "{infos:?}"
        );
    }
}
