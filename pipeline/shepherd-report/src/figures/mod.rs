//! The report's figures, each drawn once through plotters' generic backend API and
//! rendered twice: SVG (inlined into the HTML) and PNG. PNG text is rasterised with
//! ab_glyph from DejaVu Sans, registered from the bytes the `dejavu` crate ships, so no
//! system font library is involved.

mod bars;
mod curves;
mod decisions;
mod episode_strip;
mod scaling;
mod scatter;
mod strombom_2014;
mod trajectory;

use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::error::ReportError;
use crate::group::{Group, Variant};

pub use bars::{EvaluationBars, GroupBar};
pub use curves::{CurvePanel, TrainingCurves};
pub use decisions::DecisionBars;
pub use episode_strip::{frame_at, EpisodeStrip, StripLane};
pub use scaling::{ScalingPanel, ScalingPlot, ScalingSeries};
pub use scatter::{PairedPanel, PairedScatter};
pub use strombom_2014::{DistancePlot, DistancePoint, MapPanel, SuccessMap};
pub use trajectory::TrajectoryView;

/// The font family every text element names (registered for PNG; browsers use their own
/// sans-serif for the SVG).
pub const FAMILY: &str = "sans-serif";

/// A figure: its size and how to draw it on any backend.
pub trait Plot {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>;
}

/// A figure as the document holds it: the SVG text (inlined into the HTML, and
/// `figures/<stem>.svg`).
#[derive(Debug, Clone)]
pub struct Rendered {
    pub stem: String,
    pub caption: String,
    pub svg: String,
}

fn register_fonts() {
    static FONTS: Once = Once::new();
    FONTS.call_once(|| {
        // The bytes are a valid TrueType font compiled into the binary; failure is a bug.
        plotters::style::register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("DejaVu Sans is a valid font"));
        plotters::style::register_font(FAMILY, FontStyle::Bold, dejavu::sans::bold())
            .unwrap_or_else(|_| panic!("DejaVu Sans Bold is a valid font"));
    });
}

/// Draws `plot` as SVG and as PNG: the figure, and the PNG's bytes.
pub fn render(
    plot: &impl Plot,
    stem: &str,
    caption: String,
) -> Result<(Rendered, Vec<u8>), ReportError> {
    register_fonts();
    let failed = |message: String| ReportError::Figure {
        figure: stem.to_string(),
        message,
    };
    let size = plot.size();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| failed(e.to_string()))?;
        plot.draw(&root).map_err(|e| failed(e.to_string()))?;
        root.present().map_err(|e| failed(e.to_string()))?;
    }

    let mut pixels = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| failed(e.to_string()))?;
        plot.draw(&root).map_err(|e| failed(e.to_string()))?;
        root.present().map_err(|e| failed(e.to_string()))?;
    }
    let png = encode_png(&pixels, size).map_err(failed)?;
    let figure = Rendered {
        stem: stem.to_string(),
        caption,
        svg,
    };
    Ok((figure, png))
}

fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, String> {
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, w, h);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
        writer.write_image_data(rgb).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// A text style of the report's family.
pub fn font(size: u32) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size).into_font()).color(&BLACK)
}

/// A title style (bold).
pub fn title_font(size: u32) -> TextStyle<'static> {
    TextStyle::from((FAMILY, size, FontStyle::Bold).into_font()).color(&BLACK)
}

pub fn rgb((r, g, b): (u8, u8, u8)) -> RGBColor {
    RGBColor(r, g, b)
}

/// The colour of `group` among `all` (the groups of one figure): who's colour, lightened
/// step by step for each further variant of the same who, so variants stay apart and the
/// first (in report order) keeps the full colour.
pub fn shade(group: &Group, all: &[Group]) -> RGBColor {
    let mut variants: Vec<&Variant> = all
        .iter()
        .filter(|g| g.who == group.who)
        .map(|g| &g.variant)
        .collect();
    variants.sort();
    variants.dedup();
    let k = variants
        .iter()
        .position(|v| **v == group.variant)
        .unwrap_or(0);
    let t = if variants.len() > 1 {
        0.6 * k as f64 / (variants.len() - 1) as f64
    } else {
        0.0
    };
    let (r, g, b) = group.colour();
    let lift = |c: u8| (f64::from(c) + t * (255.0 - f64::from(c))).round() as u8;
    RGBColor(lift(r), lift(g), lift(b))
}

/// Light grey of the grid lines.
pub const GRID: RGBColor = RGBColor(225, 225, 225);

/// `[lo, hi]` padded by 5% (and widened when flat) for an axis.
pub fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !lo.is_finite() || !hi.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-9 {
        return (lo - 1.0, hi + 1.0);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Axis tick text: whole numbers without decimals, others with at most two.
pub fn tick(x: &f64) -> String {
    if (x - x.round()).abs() < 1e-9 {
        format!("{:.0}", x.round())
    } else {
        let s = format!("{x:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
    .replacen('-', "−", 1)
}
