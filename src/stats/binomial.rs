//! Binary-response regression with covariates: `P(event) = F(b0 + b1 x + c'z)` for the
//! stimulus x (obliquity) and covariates z (velocity above all), with the logit, probit or
//! complementary log-log link; deviance and the Hosmer-Lemeshow test; Firth's penalised
//! estimate when the data are separated; and the critical stimulus `x_p(z)` as a function of
//! the covariates with its profile-likelihood interval.
//!
//! Method. Newton-Raphson on the log-likelihood with the observed information and step halving,
//! on centred and scaled columns (then transformed back); standard errors from the inverse
//! information. Separation shows as a fit whose standardized slopes run off (over 25), that fits
//! every shot perfectly or that does not converge; the fit is then Firth's (1993) penalised
//! likelihood `l + 1/2 ln det I(b)` (the Jeffreys-prior penalty, `I = X'WX` the Fisher
//! information, `w = f^2 / (F (1 - F))`), maximised by Fisher scoring on the modified score
//! `U*_j = sum_i x_ij (dl_i/deta + h_i (w_i'/w_i) / 2)`, `h_i = w_i x_i' I^-1 x_i`, with step
//! halving on the penalised likelihood; its standard errors come from `I^-1`. With the logit link
//! this is Firth's bias-reduced estimate (Heinze & Schemper 2002, R's logistf); with probit and
//! cloglog it is the Jeffreys-penalised estimate, finite under separation for these links
//! (Kosmidis & Firth 2021, Biometrika 108). It is not the bias-reducing adjusted score of
//! Kosmidis & Firth (2009) for those links: that score is not the gradient of any function when
//! the link is not canonical, so it has no penalised likelihood to profile, and the intervals
//! here are profile intervals.
//!
//! Intervals are profile (likelihood-ratio) intervals, of the penalised likelihood under Firth
//! (as logistf's): for a coefficient `{t : 2 (l_max - max_{b_j = t} l) <= chi2_1(level)}`; for the
//! critical stimulus at covariates z the curve is forced through `(x, p)`, i.e. `b0 + b1 x + c'z =
//! F^-1(p)`, the objective maximised over the other coefficients, and the interval is every x
//! whose likelihood-ratio statistic stays below the chi-squared bound (Fieller-type: it need not
//! be symmetric, and an end is open (null) when the statistic never crosses the bound). The Wald
//! (delta-method) interval `x_p +- z se`, `se^2 = g' Cov g`, `g = -(1, x_p, z) / b1`, is kept as
//! [`BinomialFit::wald_critical_at`]. Hosmer-Lemeshow: the observations sorted by fitted
//! probability are split into 10 groups of as equal size as possible (numpy's array_split), `C =
//! sum (O - E)^2 / (E (1 - E/n_g))` on 8 df.

mod profile;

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
    /// Lower end of its 95 % profile interval (null when open).
    pub ci_low: Option<f64>,
    /// Upper end of its 95 % profile interval (null when open).
    pub ci_high: Option<f64>,
    /// Why an end is null (open within the search's limit, or not found); absent otherwise.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub ci_notes: Vec<String>,
}

/// Confidence level of the coefficients' intervals.
pub const LEVEL: f64 = 0.95;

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
    /// `profile likelihood`, or `profile penalised likelihood` under Firth.
    pub ci_method: &'static str,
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
    /// The data and the maximum, for the profile intervals.
    #[serde(skip)]
    profile: profile::Profile,
}

/// The critical stimulus at one covariate setting.
#[derive(Debug, Clone, Serialize)]
pub struct AtPoint {
    /// The covariate values.
    pub covariates: Vec<f64>,
    /// `x_p` there (null when the stimulus slope is not positive).
    pub critical: Option<f64>,
    /// Lower bound (null when open).
    pub ci_low: Option<f64>,
    /// Upper bound (null when open).
    pub ci_high: Option<f64>,
    /// Why a bound is null (open within the search's limit, or not found).
    pub ci_notes: Vec<String>,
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

/// What a fit maximises: the log-likelihood, or Firth's penalised likelihood
/// `l + 1/2 ln det I(b)` (the Jeffreys-prior penalty, `I` the Fisher information).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Objective {
    Likelihood,
    Firth,
}

/// One fit's data on the centred and scaled columns: the design (first column ones), the
/// outcomes, the link and the objective.
#[derive(Debug, Clone)]
struct Problem {
    x: DMatrix<f64>,
    y: Vec<bool>,
    link: Link,
    objective: Objective,
}

