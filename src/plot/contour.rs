//! Contour plot of a fitted quadratic over two numeric factors in natural units: the surface as
//! filled bands of a colour-blind-safe sequential scale (viridis) with a labelled colour bar,
//! the band edges as contour lines from a marching-squares pass ([`contour_lines`]), the
//! design points (with the number of runs where points repeat), the outline of the region the
//! design spans (the convex hull of its points: a CCD's axial points lie outside the cube) and
//! the stationary point, named, when it lies inside the plotted region.
//!
//! The plot evaluates the quadratic it is given; it fits nothing.

use super::isolines::{contour_lines, convex_hull, nice_levels};
use super::{numeric_chart, render, require_finite, tick, PlotError, FONT, TICK_PX};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// z = intercept + x*x_coef + y*y_coef + xx*x^2 + yy*y^2 + xy*x*y, in natural units.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Quadratic2 {
    /// Constant term.
    pub intercept: f64,
    /// Coefficient of x.
    pub x: f64,
    /// Coefficient of y.
    pub y: f64,
    /// Coefficient of x^2.
    pub xx: f64,
    /// Coefficient of y^2.
    pub yy: f64,
    /// Coefficient of x*y.
    pub xy: f64,
}

impl Quadratic2 {
    /// The surface's value at (x, y).
    pub fn at(&self, x: f64, y: f64) -> f64 {
        self.intercept + x * (self.x + self.xx * x + self.xy * y) + y * (self.y + self.yy * y)
    }
}

/// A design point projected onto the plotted plane, with the number of runs there.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ContourPoint {
    /// Natural x.
    pub x: f64,
    /// Natural y.
    pub y: f64,
    /// Runs of the design at this point (a count is written beside it when above 1).
    pub runs: usize,
}

/// A marked point with its label (the stationary point: `maximum, 80.21 %`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct MarkedPoint {
    /// Natural x.
    pub x: f64,
    /// Natural y.
    pub y: f64,
    /// The label written beside the marker.
    pub label: String,
}

/// Everything the contour plot draws.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ContourPlot {
    /// Title.
    pub title: String,
    /// x-axis name with its unit (the factor's name, e.g. `velocity_m_s`).
    pub x_label: String,
    /// y-axis name with its unit.
    pub y_label: String,
    /// The response's name with its unit (the colour bar's title).
    pub z_label: String,
    /// The fitted surface over the two plotted factors.
    pub surface: Quadratic2,
    /// Plotted x range (natural units), low and high.
    pub x_range: [f64; 2],
    /// Plotted y range (natural units), low and high.
    pub y_range: [f64; 2],
    /// The design's points in the plotted plane.
    pub points: Vec<ContourPoint>,
    /// The stationary point, drawn when inside the plotted ranges.
    pub stationary: Option<MarkedPoint>,
}

/// Figure size in px (the colour bar right of the chart, the legend row under it).
const SIZE: (u32, u32) = (760, 600);
/// Width of the colour bar's column, px.
const BAR_COLUMN: u32 = 130;
/// Height of the legend row, px.
const LEGEND_ROW: u32 = 40;
/// Side of a filled cell, px (the bands are painted cell by cell on whole pixels).
const CELL_PX: u32 = 3;
/// Grid nodes per axis of the marching-squares pass.
const GRID: usize = 121;
/// The stationary point's colour (the palette's vermillion).
const MARK: RGBColor = RGBColor(213, 94, 0);

