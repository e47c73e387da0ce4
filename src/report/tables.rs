//! The report's tables, built once from a [`Report`] and shared by every exporter (HTML and
//! Markdown round numbers for reading; CSV keeps every digit).

use super::types::{AnovaSection, RangeRow, Report};

/// A table cell.
#[derive(Debug, Clone, PartialEq)]
pub enum ReportCell {
    /// Text.
    Text(String),
    /// A number (formatted by the exporter).
    Num(f64),
    /// A p-value: read as [`fmt_p`], kept whole in CSV.
    P(f64),
    /// Nothing.
    Empty,
}

impl ReportCell {
    /// The cell for reading: numbers rounded by [`fmt_num`].
    pub fn display(&self) -> String {
        match self {
            ReportCell::Text(s) => s.clone(),
            ReportCell::Num(v) => fmt_num(*v),
            ReportCell::P(v) => fmt_p(*v),
            ReportCell::Empty => String::new(),
        }
    }
    /// The cell for programs: numbers with every digit (shortest round-trip form).
    pub fn exact(&self) -> String {
        match self {
            ReportCell::Text(s) => s.clone(),
            ReportCell::Num(v) | ReportCell::P(v) => format!("{v}"),
            ReportCell::Empty => String::new(),
        }
    }
}

fn opt(v: Option<f64>) -> ReportCell {
    v.filter(|x| x.is_finite())
        .map(ReportCell::Num)
        .unwrap_or(ReportCell::Empty)
}

fn text(s: impl Into<String>) -> ReportCell {
    ReportCell::Text(s.into())
}

/// A titled table; `id` is its CSV file stem.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportTable {
    /// File stem for the CSV export, e.g. `anova`.
    pub id: String,
    /// Heading.
    pub title: String,
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<ReportCell>>,
}

/// Formats a number for reading: four significant digits, trailing zeros trimmed, exponent
/// form outside [1e-4, 1e10) (the report's one reading format; CSV and JSON keep every digit).
pub fn fmt_num(v: f64) -> String {
    crate::format::number(v, crate::format::Precision::Significant(4))
}

/// Formats a p-value for reading: four significant digits, or `< 0.0001` below 1e-4.
pub fn fmt_p(p: f64) -> String {
    if p.is_finite() && p < 1e-4 {
        "< 0.0001".to_string()
    } else {
        fmt_num(p)
    }
}

fn range_table(
    id: &str,
    title: &str,
    rows: &[RangeRow],
    levels: &dyn Fn(&str) -> Vec<String>,
) -> ReportTable {
    let least_squares = rows.iter().any(|r| r.basis == "least-squares");
    let with_se = rows
        .iter()
        .any(|r| r.std_errors.iter().any(Option::is_some));
    let mut out = Vec::new();
    for r in rows {
        let names = levels(&r.factor);
        for (i, (k, m)) in r.sums.iter().zip(&r.means).enumerate() {
            let mut row = vec![
                text(&r.factor),
                text(names.get(i).cloned().unwrap_or_else(|| (i + 1).to_string())),
                ReportCell::Num(*k),
            ];
            if least_squares {
                row.push(opt(r.raw_means.get(i).copied()));
            }
            row.push(ReportCell::Num(*m));
            if with_se {
                let at = |v: &[Option<f64>]| opt(v.get(i).copied().flatten());
                row.extend([at(&r.std_errors), at(&r.low), at(&r.high)]);
            }
            row.extend([
                if i == 0 {
                    ReportCell::Num(r.range_means)
                } else {
                    ReportCell::Empty
                },
                if i == 0 {
                    ReportCell::Num(r.rank as f64)
                } else {
                    ReportCell::Empty
                },
                if names.get(i) == Some(&r.best_level) {
                    text("best")
                } else {
                    ReportCell::Empty
                },
            ]);
            out.push(row);
        }
    }
    let mut header: Vec<String> = vec!["factor".into(), "level".into(), "sum K".into()];
    if least_squares {
        header.extend(["raw mean".into(), "least-squares mean k".into()]);
    } else {
        header.push("mean k".into());
    }
    if with_se {
        header.extend(["SE".into(), "low".into(), "high".into()]);
    }
    header.extend(["range R".into(), "rank by R".into(), "best".into()]);
    let basis = if least_squares {
        "k = least-squares (estimated marginal) mean of the fitted model: the factors are not orthogonal in the data, so raw means would mix in the other factors' effects"
    } else {
        "k = level mean; the factors are orthogonal in the data, so it is also the least-squares mean"
    };
    ReportTable {
        id: id.into(),
        title: format!(
            "{title} (K = level sum, {basis}; R = range of k{})",
            if with_se {
                "; SE, low and high: standard error and confidence bounds of k"
            } else {
                ""
            }
        ),
        header,
        rows: out,
    }
}

