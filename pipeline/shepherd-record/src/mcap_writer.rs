//! The MCAP recording (`trajectories.mcap`): JSON messages with `jsonschema` schemas on seven
//! topics, zstd-compressed chunks with message, chunk and metadata indexes (so readers seek),
//! and metadata records naming the cell, its config hash and each scenario's seed.
//!
//! | topic | schema | one message per |
//! |---|---|---|
//! | `/world` | `shepherd.World` | scenario (at its step 0): L, goal centre, R_G, env |
//! | `/sheep` | `shepherd.Sheep` | frame: positions (`x`, `y` columns) and cluster labels |
//! | `/dog` | `shepherd.Dog` | frame: position and action |
//! | `/option` | `shepherd.Option` | frame with an active option: mode, P_a, P_b, τ |
//! | `/metrics` | `shepherd.Metrics` | frame: reward, return so far, sheep in the goal |
//! | `/scene` | `foxglove.SceneUpdate` | frame: the field, goal, sheep by cluster, dog and trail, option arrow, for Foxglove's 3D panel ([`crate::scene`]) |
//! | `/log` | `foxglove.Log` | event: a scenario's start and end, an option starting ([`crate::log`]) |
//!
//! Frames are the trajectory's: every step, or every `record_every`-th and the last (the
//! scenario's metadata says which). Positions, the action and P_a, P_b are written as the
//! shortest text that reads back to the simulation's value rounded to `f32` (7 significant
//! digits, well below a millimetre on a 200-wide field): half the digits of an `f64`, so half
//! the bytes to format, compress and checksum. Rewards and the world stay `f64`.
//!
//! **Clock.** Log and publish times are simulation time, not wall time: one low-level step is
//! [`STEP_NANOS`] = 100 ms, so a player at 1× shows 10 steps per second. Scenarios are laid end
//! to end in index order: scenario k's step s is at `(offset_k + s) · 100 ms`, where scenario 0
//! starts at 0 and each next one starts one step after the previous one's last frame. Every
//! `shepherd.scenario` metadata record gives its scenario's start and end time.

use crate::error::RecordError;
use crate::json::JsonObject;
use crate::scene::{scene_update, SceneContext, TRAIL_FRAMES};
use crate::trajectory::Trajectory;
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions, Writer};
use std::collections::BTreeMap;
use std::io::Cursor;

/// Simulation time of one low-level step, in nanoseconds.
pub const STEP_NANOS: u64 = 100_000_000;

/// Target uncompressed chunk size: about 60 main-env steps per chunk, so a reader seeking to
/// a time decompresses little more than it needs.
pub const CHUNK_BYTES: u64 = 256 * 1024;

/// The topics, in the order their channels are added, with their schema names and files.
pub const TOPICS: [(&str, &str, &str); 7] = [
    (
        "/world",
        "shepherd.World",
        include_str!("schemas/world.json"),
    ),
    (
        "/sheep",
        "shepherd.Sheep",
        include_str!("schemas/sheep.json"),
    ),
    ("/dog", "shepherd.Dog", include_str!("schemas/dog.json")),
    (
        "/option",
        "shepherd.Option",
        include_str!("schemas/option.json"),
    ),
    (
        "/metrics",
        "shepherd.Metrics",
        include_str!("schemas/metrics.json"),
    ),
    (
        "/scene",
        "foxglove.SceneUpdate",
        include_str!("schemas/foxglove/SceneUpdate.json"),
    ),
    (
        "/log",
        "foxglove.Log",
        include_str!("schemas/foxglove/Log.json"),
    ),
];

/// Name of the metadata record describing the whole file.
pub const RECORDING_METADATA: &str = "shepherd.recording";
/// Name of the metadata record of each scenario (one per trajectory, in order).
pub const SCENARIO_METADATA: &str = "shepherd.scenario";

/// The first step of each scenario on the file's clock (see the module docs).
pub fn scenario_offsets(trajectories: &[Trajectory]) -> Vec<u64> {
    let mut next = 0u64;
    trajectories
        .iter()
        .map(|t| {
            let start = next;
            next += u64::from(t.last_step()) + 1;
            start
        })
        .collect()
}

