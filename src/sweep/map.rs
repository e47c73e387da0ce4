//! The probability map: P(ricochet) over impact velocity and obliquity as shaded cells, its
//! 10 %, 50 % and 90 % contours (marching squares with linear interpolation along the cell
//! edges), and the deterministic critical-angle curve of the nominal inputs beside the 50 %
//! line. Drawn through plotters' SVG backend in the house style of `crate::plot`; owns drawing
//! and contouring only.

use crate::plot::{render, require_finite, tick, PlotError, FONT, SIZE};
use plotters::prelude::*;

/// The data of one map.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbabilityMap {
    /// Title.
    pub title: String,
    /// Grid velocities, m/s, increasing.
    pub velocities_m_s: Vec<f64>,
    /// Grid obliquities, deg, increasing.
    pub obliquities_deg: Vec<f64>,
    /// P(ricochet) at `[velocity][obliquity]`.
    pub p: Vec<Vec<f64>>,
    /// Deterministic critical angle (velocity m/s, obliquity deg) of the nominal inputs.
    pub critical: Vec<(f64, f64)>,
}

/// One contour segment: two (x, y) points.
pub type Segment = [(f64, f64); 2];

/// Contour segments of `z[i][j]` at `(xs[i], ys[j])` for `level`, by marching squares; a saddle
/// square is resolved by the mean of its corners.
pub fn contour(xs: &[f64], ys: &[f64], z: &[Vec<f64>], level: f64) -> Vec<Segment> {
    let mut out = Vec::new();
    let lerp = |p0: (f64, f64), p1: (f64, f64), v0: f64, v1: f64| {
        let t = (level - v0) / (v1 - v0);
        (p0.0 + t * (p1.0 - p0.0), p0.1 + t * (p1.1 - p0.1))
    };
    for i in 0..xs.len().saturating_sub(1) {
        for j in 0..ys.len().saturating_sub(1) {
            // Corners counter-clockwise from bottom left: a, b, c, d.
            let pts = [
                (xs[i], ys[j]),
                (xs[i + 1], ys[j]),
                (xs[i + 1], ys[j + 1]),
                (xs[i], ys[j + 1]),
            ];
            let v = [z[i][j], z[i + 1][j], z[i + 1][j + 1], z[i][j + 1]];
            let above = v.map(|x| x >= level);
            // Crossing on edge k (corner k to corner k+1), when its ends differ.
            let cross: Vec<Option<(f64, f64)>> = (0..4)
                .map(|k| {
                    let m = (k + 1) % 4;
                    (above[k] != above[m]).then(|| lerp(pts[k], pts[m], v[k], v[m]))
                })
                .collect();
            let edges: Vec<usize> = (0..4).filter(|&k| cross[k].is_some()).collect();
            let seg =
                |e0: usize, e1: usize| [cross[e0].expect("crossing"), cross[e1].expect("crossing")];
            match edges.len() {
                2 => out.push(seg(edges[0], edges[1])),
                4 => {
                    let centre_above = v.iter().sum::<f64>() / 4.0 >= level;
                    if centre_above == above[0] {
                        // a and c joined through the centre: cut off corners b and d.
                        out.push(seg(0, 1));
                        out.push(seg(2, 3));
                    } else {
                        // b and d joined: cut off corners a and c.
                        out.push(seg(3, 0));
                        out.push(seg(1, 2));
                    }
                }
                _ => {}
            }
        }
    }
    out
}

/// Cell edges half-way between grid points, extended by half a step at the ends.
fn edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    for k in 0..n - 1 {
        e.push(0.5 * (v[k] + v[k + 1]));
    }
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