/// The ranking of the factors, as the headline states it.
fn ranking_table(r: &Report) -> ReportTable {
    ReportTable {
        id: "ranking".into(),
        title: format!("Ranking of the factors. {}", r.ranking_rule),
        header: [
            "rank",
            "factor",
            "F",
            "p",
            "contribution %",
            "significant",
            "cannot be told apart from",
            "best level",
        ]
        .map(String::from)
        .to_vec(),
        rows: r
            .ranking
            .iter()
            .map(|e| {
                vec![
                    ReportCell::Num(e.rank as f64),
                    text(&e.factor),
                    opt(e.f),
                    e.p.filter(|x| x.is_finite())
                        .map(ReportCell::P)
                        .unwrap_or(ReportCell::Empty),
                    opt(e.contribution_pct),
                    text(if e.significant {
                        "yes"
                    } else if e.pooled {
                        "no (pooled)"
                    } else {
                        "no"
                    }),
                    text(e.tied_with.join(", ")),
                    text(&e.best_level),
                ]
            })
            .collect(),
    }
}

fn anova_table(id: String, a: &AnovaSection) -> ReportTable {
    ReportTable {
        id,
        title: a.title.clone(),
        header: [
            "source",
            "df",
            "SS",
            "MS",
            "F",
            "p",
            "contribution %",
            "pure contribution %",
        ]
        .map(String::from)
        .to_vec(),
        rows: a
            .rows
            .iter()
            .map(|r| {
                vec![
                    text(&r.source),
                    ReportCell::Num(r.df as f64),
                    ReportCell::Num(r.ss),
                    opt(r.ms),
                    opt(r.f),
                    r.p.filter(|x| x.is_finite())
                        .map(ReportCell::P)
                        .unwrap_or(ReportCell::Empty),
                    opt(r.contribution_pct),
                    opt(r.pure_contribution_pct),
                ]
            })
            .collect(),
    }
}

/// Every table of the report, in display order.
pub fn tables(r: &Report) -> Vec<ReportTable> {
    let levels = |f: &str| -> Vec<String> {
        r.factors
            .iter()
            .find(|x| x.name == f)
            .map(|x| x.levels.clone())
            .unwrap_or_default()
    };
    let mut t = Vec::new();
    if !r.ranking.is_empty() {
        t.push(ranking_table(r));
    }
    t.push(design_table(r));
    t.extend(r.design_model.iter().flat_map(super::design_model::tables));
    if !r.range.is_empty() {
        t.push(range_table("range", "Range analysis", &r.range, &levels));
    }
    if let Some(sn) = &r.sn {
        t.push(range_table(
            "range_sn",
            &format!("Range analysis of the S/N ratio ({}, dB)", sn.kind),
            &sn.range,
            &levels,
        ));
    }
    for (i, a) in r.anova.iter().enumerate() {
        t.push(anova_table(
            if i == 0 {
                "anova".into()
            } else {
                format!("anova_{}", i + 1)
            },
            a,
        ));
    }
    if let Some(g) = &r.regression {
        t.extend(regression_tables(g));
    }
    if let Some(pc) = &r.paper_check {
        t.extend(paper_check_tables(pc));
    }
    t.extend(r.taguchi.iter().flat_map(super::taguchi::tables));
    t
}

/// The design with each run's responses and notes.
fn design_table(r: &Report) -> ReportTable {
    let groups = super::warnings::group(&r.warnings);
    let max_rep = r
        .design
        .rows
        .iter()
        .map(|x| x.responses.len())
        .max()
        .unwrap_or(0);
    let mut header = vec!["run".to_string()];
    header.extend(r.factors.iter().map(|f| f.name.clone()));
    if max_rep <= 1 {
        header.push(super::with_unit(&r.response.name, &r.response.unit));
    } else {
        header.extend(
            (1..=max_rep)
                .map(|k| super::with_unit(&format!("{} #{k}", r.response.name), &r.response.unit)),
        );
    }
    header.push("notes".into());
    ReportTable {
        id: "design".into(),
        title: format!("Design {} and responses", r.design.array),
        header,
        rows: r
            .design
            .rows
            .iter()
            .map(|row| {
                let mut c = vec![ReportCell::Num(row.run as f64)];
                for (f, &l) in r.factors.iter().zip(&row.levels) {
                    c.push(text(
                        f.levels
                            .get(l.wrapping_sub(1))
                            .cloned()
                            .unwrap_or_else(|| l.to_string()),
                    ));
                }
                for k in 0..max_rep.max(1) {
                    c.push(
                        row.responses
                            .get(k)
                            .map(|v| ReportCell::Num(*v))
                            .unwrap_or(ReportCell::Empty),
                    );
                }
                // A note that is also a warning refers to it (`see W2`) instead of repeating it.
                let notes: Vec<String> = row
                    .notes
                    .iter()
                    .map(|n| super::warnings::note_reference(n, row.run, &groups))
                    .collect();
                c.push(text(notes.join("; ")));
                c
            })
            .collect(),
    }
}

