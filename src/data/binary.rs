//! Binary-outcome (ricochet / no ricochet) maximum-likelihood fits of P(event) against a
//! stimulus (obliquity), with quantiles and profile-likelihood confidence intervals, and an
//! honest answer when the data are separated and no estimate exists.
//!
//! Model: `P(event | x) = F(b0 + b1 x)`, F the logistic or the standard normal CDF. The fit is
//! Newton-Raphson on the log-likelihood with step halving, on the centred and scaled stimulus
//! `z = (x - mean) / sd` (then transformed back); standard errors come from the observed
//! information at the optimum. The maximum-likelihood estimate exists only when events and
//! non-events overlap in x; otherwise (complete or quasi-complete separation, or only one kind of
//! outcome) [`BinaryFit::estimate`] is `None` and [`BinaryFit::bracket`] gives the highest
//! stimulus without an event and the lowest with one.
//!
//! The interval for the quantile `x_p` is the profile-likelihood (likelihood-ratio) interval:
//! `{x_p : 2 (l_max - l_prof(x_p)) <= chi2_1(level)}`, with `l_prof(x_p)` the log-likelihood
//! maximised over the slope with the curve forced through `(x_p, p)`. A side on which the profile
//! never rises above the bound (the slope is not significant) is open (`None`).
//!
//! Shots at the same stimulus are one binomial cell (`k` events of `m`): every likelihood sum
//! runs over the distinct stimuli, weighted by the counts, and not over the shots. The
//! likelihood is the same function; a log with a few distinct obliquities and 10^6 shots costs
//! a few dozen terms per evaluation (the profile interval needs thousands of evaluations).
//!
//! Used by `ricochet critical-angle --data` and meant for the planning stage's sequential tests.

use super::DataError;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal};
use statrs::function::erf::erfc;

/// The link function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Link {
    /// Logistic: `F(eta) = 1 / (1 + exp(-eta))`.
    #[default]
    Logit,
    /// Probit: `F(eta) = Phi(eta)`.
    Probit,
    /// Complementary log-log: `F(eta) = 1 - exp(-exp(eta))` (asymmetric: the probability
    /// rises slowly and saturates fast).
    Cloglog,
}

impl std::str::FromStr for Link {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "logit" => Ok(Link::Logit),
            "probit" => Ok(Link::Probit),
            "cloglog" => Ok(Link::Cloglog),
            _ => Err(format!(
                "unknown link '{s}' (expected logit, probit or cloglog)"
            )),
        }
    }
}

impl Link {
    /// The inverse link: the linear predictor at which P = p.
    pub fn quantile_eta(self, p: f64) -> f64 {
        match self {
            Link::Logit => (p / (1.0 - p)).ln(),
            Link::Probit => standard_normal().inverse_cdf(p),
            Link::Cloglog => (-(-p).ln_1p()).ln(),
        }
    }

    /// `F(eta)`, the probability of an event at linear predictor `eta`.
    pub fn probability(self, eta: f64) -> f64 {
        match self {
            Link::Logit => logistic(eta),
            Link::Probit => standard_normal().cdf(eta),
            Link::Cloglog => -(-eta.exp()).exp_m1(),
        }
    }

    /// `(log-likelihood, first, second derivative in eta)` of one binary observation.
    pub fn log_likelihood_terms(self, eta: f64, event: bool) -> (f64, f64, f64) {
        self.terms(eta, event)
    }

    /// `(log-likelihood, first, second derivative in eta)` of one observation.
    fn terms(self, eta: f64, event: bool) -> (f64, f64, f64) {
        let q = if event { 1.0 } else { -1.0 };
        match self {
            Link::Logit => {
                let u = -q * eta;
                let softplus = if u > 0.0 {
                    u + (-u).exp().ln_1p()
                } else {
                    u.exp().ln_1p()
                };
                let p = logistic(eta);
                (-softplus, if event { 1.0 - p } else { -p }, -p * (1.0 - p))
            }
            Link::Probit => {
                let z = q * eta;
                let (log_cdf, mills) = log_phi_and_mills(z);
                (log_cdf, q * mills, -mills * (z + mills))
            }
            Link::Cloglog => {
                let u = eta.exp();
                if !event {
                    // log(1 - F) = -exp(eta).
                    return (-u, -u, -u);
                }
                // log F = log(1 - exp(-u)); d/deta = u / expm1(u);
                // d2/deta2 = u (expm1(u) - u e^u) / expm1(u)^2.
                let em1 = u.exp_m1();
                if u < 1e-300 {
                    return (eta, 1.0, 0.0);
                }
                let d1 = u / em1;
                let d2 = if u > 700.0 {
                    0.0
                } else {
                    u * (em1 - u * u.exp()) / (em1 * em1)
                };
                ((-(-u).exp_m1()).ln(), d1, d2)
            }
        }
    }
}

