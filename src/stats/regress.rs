//! Regression: polynomial of any degree and multiple linear regression, with or without an
//! intercept, by Householder QR in double-double on centred and scaled columns.
//!
//! Reported: coefficients in the original (uncentred, unscaled) parameterisation with standard
//! errors, t and p; residual SD; R^2 (centred with an intercept, uncentred without, as NIST
//! certifies); adjusted R^2; overall F; residuals and leverages; confidence and prediction
//! intervals at new points; and inverse prediction for one-predictor models, whose interval is
//! found by inverting the confidence band (for a target mean response) and the prediction band
//! (for a single new observation), i.e. the set of x whose band contains the target y.
//! Rank deficiency is an error naming the dependent term, never a silent fit.

use super::dd::Dd;
use super::qr::{self, LeastSquares};
use super::{f_p_value, t_p_value, t_quantile, StatsError};
use serde::Serialize;

mod stream;
pub use stream::{PolynomialSecondPass, PolynomialStream, MAX_GROUPS};

/// One fitted coefficient.
#[derive(Debug, Clone, Serialize)]
pub struct Coefficient {
    /// Term name (`(Intercept)`, `x`, `x^2`, or the column name).
    pub term: String,
    /// Estimate.
    pub estimate: f64,
    /// Standard error (NaN, printed as null, without residual degrees of freedom).
    pub std_error: f64,
    /// t statistic.
    pub t: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// A point estimate with a confidence and a prediction interval.
#[derive(Debug, Clone, Serialize)]
pub struct Prediction {
    /// The predictor values.
    pub x: Vec<f64>,
    /// Fitted mean response.
    pub fit: f64,
    /// Standard error of the fitted mean.
    pub se_fit: f64,
    /// Confidence interval of the mean response.
    pub ci: [f64; 2],
    /// Prediction interval of one new observation.
    pub pi: [f64; 2],
    /// The confidence level.
    pub level: f64,
}

/// The x at which a one-predictor fit reaches a target y, with intervals.
#[derive(Debug, Clone, Serialize)]
pub struct Inverse {
    /// Target response.
    pub y: f64,
    /// The x where the fitted curve equals `y`.
    pub x: f64,
    /// The x for which the confidence band contains y (None when not bounded in the search range).
    pub ci: Option<[f64; 2]>,
    /// The x for which the prediction band contains y (None when not bounded in the search range).
    pub pi: Option<[f64; 2]>,
    /// The confidence level.
    pub level: f64,
    /// How the intervals were found.
    pub method: &'static str,
}

/// How the model columns are built from the predictors.
#[derive(Debug, Clone)]
pub enum Design {
    /// `x, x^2, ..., x^degree` of one predictor.
    Polynomial {
        /// Predictor name.
        name: String,
        /// Predictor values.
        x: Vec<Dd>,
        /// Degree (at least 1).
        degree: usize,
    },
    /// One column per predictor.
    Linear {
        /// Predictor names and values.
        columns: Vec<(String, Vec<Dd>)>,
    },
}

/// Internal description of the basis: z = ((x - centre)/scale)^k or (x_j - centre_j)/scale_j.
#[derive(Debug, Clone)]
enum Basis {
    Polynomial {
        centre: Dd,
        scale: Dd,
        degree: usize,
    },
    Linear {
        centres: Vec<Dd>,
        scales: Vec<Dd>,
    },
}

/// A fitted regression.
#[derive(Debug, Clone, Serialize)]
pub struct Fit {
    /// Coefficients in the original parameterisation.
    pub coefficients: Vec<Coefficient>,
    /// Number of observations.
    pub n: usize,
    /// Residual degrees of freedom.
    pub df_residual: usize,
    /// Residual standard deviation sqrt(SSE / df).
    pub residual_sd: f64,
    /// R^2 (uncentred when there is no intercept).
    pub r_squared: f64,
    /// Adjusted R^2.
    pub adj_r_squared: f64,
    /// Overall F statistic.
    pub f: f64,
    /// p-value of the overall F (`p` in JSON, beside `f`, as every F and p pair is named).
    #[serde(rename = "p")]
    pub f_p: f64,
    /// Regression sum of squares (uncentred without an intercept).
    pub ss_regression: f64,
    /// Residual sum of squares.
    pub ss_residual: f64,
    /// Whether the model has an intercept.
    pub intercept: bool,
    /// Residuals.
    pub residuals: Vec<f64>,
    /// Leverages (diagonal of the hat matrix).
    pub leverages: Vec<f64>,
    /// Coefficient estimates in double-double (for certification).
    #[serde(skip)]
    pub estimates_dd: Vec<Dd>,
    /// Standard errors in double-double.
    #[serde(skip)]
    pub std_errors_dd: Vec<Dd>,
    #[serde(skip)]
    basis: Basis,
    #[serde(skip)]
    ls: LeastSquares,
    #[serde(skip)]
    sigma: f64,
    #[serde(skip)]
    x_range: Option<(f64, f64)>,
}

/// Highest polynomial degree fitted: past about 10 a monomial basis is ill-conditioned even
/// centred and scaled, and 2^64 - 1 asked for an 11.6 GB design matrix.
pub const MAX_POLYNOMIAL_DEGREE: usize = 20;

/// Fits a polynomial of `degree` in one predictor (f64 input).
pub fn polynomial(x: &[f64], y: &[f64], degree: usize, intercept: bool) -> Result<Fit, StatsError> {
    let design = Design::Polynomial {
        name: "x".into(),
        x: x.iter().map(|&v| Dd::from_f64(v)).collect(),
        degree,
    };
    fit(&design, &to_dd(y), intercept)
}

/// Fits a multiple linear regression on named predictor columns (f64 input).
pub fn multiple(
    columns: &[(String, Vec<f64>)],
    y: &[f64],
    intercept: bool,
) -> Result<Fit, StatsError> {
    let design = Design::Linear {
        columns: columns.iter().map(|(n, v)| (n.clone(), to_dd(v))).collect(),
    };
    fit(&design, &to_dd(y), intercept)
}

fn to_dd(v: &[f64]) -> Vec<Dd> {
    v.iter().map(|&x| Dd::from_f64(x)).collect()
}

fn mean_dd(v: &[Dd]) -> Dd {
    let mut s = Dd::ZERO;
    for &x in v {
        s += x;
    }
    s / Dd::from_f64(v.len() as f64)
}

/// Fits a design to double-double responses (the exact-input path).
pub fn fit(design: &Design, y: &[Dd], intercept: bool) -> Result<Fit, StatsError> {
    fit_weighted(design, y, intercept, None)
}

/// Weighted least squares: minimises `sum w_i (y_i - x_i'b)^2` for positive weights (rows of
/// the design and y scaled by sqrt(w) before the QR). R^2 is about the weighted mean, the
/// residuals are `y - fit` (unweighted), the leverages those of the weighted hat matrix and
/// intervals at new points are for a new observation of weight 1 (as statsmodels' WLS).
pub fn fit_weighted(
    design: &Design,
    y: &[Dd],
    intercept: bool,
    weights: Option<&[Dd]>,
) -> Result<Fit, StatsError> {
    let n = y.len();
    let (names, mut columns, basis, x_range) = build(design, n, intercept)?;
    if let Some(w) = weights {
        check_weights(w, n)?;
    }
    if intercept && n > 0 && y.iter().all(|v| *v == y[0]) {
        return Err(StatsError::Constant(format!(
            "the response is constant (every value is {}): a regression has nothing to explain",
            y[0].to_f64()
        )));
    }
    let sqrt_w: Option<Vec<Dd>> = weights.map(|w| w.iter().map(|v| v.sqrt()).collect());
    let y_owned: Vec<Dd>;
    let y = match &sqrt_w {
        Some(sw) => {
            for c in columns.iter_mut() {
                for (v, s) in c.iter_mut().zip(sw) {
                    *v *= *s;
                }
            }
            y_owned = y.iter().zip(sw).map(|(v, s)| *v * *s).collect();
            &y_owned[..]
        }
        None => y,
    };
    let ls = qr::solve(&columns, y, &names)?;
    let sst = total_ss(y, sqrt_w.as_deref(), intercept);
    let residuals = match &sqrt_w {
        Some(sw) => ls
            .residuals
            .iter()
            .zip(sw)
            .map(|(r, s)| (*r / *s).to_f64())
            .collect(),
        None => ls.residuals.iter().map(|r| r.to_f64()).collect(),
    };
    let leverages = (0..n)
        .map(|i| {
            let row: Vec<Dd> = columns.iter().map(|c| c[i]).collect();
            qr::dot(&ls.solve_rt(&row), &ls.solve_rt(&row)).to_f64()
        })
        .collect();
    let mut fit = assemble(Solved {
        names: &names,
        basis,
        intercept,
        ls,
        n,
        sst,
        x_range,
    });
    fit.residuals = residuals;
    fit.leverages = leverages;
    Ok(fit)
}

/// A least-squares solve and what the fit around it needs: the terms, the basis, the number
/// of observations and the total sum of squares (about the mean with an intercept).
struct Solved<'a> {
    names: &'a [String],
    basis: Basis,
    intercept: bool,
    ls: LeastSquares,
    n: usize,
    sst: Dd,
    x_range: Option<(f64, f64)>,
}

