//! `top_view.json`: the first recorded trajectory of a cell as plain positions, for the
//! report's top view (Fig 7):
//! `{title, field_size, goal: [x, y], goal_radius, steps: [s…], dog: [[x, y]…], sheep: [[[x, y]…]…]}`
//! with `sheep[i][t]` the position of sheep i at step `steps[t]`.
//!
//! At most [`TOP_VIEW_FRAMES`] frames, evenly spaced and always the first and the last: a
//! figure of tracks needs no more, and a whole main-env episode (3,500 frames of 50 sheep)
//! would make a 7 MB file that costs more to write than the evaluation it belongs to.
//! Positions as `f32`, the precision of any drawing.

use crate::trajectory::Trajectory;
use serde::Serialize;

/// The file's name in a cell directory.
pub const TOP_VIEW_FILE: &str = "top_view.json";

/// The most frames written.
pub const TOP_VIEW_FRAMES: usize = 250;

#[derive(Serialize)]
struct TopView {
    title: String,
    field_size: f64,
    goal: [f64; 2],
    goal_radius: f64,
    steps: Vec<u32>,
    dog: Vec<[f32; 2]>,
    sheep: Vec<Vec<[f32; 2]>>,
}

/// Indices of at most `max` of `n` frames, evenly spaced, the first and the last included.
pub fn spread(n: usize, max: usize) -> Vec<usize> {
    if n <= max {
        return (0..n).collect();
    }
    let max = max.max(2);
    (0..max).map(|j| j * (n - 1) / (max - 1)).collect()
}

/// The JSON text of `t`'s top view.
pub fn encode_top_view(t: &Trajectory) -> Vec<u8> {
    let frames: Vec<_> = spread(t.frames.len(), TOP_VIEW_FRAMES)
        .into_iter()
        .map(|i| &t.frames[i])
        .collect();
    let n = frames.first().map_or(0, |f| f.sheep.len());
    let xy = |p: shepherd_sim::Vec2| [p.x as f32, p.y as f32];
    let view = TopView {
        title: format!(
            "{}, {} env, scenario {}",
            t.meta.cell_id, t.world.env, t.meta.scenario_index
        ),
        field_size: t.world.side,
        goal: [t.world.goal.centre.x, t.world.goal.centre.y],
        goal_radius: t.world.goal.radius,
        steps: frames.iter().map(|f| f.step).collect(),
        dog: frames.iter().map(|f| xy(f.dog)).collect(),
        sheep: (0..n)
            .map(|i| frames.iter().map(|f| xy(f.sheep[i])).collect())
            .collect(),
    };
    serde_json::to_vec(&view).expect("a struct of numbers and a string serialises")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_episodes::{small_env, strombom_trajectories};

    #[test]
    fn spread_keeps_the_ends_and_at_most_max() {
        assert_eq!(spread(3, 5), [0, 1, 2]);
        assert_eq!(spread(11, 3), [0, 5, 10]);
        let s = spread(3501, 250);
        assert_eq!((s.len(), s[0], s[249]), (250, 0, 3500));
        assert!(s.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn holds_one_track_per_sheep_from_the_first_to_the_last_frame() {
        let t = &strombom_trajectories(small_env(400), &[3])[0];
        let v: serde_json::Value = serde_json::from_slice(&encode_top_view(t)).unwrap();
        let sheep = v["sheep"].as_array().unwrap();
        assert_eq!(sheep.len(), t.world.n_sheep);
        let frames = t.frames.len().min(TOP_VIEW_FRAMES);
        assert!(sheep.iter().all(|s| s.as_array().unwrap().len() == frames));
        assert_eq!(v["dog"].as_array().unwrap().len(), frames);
        let last = t.frames.last().unwrap();
        assert_eq!(v["steps"][frames - 1], last.step);
        assert_eq!(
            sheep[0][frames - 1][0].as_f64().unwrap() as f32,
            last.sheep[0].x as f32
        );
        assert_eq!(v["goal_radius"].as_f64().unwrap(), t.world.goal.radius);
    }
}
