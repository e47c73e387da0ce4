//! Main-effects plot: for each factor, a panel of its level means joined by a line, with
//! +/- one standard-error bars and the grand mean as a dashed reference; panels share the y axis
//! so the factors' effects compare at a glance.

use super::{categories, colour, padded_range, render, require_finite, tick, PlotError, FONT};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

/// One level of a factor: its label, mean response and standard error of that mean.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct LevelEffect {
    /// Level label as the user named it (e.g. "ogive", "900").
    pub level: String,
    /// Mean response at this level.
    pub mean: f64,
    /// Standard error of the mean, when it can be estimated.
    pub std_error: Option<f64>,
}

/// A factor's level means, in level order.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct FactorEffect {
    /// Factor name (with unit where it has one).
    pub factor: String,
    /// Level means in level order.
    pub levels: Vec<LevelEffect>,
}

/// Draws the main-effects plot; `y_label` names the response with its unit.
pub fn main_effects_svg(
    title: &str,
    y_label: &str,
    factors: &[FactorEffect],
    grand_mean: f64,
) -> Result<String, PlotError> {
    const PLOT: &str = "main effects";
    if factors.is_empty() || factors.iter().any(|f| f.levels.is_empty()) {
        return Err(PlotError::BadData {
            plot: PLOT,
            reason: "needs at least one factor with levels".into(),
        });
    }
    let all = factors.iter().flat_map(|f| f.levels.iter());
    require_finite(PLOT, "level means", all.clone().map(|l| l.mean))?;
    let y_range = padded_range(all.flat_map(|l| {
        let se = l.std_error.filter(|s| s.is_finite()).unwrap_or(0.0);
        [l.mean - se, l.mean + se]
    }));
    let width = (260 * factors.len() as u32).max(520) + 80;
    render(PLOT, (width, super::SIZE.1), |root| {
        let (head, body) = root.split_vertically(36);
        head.titled(title, (FONT, 20))?;
        let (legend_area, panels_area) = body.split_vertically(24);
        let with_se = factors
            .iter()
            .flat_map(|f| &f.levels)
            .any(|l| l.std_error.is_some_and(|s| s.is_finite() && s > 0.0));
        draw_legend(&legend_area, with_se)?;
        let panels = panels_area.split_evenly((1, factors.len()));
        for (k, (panel, factor)) in panels.iter().zip(factors).enumerate() {
            let n = factor.levels.len();
            let mut chart = ChartBuilder::on(panel)
                .margin(8)
                .x_label_area_size(46)
                .y_label_area_size(if k == 0 { 56 } else { 40 })
                .build_cartesian_2d(categories(n), y_range.clone())?;
            let labels: Vec<String> = factor.levels.iter().map(|l| l.level.clone()).collect();
            let fmt = move |v: &SegmentValue<usize>| match v {
                SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
                    labels.get(*i).cloned().unwrap_or_default()
                }
                SegmentValue::Last => String::new(),
            };
            let mut mesh = chart.configure_mesh();
            mesh.disable_x_mesh()
                .x_labels(n + 1)
                .x_label_formatter(&fmt)
                .y_label_formatter(&tick)
                .label_style((FONT, super::TICK_PX))
                .axis_desc_style((FONT, super::AXIS_PX))
                .x_desc(super::axis_name(&factor.factor));
            if k == 0 {
                mesh.y_desc(super::axis_name(y_label));
            }
            mesh.draw()?;
            let line = colour(0);
            chart.draw_series(std::iter::once(PathElement::new(
                vec![
                    (SegmentValue::Exact(0), grand_mean),
                    (SegmentValue::Last, grand_mean),
                ],
                ShapeStyle::from(&colour(6)).stroke_width(1),
            )))?;
            let pts: Vec<_> = factor
                .levels
                .iter()
                .enumerate()
                .map(|(i, l)| (SegmentValue::CenterOf(i), l.mean))
                .collect();
            chart.draw_series(LineSeries::new(pts.clone(), line.stroke_width(2)))?;
            for (i, l) in factor.levels.iter().enumerate() {
                if let Some(se) = l.std_error.filter(|s| s.is_finite() && *s > 0.0) {
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![
                            (SegmentValue::CenterOf(i), l.mean - se),
                            (SegmentValue::CenterOf(i), l.mean + se),
                        ],
                        line.stroke_width(1),
                    )))?;
                }
            }
            chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 5, line.filled())))?;
        }
        Ok(())
    })
}

/// The legend strip above the panels: it names the error bars only when some are drawn.
fn draw_legend(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    with_se: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let c = colour(0);
    area.draw(&Circle::new((70, 12), 5, c.filled()))?;
    let text = if with_se {
        area.draw(&PathElement::new(
            vec![(70, 4), (70, 20)],
            c.stroke_width(1),
        ))?;
        "level mean \u{b1} 1 standard error"
    } else {
        "level mean (one value per run: no error bars)"
    };
    area.draw(&Text::new(text, (82, 6), (FONT, 14)))?;
    area.draw(&PathElement::new(
        vec![(330, 12), (360, 12)],
        ShapeStyle::from(&colour(6)).stroke_width(1),
    ))?;
    area.draw(&Text::new("grand mean", (368, 6), (FONT, 14)))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::assert_svg;

    fn factor(name: &str, means: &[f64]) -> FactorEffect {
        FactorEffect {
            factor: name.into(),
            levels: means
                .iter()
                .enumerate()
                .map(|(i, m)| LevelEffect {
                    level: format!("L{}", i + 1),
                    mean: *m,
                    std_error: Some(1.5),
                })
                .collect(),
        }
    }

    #[test]
    fn draws_one_panel_per_factor_with_labels() {
        let f = [
            factor("nose", &[57.0, 59.7, 67.3]),
            factor("velocity_m_s", &[62.0, 59.7, 62.3]),
        ];
        let svg = main_effects_svg("Main effects", "critical angle (deg)", &f, 61.3).unwrap();
        let s = assert_svg(
            &svg,
            &[
                "nose",
                "velocity (m/s)",
                "critical angle (deg)",
                "L3",
                "grand mean",
            ],
            6,
        );
        // one filled marker per level mean plus one in the legend
        assert!(s.count("circle") >= 7, "{:?}", s.elements);
    }

    #[test]
    fn axes_named_by_factor_and_legend_true_without_error_bars() {
        let mut f = factor("velocity_m_s", &[62.0, 59.7, 62.3]);
        for l in &mut f.levels {
            l.std_error = None;
        }
        let svg = main_effects_svg("S/N", "S/N ratio (dB)", &[f], 61.0).unwrap();
        let s = assert_svg(&svg, &["velocity (m/s)", "no error bars"], 3);
        assert!(!s
            .texts
            .iter()
            .any(|t| t == "level" || t.contains("standard error")));
    }

    #[test]
    fn rejects_non_finite_means() {
        let f = [factor("nose", &[1.0, f64::NAN])];
        assert!(main_effects_svg("t", "y", &f, 0.0).is_err());
        assert!(main_effects_svg("t", "y", &[], 0.0).is_err());
    }
}
