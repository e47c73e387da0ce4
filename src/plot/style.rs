//! The house rules every plot follows, in one place: tick and axis-name sizes, axis names with
//! their unit said once, where a legend goes so it covers no data, and the per-series dash
//! pattern and marker that keep coinciding curves visible.

use super::colour;
use plotters::prelude::*;
use std::ops::Range;

/// A series' style: colour, dash pattern (on, off px; `None` = solid), marker polygon.
pub(crate) type SeriesStyle = (RGBColor, Option<(u32, u32)>, Vec<(i32, i32)>);

/// Requested size of tick labels (plotters writes 0.806 of it: 14 gives 11.3 px, above the
/// 11 px floor of a 1280 px page where the figures are shown at 1:1).
pub(crate) const TICK_PX: u32 = 14;
/// Requested size of axis names.
pub(crate) const AXIS_PX: u32 = 15;

/// Unit suffixes of names and the unit each stands for.
const UNIT_SUFFIXES: [(&str, &str); 11] = [
    ("_m_s", "m/s"),
    ("_deg", "deg"),
    ("_mm", "mm"),
    ("_g", "g"),
    ("_kg", "kg"),
    ("_m", "m"),
    ("_s", "s"),
    ("_mpa", "MPa"),
    ("_min", "min"),
    ("_pct", "%"),
    ("_f", "F"),
];

/// An axis name for reading: `velocity_m_s` -> `velocity (m/s)`, `impact_velocity_m_s (m/s)`
/// -> `impact velocity (m/s)` (the unit said once), underscores as spaces.
pub fn axis_name(label: &str) -> String {
    let (stem, unit) = match label.rsplit_once(" (") {
        Some((s, u)) if u.ends_with(')') => (s, Some(&u[..u.len() - 1])),
        _ => (label, None),
    };
    for (suffix, u) in UNIT_SUFFIXES {
        if let Some(base) = stem.strip_suffix(suffix) {
            if !base.is_empty() && unit.is_none_or(|x| x == u) {
                return format!("{} ({u})", base.replace('_', " "));
            }
        }
    }
    match unit {
        Some(u) => format!("{} ({u})", stem.replace('_', " ")),
        None => stem.replace('_', " "),
    }
}

/// Where a legend of `rows` entries, the longest `chars` long, goes on a chart of `size` px:
/// the first corner (upper left, upper right, lower right, lower left) whose box covers none of
/// `points` (data coordinates in `x` by `y`), else upper left with the y range raised so the
/// box sits above every point. Returns the position and the y range to draw with.
pub(crate) fn place_legend(
    x: &Range<f64>,
    y: &Range<f64>,
    points: &[(f64, f64)],
    rows: usize,
    chars: usize,
    size: (u32, u32),
) -> (SeriesLabelPosition, Range<f64>) {
    let norm: Vec<(f64, f64)> = points
        .iter()
        .map(|&(px, py)| {
            (
                (px - x.start) / (x.end - x.start),
                (py - y.start) / (y.end - y.start),
            )
        })
        .collect();
    let (bw, bh) = legend_box_fraction(rows, chars, size);
    place_legend_normalized(&norm, bw, bh, y)
}

/// The legend box as fractions of the plotting area (width, height), with 5 px of margin.
pub(crate) fn legend_box_fraction(rows: usize, chars: usize, size: (u32, u32)) -> (f64, f64) {
    let area_w = size.0.saturating_sub(24 + 60).max(100) as f64;
    let area_h = size.1.saturating_sub(24 + 44 + 30).max(100) as f64;
    let w = 50.0 + 6.6 * chars as f64 + 10.0;
    let h = 12.0 + 18.0 * rows as f64 + 10.0;
    ((w / area_w).min(1.0), (h / area_h).min(1.0))
}

/// [`place_legend`] on points normalized to the unit square (x right, y up).
pub(crate) fn place_legend_normalized(
    norm: &[(f64, f64)],
    bw: f64,
    bh: f64,
    y: &Range<f64>,
) -> (SeriesLabelPosition, Range<f64>) {
    let free = |x0: f64, x1: f64, y0: f64, y1: f64| {
        !norm
            .iter()
            .any(|&(px, py)| px >= x0 && px <= x1 && py >= y0 && py <= y1)
    };
    let corners = [
        (SeriesLabelPosition::UpperLeft, 0.0, bw, 1.0 - bh, 1.0),
        (
            SeriesLabelPosition::UpperRight,
            1.0 - bw,
            1.0,
            1.0 - bh,
            1.0,
        ),
        (SeriesLabelPosition::LowerRight, 1.0 - bw, 1.0, 0.0, bh),
        (SeriesLabelPosition::LowerLeft, 0.0, bw, 0.0, bh),
    ];
    for (pos, x0, x1, y0, y1) in corners {
        if free(x0, x1, y0, y1) {
            return (pos, y.clone());
        }
    }
    // Raise the top: the highest point at fraction t must end up below 1 - bh.
    let top = norm.iter().map(|p| p.1).fold(0.0_f64, f64::max).max(0.0);
    let span = y.end - y.start;
    let new_span = span * top / (1.0 - bh - 0.02).max(0.2);
    let end = y.start + new_span.max(span);
    (SeriesLabelPosition::UpperLeft, y.start..end)
}

