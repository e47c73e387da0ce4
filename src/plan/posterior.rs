//! The Bayesian posterior of a sequential test's response curve, on a grid: the interval every
//! method stops on and reports, and the expected information the Bayesian design maximises.
//!
//! Model: `P(event | x) = F((x - mu) / sigma)`, `F` the standard normal CDF (probit) or the
//! logistic CDF scaled to standard deviation 1 (`1 / (1 + exp(-pi z / sqrt 3))`, logit), so that
//! `sigma` is the standard deviation of the tolerance distribution for either link and one prior
//! serves both. Prior ([`Prior`]): `mu` flat on the stimulus limits or normal (truncated to
//! them), independent of `log sigma ~ N(ln sigma_guess, 1)` (a weak prior: its central 95 % spans
//! a factor of 7 either way of the guess).
//!
//! Computation: `log sigma` on 13 nodes `ln sigma_guess + 0.5 j`, `j = -6..6` (the prior's
//! +-3 sd; trapezoid weights, spectrally accurate for a smooth integrand at a spacing of half a
//! prior sd). At each node the conditional log-posterior of `mu` is concave (a sum of log-concave
//! terms and a log-concave prior), so its mode is found by safeguarded Newton; a node whose
//! Laplace-estimated weight is more than 30 (in log) below the best is left out. For the others
//! the range where the conditional lies within 18 of its mode (a density ratio of 1.5e-8) is
//! found by Newton from the Laplace guess, and the log density is tabulated on 48 equal cells of
//! it (log-linear between nodes, exact for an exponential tail and nearly so for a Gaussian).
//! The marginal CDF of `mu` is the weighted mixture of the slices' CDFs; quantiles by bisection
//! on it to 1e-7. `ln F` and its derivatives come from a cubic Hermite table (step 1/16 on
//! [-40, 40], error below 1e-7 per shot; outside it the exact tail forms), which is what makes a
//! posterior per shot affordable in the simulation study.
//!
//! It owns the posterior and nothing of the designs or the stop rule (see [`super`]).

use crate::data::binary::Link;
use serde::Serialize;
use std::sync::OnceLock;

mod running;
use running::GRID_CELLS;
pub use running::{Cache, Counters, Running};

/// `pi / sqrt 3`: the logistic scale factor that gives the logit curve unit standard deviation.
const LOGISTIC_K: f64 = std::f64::consts::PI / 1.732_050_807_568_877_2;
/// Nodes of `log sigma`, either side of the centre.
const SIGMA_HALF_NODES: i32 = 6;
/// Spacing of the `log sigma` nodes (in units of the prior sd of 1).
const SIGMA_STEP: f64 = 0.5;
/// Drop in log density that bounds a slice's `mu` range.
const LOG_DROP: f64 = 18.0;

/// The prior on the 50 % stimulus.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum MuPrior {
    /// Flat on the stimulus limits.
    Flat,
    /// Normal with this mean and standard deviation (stimulus units), truncated to the limits.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
}

/// The prior of the posterior: `mu` (see [`MuPrior`]) and `log sigma ~ N(ln sigma_guess, sd^2)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Prior {
    /// Prior of the 50 % stimulus.
    pub mu: MuPrior,
    /// Centre of the prior of sigma (its median), stimulus units.
    pub sigma_guess: f64,
    /// Standard deviation of `ln sigma` (1: weak).
    pub log_sigma_sd: f64,
    /// The stimulus limits: the support of `mu`.
    pub limits: [f64; 2],
}

impl Prior {
    /// The weak prior: `mu` flat on the limits, `log sigma ~ N(ln sigma_guess, 1)`.
    pub fn weak(sigma_guess: f64, limits: [f64; 2]) -> Self {
        Self {
            mu: MuPrior::Flat,
            sigma_guess,
            log_sigma_sd: 1.0,
            limits,
        }
    }

    /// A normal prior on `mu` with the weak prior on `log sigma`.
    pub fn normal(mean: f64, sd: f64, sigma_guess: f64, limits: [f64; 2]) -> Self {
        Self {
            mu: MuPrior::Normal { mean, sd },
            ..Self::weak(sigma_guess, limits)
        }
    }

