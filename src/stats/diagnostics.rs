//! Model diagnostics: per-observation residuals (raw, standardized, studentized), leverage and
//! Cook's distance of a fitted factorial model; the Anderson-Darling test of normality; Levene's
//! and the Brown-Forsythe test of equal variances; and, for regression, variance inflation
//! factors and the lack-of-fit test where x values repeat.
//!
//! Definitions (as statsmodels' `OLSInfluence`, `normal_ad` and scipy's `levene`):
//! - leverage `h_i = z_i'(Z'Z)^-1 z_i`; standardized residual `r_i = e_i / (s sqrt(1 - h_i))`;
//!   studentized (externally) `t_i = r_i sqrt((n - p - 1) / (n - p - r_i^2))`; Cook's distance
//!   `D_i = r_i^2 h_i / (p (1 - h_i))` (undefined, null, where `h_i = 1`);
//! - Anderson-Darling on the residuals with mean and variance estimated: `A^2 = -n - (1/n)
//!   sum (2i - 1)(ln Phi(z_(i)) + ln(1 - Phi(z_(n+1-i))))`, adjusted `A^2 (1 + 0.75/n +
//!   2.25/n^2)` and the p-value of D'Agostino & Stephens (1986, table 4.9);
//! - Levene (centre: group means) and Brown-Forsythe (centre: group medians): the one-way ANOVA
//!   F of `|y - centre|` over the groups, here the cells with at least two observations.

use super::factor::FactorColumn;
use super::lsmeans::CellFit;
use super::sum::NeumaierSum;
use super::{f_p_value, StatsError};
use crate::data::checks::median;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal};
use std::collections::HashMap;

/// The diagnostics of one observation.
#[derive(Debug, Clone, Serialize)]
pub struct Observation {
    /// The physical line of the observation in its file (when known).
    pub line: Option<u64>,
    /// The fitted value.
    pub fitted: f64,
    /// The raw residual `y - fitted`.
    pub residual: f64,
    /// The standardized (internally studentized) residual.
    pub standardized: Option<f64>,
    /// The externally studentized residual.
    pub studentized: Option<f64>,
    /// The leverage.
    pub leverage: f64,
    /// Cook's distance.
    pub cooks_d: Option<f64>,
}

/// A test statistic with its p-value.
#[derive(Debug, Clone, Serialize)]
pub struct Test {
    /// The test's name.
    pub test: &'static str,
    /// The statistic.
    pub statistic: f64,
    /// Degrees of freedom where the test has them.
    pub df: Option<[f64; 2]>,
    /// The p-value.
    pub p: f64,
}

/// The diagnostics of a fitted model.
#[derive(Debug, Clone, Serialize)]
pub struct Diagnostics {
    /// One entry per observation, in the data's order.
    pub observations: Vec<Observation>,
    /// Anderson-Darling test of the residuals' normality (null with fewer than 8 residuals).
    pub normality: Option<Test>,
    /// Levene's test (centre: means) over the cells with replicates (null with fewer than two).
    pub levene: Option<Test>,
    /// Brown-Forsythe test (centre: medians) over the same cells.
    pub brown_forsythe: Option<Test>,
}

/// Residual diagnostics of a factorial fit: `y` centred as the fit was, `restore` maps a
/// centred value to the response's units, `lines` the observations' lines.
pub fn factorial(
    fit: &CellFit,
    factors: &[FactorColumn],
    y: &[f64],
    restore: &dyn Fn(f64) -> f64,
    lines: Option<&[u64]>,
) -> Result<Diagnostics, StatsError> {
    let n = y.len();
    let p = n - fit.dfe;
    let s = fit.mse.sqrt();
    let mut per_cell: HashMap<Vec<usize>, (f64, f64)> = HashMap::new();
    let mut observations = Vec::with_capacity(n);
    let mut residuals = Vec::with_capacity(n);
    let mut groups: HashMap<Vec<usize>, Vec<f64>> = HashMap::new();
    for (i, &yi) in y.iter().enumerate() {
        let key: Vec<usize> = factors.iter().map(|f| f.codes[i]).collect();
        let (fitted, h) = *per_cell.entry(key.clone()).or_insert_with(|| {
            let lv: Vec<Option<usize>> = key.iter().map(|&c| Some(c)).collect();
            let (v, var) = fit.contrast(&[(lv, 1.0)]);
            (v + fit.centre, var)
        });
        let e = yi - fitted;
        residuals.push(e);
        groups.entry(key).or_default().push(yi);
        let ok = fit.dfe > 0 && h < 1.0 - 1e-12;
        let r = ok.then(|| e / (s * (1.0 - h).sqrt()));
        let t = r.and_then(|r| {
            let d = (n - p) as f64 - r * r;
            (fit.dfe > 1 && d > 0.0).then(|| r * (((n - p - 1) as f64) / d).sqrt())
        });
        observations.push(Observation {
            line: lines.and_then(|l| l.get(i).copied()),
            fitted: restore(fitted),
            residual: e,
            standardized: r,
            studentized: t,
            leverage: h,
            cooks_d: r.map(|r| r * r * h / (p as f64 * (1.0 - h))),
        });
    }
    let mut cells: Vec<Vec<f64>> = groups.into_values().filter(|g| g.len() >= 2).collect();
    cells.sort_by(|a, b| a[0].total_cmp(&b[0]));
    Ok(Diagnostics {
        observations,
        normality: anderson_darling(&residuals),
        levene: spread_test(&cells, Centre::Mean),
        brown_forsythe: spread_test(&cells, Centre::Median),
    })
}

