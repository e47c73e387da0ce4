//! Interaction plot: the cell means of factor A (x axis) at each level of factor B (one line per
//! B level). Parallel lines mean no interaction; crossing or diverging lines mean one.

use super::{
    category_chart, colour, draw_legend, padded_range, render, require_finite, PlotError, SIZE,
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
            let c = colour(b);
            // Lines join consecutive cells that both exist; a missing cell breaks the line.
            let pts: Vec<(SegmentValue<usize>, f64)> = row
                .iter()
                .enumerate()
                .filter_map(|(a, m)| m.map(|m| (SegmentValue::CenterOf(a), m)))
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))?
                .label(format!("{} = {}", data.factor_b, data.levels_b[b]))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, c.filled())))?;
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)
    })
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
                "velocity_m_s = 800",
                "velocity_m_s = 1000",
                "conical",
                "nose",
            ],
            3,
        );
        assert!(s.count("circle") >= 3);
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