    /// `ln prior(mu)` up to a constant, with its first and second derivative.
    fn log_mu(&self, mu: f64) -> (f64, f64, f64) {
        match self.mu {
            MuPrior::Flat => (0.0, 0.0, 0.0),
            MuPrior::Normal { mean, sd } => {
                let z = (mu - mean) / sd;
                (-0.5 * z * z, -z / sd, -1.0 / (sd * sd))
            }
        }
    }
}

/// `(ln F, d ln F / dz, d2 ln F / dz2)` at the nodes of a table, for cubic Hermite look-up.
struct Table {
    lo: f64,
    inv_h: f64,
    h: f64,
    nodes: Vec<[f64; 3]>,
}

const TABLE_LO: f64 = -40.0;
const TABLE_HI: f64 = 40.0;
const TABLE_STEP: f64 = 1.0 / 16.0;

/// Exact `(ln F, (ln F)', (ln F)'')` of the link at `z` (unit standard deviation).
fn exact_terms(link: Link, z: f64) -> [f64; 3] {
    match link {
        Link::Logit => {
            let u = -LOGISTIC_K * z;
            // ln F = -softplus(u); F' / F = k (1 - F); (ln F)'' = -k^2 F (1 - F).
            let softplus = if u > 0.0 {
                u + (-u).exp().ln_1p()
            } else {
                u.exp().ln_1p()
            };
            let f = if z >= 0.0 {
                1.0 / (1.0 + u.exp())
            } else {
                let e = (-u).exp();
                e / (1.0 + e)
            };
            let one_minus = if z >= 0.0 {
                let e = u.exp();
                e / (1.0 + e)
            } else {
                1.0 / (1.0 + (-u).exp())
            };
            [
                -softplus,
                LOGISTIC_K * one_minus,
                -LOGISTIC_K * LOGISTIC_K * f * one_minus,
            ]
        }
        // Cloglog never reaches the posterior (plan::symmetric_link refuses it at the
        // front-ends); it is given probit's curve rather than a panic.
        Link::Probit | Link::Cloglog => {
            let (ln_cdf, mills) = crate::data::binary::log_phi_and_mills(z);
            [ln_cdf, mills, -mills * (z + mills)]
        }
    }
}

impl Table {
    fn build(link: Link) -> Self {
        let n = ((TABLE_HI - TABLE_LO) / TABLE_STEP).round() as usize;
        let nodes = (0..=n)
            .map(|i| exact_terms(link, TABLE_LO + i as f64 * TABLE_STEP))
            .collect();
        Self {
            lo: TABLE_LO,
            inv_h: 1.0 / TABLE_STEP,
            h: TABLE_STEP,
            nodes,
        }
    }

    /// `ln F(z)` (cubic Hermite in the table, exact outside).
    #[inline]
    fn value(&self, link: Link, z: f64) -> f64 {
        let s = (z - self.lo) * self.inv_h;
        if !(s >= 0.0 && s < (self.nodes.len() - 1) as f64) {
            return outside_value(link, z);
        }
        let i = s as usize;
        let t = s - i as f64;
        let (a, b) = (&self.nodes[i], &self.nodes[i + 1]);
        let t2 = t * t;
        let t3 = t2 * t;
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + t;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        h00 * a[0] + h10 * self.h * a[1] + h01 * b[0] + h11 * self.h * b[1]
    }

    /// `((ln F)', (ln F)'')` at `z` (linear in the table, exact outside).
    #[inline]
    fn derivatives(&self, link: Link, z: f64) -> (f64, f64) {
        let s = (z - self.lo) * self.inv_h;
        if !(s >= 0.0 && s < (self.nodes.len() - 1) as f64) {
            return outside_derivatives(link, z);
        }
        let i = s as usize;
        let t = s - i as f64;
        let (a, b) = (&self.nodes[i], &self.nodes[i + 1]);
        (a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2]))
    }
}

