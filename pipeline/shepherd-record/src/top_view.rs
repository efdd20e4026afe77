//! A top view of one trajectory as an SVG picture (the README figure): the field and the goal,
//! the flock at its start, at two intermediate steps and at the end (coloured by cluster), the
//! path of the flock's centre, and the dog's path coloured by the option it was executing.
//! Plain SVG text, y pointing up as in the paper's figures; any SVG renderer turns it into PNG.

use crate::trajectory::{Frame, OptionMode, Trajectory};
use shepherd_sim::clusters::centroid;
use shepherd_sim::Vec2;
use std::fmt::Write;

/// Picture size in pixels: the field is drawn `FIELD_PX` wide below a header.
const FIELD_PX: f64 = 760.0;
const MARGIN: f64 = 20.0;
const HEADER: f64 = 94.0;
const LEGEND: f64 = 58.0;

const CLUSTER_COLOURS: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];

fn mode_colour(mode: Option<OptionMode>) -> &'static str {
    match mode {
        Some(OptionMode::Collect) => "#e6550d",
        Some(OptionMode::Drive) => "#3182bd",
        Some(OptionMode::Push) => "#756bb1",
        None => "#444444",
    }
}

/// Field coordinates to picture coordinates (y up).
struct Frame2Px {
    scale: f64,
    side: f64,
}

impl Frame2Px {
    fn x(&self, p: Vec2) -> f64 {
        MARGIN + p.x * self.scale
    }
    fn y(&self, p: Vec2) -> f64 {
        HEADER + (self.side - p.y) * self.scale
    }
}

