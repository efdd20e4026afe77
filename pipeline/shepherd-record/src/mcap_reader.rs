//! Reads a `trajectories.mcap` written by [`crate::mcap_writer`] back into [`Trajectory`]s:
//! the report's episode players are drawn from the recordings the cells already wrote.
//!
//! What comes back is what the file holds: positions, actions and P_a, P_b at `f32`
//! precision (as written), rewards and the world as `f64`. Check a file's checksum before
//! decoding it: the `mcap` crate trusts the lengths it reads (see the tests). The `/scene` topic is Foxglove's
//! drawing of the same frames and is not read.

use crate::error::RecordError;
use crate::mcap_writer::{RECORDING_METADATA, SCENARIO_METADATA};
use crate::trajectory::{ActiveOption, Frame, OptionMode, Trajectory, TrajectoryMeta, WorldInfo};
use mcap::{MessageStream, Summary};
use serde::Deserialize;
use shepherd_sim::herding::Goal;
use shepherd_sim::Vec2;
use std::collections::BTreeMap;

/// A `{"x": …, "y": …}` object of the messages.
#[derive(Deserialize, Clone, Copy)]
struct Point {
    x: f64,
    y: f64,
}

#[derive(Deserialize)]
struct WorldMsg {
    scenario: usize,
    env: String,
    side: f64,
    goal_centre: Point,
    goal_radius: f64,
    n_sheep: usize,
    v_dog: f64,
}

#[derive(Deserialize)]
struct SheepMsg {
    scenario: usize,
    step: u32,
    x: Vec<f64>,
    y: Vec<f64>,
    cluster: Vec<u32>,
}

#[derive(Deserialize)]
struct DogMsg {
    scenario: usize,
    step: u32,
    position: Point,
    action: Point,
}

#[derive(Deserialize)]
struct OptionMsg {
    scenario: usize,
    step: u32,
    mode: OptionMode,
    p_a: Point,
    p_b: Point,
    tau: u32,
}

#[derive(Deserialize)]
struct MetricsMsg {
    scenario: usize,
    step: u32,
    reward: f64,
    sheep_in_goal: u32,
}

fn bad(what: impl std::fmt::Display) -> RecordError {
    RecordError::Decode(what.to_string())
}

/// A written `f32` coordinate back as the simulation's type.
fn xy(p: Point) -> Vec2 {
    Vec2 {
        x: f64::from(p.x as f32),
        y: f64::from(p.y as f32),
    }
}

fn parse<'a, T: Deserialize<'a>>(topic: &str, data: &'a [u8]) -> Result<T, RecordError> {
    serde_json::from_slice(data).map_err(|e| bad(format!("a {topic} message: {e}")))
}

/// The scenario metadata records, in scenario order.
fn scenario_metas(bytes: &[u8]) -> Result<Vec<(TrajectoryMeta, usize)>, RecordError> {
    let summary = Summary::read(bytes)?.ok_or_else(|| bad("no summary section"))?;
    let mut metas = Vec::new();
    for index in &summary.metadata_indexes {
        let record = mcap::read::metadata(bytes, index)?;
        if record.name == RECORDING_METADATA {
            continue;
        }
        if record.name != SCENARIO_METADATA {
            return Err(bad(format!("unknown metadata record {:?}", record.name)));
        }
        let m = &record.metadata;
        let get = |key: &str| {
            m.get(key)
                .cloned()
                .ok_or_else(|| bad(format!("scenario metadata without {key:?}")))
        };
        let number = |key: &str| -> Result<u64, RecordError> {
            get(key)?
                .parse()
                .map_err(|e| bad(format!("scenario metadata {key:?}: {e}")))
        };
        let meta = TrajectoryMeta {
            cell_id: get("cell_id")?,
            config_hash: get("config_hash")?,
            scenario_index: number("scenario_index")? as u32,
            scenario_seed: number("scenario_seed")?,
            policy: get("policy")?,
            record_every: number("record_every")? as u32,
        };
        metas.push((meta, number("scenario")? as usize));
    }
    metas.sort_by_key(|(_, k)| *k);
    if metas.iter().enumerate().any(|(i, (_, k))| *k != i) {
        return Err(bad("scenario metadata records are not numbered 0, 1, …"));
    }
    Ok(metas)
}