/// `ln F(z)` outside the table (|z| >= 40). For logit the exact form is, in double precision,
/// `k z` below the table (`-softplus(-k z) = k z - ln(1 + e^(k z))`, the second term under
/// `e^-72`) and 0 above it (`-ln(1 + e^(-k z))` under `e^-72`), so no transcendental function is
/// needed: the narrow sigma slices put most shots out here. Probit keeps its exact tail forms.
#[inline]
fn outside_value(link: Link, z: f64) -> f64 {
    match link {
        Link::Logit if z.is_finite() => {
            if z < 0.0 {
                LOGISTIC_K * z
            } else {
                0.0
            }
        }
        _ => exact_terms(link, z)[0],
    }
}

/// `((ln F)', (ln F)'')` outside the table: for logit `(k, 0)` below it and `(0, 0)` above (the
/// neglected terms under `k^2 e^-72`), else exact.
#[inline]
fn outside_derivatives(link: Link, z: f64) -> (f64, f64) {
    match link {
        Link::Logit if z.is_finite() => {
            if z < 0.0 {
                (LOGISTIC_K, 0.0)
            } else {
                (0.0, 0.0)
            }
        }
        _ => {
            let e = exact_terms(link, z);
            (e[1], e[2])
        }
    }
}

fn table(link: Link) -> &'static Table {
    static LOGIT: OnceLock<Table> = OnceLock::new();
    static PROBIT: OnceLock<Table> = OnceLock::new();
    match link {
        Link::Logit => LOGIT.get_or_init(|| Table::build(Link::Logit)),
        Link::Probit | Link::Cloglog => PROBIT.get_or_init(|| Table::build(Link::Probit)),
    }
}

/// Fisher information about `mu` of one shot at standardised distance `z`, times `sigma^2`:
/// `f(z)^2 / (F(z) (1 - F(z)))` (0.637 at the median for probit, 0.822 for unit-sd logit).
pub fn unit_information(link: Link, z: f64) -> f64 {
    match link {
        Link::Logit => {
            let e = (-LOGISTIC_K * z.abs()).exp();
            let f = 1.0 / (1.0 + e);
            LOGISTIC_K * LOGISTIC_K * f * (1.0 - f)
        }
        Link::Probit | Link::Cloglog => super::dopt::weight(z),
    }
}

const INFO_HALF_RANGE: f64 = 12.0;
const INFO_STEP: f64 = 1.0 / 32.0;

/// One `log sigma` slice of the posterior: the conditional density of `mu` on a grid.
#[derive(Debug, Clone)]
struct Slice {
    sigma: f64,
    /// Normalised weight of the slice (sums to 1 over the slices).
    weight: f64,
    /// First grid point and spacing.
    a: f64,
    h: f64,
    /// Log density at the nodes (log-linear between them), normalised to integral 1.
    log_density: Vec<f64>,
    /// CDF at the nodes (0 at the first, 1 at the last).
    cdf: Vec<f64>,
}

/// The integral over `[0, t h]` of a density that is log-linear on a cell of width `h`, from
/// `exp(l0)` to `exp(l1)`.
fn cell_mass(l0: f64, l1: f64, h: f64, t: f64) -> f64 {
    let r = l1 - l0;
    if r.abs() < 1e-9 {
        h * t * l0.exp() * (1.0 + 0.5 * r * t)
    } else {
        h * l0.exp() * (t * r).exp_m1() / r
    }
}

impl Slice {
    /// Cells of the grid.
    fn cells(&self) -> usize {
        self.cdf.len() - 1
    }

    /// The end of the grid.
    fn b(&self) -> f64 {
        self.a + self.h * self.cells() as f64
    }

    /// The density at `u` (log-linear between the nodes, 0 outside the slice's range).
    fn pdf_at(&self, u: f64) -> f64 {
        let s = (u - self.a) / self.h;
        if !(0.0..self.cells() as f64).contains(&s) {
            return 0.0;
        }
        let i = s as usize;
        let t = s - i as f64;
        let (l0, l1) = (self.log_density[i], self.log_density[i + 1]);
        (l0 + t * (l1 - l0)).exp()
    }

