//! The report's section on a design other than an orthogonal array (issue 18 item 7): what the
//! design is, the model it supports, the fitted coefficients in coded units and, for a
//! response surface, the quadratic in natural units and its stationary point. Filled by the
//! study's `surface` analysis; this file only holds the data and turns it into tables and,
//! for a response surface over two or more numeric factors, the contour figure (the fitted
//! quadratic over the two factors ranked highest, the others held at their centre), shown
//! beside the section's tables.

use super::tables::{ReportCell, ReportTable};
use super::{CoefficientRow, Figure, RankEntry, Report, ReportError, ResponseInfo};
use crate::plot::{self, ContourPlot, ContourPoint, MarkedPoint, Quadratic2};
use serde::{Deserialize, Serialize};

/// A design other than an orthogonal array and the model fitted to it.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct DesignModelSection {
    /// The design kind as the study names it (`fractional`, `ccd`, `bbd`, `optimal`, `dsd`).
    pub kind: String,
    /// The model fitted, in words.
    pub model: String,
    /// Facts of the design: (name, value).
    pub properties: Vec<[String; 2]>,
    /// Alias sets of the main effects and two-factor interactions (fractions): each effect and
    /// its aliases of up to three factors.
    #[serde(default)]
    pub aliases: Vec<AliasRow>,
    /// Coefficients in coded units (numeric factors coded -1/+1 at low/high, categorical
    /// factors by orthonormal contrasts).
    pub coefficients: Vec<CoefficientRow>,
    /// R^2 of the fit.
    pub r_squared: f64,
    /// Adjusted R^2 (absent without residual degrees of freedom).
    pub adj_r_squared: Option<f64>,
    /// Residual standard deviation (absent without residual degrees of freedom).
    pub residual_sd: Option<f64>,
    /// Residual degrees of freedom.
    pub df_residual: usize,
    /// The lack-of-fit test, where runs are replicated and the model leaves df for it.
    pub lack_of_fit: Option<LackOfFitRow>,
    /// The quadratic in natural units (response surfaces).
    #[serde(default)]
    pub natural_coefficients: Vec<NamedValue>,
    /// The stationary point (response surfaces, when B is not singular).
    pub stationary: Option<StationaryPoint>,
    /// The contour figure of a response surface over two or more numeric factors.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contour: Option<ContourSection>,
}

/// The contour figure: its caption (what is plotted and what is held fixed) and its data.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ContourSection {
    /// The caption.
    pub caption: String,
    /// What the plot draws (the quadratic already reduced to the two plotted factors).
    pub plot: ContourPlot,
}

/// An effect and its aliases.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct AliasRow {
    /// The effect (`nose`, `nose:velocity_m_s`).
    pub effect: String,
    /// Its aliases of up to three factors (empty: clear of them).
    pub aliases: Vec<String>,
}

/// A named number.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct NamedValue {
    /// The name (a term or a factor).
    pub name: String,
    /// The value.
    pub value: f64,
}

/// The lack-of-fit F test.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct LackOfFitRow {
    /// Lack-of-fit sum of squares.
    pub ss_lack_of_fit: f64,
    /// Its degrees of freedom.
    pub df_lack_of_fit: usize,
    /// Pure-error sum of squares (replicates of a run).
    pub ss_pure_error: f64,
    /// Its degrees of freedom.
    pub df_pure_error: usize,
    /// F = MS lack of fit / MS pure error.
    pub f: f64,
    /// Upper-tail p of F.
    pub p: f64,
}

/// The stationary point of a fitted quadratic and its nature.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct StationaryPoint {
    /// Coded coordinates, in factor order.
    pub coded: Vec<f64>,
    /// Natural coordinates, by factor.
    pub natural: Vec<NamedValue>,
    /// The fitted response there.
    pub response: f64,
    /// `maximum`, `minimum` or `saddle` (from the eigenvalues of B).
    pub nature: String,
    /// Eigenvalues of B, ascending.
    pub eigenvalues: Vec<f64>,
    /// Whether every coded coordinate lies within the region explored.
    pub inside: bool,
    /// The coded half-width of that region (alpha for a CCD, 1 otherwise).
    pub region: f64,
}

fn text(s: impl Into<String>) -> ReportCell {
    ReportCell::Text(s.into())
}

