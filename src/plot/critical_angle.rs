//! Critical ricochet angle against impact velocity, one curve per nose, with published values
//! overlaid: ranges (like Table 4 of Xue, Shen & Wang 2016) as vertical bars and measured points
//! (like its Table 1) as triangles. A nose keeps its colour across curve, bars and points.

use super::{
    colour, draw_legend, numeric_chart, padded_range, render, require_finite, PlotError, SIZE,
};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

/// A computed curve for one nose.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct CriticalCurve {
    /// Series name (e.g. "ogive (model)").
    pub nose: String,
    /// (velocity m/s, critical obliquity deg), sorted by velocity: dense enough to draw smooth.
    pub points: Vec<(f64, f64)>,
    /// Velocities (m/s) that carry the curve's marker, the ones the study asked for; empty marks
    /// every point.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub marked_m_s: Vec<f64>,
}

impl CriticalCurve {
    /// The points that carry a marker.
    fn marked(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.points.iter().copied().filter(|&(v, _)| {
            self.marked_m_s.is_empty()
                || self
                    .marked_m_s
                    .iter()
                    .any(|&m| (m - v).abs() <= 1e-9 * m.abs().max(1.0))
        })
    }
}

/// A published range of the critical angle at one velocity.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PaperRange {
    /// Nose the range belongs to (matched to a curve by this name's first word).
    pub nose: String,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Lower end, degrees.
    pub low_deg: f64,
    /// Upper end, degrees.
    pub high_deg: f64,
}

/// A published point value.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PaperPoint {
    /// Nose the value belongs to.
    pub nose: String,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Critical obliquity, degrees.
    pub angle_deg: f64,
}

