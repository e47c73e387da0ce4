//! One regression request over a table, as `ricochet regress` asks for it: the columns read
//! exactly, an optional weight column, the fit, predictions and inverse predictions, and the
//! diagnostics of a regression (variance inflation factors, the lack-of-fit test where x values
//! repeat, standardized residuals and Cook's distance).
//!
//! - VIF of column j: `1 / (1 - R_j^2)`, R_j^2 of column j regressed on the other columns with an
//!   intercept (as statsmodels' `variance_inflation_factor` on a design with a constant); for a
//!   polynomial the columns are the powers `x, x^2, ...` as written in the coefficients. Only with
//!   an intercept and at least two columns.
//! - Lack of fit: rows with identical predictor values form groups; pure error
//!   `SS_pe = sum_g sum_i w_i (y_i - ybar_g)^2` on `n - g` df, lack of fit `SSE - SS_pe` on
//!   `g - p` df, `F = MS_lof / MS_pe` (the F test of the fit against the group-means model).

use super::dd::Dd;
use super::diagnostics::Observation;
use super::factorial::{decimal_column, FactorialError};
use super::regress::{self, Design, Fit, Inverse, Prediction};
use super::StatsError;
use crate::table::Table;
use serde::Serialize;
use std::collections::HashMap;

/// Errors of a regression request: reading a column, a weight that is not positive, or the fit.
#[derive(Debug, thiserror::Error)]
pub enum RegressionError {
    /// A column could not be read.
    #[error(transparent)]
    Read(#[from] FactorialError),
    /// A weight that is zero or negative.
    #[error("{path}: line {line}: column '{column}': weight '{value}' is not a positive number")]
    Weight {
        /// The file.
        path: String,
        /// Physical line.
        line: u64,
        /// Column name.
        column: String,
        /// The weight as written.
        value: String,
    },
    /// A request that makes no sense (a flag's value).
    #[error("{0}")]
    Request(String),
    /// The fit refused the data.
    #[error("{path}: {source}")]
    Fit {
        /// The file.
        path: String,
        /// Why.
        source: StatsError,
    },
}

impl crate::error::Classify for RegressionError {
    /// Every refusal of a regression is the user's input, except a table polars failed on.
    fn kind(&self) -> crate::error::ErrorKind {
        match self {
            RegressionError::Read(e) => e.kind(),
            _ => crate::error::ErrorKind::Input,
        }
    }
}

/// What to fit and what to compute from the fit.
#[derive(Debug, Clone)]
pub struct RegressRequest {
    /// Response column.
    pub y: String,
    /// Predictor column(s).
    pub x: Vec<String>,
    /// Polynomial degree (one predictor only).
    pub degree: usize,
    /// Fit an intercept.
    pub intercept: bool,
    /// Weight column (weighted least squares).
    pub weights: Option<String>,
    /// Points to predict at (one value per predictor each).
    pub predict: Vec<Vec<f64>>,
    /// Target responses for inverse prediction.
    pub inverse: Vec<f64>,
    /// Confidence level of the intervals.
    pub level: f64,
}

/// Variance inflation factor of one column.
#[derive(Debug, Clone, Serialize)]
pub struct Vif {
    /// The term.
    pub term: String,
    /// 1 / (1 - R^2 of the term on the other columns).
    pub vif: f64,
}

/// The lack-of-fit F test.
#[derive(Debug, Clone, Serialize)]
pub struct LackOfFit {
    /// Distinct predictor values (groups).
    pub groups: usize,
    /// Lack-of-fit sum of squares.
    pub ss_lack_of_fit: f64,
    /// Its degrees of freedom.
    pub df_lack_of_fit: usize,
    /// Pure-error sum of squares.
    pub ss_pure_error: f64,
    /// Its degrees of freedom.
    pub df_pure_error: usize,
    /// F = MS lack of fit / MS pure error.
    pub f: f64,
    /// Upper-tail p of F.
    pub p: f64,
}

/// The fit and everything computed from it.
#[derive(Debug, Clone)]
pub struct RegressReport {
    /// The fit.
    pub fit: Fit,
    /// Predictions at the requested points.
    pub predictions: Vec<Prediction>,
    /// Inverse predictions.
    pub inverses: Vec<Inverse>,
    /// Variance inflation factors (with an intercept and two or more columns).
    pub vif: Option<Vec<Vif>>,
    /// The lack-of-fit test (where x values repeat and there is df for it).
    pub lack_of_fit: Option<LackOfFit>,
    /// Standardized residuals (null where the leverage is 1).
    pub standardized_residuals: Vec<Option<f64>>,
    /// Cook's distances.
    pub cooks_d: Vec<Option<f64>>,
    /// The same diagnostics one object per observation, in the shape `anova --diagnostics`
    /// gives them (line, fitted, residual, standardized, studentized, leverage, cooks_d).
    pub observations: Vec<Observation>,
}

/// Parses `--predict` texts into points: with one predictor every comma-separated value is a
/// point; with several, each text holds one value per predictor. Non-finite values are refused.
pub fn parse_points(texts: &[String], predictors: &[String]) -> Result<Vec<Vec<f64>>, String> {
    let mut out = Vec::new();
    for p in texts {
        let vals: Vec<f64> = p
            .split(',')
            .map(|s| {
                let s = s.trim();
                match s.parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    Ok(_) => Err(format!("--predict '{p}': '{s}' is not a finite number")),
                    Err(_) => Err(format!("--predict '{p}': '{s}' is not a number")),
                }
            })
            .collect::<Result<_, _>>()?;
        if predictors.len() == 1 {
            out.extend(vals.into_iter().map(|v| vec![v]));
        } else if vals.len() == predictors.len() {
            out.push(vals);
        } else {
            return Err(format!(
                "--predict '{p}': {} values for {} predictors ({}); give one per predictor",
                vals.len(),
                predictors.len(),
                predictors.join(", ")
            ));
        }
    }
    Ok(out)
}