/// Viridis (matplotlib's default sequential map, colour-blind safe): five anchors, linear
/// between them, `t` in [0, 1] from dark purple to yellow.
fn viridis(t: f64) -> RGBColor {
    const A: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let s = t.clamp(0.0, 1.0) * 4.0;
    let i = (s.floor() as usize).min(3);
    let f = s - i as f64;
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    let (a, b) = (A[i], A[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The band of `v` among `levels` (0 = below the second level), clamped to the bands.
fn band(levels: &[f64], v: f64) -> usize {
    let bands = levels.len().saturating_sub(1).max(1);
    levels[1..].partition_point(|l| *l <= v).min(bands - 1)
}

/// The band's colour, spread over the scale.
fn band_colour(i: usize, bands: usize) -> RGBColor {
    viridis((i as f64 + 0.5) / bands.max(1) as f64)
}

/// The grid the contour lines are traced on: node coordinates and values.
type Grid = (Vec<f64>, Vec<f64>, Vec<Vec<f64>>);

fn grid(p: &ContourPlot) -> Grid {
    let lin = |r: [f64; 2]| -> Vec<f64> {
        (0..GRID)
            .map(|k| r[0] + (r[1] - r[0]) * k as f64 / (GRID - 1) as f64)
            .collect()
    };
    let (xs, ys) = (lin(p.x_range), lin(p.y_range));
    let z = ys
        .iter()
        .map(|&y| xs.iter().map(|&x| p.surface.at(x, y)).collect())
        .collect();
    (xs, ys, z)
}

fn check(p: &ContourPlot) -> Result<(), PlotError> {
    const PLOT: &str = "contour plot";
    let s = p.surface;
    require_finite(
        PLOT,
        "coefficients",
        [s.intercept, s.x, s.y, s.xx, s.yy, s.xy],
    )?;
    require_finite(PLOT, "ranges", p.x_range.into_iter().chain(p.y_range))?;
    if !(p.x_range[1] > p.x_range[0] && p.y_range[1] > p.y_range[0]) {
        return Err(PlotError::BadData {
            plot: PLOT,
            reason: format!("empty range x {:?}, y {:?}", p.x_range, p.y_range),
        });
    }
    require_finite(
        PLOT,
        "design points",
        p.points.iter().flat_map(|q| [q.x, q.y]),
    )
}

/// Draws the contour plot.
pub fn contour_svg(p: &ContourPlot) -> Result<String, PlotError> {
    check(p)?;
    let (xs, ys, z) = grid(p);
    let (lo, hi) = z
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let levels = nice_levels(lo, hi, 10);
    render("contour plot", SIZE, |root| {
        let (upper, legend) = root.split_vertically(SIZE.1 - LEGEND_ROW);
        let (chart_area, bar_area) = upper.split_horizontally(SIZE.0 - BAR_COLUMN);
        let (xr, yr) = (p.x_range[0]..p.x_range[1], p.y_range[0]..p.y_range[1]);
        let mut chart = numeric_chart(
            &chart_area,
            &p.title,
            18,
            xr.clone(),
            yr.clone(),
            &p.x_label,
            &p.y_label,
        )?;
        fill_bands(
            &chart.plotting_area().strip_coord_spec(),
            p,
            &levels,
            &xr,
            &yr,
        )?;
        let line = BLACK.mix(0.45).stroke_width(1);
        for &l in &levels[1..levels.len() - 1] {
            for c in contour_lines(&xs, &ys, &z, l) {
                chart.draw_series(LineSeries::new(c, line))?;
            }
        }
        let marked = draw_design(&mut chart, p)?;
        let (_, py) = chart.plotting_area().get_pixel_range();
        colour_bar(&bar_area, &levels, &p.z_label, (py.start, py.end))?;
        draw_legend_row(&legend, marked)?;
        Ok(())
    })
}

/// Paints the plotting area cell by cell, each cell the colour of its band at its centre.
/// Cells of one band along a row are one rectangle, so the file stays small.
fn fill_bands(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    p: &ContourPlot,
    levels: &[f64],
    xr: &Range<f64>,
    yr: &Range<f64>,
) -> Result<(), Box<dyn std::error::Error>> {
    let (w, h) = area.dim_in_pixel();
    let bands = levels.len() - 1;
    let at = |px: u32, py: u32| {
        let x = xr.start + (xr.end - xr.start) * (px as f64 + 0.5 * CELL_PX as f64) / w as f64;
        let y = yr.end - (yr.end - yr.start) * (py as f64 + 0.5 * CELL_PX as f64) / h as f64;
        band(levels, p.surface.at(x, y))
    };
    for py in (0..h).step_by(CELL_PX as usize) {
        let y1 = (py + CELL_PX + 1).min(h) as i32;
        let mut start = 0u32;
        let mut current = at(0, py);
        let mut px = CELL_PX;
        loop {
            let next = (px < w).then(|| at(px, py));
            if next != Some(current) {
                // One px into the next run and row (drawn over by them): no seam between
                // cells when a browser scales the figure down.
                let x1 = (px + 1).min(w) as i32;
                let style = band_colour(current, bands).filled();
                area.draw(&Rectangle::new(
                    [(start as i32, py as i32), (x1, y1)],
                    style,
                ))?;
                match next {
                    Some(b) => (start, current) = (px, b),
                    None => break,
                }
            }
            px += CELL_PX;
        }
    }
    Ok(())
}

/// A label on a pale box (readable on any band), its left edge at `(x, y)` centred vertically.
fn boxed_label<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    text: &str,
    (x, y): (i32, i32),
) -> Result<(), Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let w = (text.chars().count() as f64 * 6.9).ceil() as i32 + 6;
    area.draw(&Rectangle::new(
        [(x, y - 8), (x + w, y + 8)],
        WHITE.mix(0.8).filled(),
    ))?;
    let style =
        TextStyle::from((FONT, TICK_PX).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    area.draw(&Text::new(text.to_string(), (x + 3, y), style))?;
    Ok(())
}

/// The region's outline, the design points with their run counts and the stationary point
/// (when inside the plotted ranges: returns whether it was drawn).
fn draw_design(
    chart: &mut super::NumericChart<'_, '_>,
    p: &ContourPlot,
) -> Result<bool, Box<dyn std::error::Error>> {
    let pts: Vec<(f64, f64)> = p.points.iter().map(|q| (q.x, q.y)).collect();
    let mut hull = convex_hull(&pts);
    if hull.len() >= 3 {
        hull.push(hull[0]);
        chart.draw_series(DashedLineSeries::new(hull, 8, 5, BLACK.stroke_width(2)))?;
    }
    chart.draw_series(pts.iter().map(|&q| Circle::new(q, 5, WHITE.filled())))?;
    chart.draw_series(
        pts.iter()
            .map(|&q| Circle::new(q, 5, BLACK.stroke_width(2))),
    )?;
    let area = chart.plotting_area().strip_coord_spec();
    let (px0, py0) = chart.plotting_area().get_pixel_range();
    let local = |q: (f64, f64)| {
        let (x, y) = chart.backend_coord(&q);
        (x - px0.start, y - py0.start)
    };
    for q in p.points.iter().filter(|q| q.runs > 1) {
        let (x, y) = local((q.x, q.y));
        boxed_label(&area, &format!("×{}", q.runs), (x + 8, y - 12))?;
    }
    let Some(s) = &p.stationary else {
        return Ok(false);
    };
    let inside = (p.x_range[0]..=p.x_range[1]).contains(&s.x)
        && (p.y_range[0]..=p.y_range[1]).contains(&s.y);
    if inside {
        let (x, y) = local((s.x, s.y));
        area.draw(&Polygon::new(star((x, y), 9), MARK.filled()))?;
        area.draw(&PathElement::new(
            {
                let mut v = star((x, y), 9);
                v.push(v[0]);
                v
            },
            WHITE.stroke_width(1),
        ))?;
        boxed_label(&area, &s.label, (x + 12, y + 12))?;
    }
    Ok(inside)
}

/// A five-pointed star of outer radius `r` px centred on `c`.
fn star(c: (i32, i32), r: i32) -> Vec<(i32, i32)> {
    (0..10)
        .map(|k| {
            let rad = if k % 2 == 0 {
                r as f64
            } else {
                0.45 * r as f64
            };
            let a = std::f64::consts::PI * (k as f64 / 5.0 - 0.5);
            (
                c.0 + (rad * a.cos()).round() as i32,
                c.1 + (rad * a.sin()).round() as i32,
            )
        })
        .collect()
}

/// The colour bar: one box per band from the lowest (bottom) to the highest, each level
/// written beside its edge, the response's name along the bar.
fn colour_bar(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    levels: &[f64],
    title: &str,
    (top, bottom): (i32, i32),
) -> Result<(), Box<dyn std::error::Error>> {
    let bands = levels.len() - 1;
    let (bx0, bx1) = (14, 34);
    let h = (bottom - top) as f64;
    let edge = |k: usize| bottom - (h * k as f64 / bands as f64).round() as i32;
    for i in 0..bands {
        let style = band_colour(i, bands).filled();
        area.draw(&Rectangle::new([(bx0, edge(i + 1)), (bx1, edge(i))], style))?;
    }
    area.draw(&Rectangle::new(
        [(bx0, top), (bx1, bottom)],
        BLACK.stroke_width(1),
    ))?;
    let style =
        TextStyle::from((FONT, TICK_PX).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, l) in levels.iter().enumerate() {
        area.draw(&PathElement::new(
            vec![(bx1, edge(k)), (bx1 + 4, edge(k))],
            BLACK,
        ))?;
        area.draw(&Text::new(tick(l), (bx1 + 7, edge(k)), style.clone()))?;
    }
    let name = TextStyle::from((FONT, super::AXIS_PX).into_font())
        .pos(Pos::new(HPos::Center, VPos::Center))
        .transform(FontTransform::Rotate270);
    area.draw(&Text::new(
        super::axis_name(title),
        (BAR_COLUMN as i32 - 16, (top + bottom) / 2),
        name,
    ))?;
    Ok(())
}

/// The legend under the chart: design point, design region and (when given) stationary point.
fn draw_legend_row(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    stationary: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let y = 16;
    let style =
        TextStyle::from((FONT, TICK_PX).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    area.draw(&Circle::new((80, y), 5, WHITE.filled()))?;
    area.draw(&Circle::new((80, y), 5, BLACK.stroke_width(2)))?;
    area.draw(&Text::new(
        "design point (×n: n runs there)".to_string(),
        (92, y),
        style.clone(),
    ))?;
    area.draw(&PathElement::new(
        vec![(330, y), (342, y)],
        BLACK.stroke_width(2),
    ))?;
    area.draw(&PathElement::new(
        vec![(348, y), (360, y)],
        BLACK.stroke_width(2),
    ))?;
    area.draw(&Text::new(
        "region of the design".to_string(),
        (368, y),
        style.clone(),
    ))?;
    if stationary {
        area.draw(&Polygon::new(star((530, y), 8), MARK.filled()))?;
        area.draw(&Text::new("stationary point".to_string(), (544, y), style))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::assert_svg;

    fn montgomery_like() -> ContourPlot {
        // A maximum at (87, 176): z = 80 - 0.1 (x - 87)^2 - 0.05 (y - 176)^2, expanded.
        let (x0, y0) = (87.0, 176.0);
        ContourPlot {
            title: "Contour of yield".into(),
            x_label: "time_min".into(),
            y_label: "temperature (F)".into(),
            z_label: "yield (%)".into(),
            surface: Quadratic2 {
                intercept: 80.0 - 0.1 * x0 * x0 - 0.05 * y0 * y0,
                x: 0.2 * x0,
                y: 0.1 * y0,
                xx: -0.1,
                yy: -0.05,
                xy: 0.0,
            },
            x_range: [77.0, 93.0],
            y_range: [167.0, 183.0],
            points: vec![
                ContourPoint {
                    x: 80.0,
                    y: 170.0,
                    runs: 1,
                },
                ContourPoint {
                    x: 90.0,
                    y: 180.0,
                    runs: 1,
                },
                ContourPoint {
                    x: 85.0,
                    y: 175.0,
                    runs: 5,
                },
                ContourPoint {
                    x: 90.0,
                    y: 170.0,
                    runs: 1,
                },
            ],
            stationary: Some(MarkedPoint {
                x: x0,
                y: y0,
                label: "maximum, 80 %".into(),
            }),
        }
    }

    #[test]
    fn the_svg_holds_its_labels_bands_and_the_marker_where_expected() {
        let p = montgomery_like();
        let svg = contour_svg(&p).unwrap();
        let s = assert_svg(
            &svg,
            &[
                "Contour of yield",
                "time (min)",
                "temperature (F)",
                "yield (%)",
                "×5",
                "maximum, 80 %",
                "stationary point",
                "region of the design",
            ],
            20,
        );
        // The house floor: shown at 1:1 on a 1280 px page (at most 1068 px wide), no label
        // under 11 px.
        assert!(SIZE.0 <= 1068, "{SIZE:?}");
        let min = s.min_font_px().unwrap();
        assert!(min >= 11.0, "a label is {min} px: {:?}", s.texts);
        // The colour bar's level labels: round numbers between the surface's extremes.
        assert!(s.texts.iter().any(|t| t == "80"), "{:?}", s.texts);
        // The design points are white circles (drawn filled, then outlined): their centres
        // map natural to px linearly; the star's centroid must sit where (87, 176) maps.
        let circles: Vec<(f64, f64)> = (0..s.nodes.len())
            .filter(|&i| s.nodes[i].0 == "circle")
            .filter_map(|i| Some((s.num(i, "cx")?, s.num(i, "cy")?)))
            .collect();
        // The first design point drawn is (80, 170), the second (90, 180).
        let (c0, c1) = (circles[0], circles[1]);
        let px = c0.0 + (87.0 - 80.0) / 10.0 * (c1.0 - c0.0);
        let py = c0.1 + (176.0 - 170.0) / 10.0 * (c1.1 - c0.1);
        let star = (0..s.nodes.len())
            .find(|&i| {
                s.nodes[i].0 == "polygon"
                    && s.nodes[i]
                        .1
                        .iter()
                        .any(|(k, v)| k == "fill" && v == "#D55E00")
            })
            .expect("the stationary point's star");
        let pts: Vec<(f64, f64)> = s.nodes[star]
            .1
            .iter()
            .find(|(k, _)| k == "points")
            .unwrap()
            .1
            .split_whitespace()
            .map(|q| {
                let (a, b) = q.split_once(',').unwrap();
                (a.parse().unwrap(), b.parse().unwrap())
            })
            .collect();
        let n = pts.len() as f64;
        let (sx, sy) = pts
            .iter()
            .fold((0.0, 0.0), |(a, b), q| (a + q.0 / n, b + q.1 / n));
        assert!(
            (sx - px).abs() < 2.0 && (sy - py).abs() < 2.0,
            "star at ({sx}, {sy}), expected ({px}, {py})"
        );
    }

    #[test]
    fn a_stationary_point_outside_the_range_is_not_drawn() {
        let mut p = montgomery_like();
        p.stationary.as_mut().unwrap().x = 120.0;
        let svg = contour_svg(&p).unwrap();
        let s = assert_svg(&svg, &["region of the design"], 20);
        assert!(!s
            .texts
            .iter()
            .any(|t| t == "maximum, 80 %" || t == "stationary point"));
        // Neither the star nor its legend entry is drawn.
        let stars = s
            .attributes
            .iter()
            .filter(|(e, k, v)| e == "polygon" && k == "fill" && v == "#D55E00")
            .count();
        assert_eq!(stars, 0);
        p.x_range = [1.0, 1.0];
        assert!(contour_svg(&p).is_err());
    }
}