fn key(name: &str) -> String {
    name.split_whitespace()
        .next()
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// Draws the curves and overlays; `ranges_label` and `points_label` name the sources in the legend.
pub fn critical_angle_svg(
    title: &str,
    curves: &[CriticalCurve],
    ranges: &[PaperRange],
    ranges_label: &str,
    points: &[PaperPoint],
    points_label: &str,
) -> Result<String, PlotError> {
    const PLOT: &str = "critical angle";
    let xs: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.0))
        .chain(ranges.iter().map(|r| r.velocity_m_s))
        .chain(points.iter().map(|p| p.velocity_m_s))
        .collect();
    let ys: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .chain(ranges.iter().flat_map(|r| [r.low_deg, r.high_deg]))
        .chain(points.iter().map(|p| p.angle_deg))
        .collect();
    require_finite(PLOT, "velocities", xs.iter().copied())?;
    require_finite(PLOT, "angles", ys.iter().copied())?;
    let mut names: Vec<String> = Vec::new();
    for n in curves
        .iter()
        .map(|c| key(&c.nose))
        .chain(ranges.iter().map(|r| key(&r.nose)))
        .chain(points.iter().map(|p| key(&p.nose)))
    {
        if !names.contains(&n) {
            names.push(n);
        }
    }
    let colour_of = |n: &str| colour(names.iter().position(|m| *m == key(n)).unwrap_or(0));
    let x_range = padded_range(xs);
    let y_range = padded_range(ys);
    let offset = 0.006 * (x_range.end - x_range.start);
    let mut obstacles: Vec<(f64, f64)> = curves
        .iter()
        .flat_map(|c| super::densify(&c.points, 20))
        .chain(ranges.iter().flat_map(|r| {
            super::densify(
                &[(r.velocity_m_s, r.low_deg), (r.velocity_m_s, r.high_deg)],
                10,
            )
        }))
        .chain(points.iter().map(|p| (p.velocity_m_s, p.angle_deg)))
        .collect();
    obstacles.sort_by(|a, b| a.0.total_cmp(&b.0));
    let rows = curves.len() + usize::from(!ranges.is_empty()) + usize::from(!points.is_empty());
    let chars = curves
        .iter()
        .map(|c| c.nose.chars().count())
        .chain([
            ranges_label.chars().count() + 8,
            points_label.chars().count() + 11,
        ])
        .max()
        .unwrap_or(10);
    let (position, y_range) =
        super::place_legend(&x_range, &y_range, &obstacles, rows, chars, SIZE);
    render(PLOT, SIZE, |root| {
        let mut chart = numeric_chart(
            root,
            title,
            18,
            x_range.clone(),
            y_range.clone(),
            "impact velocity (m/s)",
            "critical obliquity from the normal (deg)",
        )?;
        // Each curve has its own dash pattern and marker, so curves that coincide stay visible.
        for (k, c) in curves.iter().enumerate() {
            let col = colour_of(&c.nose);
            let (_, dash, marker) = super::series_style(k);
            let series = match dash {
                None => chart.draw_series(LineSeries::new(
                    c.points.iter().copied(),
                    col.stroke_width(2),
                ))?,
                Some((on, off)) => chart.draw_series(DashedLineSeries::new(
                    c.points.iter().copied(),
                    on,
                    off,
                    col.stroke_width(2),
                ))?,
            };
            let (a, b) = super::swatch_segments(dash);
            let m = marker.clone();
            series.label(c.nose.clone()).legend(move |p| {
                EmptyElement::at(p)
                    + PathElement::new(vec![(a.0, 0), (a.1, 0)], col.stroke_width(2))
                    + PathElement::new(vec![(b.0, 0), (b.1, 0)], col.stroke_width(2))
                    + Polygon::new(
                        m.iter().map(|&(dx, dy)| (dx + 11, dy)).collect::<Vec<_>>(),
                        col.filled(),
                    )
            });
            chart.draw_series(
                c.marked()
                    .map(|p| EmptyElement::at(p) + Polygon::new(marker.clone(), col.filled())),
            )?;
        }
        let mut first_range = true;
        for (k, r) in ranges.iter().enumerate() {
            let col = colour_of(&r.nose);
            let slot = names.iter().position(|m| *m == key(&r.nose)).unwrap_or(k) as f64;
            let x = r.velocity_m_s + (slot - (names.len() as f64 - 1.0) / 2.0) * offset;
            let bar = chart.draw_series(std::iter::once(PathElement::new(
                vec![(x, r.low_deg), (x, r.high_deg)],
                col.mix(0.7).stroke_width(5),
            )))?;
            if first_range {
                first_range = false;
                let g = colour(6);
                bar.label(format!("{ranges_label} (range)"))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x + 10, y - 6), (x + 10, y + 6)], g.stroke_width(5))
                    });
            }
        }
        if !points.is_empty() {
            let g = colour(6);
            for (k, p) in points.iter().enumerate() {
                let col = colour_of(&p.nose);
                let s = chart.draw_series(std::iter::once(TriangleMarker::new(
                    (p.velocity_m_s, p.angle_deg),
                    8,
                    ShapeStyle::from(&col).filled(),
                )))?;
                if k == 0 {
                    s.label(format!("{points_label} (measured)"))
                        .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 7, g.filled()));
                }
            }
        }
        draw_legend(&mut chart, position)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::assert_svg;

    #[test]
    fn curves_ranges_and_points_share_colours() {
        let curves = vec![CriticalCurve {
            nose: "ogive (model)".into(),
            points: vec![(800.0, 58.0), (900.0, 62.0), (1000.0, 67.0)],
            marked_m_s: Vec::new(),
        }];
        let ranges = vec![PaperRange {
            nose: "ogive".into(),
            velocity_m_s: 800.0,
            low_deg: 56.0,
            high_deg: 61.0,
        }];
        let points = vec![PaperPoint {
            nose: "ogive".into(),
            velocity_m_s: 805.0,
            angle_deg: 58.0,
        }];
        let svg = critical_angle_svg(
            "Critical angle",
            &curves,
            &ranges,
            "Table 4",
            &points,
            "Table 1",
        )
        .unwrap();
        let s = assert_svg(
            &svg,
            &[
                "ogive (model)",
                "Table 4 (range)",
                "Table 1 (measured)",
                "impact velocity (m/s)",
            ],
            4,
        );
        // the nose's colour (first palette entry, rgb(0,114,178)) is used by curve, bar and point
        let blue = s
            .attributes
            .iter()
            .filter(|(_, _, v)| v.contains("#0072B2") || v.contains("rgb(0,114,178)"))
            .count();
        assert!(blue >= 3, "{blue}");
    }
}
