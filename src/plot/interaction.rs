//! Interaction plot: the cell means of factor A (x axis) at each level of factor B (one line per
//! B level). Parallel lines mean no interaction; crossing or diverging lines mean one.

use super::{
    axis_name, category_chart, draw_legend, padded_range, place_legend_normalized, render,
    require_finite, series_style, styled_swatch, PlotError, SIZE,
};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

/// Cell means of two factors; `cell_means[b][a]` is the mean at level a of A and level b of B,
/// `None` where the design has no run in that cell.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct InteractionData {
    /// Factor on the x axis.
    pub factor_a: String,
    /// Factor drawn as one line per level.
    pub factor_b: String,
    /// Level labels of A.
    pub levels_a: Vec<String>,
    /// Level labels of B.
    pub levels_b: Vec<String>,
    /// Cell means, one row per level of B.
    pub cell_means: Vec<Vec<Option<f64>>>,
}

/// Draws the interaction plot; `y_label` names the response with its unit.
pub fn interaction_svg(
    title: &str,
    y_label: &str,
    data: &InteractionData,
) -> Result<String, PlotError> {
    const PLOT: &str = "interaction";
    let na = data.levels_a.len();
    if na == 0
        || data.cell_means.len() != data.levels_b.len()
        || data.cell_means.iter().any(|r| r.len() != na)
    {
        return Err(PlotError::BadData {
            plot: PLOT,
            reason: "cell means must be one row per level of B and one column per level of A"
                .into(),
        });
    }
    let values: Vec<f64> = data
        .cell_means
        .iter()
        .flatten()
        .flatten()
        .copied()
        .collect();
    require_finite(PLOT, "cell means", values.iter().copied())?;
    let y_range = padded_range(values);
    let labels: Vec<String> = data
        .levels_b
        .iter()
        .map(|l| level_label(&data.factor_b, l))
        .collect();
    // The legend goes in a corner with no cell mean or line under it (or above them all).
    let norm: Vec<(f64, f64)> = data
        .cell_means
        .iter()
        .flat_map(|row| {
            let pts: Vec<(f64, f64)> = row
                .iter()
                .enumerate()
                .filter_map(|(a, m)| {
                    m.map(|m| {
                        let x = (a as f64 + 0.5) / na as f64;
                        (x, (m - y_range.start) / (y_range.end - y_range.start))
                    })
                })
                .collect();
            super::densify(&pts, 20)
        })
        .collect();
    let chars = labels.iter().map(|l| l.chars().count()).max().unwrap_or(8);
    let (bw, bh) = super::legend_box_fraction(labels.len(), chars, SIZE);
    let (position, y_range) = place_legend_normalized(&norm, bw, bh, &y_range);
    render(PLOT, SIZE, |root| {
        let mut chart = category_chart(
            root,
            title,
            20,
            data.levels_a.clone(),
            y_range.clone(),
            &data.factor_a,
            y_label,
        )?;
        for (b, row) in data.cell_means.iter().enumerate() {
            let (c, dash, marker) = series_style(b);
            // Lines join consecutive cells that both exist; a missing cell breaks the line.
            let pts: Vec<(SegmentValue<usize>, f64)> = row
                .iter()
                .enumerate()
                .filter_map(|(a, m)| m.map(|m| (SegmentValue::CenterOf(a), m)))
                .collect();
            let series = match dash {
                None => chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?,
                Some((on, off)) => chart.draw_series(DashedLineSeries::new(
                    pts.clone(),
                    on,
                    off,
                    c.stroke_width(2),
                ))?,
            };
            series
                .label(labels[b].clone())
                .legend(move |p| styled_swatch!(b, p));
            chart.draw_series(
                pts.into_iter()
                    .map(|p| EmptyElement::at(p) + Polygon::new(marker.clone(), c.filled())),
            )?;
        }
        draw_legend(&mut chart, position)
    })
}

/// A legend entry for one level: `nose = ogive`, `velocity = 800 m/s`.
pub(crate) fn level_label(factor: &str, level: &str) -> String {
    let name = axis_name(factor);
    match name.rsplit_once(" (") {
        Some((stem, unit)) => format!("{stem} = {level} {}", unit.trim_end_matches(')')),
        None => format!("{name} = {level}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::assert_svg;

    #[test]
    fn one_line_per_level_of_b_with_legend() {
        let d = InteractionData {
            factor_a: "nose".into(),
            factor_b: "velocity_m_s".into(),
            levels_a: vec!["conical".into(), "ogive".into()],
            levels_b: vec!["800".into(), "1000".into()],
            cell_means: vec![vec![Some(51.0), Some(65.0)], vec![Some(63.0), None]],
        };
        let svg = interaction_svg("Interaction", "critical angle (deg)", &d).unwrap();
        let s = assert_svg(
            &svg,
            &[
                "velocity = 800 m/s",
                "velocity = 1000 m/s",
                "conical",
                "nose",
            ],
            3,
        );
        // One marker per cell mean and one per legend entry, shaped per series.
        assert!(s.count("polygon") >= 5, "{:?}", s.elements);
    }

    #[test]
    fn rejects_ragged_cells() {
        let d = InteractionData {
            factor_a: "a".into(),
            factor_b: "b".into(),
            levels_a: vec!["1".into(), "2".into()],
            levels_b: vec!["1".into()],
            cell_means: vec![vec![Some(1.0)]],
        };
        assert!(interaction_svg("t", "y", &d).is_err());
    }
}
