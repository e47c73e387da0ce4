//! Correlation colour map of a design's terms (main effects and two-factor interactions): one
//! cell per pair of terms, shaded from white (|r| = 0, orthogonal) to dark blue (|r| = 1,
//! aliased), with the value written in cells when the map is small enough to read.

use super::{render, require_finite, PlotError, FONT};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use serde::{Deserialize, Serialize};

/// The absolute correlations between named terms (a square matrix).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct CorrelationMap {
    /// Term names, for example `A`, `B`, `A:B`.
    pub terms: Vec<String>,
    /// |r| for every pair, row-major, `terms.len()` squared values in [0, 1].
    pub abs_r: Vec<Vec<f64>>,
}

/// Shade of |r|: white to the palette's blue.
fn shade(r: f64) -> RGBColor {
    let t = r.clamp(0.0, 1.0);
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
    RGBColor(mix(255, 0), mix(255, 70), mix(255, 140))
}

/// Draws the map.
pub fn correlation_svg(title: &str, map: &CorrelationMap) -> Result<String, PlotError> {
    const PLOT: &str = "correlation map";
    let n = map.terms.len();
    require_finite(PLOT, "correlations", map.abs_r.iter().flatten().copied())?;
    if map.abs_r.len() != n || map.abs_r.iter().any(|r| r.len() != n) {
        return Err(PlotError::BadData {
            plot: PLOT,
            reason: format!("{n} terms but the matrix is not {n} x {n}"),
        });
    }
    let cell = (560 / n.max(1)).clamp(6, 40) as u32;
    let side = cell * n as u32;
    let size = (side + 140, side + 120);
    render(PLOT, size, |root| {
        root.draw(&Text::new(title.to_string(), (10, 8), (FONT, 18)))?;
        let (x0, y0) = (100i32, 60i32);
        let c = cell as i32;
        for (i, row) in map.abs_r.iter().enumerate() {
            for (j, &r) in row.iter().enumerate() {
                let (x, y) = (x0 + j as i32 * c, y0 + i as i32 * c);
                root.draw(&Rectangle::new([(x, y), (x + c, y + c)], shade(r).filled()))?;
                if c >= 26 && r > 0.005 && i != j {
                    let ink = if r > 0.5 { WHITE } else { BLACK };
                    let style = TextStyle::from((FONT, 10).into_font())
                        .color(&ink)
                        .pos(Pos::new(HPos::Center, VPos::Center));
                    root.draw(&Text::new(format!("{r:.2}"), (x + c / 2, y + c / 2), style))?;
                }
            }
        }
        let font = (c as f64 * 0.6).clamp(6.0, 13.0);
        for (i, t) in map.terms.iter().enumerate() {
            let right =
                TextStyle::from((FONT, font).into_font()).pos(Pos::new(HPos::Right, VPos::Center));
            root.draw(&Text::new(
                t.clone(),
                (x0 - 4, y0 + i as i32 * c + c / 2),
                right,
            ))?;
            let below = TextStyle::from((FONT, font).into_font())
                .pos(Pos::new(HPos::Left, VPos::Center))
                .transform(FontTransform::Rotate90);
            root.draw(&Text::new(
                t.clone(),
                (x0 + i as i32 * c + c / 2, y0 + side as i32 + 4),
                below,
            ))?;
        }
        root.draw(&Rectangle::new(
            [(x0, y0), (x0 + side as i32, y0 + side as i32)],
            BLACK.stroke_width(1),
        ))?;
        let note = TextStyle::from((FONT, 12).into_font());
        root.draw(&Text::new(
            "|r| between terms: white 0 (orthogonal), dark blue 1 (aliased)".to_string(),
            (10, size.1 as i32 - 18),
            note,
        ))?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_every_term_and_cell() {
        let map = CorrelationMap {
            terms: vec!["A".into(), "B".into(), "A:B".into()],
            abs_r: vec![
                vec![1.0, 0.0, 0.5],
                vec![0.0, 1.0, 0.0],
                vec![0.5, 0.0, 1.0],
            ],
        };
        let svg = correlation_svg("test", &map).unwrap();
        assert!(svg.contains("A:B") && svg.contains("0.50"));
        assert!(svg.matches("<rect").count() >= 9);
        let bad = CorrelationMap {
            terms: vec!["A".into()],
            abs_r: vec![vec![f64::NAN]],
        };
        assert!(correlation_svg("x", &bad).is_err());
    }
}
