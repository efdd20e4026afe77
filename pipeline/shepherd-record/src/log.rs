//! The `/log` topic: `foxglove.Log` messages (Foxglove's JSON encoding, the schema as
//! `@foxglove/schemas` 2.1.0 publishes it) for an episode's events, so Foxglove's Log panel
//! lists them on the recording's clock: each scenario's start (its flock's clusters), each
//! option that starts between two recorded frames (its mode, its first step, P_a → P_b) and
//! each scenario's end (sheep in the goal).

use crate::trajectory::{Frame, Trajectory};
use std::collections::BTreeSet;

/// `foxglove.LogLevel` INFO.
const INFO: u8 = 2;

/// One event: the recorded frame it is logged at (an index into the trajectory's frames)
/// and its text.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub frame: usize,
    pub message: String,
}

fn clusters(frame: &Frame) -> usize {
    frame.clusters.iter().collect::<BTreeSet<_>>().len()
}

/// Whether the option of `frame` started after `previous` (a new mode, or fewer steps in
/// it than have passed since `previous`).
fn starts_option(previous: &Frame, frame: &Frame) -> bool {
    match (previous.option, frame.option) {
        (_, None) => false,
        (None, Some(_)) => true,
        (Some(a), Some(b)) => a.mode != b.mode || b.tau <= frame.step - previous.step,
    }
}

/// The events of `t`, scenario `scenario` of its recording, in frame order.
pub fn events(t: &Trajectory, scenario: u32) -> Vec<Event> {
    let mut out = Vec::new();
    let Some(first) = t.frames.first() else {
        return out;
    };
    out.push(Event {
        frame: 0,
        message: format!(
            "scenario {scenario} (evaluation scenario {}, seed {}) starts: {} sheep in {} \
             cluster(s), {} env",
            t.meta.scenario_index,
            t.meta.scenario_seed,
            t.world.n_sheep,
            clusters(first),
            t.world.env
        ),
    });
    for (i, pair) in t.frames.windows(2).enumerate() {
        let frame = &pair[1];
        if let (true, Some(o)) = (starts_option(&pair[0], frame), frame.option) {
            out.push(Event {
                frame: i + 1,
                message: format!(
                    "{} from step {}: P_a ({:.1}, {:.1}) → P_b ({:.1}, {:.1})",
                    o.mode.name(),
                    frame.step + 1 - o.tau.min(frame.step + 1),
                    o.p_a.x,
                    o.p_a.y,
                    o.p_b.x,
                    o.p_b.y
                ),
            });
        }
    }
    let last = t.frames.len() - 1;
    let end = &t.frames[last];
    out.push(Event {
        frame: last,
        message: format!(
            "scenario {scenario} ends at step {}: {} of {} sheep in the goal, {} cluster(s)",
            end.step,
            end.sheep_in_goal,
            t.world.n_sheep,
            clusters(end)
        ),
    });
    out
}

/// The JSON of one `foxglove.Log` message at `time_ns` on the recording's clock.
pub fn log_message(time_ns: u64, name: &str, message: &str) -> Vec<u8> {
    serde_json::to_vec(&serde_json::json!({
        "timestamp": {"sec": time_ns / 1_000_000_000, "nsec": time_ns % 1_000_000_000},
        "level": INFO,
        "message": message,
        "name": name,
        "file": "",
        "line": 0,
    }))
    .expect("a JSON value serialises")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_episodes::{small_env, strombom_trajectories};

    #[test]
    fn a_scenario_starts_switches_options_and_ends() {
        let t = &strombom_trajectories(small_env(300), &[4])[0];
        let events = events(t, 0);
        assert!(events[0]
            .message
            .starts_with("scenario 0 (evaluation scenario 0, seed 4)"));
        assert_eq!(events[0].frame, 0);
        let last = events.last().unwrap();
        assert_eq!(last.frame, t.frames.len() - 1);
        assert!(last
            .message
            .contains(&format!("ends at step {}", t.last_step())));
        // Every logged option start is a new mode or a fresh τ; frames are every step here,
        // so an option's first step is its frame's.
        let starts: Vec<&Event> = events[1..events.len() - 1].iter().collect();
        assert!(!starts.is_empty());
        for e in starts {
            let f = &t.frames[e.frame];
            assert_eq!(f.option.unwrap().tau, 1, "{}", e.message);
            assert!(e.message.contains(&format!("from step {}", f.step)));
        }
    }

    #[test]
    fn the_message_has_every_field_foxglove_requires() {
        let v: serde_json::Value =
            serde_json::from_slice(&log_message(12_300_000_000, "cell", "hello")).unwrap();
        assert_eq!(v["timestamp"]["sec"], 12);
        assert_eq!(v["timestamp"]["nsec"], 300_000_000);
        assert_eq!(
            (v["level"].as_u64(), v["message"].as_str()),
            (Some(2), Some("hello"))
        );
    }
}
