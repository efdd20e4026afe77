//! Learned policies against the Strömbom dog, scenario by scenario: each point is one
//! shared evaluation scenario, the Strömbom dog's task time on x and the learned policy's
//! (mean over its runs) on y; below the diagonal the learned policy is faster.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{font, shade, tick, title_font, Plot, GRID};
use crate::group::Group;

/// One panel: one sub-task or env.
#[derive(Debug, Clone)]
pub struct PairedPanel {
    pub title: String,
    pub axis_unit: String,
    /// (learned group, Strömbom value, learned value) per scenario.
    pub points: Vec<(Group, f64, f64)>,
}

#[derive(Debug, Clone)]
pub struct PairedScatter {
    pub panels: Vec<PairedPanel>,
}

impl PairedScatter {
    /// Panels side by side up to three, else in rows of two.
    fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let columns = if n <= 3 { n } else { 2 };
        (n.div_ceil(columns), columns)
    }
}

impl Plot for PairedScatter {
    fn size(&self) -> (u32, u32) {
        let (rows, _) = self.grid();
        (1000, 60 + 500 * rows as u32)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let root = root.titled(
            "Learned policies against the Strömbom dog, per scenario",
            title_font(22),
        )?;
        let areas = root.split_evenly(self.grid());
        for (panel, area) in self.panels.iter().zip(areas) {
            draw_panel(&area, panel)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &PairedPanel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let top = panel
        .points
        .iter()
        .flat_map(|(_, x, y)| [*x, *y])
        .filter(|v| v.is_finite())
        .fold(1.0, f64::max)
        * 1.05;
    // Head room for the legend above the highest point.
    let y_top = top * 1.25;
    // Variant labels make long titles: a smaller font keeps them inside the panel.
    let size = if panel.title.chars().count() > 50 {
        13
    } else {
        18
    };
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, font(size))
        .margin(14)
        .margin_right(28)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..top, 0.0..y_top)?;
    chart
        .configure_mesh()
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .x_desc(format!("Strömbom dog ({})", panel.axis_unit))
        .y_desc(format!("learned, mean over runs ({})", panel.axis_unit))
        .label_style(font(14))
        .axis_desc_style(font(15))
        .bold_line_style(GRID)
        .light_line_style(TRANSPARENT)
        .x_labels(6)
        .y_labels(6)
        .draw()?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, 0.0), (top, top)],
        RGBColor(120, 120, 120).stroke_width(1),
    )))?;
    let mut groups: Vec<Group> = panel.points.iter().map(|p| p.0.clone()).collect();
    groups.sort();
    groups.dedup();
    // The panel's title names a variant all its groups share; the legend then names who.
    let one_variant = groups.iter().all(|g| g.variant == groups[0].variant);
    for group in groups.iter().cloned() {
        let colour = shade(&group, &groups);
        chart
            .draw_series(
                panel
                    .points
                    .iter()
                    .filter(|p| p.0 == group)
                    .map(|(_, x, y)| Circle::new((*x, *y), 4, colour.mix(0.75).filled())),
            )?
            .label(if one_variant {
                group.who.label()
            } else {
                group.label()
            })
            .legend(move |(x, y)| Circle::new((x + 8, y), 5, colour.filled()));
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
