//! Percent-contribution bar chart: one bar per ANOVA source (factors, interactions, error), the
//! height its share of the total sum of squares, labelled with its value.

use super::{
    category_chart, colour, draw_legend, render, require_finite, seg_end, PlotError, FONT, SIZE,
};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};

/// One bar: an ANOVA source and its percent contribution.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct ContributionBar {
    /// Source name (factor, interaction or "Error").
    pub source: String,
    /// Percent of the total sum of squares (0-100; Taguchi's pure form may be slightly negative).
    pub percent: f64,
    /// Whether the term was pooled into the error (drawn pale, marked "pooled"; its share is
    /// also inside the error bar).
    #[serde(default)]
    pub pooled: bool,
}

/// Draws the percent-contribution chart.
pub fn contribution_svg(title: &str, bars: &[ContributionBar]) -> Result<String, PlotError> {
    const PLOT: &str = "percent contribution";
    require_finite(
        PLOT,
        "percent contributions",
        bars.iter().map(|b| b.percent),
    )?;
    let n = bars.len();
    let is_error =
        |s: &str| s.eq_ignore_ascii_case("error") || s.to_ascii_lowercase().starts_with("error");
    let lo = bars.iter().map(|b| b.percent).fold(0.0_f64, f64::min);
    let hi = bars
        .iter()
        .map(|b| b.percent)
        .fold(0.0_f64, f64::max)
        .max(1.0)
        * 1.15;
    let y = lo.min(0.0)..hi;
    // Bars and their value labels are data: sample them, normalized, for the legend's place.
    let norm: Vec<(f64, f64)> = bars
        .iter()
        .enumerate()
        .flat_map(|(i, b)| {
            let top = (b.percent.max(0.0) + 0.1 * hi - y.start) / (y.end - y.start);
            (0..=8).flat_map(move |k| {
                let x = (i as f64 + 0.1 + 0.8 * k as f64 / 8.0) / n as f64;
                (0..=8).map(move |j| (x, top * j as f64 / 8.0))
            })
        })
        .collect();
    let pooled_any = bars.iter().any(|b| b.pooled);
    let rows = 1 + usize::from(bars.iter().any(|b| is_error(&b.source))) + usize::from(pooled_any);
    let (bw, bh) = super::legend_box_fraction(rows, 30, SIZE);
    let (position, y) = super::place_legend_normalized(&norm, bw, bh, &y);
    render(PLOT, SIZE, |root| {
        let mut chart = category_chart(
            root,
            title,
            20,
            bars.iter()
                .map(|b| {
                    if b.pooled {
                        format!("{} (pooled)", b.source)
                    } else {
                        b.source.clone()
                    }
                })
                .collect(),
            y.clone(),
            "source",
            "contribution to total sum of squares (%)",
        )?;
        chart
            .draw_series(
                bars.iter()
                    .enumerate()
                    .filter(|(_, b)| !is_error(&b.source) && !b.pooled)
                    .map(|(i, b)| {
                        let mut r = Rectangle::new(
                            [(SegmentValue::Exact(i), 0.0), (seg_end(i, n), b.percent)],
                            colour(0).filled(),
                        );
                        r.set_margin(0, 0, 12, 12);
                        r
                    }),
            )?
            .label("factor or interaction")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour(0).filled()));
        if bars.iter().any(|b| is_error(&b.source)) {
            chart
                .draw_series(
                    bars.iter()
                        .enumerate()
                        .filter(|(_, b)| is_error(&b.source))
                        .map(|(i, b)| {
                            let mut r = Rectangle::new(
                                [(SegmentValue::Exact(i), 0.0), (seg_end(i, n), b.percent)],
                                colour(6).filled(),
                            );
                            r.set_margin(0, 0, 12, 12);
                            r
                        }),
                )?
                .label("error (residual)")
                .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour(6).filled()));
        }
        if pooled_any {
            let pale = colour(0).mix(0.35);
            chart
                .draw_series(
                    bars.iter()
                        .enumerate()
                        .filter(|(_, b)| b.pooled)
                        .map(|(i, b)| {
                            let mut r = Rectangle::new(
                                [(SegmentValue::Exact(i), 0.0), (seg_end(i, n), b.percent)],
                                pale.filled(),
                            );
                            r.set_margin(0, 0, 12, 12);
                            r
                        }),
                )?
                .label("pooled into the error (share inside the error bar)")
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], pale.filled()));
        }
        chart.draw_series(bars.iter().enumerate().map(|(i, b)| {
            Text::new(
                format!("{:.1} %", b.percent),
                (SegmentValue::CenterOf(i), b.percent.max(0.0) + 0.03 * hi),
                (FONT, 14)
                    .into_font()
                    .color(&BLACK)
                    .pos(Pos::new(HPos::Center, VPos::Bottom)),
            )
        }))?;
        draw_legend(&mut chart, position)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::assert_svg;

    #[test]
    fn bars_and_value_labels() {
        let bars = vec![
            ContributionBar {
                source: "nose".into(),
                percent: 49.6,
                pooled: false,
            },
            ContributionBar {
                source: "material".into(),
                percent: 43.1,
                pooled: true,
            },
            ContributionBar {
                source: "Error".into(),
                percent: 7.3,
                pooled: false,
            },
        ];
        let svg = contribution_svg("Percent contribution", &bars).unwrap();
        let s = assert_svg(
            &svg,
            &[
                "49.6 %",
                "43.1 %",
                "7.3 %",
                "material (pooled)",
                "error (residual)",
                "pooled into the error",
            ],
            3,
        );
        assert!(s.count("rect") >= 4, "{:?}", s.elements);
    }

    #[test]
    fn empty_is_an_error() {
        assert!(contribution_svg("t", &[]).is_err());
    }
}
