//! The `/scene` topic of the MCAP recording: one `foxglove.SceneUpdate` per frame, in
//! Foxglove's JSON encoding, so that Foxglove's 3D panel draws an episode without any
//! setup: the field's border, the goal disc, the sheep as square dots coloured by cluster,
//! the dog and its trail, and, while an option runs, an arrow from P_a to P_b with the
//! option's name.
//!
//! The schema is Foxglove's own, `foxglove.SceneUpdate` as the `@foxglove/schemas` package
//! (2.1.0, MIT, generated from the Foxglove SDK) publishes it in JSON Schema
//! (`schemas/foxglove/SceneUpdate.json`, minified); `python/tests/test_foxglove.py` checks
//! every message of a recording against the package's copy. Everything is drawn in one
//! frame, `field`, in the field's own coordinates (metres, z up), one entity per scenario
//! (`scenario-K`), replaced by each next frame.

use crate::json::JsonNumber;
use crate::trajectory::{Frame, OptionMode, WorldInfo};
use shepherd_sim::Vec2;

/// The frame every entity is drawn in.
pub const FRAME_ID: &str = "field";

/// How many of the dog's recent frames its trail joins.
pub const TRAIL_FRAMES: usize = 60;

/// Cluster colours (RGB), cycled by cluster label: a qualitative palette that stays
/// distinct on Foxglove's dark and light backgrounds.
const CLUSTER_COLOURS: [[f32; 3]; 8] = [
    [0.12, 0.47, 0.71],
    [1.00, 0.50, 0.05],
    [0.17, 0.63, 0.17],
    [0.58, 0.40, 0.74],
    [0.55, 0.34, 0.29],
    [0.89, 0.47, 0.76],
    [0.74, 0.74, 0.13],
    [0.09, 0.75, 0.81],
];
const DOG: [f32; 4] = [0.84, 0.15, 0.16, 1.0];
const GOAL: [f32; 4] = [0.2, 0.8, 0.3, 0.35];
const BORDER: [f32; 4] = [0.6, 0.6, 0.6, 1.0];
const COLLECT: [f32; 4] = [1.0, 0.6, 0.0, 1.0];
const DRIVE: [f32; 4] = [0.2, 0.5, 1.0, 1.0];

/// Writes JSON into a reused buffer: the handful of shapes a scene update is made of.
struct Out<'a>(&'a mut Vec<u8>);

impl Out<'_> {
    fn raw(&mut self, text: &str) -> &mut Self {
        self.0.extend_from_slice(text.as_bytes());
        self
    }

    fn num(&mut self, value: f32) -> &mut Self {
        value.write(self.0);
        self
    }

    fn uint(&mut self, value: u64) -> &mut Self {
        let mut text = itoa::Buffer::new();
        self.0.extend_from_slice(text.format(value).as_bytes());
        self
    }

    fn vec3(&mut self, name: &str, x: f32, y: f32, z: f32) -> &mut Self {
        self.raw("\"").raw(name).raw("\":{\"x\":").num(x);
        self.raw(",\"y\":").num(y).raw(",\"z\":").num(z).raw("}")
    }

    fn colour(&mut self, c: [f32; 4]) -> &mut Self {
        self.raw("\"color\":{\"r\":")
            .num(c[0])
            .raw(",\"g\":")
            .num(c[1]);
        self.raw(",\"b\":")
            .num(c[2])
            .raw(",\"a\":")
            .num(c[3])
            .raw("}")
    }

    /// A pose at (x, y, z), turned by `angle` about z.
    fn pose(&mut self, x: f32, y: f32, z: f32, angle: f32) -> &mut Self {
        let (s, c) = (angle / 2.0).sin_cos();
        self.raw("\"pose\":{")
            .vec3("position", x, y, z)
            .raw(",\"orientation\":{");
        self.raw("\"x\":0,\"y\":0,\"z\":")
            .num(s)
            .raw(",\"w\":")
            .num(c)
            .raw("}}")
    }

    fn string(&mut self, value: &str) -> &mut Self {
        serde_json::to_writer(&mut *self.0, value).expect("writing to a Vec cannot fail");
        self
    }

    fn sphere(&mut self, p: Vec2, size: f32, c: [f32; 4]) -> &mut Self {
        self.raw("{")
            .pose(p.x as f32, p.y as f32, size / 2.0, 0.0)
            .raw(",");
        self.vec3("size", size, size, size)
            .raw(",")
            .colour(c)
            .raw("}")
    }

    fn line(&mut self, kind: u8, thickness: f32, points: &[Vec2], c: [f32; 4]) -> &mut Self {
        self.raw("{\"type\":").uint(u64::from(kind)).raw(",");
        self.pose(0.0, 0.0, 0.0, 0.0)
            .raw(",\"thickness\":")
            .num(thickness);
        self.raw(",\"scale_invariant\":false,\"points\":[");
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                self.raw(",");
            }
            self.raw("{\"x\":")
                .num(p.x as f32)
                .raw(",\"y\":")
                .num(p.y as f32);
            self.raw(",\"z\":0.05}");
        }
        self.raw("],")
            .colour(c)
            .raw(",\"colors\":[],\"indices\":[]}")
    }
}

