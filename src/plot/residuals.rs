//! Residual plots in one 2 x 2 panel (Minitab's "four in one"): normal probability plot (each
//! residual against its normal score, with the line `score = residual / s`), residuals against
//! fitted values, against observation order, and their histogram (Sturges' bins).

use super::{colour, numeric_chart, padded_range, render, require_finite, PlotError};
use plotters::prelude::*;

/// Residuals with what they are plotted against.
#[derive(Debug, Clone, PartialEq)]
pub struct ResidualPanel<'a> {
    /// Fitted value of each observation.
    pub fitted: &'a [f64],
    /// Residual of each observation, in observation order.
    pub residuals: &'a [f64],
    /// Normal score of each residual (same order).
    pub normal_scores: &'a [f64],
    /// Residual standard deviation (the probability plot's reference slope).
    pub residual_sd: f64,
    /// Axis name of the residual, with unit, e.g. `residual (deg)`.
    pub residual_label: &'a str,
    /// Axis name of the fitted value, with unit.
    pub fitted_label: &'a str,
}

/// Draws the four residual plots in one figure.
pub fn residuals_svg(title: &str, p: &ResidualPanel<'_>) -> Result<String, PlotError> {
    const PLOT: &str = "residuals";
    let n = p.residuals.len();
    if p.fitted.len() != n || p.normal_scores.len() != n || n < 2 {
        return Err(PlotError::BadData {
            plot: PLOT,
            reason: format!(
                "needs at least 2 residuals with as many fits and normal scores ({n}, {}, {})",
                p.fitted.len(),
                p.normal_scores.len()
            ),
        });
    }
    require_finite(PLOT, "residuals", p.residuals.iter().copied())?;
    require_finite(PLOT, "fitted values", p.fitted.iter().copied())?;
    require_finite(PLOT, "normal scores", p.normal_scores.iter().copied())?;
    let r_range = padded_range(p.residuals.iter().copied().chain([0.0]));
    let c = colour(0);
    render(PLOT, (900, 700), |root| {
        let (head, body) = root.split_vertically(36);
        head.titled(title, (super::FONT, 20))?;
        let areas = body.split_evenly((2, 2));
        // Normal probability plot.
        let z_range = padded_range(p.normal_scores.iter().copied());
        let mut ch = numeric_chart(
            &areas[0],
            "Normal probability plot",
            15,
            r_range.clone(),
            z_range.clone(),
            p.residual_label,
            "normal score (Blom)",
        )?;
        if p.residual_sd.is_finite() && p.residual_sd > 0.0 {
            let s = p.residual_sd;
            let (a, b) = (r_range.start, r_range.end);
            ch.draw_series(LineSeries::new(
                [(a, a / s), (b, b / s)],
                colour(6).stroke_width(1),
            ))?;
        }
        ch.draw_series(
            p.residuals
                .iter()
                .zip(p.normal_scores)
                .map(|(&r, &z)| Circle::new((r, z), 4, c.filled())),
        )?;
        // Residuals against fits.
        let f_range = padded_range(p.fitted.iter().copied());
        let mut ch = numeric_chart(
            &areas[1],
            "Versus fits",
            15,
            f_range.clone(),
            r_range.clone(),
            p.fitted_label,
            p.residual_label,
        )?;
        zero_line(&mut ch, f_range)?;
        ch.draw_series(
            p.fitted
                .iter()
                .zip(p.residuals)
                .map(|(&f, &r)| Circle::new((f, r), 4, c.filled())),
        )?;
        // Residuals against observation order.
        let o_range = padded_range([1.0, n as f64]);
        let mut ch = numeric_chart(
            &areas[3],
            "Versus order",
            15,
            o_range.clone(),
            r_range.clone(),
            "observation order",
            p.residual_label,
        )?;
        zero_line(&mut ch, o_range)?;
        let pts: Vec<(f64, f64)> = p
            .residuals
            .iter()
            .enumerate()
            .map(|(i, &r)| ((i + 1) as f64, r))
            .collect();
        ch.draw_series(LineSeries::new(pts.clone(), c.stroke_width(1)))?;
        ch.draw_series(pts.into_iter().map(|q| Circle::new(q, 3, c.filled())))?;
        histogram(&areas[2], p)
    })
}