/// Points every `step` of the way along a polyline (so a legend box cannot sit on a segment).
pub(crate) fn densify(line: &[(f64, f64)], steps: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(line.len() * steps.max(1));
    for w in line.windows(2) {
        for k in 0..steps.max(1) {
            let t = k as f64 / steps.max(1) as f64;
            out.push((
                w[0].0 + t * (w[1].0 - w[0].0),
                w[0].1 + t * (w[1].1 - w[0].1),
            ));
        }
    }
    out.extend(line.last().copied());
    out
}

/// The style of series `i`: colour, dash pattern (on, off px; `None` = solid) and marker.
pub(crate) fn series_style(i: usize) -> SeriesStyle {
    let dash = match i % 4 {
        0 => None,
        1 => Some((9, 5)),
        2 => Some((3, 4)),
        _ => Some((14, 4)),
    };
    let marker = match i % 4 {
        0 => vec![
            (-4, -2),
            (-2, -4),
            (2, -4),
            (4, -2),
            (4, 2),
            (2, 4),
            (-2, 4),
            (-4, 2),
        ],
        1 => vec![(0, -5), (5, 4), (-5, 4)],
        2 => vec![(-4, -4), (4, -4), (4, 4), (-4, 4)],
        _ => vec![(0, -5), (5, 0), (0, 5), (-5, 0)],
    };
    (colour(i), dash, marker)
}

/// The dash segments of a legend swatch for a dash pattern: two strokes within 22 px.
pub(crate) fn swatch_segments(dash: Option<(u32, u32)>) -> ((i32, i32), (i32, i32)) {
    match dash {
        None => ((0, 10), (10, 22)),
        Some((on, off)) => {
            let on = on.min(9) as i32;
            let off = off as i32;
            ((0, on), (on + off, (2 * on + off).min(22)))
        }
    }
}