fn standard_normal() -> Normal {
    Normal::new(0.0, 1.0).expect("the standard normal has valid parameters")
}

fn logistic(eta: f64) -> f64 {
    if eta >= 0.0 {
        1.0 / (1.0 + (-eta).exp())
    } else {
        let e = eta.exp();
        e / (1.0 + e)
    }
}

/// `ln Phi(z)` and the inverse Mills ratio `phi(z) / Phi(z)`, accurate in the far left tail.
pub fn log_phi_and_mills(z: f64) -> (f64, f64) {
    let ln_pdf = -0.5 * z * z - 0.5 * (2.0 * std::f64::consts::PI).ln();
    if z > -30.0 {
        let cdf = 0.5 * erfc(-z / std::f64::consts::SQRT_2);
        (cdf.ln(), (ln_pdf - cdf.ln()).exp())
    } else {
        // Mills ratio Phi(-t)/phi(t) = (1/t)(1 - 1/t^2 + 3/t^4 - 15/t^6 + ...), t = -z > 30.
        let t = -z;
        let t2 = t * t;
        let r = (1.0 - 1.0 / t2 + 3.0 / (t2 * t2) - 15.0 / (t2 * t2 * t2)) / t;
        (ln_pdf + r.ln(), 1.0 / r)
    }
}

/// How the outcomes lie along the stimulus.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Separation {
    /// Events and non-events overlap: the estimate exists.
    Overlap,
    /// Every non-event lies below every event: no finite estimate.
    Complete,
    /// As `Complete` but with one stimulus value holding both outcomes.
    Quasi,
    /// Events lie below non-events (P falls with x): no increasing curve fits.
    Reversed,
    /// Every shot was an event.
    AllEvents,
    /// No shot was an event.
    NoEvents,
}

/// The highest stimulus without an event and the lowest with one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bracket {
    /// Highest x among the non-events.
    pub highest_non_event: Option<f64>,
    /// Lowest x among the events.
    pub lowest_event: Option<f64>,
}

/// The maximum-likelihood estimate on the original stimulus scale.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// b0.
    pub intercept: f64,
    /// b1 (per unit of x).
    pub slope: f64,
    /// Standard error of b0 (observed information).
    pub se_intercept: f64,
    /// Standard error of b1.
    pub se_slope: f64,
    /// Covariance of b0 and b1.
    pub cov_intercept_slope: f64,
    /// Maximised log-likelihood.
    pub log_likelihood: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

/// A binary-response fit, with the data kept for profile intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct BinaryFit {
    /// The link used.
    pub link: Link,
    /// Number of observations.
    pub n: usize,
    /// Number of events.
    pub n_events: usize,
    /// How the outcomes lie.
    pub separation: Separation,
    /// The bracket of the transition seen in the data.
    pub bracket: Bracket,
    /// The estimate (None unless `separation` is `Overlap`).
    pub estimate: Option<Estimate>,
    cells: Vec<Cell>,
    centre: f64,
    scale: f64,
}

/// The shots at one distinct stimulus: the stimulus and its counts of events and non-events.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    x: f64,
    events: f64,
    non_events: f64,
}

/// The distinct stimuli in ascending order with their counts.
fn cells(x: &[f64], events: &[bool]) -> Vec<Cell> {
    let mut order: Vec<(f64, bool)> = x.iter().copied().zip(events.iter().copied()).collect();
    order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<Cell> = Vec::new();
    for (v, e) in order {
        match out.last_mut() {
            Some(c) if c.x == v => {}
            _ => out.push(Cell {
                x: v,
                events: 0.0,
                non_events: 0.0,
            }),
        }
        let c = out.last_mut().expect("a cell was just pushed");
        if e {
            c.events += 1.0;
        } else {
            c.non_events += 1.0;
        }
    }
    out
}