/// Checks the request's numbers before any file is read.
pub fn check(request: &RegressRequest) -> Result<(), RegressionError> {
    let bad = |m: String| Err(RegressionError::Request(m));
    if !(request.level > 0.0 && request.level < 1.0) {
        return bad(format!(
            "--level {}: expected a number between 0 and 1",
            request.level
        ));
    }
    if request.degree == 0 {
        return bad("--degree must be at least 1".into());
    }
    if request.degree > super::regress::MAX_POLYNOMIAL_DEGREE {
        return bad(format!(
            "--degree {}: expected at most {}",
            request.degree,
            super::regress::MAX_POLYNOMIAL_DEGREE
        ));
    }
    if request.x.len() > 1 && request.degree != 1 {
        return bad(
            "--degree applies to one predictor; with several --x the model is linear in each"
                .into(),
        );
    }
    if let Some(v) = request.inverse.iter().find(|v| !v.is_finite()) {
        return bad(format!("--inverse {v}: expected a finite number"));
    }
    Ok(())
}

/// Reads the weight column: every weight a positive number.
fn read_weights(table: &Table, name: &str) -> Result<Vec<Dd>, RegressionError> {
    let w = decimal_column(table, name)?;
    let mut out = Vec::with_capacity(w.len());
    for (row, d) in w.iter().enumerate() {
        if d.mantissa <= 0 {
            return Err(RegressionError::Weight {
                path: table.path().display().to_string(),
                line: table.line(row),
                column: name.to_string(),
                value: d.to_f64().to_string(),
            });
        }
        out.push(d.to_dd());
    }
    Ok(out)
}

/// Runs the request on a table.
pub fn run(table: &Table, request: &RegressRequest) -> Result<RegressReport, RegressionError> {
    check(request)?;
    let path = table.path().display().to_string();
    let err = |source: StatsError| RegressionError::Fit {
        path: path.clone(),
        source,
    };
    let y: Vec<Dd> = decimal_column(table, &request.y)?
        .into_iter()
        .map(|d| d.to_dd())
        .collect();
    let mut columns = Vec::new();
    for name in &request.x {
        let v: Vec<Dd> = decimal_column(table, name)?
            .into_iter()
            .map(|d| d.to_dd())
            .collect();
        columns.push((name.clone(), v));
    }
    let weights = match &request.weights {
        Some(w) => Some(read_weights(table, w)?),
        None => None,
    };
    let design = if columns.len() == 1 {
        let (name, x) = columns.remove(0);
        Design::Polynomial {
            name,
            x,
            degree: request.degree,
        }
    } else {
        Design::Linear { columns }
    };
    let fit =
        regress::fit_weighted(&design, &y, request.intercept, weights.as_deref()).map_err(|e| {
            match e {
                StatsError::Constant(m) => {
                    err(StatsError::Constant(format!("column '{}': {m}", request.y)))
                }
                other => err(other),
            }
        })?;
    let predictions = request
        .predict
        .iter()
        .map(|p| fit.predict_point(p, request.level))
        .collect::<Result<Vec<_>, _>>()
        .map_err(err)?;
    let inverses = request
        .inverse
        .iter()
        .map(|&y0| fit.inverse(y0, request.level))
        .collect::<Result<Vec<_>, _>>()
        .map_err(err)?;
    let vif = if request.intercept {
        vif(&design).map_err(err)?
    } else {
        None
    };
    let lack_of_fit = lack_of_fit(&design, &y, weights.as_deref(), &fit);
    let (standardized_residuals, cooks_d) = influence(&fit, weights.as_deref());
    let lines = (table.lines().len() == y.len()).then(|| table.lines());
    let observations = observations(&fit, &y, &standardized_residuals, &cooks_d, lines);
    Ok(RegressReport {
        fit,
        predictions,
        inverses,
        vif,
        lack_of_fit,
        standardized_residuals,
        cooks_d,
        observations,
    })
}