/// The objective, its gradient and the information (observed for the likelihood, Fisher for
/// the penalised likelihood) at `beta`; `None` when the Fisher information is singular.
type Evaluation = (f64, DVector<f64>, DMatrix<f64>);

/// `(w, w'/w)` of one observation: the Fisher weight `w = f^2 / (F (1 - F))` of the linear
/// predictor (f = dF/deta) and its logarithmic derivative in eta, written so that neither
/// overflows in the tails.
fn fisher_weight(link: Link, eta: f64) -> (f64, f64) {
    match link {
        Link::Logit => {
            let mu = link.probability(eta);
            (mu * (1.0 - mu), 1.0 - 2.0 * mu)
        }
        Link::Probit => {
            // m1 = phi/Phi(eta), m2 = phi/Phi(-eta) (the scores of an event and a non-event):
            // w = m1 m2 and d ln w / d eta = -2 eta - m1 + m2.
            let m1 = link.log_likelihood_terms(eta, true).1;
            let m2 = -link.log_likelihood_terms(eta, false).1;
            (m1 * m2, -2.0 * eta - m1 + m2)
        }
        Link::Cloglog => {
            // u = e^eta: w = u^2 / expm1(u), d ln w / d eta = 2 - u / (1 - e^-u).
            let u = eta.exp();
            if u < 1e-300 {
                return (u, 1.0);
            }
            (u * u / u.exp_m1(), 2.0 - u / -(-u).exp_m1())
        }
    }
}

impl Problem {
    /// The objective, gradient and information at `beta` (module docs).
    fn evaluate(&self, beta: &DVector<f64>) -> Option<Evaluation> {
        let (n, p) = self.x.shape();
        let eta = &self.x * beta;
        let mut l = 0.0;
        let mut d1 = vec![0.0; n];
        let mut weight = vec![0.0; n];
        for i in 0..n {
            let (li, g, h) = self.link.log_likelihood_terms(eta[i], self.y[i]);
            l += li;
            d1[i] = g;
            weight[i] = match self.objective {
                Objective::Likelihood => -h,
                Objective::Firth => fisher_weight(self.link, eta[i]).0,
            };
        }
        let info = self.weighted_cross_product(&weight);
        if self.objective == Objective::Likelihood {
            let g = self.x.tr_mul(&DVector::from_vec(d1));
            return Some((l, g, info));
        }
        // Firth: U*_j = sum_i x_ij (d1_i + h_i r_i / 2), h_i = w_i x_i' I^-1 x_i, r = w'/w.
        let chol = info.clone().cholesky()?;
        let logdet = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
        let inv = chol.inverse();
        let mut adjusted = d1;
        for (i, a) in adjusted.iter_mut().enumerate() {
            let mut q = 0.0;
            for j in 0..p {
                for k in 0..p {
                    q += self.x[(i, j)] * inv[(j, k)] * self.x[(i, k)];
                }
            }
            let (w, r) = fisher_weight(self.link, eta[i]);
            *a += 0.5 * w * q * r;
        }
        let g = self.x.tr_mul(&DVector::from_vec(adjusted));
        Some((l + 0.5 * logdet, g, info))
    }

    /// `X' diag(w) X`.
    fn weighted_cross_product(&self, w: &[f64]) -> DMatrix<f64> {
        let (n, p) = self.x.shape();
        let mut m = DMatrix::zeros(p, p);
        for j in 0..p {
            for k in 0..=j {
                let s: f64 = (0..n).map(|i| w[i] * self.x[(i, j)] * self.x[(i, k)]).sum();
                m[(j, k)] = s;
                m[(k, j)] = s;
            }
        }
        m
    }

    /// The unpenalised log-likelihood at `beta`.
    fn log_likelihood(&self, beta: &DVector<f64>) -> f64 {
        let eta = &self.x * beta;
        (0..self.x.nrows())
            .map(|i| self.link.log_likelihood_terms(eta[i], self.y[i]).0)
            .sum()
    }
}

/// The coefficients `b = offset + basis theta`: the whole space, or those meeting one linear
/// constraint `r' b = t` (solved for the coefficient with the largest `|r_k|`).
struct Subspace {
    offset: DVector<f64>,
    basis: DMatrix<f64>,
    /// The coefficient solved for (None: the whole space).
    pivot: Option<usize>,
}

