//! Evaluation figures (Fig 3, and the same view of the push evaluation): per group, a bar
//! at the mean over runs, the 95% bootstrap interval as an error bar, and every run as a
//! dot, so the spread over runs is visible.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{font, shade, tick, title_font, Plot, GRID};
use crate::group::Group;

/// One group in one panel.
#[derive(Debug, Clone)]
pub struct GroupBar {
    pub group: Group,
    pub mean: f64,
    pub ci: (f64, f64),
    /// One value per run.
    pub runs: Vec<f64>,
}

/// Side-by-side panels (e.g. success rate and task time), groups along x.
#[derive(Debug, Clone)]
pub struct EvaluationBars {
    pub title: String,
    /// (panel title, y label, fixed y maximum or None, bars)
    pub panels: Vec<(String, String, Option<f64>, Vec<GroupBar>)>,
}

impl EvaluationBars {
    /// Whether the bars are numbered (some group has a variant, so its label would not
    /// fit under a bar); [`EvaluationBars::key`] then says which number is which group.
    fn numbered(&self) -> bool {
        self.panels
            .iter()
            .flat_map(|p| &p.3)
            .any(|b| !b.group.variant.is_empty())
    }

    /// `Bars: 1 = curriculum · actions=sample, 2 = …` for the caption, when numbered.
    pub fn key(&self) -> Option<String> {
        let bars = &self.panels.first()?.3;
        self.numbered().then(|| {
            let items: Vec<String> = bars
                .iter()
                .enumerate()
                .map(|(i, b)| format!("{} = {}", i + 1, b.group.label()))
                .collect();
            format!("Bars: {}.", items.join("; "))
        })
    }
}

impl Plot for EvaluationBars {
    fn size(&self) -> (u32, u32) {
        (1000, 560)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let root = root.titled(&self.title, title_font(22))?;
        let areas = root.split_evenly((1, self.panels.len().max(1)));
        let numbered = self.numbered();
        for ((title, y_label, y_max, bars), area) in self.panels.iter().zip(areas) {
            draw_panel(&area, title, y_label, *y_max, bars, numbered)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    y_max: Option<f64>,
    bars: &[GroupBar],
    numbered: bool,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let top = y_max.unwrap_or_else(|| {
        let m = bars
            .iter()
            .flat_map(|b| b.runs.iter().copied().chain([b.mean, b.ci.1]))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        if m > 0.0 {
            m * 1.1
        } else {
            1.0
        }
    });
    let n = bars.len().max(1);
    let labels: Vec<String> = bars
        .iter()
        .enumerate()
        .map(|(i, b)| {
            if numbered {
                (i + 1).to_string()
            } else {
                b.group.label()
            }
        })
        .collect();
    let groups: Vec<Group> = bars.iter().map(|b| b.group.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .caption(title, font(18))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(75)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..top)?;
    chart
        .configure_mesh()
        .y_label_formatter(&tick)
        .disable_x_mesh()
        .x_labels(2 * n + 1)
        .x_label_formatter(&|x| {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < labels.len() {
                labels[i as usize].clone()
            } else {
                String::new()
            }
        })
        .y_desc(y_label)
        .label_style(font(15))
        .axis_desc_style(font(16))
        .bold_line_style(GRID)
        .light_line_style(TRANSPARENT)
        .draw()?;
    for (i, bar) in bars.iter().enumerate() {
        let x = i as f64;
        let colour = shade(&bar.group, &groups);
        if bar.mean.is_finite() {
            chart.draw_series([
                Rectangle::new(
                    [(x - 0.32, 0.0), (x + 0.32, bar.mean)],
                    colour.mix(0.3).filled(),
                ),
                Rectangle::new(
                    [(x - 0.32, 0.0), (x + 0.32, bar.mean)],
                    colour.stroke_width(2),
                ),
            ])?;
        }
        if bar.ci.0.is_finite() && bar.ci.1 > bar.ci.0 {
            let ink = BLACK.stroke_width(2);
            chart.draw_series([
                PathElement::new(vec![(x, bar.ci.0), (x, bar.ci.1)], ink),
                PathElement::new(vec![(x - 0.08, bar.ci.0), (x + 0.08, bar.ci.0)], ink),
                PathElement::new(vec![(x - 0.08, bar.ci.1), (x + 0.08, bar.ci.1)], ink),
            ])?;
        }
        let m = bar.runs.len().max(1) as f64;
        chart.draw_series(bar.runs.iter().enumerate().map(|(j, v)| {
            // Runs spread evenly across the bar, so equal values stay distinguishable.
            let dx = -0.24 + 0.48 * (j as f64 + 0.5) / m;
            Circle::new((x + dx, *v), 4, colour.filled())
        }))?;
        chart.draw_series(bar.runs.iter().enumerate().map(|(j, v)| {
            let dx = -0.24 + 0.48 * (j as f64 + 0.5) / m;
            Circle::new((x + dx, *v), 4, BLACK.stroke_width(1))
        }))?;
    }
    Ok(())
}