/// The legend swatch of styled series `$i` at `$p`: its stroke (dashed like the series) and
/// its marker (a macro: the composed element's type is not nameable across backends).
macro_rules! styled_swatch {
    ($i:expr, $p:expr) => {{
        let (c, dash, marker) = $crate::plot::series_style($i);
        let (a, b) = $crate::plot::swatch_segments(dash);
        EmptyElement::at($p)
            + PathElement::new(vec![(a.0, 0), (a.1, 0)], c.stroke_width(2))
            + PathElement::new(vec![(b.0, 0), (b.1, 0)], c.stroke_width(2))
            + Polygon::new(
                marker
                    .iter()
                    .map(|&(dx, dy)| (dx + 11, dy))
                    .collect::<Vec<_>>(),
                c.filled(),
            )
    }};
}
pub(crate) use styled_swatch;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::svg_check::{check_svg, SvgSummary};
    use crate::plot::*;

    /// The page's content is at most 1068 px wide at 1280 px (1100 px less 2 rem of padding),
    /// so a figure no wider is shown at 1:1 and its font sizes are what a reader sees.
    const PAGE_PX: f64 = 1068.0;

    fn checked(svg: &str) -> SvgSummary {
        let s = check_svg(svg).unwrap();
        let w = (0..s.nodes.len())
            .find(|&i| s.nodes[i].0 == "svg")
            .and_then(|i| s.num(i, "width"))
            .unwrap();
        assert!(w <= PAGE_PX, "figure {w} px wide is scaled down at 1280 px");
        let min = s.min_font_px().unwrap();
        assert!(min >= 11.0, "a label is {min} px: {:?}", s.texts);
        s
    }

    /// No drawn point lies in the legend box right of its swatch column (where the labels are).
    fn legend_clear(s: &SvgSummary) {
        let b = s.legend_box().expect("a legend");
        for (x, y) in s.points() {
            let inside = x > b[0] + 40.0 && x < b[0] + b[2] && y > b[1] && y < b[1] + b[3];
            assert!(!inside, "point ({x}, {y}) under the legend {b:?}");
        }
    }

    #[test]
    fn axis_names_say_the_unit_once() {
        assert_eq!(axis_name("velocity_m_s"), "velocity (m/s)");
        assert_eq!(
            axis_name("impact_velocity_m_s (m/s)"),
            "impact velocity (m/s)"
        );
        assert_eq!(axis_name("charge_g"), "charge (g)");
        assert_eq!(axis_name("S/N ratio (dB)"), "S/N ratio (dB)");
        assert_eq!(axis_name("nose"), "nose");
    }

    #[test]
    fn legend_goes_to_a_free_corner_or_above() {
        let y = 0.0..1.0;
        // Data only in the lower left: the upper left is free.
        let (p, r) = place_legend_normalized(&[(0.1, 0.1)], 0.3, 0.2, &y);
        assert!(matches!(p, SeriesLabelPosition::UpperLeft) && r == y);
        // Data in all four corners: the range is raised so the box is above the top point.
        let pts = [(0.05, 0.95), (0.95, 0.95), (0.05, 0.05), (0.95, 0.05)];
        let (_, r) = place_legend_normalized(&pts, 0.3, 0.2, &y);
        assert!((0.95 - r.start) / (r.end - r.start) < 1.0 - 0.2, "{r:?}");
    }

    #[test]
    fn interaction_plot_with_coinciding_lines() {
        // Two identical rows: the second is dashed and has its own marker.
        let d = InteractionData {
            factor_a: "charge_g".into(),
            factor_b: "nose".into(),
            levels_a: vec!["60".into(), "80".into(), "96".into()],
            levels_b: vec!["flat".into(), "ogive".into()],
            cell_means: vec![
                vec![Some(805.0), Some(924.0), Some(1019.0)],
                vec![Some(805.0), Some(924.0), Some(1019.0)],
            ],
        };
        let svg = interaction_svg("i", "impact_velocity_m_s (m/s)", &d).unwrap();
        let s = checked(&svg);
        assert!(s.texts.iter().any(|t| t == "charge (g)"));
        assert!(s.texts.iter().any(|t| t == "impact velocity (m/s)"));
        legend_clear(&s);
        // The dashed series is drawn as several short polylines.
        assert!(s.count("polyline") > 3, "{:?}", s.elements);
    }

    #[test]
    fn every_house_plot_meets_the_font_floor_and_keeps_its_legend_clear() {
        let band: Vec<BandPoint> = (0..=60)
            .map(|k| {
                let x = 800.0 + 200.0 * k as f64 / 60.0;
                let f = 40.0 + 0.02 * x;
                BandPoint {
                    x,
                    fit: f,
                    ci_low: f - 1.0,
                    ci_high: f + 1.0,
                    pi_low: f - 3.0,
                    pi_high: f + 3.0,
                }
            })
            .collect();
        let reg = RegressionPlot {
            title: "r".into(),
            x_label: "velocity (m/s)".into(),
            y_label: "angle (deg)".into(),
            points: vec![(800.0, 56.0), (900.0, 58.0), (1000.0, 60.5), (1000.0, 59.0)],
            band,
            level: 0.95,
        };
        let s = checked(&regression_svg(&reg).unwrap());
        legend_clear(&s);
        let hn: Vec<HalfNormalPoint> = (0..6)
            .map(|k| HalfNormalPoint {
                label: format!("term{k}"),
                abs_effect: k as f64,
                quantile: 0.1 + 0.3 * k as f64,
            })
            .collect();
        let s = checked(&half_normal_svg("h", "absolute contrast (deg)", &hn, Some(4.0)).unwrap());
        legend_clear(&s);
        let bars = vec![
            ContributionBar {
                source: "nose".into(),
                percent: 60.0,
                pooled: false,
            },
            ContributionBar {
                source: "Error".into(),
                percent: 40.0,
                pooled: false,
            },
        ];
        checked(&contribution_svg("c", &bars).unwrap());
        let eff = vec![FactorEffect {
            factor: "velocity_m_s".into(),
            levels: (0..3)
                .map(|k| LevelEffect {
                    level: format!("{}", 800 + 100 * k),
                    mean: 50.0 + k as f64,
                    std_error: None,
                })
                .collect(),
        }];
        checked(&main_effects_svg("m", "angle (deg)", &eff, 51.0).unwrap());
    }

    #[test]
    fn trajectories_at_equal_aspect_and_clipped_at_exit() {
        // Enters, turns and comes back out through the face at x = 300: clipped there.
        let path = vec![
            (0.0, 0.0),
            (100.0, -50.0),
            (200.0, -40.0),
            (300.0, 10.0),
            (400.0, 60.0),
        ];
        let c = crate::plot::trajectory::clip_at_exit(&path);
        assert_eq!(c.len(), 4);
        let last = c[3];
        assert!((last.0 - 280.0).abs() < 1e-9 && last.1 == 0.0, "{c:?}");
        // Equal aspect: the same data units per px along x and y of the plotting area.
        let ((w, h), x, y) = crate::plot::trajectory::equal_aspect(0.0..4500.0, -400.0..100.0);
        let (aw, ah) = (w as f64 - 84.0, h as f64 - 98.0);
        let (kx, ky) = ((x.end - x.start) / aw, (y.end - y.start) / ah);
        assert!((kx - ky).abs() < 1e-9 * kx, "{kx} {ky}");
        assert!(x.start <= 0.0 && x.end >= 4500.0 && y.start <= -400.0 && y.end >= 100.0);
    }
}
