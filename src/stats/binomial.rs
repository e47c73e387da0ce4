//! Binary-response regression with covariates: `P(event) = F(b0 + b1 x + c'z)` for the
//! stimulus x (obliquity) and covariates z (velocity above all), with the logit, probit or
//! complementary log-log link; deviance and the Hosmer-Lemeshow test; Firth's penalised
//! estimate (logit) when the data are separated; and the critical stimulus `x_p(z)` as a
//! function of the covariates with its interval.
//!
//! Method. Newton-Raphson on the log-likelihood with the observed information and step halving,
//! on centred and scaled columns (then transformed back); standard errors from the inverse
//! information. Separation shows as a fit whose standardized slopes run off (over 25), that fits
//! every shot perfectly or that does not converge; with the logit link the fit is then Firth's (1993)
//! penalised likelihood `l + 1/2 ln det I(b)`, which is finite under separation (Heinze &
//! Schemper 2002), and the method says so. `x_p(z) = (F^-1(p) - b0 - c'z) / b1`; its interval is
//! the Wald (delta-method) interval `x_p +- z_{(1+level)/2} se`, with `se^2 = g' Cov g`,
//! `g = -(1, x_p, z) / b1`. Hosmer-Lemeshow: the observations sorted by fitted probability
//! are split into 10 groups of as equal size as possible (numpy's array_split), `C = sum (O -
//! E)^2 / (E (1 - E/n_g))` on 8 df.

use super::StatsError;
use crate::data::binary::Link;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};

/// One fitted coefficient.
#[derive(Debug, Clone, Serialize)]
pub struct Term {
    /// `(Intercept)`, the stimulus or a covariate name.
    pub term: String,
    /// The estimate.
    pub estimate: f64,
    /// Its standard error.
    pub std_error: f64,
}

/// The Hosmer-Lemeshow test.
#[derive(Debug, Clone, Serialize)]
pub struct HosmerLemeshow {
    /// The statistic.
    pub statistic: f64,
    /// Degrees of freedom (groups - 2).
    pub df: usize,
    /// Upper-tail chi-squared p-value.
    pub p: f64,
}

/// A fitted binary regression.
#[derive(Debug, Clone, Serialize)]
pub struct BinomialFit {
    /// The link.
    pub link: Link,
    /// `maximum likelihood` or `firth` (penalised, under separation).
    pub method: &'static str,
    /// Coefficients: intercept, stimulus, covariates.
    pub terms: Vec<Term>,
    /// The log-likelihood at the estimate (unpenalised).
    pub log_likelihood: f64,
    /// Deviance -2 l (the saturated model of binary data has l = 0).
    pub deviance: f64,
    /// Hosmer-Lemeshow goodness of fit (null with fewer than 10 observations).
    pub hosmer_lemeshow: Option<HosmerLemeshow>,
    /// Number of observations.
    pub n: usize,
    /// Covariance matrix of the coefficients (row-major).
    #[serde(skip)]
    pub covariance: Vec<f64>,
}

/// The critical stimulus at one covariate setting.
#[derive(Debug, Clone, Serialize)]
pub struct AtPoint {
    /// The covariate values.
    pub covariates: Vec<f64>,
    /// `x_p` there (null when the stimulus slope is not positive).
    pub critical: Option<f64>,
    /// Lower Wald bound.
    pub ci_low: Option<f64>,
    /// Upper Wald bound.
    pub ci_high: Option<f64>,
}

/// Parses `--at NAME=v1,v2` settings into points, one value per covariate each: with one
/// covariate every value is a point; with several, the points are every combination.
pub fn parse_at(specs: &[String], covariates: &[String]) -> Result<Vec<Vec<f64>>, String> {
    if !specs.is_empty() && covariates.is_empty() {
        return Err("--at needs --covariate (the columns the values are for)".into());
    }
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); covariates.len()];
    for s in specs {
        let (name, list) = s
            .split_once('=')
            .ok_or_else(|| format!("--at '{s}': expected NAME=value (e.g. velocity_m_s=900)"))?;
        let j = covariates
            .iter()
            .position(|c| c == name.trim())
            .ok_or_else(|| {
                format!(
                    "--at '{s}': '{}' is not one of --covariate ({})",
                    name.trim(),
                    covariates.join(", ")
                )
            })?;
        for v in list.split(',') {
            match v.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => values[j].push(x),
                _ => return Err(format!("--at '{s}': '{}' is not a finite number", v.trim())),
            }
        }
    }
    if values.iter().all(Vec::is_empty) {
        return Ok(Vec::new());
    }
    if let Some(j) = values.iter().position(Vec::is_empty) {
        return Err(format!("--at: no value for covariate '{}'", covariates[j]));
    }
    let mut points: Vec<Vec<f64>> = vec![Vec::new()];
    for vs in &values {
        points = points
            .iter()
            .flat_map(|p| {
                vs.iter().map(move |&v| {
                    let mut q = p.clone();
                    q.push(v);
                    q
                })
            })
            .collect();
    }
    Ok(points)
}

