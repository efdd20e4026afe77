//! A top view of one evaluation episode: the field, the goal disc, every sheep's path from
//! its start (hollow) to its end (filled), and the dog's path.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{font, rgb, tick, title_font, Plot, GRID};
use crate::input::TrajectoryInput;

/// The dog's colour (not a group colour).
const DOG: (u8, u8, u8) = (230, 159, 0);

#[derive(Debug, Clone)]
pub struct TrajectoryView {
    pub trajectory: TrajectoryInput,
}

impl Plot for TrajectoryView {
    fn size(&self) -> (u32, u32) {
        (820, 860)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let t = &self.trajectory;
        let (lo, hi) = (t.origin, t.origin + t.field_size.max(1e-9));
        let root = root.titled(&t.title, title_font(20))?;
        let mut chart = ChartBuilder::on(&root)
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(lo..hi, lo..hi)?;
        chart
            .configure_mesh()
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .x_desc("x (field units)")
            .y_desc("y (field units)")
            .label_style(font(14))
            .axis_desc_style(font(15))
            .bold_line_style(GRID)
            .light_line_style(TRANSPARENT)
            .draw()?;
        // The goal disc as a polygon in data coordinates (a Circle's radius is in pixels).
        let goal: Vec<(f64, f64)> = (0..96)
            .map(|k| {
                let a = k as f64 / 96.0 * std::f64::consts::TAU;
                (
                    t.goal.0 + t.goal_radius * a.cos(),
                    t.goal.1 + t.goal_radius * a.sin(),
                )
            })
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                goal,
                RGBColor(0, 158, 115).mix(0.25).filled(),
            )))?
            .label("goal")
            .legend(|(x, y)| Circle::new((x + 8, y), 6, RGBColor(0, 158, 115).mix(0.4).filled()));
        let sheep = RGBColor(90, 90, 90);
        for (i, path) in t.sheep.iter().enumerate() {
            let series = chart.draw_series(std::iter::once(PathElement::new(
                path.clone(),
                sheep.mix(0.35).stroke_width(1),
            )))?;
            if i == 0 {
                series
                    .label("sheep path (start hollow, end filled)")
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], sheep.stroke_width(1))
                    });
            }
        }
        chart.draw_series(
            t.sheep
                .iter()
                .filter_map(|p| p.first())
                .map(|p| Circle::new(*p, 3, sheep.stroke_width(1))),
        )?;
        chart.draw_series(
            t.sheep
                .iter()
                .filter_map(|p| p.last())
                .map(|p| Circle::new(*p, 3, sheep.filled())),
        )?;
        let dog = rgb(DOG);
        // Segment by segment: a wide polyline's joins at the dog's sharp turns rasterise as
        // long spikes in the PNG (plotters' bitmap backend).
        chart
            .draw_series(
                t.dog
                    .windows(2)
                    .map(|w| PathElement::new(w.to_vec(), dog.stroke_width(2))),
            )?
            .label("dog path")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], dog.stroke_width(2)));
        if let Some(start) = t.dog.first() {
            chart.draw_series(std::iter::once(TriangleMarker::new(
                *start,
                7,
                dog.filled(),
            )))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font(font(14))
            .draw()?;
        Ok(())
    }
}