/// The fit from a solve: coefficients in the original parameterisation with their standard
/// errors, t and p, R^2 and F; residuals and leverages are left empty for the caller.
fn assemble(solved: Solved<'_>) -> Fit {
    let Solved {
        names,
        basis,
        intercept,
        ls,
        n,
        sst,
        x_range,
    } = solved;
    let p = ls.p;
    // T maps the fitted (centred, scaled) coefficients to the original ones: beta = T g.
    let t = transform(&basis, intercept, p);
    let beta: Vec<Dd> = (0..p)
        .map(|i| (0..p).fold(Dd::ZERO, |s, k| s + t[i * p + k] * ls.coef[k]))
        .collect();
    let df = n - p;
    let sse = ls.sse;
    let sigma2 = if df > 0 {
        sse / Dd::from_f64(df as f64)
    } else {
        Dd::from_f64(f64::NAN)
    };
    let sigma_dd = sigma2.sqrt();
    // Cov(beta) = sigma^2 (T R^-1)(T R^-1)'.
    let mut se = Vec::with_capacity(p);
    for i in 0..p {
        let mut ss = Dd::ZERO;
        for j in 0..p {
            let mut m = Dd::ZERO;
            for k in 0..=j {
                m += t[i * p + k] * ls.r_inv[k * p + j];
            }
            ss += m * m;
        }
        se.push(sigma_dd * ss.sqrt());
    }
    let ssr = sst - sse;
    let r2 = (ssr / sst).to_f64();
    let model_df = p - usize::from(intercept);
    let denom_n = (n - usize::from(intercept)) as f64;
    let adj = if df > 0 {
        (Dd::ONE - (sse / Dd::from_f64(df as f64)) / (sst / Dd::from_f64(denom_n))).to_f64()
    } else {
        f64::NAN
    };
    let f = if df > 0 && model_df > 0 {
        ((ssr / Dd::from_f64(model_df as f64)) / sigma2).to_f64()
    } else {
        f64::NAN
    };
    let coefficients = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let est = beta[i].to_f64();
            let s = se[i].to_f64();
            let tv = est / s;
            Coefficient {
                term: name.clone(),
                estimate: est,
                std_error: s,
                t: tv,
                p: t_p_value(tv, df as f64),
            }
        })
        .collect();
    Fit {
        coefficients,
        n,
        df_residual: df,
        residual_sd: sigma_dd.to_f64(),
        r_squared: r2,
        adj_r_squared: adj,
        f,
        f_p: f_p_value(f, model_df as f64, df as f64),
        ss_regression: ssr.to_f64(),
        ss_residual: sse.to_f64(),
        intercept,
        residuals: Vec::new(),
        leverages: Vec::new(),
        estimates_dd: beta,
        std_errors_dd: se,
        basis,
        sigma: sigma_dd.to_f64(),
        ls,
        x_range,
    }
}