/// Encodes `trajectories` as one MCAP file in memory.
pub fn encode_mcap(trajectories: &[Trajectory]) -> Result<Vec<u8>, RecordError> {
    let options = WriteOptions::new()
        // Level 1, the fastest: the JSON of f32 positions still compresses well at it (the
        // README's recordings section has the sizes and costs beside LZ4's,
        // `examples/measure_recording.rs` measures them).
        .compression(Some(Compression::Zstd))
        .compression_level(1)
        // The runner already runs cells in parallel; no compression threads of our own.
        .compression_threads(0)
        .chunk_size(Some(CHUNK_BYTES))
        .library(concat!("shepherd-record ", env!("CARGO_PKG_VERSION")))
        .profile("");
    let mut writer = options.create(Cursor::new(Vec::new()))?;

    let offsets = scenario_offsets(trajectories);
    write_metadata(&mut writer, trajectories, &offsets)?;

    let no_metadata = BTreeMap::new();
    let mut channels = [0u16; TOPICS.len()];
    for (channel, (topic, schema, json_schema)) in channels.iter_mut().zip(TOPICS) {
        let schema_id = writer.add_schema(schema, "jsonschema", json_schema.as_bytes())?;
        *channel = writer.add_channel(schema_id, topic, "json", &no_metadata)?;
    }
    // Indices into `TOPICS`.
    let (world, sheep, dog, option, metrics, scene, log) = (0, 1, 2, 3, 4, 5, 6);
    let mut scene_buffer = Vec::new();

    let mut sequences = [0u32; TOPICS.len()];
    let mut json = JsonObject::default();
    let mut publish = |writer: &mut Writer<Cursor<Vec<u8>>>,
                       topic: usize,
                       time: u64,
                       message: &[u8]|
     -> Result<(), RecordError> {
        sequences[topic] += 1;
        let header = MessageHeader {
            channel_id: channels[topic],
            sequence: sequences[topic],
            log_time: time,
            publish_time: time,
        };
        writer.write_to_known_channel(&header, message)?;
        Ok(())
    };

    for ((index, trajectory), &offset) in trajectories.iter().enumerate().zip(&offsets) {
        let scenario = index as u32;
        let w = &trajectory.world;
        let mut episode_return = 0.0;
        let mut trail: std::collections::VecDeque<shepherd_sim::Vec2> =
            std::collections::VecDeque::with_capacity(TRAIL_FRAMES + 1);
        let events = crate::log::events(trajectory, scenario);
        let mut events = events.iter().peekable();
        for (i, frame) in trajectory.frames.iter().enumerate() {
            let time = (offset + u64::from(frame.step)) * STEP_NANOS;
            let step = frame.step;
            if i == 0 {
                let msg = json
                    .begin()
                    .uint("scenario", scenario)
                    .str("env", &w.env)
                    .f64("side", w.side)
                    .point("goal_centre", w.goal.centre.x, w.goal.centre.y)
                    .f64("goal_radius", w.goal.radius)
                    .uint("n_sheep", w.n_sheep)
                    .f64("v_dog", w.v_dog)
                    .end();
                publish(&mut writer, world, time, msg)?;
            }
            // Sheep i is at `(x[i], y[i])` in cluster `cluster[i]`: columns rather than one
            // object per sheep, which halves the bytes to format and compress.
            let msg = json
                .begin()
                .uint("scenario", scenario)
                .uint("step", step)
                .number_array("x", frame.sheep.iter().map(|p| p.x as f32))
                .number_array("y", frame.sheep.iter().map(|p| p.y as f32))
                .uint_array("cluster", &frame.clusters)
                .end();
            publish(&mut writer, sheep, time, msg)?;
            let msg = json
                .begin()
                .uint("scenario", scenario)
                .uint("step", step)
                .point("position", frame.dog.x as f32, frame.dog.y as f32)
                .point("action", frame.action.x as f32, frame.action.y as f32)
                .end();
            publish(&mut writer, dog, time, msg)?;
            if let Some(o) = frame.option {
                let msg = json
                    .begin()
                    .uint("scenario", scenario)
                    .uint("step", step)
                    .str("mode", o.mode.name())
                    .point("p_a", o.p_a.x as f32, o.p_a.y as f32)
                    .point("p_b", o.p_b.x as f32, o.p_b.y as f32)
                    .uint("tau", o.tau)
                    .end();
                publish(&mut writer, option, time, msg)?;
            }
            episode_return += frame.reward;
            let msg = json
                .begin()
                .uint("scenario", scenario)
                .uint("step", step)
                .f64("reward", frame.reward)
                .f64("return", episode_return)
                .uint("sheep_in_goal", frame.sheep_in_goal)
                .uint("n_sheep", w.n_sheep)
                .end();
            publish(&mut writer, metrics, time, msg)?;
            if trail.len() == TRAIL_FRAMES {
                trail.pop_front();
            }
            trail.push_back(frame.dog);
            let ctx = SceneContext {
                world: w,
                scenario,
                time_ns: time,
                trail: trail.make_contiguous(),
            };
            let msg = scene_update(&mut scene_buffer, frame, &ctx);
            publish(&mut writer, scene, time, msg)?;
            while let Some(event) = events.next_if(|e| e.frame == i) {
                let msg = crate::log::log_message(time, &trajectory.meta.cell_id, &event.message);
                publish(&mut writer, log, time, &msg)?;
            }
        }
    }
    writer.finish()?;
    Ok(writer.into_inner().into_inner())
}