/// `f(eta, true)` times the events plus `f(eta, false)` times the non-events of a cell, each
/// side evaluated only when it holds shots (a side with none adds nothing, even where its
/// log-likelihood is -inf).
fn cell_terms(link: Link, eta: f64, c: &Cell) -> (f64, f64, f64) {
    let mut sum = (0.0, 0.0, 0.0);
    for (count, event) in [(c.events, true), (c.non_events, false)] {
        if count > 0.0 {
            let (l, d1, d2) = link.terms(eta, event);
            sum.0 += count * l;
            sum.1 += count * d1;
            sum.2 += count * d2;
        }
    }
    sum
}

/// An interval whose ends may be open.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// Lower end (None: open).
    pub low: Option<f64>,
    /// Upper end (None: open).
    pub high: Option<f64>,
}

/// Log-likelihood, gradient and Hessian in (a, b) for eta = a + b z (`z` one per cell).
fn derivatives(
    link: Link,
    z: &[f64],
    y: &[Cell],
    a: f64,
    b: f64,
) -> (f64, [f64; 2], [[f64; 2]; 2]) {
    let mut ll = 0.0;
    let mut g = [0.0; 2];
    let mut h = [[0.0; 2]; 2];
    for (&zi, yi) in z.iter().zip(y) {
        let (l, d1, d2) = cell_terms(link, a + b * zi, yi);
        ll += l;
        g[0] += d1;
        g[1] += d1 * zi;
        h[0][0] += d2;
        h[0][1] += d2 * zi;
        h[1][1] += d2 * zi * zi;
    }
    h[1][0] = h[0][1];
    (ll, g, h)
}

fn log_likelihood(link: Link, z: &[f64], y: &[Cell], a: f64, b: f64) -> f64 {
    z.iter()
        .zip(y)
        .map(|(&zi, yi)| cell_terms(link, a + b * zi, yi).0)
        .sum()
}

/// Fits P(event) against `x` by maximum likelihood.
pub fn fit(x: &[f64], events: &[bool], link: Link) -> Result<BinaryFit, DataError> {
    if x.len() != events.len() {
        return Err(DataError::Fit(format!(
            "{} stimuli but {} outcomes",
            x.len(),
            events.len()
        )));
    }
    if x.is_empty() {
        return Err(DataError::Fit("no observations".into()));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(DataError::Fit(format!(
            "stimulus {} is {} (expected a finite number)",
            i + 1,
            x[i]
        )));
    }
    let n = x.len();
    let n_events = events.iter().filter(|&&e| e).count();
    let fold = |sel: bool, max: bool| {
        x.iter()
            .zip(events)
            .filter(|(_, &e)| e == sel)
            .map(|(&v, _)| v)
            .reduce(if max { f64::max } else { f64::min })
    };
    let (max0, min0, max1, min1) = (
        fold(false, true),
        fold(false, false),
        fold(true, true),
        fold(true, false),
    );
    let bracket = Bracket {
        highest_non_event: max0,
        lowest_event: min1,
    };
    let separation = match (max0, min0, max1, min1) {
        (None, ..) => Separation::AllEvents,
        (_, _, None, _) => Separation::NoEvents,
        (Some(max0), Some(min0), Some(max1), Some(min1)) => {
            if max0 < min1 {
                Separation::Complete
            } else if max0 == min1 {
                Separation::Quasi
            } else if max1 <= min0 {
                Separation::Reversed
            } else {
                Separation::Overlap
            }
        }
        _ => unreachable!("min and max exist together"),
    };
    let centre = x.iter().sum::<f64>() / n as f64;
    let var = x.iter().map(|v| (v - centre) * (v - centre)).sum::<f64>() / n as f64;
    let scale = if var > 0.0 { var.sqrt() } else { 1.0 };
    let mut out = BinaryFit {
        link,
        n,
        n_events,
        separation,
        bracket,
        estimate: None,
        cells: cells(x, events),
        centre,
        scale,
    };
    if separation == Separation::Overlap {
        out.estimate = Some(newton(&out)?);
    }
    Ok(out)
}