/// Every weight positive and finite, one per observation.
fn check_weights(w: &[Dd], n: usize) -> Result<(), StatsError> {
    if w.len() != n {
        return Err(StatsError::invalid(format!(
            "{} weights for {n} observations",
            w.len()
        )));
    }
    if let Some(i) = w.iter().position(|v| !(v.hi > 0.0 && v.hi.is_finite())) {
        return Err(StatsError::invalid(format!(
            "weight {} of observation {} is not a positive number",
            w[i].to_f64(),
            i + 1
        )));
    }
    Ok(())
}

/// The total sum of squares (about the weighted mean with an intercept, uncentred without);
/// `y` is already scaled by sqrt(w), so the weighted mean is sum(sqrt(w) y sqrt(w)) / sum(w).
fn total_ss(y: &[Dd], sqrt_w: Option<&[Dd]>, intercept: bool) -> Dd {
    match (sqrt_w, intercept) {
        (Some(sw), true) => {
            let sum_w = sw.iter().fold(Dd::ZERO, |a, &v| a + v * v);
            let m = y.iter().zip(sw).fold(Dd::ZERO, |a, (&v, &s)| a + v * s) / sum_w;
            y.iter()
                .zip(sw)
                .fold(Dd::ZERO, |a, (&v, &s)| a + (v - m * s).sqr())
        }
        (None, true) => {
            let m = mean_dd(y);
            y.iter().fold(Dd::ZERO, |s, &v| s + (v - m).sqr())
        }
        (_, false) => y.iter().fold(Dd::ZERO, |s, &v| s + v.sqr()),
    }
}

