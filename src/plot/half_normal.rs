//! Half-normal plot of effects: absolute effects against half-normal quantiles. Inactive effects
//! fall on a line through the origin; active ones stand off to the upper right. Used for saturated
//! designs where no error degrees of freedom remain. An optional margin of error (Lenth) is drawn.

use super::{
    colour, draw_legend, line_swatch, numeric_chart, padded_range, render, require_finite, tick,
    PlotError, FONT, SIZE,
};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// One effect: its label, absolute size and the half-normal quantile it is plotted against.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct HalfNormalPoint {
    /// Effect label (factor, contrast or column).
    pub label: String,
    /// Absolute effect size, in response units.
    pub abs_effect: f64,
    /// Half-normal quantile for this effect's rank.
    pub quantile: f64,
}

/// Draws the half-normal plot; `margin_of_error` (e.g. Lenth's ME) is drawn as a dashed line.
pub fn half_normal_svg(
    title: &str,
    effect_label: &str,
    points: &[HalfNormalPoint],
    margin_of_error: Option<f64>,
) -> Result<String, PlotError> {
    const PLOT: &str = "half-normal";
    require_finite(PLOT, "effects", points.iter().map(|p| p.abs_effect))?;
    require_finite(PLOT, "quantiles", points.iter().map(|p| p.quantile))?;
    let x_hi = padded_range(points.iter().map(|p| p.quantile).chain([0.0])).end * 1.15;
    let y_hi = padded_range(
        points
            .iter()
            .map(|p| p.abs_effect)
            .chain([0.0])
            .chain(margin_of_error.filter(|m| m.is_finite())),
    )
    .end;
    let (x_range, y_range) = (0.0..x_hi, 0.0..y_hi);
    let offsets = label_offsets(points, &x_range, &y_range);
    let mut obstacles: Vec<(f64, f64)> =
        points.iter().map(|p| (p.quantile, p.abs_effect)).collect();
    // The labels' extents count as data too: sample each label box in data units.
    let (sx, sy) = px_per_unit(&x_range, &y_range);
    for (p, &(dx, dy)) in points.iter().zip(&offsets) {
        let w = label_width(&p.label) as f64;
        for k in 0..=6 {
            let px = dx as f64 + w * k as f64 / 6.0;
            for py in [dy as f64, dy as f64 + LABEL_H as f64] {
                obstacles.push((p.quantile + px / sx, p.abs_effect - py / sy));
            }
        }
    }
    if let Some(me) = margin_of_error.filter(|m| m.is_finite()) {
        obstacles.extend(super::densify(&[(0.0, me), (x_hi, me)], 40));
    }
    let rows = 1 + usize::from(margin_of_error.is_some());
    let (position, y_range) = super::place_legend(&x_range, &y_range, &obstacles, rows, 34, SIZE);
    let y_hi = y_range.end;
    let offsets = label_offsets(points, &x_range, &y_range);
    render(PLOT, SIZE, |root| {
        let mut chart = numeric_chart(
            root,
            title,
            20,
            0.0..x_hi,
            0.0..y_hi,
            "half-normal quantile",
            effect_label,
        )?;
        let c = colour(0);
        chart
            .draw_series(
                points
                    .iter()
                    .map(|p| Circle::new((p.quantile, p.abs_effect), 5, c.filled())),
            )?
            .label("absolute effect")
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, c.filled()));
        let style = (FONT, LABEL_PX)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Top));
        chart.draw_series(points.iter().zip(&offsets).map(|(p, &off)| {
            EmptyElement::at((p.quantile, p.abs_effect))
                + Text::new(p.label.clone(), off, style.clone())
        }))?;
        if let Some(me) = margin_of_error.filter(|m| m.is_finite()) {
            let m = colour(1);
            chart
                .draw_series(DashedLineSeries::new(
                    vec![(0.0, me), (x_hi, me)],
                    6,
                    4,
                    m.stroke_width(1),
                ))?
                .label(format!("margin of error (Lenth) = {}", tick(&me)))
                .legend(line_swatch(m.stroke_width(1)));
        }
        draw_legend(&mut chart, position)
    })
}

/// Requested label size (written as 0.806 of it, 11.3 px).
const LABEL_PX: u32 = 14;
/// Label box height in px.
const LABEL_H: i32 = 14;
/// The plotting area of a house chart of [`SIZE`], in px: left, top, right, bottom.
const AREA: (f64, f64, f64, f64) = (72.0, 38.0, 708.0, 384.0);

/// Estimated width of a label in px (about 0.6 em a character at 11.3 px, rounded up).
fn label_width(s: &str) -> i32 {
    (s.chars().count() as f64 * 6.9).ceil() as i32 + 2
}

/// Pixels per data unit along x and y.
fn px_per_unit(x: &Range<f64>, y: &Range<f64>) -> (f64, f64) {
    (
        (AREA.2 - AREA.0) / (x.end - x.start),
        (AREA.3 - AREA.1) / (y.end - y.start),
    )
}