/// The trajectories of one MCAP recording, in its scenario order.
pub fn decode_mcap(bytes: &[u8]) -> Result<Vec<Trajectory>, RecordError> {
    let metas = scenario_metas(bytes)?;
    let mut worlds: Vec<Option<WorldInfo>> = vec![None; metas.len()];
    // Per scenario, frames by step: the topics of one step arrive in any order.
    let mut frames: Vec<BTreeMap<u32, Frame>> = vec![BTreeMap::new(); metas.len()];
    let slot = |k: usize| {
        if k < metas.len() {
            Ok(k)
        } else {
            Err(bad(format!(
                "a message of scenario {k}, beyond the metadata's"
            )))
        }
    };
    let empty = |step| Frame {
        step,
        sheep: Vec::new(),
        clusters: Vec::new(),
        dog: Vec2 { x: 0.0, y: 0.0 },
        action: Vec2 { x: 0.0, y: 0.0 },
        option: None,
        reward: 0.0,
        sheep_in_goal: 0,
    };
    for message in MessageStream::new(bytes)? {
        let message = message?;
        let data = &message.data[..];
        match message.channel.topic.as_str() {
            "/world" => {
                let m: WorldMsg = parse("/world", data)?;
                worlds[slot(m.scenario)?] = Some(WorldInfo {
                    env: m.env,
                    side: m.side,
                    goal: Goal {
                        centre: Vec2 {
                            x: m.goal_centre.x,
                            y: m.goal_centre.y,
                        },
                        radius: m.goal_radius,
                    },
                    n_sheep: m.n_sheep,
                    v_dog: m.v_dog,
                });
            }
            "/sheep" => {
                let m: SheepMsg = parse("/sheep", data)?;
                if m.x.len() != m.y.len() || m.x.len() != m.cluster.len() {
                    return Err(bad("a /sheep message whose columns differ in length"));
                }
                let f = frames[slot(m.scenario)?]
                    .entry(m.step)
                    .or_insert_with(|| empty(m.step));
                f.sheep =
                    m.x.iter()
                        .zip(&m.y)
                        .map(|(&x, &y)| xy(Point { x, y }))
                        .collect();
                f.clusters = m.cluster;
            }
            "/dog" => {
                let m: DogMsg = parse("/dog", data)?;
                let f = frames[slot(m.scenario)?]
                    .entry(m.step)
                    .or_insert_with(|| empty(m.step));
                f.dog = xy(m.position);
                f.action = xy(m.action);
            }
            "/option" => {
                let m: OptionMsg = parse("/option", data)?;
                let f = frames[slot(m.scenario)?]
                    .entry(m.step)
                    .or_insert_with(|| empty(m.step));
                f.option = Some(ActiveOption {
                    mode: m.mode,
                    p_a: xy(m.p_a),
                    p_b: xy(m.p_b),
                    tau: m.tau,
                });
            }
            "/metrics" => {
                let m: MetricsMsg = parse("/metrics", data)?;
                let f = frames[slot(m.scenario)?]
                    .entry(m.step)
                    .or_insert_with(|| empty(m.step));
                f.reward = m.reward;
                f.sheep_in_goal = m.sheep_in_goal;
            }
            _ => {}
        }
    }
    metas
        .into_iter()
        .zip(worlds)
        .zip(frames)
        .map(|(((meta, k), world), frames)| {
            Ok(Trajectory {
                world: world.ok_or_else(|| bad(format!("scenario {k} has no /world message")))?,
                meta,
                frames: frames.into_values().collect(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mcap_writer::encode_mcap;
    use crate::test_episodes::{small_env, strombom_trajectories};

    /// `t` as the file holds it: positions, actions and option points at `f32`.
    fn as_written(mut t: Trajectory) -> Trajectory {
        let round = |p: &mut Vec2| *p = xy(Point { x: p.x, y: p.y });
        for f in &mut t.frames {
            f.sheep.iter_mut().for_each(round);
            round(&mut f.dog);
            round(&mut f.action);
            if let Some(o) = &mut f.option {
                round(&mut o.p_a);
                round(&mut o.p_b);
            }
        }
        t
    }

    #[test]
    fn reads_back_what_was_written() {
        let trajectories = strombom_trajectories(small_env(300), &[3, 4, 5]);
        let read = decode_mcap(&encode_mcap(&trajectories).unwrap()).unwrap();
        let expected: Vec<_> = trajectories.into_iter().map(as_written).collect();
        assert_eq!(read, expected);
        assert!(read
            .iter()
            .all(|t| t.frames.iter().any(|f| f.option.is_some())));
    }

    /// Truncated and foreign bytes are errors. Flipped bytes are not tested: the `mcap`
    /// crate (0.26) trusts a chunk's recorded uncompressed size and can ask the allocator
    /// for exabytes, which aborts the process; callers check a recording's checksum (its
    /// cell manifest's) before decoding it, as the runner does for every table.
    #[test]
    fn truncated_and_foreign_bytes_are_errors() {
        let bytes = encode_mcap(&strombom_trajectories(small_env(120), &[1])).unwrap();
        for cut in [0, 8, bytes.len() / 3, bytes.len() / 2, bytes.len() - 1] {
            assert!(decode_mcap(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        assert!(decode_mcap(b"not an mcap file").is_err());
    }
}