type Built = (Vec<String>, Vec<Vec<Dd>>, Basis, Option<(f64, f64)>);

fn build(design: &Design, n: usize, intercept: bool) -> Result<Built, StatsError> {
    let mut names = Vec::new();
    let mut columns = Vec::new();
    if intercept {
        names.push("(Intercept)".to_string());
        columns.push(vec![Dd::ONE; n]);
    }
    match design {
        Design::Polynomial { name, x, degree } => {
            check_degree(*degree)?;
            if x.len() != n {
                return Err(StatsError::invalid(format!(
                    "{} x values but {} y values",
                    x.len(),
                    n
                )));
            }
            let centre = if intercept { mean_dd(x) } else { Dd::ZERO };
            let spread = x
                .iter()
                .map(|&v| (v - centre).abs())
                .fold(Dd::ZERO, |a, b| if b.hi > a.hi { b } else { a });
            let scale = if spread.hi > 0.0 { spread } else { Dd::ONE };
            let u: Vec<Dd> = x.iter().map(|&v| (v - centre) / scale).collect();
            let mut pw = vec![Dd::ONE; n];
            for k in 1..=*degree {
                for (pi, &ui) in pw.iter_mut().zip(&u) {
                    *pi *= ui;
                }
                names.push(if k == 1 {
                    name.clone()
                } else {
                    format!("{name}^{k}")
                });
                columns.push(pw.clone());
            }
            let lo = x.iter().map(|v| v.to_f64()).fold(f64::INFINITY, f64::min);
            let hi = x
                .iter()
                .map(|v| v.to_f64())
                .fold(f64::NEG_INFINITY, f64::max);
            Ok((
                names,
                columns,
                Basis::Polynomial {
                    centre,
                    scale,
                    degree: *degree,
                },
                Some((lo, hi)),
            ))
        }
        Design::Linear { columns: preds } => {
            if preds.is_empty() && !intercept {
                return Err(StatsError::invalid("a model needs at least one term"));
            }
            let mut centres = Vec::new();
            let mut scales = Vec::new();
            for (name, x) in preds {
                if x.len() != n {
                    return Err(StatsError::invalid(format!(
                        "predictor '{name}' has {} values but y has {n}",
                        x.len()
                    )));
                }
                let c = if intercept { mean_dd(x) } else { Dd::ZERO };
                let ss = x.iter().fold(Dd::ZERO, |s, &v| s + (v - c).sqr());
                let rms = (ss / Dd::from_f64(n.max(1) as f64)).sqrt();
                let s = if rms.hi > 0.0 { rms } else { Dd::ONE };
                names.push(name.clone());
                columns.push(x.iter().map(|&v| (v - c) / s).collect());
                centres.push(c);
                scales.push(s);
            }
            let range = if preds.len() == 1 {
                let x = &preds[0].1;
                let lo = x.iter().map(|v| v.to_f64()).fold(f64::INFINITY, f64::min);
                let hi = x
                    .iter()
                    .map(|v| v.to_f64())
                    .fold(f64::NEG_INFINITY, f64::max);
                Some((lo, hi))
            } else {
                None
            };
            Ok((names, columns, Basis::Linear { centres, scales }, range))
        }
    }
}