/// A dashed horizontal line at zero across `x`.
fn zero_line(
    ch: &mut super::NumericChart<'_, '_>,
    x: std::ops::Range<f64>,
) -> Result<(), Box<dyn std::error::Error>> {
    ch.draw_series(DashedLineSeries::new(
        vec![(x.start, 0.0), (x.end, 0.0)],
        6,
        4,
        colour(6).stroke_width(1),
    ))?;
    Ok(())
}

/// The bin edges of Sturges' rule, `ceil(log2 n) + 1` equal bins over the data's range.
pub(crate) fn sturges_edges(x: &[f64]) -> Vec<f64> {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let k = ((x.len() as f64).log2().ceil() as usize + 1).max(1);
    let (lo, hi) = if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, hi + 0.5)
    };
    (0..=k)
        .map(|i| lo + (hi - lo) * i as f64 / k as f64)
        .collect()
}

/// The histogram of the residuals.
fn histogram(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    p: &ResidualPanel<'_>,
) -> Result<(), Box<dyn std::error::Error>> {
    let edges = sturges_edges(p.residuals);
    let k = edges.len() - 1;
    let mut counts = vec![0usize; k];
    let width = edges[1] - edges[0];
    for &r in p.residuals {
        let i = (((r - edges[0]) / width).floor() as usize).min(k - 1);
        counts[i] += 1;
    }
    let top = *counts.iter().max().unwrap_or(&1) as f64 * 1.15;
    let mut ch = numeric_chart(
        area,
        "Histogram",
        15,
        edges[0] - 0.05 * width..edges[k] + 0.05 * width,
        0.0..top.max(1.0),
        p.residual_label,
        "frequency",
    )?;
    let c = colour(0);
    ch.draw_series(counts.iter().enumerate().map(|(i, &m)| {
        Rectangle::new(
            [(edges[i], 0.0), (edges[i + 1], m as f64)],
            c.mix(0.8).filled(),
        )
    }))?;
    ch.draw_series(counts.iter().enumerate().map(|(i, &m)| {
        Rectangle::new(
            [(edges[i], 0.0), (edges[i + 1], m as f64)],
            WHITE.stroke_width(1),
        )
    }))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::assert_svg;

    #[test]
    fn four_panels_with_their_axes() {
        let r = [-1.0, 0.5, 0.2, 0.3, -0.4, 0.4];
        let f = [10.0, 11.0, 12.0, 13.0, 14.0, 15.0];
        let z = [-1.27, 1.27, -0.2, 0.2, -0.64, 0.64];
        let p = ResidualPanel {
            fitted: &f,
            residuals: &r,
            normal_scores: &z,
            residual_sd: 0.6,
            residual_label: "residual (deg)",
            fitted_label: "fitted value (deg)",
        };
        let svg = residuals_svg("Residual plots", &p).unwrap();
        assert_svg(
            &svg,
            &[
                "Normal probability plot",
                "Versus fits",
                "Versus order",
                "Histogram",
                "residual (deg)",
                "fitted value (deg)",
                "observation order",
            ],
            10,
        );
    }

    #[test]
    fn sturges_bins() {
        // n = 6: ceil(log2 6) + 1 = 4 bins over [-1, 0.5].
        let e = sturges_edges(&[-1.0, 0.5, 0.2, 0.3, -0.4, 0.4]);
        assert_eq!(e.len(), 5);
        assert!((e[1] - -0.625).abs() < 1e-12 && (e[4] - 0.5).abs() < 1e-12);
    }
}