/// The shade of probability p: white to dark blue (ColorBrewer Blues ends).
fn shade(p: f64) -> RGBColor {
    let (a, b) = ((247.0, 251.0, 255.0), (8.0, 48.0, 107.0));
    let t = p.clamp(0.0, 1.0);
    let mix = |x: f64, y: f64| (x + t * (y - x)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Draws the map; needs at least two velocities and two obliquities.
pub fn probability_map_svg(m: &ProbabilityMap) -> Result<String, PlotError> {
    const PLOT: &str = "probability map";
    let (vs, bs) = (&m.velocities_m_s, &m.obliquities_deg);
    if vs.len() < 2 || bs.len() < 2 {
        return Err(PlotError::BadData {
            plot: PLOT,
            reason: "needs at least two velocities and two obliquities".into(),
        });
    }
    require_finite(PLOT, "velocities", vs.iter().copied())?;
    require_finite(PLOT, "obliquities", bs.iter().copied())?;
    require_finite(PLOT, "probabilities", m.p.iter().flatten().copied())?;
    let (ex, ey) = (edges(vs), edges(bs));
    let x_range = ex[0]..ex[ex.len() - 1];
    let y_range = ey[0]..ey[ey.len() - 1];
    let lines: Vec<(f64, RGBColor, u32, String)> = vec![
        (0.1, RGBColor(120, 120, 120), 1, "P = 10 % and 90 %".into()),
        (0.5, RGBColor(213, 94, 0), 3, "P(ricochet) = 50 %".into()),
        (0.9, RGBColor(120, 120, 120), 1, String::new()),
    ];
    render(PLOT, (SIZE.0, SIZE.1 + 80), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(&m.title, (FONT, 18))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d(x_range.clone(), y_range.clone())?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .x_desc("impact velocity (m/s)")
            .y_desc("obliquity from the normal (deg)")
            .draw()?;
        chart.draw_series(m.p.iter().enumerate().flat_map(|(i, row)| {
            let (ex, ey) = (&ex, &ey);
            row.iter().enumerate().map(move |(j, &p)| {
                Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], shade(p).filled())
            })
        }))?;
        for (level, col, width, label) in &lines {
            let segs = contour(vs, bs, &m.p, *level);
            let (col, width) = (*col, *width);
            let s =
                chart
                    .draw_series(segs.iter().map(move |s| {
                        PathElement::new(vec![s[0], s[1]], col.stroke_width(width))
                    }))?;
            if !label.is_empty() {
                s.label(label.clone()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(width))
                });
            }
        }
        if !m.critical.is_empty() {
            chart
                .draw_series(LineSeries::new(
                    m.critical.iter().copied(),
                    BLACK.stroke_width(2),
                ))?
                .label("critical angle, nominal inputs (deterministic)")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
                });
            chart.draw_series(
                m.critical
                    .iter()
                    .map(|&p| Circle::new(p, 3, BLACK.filled())),
            )?;
        }
        crate::plot::draw_legend(&mut chart, SeriesLabelPosition::LowerRight)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::svg_check::check_svg;

    #[test]
    fn a_linear_field_contours_on_its_level_line() {
        // z = (x - 1) / 2 on x = 1, 2, 3: the 0.5 line is x = 2 exactly; 0.25 is x = 1.5.
        let xs = [1.0, 2.0, 3.0];
        let ys = [0.0, 1.0, 2.0, 3.0];
        let z: Vec<Vec<f64>> = xs.iter().map(|x| vec![(x - 1.0) / 2.0; 4]).collect();
        let segs = contour(&xs, &ys, &z, 0.25);
        assert_eq!(segs.len(), 3);
        for s in &segs {
            assert!(
                (s[0].0 - 1.5).abs() < 1e-12 && (s[1].0 - 1.5).abs() < 1e-12,
                "{s:?}"
            );
        }
        assert!(contour(&xs, &ys, &z, 2.0).is_empty());
    }

    #[test]
    fn a_saddle_is_resolved_by_its_centre() {
        // Corners a = 1 (0,0), b = 0 (1,0), c = 1 (1,1), d = 0 (0,1); the centre 0.5 >= 0.5 joins
        // a and c, so the segments cut off b and d: (0.5,0)-(1,0.5) and (0.5,1)-(0,0.5).
        let z = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
        let segs = contour(&[0.0, 1.0], &[0.0, 1.0], &z, 0.5);
        assert_eq!(
            segs,
            vec![[(0.5, 0.0), (1.0, 0.5)], [(0.5, 1.0), (0.0, 0.5)]]
        );
    }

    #[test]
    fn the_map_draws_cells_contours_and_curve() {
        let vs = vec![600.0, 700.0, 800.0];
        let bs = vec![40.0, 50.0, 60.0, 70.0];
        let p = vs
            .iter()
            .map(|_| {
                bs.iter()
                    .map(|b| ((b - 40.0) / 30.0f64).clamp(0.0, 1.0))
                    .collect()
            })
            .collect();
        let m = ProbabilityMap {
            title: "map".into(),
            velocities_m_s: vs,
            obliquities_deg: bs,
            p,
            critical: vec![(600.0, 55.0), (800.0, 56.0)],
        };
        let svg = probability_map_svg(&m).unwrap();
        let s = check_svg(&svg).unwrap();
        assert!(s.texts.iter().any(|t| t.contains("P(ricochet) = 50 %")));
        assert!(s.texts.iter().any(|t| t.contains("critical angle")));
        assert!(s.series_elements() >= 12);
    }
}