    fn cdf_at(&self, u: f64) -> f64 {
        let s = (u - self.a) / self.h;
        if s <= 0.0 {
            return 0.0;
        }
        let i = s as usize;
        if i >= self.cells() {
            return 1.0;
        }
        // The exact integral of the log-linear density over the part of cell i below u.
        let t = s - i as f64;
        self.cdf[i] + cell_mass(self.log_density[i], self.log_density[i + 1], self.h, t)
    }
}

/// The conditional log-posterior of `mu` at one sigma.
struct Conditional<'a> {
    shots: &'a [(f64, f64, f64)],
    sigma: f64,
    link: Link,
    table: &'static Table,
    prior: &'a Prior,
}

impl Conditional<'_> {
    fn value(&self, mu: f64) -> f64 {
        let inv = 1.0 / self.sigma;
        let mut s = self.prior.log_mu(mu).0;
        for &(x, q, w) in self.shots {
            s += w * self.table.value(self.link, q * (x - mu) * inv);
        }
        s
    }

    /// `(d/dmu, d2/dmu2)` of the log-posterior.
    fn slope(&self, mu: f64) -> (f64, f64) {
        let inv = 1.0 / self.sigma;
        let (_, mut g, mut h) = self.prior.log_mu(mu);
        for &(x, q, w) in self.shots {
            let (d1, d2) = self.table.derivatives(self.link, q * (x - mu) * inv);
            g -= w * q * inv * d1;
            h += w * inv * inv * d2;
        }
        (g, h)
    }

    /// The log-posterior and its first derivative in one pass over the shots.
    fn value_and_slope(&self, mu: f64) -> (f64, f64) {
        let inv = 1.0 / self.sigma;
        let (mut v, mut g, _) = self.prior.log_mu(mu);
        for &(x, q, w) in self.shots {
            let z = q * (x - mu) * inv;
            v += w * self.table.value(self.link, z);
            g -= w * q * inv * self.table.derivatives(self.link, z).0;
        }
        (v, g)
    }

    /// The mode on `[lo, hi]`: safeguarded Newton on the concave log-posterior; with the
    /// number of passes over the shots it took.
    fn mode_counted(&self, lo: f64, hi: f64, start: f64) -> (f64, u64) {
        let (mut a, mut b) = (lo, hi);
        if self.slope(a).0 <= 0.0 {
            return (a, 1);
        }
        if self.slope(b).0 >= 0.0 {
            return (b, 2);
        }
        let mut x = start.clamp(a, b);
        for k in 0..60 {
            let (g, h) = self.slope(x);
            if g > 0.0 {
                a = x;
            } else {
                b = x;
            }
            let newton = if h < 0.0 { x - g / h } else { f64::NAN };
            let next = if newton > a && newton < b {
                newton
            } else {
                0.5 * (a + b)
            };
            if (next - x).abs() <= 1e-9 * (1.0 + x.abs()) || b - a <= 1e-9 * (1.0 + x.abs()) {
                return (next, k + 3);
            }
            x = next;
        }
        (x, 62)
    }

    /// Where the log-posterior has dropped by `LOG_DROP` from `top` at the mode, towards `end`
    /// (a point at or just beyond it, so that the range holds the mass); with the number of
    /// passes over the shots it took.
    fn edge_counted(&self, mode: f64, top: f64, end: f64, curvature: f64) -> (f64, u64) {
        let target = top - LOG_DROP;
        if self.value(end) >= target {
            return (end, 1);
        }
        let dir = (end - mode).signum();
        let room = (end - mode).abs();
        // Laplace guess, then Newton on the concave function, kept inside the bracket.
        let spread = if curvature < 0.0 {
            (2.0 * LOG_DROP / -curvature).sqrt()
        } else {
            room
        };
        let mut x = mode + dir * spread.min(room);
        let (mut inner, mut outer) = (mode, end);
        for k in 0..40 {
            let (value, g) = self.value_and_slope(x);
            let v = value - target;
            if v > 0.0 {
                inner = x;
            } else {
                outer = x;
            }
            let newton = x - v / g;
            let inside = (newton - inner) * (outer - newton) > 0.0;
            let next = if g.is_finite() && g != 0.0 && inside {
                newton
            } else {
                0.5 * (inner + outer)
            };
            let scale = 0.01 * (x - mode).abs() + 1e-12 * (1.0 + mode.abs());
            if (v <= 0.0 && (next - x).abs() <= scale) || (outer - inner).abs() <= scale {
                return (outer, k + 2);
            }
            x = next;
        }
        (outer, 41)
    }
}