/// The section's tables: the design and model, the aliases, the coefficients, the natural
/// equation and the stationary point.
pub fn tables(s: &DesignModelSection) -> Vec<ReportTable> {
    let mut facts = s.properties.clone();
    facts.push(["R^2".into(), super::fmt_num(s.r_squared)]);
    facts.push([
        "adjusted R^2".into(),
        s.adj_r_squared
            .map(super::fmt_num)
            .unwrap_or_else(|| "undefined (no residual degrees of freedom)".into()),
    ]);
    facts.push([
        "residual degrees of freedom".into(),
        s.df_residual.to_string(),
    ]);
    if let Some(l) = &s.lack_of_fit {
        facts.push([
            "lack of fit".into(),
            format!(
                "F = {} on {} and {} df, p = {}",
                super::fmt_num(l.f),
                l.df_lack_of_fit,
                l.df_pure_error,
                super::fmt_p(l.p)
            ),
        ]);
    }
    let mut t = vec![ReportTable {
        id: "design_model".into(),
        title: format!("Design ({}) and the model it supports", s.kind),
        header: vec!["".into(), "".into()],
        rows: facts.iter().map(|[k, v]| vec![text(k), text(v)]).collect(),
    }];
    if !s.aliases.is_empty() {
        t.push(ReportTable {
            id: "aliases".into(),
            title: "Alias structure: each main effect and two-factor interaction with its aliases of up to three factors".into(),
            header: vec!["effect".into(), "aliased with".into()],
            rows: s
                .aliases
                .iter()
                .map(|a| {
                    vec![
                        text(&a.effect),
                        text(if a.aliases.is_empty() {
                            "clear".to_string()
                        } else {
                            a.aliases.join(", ")
                        }),
                    ]
                })
                .collect(),
        });
    }
    t.push(super::tables::coefficient_table(
        "coefficients",
        "Coefficients of the fitted model, coded units".into(),
        &s.coefficients,
        true,
    ));
    if !s.natural_coefficients.is_empty() {
        t.push(ReportTable {
            id: "natural_coefficients".into(),
            title: "The fitted quadratic in natural units".into(),
            header: vec!["term".into(), "coefficient".into()],
            rows: s
                .natural_coefficients
                .iter()
                .map(|c| vec![text(&c.name), ReportCell::Num(c.value)])
                .collect(),
        });
    }
    if let Some(p) = &s.stationary {
        let mut rows: Vec<Vec<ReportCell>> = p
            .natural
            .iter()
            .zip(&p.coded)
            .map(|(n, c)| vec![text(&n.name), ReportCell::Num(n.value), ReportCell::Num(*c)])
            .collect();
        rows.push(vec![
            text("fitted response"),
            ReportCell::Num(p.response),
            ReportCell::Empty,
        ]);
        t.push(ReportTable {
            id: "stationary_point".into(),
            title: format!(
                "Stationary point: a {} (eigenvalues of B: {}), {} the region explored (coded coordinates within +-{})",
                p.nature,
                p.eigenvalues.iter().map(|v| super::fmt_num(*v)).collect::<Vec<_>>().join(", "),
                if p.inside { "inside" } else { "outside" },
                super::fmt_num(p.region)
            ),
            header: vec!["".into(), "natural".into(), "coded".into()],
            rows,
        });
    }
    t
}

/// A factor of a response surface as the contour figure needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceFactor {
    /// The factor's name (as in the natural coefficients' term names).
    pub name: String,
    /// Its natural value at coded 0 (`None`: a categorical factor).
    pub centre: Option<f64>,
}

/// One distinct point of the design: natural coordinates in factor order, and its runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SurfacePoint {
    /// Natural coordinates, in factor order.
    pub natural: Vec<f64>,
    /// Runs of the design at this point (centre runs, repeated points).
    pub runs: usize,
}

/// What a study's response-surface analysis hands the report for the contour figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SurfaceGeometry {
    /// The factors, in study order.
    pub factors: Vec<SurfaceFactor>,
    /// The design's distinct points.
    pub points: Vec<SurfacePoint>,
}

/// File of the contour figure in the report folder.
const CONTOUR_FILE: &str = "contour.svg";
/// The section's tables the contour figure follows, the last present of them.
const CONTOUR_AFTER: [&str; 2] = ["natural_coefficients", "stationary_point"];

/// Fills the report's design-model section with its contour figure (nothing without a section,
/// with fewer than two numeric factors, or with a categorical factor, which a response-surface
/// design does not take).
pub fn add_contour(rep: &mut Report, g: &SurfaceGeometry) {
    let z_label = rep
        .figures
        .main_effects
        .as_ref()
        .map(|m| m.y_label.clone())
        .unwrap_or_else(|| super::with_unit(&rep.response.name, &rep.response.unit));
    if let Some(sec) = rep.design_model.as_mut() {
        let c = contour_section(sec, &rep.ranking, &rep.response, &z_label, g);
        sec.contour = c;
    }
}

