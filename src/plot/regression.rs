//! Regression fit: the data points, the fitted curve, its confidence band (for the mean) and its
//! prediction band (for a new observation), on a numeric x axis with units.

use super::{
    colour, draw_legend, line_swatch, numeric_chart, padded_range, render, require_finite,
    PlotError, SIZE,
};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

/// The fit and its intervals at one x.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct BandPoint {
    /// Predictor value.
    pub x: f64,
    /// Fitted mean response.
    pub fit: f64,
    /// Confidence interval for the mean, lower end.
    pub ci_low: f64,
    /// Confidence interval for the mean, upper end.
    pub ci_high: f64,
    /// Prediction interval for a new observation, lower end.
    pub pi_low: f64,
    /// Prediction interval for a new observation, upper end.
    pub pi_high: f64,
}

/// Everything the regression plot shows.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RegressionPlot {
    /// Title (usually the fitted equation).
    pub title: String,
    /// Predictor name with unit.
    pub x_label: String,
    /// Response name with unit.
    pub y_label: String,
    /// Observed (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Fit and bands on a grid of x, sorted by x.
    pub band: Vec<BandPoint>,
    /// Confidence level of both bands, e.g. 0.95.
    pub level: f64,
}

/// Draws the regression plot.
pub fn regression_svg(p: &RegressionPlot) -> Result<String, PlotError> {
    const PLOT: &str = "regression";
    require_finite(
        PLOT,
        "data points",
        p.points.iter().flat_map(|&(x, y)| [x, y]),
    )?;
    require_finite(
        PLOT,
        "band",
        p.band
            .iter()
            .flat_map(|b| [b.x, b.fit, b.ci_low, b.ci_high, b.pi_low, b.pi_high]),
    )?;
    let x_range = padded_range(
        p.points
            .iter()
            .map(|q| q.0)
            .chain(p.band.iter().map(|b| b.x)),
    );
    let y_range = padded_range(
        p.points
            .iter()
            .map(|q| q.1)
            .chain(p.band.iter().flat_map(|b| [b.pi_low, b.pi_high])),
    );
    let pct = format!("{:.0} %", 100.0 * p.level);
    let mut obstacles: Vec<(f64, f64)> = p.points.clone();
    for b in &p.band {
        obstacles.extend([(b.x, b.fit), (b.x, b.pi_low), (b.x, b.pi_high)]);
        obstacles.extend(super::densify(&[(b.x, b.pi_low), (b.x, b.pi_high)], 8));
    }
    let (position, y_range) = super::place_legend(&x_range, &y_range, &obstacles, 4, 22, SIZE);
    render(PLOT, SIZE, |root| {
        let mut chart = numeric_chart(
            root,
            &p.title,
            18,
            x_range.clone(),
            y_range.clone(),
            &p.x_label,
            &p.y_label,
        )?;
        let band = |lo: fn(&BandPoint) -> f64, hi: fn(&BandPoint) -> f64| -> Vec<(f64, f64)> {
            p.band
                .iter()
                .map(|b| (b.x, hi(b)))
                .chain(p.band.iter().rev().map(|b| (b.x, lo(b))))
                .collect()
        };
        let (pi_c, ci_c, fit_c, pt_c) = (colour(5), colour(0), colour(0), colour(1));
        chart
            .draw_series(std::iter::once(Polygon::new(
                band(|b| b.pi_low, |b| b.pi_high),
                pi_c.mix(0.18).filled(),
            )))?
            .label(format!("{pct} prediction band"))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 20, y + 5)], pi_c.mix(0.18).filled())
            });
        chart
            .draw_series(std::iter::once(Polygon::new(
                band(|b| b.ci_low, |b| b.ci_high),
                ci_c.mix(0.30).filled(),
            )))?
            .label(format!("{pct} confidence band"))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 20, y + 5)], ci_c.mix(0.30).filled())
            });
        chart
            .draw_series(LineSeries::new(
                p.band.iter().map(|b| (b.x, b.fit)),
                fit_c.stroke_width(2),
            ))?
            .label("fit")
            .legend(line_swatch(fit_c.stroke_width(2)));
        chart
            .draw_series(p.points.iter().map(|&q| Circle::new(q, 5, pt_c.filled())))?
            .label("data")
            .legend(move |(x, y)| Circle::new((x + 10, y), 5, pt_c.filled()));
        draw_legend(&mut chart, position)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::assert_svg;

    #[test]
    fn draws_bands_fit_and_points() {
        let band: Vec<BandPoint> = (0..5)
            .map(|i| {
                let x = 600.0 + 100.0 * i as f64;
                BandPoint {
                    x,
                    fit: x / 20.0,
                    ci_low: x / 20.0 - 1.0,
                    ci_high: x / 20.0 + 1.0,
                    pi_low: x / 20.0 - 3.0,
                    pi_high: x / 20.0 + 3.0,
                }
            })
            .collect();
        let p = RegressionPlot {
            title: "eta = 0.05 v".into(),
            x_label: "impact velocity (m/s)".into(),
            y_label: "critical angle (deg)".into(),
            points: vec![(652.0, 40.0), (743.0, 45.0)],
            band,
            level: 0.95,
        };
        let svg = regression_svg(&p).unwrap();
        let s = assert_svg(
            &svg,
            &[
                "95 % prediction band",
                "95 % confidence band",
                "fit",
                "data",
                "impact velocity (m/s)",
            ],
            4,
        );
        assert!(s.count("polygon") >= 2, "{:?}", s.elements);
    }
}