fn write_metadata(
    writer: &mut Writer<Cursor<Vec<u8>>>,
    trajectories: &[Trajectory],
    offsets: &[u64],
) -> Result<(), RecordError> {
    let first = trajectories.first().map(|t| &t.meta);
    let recording = BTreeMap::from([
        (
            "cell_id".to_owned(),
            first.map_or(String::new(), |m| m.cell_id.clone()),
        ),
        (
            "config_hash".to_owned(),
            first.map_or(String::new(), |m| m.config_hash.clone()),
        ),
        ("scenarios".to_owned(), trajectories.len().to_string()),
        ("step_nanos".to_owned(), STEP_NANOS.to_string()),
    ]);
    writer.write_metadata(&Metadata {
        name: RECORDING_METADATA.to_owned(),
        metadata: recording,
    })?;
    for ((index, t), &offset) in trajectories.iter().enumerate().zip(offsets) {
        let first_step = t.frames.first().map_or(0, |f| f.step);
        let entries = BTreeMap::from([
            ("cell_id".to_owned(), t.meta.cell_id.clone()),
            ("config_hash".to_owned(), t.meta.config_hash.clone()),
            ("scenario".to_owned(), index.to_string()),
            (
                "scenario_index".to_owned(),
                t.meta.scenario_index.to_string(),
            ),
            ("scenario_seed".to_owned(), t.meta.scenario_seed.to_string()),
            ("policy".to_owned(), t.meta.policy.clone()),
            ("record_every".to_owned(), t.meta.record_every.to_string()),
            ("env".to_owned(), t.world.env.clone()),
            ("frames".to_owned(), t.frames.len().to_string()),
            (
                "start_time_ns".to_owned(),
                ((offset + u64::from(first_step)) * STEP_NANOS).to_string(),
            ),
            (
                "end_time_ns".to_owned(),
                ((offset + u64::from(t.last_step())) * STEP_NANOS).to_string(),
            ),
        ]);
        writer.write_metadata(&Metadata {
            name: SCENARIO_METADATA.to_owned(),
            metadata: entries,
        })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_episodes::{small_env, strombom_trajectories};
    use mcap::{MessageStream, Summary};
    use serde_json::Value;
    use std::collections::HashMap;

    #[test]
    fn reads_back_with_schemas_counts_times_and_the_simulated_positions() {
        let trajectories = strombom_trajectories(small_env(400), &[5, 6]);
        let bytes = encode_mcap(&trajectories).unwrap();

        let summary = Summary::read(&bytes).unwrap().expect("a summary section");
        let stats = summary.stats.as_ref().unwrap();
        assert_eq!(summary.schemas.len(), TOPICS.len());
        for schema in summary.schemas.values() {
            assert_eq!(schema.encoding, "jsonschema");
            let (_, _, text) = TOPICS
                .iter()
                .find(|(_, name, _)| *name == schema.name)
                .unwrap();
            assert_eq!(&*schema.data, text.as_bytes());
            let parsed: Value = serde_json::from_slice(&schema.data).unwrap();
            assert_eq!(parsed["title"], schema.name.as_str());
        }
        assert!(!summary.chunk_indexes.is_empty());
        assert!(summary
            .chunk_indexes
            .iter()
            .all(|c| !c.message_index_offsets.is_empty()));
        assert_eq!(stats.metadata_count as usize, 1 + trajectories.len());

        // Counts per topic.
        let frames: usize = trajectories.iter().map(|t| t.frames.len()).sum();
        let options: usize = trajectories
            .iter()
            .flat_map(|t| &t.frames)
            .filter(|f| f.option.is_some())
            .count();
        let mut counts: HashMap<String, usize> = HashMap::new();
        let mut last_time = 0;
        let mut by_topic: HashMap<String, Vec<Value>> = HashMap::new();
        for message in MessageStream::new(&bytes).unwrap() {
            let message = message.unwrap();
            assert_eq!(message.channel.message_encoding, "json");
            assert_eq!(message.log_time, message.publish_time);
            assert!(message.log_time >= last_time, "log times go forward");
            last_time = message.log_time;
            *counts.entry(message.channel.topic.clone()).or_default() += 1;
            let value: Value = serde_json::from_slice(&message.data).unwrap();
            by_topic
                .entry(message.channel.topic.clone())
                .or_default()
                .push(value);
        }
        assert_eq!(counts["/world"], trajectories.len());
        assert_eq!(counts["/sheep"], frames);
        assert_eq!(counts["/dog"], frames);
        assert_eq!(counts["/metrics"], frames);
        assert_eq!(counts["/option"], options);
        let events: usize = trajectories
            .iter()
            .enumerate()
            .map(|(k, t)| crate::log::events(t, k as u32).len())
            .sum();
        assert_eq!(counts["/log"], events);
        assert_eq!(stats.message_count as usize, counts.values().sum::<usize>());

        // Positions are the simulation's.
        let sheep_msgs = &by_topic["/sheep"];
        let dog_msgs = &by_topic["/dog"];
        let mut i = 0;
        for (k, t) in trajectories.iter().enumerate() {
            for f in &t.frames {
                let (s, d) = (&sheep_msgs[i], &dog_msgs[i]);
                assert_eq!(s["scenario"], k);
                assert_eq!(s["step"], f.step);
                let (x, y) = (s["x"].as_array().unwrap(), s["y"].as_array().unwrap());
                let cluster = s["cluster"].as_array().unwrap();
                assert_eq!(x.len(), f.sheep.len());
                assert_eq!((y.len(), cluster.len()), (f.sheep.len(), f.sheep.len()));
                // As f32, to the bit.
                let f32_of = |v: &Value| v.as_f64().unwrap() as f32;
                for (i, p) in f.sheep.iter().enumerate() {
                    assert_eq!(f32_of(&x[i]).to_bits(), (p.x as f32).to_bits());
                    assert_eq!(f32_of(&y[i]).to_bits(), (p.y as f32).to_bits());
                    assert_eq!(cluster[i], f.clusters[i]);
                }
                assert_eq!(f32_of(&d["position"]["x"]), f.dog.x as f32);
                assert_eq!(f32_of(&d["position"]["y"]), f.dog.y as f32);
                assert_eq!(f32_of(&d["action"]["x"]), f.action.x as f32);
                i += 1;
            }
        }
        let world = &by_topic["/world"][1];
        assert_eq!(
            world["goal_radius"].as_f64().unwrap(),
            trajectories[1].world.goal.radius
        );
        assert_eq!(
            world["goal_centre"]["x"].as_f64().unwrap(),
            trajectories[1].world.goal.centre.x
        );
        let last_metrics = by_topic["/metrics"].last().unwrap();
        let last = trajectories[1].frames.last().unwrap();
        assert_eq!(last_metrics["sheep_in_goal"], last.sheep_in_goal);
        assert!(
            (last_metrics["return"].as_f64().unwrap() - trajectories[1].episode_return()).abs()
                < 1e-9
        );
    }

    #[test]
    fn the_clock_and_the_metadata_name_each_scenario() {
        let trajectories = strombom_trajectories(small_env(200), &[1, 2, 3]);
        let bytes = encode_mcap(&trajectories).unwrap();
        let summary = Summary::read(&bytes).unwrap().unwrap();
        let records: Vec<_> = summary
            .metadata_indexes
            .iter()
            .map(|index| mcap::read::metadata(&bytes, index).unwrap())
            .collect();
        assert_eq!(records[0].name, RECORDING_METADATA);
        assert_eq!(records[0].metadata["cell_id"], "baseline-eval/simplified");
        assert_eq!(records[0].metadata["config_hash"], "0123abcd");
        let offsets = scenario_offsets(&trajectories);
        assert_eq!(offsets[0], 0);
        for (k, (record, t)) in records[1..].iter().zip(&trajectories).enumerate() {
            assert_eq!(record.name, SCENARIO_METADATA);
            assert_eq!(
                record.metadata["scenario_seed"],
                t.meta.scenario_seed.to_string()
            );
            assert_eq!(record.metadata["config_hash"], "0123abcd");
            let start: u64 = record.metadata["start_time_ns"].parse().unwrap();
            let end: u64 = record.metadata["end_time_ns"].parse().unwrap();
            assert_eq!(start, offsets[k] * STEP_NANOS);
            assert_eq!(end, (offsets[k] + u64::from(t.last_step())) * STEP_NANOS);
            if k + 1 < trajectories.len() {
                assert_eq!(offsets[k + 1], offsets[k] + u64::from(t.last_step()) + 1);
            }
        }
        // Per topic, times strictly increase: one message per topic and step (`/log` has
        // one per event, several may share a frame's time).
        let mut last: HashMap<String, u64> = HashMap::new();
        for message in MessageStream::new(&bytes).unwrap() {
            let message = message.unwrap();
            if let Some(&previous) = last.get(&message.channel.topic) {
                if message.channel.topic == "/log" {
                    assert!(message.log_time >= previous);
                } else {
                    assert!(message.log_time > previous);
                }
            }
            last.insert(message.channel.topic.clone(), message.log_time);
        }
    }

    #[test]
    fn indexed_reads_seek_to_a_chunk() {
        // Enough frames for several chunks; a reader that only knows the summary finds the
        // chunk holding a given time and reads just that chunk.
        let trajectories = strombom_trajectories(small_env(1500), &[9]);
        let bytes = encode_mcap(&trajectories).unwrap();
        let summary = Summary::read(&bytes).unwrap().unwrap();
        assert!(
            summary.chunk_indexes.len() > 1,
            "{} chunks",
            summary.chunk_indexes.len()
        );
        let target = u64::from(trajectories[0].last_step() / 2) * STEP_NANOS;
        let chunk = summary
            .chunk_indexes
            .iter()
            .find(|c| c.message_start_time <= target && target <= c.message_end_time)
            .unwrap();
        let step = (target / STEP_NANOS) as usize;
        let expected = &trajectories[0].frames[step];
        let found = summary
            .stream_chunk(&bytes, chunk)
            .unwrap()
            .map(Result::unwrap)
            .find(|m| m.channel.topic == "/dog" && m.log_time == target)
            .unwrap();
        let value: Value = serde_json::from_slice(&found.data).unwrap();
        assert_eq!(
            value["position"]["x"].as_f64().unwrap() as f32,
            expected.dog.x as f32
        );
    }

    #[test]
    fn encoding_is_deterministic() {
        let trajectories = strombom_trajectories(small_env(100), &[4]);
        assert_eq!(
            encode_mcap(&trajectories).unwrap(),
            encode_mcap(&trajectories).unwrap()
        );
    }

    #[test]
    fn an_empty_cell_still_makes_a_valid_file() {
        let bytes = encode_mcap(&[]).unwrap();
        let summary = Summary::read(&bytes).unwrap().unwrap();
        assert_eq!(summary.stats.unwrap().message_count, 0);
        assert_eq!(MessageStream::new(&bytes).unwrap().count(), 0);
    }
}