fn newton(f: &BinaryFit) -> Result<Estimate, DataError> {
    let z = f.z();
    let p_bar = f.n_events as f64 / f.n as f64;
    let (mut a, mut b) = (f.link.quantile_eta(p_bar), 0.0);
    let (mut ll, mut g, mut h) = derivatives(f.link, &z, &f.cells, a, b);
    let mut iterations = 0;
    loop {
        iterations += 1;
        if iterations > 200 {
            return Err(DataError::Fit(
                "Newton iterations did not converge in 200 steps".into(),
            ));
        }
        let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
        if !(det.is_finite() && det > 0.0) {
            return Err(DataError::Fit("the information matrix is singular".into()));
        }
        // Newton step d = -H^{-1} g (H negative definite at a concave log-likelihood).
        let mut da = -(h[1][1] * g[0] - h[0][1] * g[1]) / det;
        let mut db = -(-h[1][0] * g[0] + h[0][0] * g[1]) / det;
        let mut halvings = 0;
        loop {
            let trial = log_likelihood(f.link, &z, &f.cells, a + da, b + db);
            if trial.is_finite() && trial >= ll - 1e-12 * ll.abs() {
                break;
            }
            halvings += 1;
            if halvings > 40 {
                return Err(DataError::Fit(
                    "step halving failed to increase the likelihood".into(),
                ));
            }
            da *= 0.5;
            db *= 0.5;
        }
        a += da;
        b += db;
        (ll, g, h) = derivatives(f.link, &z, &f.cells, a, b);
        if da.abs().max(db.abs()) < 1e-11 * (1.0 + a.abs().max(b.abs())) {
            break;
        }
    }
    // Covariance in (a, b): (-H)^{-1}; then b1 = b / s, b0 = a - b m / s.
    let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
    let (caa, cab, cbb) = (-h[1][1] / det, h[0][1] / det, -h[0][0] / det);
    let (m, s) = (f.centre, f.scale);
    let slope = b / s;
    let intercept = a - b * m / s;
    // J = [[1, -m/s], [0, 1/s]]; cov = J C J^T.
    let var0 = caa - 2.0 * m / s * cab + (m / s) * (m / s) * cbb;
    let var1 = cbb / (s * s);
    let cov01 = cab / s - m / (s * s) * cbb;
    Ok(Estimate {
        intercept,
        slope,
        se_intercept: var0.sqrt(),
        se_slope: var1.sqrt(),
        cov_intercept_slope: cov01,
        log_likelihood: ll,
        iterations,
    })
}

/// Maximises the concave `ll(b)` (eta = c + b d) by Newton's method with step halving from `b`.
fn maximise_1d(
    ll: &dyn Fn(f64) -> f64,
    d: &[f64],
    y: &[Cell],
    link: Link,
    c: f64,
    mut b: f64,
) -> f64 {
    let mut current = ll(b);
    for _ in 0..500 {
        let (mut g, mut h) = (0.0, 0.0);
        for (&di, yi) in d.iter().zip(y) {
            let (_, d1, d2) = cell_terms(link, c + b * di, yi);
            g += d1 * di;
            h += d2 * di * di;
        }
        if h >= 0.0 || !h.is_finite() {
            break;
        }
        let mut step = -g / h;
        let mut accepted = false;
        for _ in 0..60 {
            let trial = ll(b + step);
            if trial.is_finite() && trial >= current {
                accepted = true;
                break;
            }
            step *= 0.5;
        }
        if !accepted {
            break;
        }
        b += step;
        current = ll(b);
        if step.abs() < 1e-13 * (1.0 + b.abs()) {
            break;
        }
    }
    current
}

impl BinaryFit {
    fn z(&self) -> Vec<f64> {
        self.cells
            .iter()
            .map(|c| (c.x - self.centre) / self.scale)
            .collect()
    }

    /// The stimulus at which P(event) = p (None without an estimate or with a zero slope).
    pub fn quantile(&self, p: f64) -> Option<f64> {
        let e = self.estimate?;
        (e.slope != 0.0).then(|| (self.link.quantile_eta(p) - e.intercept) / e.slope)
    }

    /// Profile log-likelihood at `x_p` for probability `p`: maximised over the slope.
    pub fn profile_log_likelihood(&self, p: f64, x_p: f64) -> f64 {
        let z = self.z();
        let zp = (x_p - self.centre) / self.scale;
        let c = self.link.quantile_eta(p);
        let d: Vec<f64> = z.iter().map(|zi| zi - zp).collect();
        let ll = |b: f64| -> f64 {
            d.iter()
                .zip(&self.cells)
                .map(|(&di, yi)| cell_terms(self.link, c + b * di, yi).0)
                .sum()
        };
        // Concave in the slope: Newton with step halving, started both from zero (the right
        // start far from the estimate, where the curve saturates) and from the estimate.
        let start = self.estimate.map_or(0.0, |e| e.slope * self.scale);
        maximise_1d(&ll, &d, &self.cells, self.link, c, 0.0).max(maximise_1d(
            &ll,
            &d,
            &self.cells,
            self.link,
            c,
            start,
        ))
    }