/// Anderson-Darling test of normality with estimated mean and variance (null with fewer than 8
/// values or no spread).
pub fn anderson_darling(x: &[f64]) -> Option<Test> {
    let n = x.len();
    if n < 8 {
        return None;
    }
    let mean = super::sum::mean(x);
    let sd = super::sum::variance(x).sqrt();
    if sd.is_nan() || sd <= 0.0 {
        return None;
    }
    let mut z: Vec<f64> = x.iter().map(|v| (v - mean) / sd).collect();
    z.sort_by(f64::total_cmp);
    let norm = Normal::new(0.0, 1.0).expect("the standard normal has valid parameters");
    let mut s = NeumaierSum::new();
    for i in 0..n {
        let w = (2 * i + 1) as f64;
        s.add(w * (norm.cdf(z[i]).ln() + norm.sf(z[n - 1 - i]).ln()));
    }
    let nf = n as f64;
    let a2 = -nf - s.total() / nf;
    let a = a2 * (1.0 + 0.75 / nf + 2.25 / (nf * nf));
    let p = if a < 0.2 {
        1.0 - (-13.436 + 101.14 * a - 223.73 * a * a).exp()
    } else if a < 0.34 {
        1.0 - (-8.318 + 42.796 * a - 59.938 * a * a).exp()
    } else if a < 0.6 {
        (0.9177 - 4.279 * a - 1.38 * a * a).exp()
    } else if a <= 13.0 {
        (1.2937 - 5.709 * a + 0.0186 * a * a).exp()
    } else {
        0.0
    };
    Some(Test {
        test: "anderson-darling",
        statistic: a2,
        df: None,
        p,
    })
}

/// The centre of the absolute deviations.
#[derive(Debug, Clone, Copy)]
pub enum Centre {
    /// Group means (Levene).
    Mean,
    /// Group medians (Brown-Forsythe).
    Median,
}

/// Levene's or the Brown-Forsythe test of equal variances over `groups` (null with fewer than
/// two groups or no spread).
pub fn spread_test(groups: &[Vec<f64>], centre: Centre) -> Option<Test> {
    let k = groups.len();
    if k < 2 {
        return None;
    }
    let z: Vec<Vec<f64>> = groups
        .iter()
        .map(|g| {
            let c = match centre {
                Centre::Mean => super::sum::mean(g),
                Centre::Median => median(g),
            };
            g.iter().map(|v| (v - c).abs()).collect()
        })
        .collect();
    let n: usize = z.iter().map(Vec::len).sum();
    let means: Vec<f64> = z.iter().map(|g| super::sum::mean(g)).collect();
    let all: Vec<f64> = z.iter().flatten().copied().collect();
    let grand = super::sum::mean(&all);
    let mut between = NeumaierSum::new();
    let mut within = NeumaierSum::new();
    for (g, &m) in z.iter().zip(&means) {
        between.add(g.len() as f64 * (m - grand) * (m - grand));
        for v in g {
            within.add((v - m) * (v - m));
        }
    }
    let (df1, df2) = ((k - 1) as f64, (n - k) as f64);
    if within.total().is_nan() || within.total() <= 0.0 || df2 < 1.0 {
        return None;
    }
    let f = (between.total() / df1) / (within.total() / df2);
    Some(Test {
        test: match centre {
            Centre::Mean => "levene",
            Centre::Median => "brown-forsythe",
        },
        statistic: f,
        df: Some([df1, df2]),
        p: f_p_value(f, df1, df2),
    })
}