/// A posterior of `(mu, sigma)` given a history and a prior.
#[derive(Debug, Clone)]
pub struct Posterior {
    slices: Vec<Slice>,
    lo: f64,
    hi: f64,
    link: Link,
}

impl Posterior {
    /// The posterior of the shots under `prior` with the link's curve.
    /// (its shots fed in order to a [`Running`] posterior).
    pub fn new(history: &[super::Shot], link: Link, prior: &Prior) -> Posterior {
        Running::new(link, prior).posterior(history)
    }

    /// Posterior probability that `mu <= u`.
    pub fn cdf(&self, u: f64) -> f64 {
        self.slices.iter().map(|s| s.weight * s.cdf_at(u)).sum()
    }

    /// The posterior density of `mu` at `u`.
    pub fn pdf(&self, u: f64) -> f64 {
        self.slices.iter().map(|s| s.weight * s.pdf_at(u)).sum()
    }

    /// The posterior `p`-quantile of `mu`: Newton's method on the mixture CDF inside a bisection
    /// bracket (a bisection step whenever Newton would leave it), to 1e-7 of the stimulus or a
    /// Newton step under 1e-10. It agrees with plain bisection to 1e-7 in a few evaluations
    /// instead of about 30.
    pub fn quantile(&self, p: f64) -> f64 {
        let (mut a, mut b) = self.support();
        let mut x = 0.5 * (a + b);
        for _ in 0..200 {
            let c = self.cdf(x) - p;
            if c < 0.0 {
                a = x;
            } else {
                b = x;
            }
            if b - a <= 1e-7 {
                return 0.5 * (a + b);
            }
            let d = self.pdf(x);
            let newton = if d > 0.0 { x - c / d } else { f64::NAN };
            if newton > a && newton < b {
                if (newton - x).abs() <= 1e-10 * (1.0 + x.abs()) {
                    return newton;
                }
                x = newton;
            } else {
                x = 0.5 * (a + b);
            }
        }
        x
    }

    /// The range that holds every slice's mass, within the limits.
    fn support(&self) -> (f64, f64) {
        let a = self
            .slices
            .iter()
            .map(|s| s.a)
            .fold(f64::INFINITY, f64::min)
            .max(self.lo);
        let b = self
            .slices
            .iter()
            .map(Slice::b)
            .fold(f64::NEG_INFINITY, f64::max)
            .min(self.hi);
        (a, b)
    }

