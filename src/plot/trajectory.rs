//! Nose-tip trajectories for a sweep of obliquities at one impact velocity (like Fig. 9 of Xue,
//! Shen & Wang 2016): distance along the target face against height above it, one line per
//! obliquity, the target face drawn at zero, and each line's outcome in the legend.

use super::{
    colour, draw_legend, line_swatch, numeric_chart, padded_range, render, require_finite, tick,
    PlotError, SIZE,
};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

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
    let x_range = padded_range(p.paths.iter().flat_map(|t| t.points_mm.iter().map(|q| q.0)));
    let y_range = padded_range(
        p.paths
            .iter()
            .flat_map(|t| t.points_mm.iter().map(|q| q.1))
            .chain([0.0]),
    );
    render(PLOT, SIZE, |root| {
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
        for (i, t) in p.paths.iter().enumerate() {
            let c = colour(if i >= 6 { i + 1 } else { i });
            chart
                .draw_series(LineSeries::new(
                    t.points_mm.iter().copied(),
                    c.stroke_width(2),
                ))?
                .label(format!("{} deg: {}", tick(&t.obliquity_deg), t.outcome))
                .legend(line_swatch(c.stroke_width(2)));
        }
        draw_legend(&mut chart, SeriesLabelPosition::LowerRight)
    })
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