/// Each natural-coefficient term name of the quadratic (`a`, `a^2`, `a:b`, `(Intercept)`) and
/// the factors it multiplies, as `stats`' surface analysis names them.
fn term_factors(factors: &[SurfaceFactor]) -> Vec<(String, Vec<usize>)> {
    let mut t = vec![("(Intercept)".to_string(), Vec::new())];
    for (i, f) in factors.iter().enumerate() {
        t.push((f.name.clone(), vec![i]));
        t.push((format!("{}^2", f.name), vec![i, i]));
        for (j, g) in factors.iter().enumerate().skip(i + 1) {
            t.push((format!("{}:{}", f.name, g.name), vec![i, j]));
        }
    }
    t
}

/// The quadratic over factors `x` and `y` with every other factor at `held` (natural units);
/// also the names of terms it could not place (none for a quadratic this crate fitted).
fn slice(
    coefficients: &[NamedValue],
    factors: &[SurfaceFactor],
    (x, y): (usize, usize),
    held: &[f64],
) -> (Quadratic2, Vec<String>) {
    let names = term_factors(factors);
    let mut q = Quadratic2::default();
    let mut unplaced = Vec::new();
    for c in coefficients {
        let Some((_, fs)) = names.iter().find(|(n, _)| *n == c.name) else {
            unplaced.push(c.name.clone());
            continue;
        };
        let (mut px, mut py, mut v) = (0, 0, c.value);
        for &f in fs {
            match f {
                _ if f == x => px += 1,
                _ if f == y => py += 1,
                _ => v *= held[f],
            }
        }
        match (px, py) {
            (0, 0) => q.intercept += v,
            (1, 0) => q.x += v,
            (0, 1) => q.y += v,
            (2, 0) => q.xx += v,
            (0, 2) => q.yy += v,
            _ => q.xy += v,
        }
    }
    (q, unplaced)
}

/// The stationary point of a two-factor quadratic and its nature (`maximum`, `minimum`,
/// `saddle`, from the signs of the Hessian's determinant and diagonal); `None` when the
/// Hessian is singular to rounding.
fn stationary_2d(q: &Quadratic2) -> Option<(f64, f64, &'static str)> {
    // grad = 0: [2xx xy; xy 2yy] (x, y) = -(x, y coefficients), by Cramer's rule.
    let (a, b, d) = (2.0 * q.xx, q.xy, 2.0 * q.yy);
    let det = a * d - b * b;
    if det.is_nan() || det.abs() <= 1e-12 * (a * d).abs().max(b * b) {
        return None;
    }
    let x = (-q.x * d + q.y * b) / det;
    let y = (-q.y * a + q.x * b) / det;
    let nature = match (det > 0.0, a < 0.0) {
        (true, true) => "maximum",
        (true, false) => "minimum",
        (false, _) => "saddle",
    };
    Some((x, y, nature))
}

/// The design's points projected onto factors `x` and `y`, points that coincide there merged
/// (their runs added).
fn projected(points: &[SurfacePoint], (x, y): (usize, usize)) -> Vec<ContourPoint> {
    let mut out: Vec<ContourPoint> = Vec::new();
    for p in points {
        let (px, py) = (p.natural[x], p.natural[y]);
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0);
        match out.iter_mut().find(|q| same(q.x, px) && same(q.y, py)) {
            Some(q) => q.runs += p.runs,
            None => out.push(ContourPoint {
                x: px,
                y: py,
                runs: p.runs,
            }),
        }
    }
    out
}

/// The two factors plotted: the numeric factors in the ranking's order (then study order for
/// any the ranking leaves out), the first two.
fn plotted(factors: &[SurfaceFactor], ranking: &[RankEntry]) -> Option<(usize, usize)> {
    let mut order: Vec<usize> = ranking
        .iter()
        .filter_map(|e| factors.iter().position(|f| f.name == e.factor))
        .collect();
    let rest: Vec<usize> = (0..factors.len()).filter(|i| !order.contains(i)).collect();
    order.extend(rest);
    let mut numeric = order.into_iter().filter(|&i| factors[i].centre.is_some());
    Some((numeric.next()?, numeric.next()?))
}

/// A name as an axis reads it, without its unit: `time_min` -> `time`.
fn bare(name: &str) -> String {
    let a = plot::axis_name(name);
    a.split(" (").next().unwrap_or(&a).to_string()
}