    /// The posterior `p`-quantile of `mu` by plain bisection to 1e-7 (the reference of
    /// [`Posterior::quantile`] in the tests).
    #[cfg(test)]
    fn quantile_by_bisection(&self, p: f64) -> f64 {
        let (mut a, mut b) = self.support();
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if self.cdf(m) < p {
                a = m;
            } else {
                b = m;
            }
            if b - a <= 1e-7 {
                break;
            }
        }
        0.5 * (a + b)
    }

    /// The equal-tailed credible interval of `mu` at `level`.
    pub fn interval(&self, level: f64) -> (f64, f64) {
        let tail = 0.5 * (1.0 - level);
        (self.quantile(tail), self.quantile(1.0 - tail))
    }

    /// The posterior median of `mu`.
    pub fn median(&self) -> f64 {
        self.quantile(0.5)
    }

    /// The posterior median of sigma (the tolerance distribution's standard deviation).
    pub fn sigma_median(&self) -> f64 {
        let mut acc = 0.0;
        for s in &self.slices {
            acc += s.weight;
            if acc >= 0.5 {
                return s.sigma;
            }
        }
        self.slices.last().map_or(f64::NAN, |s| s.sigma)
    }

    /// The posterior as weighted points (see [`Points`]): each slice's cells in pairs, the
    /// pair's mass at its centre, points of mass below 1e-7 left out.
    fn points(&self) -> Points {
        let mut raw = Vec::with_capacity(self.slices.len() * GRID_CELLS / 2);
        for s in &self.slices {
            for g in 0..s.cells() / 2 {
                let mass = s.weight * (s.cdf[2 * g + 2] - s.cdf[2 * g]);
                if mass > 1e-7 {
                    raw.push((s.a + s.h * (2 * g + 1) as f64, s.sigma, mass));
                }
            }
        }
        Points::new(&raw)
    }

    /// The expected posterior variance of `mu` after one more shot at `x` (preposterior
    /// analysis over the posterior's points): `E_y[Var(mu | shots, (x, y))]`.
    pub fn expected_variance(&self, x: f64) -> f64 {
        self.points().expected_variance(self.link, x)
    }

    /// The stimulus in `[lo, hi]` that minimises the expected posterior variance of `mu` after
    /// one more shot: a scan of 21 points, then golden-section search in the cells either side
    /// of the best.
    pub fn least_expected_variance(&self, lo: f64, hi: f64) -> f64 {
        if hi <= lo {
            return lo;
        }
        let points = self.points();
        let f = |x: f64| points.expected_variance(self.link, x);
        let n = 20;
        let step = (hi - lo) / n as f64;
        let mut best = (lo, f64::INFINITY);
        for i in 0..=n {
            let x = lo + i as f64 * step;
            let v = f(x);
            if v < best.1 {
                best = (x, v);
            }
        }
        let (mut a, mut b) = ((best.0 - step).max(lo), (best.0 + step).min(hi));
        // Golden section: each step keeps one interior point and its value (g^2 = 1 - g).
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
        let (mut fc, mut fd) = (f(c), f(d));
        for _ in 0..18 {
            if fc <= fd {
                b = d;
                (d, fd) = (c, fc);
                c = b - g * (b - a);
                fc = f(c);
            } else {
                a = c;
                (c, fc) = (d, fd);
                d = a + g * (b - a);
                fd = f(d);
            }
        }
        0.5 * (a + b)
    }
}

/// Weighted points `(mu, sigma, mass)` of a posterior, with what does not depend on the next
/// shot computed once: the total mass, the mean, and per point `mu - mean` and `1 / sigma`.
struct Points {
    /// `(mu, 1 / sigma, mass, mu - mean)`.
    pts: Vec<(f64, f64, f64, f64)>,
    total: f64,
    /// `sum mass (mu - mean)`, and `sum mass (mu - mean)^2`.
    s1_all: f64,
    s2: f64,
}

impl Points {
    fn new(raw: &[(f64, f64, f64)]) -> Self {
        let total: f64 = raw.iter().map(|p| p.2).sum();
        let mean = raw.iter().map(|p| p.0 * p.2).sum::<f64>() / total;
        let (mut s1_all, mut s2) = (0.0, 0.0);
        let pts = raw
            .iter()
            .map(|&(mu, sigma, mass)| {
                let d = mu - mean;
                s1_all += mass * d;
                s2 += mass * d * d;
                (mu, 1.0 / sigma, mass, d)
            })
            .collect();
        Self {
            pts,
            total,
            s1_all,
            s2,
        }
    }

    /// `E_y[Var(mu | y)]` for a shot at `x`: `S2 - S1(1)^2 / S0(1) - S1(0)^2 / S0(0)`, `S_k(y)`
    /// the sums of `mass (mu - mean)^k P(y | mu, sigma)` (taken about the points' mean, for
    /// accuracy).
    fn expected_variance(&self, link: Link, x: f64) -> f64 {
        let cdf = cdf_table(link);
        let (mut s0, mut s1) = (0.0, 0.0);
        for &(mu, inv_sigma, mass, d) in &self.pts {
            let p = cdf.at((x - mu) * inv_sigma);
            s0 += mass * p;
            s1 += mass * d * p;
        }
        let (q0, q1) = (self.total - s0, self.s1_all - s1);
        let mut v = self.s2;
        if s0 > 1e-300 {
            v -= s1 * s1 / s0;
        }
        if q0 > 1e-300 {
            v -= q1 * q1 / q0;
        }
        v / self.total
    }
}

