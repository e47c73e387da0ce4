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
        let style = (FONT, 12)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Bottom));
        chart.draw_series(points.iter().map(|p| {
            Text::new(
                format!(" {}", p.label),
                (p.quantile, p.abs_effect),
                style.clone(),
            )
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
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)
    })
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
}
