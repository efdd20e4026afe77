//! A frame strip of one scenario: one row per dog, five moments per row (step 0, a quarter,
//! half, three quarters of the longest episode, and its end), each a small top view of the
//! field with the goal, the sheep coloured by cluster, the dog and the running option's
//! P_a → P_b. The Markdown report's stand-in for the HTML player.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{font, Plot};
use crate::input::{RecordedEpisode, RecordedFrame};

/// Cluster colours, cycled by label (the recordings' Foxglove scene uses the same).
pub const CLUSTER_PALETTE: [(u8, u8, u8); 8] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (188, 189, 34),
    (23, 190, 207),
];
/// The dog.
pub const DOG: (u8, u8, u8) = (214, 39, 40);
/// The arrow of a collect and of a drive.
pub const COLLECT: (u8, u8, u8) = (255, 153, 0);
pub const DRIVE: (u8, u8, u8) = (51, 128, 255);

/// The moments drawn, as fractions of the longest episode.
const MOMENTS: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 1.0];
const PANEL: u32 = 190;
const LABEL: u32 = 26;

#[derive(Debug, Clone)]
pub struct StripLane {
    /// The row's title, e.g. `drive-only: herded in 1,203 steps`.
    pub label: String,
    pub episode: RecordedEpisode,
}

#[derive(Debug, Clone)]
pub struct EpisodeStrip {
    pub lanes: Vec<StripLane>,
}

/// The last frame at or before `step` (the first frame when none is).
pub fn frame_at(episode: &RecordedEpisode, step: u32) -> Option<&RecordedFrame> {
    let i = episode.frames.partition_point(|f| f.step <= step);
    episode.frames.get(i.saturating_sub(1))
}

impl EpisodeStrip {
    fn last_step(&self) -> u32 {
        self.lanes
            .iter()
            .filter_map(|l| l.episode.frames.last())
            .map(|f| f.step)
            .max()
            .unwrap_or(0)
    }
}

impl Plot for EpisodeStrip {
    fn size(&self) -> (u32, u32) {
        (
            PANEL * MOMENTS.len() as u32,
            (PANEL + LABEL) * self.lanes.len().max(1) as u32,
        )
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let last = self.last_step();
        let rows = root.split_evenly((self.lanes.len().max(1), 1));
        for (lane, row) in self.lanes.iter().zip(rows) {
            let row = row.titled(&lane.label, font(15))?;
            let panels = row.split_evenly((1, MOMENTS.len()));
            for (m, panel) in MOMENTS.iter().zip(panels) {
                let step = (m * f64::from(last)).round() as u32;
                let Some(frame) = frame_at(&lane.episode, step) else {
                    continue;
                };
                draw_panel(&panel, &lane.episode, frame, step)?;
            }
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    panel: &DrawingArea<DB, Shift>,
    episode: &RecordedEpisode,
    frame: &RecordedFrame,
    step: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let side = episode.field_size.max(1e-9);
    let mut chart = ChartBuilder::on(panel)
        .margin(6)
        .caption(format!("step {step}"), font(12))
        .build_cartesian_2d(0.0..side, 0.0..side)?;
    chart.plotting_area().fill(&RGBColor(250, 250, 250))?;
    let goal: Vec<(f64, f64)> = (0..64)
        .map(|k| {
            let a = k as f64 / 64.0 * std::f64::consts::TAU;
            (
                episode.goal.0 + episode.goal_radius * a.cos(),
                episode.goal.1 + episode.goal_radius * a.sin(),
            )
        })
        .collect();
    chart.draw_series(std::iter::once(Polygon::new(
        goal,
        RGBColor(0, 158, 115).mix(0.3).filled(),
    )))?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![
            (0.0, 0.0),
            (side, 0.0),
            (side, side),
            (0.0, side),
            (0.0, 0.0),
        ],
        RGBColor(150, 150, 150).stroke_width(1),
    )))?;
    let xy = |p: (f32, f32)| (f64::from(p.0), f64::from(p.1));
    chart.draw_series(frame.sheep.iter().zip(&frame.clusters).map(|(p, &c)| {
        let (r, g, b) = CLUSTER_PALETTE[c as usize % CLUSTER_PALETTE.len()];
        Circle::new(xy(*p), 2, RGBColor(r, g, b).filled())
    }))?;
    if let Some(o) = frame.option {
        let (r, g, b) = if o.collect { COLLECT } else { DRIVE };
        chart.draw_series(std::iter::once(PathElement::new(
            vec![xy(o.p_a), xy(o.p_b)],
            RGBColor(r, g, b).stroke_width(2),
        )))?;
    }
    let (r, g, b) = DOG;
    chart.draw_series(std::iter::once(Circle::new(
        xy(frame.dog),
        4,
        RGBColor(r, g, b).filled(),
    )))?;
    Ok(())
}