/// The link's CDF `F(z)` tabulated on [-12, 12] (step 1/32, cubic Hermite with `f`; 0 and 1
/// outside).
struct CdfTable {
    nodes: Vec<[f64; 2]>,
}

impl CdfTable {
    fn build(link: Link) -> Self {
        let n = (2.0 * INFO_HALF_RANGE / INFO_STEP).round() as usize;
        let nodes = (0..=n)
            .map(|i| {
                let z = -INFO_HALF_RANGE + i as f64 * INFO_STEP;
                let e = exact_terms(link, z);
                let f = e[0].exp();
                [f, f * e[1]]
            })
            .collect();
        Self { nodes }
    }

    #[inline]
    fn at(&self, z: f64) -> f64 {
        let s = (z + INFO_HALF_RANGE) / INFO_STEP;
        if s <= 0.0 {
            return 0.0;
        }
        if s >= (self.nodes.len() - 1) as f64 {
            return 1.0;
        }
        let i = s as usize;
        let t = s - i as f64;
        let (a, b) = (&self.nodes[i], &self.nodes[i + 1]);
        let t2 = t * t;
        let t3 = t2 * t;
        (2.0 * t3 - 3.0 * t2 + 1.0) * a[0]
            + (t3 - 2.0 * t2 + t) * INFO_STEP * a[1]
            + (-2.0 * t3 + 3.0 * t2) * b[0]
            + (t3 - t2) * INFO_STEP * b[1]
    }
}

fn cdf_table(link: Link) -> &'static CdfTable {
    static LOGIT: OnceLock<CdfTable> = OnceLock::new();
    static PROBIT: OnceLock<CdfTable> = OnceLock::new();
    match link {
        Link::Logit => LOGIT.get_or_init(|| CdfTable::build(Link::Logit)),
        Link::Probit | Link::Cloglog => PROBIT.get_or_init(|| CdfTable::build(Link::Probit)),
    }
}

#[cfg(test)]
mod tests {
    use super::super::Shot;
    use super::*;

    #[test]
    fn table_matches_the_exact_terms() {
        for link in [Link::Logit, Link::Probit] {
            let t = table(link);
            let mut z = -45.0;
            while z < 45.0 {
                let e = exact_terms(link, z);
                let v = t.value(link, z);
                assert!(
                    (v - e[0]).abs() <= 1e-7 * (1.0 + e[0].abs()),
                    "{link:?} {z}: {v} vs {}",
                    e[0]
                );
                z += 0.0137;
            }
        }
        // The logit curve has unit standard deviation: its information at the median is
        // k^2 / 4 = pi^2 / 12 = 0.822467; probit's is 2 / pi = 0.636620.
        assert!((unit_information(Link::Logit, 0.0) - 0.822467).abs() < 1e-6);
        assert!((unit_information(Link::Probit, 0.0) - std::f64::consts::FRAC_2_PI).abs() < 1e-9);
    }

    fn shots(data: &[(f64, bool)]) -> Vec<Shot> {
        data.iter()
            .map(|&(stimulus, event)| Shot { stimulus, event })
            .collect()
    }

    #[test]
    fn symmetric_data_give_a_symmetric_posterior() {
        // Mirror-symmetric shots about 60 (an event at 60 + d for each non-event at 60 - d) and
        // a flat prior on limits symmetric about 60: the posterior of mu is symmetric about 60.
        let h = shots(&[
            (55.0, false),
            (58.0, false),
            (61.0, false),
            (59.0, true),
            (62.0, true),
            (65.0, true),
        ]);
        // The running grids' nodes lie where the shots left them, not symmetric about 60, so
        // the symmetry holds to the grids' accuracy (median measured 3.3e-5 deg off 60).
        let p = Posterior::new(&h, Link::Probit, &Prior::weak(3.0, [30.0, 90.0]));
        assert!((p.median() - 60.0).abs() < 2e-4, "{}", p.median());
        let (lo, hi) = p.interval(0.95);
        assert!((60.0 - lo - (hi - 60.0)).abs() < 2e-3, "{lo} {hi}");
        assert!((p.cdf(60.0) - 0.5).abs() < 1e-4);
    }

