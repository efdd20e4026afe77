//! Fig 4: collect and drive decisions per fifth of scenario time, one panel per (env,
//! group), bars in percent of all episodes (they shrink as episodes finish).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{font, rgb, tick, title_font, Plot, GRID};
use crate::group::{COLLECT_COLOUR, DRIVE_COLOUR};
use crate::mode_shares::ModeShares;

#[derive(Debug, Clone)]
pub struct DecisionBars {
    pub shares: Vec<ModeShares>,
}

const COLUMNS: usize = 2;

impl Plot for DecisionBars {
    fn size(&self) -> (u32, u32) {
        let rows = self.shares.len().div_ceil(COLUMNS).max(1) as u32;
        (1100, 60 + 400 * rows)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let root = root.titled(
            "Collect and drive decisions per fifth of scenario time",
            title_font(22),
        )?;
        let rows = self.shares.len().div_ceil(COLUMNS).max(1);
        let areas = root.split_evenly((rows, COLUMNS));
        for (shares, area) in self.shares.iter().zip(areas) {
            draw_panel(&area, shares)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    shares: &ModeShares,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let k = shares.intervals.len().max(1);
    let labels: Vec<String> = shares
        .intervals
        .iter()
        .map(|i| format!("{:.0}–{:.0}", i.start, i.end))
        .collect();
    let title = format!(
        "{} env, {} ({} runs × {} episodes)",
        shares.env,
        shares.group.label(),
        shares.runs,
        shares.episodes / shares.runs.max(1)
    );
    // Variants make long titles: a smaller font keeps them inside the panel.
    let size = if title.chars().count() > 60 { 13 } else { 17 };
    let mut chart = ChartBuilder::on(area)
        .caption(title, font(size))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(70)
        // Head room above 100% for the legend.
        .build_cartesian_2d(-0.5..(k as f64 - 0.5), 0.0..125.0)?;
    chart
        .configure_mesh()
        .y_label_formatter(&|y| if *y > 100.0 { String::new() } else { tick(y) })
        .disable_x_mesh()
        .x_labels(2 * k + 1)
        .x_label_formatter(&|x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                labels[i as usize].clone()
            } else {
                String::new()
            }
        })
        .x_desc("scenario time (low-level steps)")
        .y_desc("% of all episodes")
        .label_style(font(14))
        .axis_desc_style(font(15))
        .bold_line_style(GRID)
        .light_line_style(TRANSPARENT)
        .draw()?;
    let collect = rgb(COLLECT_COLOUR);
    let drive = rgb(DRIVE_COLOUR);
    chart
        .draw_series(shares.intervals.iter().enumerate().map(|(i, s)| {
            let x = i as f64;
            Rectangle::new([(x - 0.38, 0.0), (x - 0.01, s.collect)], collect.filled())
        }))?
        .label("collect")
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], collect.filled()));
    chart
        .draw_series(shares.intervals.iter().enumerate().map(|(i, s)| {
            let x = i as f64;
            Rectangle::new([(x + 0.01, 0.0), (x + 0.38, s.drive)], drive.filled())
        }))?
        .label("drive")
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], drive.filled()));
    chart
        .draw_series(shares.intervals.iter().enumerate().map(|(i, s)| {
            let x = i as f64;
            PathElement::new(
                vec![(x - 0.42, s.running), (x + 0.42, s.running)],
                BLACK.stroke_width(1),
            )
        }))?
        .label("episodes still running")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK.stroke_width(1)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(font(14))
        .draw()?;
    Ok(())
}