impl Subspace {
    /// Every coefficient free.
    fn whole(p: usize) -> Self {
        Self {
            offset: DVector::zeros(p),
            basis: DMatrix::identity(p, p),
            pivot: None,
        }
    }

    /// The coefficients with `r' b = t`.
    fn constraint(r: &DVector<f64>, t: f64) -> Self {
        let p = r.len();
        let k = r.iamax();
        let mut offset = DVector::zeros(p);
        offset[k] = t / r[k];
        let mut basis = DMatrix::zeros(p, p - 1);
        for (c, j) in (0..p).filter(|&j| j != k).enumerate() {
            basis[(j, c)] = 1.0;
            basis[(k, c)] = -r[j] / r[k];
        }
        Self {
            offset,
            basis,
            pivot: Some(k),
        }
    }

    /// The free coordinates of `b` (its components other than the pivot).
    fn coordinates(&self, b: &DVector<f64>) -> DVector<f64> {
        match self.pivot {
            None => b.clone(),
            Some(k) => b.clone().remove_row(k),
        }
    }

    fn point(&self, theta: &DVector<f64>) -> DVector<f64> {
        &self.offset + &self.basis * theta
    }
}

/// The maximum of an objective over a subspace.
struct Maximum {
    beta: DVector<f64>,
    value: f64,
    info: DMatrix<f64>,
    converged: bool,
}

/// The Hessian of the penalised likelihood in the free coordinates at `beta`: central
/// differences of its analytic gradient (the penalty's second derivatives are not written out),
/// symmetrised; None when the objective is not defined at a neighbour.
fn penalised_hessian(pr: &Problem, s: &Subspace, theta: &DVector<f64>) -> Option<DMatrix<f64>> {
    let q = theta.len();
    let mut h = DMatrix::zeros(q, q);
    for k in 0..q {
        let step = 1e-5 * (1.0 + theta[k].abs());
        let mut up = theta.clone();
        up[k] += step;
        let mut down = theta.clone();
        down[k] -= step;
        let gu = s.basis.tr_mul(&pr.evaluate(&s.point(&up))?.1);
        let gd = s.basis.tr_mul(&pr.evaluate(&s.point(&down))?.1);
        h.set_column(k, &((gu - gd) / (2.0 * step)));
    }
    Some((&h + h.transpose()) * 0.5)
}

/// The ascent steps to try from `theta`, best first: Newton's on the penalised likelihood's
/// Hessian when it is negative definite (Firth), then the scoring step `(B'IB)^-1 B'g`
/// (Newton's itself for the likelihood, whose information is the observed one).
fn ascent_steps(
    pr: &Problem,
    s: &Subspace,
    theta: &DVector<f64>,
    g: &DVector<f64>,
    info: &DMatrix<f64>,
) -> Vec<DVector<f64>> {
    let gt = s.basis.tr_mul(g);
    let mut steps = Vec::new();
    if pr.objective == Objective::Firth {
        let newton = penalised_hessian(pr, s, theta)
            .and_then(|h| (-h).cholesky())
            .map(|c| c.solve(&gt));
        steps.extend(newton);
    }
    let it = s.basis.tr_mul(info) * &s.basis;
    steps.extend(it.cholesky().map(|c| c.solve(&gt)));
    steps
}

/// Safeguarded Newton on the subspace's free coordinates from `theta` ([`ascent_steps`]), each
/// step halved until the objective does not fall; converged when the gradient (free
/// coordinates) is below `1e-8 (1 + |objective|)`, never on a small step alone (a flat ridge
/// gives small steps far from the maximum).
fn maximise(pr: &Problem, s: &Subspace, mut theta: DVector<f64>) -> Maximum {
    let mut beta = s.point(&theta);
    let Some((mut l, mut g, mut info)) = pr.evaluate(&beta) else {
        let p = beta.len();
        return Maximum {
            beta,
            value: f64::NEG_INFINITY,
            info: DMatrix::zeros(p, p),
            converged: false,
        };
    };
    let small =
        |g: &DVector<f64>, l: f64, tol: f64| s.basis.tr_mul(g).norm() < tol * (1.0 + l.abs());
    for _ in 0..500 {
        if small(&g, l, 1e-12) {
            break;
        }
        let mut improved = false;
        'steps: for step in ascent_steps(pr, s, &theta, &g, &info) {
            let mut t = 1.0;
            for _ in 0..40 {
                let cand_theta = &theta + &step * t;
                let cand = s.point(&cand_theta);
                if let Some((lc, gc, ic)) = pr.evaluate(&cand) {
                    if lc.is_finite() && lc >= l - 1e-12 * l.abs().max(1.0) {
                        let stalled =
                            (lc - l).abs() <= 1e-13 * l.abs().max(1.0) && step.norm() * t < 1e-10;
                        (theta, beta, l, g, info) = (cand_theta, cand, lc, gc, ic);
                        improved = !stalled;
                        break 'steps;
                    }
                }
                t *= 0.5;
            }
        }
        if !improved {
            break;
        }
    }
    let converged = small(&g, l, 1e-8);
    Maximum {
        beta,
        value: l,
        info,
        converged,
    }
}

