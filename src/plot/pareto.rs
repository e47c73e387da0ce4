//! Pareto chart of standardized effects: one horizontal bar per term, largest at the top, with
//! the significance line dashed across; terms pooled into the error are drawn grey and marked
//! "(pooled)". The line's meaning is written under the title, so no legend covers a bar.

use super::{colour, house_builder, render, require_finite, seg_end, tick, PlotError, FONT};
use plotters::prelude::*;

/// One bar: the term, its standardized effect and whether it was pooled into the error.
#[derive(Debug, Clone, PartialEq)]
pub struct EffectBar {
    /// Term label.
    pub label: String,
    /// Standardized effect (non-negative).
    pub value: f64,
    /// Whether the term was pooled into the error.
    pub pooled: bool,
}

/// Draws the Pareto chart; `line_text` says what the dashed line at `critical` is.
pub fn pareto_svg(
    title: &str,
    x_label: &str,
    bars: &[EffectBar],
    critical: f64,
    line_text: &str,
) -> Result<String, PlotError> {
    const PLOT: &str = "pareto";
    require_finite(PLOT, "standardized effects", bars.iter().map(|b| b.value))?;
    require_finite(PLOT, "significance line", [critical])?;
    let n = bars.len();
    let label = |b: &EffectBar| {
        if b.pooled {
            format!("{} (pooled)", b.label)
        } else {
            b.label.clone()
        }
    };
    let labels: Vec<String> = bars.iter().map(label).collect();
    let longest = labels.iter().map(|l| l.chars().count()).max().unwrap_or(4);
    let x_hi = bars.iter().map(|b| b.value).fold(critical, f64::max) * 1.12;
    let height = (120 + 34 * n as u32).max(300);
    render(PLOT, (720, height), |root| {
        let (head, body) = root.split_vertically(52);
        head.titled(title, (FONT, 20))?;
        head.draw(&Text::new(
            line_text.to_string(),
            (16, 32),
            (FONT, 14).into_font().color(&BLACK),
        ))?;
        // Bar i (largest first) sits in segment n - 1 - i, so the largest is at the top.
        let mut chart = house_builder(&body, "", 1)
            .y_label_area_size((longest as u32 * 8 + 16).clamp(60, 260))
            .build_cartesian_2d(0.0..x_hi, super::categories(n))?;
        let at = move |v: &SegmentValue<usize>| match v {
            SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
                labels.get(n - 1 - *i).cloned().unwrap_or_default()
            }
            SegmentValue::Last => String::new(),
        };
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(n + 1)
            .y_label_formatter(&at)
            .x_label_formatter(&tick)
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 14))
            .x_desc(x_label)
            .draw()?;
        chart.draw_series(bars.iter().enumerate().map(|(i, b)| {
            let s = n - 1 - i;
            let fill = if b.pooled { colour(6) } else { colour(0) };
            let mut r = Rectangle::new(
                [(0.0, SegmentValue::Exact(s)), (b.value, seg_end(s, n))],
                fill.filled(),
            );
            r.set_margin(6, 6, 0, 0);
            r
        }))?;
        chart.draw_series(DashedLineSeries::new(
            vec![
                (critical, SegmentValue::Exact(0)),
                (critical, SegmentValue::Last),
            ],
            6,
            4,
            colour(1).stroke_width(2),
        ))?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::test_util::assert_svg;

    #[test]
    fn bars_largest_first_pooled_marked_and_line_drawn() {
        let bars = vec![
            EffectBar {
                label: "nose".into(),
                value: 3.1,
                pooled: false,
            },
            EffectBar {
                label: "velocity_m_s".into(),
                value: 0.9,
                pooled: true,
            },
        ];
        let svg = pareto_svg("Pareto", "standardized effect", &bars, 4.3, "line t = 4.3").unwrap();
        let s = assert_svg(
            &svg,
            &[
                "nose",
                "velocity_m_s (pooled)",
                "line t = 4.3",
                "standardized effect",
            ],
            3,
        );
        assert!(s.count("rect") >= 3, "{:?}", s.elements);
    }

    #[test]
    fn rejects_non_finite() {
        let b = [EffectBar {
            label: "a".into(),
            value: f64::NAN,
            pooled: false,
        }];
        assert!(pareto_svg("t", "x", &b, 2.0, "").is_err());
        assert!(pareto_svg("t", "x", &[], 2.0, "").is_err());
    }
}
