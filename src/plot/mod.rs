//! SVG plots of a study's results, one file per kind of plot, all drawn through plotters' SVG
//! backend (text is written as SVG `<text>`, so no system fonts are needed).
//!
//! Every plot takes plain data (the structs below derive serde so a report can store them in
//! `results.json` and redraw them later) and returns the SVG document as a `String`. This module
//! owns drawing only: it computes no statistics and runs no model.

mod contour;
mod contribution;
mod correlation;
mod critical_angle;
mod half_normal;
mod interaction;
mod isolines;
mod main_effects;
mod pareto;
mod regression;
mod residuals;
pub(crate) mod style;
pub mod svg_check;
mod trajectory;

pub use contour::{contour_svg, ContourPlot, ContourPoint, MarkedPoint, Quadratic2};
pub use contribution::{contribution_svg, ContributionBar};
pub use correlation::{correlation_svg, CorrelationMap};
pub use critical_angle::{critical_angle_svg, CriticalCurve, PaperPoint, PaperRange};
pub use half_normal::{half_normal_svg, HalfNormalPoint};
pub use interaction::{interaction_svg, InteractionData};
pub use isolines::{contour_lines, nice_levels};
pub use main_effects::{main_effects_svg, FactorEffect, LevelEffect};
pub use pareto::{pareto_svg, EffectBar};
pub use regression::{regression_svg, BandPoint, RegressionPlot};
pub use residuals::{residuals_svg, ResidualPanel};
pub use style::axis_name;
pub(crate) use style::{
    densify, legend_box_fraction, place_legend, place_legend_normalized, series_style,
    styled_swatch, swatch_segments, AXIS_PX, TICK_PX,
};
pub use trajectory::{trajectory_svg, TrajectoryPath, TrajectoryPlot};

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;

/// Errors from drawing a plot.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The data cannot be drawn (empty, or not finite), with what was wrong.
    #[error("plot {plot}: {reason}")]
    BadData {
        /// Which plot.
        plot: &'static str,
        /// What was wrong with its data.
        reason: String,
    },
    /// plotters failed while drawing.
    #[error("plot {plot}: drawing failed: {reason}")]
    Draw {
        /// Which plot.
        plot: &'static str,
        /// The backend's message.
        reason: String,
    },
}

/// Default plot size in pixels (width, height).
pub(crate) const SIZE: (u32, u32) = (720, 440);
/// Font family for every label (SVG viewers map it to a system font).
pub(crate) const FONT: &str = "sans-serif";

/// Colour-blind-safe palette (Okabe & Ito 2008), used in order for series.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(240, 228, 66),
];

/// The i-th series colour, cycling through the palette.
pub(crate) fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

/// Draws into a fresh SVG document of `size` and returns its text.
pub(crate) fn render<F>(plot: &'static str, size: (u32, u32), draw: F) -> Result<String, PlotError>
where
    F: FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), Box<dyn std::error::Error>>,
{
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        let result = root
            .fill(&WHITE)
            .map_err(|e| e.to_string())
            .and_then(|_| draw(&root).map_err(|e| e.to_string()))
            .and_then(|_| root.present().map_err(|e| e.to_string()));
        result.map_err(|reason| PlotError::Draw { plot, reason })?;
    }
    Ok(buf)
}

/// Draws the series legend in the house style (14 px requested, 11.3 px written, on a pale
/// box) at `position`
/// (choose it with [`place_legend`] so it covers no data).
pub(crate) fn draw_legend<'a, 'b: 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, SVGBackend<'b>, CT>,
    position: SeriesLabelPosition,
) -> Result<(), Box<dyn std::error::Error>> {
    chart
        .configure_series_labels()
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()?;
    Ok(())
}

/// Checks that every value is finite, naming the plot and what was bad.
pub(crate) fn require_finite(
    plot: &'static str,
    what: &str,
    values: impl IntoIterator<Item = f64>,
) -> Result<(), PlotError> {
    let mut n = 0usize;
    for v in values {
        n += 1;
        if !v.is_finite() {
            return Err(PlotError::BadData {
                plot,
                reason: format!("{what} holds a value that is not finite ({v})"),
            });
        }
    }
    if n == 0 {
        return Err(PlotError::BadData {
            plot,
            reason: format!("{what} is empty"),
        });
    }
    Ok(())
}

/// The range of `values` widened by 8 % on each side (and to at least 1 unit when all are equal).
pub(crate) fn padded_range(values: impl IntoIterator<Item = f64>) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() || !hi.is_finite() {
        return 0.0..1.0;
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.08 * span
    } else {
        0.5_f64.max(0.05 * lo.abs())
    };
    (lo - pad)..(hi + pad)
}