/// What one scene update shows besides the frame itself.
pub struct SceneContext<'a> {
    pub world: &'a WorldInfo,
    /// The scenario's index in the recording.
    pub scenario: u32,
    /// The frame's time on the recording's clock, nanoseconds.
    pub time_ns: u64,
    /// The dog's recent positions, oldest first, ending with the frame's.
    pub trail: &'a [Vec2],
}

/// The `foxglove.SceneUpdate` of `frame`, written into `buffer` (cleared first).
pub fn scene_update<'b>(
    buffer: &'b mut Vec<u8>,
    frame: &Frame,
    ctx: &SceneContext<'_>,
) -> &'b [u8] {
    buffer.clear();
    let mut out = Out(buffer);
    let (side, w) = (ctx.world.side, ctx.world);
    // Sizes follow the field, so the main env's 150-wide field and the push env's read alike.
    let sheep_size = (side / 120.0).max(0.5) as f32;
    out.raw("{\"deletions\":[],\"entities\":[{\"timestamp\":{\"sec\":");
    out.uint(ctx.time_ns / 1_000_000_000).raw(",\"nsec\":");
    out.uint(ctx.time_ns % 1_000_000_000)
        .raw("},\"frame_id\":")
        .string(FRAME_ID);
    out.raw(",\"id\":")
        .string(&format!("scenario-{}", ctx.scenario));
    out.raw(",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,\"metadata\":[");
    out.raw("{\"key\":\"step\",\"value\":")
        .string(&frame.step.to_string())
        .raw("},");
    out.raw("{\"key\":\"env\",\"value\":")
        .string(&w.env)
        .raw("}],\"arrows\":[");
    if let Some(option) = frame.option {
        let d = option.p_b - option.p_a;
        let length = d.norm() as f32;
        let head = (0.3 * length).min(2.0 * sheep_size);
        let colour = match option.mode {
            OptionMode::Collect => COLLECT,
            OptionMode::Drive | OptionMode::Push => DRIVE,
        };
        out.raw("{");
        out.pose(
            option.p_a.x as f32,
            option.p_a.y as f32,
            0.1,
            d.y.atan2(d.x) as f32,
        );
        out.raw(",\"shaft_length\":").num((length - head).max(0.0));
        out.raw(",\"shaft_diameter\":").num(0.3 * sheep_size);
        out.raw(",\"head_length\":").num(head);
        out.raw(",\"head_diameter\":")
            .num(sheep_size)
            .raw(",")
            .colour(colour)
            .raw("}");
    }
    // The dog is the one sphere; the sheep are drawn as lines (below).
    out.raw("],\"cubes\":[],\"spheres\":[");
    out.sphere(frame.dog, 1.6 * sheep_size, DOG)
        .raw("],\"cylinders\":[{");
    let goal = w.goal;
    out.pose(goal.centre.x as f32, goal.centre.y as f32, 0.02, 0.0)
        .raw(",");
    let diameter = (2.0 * goal.radius) as f32;
    out.vec3("size", diameter, diameter, 0.04);
    out.raw(",\"bottom_scale\":1,\"top_scale\":1,")
        .colour(GOAL)
        .raw("}],\"lines\":[");
    let corners = [
        Vec2::new(0.0, 0.0),
        Vec2::new(side, 0.0),
        Vec2::new(side, side),
        Vec2::new(0.0, side),
    ];
    out.line(1, 0.2 * sheep_size, &corners, BORDER).raw(",");
    // The sheep, one LINE_LIST per cluster colour: each sheep a segment one sheep size long
    // and as thick, so a square dot at its position. A sphere per sheep (pose, size and
    // colour each, all required by the schema) made the topic 89 % of a recording's bytes
    // and compressing them most of what recording costs; a point is about a third of that.
    // The ends are drawn to the centimetre (the topic is a picture; `/sheep` keeps the f32
    // positions): fewer digits to write and to compress.
    let half = sheep_size / 2.0;
    let cm = |v: f32| (v * 100.0).round() / 100.0;
    for (colour, c) in CLUSTER_COLOURS.iter().enumerate() {
        let of_colour = |i: &usize| {
            frame.clusters.get(*i).copied().unwrap_or(0) as usize % CLUSTER_COLOURS.len() == colour
        };
        let mut members = (0..frame.sheep.len()).filter(of_colour).peekable();
        if members.peek().is_none() {
            continue;
        }
        out.raw("{\"type\":2,");
        out.pose(0.0, 0.0, 0.0, 0.0)
            .raw(",\"thickness\":")
            .num(sheep_size);
        out.raw(",\"scale_invariant\":false,\"points\":[");
        for (k, i) in members.enumerate() {
            let p = frame.sheep[i];
            let (x, y) = (p.x as f32, cm(p.y as f32));
            if k > 0 {
                out.raw(",");
            }
            out.raw("{\"x\":").num(cm(x - half)).raw(",\"y\":").num(y);
            out.raw(",\"z\":0.1},{\"x\":")
                .num(cm(x + half))
                .raw(",\"y\":")
                .num(y);
            out.raw(",\"z\":0.1}");
        }
        out.raw("],")
            .colour([c[0], c[1], c[2], 1.0])
            .raw(",\"colors\":[],\"indices\":[]},");
    }
    out.line(0, 0.25 * sheep_size, ctx.trail, DOG)
        .raw("],\"triangles\":[],\"texts\":[");
    if let Some(option) = frame.option {
        out.raw("{").pose(
            frame.dog.x as f32,
            frame.dog.y as f32,
            2.0 * sheep_size,
            0.0,
        );
        out.raw(",\"billboard\":true,\"font_size\":14,\"scale_invariant\":true,");
        out.colour([1.0, 1.0, 1.0, 1.0]).raw(",\"text\":");
        out.string(&format!("{} τ={}", option.mode.name(), option.tau))
            .raw("}");
    }
    out.raw("],\"models\":[]}]}");
    buffer
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::ActiveOption;
    use shepherd_sim::herding::Goal;

    fn frame(option: Option<ActiveOption>) -> Frame {
        Frame {
            step: 7,
            sheep: vec![Vec2::new(10.0, 20.0), Vec2::new(11.5, 20.25)],
            clusters: vec![0, 9],
            dog: Vec2::new(3.0, 4.0),
            action: Vec2::ZERO,
            option,
            reward: 0.0,
            sheep_in_goal: 0,
        }
    }

    fn world() -> WorldInfo {
        WorldInfo {
            env: "main".into(),
            side: 150.0,
            goal: Goal {
                centre: Vec2::new(140.0, 140.0),
                radius: 5.0,
            },
            n_sheep: 2,
            v_dog: 1.5,
        }
    }

    #[test]
    fn a_scene_update_is_json_with_every_entity_at_its_place() {
        let w = world();
        let option = ActiveOption {
            mode: OptionMode::Collect,
            p_a: Vec2::new(11.5, 20.25),
            p_b: Vec2::new(10.0, 20.0),
            tau: 3,
        };
        let trail = [Vec2::new(2.0, 3.0), Vec2::new(3.0, 4.0)];
        let ctx = SceneContext {
            world: &w,
            scenario: 2,
            time_ns: 1_700_000_000,
            trail: &trail,
        };
        let mut buffer = Vec::new();
        let text = scene_update(&mut buffer, &frame(Some(option)), &ctx).to_vec();
        let v: serde_json::Value = serde_json::from_slice(&text).unwrap();
        let e = &v["entities"][0];
        assert_eq!(e["timestamp"]["sec"], 1);
        assert_eq!(e["timestamp"]["nsec"], 700_000_000);
        assert_eq!(e["id"], "scenario-2");
        assert_eq!(e["frame_id"], "field");
        let spheres = e["spheres"].as_array().unwrap();
        assert_eq!(spheres.len(), 1, "the dog");
        assert_eq!(spheres[0]["pose"]["position"]["y"], 4.0);
        assert_eq!(e["cylinders"][0]["pose"]["position"]["x"], 140.0);
        assert_eq!(e["cylinders"][0]["size"]["x"], 10.0);
        let lines = e["lines"].as_array().unwrap();
        assert_eq!(
            lines[0]["points"].as_array().unwrap().len(),
            4,
            "the border"
        );
        // Clusters 0 and 9 get the palette's first and second colours (9 mod 8 = 1): one
        // LINE_LIST each, a segment centred on each sheep, as long as it is thick.
        let (first, second) = (&lines[1], &lines[2]);
        assert_eq!(
            (first["type"].as_u64(), second["type"].as_u64()),
            (Some(2), Some(2))
        );
        assert_eq!(first["color"]["r"], 0.12);
        assert_eq!(second["color"]["r"], 1.0);
        let size = 150.0f64 / 120.0;
        let ends = second["points"].as_array().unwrap();
        assert_eq!(ends.len(), 2);
        let x = |k: usize| ends[k]["x"].as_f64().unwrap();
        // To the centimetre.
        assert!(((x(0) + x(1)) / 2.0 - 11.5).abs() < 0.01 && (x(1) - x(0) - size).abs() < 0.01);
        assert_eq!(ends[0]["y"], 20.25);
        assert!((second["thickness"].as_f64().unwrap() - size).abs() < 1e-6);
        assert_eq!(lines[3]["points"].as_array().unwrap().len(), 2, "the trail");
        // The arrow points from P_a to P_b: (-1.5, -0.25), so its turn about z is atan2.
        let arrow = &e["arrows"][0];
        let angle = (-0.25f64).atan2(-1.5);
        let z = arrow["pose"]["orientation"]["z"].as_f64().unwrap();
        assert!((z - (angle / 2.0).sin()).abs() < 1e-6, "{z}");
        let length =
            arrow["shaft_length"].as_f64().unwrap() + arrow["head_length"].as_f64().unwrap();
        assert!((length - 1.5f64.hypot(0.25)).abs() < 1e-5, "{length}");
        assert_eq!(e["texts"][0]["text"], "collect τ=3");
        // Without an option: no arrow and no text.
        let plain = scene_update(&mut buffer, &frame(None), &ctx).to_vec();
        let v: serde_json::Value = serde_json::from_slice(&plain).unwrap();
        assert!(v["entities"][0]["arrows"].as_array().unwrap().is_empty());
        assert!(v["entities"][0]["texts"].as_array().unwrap().is_empty());
    }
}