/// The contour figure of the section's quadratic, with its caption.
fn contour_section(
    sec: &DesignModelSection,
    ranking: &[RankEntry],
    response: &ResponseInfo,
    z_label: &str,
    g: &SurfaceGeometry,
) -> Option<ContourSection> {
    let fs = &g.factors;
    if sec.natural_coefficients.is_empty() || fs.iter().any(|f| f.centre.is_none()) {
        return None;
    }
    let (x, y) = plotted(fs, ranking)?;
    let held: Vec<f64> = fs.iter().map(|f| f.centre.unwrap_or(0.0)).collect();
    let (surface, unplaced) = slice(&sec.natural_coefficients, fs, (x, y), &held);
    let points = projected(&g.points, (x, y));
    let xr = plot::padded_range(points.iter().map(|p| p.x));
    let yr = plot::padded_range(points.iter().map(|p| p.y));
    let unit = if response.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", response.unit)
    };
    let at = |px: f64, py: f64| {
        format!(
            "{} = {}, {} = {}",
            fs[x].name,
            super::fmt_num(px),
            fs[y].name,
            super::fmt_num(py)
        )
    };
    let mut caption = format!(
        "Contour plot of the fitted quadratic for {} over {} and {} (natural units), drawn from the coefficients in the table of natural units",
        response.name, fs[x].name, fs[y].name
    );
    let others: Vec<String> = (0..fs.len())
        .filter(|&i| i != x && i != y)
        .map(|i| format!("{} = {}", fs[i].name, super::fmt_num(held[i])))
        .collect();
    if others.is_empty() {
        caption.push_str(
            ". Dashed outline: the region the design spans; ×n beside a point: n runs there.",
        );
    } else {
        caption.push_str(&format!(
            ": the two factors ranked highest, with {} held at the centre ({}). Dashed outline: the region the design spans in this plane; ×n beside a point: n runs projected onto it.",
            if others.len() == 1 { "the other factor" } else { "the other factors" },
            others.join(", ")
        ));
    }
    let slice_word = if others.is_empty() {
        ""
    } else {
        " of this slice"
    };
    let stationary = match stationary_2d(&surface) {
        Some((sx, sy, nature)) => {
            let z = surface.at(sx, sy);
            let inside = xr.contains(&sx) && yr.contains(&sy);
            caption.push_str(&format!(
                " The stationary point{slice_word} is a {nature} of {}{unit} at {}{}.",
                super::fmt_num(z),
                at(sx, sy),
                if inside {
                    " (the star)"
                } else {
                    ", outside the plotted region, so not marked"
                }
            ));
            Some(MarkedPoint {
                x: sx,
                y: sy,
                label: format!("{nature}, {}{unit}", super::fmt_num(z)),
            })
        }
        None => {
            caption.push_str(&format!(
                " The surface{slice_word} has no unique stationary point."
            ));
            None
        }
    };
    if !unplaced.is_empty() {
        caption.push_str(&format!(
            " Terms not drawn (not a term of the quadratic in these factors): {}.",
            unplaced.join(", ")
        ));
    }
    Some(ContourSection {
        caption,
        plot: ContourPlot {
            title: format!(
                "Fitted {} over {} and {}",
                bare(z_label),
                bare(&fs[x].name),
                bare(&fs[y].name)
            ),
            x_label: fs[x].name.clone(),
            y_label: fs[y].name.clone(),
            z_label: z_label.to_string(),
            surface,
            x_range: [xr.start, xr.end],
            y_range: [yr.start, yr.end],
            points,
            stationary,
        },
    })
}

/// The section's figures: the contour plot, when there is one.
pub(super) fn figures(s: &DesignModelSection) -> Result<Vec<Figure>, ReportError> {
    let Some(c) = &s.contour else {
        return Ok(Vec::new());
    };
    Ok(vec![Figure {
        file: CONTOUR_FILE.into(),
        caption: c.caption.clone(),
        svg: plot::contour_svg(&c.plot)?,
    }])
}