/// Log-likelihood, gradient and information at `beta` for the design `x` (rows).
fn derivatives(
    x: &DMatrix<f64>,
    y: &[bool],
    link: Link,
    beta: &DVector<f64>,
) -> (f64, DVector<f64>, DMatrix<f64>) {
    let p = x.ncols();
    let eta = x * beta;
    let mut l = 0.0;
    let mut g = DVector::zeros(p);
    let mut info = DMatrix::zeros(p, p);
    for i in 0..x.nrows() {
        let (li, d1, d2) = link.log_likelihood_terms(eta[i], y[i]);
        l += li;
        let row = x.row(i).transpose();
        g += &row * d1;
        info -= &row * row.transpose() * d2;
    }
    (l, g, info)
}

/// Firth's penalised log-likelihood, modified score and Fisher information (logit).
fn firth_terms(
    x: &DMatrix<f64>,
    y: &[bool],
    beta: &DVector<f64>,
) -> Option<(f64, DVector<f64>, DMatrix<f64>)> {
    let eta = x * beta;
    let mu: Vec<f64> = eta.iter().map(|&e| Link::Logit.probability(e)).collect();
    let mut info = DMatrix::zeros(x.ncols(), x.ncols());
    let mut l = 0.0;
    for i in 0..x.nrows() {
        let row = x.row(i).transpose();
        let w = mu[i] * (1.0 - mu[i]);
        info += &row * row.transpose() * w;
        l += Link::Logit.log_likelihood_terms(eta[i], y[i]).0;
    }
    let chol = info.clone().cholesky()?;
    let inv = chol.inverse();
    let logdet = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
    let mut u = DVector::zeros(x.ncols());
    for i in 0..x.nrows() {
        let row = x.row(i).transpose();
        let w = mu[i] * (1.0 - mu[i]);
        let h = w * (row.transpose() * &inv * &row)[0];
        let yi = if y[i] { 1.0 } else { 0.0 };
        u += &row * (yi - mu[i] + h * (0.5 - mu[i]));
    }
    Some((l + 0.5 * logdet, u, info))
}

/// Newton iterations; `firth` maximises the penalised likelihood. Returns the estimate, the
/// information there and whether it converged.
fn newton(
    x: &DMatrix<f64>,
    y: &[bool],
    link: Link,
    firth: bool,
) -> (DVector<f64>, DMatrix<f64>, bool) {
    let p = x.ncols();
    let mut beta = DVector::zeros(p);
    let eval = |b: &DVector<f64>| -> Option<(f64, DVector<f64>, DMatrix<f64>)> {
        if firth {
            firth_terms(x, y, b)
        } else {
            Some(derivatives(x, y, link, b))
        }
    };
    let Some((mut l, mut g, mut info)) = eval(&beta) else {
        return (beta, DMatrix::zeros(p, p), false);
    };
    for _ in 0..200 {
        let Some(step) = info.clone().cholesky().map(|c| c.solve(&g)) else {
            return (beta, info, false);
        };
        let mut t = 1.0;
        let mut improved = false;
        for _ in 0..40 {
            let cand = &beta + &step * t;
            if let Some((lc, gc, ic)) = eval(&cand) {
                if lc.is_finite() && lc >= l - 1e-12 * l.abs().max(1.0) {
                    let done =
                        (lc - l).abs() <= 1e-13 * l.abs().max(1.0) && step.norm() * t < 1e-10;
                    beta = cand;
                    l = lc;
                    g = gc;
                    info = ic;
                    improved = true;
                    if done {
                        return (beta, info, true);
                    }
                    break;
                }
            }
            t *= 0.5;
        }
        if !improved || g.norm() < 1e-12 {
            return (beta, info.clone(), g.norm() < 1e-8);
        }
    }
    (beta, info, false)
}

