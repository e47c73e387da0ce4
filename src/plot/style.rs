//! The house rules every plot follows, in one place: tick and axis-name sizes, axis names with
//! their unit said once, where a legend goes so it covers no data, and the per-series dash
//! pattern and marker that keep coinciding curves visible.

use super::colour;
use plotters::prelude::*;
use std::ops::Range;

/// A series' style: colour, dash pattern (on, off px; `None` = solid), marker polygon.
pub(crate) type SeriesStyle = (RGBColor, Option<(u32, u32)>, Vec<(i32, i32)>);

/// Requested size of tick labels (plotters writes 0.87 of it: 14 gives 12.2 px, above the
/// 11 px floor of a 1280 px page where the figures are shown at 1:1).
pub(crate) const TICK_PX: u32 = 14;
/// Requested size of axis names.
pub(crate) const AXIS_PX: u32 = 15;

/// Unit suffixes of names and the unit each stands for.
const UNIT_SUFFIXES: [(&str, &str); 8] = [
    ("_m_s", "m/s"),
    ("_deg", "deg"),
    ("_mm", "mm"),
    ("_g", "g"),
    ("_kg", "kg"),
    ("_m", "m"),
    ("_s", "s"),
    ("_mpa", "MPa"),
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