/// The highest of the penalised likelihood's local maxima found from zero and from the first
/// maximum scaled by 1/2, 3/2, 2 and 3: along the separating direction the penalised likelihood
/// can have two maxima (cloglog), and Newton from zero stops at the nearer one.
fn firth_maximum(pr: &Problem) -> Maximum {
    let whole = Subspace::whole(pr.x.ncols());
    let first = maximise(pr, &whole, DVector::zeros(pr.x.ncols()));
    let starts: Vec<DVector<f64>> = [0.5, 1.5, 2.0, 3.0]
        .iter()
        .map(|f| &first.beta * *f)
        .collect();
    let floor = first.value;
    starts
        .into_iter()
        .map(|start| maximise(pr, &whole, start))
        .filter(|m| m.converged && m.value > floor)
        .fold(first, |a, b| if b.value > a.value { b } else { a })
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
    let mut problem = Problem {
        x: design,
        y: y.to_vec(),
        link,
        objective: Objective::Likelihood,
    };
    let mut best = maximise(&problem, &Subspace::whole(p), DVector::zeros(p));
    // Separation: the fit runs off (a standardized slope over 25 moves P from 1/2 to within
    // 1e-10 of 0 or 1 inside 1/25 of a standard deviation), or fits every shot perfectly.
    let slope_max = best.beta.rows(1, p - 1).amax();
    let mut method = "maximum likelihood";
    if !best.converged || slope_max > 25.0 || best.value > -1e-6 * n as f64 {
        problem.objective = Objective::Firth;
        best = firth_maximum(&problem);
        if !best.converged {
            return Err(StatsError::invalid(
                "Firth's penalised fit did not converge",
            ));
        }
        method = "firth";
    }
    let cov_z = best
        .info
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
    let beta = &t * &best.beta;
    let cov = &t * cov_z * t.transpose();
    let mut names = vec!["(Intercept)".to_string()];
    names.extend(cols.iter().map(|(nm, _)| nm.clone()));
    let l = problem.log_likelihood(&best.beta);
    let eta = &problem.x * &best.beta;
    let fitted: Vec<f64> = eta.iter().map(|&e| link.probability(e)).collect();
    let mut out = BinomialFit {
        link,
        method,
        ci_method: match problem.objective {
            Objective::Likelihood => "profile likelihood",
            Objective::Firth => "profile penalised likelihood",
        },
        terms: Vec::new(),
        log_likelihood: l,
        deviance: -2.0 * l,
        hosmer_lemeshow: hosmer_lemeshow(&fitted, y),
        n,
        covariance: cov.iter().copied().collect::<Vec<f64>>(),
        profile: profile::Profile {
            problem,
            transform: t,
            estimate: best.beta,
            maximum: best.value,
        },
    };
    out.terms = names
        .iter()
        .enumerate()
        .map(|(j, nm)| {
            let std_error = cov[(j, j)].sqrt();
            let (low, high) = out.profile.term_interval(j, beta[j], std_error, LEVEL);
            Term {
                term: nm.clone(),
                estimate: beta[j],
                std_error,
                ci_low: low.value(),
                ci_high: high.value(),
                ci_notes: notes(low, high),
            }
        })
        .collect();
    Ok(out)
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
    /// The stimulus at probability `prob` for the covariate values `z`, with its profile
    /// interval (module docs).
    pub fn critical_at(&self, prob: f64, z: &[f64], level: f64) -> AtPoint {
        let mut a = self.wald_critical_at(prob, z, level);
        if let Some(xp) = a.critical {
            let step = 0.05 * self.profile.stimulus_scale();
            let eta = self.link.quantile_eta(prob);
            let (low, high) = self.profile.critical_interval(eta, z, xp, step, level);
            (a.ci_low, a.ci_high, a.ci_notes) = (low.value(), high.value(), notes(low, high));
        }
        a
    }

    /// The stimulus at probability `prob` for the covariate values `z`, with its Wald
    /// (delta-method) interval.
    pub fn wald_critical_at(&self, prob: f64, z: &[f64], level: f64) -> AtPoint {
        let p = self.terms.len();
        let b: Vec<f64> = self.terms.iter().map(|t| t.estimate).collect();
        let none = AtPoint {
            covariates: z.to_vec(),
            critical: None,
            ci_low: None,
            ci_high: None,
            ci_notes: Vec::new(),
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
            ci_notes: Vec::new(),
        }
    }
}