/// Fits `P(event) = F(b0 + b1 x + c'z)`; `covariates` are (name, values) columns.
pub fn fit(
    stimulus_name: &str,
    x: &[f64],
    covariates: &[(String, Vec<f64>)],
    y: &[bool],
    link: Link,
) -> Result<BinomialFit, StatsError> {
    let n = y.len();
    let p = 2 + covariates.len();
    if x.len() != n || covariates.iter().any(|(_, c)| c.len() != n) {
        return Err(StatsError::invalid("every column needs one value per shot"));
    }
    if n <= p {
        return Err(StatsError::TooFewObservations {
            what: "a binary regression with covariates".into(),
            needed: p + 1,
            found: n,
        });
    }
    // Centred and scaled columns: z_j = (v - m_j) / s_j.
    let mut cols: Vec<(String, &[f64])> = vec![(stimulus_name.to_string(), x)];
    cols.extend(covariates.iter().map(|(nm, c)| (nm.clone(), c.as_slice())));
    let mut centre = Vec::new();
    let mut scale = Vec::new();
    for (name, c) in &cols {
        let m = super::sum::mean(c);
        let s = super::sum::variance(c).sqrt();
        if s.is_nan() || s <= 0.0 {
            return Err(StatsError::Constant(format!(
                "column '{name}' is constant in this group: its effect cannot be estimated"
            )));
        }
        centre.push(m);
        scale.push(s);
    }
    let design = DMatrix::from_fn(n, p, |i, j| {
        if j == 0 {
            1.0
        } else {
            (cols[j - 1].1[i] - centre[j - 1]) / scale[j - 1]
        }
    });
    let (mut b, mut info, ok) = newton(&design, y, link, false);
    // Separation: the fit runs off (a standardized slope over 25 moves P from 1/2 to within
    // 1e-10 of 0 or 1 inside 1/25 of a standard deviation), or fits every shot perfectly.
    let slope_max = b.rows(1, p - 1).amax();
    let l_mle: f64 = {
        let eta = &design * &b;
        (0..n)
            .map(|i| link.log_likelihood_terms(eta[i], y[i]).0)
            .sum()
    };
    let mut method = "maximum likelihood";
    if !ok || slope_max > 25.0 || l_mle > -1e-6 * n as f64 {
        if link != Link::Logit {
            return Err(StatsError::invalid(format!(
                "the outcomes are separated (no finite maximum-likelihood estimate with the {link:?} link); Firth's estimate is available with --link logit"
            ).to_lowercase()));
        }
        let (bf, inf_f, okf) = newton(&design, y, link, true);
        if !okf {
            return Err(StatsError::invalid(
                "Firth's penalised fit did not converge",
            ));
        }
        b = bf;
        info = inf_f;
        method = "firth";
    }
    let cov_z = info
        .clone()
        .cholesky()
        .map(|c| c.inverse())
        .ok_or_else(|| {
            StatsError::invalid("the information matrix is singular: the covariates are collinear")
        })?;
    // Back to the original scale: beta = T b, T maps (b0, b_j) -> (b0 - sum b_j m_j/s_j, b_j/s_j).
    let mut t = DMatrix::zeros(p, p);
    t[(0, 0)] = 1.0;
    for j in 1..p {
        t[(j, j)] = 1.0 / scale[j - 1];
        t[(0, j)] = -centre[j - 1] / scale[j - 1];
    }
    let beta = &t * &b;
    let cov = &t * cov_z * t.transpose();
    let mut names = vec!["(Intercept)".to_string()];
    names.extend(cols.iter().map(|(nm, _)| nm.clone()));
    let terms = names
        .iter()
        .enumerate()
        .map(|(j, nm)| Term {
            term: nm.clone(),
            estimate: beta[j],
            std_error: cov[(j, j)].sqrt(),
        })
        .collect();
    let eta = &design * &b;
    let l: f64 = (0..n)
        .map(|i| link.log_likelihood_terms(eta[i], y[i]).0)
        .sum();
    let fitted: Vec<f64> = eta.iter().map(|&e| link.probability(e)).collect();
    Ok(BinomialFit {
        link,
        method,
        terms,
        log_likelihood: l,
        deviance: -2.0 * l,
        hosmer_lemeshow: hosmer_lemeshow(&fitted, y),
        n,
        covariance: cov.iter().copied().collect::<Vec<f64>>(),
    })
}

