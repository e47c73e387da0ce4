//! Nose-tip trajectories for a sweep of obliquities at one impact velocity (like Fig. 9 of Xue,
//! Shen & Wang 2016): distance along the target face against height above it, one line per
//! obliquity, the target face drawn at zero, and each line's outcome in the legend.

use super::{
    colour, draw_legend, line_swatch, numeric_chart, padded_range, render, require_finite, tick,
    PlotError, SIZE,
};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// One trajectory: the obliquity it started at, what happened, and the nose-tip path.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct TrajectoryPath {
    /// Obliquity from the target normal, degrees.
    pub obliquity_deg: f64,
    /// Outcome as the model names it ("ricochet", "embed", "perforate").
    pub outcome: String,
    /// Nose-tip path as (distance along the face, height above the face), millimetres;
    /// negative height is inside the target.
    pub points_mm: Vec<(f64, f64)>,
}

/// A sweep of trajectories at one velocity.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct TrajectoryPlot {
    /// Title, naming the projectile and target.
    pub title: String,
    /// Impact velocity of every path, m/s.
    pub velocity_m_s: f64,
    /// The paths, in obliquity order.
    pub paths: Vec<TrajectoryPath>,
}

/// Draws the trajectory sweep.
pub fn trajectory_svg(p: &TrajectoryPlot) -> Result<String, PlotError> {
    const PLOT: &str = "trajectories";
    require_finite(
        PLOT,
        "paths",
        p.paths
            .iter()
            .flat_map(|t| t.points_mm.iter().flat_map(|&(x, y)| [x, y])),
    )?;
    let paths: Vec<Vec<(f64, f64)>> = p.paths.iter().map(|t| clip_at_exit(&t.points_mm)).collect();
    let x_range = padded_range(paths.iter().flatten().map(|q| q.0));
    let y_range = padded_range(paths.iter().flatten().map(|q| q.1).chain([0.0]));
    let (size, x_range, y_range) = equal_aspect(x_range, y_range);
    let obstacles: Vec<(f64, f64)> = paths
        .iter()
        .flat_map(|t| super::densify(t, 4))
        .chain(super::densify(
            &[(x_range.start, 0.0), (x_range.end, 0.0)],
            40,
        ))
        .collect();
    let chars = p
        .paths
        .iter()
        .map(|t| t.outcome.chars().count() + 10)
        .max()
        .unwrap_or(12);
    let (position, y_range) = super::place_legend(
        &x_range,
        &y_range,
        &obstacles,
        p.paths.len() + 1,
        chars,
        size,
    );
    render(PLOT, size, |root| {
        let mut chart = numeric_chart(
            root,
            &p.title,
            18,
            x_range.clone(),
            y_range.clone(),
            "distance along the target face (mm)",
            "nose-tip height above the face (mm)",
        )?;
        let face = colour(6);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x_range.start, 0.0), (x_range.end, 0.0)],
                face.stroke_width(2),
            )))?
            .label("target face")
            .legend(line_swatch(face.stroke_width(2)));
        for (i, (t, path)) in p.paths.iter().zip(&paths).enumerate() {
            let c = colour(if i >= 6 { i + 1 } else { i });
            chart
                .draw_series(LineSeries::new(path.iter().copied(), c.stroke_width(2)))?
                .label(format!("{} deg: {}", tick(&t.obliquity_deg), t.outcome))
                .legend(line_swatch(c.stroke_width(2)));
        }
        draw_legend(&mut chart, position)
    })
}

/// The path up to where the nose tip comes back out through the face (y = 0 after it went
/// in), the crossing interpolated: what follows is free flight the model does not describe.
pub(crate) fn clip_at_exit(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(points.len());
    let mut inside = false;
    for (k, &q) in points.iter().enumerate() {
        if inside && q.1 >= 0.0 {
            let prev = points[k - 1];
            let t = if q.1 != prev.1 {
                prev.1 / (prev.1 - q.1)
            } else {
                1.0
            };
            out.push((prev.0 + t * (q.0 - prev.0), 0.0));
            return out;
        }
        inside |= q.1 < 0.0;
        out.push(q);
    }
    out
}

/// A figure size and ranges with one millimetre the same length along both axes: the height
/// follows the data's aspect within 300-720 px, then the shorter span is widened.
pub(crate) fn equal_aspect(x: Range<f64>, y: Range<f64>) -> ((u32, u32), Range<f64>, Range<f64>) {
    let (w, margins_w, margins_h) = (SIZE.0, 24.0 + 60.0, 24.0 + 44.0 + 30.0);
    let area_w = w as f64 - margins_w;
    let (dx, dy) = (x.end - x.start, y.end - y.start);
    let area_h = (area_w * dy / dx).clamp(300.0 - margins_h, 720.0 - margins_h);
    let h = (area_h + margins_h).round() as u32;
    let scale = (dx / area_w).max(dy / area_h);
    let (nx, ny) = (scale * area_w, scale * area_h);
    let xc = 0.5 * (x.start + x.end);
    let x = xc - 0.5 * nx..xc + 0.5 * nx;
    // Keep the top where it is (the face and exits are there); grow downwards.
    let y = y.end - ny..y.end;
    ((w, h), x, y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::assert_svg;

    #[test]
    fn one_line_per_obliquity_and_the_face() {
        let path = |o: f64, out: &str| TrajectoryPath {
            obliquity_deg: o,
            outcome: out.into(),
            points_mm: (0..20)
                .map(|k| (k as f64, -(k as f64) * (90.0 - o) / 90.0))
                .collect(),
        };
        let p = TrajectoryPlot {
            title: "ogive, 35CrMnSi, 900 m/s".into(),
            velocity_m_s: 900.0,
            paths: vec![path(60.0, "embed"), path(70.0, "ricochet")],
        };
        let svg = trajectory_svg(&p).unwrap();
        let s = assert_svg(
            &svg,
            &["60 deg: embed", "70 deg: ricochet", "target face", "(mm)"],
            3,
        );
        assert!(s.count("polyline") >= 2, "{:?}", s.elements);
    }
}