/// One diagnostics object per observation: the fitted value `y - residual`, and the externally
/// studentized residual `t_i = r_i sqrt((n - p - 1) / (n - p - r_i^2))` from the standardized
/// one `r_i` (Belsley, Kuh and Welsch 1980, as `anova --diagnostics` computes it).
fn observations(
    fit: &Fit,
    y: &[Dd],
    standardized: &[Option<f64>],
    cooks_d: &[Option<f64>],
    lines: Option<&[u64]>,
) -> Vec<Observation> {
    let df = fit.df_residual as f64;
    (0..fit.residuals.len())
        .map(|i| {
            let r = standardized[i];
            let t = r.and_then(|r| {
                let d = df - r * r;
                (fit.df_residual > 1 && d > 0.0).then(|| r * ((df - 1.0) / d).sqrt())
            });
            Observation {
                line: lines.and_then(|l| l.get(i).copied()),
                fitted: y[i].to_f64() - fit.residuals[i],
                residual: fit.residuals[i],
                standardized: r,
                studentized: t,
                leverage: fit.leverages[i],
                cooks_d: cooks_d[i],
            }
        })
        .collect()
}

/// The model's columns as the coefficients name them (powers for a polynomial).
fn raw_columns(design: &Design) -> Vec<(String, Vec<Dd>)> {
    match design {
        Design::Linear { columns } => columns.clone(),
        Design::Polynomial { name, x, degree } => (1..=*degree)
            .map(|k| {
                let label = if k == 1 {
                    name.clone()
                } else {
                    format!("{name}^{k}")
                };
                let col = x
                    .iter()
                    .map(|&v| (0..k).fold(Dd::ONE, |a, _| a * v))
                    .collect();
                (label, col)
            })
            .collect(),
    }
}

/// Variance inflation factors of the design's columns (None with fewer than two).
pub fn vif(design: &Design) -> Result<Option<Vec<Vif>>, StatsError> {
    let cols = raw_columns(design);
    if cols.len() < 2 {
        return Ok(None);
    }
    let mut out = Vec::with_capacity(cols.len());
    for j in 0..cols.len() {
        let others: Vec<(String, Vec<Dd>)> = cols
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != j)
            .map(|(_, c)| c.clone())
            .collect();
        let f = regress::fit(&Design::Linear { columns: others }, &cols[j].1, true)?;
        out.push(Vif {
            term: cols[j].0.clone(),
            vif: 1.0 / (1.0 - f.r_squared),
        });
    }
    Ok(Some(out))
}

/// The lack-of-fit test, where predictor values repeat and both df are positive.
pub fn lack_of_fit(design: &Design, y: &[Dd], w: Option<&[Dd]>, fit: &Fit) -> Option<LackOfFit> {
    let xs: Vec<&Vec<Dd>> = match design {
        Design::Linear { columns } => columns.iter().map(|(_, c)| c).collect(),
        Design::Polynomial { x, .. } => vec![x],
    };
    let n = y.len();
    let mut groups: HashMap<Vec<(u64, u64)>, Vec<usize>> = HashMap::new();
    for i in 0..n {
        let key = xs
            .iter()
            .map(|c| (c[i].hi.to_bits(), c[i].lo.to_bits()))
            .collect();
        groups.entry(key).or_default().push(i);
    }
    let g = groups.len();
    let p = fit.n - fit.df_residual;
    if g >= n || g <= p {
        return None;
    }
    let weight = |i: usize| w.map_or(Dd::ONE, |w| w[i]);
    let mut pe = Dd::ZERO;
    for rows in groups.values() {
        let sw = rows.iter().fold(Dd::ZERO, |a, &i| a + weight(i));
        let m = rows.iter().fold(Dd::ZERO, |a, &i| a + weight(i) * y[i]) / sw;
        for &i in rows {
            pe += weight(i) * (y[i] - m).sqr();
        }
    }
    let ss_pe = pe.to_f64();
    let (df_pe, df_lof) = (n - g, g - p);
    let ss_lof = fit.ss_residual - ss_pe;
    let f = (ss_lof / df_lof as f64) / (ss_pe / df_pe as f64);
    Some(LackOfFit {
        groups: g,
        ss_lack_of_fit: ss_lof,
        df_lack_of_fit: df_lof,
        ss_pure_error: ss_pe,
        df_pure_error: df_pe,
        f,
        p: super::f_p_value(f, df_lof as f64, df_pe as f64),
    })
}

/// Standardized residuals `r_i = sqrt(w_i) e_i / (s sqrt(1 - h_i))` and Cook's distances
/// `r_i^2 h_i / (p (1 - h_i))`.
fn influence(fit: &Fit, w: Option<&[Dd]>) -> (Vec<Option<f64>>, Vec<Option<f64>>) {
    let p = (fit.n - fit.df_residual) as f64;
    let s = fit.residual_sd;
    let mut r = Vec::with_capacity(fit.n);
    let mut d = Vec::with_capacity(fit.n);
    for (i, (&e, &h)) in fit.residuals.iter().zip(&fit.leverages).enumerate() {
        let sw = w.map_or(1.0, |w| w[i].to_f64().sqrt());
        let ok = fit.df_residual > 0 && h < 1.0 - 1e-12;
        let ri = ok.then(|| sw * e / (s * (1.0 - h).sqrt()));
        r.push(ri);
        d.push(ri.map(|ri| ri * ri * h / (p * (1.0 - h))));
    }
    (r, d)
}
