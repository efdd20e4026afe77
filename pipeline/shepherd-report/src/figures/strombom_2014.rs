//! Strömbom et al. (2014)'s model: the success map over (N, n), as in their Fig. 3 (a heat
//! map, one panel per reading, each cell's success rate written in it), and the distance
//! study (success and time to success against the start's distance l, with the fitted line).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{font, padded, rgb, tick, title_font, Plot, GRID};

/// One reading's map: the N of its columns, the n of its rows (both increasing) and the
/// success rate (0–1) of each cell run, by (column, row).
#[derive(Debug, Clone)]
pub struct MapPanel {
    pub title: String,
    pub n_agents: Vec<usize>,
    pub n_nearest: Vec<usize>,
    pub cells: Vec<(usize, usize, f64)>,
}

/// The success maps side by side.
#[derive(Debug, Clone)]
pub struct SuccessMap {
    pub panels: Vec<MapPanel>,
}

/// A success rate's colour: white (0) through light blue to dark blue (1).
fn shade(share: f64) -> RGBColor {
    let stops = [
        (255.0, 255.0, 255.0),
        (120.0, 170.0, 220.0),
        (8.0, 48.0, 107.0),
    ];
    let t = share.clamp(0.0, 1.0) * 2.0;
    let (a, b, u) = if t <= 1.0 {
        (stops[0], stops[1], t)
    } else {
        (stops[1], stops[2], t - 1.0)
    };
    let mix = |x: f64, y: f64| (x + u * (y - x)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl Plot for SuccessMap {
    fn size(&self) -> (u32, u32) {
        (40 + 620 * self.panels.len().max(1) as u32, 640)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        for (panel, area) in self.panels.iter().zip(areas) {
            draw_map(&area, panel)?;
        }
        Ok(())
    }
}

fn draw_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &MapPanel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (cols, rows) = (panel.n_agents.len().max(1), panel.n_nearest.len().max(1));
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, title_font(18))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (0..cols - 1).into_segmented(),
            (0..rows - 1).into_segmented(),
        )?;
    let label = |values: &[usize], v: &SegmentValue<usize>| match v {
        SegmentValue::CenterOf(i) => values.get(*i).map_or(String::new(), |x| x.to_string()),
        _ => String::new(),
    };
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(cols)
        .y_labels(rows)
        .x_label_formatter(&|v| label(&panel.n_agents, v))
        .y_label_formatter(&|v| label(&panel.n_nearest, v))
        .x_desc("N (agents)")
        .y_desc("n (nearest neighbours)")
        .label_style(font(14))
        .axis_desc_style(font(15))
        .draw()?;
    chart.draw_series(panel.cells.iter().map(|&(c, r, share)| {
        Rectangle::new(
            [
                (SegmentValue::Exact(c), SegmentValue::Exact(r)),
                (SegmentValue::Exact(c + 1), SegmentValue::Exact(r + 1)),
            ],
            shade(share).filled(),
        )
    }))?;
    chart.draw_series(panel.cells.iter().map(|&(c, r, share)| {
        let style = if share > 0.6 {
            font(12).color(&WHITE)
        } else {
            font(12).color(&BLACK)
        };
        Text::new(
            format!("{:.0}", 100.0 * share),
            (SegmentValue::CenterOf(c), SegmentValue::CenterOf(r)),
            style.pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            )),
        )
    }))?;
    Ok(())
}

/// One point of the distance study: l, success rate with its interval (0–1), and the mean
/// time to success with its interval.
#[derive(Debug, Clone, Copy)]
pub struct DistancePoint {
    pub distance: f64,
    pub success: (f64, f64, f64),
    pub steps: (f64, f64, f64),
}

/// Success and time against l, with the least-squares line `steps = a + b·l`.
#[derive(Debug, Clone)]
pub struct DistancePlot {
    pub points: Vec<DistancePoint>,
    pub fit: Option<(f64, f64)>,
}

impl Plot for DistancePlot {
    fn size(&self) -> (u32, u32) {
        (1160, 520)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let areas = root.split_evenly((1, 2));
        let pct = |(m, l, h): (f64, f64, f64)| (100.0 * m, 100.0 * l, 100.0 * h);
        let success: Vec<(f64, (f64, f64, f64))> = self
            .points
            .iter()
            .map(|p| (p.distance, pct(p.success)))
            .collect();
        let steps: Vec<(f64, (f64, f64, f64))> =
            self.points.iter().map(|p| (p.distance, p.steps)).collect();
        draw_xy(
            &areas[0],
            "success",
            "success (%)",
            &success,
            None,
            Some((0.0, 105.0)),
        )?;
        draw_xy(
            &areas[1],
            "time to success",
            "steps (successful runs)",
            &steps,
            self.fit,
            None,
        )
    }
}

fn draw_xy<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    points: &[(f64, (f64, f64, f64))],
    fit: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let finite = |v: &f64| v.is_finite();
    let xs: Vec<f64> = points.iter().map(|p| p.0).collect();
    let (x_lo, x_hi) = (
        xs.iter().copied().fold(f64::INFINITY, f64::min),
        xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let x = padded(x_lo.min(0.0), x_hi);
    let y = y_range.unwrap_or_else(|| {
        let ys: Vec<f64> = points
            .iter()
            .flat_map(|(_, (m, l, h))| [*m, *l, *h])
            .filter(finite)
            .collect();
        let hi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        padded(0.0, hi)
    });
    let mut chart = ChartBuilder::on(area)
        .caption(title, title_font(18))
        .margin(16)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)?;
    chart
        .configure_mesh()
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .x_desc("l: the flock's start distance from the target")
        .y_desc(y_label)
        .label_style(font(14))
        .axis_desc_style(font(15))
        .bold_line_style(GRID)
        .light_line_style(TRANSPARENT)
        .draw()?;
    let colour = rgb((0, 114, 178));
    if let Some((a, b)) = fit {
        chart.draw_series(LineSeries::new(
            [x.0.max(0.0), x.1].map(|l| (l, a + b * l)),
            RGBColor(160, 160, 160).stroke_width(2),
        ))?;
    }
    let shown: Vec<&(f64, (f64, f64, f64))> = points
        .iter()
        .filter(|(_, (m, _, _))| m.is_finite())
        .collect();
    chart.draw_series(shown.iter().map(|(l, (_, lo, hi))| {
        PathElement::new(vec![(*l, *lo), (*l, *hi)], colour.stroke_width(2))
    }))?;
    chart.draw_series(
        shown
            .iter()
            .map(|(l, (m, _, _))| Circle::new((*l, *m), 5, colour.filled())),
    )?;
    Ok(())
}