/// The notes of a profile interval's two ends (module docs).
fn notes(low: profile::End, high: profile::End) -> Vec<String> {
    [low.note("lower"), high.note("upper")]
        .into_iter()
        .flatten()
        .collect()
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
        // The other links get the Jeffreys-penalised fit (finite, the intervals profile ones).
        for link in [Link::Probit, Link::Cloglog] {
            let f = fit("x", &x, &[], &y, link).unwrap();
            assert_eq!(f.method, "firth");
            assert_eq!(f.ci_method, "profile penalised likelihood");
            assert!(f.terms[1].estimate.is_finite() && f.terms[1].estimate > 0.0);
        }
    }

    #[test]
    fn the_firth_score_is_the_gradient_of_the_penalised_likelihood() {
        // The modified score U* (w'/w of each link, derived in fisher_weight) against central
        // differences of l + 1/2 ln det I: agreement to 1e-6 checks the derivation.
        let x = DMatrix::from_row_slice(
            6,
            3,
            &[
                1.0, -1.2, 0.3, 1.0, -0.4, -1.1, 1.0, 0.1, 0.8, 1.0, 0.7, -0.2, 1.0, 1.5, 1.3, 1.0,
                -0.9, 0.5,
            ],
        );
        let y = vec![false, true, false, true, true, false];
        let beta = DVector::from_vec(vec![0.3, 1.7, -0.6]);
        for link in [Link::Logit, Link::Probit, Link::Cloglog] {
            let pr = Problem {
                x: x.clone(),
                y: y.clone(),
                link,
                objective: Objective::Firth,
            };
            let (_, g, _) = pr.evaluate(&beta).unwrap();
            for j in 0..3 {
                let h = 1e-5;
                let mut up = beta.clone();
                up[j] += h;
                let mut down = beta.clone();
                down[j] -= h;
                let numeric =
                    (pr.evaluate(&up).unwrap().0 - pr.evaluate(&down).unwrap().0) / (2.0 * h);
                assert!(
                    (numeric - g[j]).abs() <= 1e-6 * (1.0 + g[j].abs()),
                    "{link:?} {j}: {numeric} vs {}",
                    g[j]
                );
            }
        }
    }

    #[test]
    fn the_profile_bounds_solve_the_likelihood_ratio_equation() {
        // Overlapping outcomes: at each bound of x_50(v = 2) the curve forced through (bound,
        // 1/2) loses exactly chi2_1(0.95)/2 of log-likelihood, and the interval holds the
        // estimate; with 40 shots the Fieller-type interval is near the Wald one.
        let x: Vec<f64> = (0..40).map(|i| f64::from(i % 10)).collect();
        let v: Vec<f64> = (0..40).map(|i| f64::from(i / 10)).collect();
        let y: Vec<bool> = (0..40).map(|i| (i * 7 + i / 10) % 10 < i % 10).collect();
        let f = fit("x", &x, &[("v".into(), v)], &y, Link::Logit).unwrap();
        assert_eq!(f.method, "maximum likelihood");
        let a = f.critical_at(0.5, &[2.0], 0.95);
        let w = f.wald_critical_at(0.5, &[2.0], 0.95);
        let (xp, lo, hi) = (a.critical.unwrap(), a.ci_low.unwrap(), a.ci_high.unwrap());
        assert!(lo < xp && xp < hi, "{lo} {xp} {hi}");
        let half = (w.ci_high.unwrap() - w.ci_low.unwrap()) / 2.0;
        assert!(((hi - lo) / 2.0 - half).abs() < 0.25 * half, "{a:?} {w:?}");
        let crit = 3.841_458_820_694_124;
        for bound in [lo, hi] {
            let u = DVector::from_vec(vec![1.0, bound, 2.0]);
            let lr = 2.0 * (f.profile.maximum - f.profile.constrained(&u, 0.0));
            assert!((lr - crit).abs() < 1e-8, "{lr}");
        }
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