/// Splits the figures into those of the Figures section and those shown after one table: the
/// contour figure goes after the last of the section's tables (the stationary point, else the
/// quadratic in natural units), when that table is there; returns (figures section, (table
/// id, figures after it)).
pub(super) fn split_figures<'a>(
    tables: &[ReportTable],
    figures: &'a [Figure],
) -> (Vec<&'a Figure>, Option<(String, Vec<&'a Figure>)>) {
    let anchor = tables
        .iter()
        .rev()
        .find(|t| CONTOUR_AFTER.contains(&t.id.as_str()));
    let Some(anchor) = anchor else {
        return (figures.iter().collect(), None);
    };
    let (beside, general): (Vec<&Figure>, Vec<&Figure>) =
        figures.iter().partition(|f| f.file == CONTOUR_FILE);
    (general, Some((anchor.id.clone(), beside)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn factor(name: &str, centre: f64) -> SurfaceFactor {
        SurfaceFactor {
            name: name.into(),
            centre: Some(centre),
        }
    }

    fn nv(name: &str, value: f64) -> NamedValue {
        NamedValue {
            name: name.into(),
            value,
        }
    }

    #[test]
    fn a_slice_holds_the_other_factor_at_its_centre() {
        // z = 1 + a + 2b + 3c + a^2 + b^2 + c^2 + ab + 2ac + 3bc with c held at 2:
        // by hand z = 1 + 6 + 4 + a (1 + 4) + b (2 + 6) + a^2 + b^2 + ab
        //           = 11 + 5a + 8b + a^2 + b^2 + ab.
        let fs = [factor("a", 0.0), factor("b", 0.0), factor("c", 2.0)];
        let coef = [
            nv("(Intercept)", 1.0),
            nv("a", 1.0),
            nv("b", 2.0),
            nv("c", 3.0),
            nv("a^2", 1.0),
            nv("b^2", 1.0),
            nv("c^2", 1.0),
            nv("a:b", 1.0),
            nv("a:c", 2.0),
            nv("b:c", 3.0),
            nv("block", 9.0),
        ];
        let (q, unplaced) = slice(&coef, &fs, (0, 1), &[0.0, 0.0, 2.0]);
        let want = Quadratic2 {
            intercept: 11.0,
            x: 5.0,
            y: 8.0,
            xx: 1.0,
            yy: 1.0,
            xy: 1.0,
        };
        assert_eq!(q, want);
        assert_eq!(unplaced, vec!["block".to_string()]);
        // Plotted the other way round, x and y swap.
        let (q, _) = slice(&coef, &fs, (1, 0), &[0.0, 0.0, 2.0]);
        assert_eq!((q.x, q.y), (8.0, 5.0));
    }

    #[test]
    fn stationary_points_and_their_nature() {
        // -(x - 1)^2 - 2 (y + 3)^2 = -x^2 + 2x - 2y^2 - 12y - 19: a maximum at (1, -3).
        let q = Quadratic2 {
            intercept: -19.0,
            x: 2.0,
            y: -12.0,
            xx: -1.0,
            yy: -2.0,
            xy: 0.0,
        };
        assert_eq!(stationary_2d(&q), Some((1.0, -3.0, "maximum")));
        // x^2 - y^2 + xy: det of [2 1; 1 -2] = -5, a saddle at the origin.
        let s = Quadratic2 {
            xx: 1.0,
            yy: -1.0,
            xy: 1.0,
            ..Default::default()
        };
        let (x, y, n) = stationary_2d(&s).unwrap();
        assert!(x.abs() < 1e-15 && y.abs() < 1e-15 && n == "saddle");
        // (x + y)^2: a ridge, singular.
        let r = Quadratic2 {
            xx: 1.0,
            yy: 1.0,
            xy: 2.0,
            ..Default::default()
        };
        assert_eq!(stationary_2d(&r), None);
    }

    #[test]
    fn three_factors_plot_the_two_ranked_highest_and_merge_projected_points() {
        let fs = vec![factor("a", 0.0), factor("b", 10.0), factor("c", 100.0)];
        let rank = |f: &str| RankEntry {
            factor: f.into(),
            ..Default::default()
        };
        assert_eq!(
            plotted(&fs, &[rank("c"), rank("a"), rank("b")]),
            Some((2, 0))
        );
        assert_eq!(plotted(&fs[..1], &[]), None);
        let pts = [
            SurfacePoint {
                natural: vec![1.0, 10.0, 100.0],
                runs: 1,
            },
            SurfacePoint {
                natural: vec![1.0, 11.0, 100.0],
                runs: 1,
            },
            SurfacePoint {
                natural: vec![0.0, 10.0, 100.0],
                runs: 3,
            },
        ];
        let p = projected(&pts, (2, 0));
        assert_eq!(p.len(), 2);
        assert_eq!((p[0].x, p[0].y, p[0].runs), (100.0, 1.0, 2));
        assert_eq!(p[1].runs, 3);
    }
}