/// A polynomial degree from 1 to [`MAX_POLYNOMIAL_DEGREE`].
fn check_degree(degree: usize) -> Result<(), StatsError> {
    if degree == 0 {
        return Err(StatsError::invalid("polynomial degree must be at least 1"));
    }
    if degree > MAX_POLYNOMIAL_DEGREE {
        return Err(StatsError::invalid(format!(
            "polynomial degree {degree}: expected at most {MAX_POLYNOMIAL_DEGREE}"
        )));
    }
    Ok(())
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Row-major p x p matrix T with beta = T g.
fn transform(basis: &Basis, intercept: bool, p: usize) -> Vec<Dd> {
    let mut t = vec![Dd::ZERO; p * p];
    let off = usize::from(intercept);
    match basis {
        Basis::Polynomial {
            centre,
            scale,
            degree,
        } => {
            // Column k of the fit is u^k with u = (x - c)/s (k from 1 - off... degree).
            // u^k = s^-k sum_j C(k, j) x^j (-c)^(k-j). Row index of x^j is j - 1 + off.
            let first = 1 - off;
            for k in first..=*degree {
                let col = k - first;
                let sk = pow(*scale, k);
                for j in first..=k {
                    let row = j - first;
                    let coef = Dd::from_f64(binomial(k, j)) * pow(-*centre, k - j) / sk;
                    t[row * p + col] = coef;
                }
            }
        }
        Basis::Linear { centres, scales } => {
            if intercept {
                t[0] = Dd::ONE;
            }
            for (j, (c, s)) in centres.iter().zip(scales).enumerate() {
                let idx = j + off;
                t[idx * p + idx] = Dd::ONE / *s;
                if intercept {
                    t[idx] = -*c / *s;
                }
            }
        }
    }
    t
}

fn pow(x: Dd, k: usize) -> Dd {
    (0..k).fold(Dd::ONE, |a, _| a * x)
}

impl Fit {
    /// The model row (in the fitted basis) at predictor values `x`.
    fn row(&self, x: &[f64]) -> Result<Vec<Dd>, StatsError> {
        let mut z = Vec::with_capacity(self.ls.p);
        if self.intercept {
            z.push(Dd::ONE);
        }
        match &self.basis {
            Basis::Polynomial {
                centre,
                scale,
                degree,
            } => {
                if x.len() != 1 {
                    return Err(StatsError::invalid(format!(
                        "a polynomial fit takes one x value, got {}",
                        x.len()
                    )));
                }
                let u = (Dd::from_f64(x[0]) - *centre) / *scale;
                let mut pw = Dd::ONE;
                for _ in 0..*degree {
                    pw *= u;
                    z.push(pw);
                }
            }
            Basis::Linear { centres, scales } => {
                if x.len() != centres.len() {
                    return Err(StatsError::invalid(format!(
                        "the model has {} predictors, got {} values",
                        centres.len(),
                        x.len()
                    )));
                }
                for ((&v, c), s) in x.iter().zip(centres).zip(scales) {
                    z.push((Dd::from_f64(v) - *c) / *s);
                }
            }
        }
        Ok(z)
    }

    /// Fitted value and its standard error at `x` (one value per predictor).
    fn fit_and_se(&self, x: &[f64]) -> Result<(f64, f64), StatsError> {
        let z = self.row(x)?;
        let fit = qr::dot(&z, &self.ls.coef).to_f64();
        let w = self.ls.solve_rt(&z);
        let se = self.sigma * qr::norm(&w).to_f64();
        Ok((fit, se))
    }

    /// Prediction with CI and PI at the predictor values `x` (one per predictor).
    pub fn predict_point(&self, x: &[f64], level: f64) -> Result<Prediction, StatsError> {
        let t = t_quantile(level, self.df_residual as f64)?;
        let (fit, se) = self.fit_and_se(x)?;
        let sp = (self.sigma * self.sigma + se * se).sqrt();
        Ok(Prediction {
            x: x.to_vec(),
            fit,
            se_fit: se,
            ci: [fit - t * se, fit + t * se],
            pi: [fit - t * sp, fit + t * sp],
            level,
        })
    }

    /// Prediction with CI and PI at `x0` for a one-predictor model.
    pub fn predict(&self, x0: f64, level: f64) -> Result<Prediction, StatsError> {
        self.predict_point(&[x0], level)
    }

    /// The fitted mean response at `x` (no interval).
    pub fn value(&self, x: &[f64]) -> Result<f64, StatsError> {
        Ok(qr::dot(&self.row(x)?, &self.ls.coef).to_f64())
    }

    /// Inverse prediction for a one-predictor model: the x (within the data range widened by one
    /// range on each side) where the fit equals `y0`, with the x-intervals where the confidence
    /// and the prediction bands at `level` contain `y0`.
    pub fn inverse(&self, y0: f64, level: f64) -> Result<Inverse, StatsError> {
        let (lo, hi) = self.x_range.ok_or_else(|| {
            StatsError::invalid("inverse prediction needs a model with one predictor")
        })?;
        let t = t_quantile(level, self.df_residual as f64)?;
        let width = (hi - lo).max(f64::MIN_POSITIVE);
        let (a, b) = (lo - width, hi + width);
        let g = |x: f64| self.value(&[x]).map(|v| v - y0);
        let grid = 4000;
        let step = (b - a) / grid as f64;
        let mut roots = Vec::new();
        let mut x_prev = a;
        let mut g_prev = g(a)?;
        for i in 1..=grid {
            let x = a + step * i as f64;
            let gx = g(x)?;
            if g_prev == 0.0 {
                roots.push(x_prev);
            } else if g_prev * gx < 0.0 {
                roots.push(bisect(&g, x_prev, x)?);
            }
            x_prev = x;
            g_prev = gx;
        }
        let inside: Vec<f64> = roots
            .iter()
            .copied()
            .filter(|&r| r >= lo && r <= hi)
            .collect();
        let x = match (roots.len(), inside.len()) {
            (0, _) => {
                return Err(StatsError::Domain(format!(
                    "the fitted curve does not reach y = {y0} for x in [{a}, {b}]"
                )))
            }
            (1, _) => roots[0],
            (_, 1) => inside[0],
            _ => {
                return Err(StatsError::Domain(format!(
                    "the fitted curve reaches y = {y0} at several x ({}): inverse prediction is ambiguous",
                    roots
                        .iter()
                        .map(|r| format!("{r:.6}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )))
            }
        };
        let band = |x: f64, pred: bool| -> Result<f64, StatsError> {
            let (f, se) = self.fit_and_se(&[x])?;
            let s = if pred {
                (self.sigma * self.sigma + se * se).sqrt()
            } else {
                se
            };
            Ok((f - y0).abs() - t * s)
        };
        let ci = self.band_interval(x, a, b, step, |v| band(v, false))?;
        let pi = self.band_interval(x, a, b, step, |v| band(v, true))?;
        Ok(Inverse {
            y: y0,
            x,
            ci,
            pi,
            level,
            method: "inverted confidence and prediction bands: all x whose band contains y",
        })
    }

    /// Walks out from `x` both ways until `h` turns positive (leaves the band); None if it never
    /// does within [a, b].
    fn band_interval(
        &self,
        x: f64,
        a: f64,
        b: f64,
        step: f64,
        h: impl Fn(f64) -> Result<f64, StatsError>,
    ) -> Result<Option<[f64; 2]>, StatsError> {
        let mut ends = [0.0; 2];
        for (side, dir) in [(0usize, -1.0f64), (1, 1.0)] {
            let mut inner = x;
            let mut found = None;
            loop {
                let outer = inner + dir * step;
                if outer < a || outer > b {
                    break;
                }
                if h(outer)? > 0.0 {
                    found = Some(bisect(&h, inner, outer)?);
                    break;
                }
                inner = outer;
            }
            match found {
                Some(e) => ends[side] = e,
                None => return Ok(None),
            }
        }
        Ok(Some(ends))
    }
}

fn bisect(
    g: &impl Fn(f64) -> Result<f64, StatsError>,
    mut a: f64,
    mut b: f64,
) -> Result<f64, StatsError> {
    let mut ga = g(a)?;
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m <= a.min(b) || m >= a.max(b) {
            break;
        }
        let gm = g(m)?;
        if gm == 0.0 {
            return Ok(m);
        }
        if (gm < 0.0) == (ga < 0.0) {
            a = m;
            ga = gm;
        } else {
            b = m;
        }
    }
    Ok(0.5 * (a + b))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 7 of the paper: v (m/s) and ricochet angle eta (deg).
    const V: [f64; 5] = [652.0, 743.0, 858.0, 922.0, 1022.0];
    const ETA: [f64; 5] = [40.0, 45.0, 50.0, 55.0, 66.0];

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    #[test]
    fn table7_quadratic_matches_exact_rational_values() {
        // Expected values: exact rational computation quoted in issue 3.
        let fit = polynomial(&V, &ETA, 2, true).unwrap();
        let b: Vec<f64> = fit.coefficients.iter().map(|c| c.estimate).collect();
        assert!(close(b[0], 76.20457826898486, 1e-13), "{b:?}");
        assert!(close(b[1], -0.13257775269800512, 1e-13), "{b:?}");
        assert!(close(b[2], 1.195730841555657e-4, 1e-13), "{b:?}");
        assert!(close(fit.r_squared, 0.9930179165835569, 1e-14));
        // PI at 800 m/s: issue 3 quotes [40.531582135034526, 52.80671780527544]; a 30-digit
        // recomputation (exact rational fit, closed-form 2-df t quantile) gives
        // [40.53158213501398621, 52.80671780527165187], which differs from the figures
        // in the 13th digit.
        let p = fit.predict(800.0, 0.95).unwrap();
        assert!(close(p.pi[0], 40.531582135034526, 1e-11), "{:?}", p.pi);
        assert!(close(p.pi[1], 52.80671780527544, 1e-11), "{:?}", p.pi);
        assert!(close(p.pi[0], 40.531_582_135_013_986, 1e-14), "{:?}", p.pi);
        assert!(close(p.pi[1], 52.806_717_805_271_65, 1e-14), "{:?}", p.pi);
        assert_eq!(fit.df_residual, 2);
    }

    #[test]
    fn paper_equation_is_not_the_fit() {
        // The paper prints eta = 65.3 - 0.1 v + 0.02 v^2: at 652 m/s that is 8482 degrees,
        // while the least-squares quadratic gives about 41.
        let fit = polynomial(&V, &ETA, 2, true).unwrap();
        let paper = 65.3 - 0.1 * 652.0 + 0.02 * 652.0 * 652.0;
        assert!(paper > 8000.0);
        assert!((fit.value(&[652.0]).unwrap() - 40.0).abs() < 3.0);
    }

    #[test]
    fn inverse_prediction_recovers_the_forward_value() {
        let fit = polynomial(&V, &ETA, 2, true).unwrap();
        let y = fit.value(&[900.0]).unwrap();
        let inv = fit.inverse(y, 0.95).unwrap();
        assert!((inv.x - 900.0).abs() < 1e-6, "{inv:?}");
        let ci = inv.ci.unwrap();
        let pi = inv.pi.unwrap();
        assert!(pi[0] < ci[0] && ci[0] < 900.0 && 900.0 < ci[1] && ci[1] < pi[1]);
        // At the CI end the upper/lower confidence limit equals the target.
        let at = fit.predict(ci[1], 0.95).unwrap();
        assert!((at.ci[0] - y).abs() < 1e-6 || (at.ci[1] - y).abs() < 1e-6);
    }

    #[test]
    fn straight_line_without_intercept() {
        // y = 2x exactly: slope 2, zero residual.
        let fit = polynomial(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0], 1, false).unwrap();
        assert_eq!(fit.coefficients.len(), 1);
        assert!((fit.coefficients[0].estimate - 2.0).abs() < 1e-15);
        assert!(fit.residual_sd < 1e-15);
    }

    #[test]
    fn duplicated_predictor_is_rank_deficient() {
        let cols = vec![
            ("a".to_string(), vec![1.0, 2.0, 3.0, 5.0]),
            ("b".to_string(), vec![2.0, 4.0, 6.0, 10.0]),
        ];
        let e = multiple(&cols, &[1.0, 2.0, 2.0, 4.0], true).unwrap_err();
        assert!(
            matches!(e, StatsError::RankDeficient { ref term, .. } if term == "b"),
            "{e}"
        );
    }

    #[test]
    fn leverages_sum_to_the_number_of_parameters() {
        let fit = polynomial(&V, &ETA, 2, true).unwrap();
        let s: f64 = fit.leverages.iter().sum();
        assert!((s - 3.0).abs() < 1e-12);
    }
}