/// The picture of `t`; `title` is the first header line.
pub fn render_svg(t: &Trajectory, title: &str) -> String {
    let side = t.world.side;
    let px = Frame2Px {
        scale: FIELD_PX / side,
        side,
    };
    let width = FIELD_PX + 2.0 * MARGIN;
    let height = HEADER + FIELD_PX + LEGEND + MARGIN;
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="DejaVu Sans, sans-serif">"#
    );
    let _ = writeln!(w, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let last = t.frames.last();
    let outcome = match last {
        Some(f) if f.sheep_in_goal as usize == t.world.n_sheep => {
            format!(
                "all {} sheep in the goal after {} steps",
                t.world.n_sheep, f.step
            )
        }
        Some(f) => format!(
            "{} of {} sheep in the goal when the episode ended, after {} steps",
            f.sheep_in_goal, t.world.n_sheep, f.step
        ),
        None => "no frames".to_owned(),
    };
    let _ = writeln!(
        w,
        r#"<text x="{MARGIN}" y="28" font-size="20" font-weight="bold">{}</text>"#,
        escape(title)
    );
    let _ = writeln!(
        w,
        r##"<text x="{MARGIN}" y="54" font-size="15" fill="#333">{} env: L = {}, N = {}, R_G = {} · scenario {} (seed {}) · {}</text>"##,
        escape(&t.world.env),
        side,
        t.world.n_sheep,
        t.world.goal.radius,
        t.meta.scenario_index,
        t.meta.scenario_seed,
        escape(&t.meta.policy),
    );
    let _ = writeln!(
        w,
        r##"<text x="{MARGIN}" y="76" font-size="15" fill="#333">outcome: {outcome}</text>"##
    );
    // Field and goal.
    let _ = writeln!(
        w,
        r##"<rect x="{MARGIN}" y="{HEADER}" width="{FIELD_PX}" height="{FIELD_PX}" fill="#fbfbf7" stroke="#555" stroke-width="1.5"/>"##
    );
    let g = t.world.goal.centre;
    let _ = writeln!(
        w,
        r##"<circle cx="{:.2}" cy="{:.2}" r="{:.2}" fill="#2ca02c" fill-opacity="0.15" stroke="#2ca02c" stroke-width="2"/>"##,
        px.x(g),
        px.y(g),
        t.world.goal.radius * px.scale
    );

    if let (Some(first), Some(last)) = (t.frames.first(), last) {
        // The flock's centre over time.
        let centre: Vec<Vec2> = t
            .frames
            .iter()
            .map(|f| centroid(f.sheep.iter().copied()))
            .collect();
        let _ = writeln!(
            w,
            r##"<polyline points="{}" fill="none" stroke="#2ca02c" stroke-width="1.5" stroke-dasharray="5,4"/>"##,
            points(&px, &centre)
        );
        // The dog's path: the segment into frame i takes the colour of frame i's option, and
        // consecutive segments of one colour form one polyline.
        let mode = |f: &Frame| f.option.map(|o| o.mode);
        let mut run_start = 0;
        for i in 1..t.frames.len() {
            let ends_run = i + 1 == t.frames.len() || mode(&t.frames[i + 1]) != mode(&t.frames[i]);
            if ends_run {
                let run: Vec<Vec2> = t.frames[run_start..=i].iter().map(|f| f.dog).collect();
                let colour = mode_colour(mode(&t.frames[i]));
                let _ = writeln!(
                    w,
                    r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="1.6" stroke-opacity="0.85"/>"#,
                    points(&px, &run)
                );
                run_start = i;
            }
        }
        // Flock snapshots: start (grey), 1/3 and 2/3 (faint), end (full colour).
        let n = t.frames.len();
        let snapshot = |w: &mut String, f: &Frame, opacity: f64, grey: bool| {
            for (p, &c) in f.sheep.iter().zip(&f.clusters) {
                let colour = if grey {
                    "#999999"
                } else {
                    CLUSTER_COLOURS[c as usize % CLUSTER_COLOURS.len()]
                };
                let _ = writeln!(
                    w,
                    r#"<circle cx="{:.2}" cy="{:.2}" r="3.2" fill="{colour}" fill-opacity="{opacity}"/>"#,
                    px.x(*p),
                    px.y(*p)
                );
            }
        };
        snapshot(w, first, 0.8, true);
        for k in [n / 3, 2 * n / 3] {
            if k > 0 && k + 1 < n {
                snapshot(w, &t.frames[k], 0.35, false);
            }
        }
        snapshot(w, last, 1.0, false);
        // The dog at start (hollow) and end (filled).
        for (f, fill) in [(first, "white"), (last, "black")] {
            let _ = writeln!(
                w,
                r#"<rect x="{:.2}" y="{:.2}" width="10" height="10" fill="{fill}" stroke="black" stroke-width="1.5"/>"#,
                px.x(f.dog) - 5.0,
                px.y(f.dog) - 5.0
            );
        }
    }

    // Legend, two rows.
    let rows: [[(&str, &str, Marker); 3]; 2] = [
        [
            ("#999999", "sheep at step 0", Marker::Dot),
            (
                "#1f77b4",
                "sheep at 1/3, 2/3 (faint) and the end, by cluster",
                Marker::Dot,
            ),
            ("#2ca02c", "flock centre, goal", Marker::Line),
        ],
        [
            (
                mode_colour(Some(OptionMode::Collect)),
                "dog path: collect",
                Marker::Line,
            ),
            (
                mode_colour(Some(OptionMode::Drive)),
                "dog path: drive",
                Marker::Line,
            ),
            (
                "black",
                "dog at the start (hollow) and the end",
                Marker::Square,
            ),
        ],
    ];
    for (row, items) in rows.iter().enumerate() {
        let y = HEADER + FIELD_PX + 24.0 + 22.0 * row as f64;
        let mut x = MARGIN;
        for &(colour, label, marker) in items {
            let _ = match marker {
                Marker::Line => writeln!(
                    w,
                    r#"<line x1="{x}" y1="{}" x2="{}" y2="{}" stroke="{colour}" stroke-width="3"/>"#,
                    y - 5.0,
                    x + 18.0,
                    y - 5.0
                ),
                Marker::Dot => writeln!(
                    w,
                    r#"<circle cx="{}" cy="{}" r="4" fill="{colour}"/>"#,
                    x + 9.0,
                    y - 5.0
                ),
                Marker::Square => writeln!(
                    w,
                    r#"<rect x="{}" y="{}" width="10" height="10" fill="white" stroke="{colour}" stroke-width="1.5"/>"#,
                    x + 4.0,
                    y - 10.0
                ),
            };
            let _ = writeln!(
                w,
                r##"<text x="{}" y="{y}" font-size="13" fill="#222">{}</text>"##,
                x + 24.0,
                escape(label)
            );
            x += 24.0 + 6.6 * label.chars().count() as f64 + 18.0;
        }
    }
    let _ = writeln!(w, "</svg>");
    s
}

#[derive(Clone, Copy)]
enum Marker {
    Dot,
    Line,
    Square,
}

fn points(px: &Frame2Px, path: &[Vec2]) -> String {
    let mut out = String::with_capacity(path.len() * 16);
    for p in path {
        let _ = write!(out, "{:.2},{:.2} ", px.x(*p), px.y(*p));
    }
    out
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