    /// Likelihood-ratio (profile) confidence interval for the quantile `x_p` at `level` (e.g. 0.95).
    pub fn quantile_interval(&self, p: f64, level: f64) -> Option<Interval> {
        let e = self.estimate?;
        let x_hat = self.quantile(p)?;
        let crit = standard_normal().inverse_cdf(0.5 + level / 2.0).powi(2);
        let excess = |x: f64| 2.0 * (e.log_likelihood - self.profile_log_likelihood(p, x)) - crit;
        let limit = 1e3 * self.scale;
        let side = |dir: f64| -> Option<f64> {
            let mut inner = x_hat;
            let mut step = 0.05 * self.scale;
            loop {
                let outer = x_hat + dir * step;
                if excess(outer) > 0.0 {
                    let (mut lo, mut hi) = (inner, outer);
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if excess(mid) > 0.0 {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                        if (hi - lo).abs() <= 1e-12 * (1.0 + mid.abs()) {
                            break;
                        }
                    }
                    return Some(0.5 * (lo + hi));
                }
                if step > limit {
                    return None;
                }
                inner = outer;
                step *= 2.0;
            }
        };
        Some(Interval {
            low: side(-1.0),
            high: side(1.0),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separation_gives_the_bracket_and_no_estimate() {
        let x = [50.0, 52.0, 54.0, 56.0, 58.0];
        let f = fit(&x, &[false, false, true, true, true], Link::Logit).unwrap();
        assert_eq!(f.separation, Separation::Complete);
        assert_eq!(f.estimate, None);
        assert_eq!(f.bracket.highest_non_event, Some(52.0));
        assert_eq!(f.bracket.lowest_event, Some(54.0));
        assert_eq!(f.quantile(0.5), None);
        let q = fit(&x, &[false, false, true, false, true], Link::Probit).unwrap();
        assert_eq!(q.separation, Separation::Overlap);
        let quasi = fit(
            &[50.0, 52.0, 52.0, 54.0],
            &[false, false, true, true],
            Link::Logit,
        )
        .unwrap();
        assert_eq!(quasi.separation, Separation::Quasi);
        let all = fit(&x, &[true; 5], Link::Logit).unwrap();
        assert_eq!(all.separation, Separation::AllEvents);
        assert_eq!(all.bracket.highest_non_event, None);
        assert_eq!(all.bracket.lowest_event, Some(50.0));
        let rev = fit(&x, &[true, true, false, false, false], Link::Logit).unwrap();
        assert_eq!(rev.separation, Separation::Reversed);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(fit(&[], &[], Link::Logit).is_err());
        assert!(fit(&[1.0], &[true, false], Link::Logit).is_err());
        assert!(fit(&[f64::NAN, 1.0], &[true, false], Link::Logit).is_err());
    }

    #[test]
    fn symmetric_data_put_the_median_at_the_centre() {
        // Outcomes antisymmetric about x = 55 (the pattern maps onto itself under x -> 110 - x
        // with events flipped): by that symmetry of the likelihood x_50 = 55 exactly, and the
        // profile interval is symmetric about it. Two replicates of eight stimuli.
        let x: Vec<f64> = [48.0, 50.0, 52.0, 54.0, 56.0, 58.0, 60.0, 62.0].repeat(2);
        let y = [false, false, false, true, false, true, true, true].repeat(2);
        for link in [Link::Logit, Link::Probit] {
            let f = fit(&x, &y, link).unwrap();
            let m = f.quantile(0.5).unwrap();
            assert!((m - 55.0).abs() < 1e-9, "{m}");
            let ci = f.quantile_interval(0.5, 0.95).unwrap();
            let (lo, hi) = (ci.low.unwrap(), ci.high.unwrap());
            assert!((55.0 - lo - (hi - 55.0)).abs() < 1e-6, "{lo} {hi}");
            // The bound satisfies the likelihood-ratio equation.
            let e = f.estimate.unwrap();
            let lr = 2.0 * (e.log_likelihood - f.profile_log_likelihood(0.5, hi));
            assert!((lr - 3.841458820694124).abs() < 1e-6, "{lr}");
        }
    }

    /// The ogive and flat groups of tests/data/shots_binary.csv (no-test row left out).
    fn group(nose: &str) -> (Vec<f64>, Vec<bool>) {
        let (x, y): (&[f64], &[u8]) = match nose {
            "ogive" => (
                &[
                    52., 54., 55., 56., 57., 58., 58., 59., 60., 60., 61., 62., 62., 63., 64., 66.,
                ],
                &[0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 1, 1, 0, 1, 1, 1],
            ),
            _ => (
                &[46., 48., 49., 50., 51., 52., 53., 55.],
                &[0, 0, 1, 0, 1, 0, 1, 1],
            ),
        };
        (x.to_vec(), y.iter().map(|&v| v == 1).collect())
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    #[test]
    fn matches_statsmodels_on_the_ogive_group() {
        // Expected values from `python3 scripts/statsmodels_binary.py` (statsmodels Logit/Probit,
        // Newton, tol 1e-12; the profile interval by scipy minimize_scalar + brentq):
        // ogive logit: b0=-24.61130455734119 b1=0.4154165497850343 se0=12.894192803974404
        //   se1=0.21711910839367576 llf=-8.2014136782599 x50=59.24488220336144
        //   ci=[54.39236793904132, 63.99596287427352]
        // ogive probit: b0=-15.051731698261971 b1=0.2542148230625187 se0=7.3012323388357645
        //   se1=0.12311169484711941 llf=-8.148387417286687 x50=59.208709849937904
        //   ci=[54.53167218177494, 63.85187753581335]
        let (x, y) = group("ogive");
        let cases = [
            (
                Link::Logit,
                [
                    -24.61130455734119,
                    0.4154165497850343,
                    12.894192803974404,
                    0.21711910839367576,
                    -8.2014136782599,
                    59.24488220336144,
                    54.39236793904132,
                    63.99596287427352,
                ],
            ),
            (
                Link::Probit,
                [
                    -15.051731698261971,
                    0.2542148230625187,
                    7.3012323388357645,
                    0.12311169484711941,
                    -8.148387417286687,
                    59.208709849937904,
                    54.53167218177494,
                    63.85187753581335,
                ],
            ),
        ];
        for (link, v) in cases {
            let f = fit(&x, &y, link).unwrap();
            let e = f.estimate.unwrap();
            assert!(
                close(e.intercept, v[0], 1e-8),
                "{link:?} b0 {}",
                e.intercept
            );
            assert!(close(e.slope, v[1], 1e-8), "{link:?} b1 {}", e.slope);
            assert!(
                close(e.se_intercept, v[2], 1e-6),
                "{link:?} se0 {}",
                e.se_intercept
            );
            assert!(close(e.se_slope, v[3], 1e-6), "{link:?} se1 {}", e.se_slope);
            assert!(
                close(e.log_likelihood, v[4], 1e-10),
                "{link:?} llf {}",
                e.log_likelihood
            );
            assert!(close(f.quantile(0.5).unwrap(), v[5], 1e-9));
            let ci = f.quantile_interval(0.5, 0.95).unwrap();
            assert!(
                close(ci.low.unwrap(), v[6], 1e-7),
                "{link:?} low {:?}",
                ci.low
            );
            assert!(
                close(ci.high.unwrap(), v[7], 1e-7),
                "{link:?} high {:?}",
                ci.high
            );
        }
    }

    #[test]
    fn weak_slope_gives_an_open_interval() {
        // Flat group: statsmodels gives x50 = 50.5 for both links; the slope's likelihood-ratio
        // statistic is 2.852 < 3.841, so the profile never reaches the 95 % bound: both ends open.
        let (x, y) = group("flat");
        for link in [Link::Logit, Link::Probit] {
            let f = fit(&x, &y, link).unwrap();
            assert!(close(f.quantile(0.5).unwrap(), 50.5, 1e-9));
            let ci = f.quantile_interval(0.5, 0.95).unwrap();
            assert_eq!((ci.low, ci.high), (None, None));
        }
    }

    #[test]
    fn probit_tail_terms_are_finite() {
        let (l, m) = log_phi_and_mills(-40.0);
        assert!(l.is_finite() && (m - 40.0).abs() < 0.1, "{l} {m}");
        let (l, m) = log_phi_and_mills(-29.9);
        let (l2, m2) = log_phi_and_mills(-30.1);
        assert!((l - l2).abs() < 6.1 && (m - m2).abs() < 0.3);
    }
}