/// The Hosmer-Lemeshow test with 10 groups (module docs).
pub fn hosmer_lemeshow(fitted: &[f64], y: &[bool]) -> Option<HosmerLemeshow> {
    let n = fitted.len();
    let g = 10;
    if n < g {
        return None;
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| fitted[a].total_cmp(&fitted[b]));
    let (q, r) = (n / g, n % g);
    let mut start = 0;
    let mut c = 0.0;
    for k in 0..g {
        let size = q + usize::from(k < r);
        let idx = &order[start..start + size];
        start += size;
        let o: f64 = idx.iter().filter(|&&i| y[i]).count() as f64;
        let e: f64 = idx.iter().map(|&i| fitted[i]).sum();
        let m = size as f64;
        let v = e * (1.0 - e / m);
        if v > 0.0 {
            c += (o - e) * (o - e) / v;
        }
    }
    let df = g - 2;
    let p = ChiSquared::new(df as f64)
        .map(|d| d.sf(c))
        .unwrap_or(f64::NAN);
    Some(HosmerLemeshow {
        statistic: c,
        df,
        p,
    })
}

impl BinomialFit {
    /// The stimulus at probability `prob` for the covariate values `z`, with its Wald interval.
    pub fn critical_at(&self, prob: f64, z: &[f64], level: f64) -> AtPoint {
        let p = self.terms.len();
        let b: Vec<f64> = self.terms.iter().map(|t| t.estimate).collect();
        let none = AtPoint {
            covariates: z.to_vec(),
            critical: None,
            ci_low: None,
            ci_high: None,
        };
        if z.len() + 2 != p || b[1] <= 0.0 {
            return none;
        }
        let eta = self.link.quantile_eta(prob);
        let shift: f64 = z.iter().zip(&b[2..]).map(|(v, c)| v * c).sum();
        let xp = (eta - b[0] - shift) / b[1];
        let mut grad = vec![-1.0 / b[1], -xp / b[1]];
        grad.extend(z.iter().map(|v| -v / b[1]));
        let mut var = 0.0;
        for i in 0..p {
            for j in 0..p {
                var += grad[i] * self.covariance[i * p + j] * grad[j];
            }
        }
        let zq = Normal::new(0.0, 1.0)
            .expect("the standard normal has valid parameters")
            .inverse_cdf(0.5 + level / 2.0);
        let half = zq * var.sqrt();
        AtPoint {
            covariates: z.to_vec(),
            critical: Some(xp),
            ci_low: Some(xp - half),
            ci_high: Some(xp + half),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn firth_on_a_separated_two_by_two_adds_a_half_to_every_cell() {
        // One binary stimulus, complete separation (3 events at x = 1, 3 non-events at x = 0):
        // no maximum-likelihood estimate. For a saturated 2 x 2 table Firth's estimate is the
        // MLE of the table with 1/2 added to each cell (Firth 1993): slope ln(3.5^2 / 0.5^2) =
        // ln 49, intercept logit(0.5 / 4) = -ln 7.
        let x = [0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
        let y = [false, false, false, true, true, true];
        let f = fit("x", &x, &[], &y, Link::Logit).unwrap();
        assert_eq!(f.method, "firth");
        assert!(
            (f.terms[1].estimate - 49f64.ln()).abs() < 1e-9,
            "{:?}",
            f.terms
        );
        assert!(
            (f.terms[0].estimate + 7f64.ln()).abs() < 1e-9,
            "{:?}",
            f.terms
        );
        // With another link there is no penalised fit: a refusal, not a number.
        assert!(fit("x", &x, &[], &y, Link::Probit).is_err());
    }

    #[test]
    fn at_points_are_every_combination() {
        let names = vec!["v".to_string(), "m".to_string()];
        let p = parse_at(&["v=800,900".into(), "m=1".into()], &names).unwrap();
        assert_eq!(p, vec![vec![800.0, 1.0], vec![900.0, 1.0]]);
        assert!(parse_at(&["q=1".into()], &names).is_err());
        assert!(parse_at(&["v=nan".into()], &names).is_err());
    }
}