/// A coefficient table (term, estimate, std error, t, p); with `blank_non_finite` a
/// non-finite std error, t or p is an empty cell (a saturated fit has none).
pub(super) fn coefficient_table(
    id: &str,
    title: String,
    coefficients: &[super::CoefficientRow],
    blank_non_finite: bool,
) -> ReportTable {
    let num = |v: f64| {
        if blank_non_finite {
            opt(Some(v))
        } else {
            ReportCell::Num(v)
        }
    };
    ReportTable {
        id: id.into(),
        title,
        header: ["term", "estimate", "std error", "t", "p"]
            .map(String::from)
            .to_vec(),
        rows: coefficients
            .iter()
            .map(|c| {
                let p = if blank_non_finite && !c.p.is_finite() {
                    ReportCell::Empty
                } else {
                    ReportCell::P(c.p)
                };
                vec![
                    text(&c.term),
                    ReportCell::Num(c.estimate),
                    num(c.std_error),
                    num(c.t),
                    p,
                ]
            })
            .collect(),
    }
}

/// The regression's coefficients and, when asked for, its predictions.
fn regression_tables(g: &super::RegressionSection) -> Vec<ReportTable> {
    let mut t = vec![coefficient_table(
        "regression",
        format!("Regression: {}", g.equation),
        &g.coefficients,
        false,
    )];
    if !g.predictions.is_empty() {
        let pct = format!("{:.0}%", 100.0 * g.level);
        t.push(ReportTable {
            id: "predictions".into(),
            title: format!("Predictions with {pct} confidence and prediction intervals"),
            header: vec![
                g.x.clone(),
                "fit".into(),
                format!("CI {pct} low"),
                format!("CI {pct} high"),
                format!("PI {pct} low"),
                format!("PI {pct} high"),
            ],
            rows: g
                .predictions
                .iter()
                .map(|p| {
                    [p.x, p.fit, p.ci[0], p.ci[1], p.pi[0], p.pi[1]]
                        .map(ReportCell::Num)
                        .to_vec()
                })
                .collect(),
        });
    }
    t
}

/// The paper check: published level sums, the published polynomial, the table comparisons.
fn paper_check_tables(pc: &super::PaperCheck) -> Vec<ReportTable> {
    let mut t = Vec::new();
    if !pc.level_sums.is_empty() {
        t.push(ReportTable {
            id: "check_level_sums".into(),
            title: format!("Published level sums against the data ({})", pc.source),
            header: ["factor", "level", "published", "computed", "agrees"]
                .map(String::from)
                .to_vec(),
            rows: pc
                .level_sums
                .iter()
                .map(|s| {
                    vec![
                        text(&s.factor),
                        text(&s.level),
                        ReportCell::Num(s.published),
                        ReportCell::Num(s.computed),
                        text(if s.matches { "yes" } else { "NO" }),
                    ]
                })
                .collect(),
        });
    }
    if let Some(p) = &pc.polynomial {
        t.push(ReportTable {
            id: "check_polynomial".into(),
            title: format!(
                "Published polynomial ({}) against the refit ({}), on {}",
                poly_text(&p.published),
                poly_text(&p.refit),
                p.data
            ),
            header: ["x", "observed", "published polynomial", "refit"]
                .map(String::from)
                .to_vec(),
            rows: p
                .rows
                .iter()
                .map(|r| r.map(ReportCell::Num).to_vec())
                .collect(),
        });
    }
    for (i, c) in pc.comparisons.iter().enumerate() {
        t.push(ReportTable {
            id: format!("check_comparison_{}", i + 1),
            title: c.title.clone(),
            header: vec![
                format!("x ({})", c.a),
                c.a.clone(),
                format!("x ({})", c.b),
                c.b.clone(),
                "difference (B - A)".into(),
            ],
            rows: c
                .rows
                .iter()
                .map(|r| r.map(ReportCell::Num).to_vec())
                .collect(),
        });
    }
    t
}

/// Writes polynomial coefficients (constant first) as `a + b x + c x^2`.
pub fn poly_text(c: &[f64]) -> String {
    let mut s = String::new();
    for (k, v) in c.iter().enumerate() {
        let mag = crate::format::coefficient(v.abs());
        let term = match k {
            0 => mag,
            1 => format!("{mag} x"),
            _ => format!("{mag} x^{k}"),
        };
        if k == 0 {
            s.push_str(&if *v < 0.0 { format!("-{term}") } else { term });
        } else {
            s.push_str(if *v < 0.0 { " - " } else { " + " });
            s.push_str(&term);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_well() {
        // Four significant digits for reading (518/3 = 172.666...).
        assert_eq!(fmt_num(518.0 / 3.0), "172.7");
        assert_eq!(fmt_num(0.026_75), "0.02675");
        assert_eq!(fmt_num(20_852.78), "20853");
        assert_eq!(fmt_p(3.2e-7), "< 0.0001");
        assert_eq!(fmt_p(0.2629), "0.2629");
        assert_eq!(ReportCell::Num(0.1 + 0.2).exact(), "0.30000000000000004");
    }

    #[test]
    fn polynomial_is_written_with_signs() {
        assert_eq!(poly_text(&[65.3, -0.1, 0.02]), "65.3 - 0.1 x + 0.02 x^2");
        assert_eq!(
            poly_text(&[
                76.20457826898486,
                -0.13257775269800512,
                1.195730841555657e-4
            ]),
            "76.2046 - 0.132578 x + 1.19573e-4 x^2"
        );
    }
}