    #[test]
    fn no_shots_give_back_the_prior() {
        // A normal prior N(50, 4^2) far inside the limits: the 95 % interval is 50 -+ 1.95996 * 4.
        let p = Posterior::new(
            &[],
            Link::Logit,
            &Prior::normal(50.0, 4.0, 2.0, [0.0, 89.9]),
        );
        let (lo, hi) = p.interval(0.95);
        assert!((lo - (50.0 - 7.839856)).abs() < 2e-3, "{lo}");
        assert!((hi - (50.0 + 7.839856)).abs() < 2e-3, "{hi}");
        // Flat: uniform on the limits.
        let p = Posterior::new(&[], Link::Logit, &Prior::weak(2.0, [10.0, 30.0]));
        assert!((p.quantile(0.25) - 15.0).abs() < 1e-6);
    }

    #[test]
    fn a_single_sigma_slice_matches_direct_quadrature() {
        // With log_sigma_sd -> 0 every slice has the same sigma, so the posterior of mu is the
        // normalised likelihood at sigma = 2 (flat prior): check its CDF at 61 against a
        // 200 000-point midpoint rule of the exact probit likelihood on [40, 80].
        let h = shots(&[
            (56.0, false),
            (60.0, true),
            (58.0, false),
            (62.0, true),
            (60.5, false),
            (59.0, true),
        ]);
        let prior = Prior {
            log_sigma_sd: 1e-9,
            ..Prior::weak(2.0, [40.0, 80.0])
        };
        let p = Posterior::new(&h, Link::Probit, &prior);
        let lik = |mu: f64| -> f64 {
            h.iter()
                .map(|s| {
                    let z = (s.stimulus - mu) / 2.0;
                    let z = if s.event { z } else { -z };
                    exact_terms(Link::Probit, z)[0]
                })
                .sum::<f64>()
                .exp()
        };
        let n = 200_000;
        let dx = 40.0 / n as f64;
        let (mut below, mut all) = (0.0, 0.0);
        for i in 0..n {
            let mu = 40.0 + (i as f64 + 0.5) * dx;
            let v = lik(mu);
            all += v;
            if mu <= 61.0 {
                below += v;
            }
        }
        let want = below / all;
        assert!(
            (p.cdf(61.0) - want).abs() < 2e-4,
            "{} vs {want}",
            p.cdf(61.0)
        );
    }

    #[test]
    fn newton_quantiles_agree_with_bisection() {
        // Both end within 1e-7 of the mixture's quantile (bisection: the midpoint of a bracket
        // of 1e-7; Newton: the same, or a step under 1e-10), so they agree to 2e-7.
        let h = shots(&[
            (52.0, false),
            (66.0, true),
            (59.0, false),
            (62.0, true),
            (60.5, true),
            (58.0, false),
            (61.0, false),
            (59.5, true),
            (60.0, false),
            (63.0, true),
        ]);
        for link in [Link::Logit, Link::Probit] {
            for prior in [
                Prior::weak(3.0, [0.0, 89.9]),
                Prior::normal(57.0, 3.6, 3.0, [0.0, 89.9]),
            ] {
                let p = Posterior::new(&h, link, &prior);
                for q in [0.0005, 0.025, 0.5, 0.975, 0.9995] {
                    let (a, b) = (p.quantile(q), p.quantile_by_bisection(q));
                    assert!((a - b).abs() < 2e-7, "{link:?} {q}: {a} vs {b}");
                }
            }
        }
    }

    #[test]
    fn the_best_shot_of_a_symmetric_posterior_is_at_its_centre() {
        // A symmetric prior N(62, 3^2) and no shots: by symmetry the expected variance after a
        // shot is symmetric about 62, and a shot at the centre splits the mass in halves.
        let p = Posterior::new(
            &[],
            Link::Probit,
            &Prior::normal(62.0, 3.0, 2.0, [0.0, 89.9]),
        );
        let x = p.least_expected_variance(40.0, 84.0);
        assert!((x - 62.0).abs() < 0.05, "{x}");
        let v0 = 9.0;
        assert!(
            p.expected_variance(62.0) < v0 && p.expected_variance(70.0) > p.expected_variance(62.0)
        );
    }
}
