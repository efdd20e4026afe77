//! A quantity against the number of sheep (the swarm-size study): panels side by side, one
//! per density series, each a line per family with its 95% interval as a band, N on a log
//! axis.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{font, padded, rgb, tick, title_font, Plot, GRID};

/// One line: a family's mean at each N, with its interval.
#[derive(Debug, Clone)]
pub struct ScalingSeries {
    pub label: String,
    pub colour: (u8, u8, u8),
    /// `(N, mean, low, high)` in increasing N; undefined points are skipped.
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// One panel: a density series.
#[derive(Debug, Clone)]
pub struct ScalingPanel {
    pub title: String,
    pub series: Vec<ScalingSeries>,
}

/// Panels side by side sharing the y quantity.
#[derive(Debug, Clone)]
pub struct ScalingPlot {
    pub panels: Vec<ScalingPanel>,
    pub y_label: String,
}

impl Plot for ScalingPlot {
    fn size(&self) -> (u32, u32) {
        (40 + 560 * self.panels.len().max(1) as u32, 520)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        let (lo, hi) = self
            .panels
            .iter()
            .flat_map(|p| &p.series)
            .flat_map(|s| &s.points)
            .flat_map(|&(_, m, l, h)| [m, l, h])
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        let y = padded(lo, hi);
        for (panel, area) in self.panels.iter().zip(areas) {
            draw_panel(&area, panel, &self.y_label, y)?;
        }
        Ok(())
    }
}

/// Only 1, 2 and 5 times a power of ten are labelled on the log axis.
fn log_tick(x: &f64) -> String {
    let mantissa = *x / 10f64.powf(x.log10().floor());
    if [1.0, 2.0, 5.0, 10.0]
        .iter()
        .any(|m| (mantissa - m).abs() < 1e-6)
    {
        tick(x)
    } else {
        String::new()
    }
}

fn defined(points: &[(f64, f64, f64, f64)]) -> Vec<(f64, f64, f64, f64)> {
    points
        .iter()
        .copied()
        .filter(|(x, m, _, _)| x.is_finite() && *x > 0.0 && m.is_finite())
        .collect()
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &ScalingPanel,
    y_label: &str,
    (y0, y1): (f64, f64),
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let xs: Vec<f64> = panel
        .series
        .iter()
        .flat_map(|s| defined(&s.points))
        .map(|p| p.0)
        .collect();
    let x_min = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let x_max = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (x0, x1) = if x_min.is_finite() && x_max > x_min {
        (x_min / 1.25, x_max * 1.25)
    } else {
        (1.0, 1000.0)
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, title_font(18))
        .margin(12)
        .margin_right(24)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), y0..y1)?;
    chart
        .configure_mesh()
        .x_label_formatter(&log_tick)
        .y_label_formatter(&tick)
        .x_desc("sheep N (log scale)")
        .y_desc(y_label)
        .label_style(font(14))
        .axis_desc_style(font(16))
        .bold_line_style(GRID)
        .light_line_style(TRANSPARENT)
        .y_labels(6)
        .draw()?;
    for series in &panel.series {
        let points = defined(&series.points);
        if points.is_empty() {
            continue;
        }
        let colour = rgb(series.colour);
        let banded: Vec<&(f64, f64, f64, f64)> = points
            .iter()
            .filter(|(_, _, l, h)| l.is_finite() && h.is_finite())
            .collect();
        if banded.len() > 1 {
            let mut band: Vec<(f64, f64)> = banded.iter().map(|p| (p.0, p.3)).collect();
            band.extend(banded.iter().rev().map(|p| (p.0, p.2)));
            chart.draw_series(std::iter::once(Polygon::new(
                band,
                colour.mix(0.15).filled(),
            )))?;
        }
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|p| (p.0, p.1)),
                colour.stroke_width(2),
            ))?
            .label(series.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(3))
            });
        chart.draw_series(
            points
                .iter()
                .map(|p| Circle::new((p.0, p.1), 3, colour.filled())),
        )?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(font(13))
        .draw()?;
    Ok(())
}