/// Each label's offset in px from its point (top-left corner of the label): the first of a
/// few candidate spots around the point whose box overlaps no label placed before it, no other
/// point and stays inside the plot; points are placed largest effect first. When no spot is
/// free the one with the least overlap is taken.
pub(crate) fn label_offsets(
    points: &[HalfNormalPoint],
    x: &Range<f64>,
    y: &Range<f64>,
) -> Vec<(i32, i32)> {
    let (sx, sy) = px_per_unit(x, y);
    let px: Vec<(f64, f64)> = points
        .iter()
        .map(|p| {
            (
                AREA.0 + (p.quantile - x.start) * sx,
                AREA.3 - (p.abs_effect - y.start) * sy,
            )
        })
        .collect();
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[b].abs_effect.total_cmp(&points[a].abs_effect));
    let mut placed: Vec<[f64; 4]> = Vec::new();
    let mut out = vec![(6, -LABEL_H - 2); points.len()];
    for &i in &order {
        let w = label_width(&points[i].label);
        let h = LABEL_H;
        let candidates = [
            (7, -h - 2),
            (7, 3),
            (-w - 7, -h - 2),
            (-w - 7, 3),
            (-w / 2, -h - 8),
            (-w / 2, 8),
            (7, -2 * h - 6),
            (7, h + 6),
            (-w - 7, -2 * h - 6),
            (-w - 7, h + 6),
            (7, -3 * h - 10),
            (w / 2, -2 * h - 6),
            (-w - 7, -3 * h - 10),
            (7, 2 * h + 10),
        ];
        let overlap = |(dx, dy): (i32, i32)| -> f64 {
            let b = [
                px[i].0 + dx as f64,
                px[i].1 + dy as f64,
                px[i].0 + (dx + w) as f64,
                px[i].1 + (dy + h) as f64,
            ];
            let mut o: f64 = placed.iter().map(|q| area_of_overlap(&b, q)).sum();
            for (k, p) in px.iter().enumerate() {
                let disc = [p.0 - 5.0, p.1 - 5.0, p.0 + 5.0, p.1 + 5.0];
                if k != i || area_of_overlap(&b, &disc) > 0.0 {
                    o += area_of_overlap(&b, &disc);
                }
            }
            let outside = (AREA.0 - b[0]).max(0.0)
                + (b[2] - AREA.2).max(0.0)
                + (AREA.1 - b[1]).max(0.0)
                + (b[3] - AREA.3).max(0.0);
            o + 100.0 * outside
        };
        let best = candidates
            .iter()
            .copied()
            .map(|c| (c, overlap(c)))
            .fold(None::<((i32, i32), f64)>, |acc, (c, o)| match acc {
                Some((_, bo)) if bo <= o => acc,
                _ => Some((c, o)),
            })
            .map(|(c, _)| c)
            .unwrap_or((7, -h - 2));
        placed.push([
            px[i].0 + best.0 as f64,
            px[i].1 + best.1 as f64,
            px[i].0 + (best.0 + w) as f64,
            px[i].1 + (best.1 + h) as f64,
        ]);
        out[i] = best;
    }
    out
}

/// Area of the intersection of two boxes [left, top, right, bottom].
fn area_of_overlap(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let w = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let h = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    w * h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::assert_svg;

    #[test]
    fn labels_every_effect() {
        let pts = vec![
            HalfNormalPoint {
                label: "nose".into(),
                abs_effect: 10.3,
                quantile: 1.15,
            },
            HalfNormalPoint {
                label: "velocity".into(),
                abs_effect: 0.9,
                quantile: 0.32,
            },
        ];
        let svg =
            half_normal_svg("Half-normal plot", "absolute effect (deg)", &pts, Some(4.0)).unwrap();
        let s = assert_svg(
            &svg,
            &[
                "nose",
                "velocity",
                "half-normal quantile",
                "margin of error",
            ],
            2,
        );
        assert!(s.count("circle") >= 3);
    }

    #[test]
    fn clustered_labels_do_not_overlap() {
        // Five effects within a few pixels of each other: every label box stays clear of the
        // others (the placement tries spots around each point, largest effect first).
        let pts: Vec<HalfNormalPoint> = (0..5)
            .map(|k| HalfNormalPoint {
                label: format!("material[level {k}]"),
                abs_effect: 3.0 + 0.02 * k as f64,
                quantile: 0.8 + 0.01 * k as f64,
            })
            .collect();
        let (x, y) = (0.0..2.0, 0.0..9.0);
        let off = label_offsets(&pts, &x, &y);
        let (sx, sy) = px_per_unit(&x, &y);
        let boxes: Vec<[f64; 4]> = pts
            .iter()
            .zip(&off)
            .map(|(p, &(dx, dy))| {
                let (px, py) = (AREA.0 + p.quantile * sx, AREA.3 - p.abs_effect * sy);
                let w = label_width(&p.label) as f64;
                [
                    px + dx as f64,
                    py + dy as f64,
                    px + dx as f64 + w,
                    py + (dy + LABEL_H) as f64,
                ]
            })
            .collect();
        for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                assert_eq!(
                    area_of_overlap(&boxes[i], &boxes[j]),
                    0.0,
                    "{i} {j}: {boxes:?}"
                );
            }
        }
        let svg = half_normal_svg("t", "absolute contrast (deg)", &pts, None).unwrap();
        assert_svg(&svg, &["material[level 4]"], 5);
    }
}