/// A numeric chart in the house style.
pub(crate) type NumericChart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// A chart with one category per level along x and numbers along y, in the house style.
pub(crate) type CategoryChart<'a, 'b> = ChartContext<
    'a,
    SVGBackend<'b>,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::ranged1d::SegmentedCoord<plotters::coord::types::RangedCoordusize>,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// The house style's chart frame: caption of `title_px`, 12 px margin, label areas of 44 px
/// (x) and 60 px (y).
fn house_builder<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    title_px: u32,
) -> ChartBuilder<'a, 'static, SVGBackend<'b>> {
    let mut builder = ChartBuilder::on(root);
    builder
        .caption(title, (FONT, title_px))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(60);
    builder
}

/// Builds a numeric chart in the house style (caption of `title_px`, 12 px margin, label areas
/// of 44 and 60 px) and draws its mesh with few-digit ticks and both axis names.
pub(crate) fn numeric_chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    title_px: u32,
    x: Range<f64>,
    y: Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> Result<NumericChart<'a, 'b>, Box<dyn std::error::Error>> {
    let mut chart = house_builder(root, title, title_px).build_cartesian_2d(x, y)?;
    house_mesh(
        chart.configure_mesh().x_label_formatter(&tick),
        x_desc,
        y_desc,
    )?;
    Ok(chart)
}

/// Builds a chart of `labels.len()` categories along x in the house style and draws its mesh
/// (no vertical grid lines, the labels under their segments, both axis names).
pub(crate) fn category_chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    title_px: u32,
    labels: Vec<String>,
    y: Range<f64>,
    x_desc: &str,
    y_desc: &str,
) -> Result<CategoryChart<'a, 'b>, Box<dyn std::error::Error>> {
    let n = labels.len();
    let mut chart = house_builder(root, title, title_px).build_cartesian_2d(categories(n), y)?;
    let fmt = move |v: &SegmentValue<usize>| match v {
        SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
            labels.get(*i).cloned().unwrap_or_default()
        }
        SegmentValue::Last => String::new(),
    };
    house_mesh(
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n + 1)
            .x_label_formatter(&fmt),
        x_desc,
        y_desc,
    )?;
    Ok(chart)
}

/// Finishes a chart's mesh in the house style (few-digit y ticks, tick and axis-name fonts, both
/// axis names) and draws it; the caller has set up the x axis.
fn house_mesh<X, Y>(
    mesh: &mut MeshStyle<'_, '_, X, Y, SVGBackend<'_>>,
    x_desc: &str,
    y_desc: &str,
) -> Result<(), Box<dyn std::error::Error>>
where
    X: Ranged + ValueFormatter<X::ValueType>,
    X::ValueType: std::fmt::Debug,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    mesh.y_label_formatter(&tick)
        .label_style((FONT, TICK_PX))
        .axis_desc_style((FONT, AXIS_PX))
        .x_desc(axis_name(x_desc))
        .y_desc(axis_name(y_desc))
        .draw()?;
    Ok(())
}

/// The legend swatch of a line series: a 20 px stroke in `style`.
pub(crate) fn line_swatch(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// Formats a tick value with few digits (plotters' default prints long floats).
pub(crate) fn tick(v: &f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.1e}")
    } else if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// A categorical axis of `n` equal segments, one per level (values `CenterOf(0..n)`).
pub(crate) fn categories(
    n: usize,
) -> plotters::coord::ranged1d::SegmentedCoord<plotters::coord::types::RangedCoordusize> {
    use plotters::coord::ranged1d::IntoSegmentedCoord;
    // plotters' usize range is inclusive of its end, so n segments need 0..n-1.
    (0..n.saturating_sub(1)).into_segmented()
}

/// The right edge of segment `i` of `n`.
pub(crate) fn seg_end(i: usize, n: usize) -> SegmentValue<usize> {
    if i + 1 >= n {
        SegmentValue::Last
    } else {
        SegmentValue::Exact(i + 1)
    }
}

#[cfg(test)]
pub(crate) mod test_util {
    use super::svg_check::{check_svg, SvgSummary};

    /// Parses an SVG and asserts it is well formed, holds every label and at least `min_paths`
    /// drawn series elements (polylines, paths, polygons, circles or rects beyond the background).
    pub fn assert_svg(svg: &str, labels: &[&str], min_series: usize) -> SvgSummary {
        let summary = check_svg(svg).unwrap_or_else(|e| panic!("not well-formed XML: {e}\n{svg}"));
        for label in labels {
            assert!(
                summary.texts.iter().any(|t| t.contains(label)),
                "label {label:?} missing from texts {:?}",
                summary.texts
            );
        }
        assert!(
            summary.series_elements() >= min_series,
            "expected at least {min_series} series elements, found {}",
            summary.series_elements()
        );
        summary
    }
}
