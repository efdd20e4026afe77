//! Training curves (Figs 1 and 2): one or more stacked panels, each a mean line per group
//! with a shaded band (± SE, or the curve's own interval), over the curves' episodes.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{font, padded, shade, tick, title_font, Plot, GRID};
use crate::group::Group;
use crate::training::Curve;

/// At most this many points per drawn line (the curves are already smoothed; striding
/// keeps the SVG small).
const MAX_POINTS: usize = 800;

/// One panel: a y quantity over training episodes.
#[derive(Debug, Clone)]
pub struct CurvePanel {
    pub title: String,
    pub y_label: String,
    pub curves: Vec<Curve>,
}

/// Stacked panels sharing the episode axis.
#[derive(Debug, Clone)]
pub struct TrainingCurves {
    pub panels: Vec<CurvePanel>,
    pub x_label: String,
}

impl Plot for TrainingCurves {
    fn size(&self) -> (u32, u32) {
        (1000, 80 + 380 * self.panels.len() as u32)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let areas = root.split_evenly((self.panels.len(), 1));
        for (panel, area) in self.panels.iter().zip(areas) {
            draw_panel(&area, panel, &self.x_label)?;
        }
        Ok(())
    }
}

fn stride(len: usize) -> usize {
    len.div_ceil(MAX_POINTS).max(1)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &CurvePanel,
    x_label: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let episodes = panel.curves.iter().flat_map(|c| c.episode.iter().copied());
    let x_min = episodes.clone().fold(f64::INFINITY, f64::min).min(1.0);
    let x_max = episodes.fold(2.0, f64::max);
    let (lo, hi) = panel
        .curves
        .iter()
        .flat_map(|c| (0..c.mean.len()).map(|i| c.band_at(i)))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (a, b)| {
            (lo.min(a), hi.max(b))
        });
    let (y0, y1) = padded(lo, hi);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, title_font(20))
        .margin(12)
        .margin_right(30)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x_min..x_max, y0..y1)?;
    chart
        .configure_mesh()
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .x_desc(x_label)
        .y_desc(&panel.y_label)
        .label_style(font(15))
        .axis_desc_style(font(17))
        .bold_line_style(GRID)
        .light_line_style(TRANSPARENT)
        .x_labels(8)
        .y_labels(6)
        .draw()?;
    let groups: Vec<Group> = panel.curves.iter().map(|c| c.group.clone()).collect();
    for curve in &panel.curves {
        let colour = shade(&curve.group, &groups);
        let step = stride(curve.episode.len());
        let idx: Vec<usize> = (0..curve.episode.len())
            .step_by(step)
            .chain(curve.episode.len().checked_sub(1))
            .collect();
        let mut band: Vec<(f64, f64)> = idx
            .iter()
            .map(|i| (curve.episode[*i], curve.band_at(*i).1))
            .collect();
        band.extend(
            idx.iter()
                .rev()
                .map(|i| (curve.episode[*i], curve.band_at(*i).0)),
        );
        chart.draw_series(std::iter::once(Polygon::new(
            band,
            colour.mix(0.22).filled(),
        )))?;
        let label = format!("{} ({} runs)", curve.group.label(), curve.runs);
        chart
            .draw_series(LineSeries::new(
                idx.iter().map(|i| (curve.episode[*i], curve.mean[*i])),
                colour.stroke_width(2),
            ))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(font(15))
        .draw()?;
    Ok(())
}
