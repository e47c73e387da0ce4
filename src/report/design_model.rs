//! The report's section on a design other than an orthogonal array (issue 18 item 7): what the
//! design is, the model it supports, the fitted coefficients in coded units and, for a
//! response surface, the quadratic in natural units and its stationary point. Filled by the
//! study's `surface` analysis; this file only holds the data and turns it into tables.

use super::tables::{ReportCell, ReportTable};
use super::CoefficientRow;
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
