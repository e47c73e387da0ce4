//! A one-predictor polynomial fit (with an intercept) gathered observation by observation in two
//! passes over the same data, in memory that does not grow with the number of observations:
//! the same fit as [`super::polynomial`] on the whole vectors.
//!
//! Pass one counts, sums x and y in file order (double-double, as the whole-vector fit takes
//! its centre and mean) and groups the observations by distinct x: count and sum of y. Pass two
//! takes the total sum of squares about the mean in the same order as the whole-vector fit,
//! the scale of the centred x, and per distinct x the sum of squared deviations from the group
//! mean. The fit is then a QR on one row per distinct x weighted by its count (the normal
//! equations of the per-observation fit, exactly), whose residual sum of squares adds the
//! within-group sums. When x takes more than [`MAX_GROUPS`] distinct values (a continuous
//! predictor), pass two instead folds each observation's row into the triangular factor of the
//! augmented matrix `[Z | y]` by Givens rotations (row-block QR, O(p^2) memory), and the fit is
//! the QR of that factor. Residuals and leverages are per observation and are not kept: a
//! streamed [`Fit`] has them empty.

use super::{assemble, check_degree, Basis, Fit, Solved};
use crate::stats::dd::Dd;
use crate::stats::qr;
use crate::stats::StatsError;
use std::collections::HashMap;

/// Distinct x values kept as groups; past this many the fit accumulates the triangular factor.
pub const MAX_GROUPS: usize = 1 << 16;

/// One distinct x: its count, the sum of its y, then (pass two) the mean and the squared and
/// plain deviations from it.
#[derive(Debug, Clone)]
struct Group {
    x: f64,
    n: usize,
    sum_y: Dd,
    mean_y: Dd,
    ss: Dd,
    dev: Dd,
}

/// Pass one of a streamed polynomial fit: feed every observation with [`PolynomialStream::push`],
/// then start pass two with [`PolynomialStream::second_pass`].
#[derive(Debug, Clone)]
pub struct PolynomialStream {
    degree: usize,
    max_groups: usize,
    n: usize,
    sum_x: Dd,
    sum_y: Dd,
    lo: f64,
    hi: f64,
    first_y: Option<f64>,
    constant: bool,
    /// Distinct x in order of first appearance (None once there are more than `max_groups`).
    groups: Option<(HashMap<u64, usize>, Vec<Group>)>,
}

impl PolynomialStream {
    /// An empty fit of `degree` (checked when the fit is made, as [`super::polynomial`] does).
    pub fn new(degree: usize) -> Self {
        Self::with_max_groups(degree, MAX_GROUPS)
    }

    /// As [`PolynomialStream::new`], grouping at most `max_groups` distinct x (a test's knob).
    pub fn with_max_groups(degree: usize, max_groups: usize) -> Self {
        Self {
            degree,
            max_groups,
            n: 0,
            sum_x: Dd::ZERO,
            sum_y: Dd::ZERO,
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            first_y: None,
            constant: true,
            groups: Some((HashMap::new(), Vec::new())),
        }
    }

    /// Adds one observation (pass one).
    pub fn push(&mut self, x: f64, y: f64) {
        self.n += 1;
        self.sum_x += Dd::from_f64(x);
        self.sum_y += Dd::from_f64(y);
        self.lo = self.lo.min(x);
        self.hi = self.hi.max(x);
        match self.first_y {
            None => self.first_y = Some(y),
            Some(y0) => self.constant &= y == y0,
        }
        let Some((index, list)) = &mut self.groups else {
            return;
        };
        let key = if x == 0.0 { 0.0f64 } else { x }.to_bits();
        let i = match index.get(&key) {
            Some(&i) => i,
            None if list.len() < self.max_groups => {
                index.insert(key, list.len());
                list.push(Group {
                    x,
                    n: 0,
                    sum_y: Dd::ZERO,
                    mean_y: Dd::ZERO,
                    ss: Dd::ZERO,
                    dev: Dd::ZERO,
                });
                list.len() - 1
            }
            None => {
                self.groups = None;
                return;
            }
        };
        list[i].n += 1;
        list[i].sum_y += Dd::from_f64(y);
    }

    /// Ends pass one; pass two takes the same observations in the same order.
    pub fn second_pass(self) -> PolynomialSecondPass {
        let count = Dd::from_f64(self.n as f64);
        let centre = self.sum_x / count;
        let mean_y = self.sum_y / count;
        let p = self.degree + 1;
        let mut mode = match self.groups {
            Some((index, mut list)) => {
                for g in &mut list {
                    g.mean_y = g.sum_y / Dd::from_f64(g.n as f64);
                }
                Mode::Grouped { index, list }
            }
            None => {
                // The scale from the extremes (the exact one, over every x, comes in pass two).
                let (a, b) = (
                    (Dd::from_f64(self.lo) - centre).abs(),
                    (Dd::from_f64(self.hi) - centre).abs(),
                );
                let s = if b.hi > a.hi { b } else { a };
                Mode::Rows {
                    scale: if s.hi > 0.0 { s } else { Dd::ONE },
                    r: vec![Dd::ZERO; (p + 1) * (p + 1)],
                }
            }
        };
        if check_degree(self.degree).is_err() {
            // No accumulation for a degree the fit will refuse.
            mode = Mode::Grouped {
                index: HashMap::new(),
                list: Vec::new(),
            };
        }
        PolynomialSecondPass {
            first: FirstPass {
                degree: self.degree,
                n: self.n,
                lo: self.lo,
                hi: self.hi,
                first_y: self.first_y,
                constant: self.constant,
            },
            centre,
            mean_y,
            spread: Dd::ZERO,
            sst: Dd::ZERO,
            mode,
        }
    }
}

/// What pass one leaves for the fit.
#[derive(Debug, Clone)]
struct FirstPass {
    degree: usize,
    n: usize,
    lo: f64,
    hi: f64,
    first_y: Option<f64>,
    constant: bool,
}

/// How pass two gathers the fit.
#[derive(Debug, Clone)]
enum Mode {
    /// One weighted row per distinct x.
    Grouped {
        index: HashMap<u64, usize>,
        list: Vec<Group>,
    },
    /// The upper triangular factor of `[Z | y]`, (p + 1) x (p + 1) row-major, with the columns
    /// of Z powers of `(x - centre) / scale`.
    Rows { scale: Dd, r: Vec<Dd> },
}

/// Pass two of a streamed polynomial fit: feed the same observations again with
/// [`PolynomialSecondPass::push`], then [`PolynomialSecondPass::fit`].
#[derive(Debug, Clone)]
pub struct PolynomialSecondPass {
    first: FirstPass,
    centre: Dd,
    mean_y: Dd,
    spread: Dd,
    sst: Dd,
    mode: Mode,
}

impl PolynomialSecondPass {
    /// Adds one observation again (pass two, same order as pass one).
    pub fn push(&mut self, x: f64, y: f64) {
        let (xd, yd) = (Dd::from_f64(x), Dd::from_f64(y));
        // The same folds, in the same order, as the whole-vector fit's centre, scale and SST.
        let d = (xd - self.centre).abs();
        if d.hi > self.spread.hi {
            self.spread = d;
        }
        self.sst += (yd - self.mean_y).sqr();
        match &mut self.mode {
            Mode::Grouped { index, list } => {
                let key = if x == 0.0 { 0.0f64 } else { x }.to_bits();
                if let Some(&i) = index.get(&key) {
                    let g = &mut list[i];
                    let e = yd - g.mean_y;
                    g.ss += e.sqr();
                    g.dev += e;
                }
            }
            Mode::Rows { scale, r } => {
                let u = (xd - self.centre) / *scale;
                let q = self.first.degree + 2;
                let mut row = Vec::with_capacity(q);
                let mut pw = Dd::ONE;
                row.push(pw);
                for _ in 0..self.first.degree {
                    pw *= u;
                    row.push(pw);
                }
                row.push(yd);
                givens_fold(r, &mut row, q);
            }
        }
    }

    /// The fit: the same coefficients, standard errors, R^2, residual SD and intervals as
    /// [`super::polynomial`] on every observation (with an intercept), and the same errors;
    /// residuals and leverages are left empty.
    pub fn fit(self) -> Result<Fit, StatsError> {
        let FirstPass {
            degree,
            n,
            lo,
            hi,
            first_y,
            constant,
        } = self.first;
        check_degree(degree)?;
        if let (Some(y0), true) = (first_y, constant) {
            return Err(StatsError::Constant(format!(
                "the response is constant (every value is {y0}): a regression has nothing to explain"
            )));
        }
        let p = degree + 1;
        if n < p {
            return Err(StatsError::TooFewObservations {
                what: "a least-squares fit".into(),
                needed: p,
                found: n,
            });
        }
        let scale = if self.spread.hi > 0.0 {
            self.spread
        } else {
            Dd::ONE
        };
        let mut names = vec!["(Intercept)".to_string(), "x".to_string()];
        names.extend((2..=degree).map(|k| format!("x^{k}")));
        let mut ls = match self.mode {
            Mode::Grouped { list, .. } => grouped_solve(&list, self.centre, scale, p, &names)?,
            Mode::Rows { scale: s0, r } => rows_solve(r, s0 / scale, p, &names)?,
        };
        ls.n = n;
        Ok(assemble(Solved {
            names: &names,
            basis: Basis::Polynomial {
                centre: self.centre,
                scale,
                degree,
            },
            intercept: true,
            ls,
            n,
            sst: self.sst,
            x_range: Some((lo, hi)),
        }))
    }
}

/// Folds `row` (length `q`) into the upper triangular `r` (q x q, row-major) by Givens
/// rotations, so that `r' r` gains `row row'`.
fn givens_fold(r: &mut [Dd], row: &mut [Dd], q: usize) {
    for k in 0..q {
        let b = row[k];
        if b.hi == 0.0 {
            continue;
        }
        let a = r[k * q + k];
        let h = (a.sqr() + b.sqr()).sqrt();
        let (c, s) = (a / h, b / h);
        for j in k..q {
            let (rj, wj) = (r[k * q + j], row[j]);
            r[k * q + j] = c * rj + s * wj;
            row[j] = c * wj - s * rj;
        }
    }
}

/// The QR of one row per distinct x, weighted by sqrt(count), padded with zero rows to at least
/// p rows (a zero row changes no sum: with fewer distinct x than terms the fit is rank deficient
/// at the same term as the per-observation fit); the residual sum of squares then adds each
/// group's `sum (y - m)^2 + 2 (m - fit) sum (y - m)` (the identity
/// `sum (y - f)^2 = sum (y - m)^2 + 2 (m - f) sum (y - m) + n (m - f)^2` for any m).
fn grouped_solve(
    list: &[Group],
    centre: Dd,
    scale: Dd,
    p: usize,
    names: &[String],
) -> Result<qr::LeastSquares, StatsError> {
    let rows = list.len().max(p);
    let mut columns = vec![vec![Dd::ZERO; rows]; p];
    let mut y = vec![Dd::ZERO; rows];
    let mut weights = Vec::with_capacity(list.len());
    for (i, g) in list.iter().enumerate() {
        let w = Dd::from_f64(g.n as f64).sqrt();
        let u = (Dd::from_f64(g.x) - centre) / scale;
        let mut pw = Dd::ONE;
        columns[0][i] = w;
        for column in columns.iter_mut().skip(1) {
            pw *= u;
            column[i] = pw * w;
        }
        y[i] = g.mean_y * w;
        weights.push(w);
    }
    let mut ls = qr::solve(&columns, &y, names)?;
    let mut sse = ls.sse;
    for ((g, w), res) in list.iter().zip(&weights).zip(&ls.residuals) {
        sse += g.ss + Dd::from_f64(2.0) * (*res / *w) * g.dev;
    }
    ls.sse = sse;
    ls.residuals = Vec::new();
    Ok(ls)
}

/// The QR of the accumulated factor of `[Z | y]`, its power-k columns first multiplied by
/// `ratio^k` (the scale of the accumulation over the exact one); the residual sum of squares
/// is the square of its last diagonal entry.
fn rows_solve(
    mut r: Vec<Dd>,
    ratio: Dd,
    p: usize,
    names: &[String],
) -> Result<qr::LeastSquares, StatsError> {
    let q = p + 1;
    let mut factor = Dd::ONE;
    for k in 1..p {
        factor *= ratio;
        for i in 0..q {
            r[i * q + k] *= factor;
        }
    }
    let columns: Vec<Vec<Dd>> = (0..p)
        .map(|k| (0..p).map(|i| r[i * q + k]).collect())
        .collect();
    let y: Vec<Dd> = (0..p).map(|i| r[i * q + p]).collect();
    let mut ls = qr::solve(&columns, &y, names)?;
    ls.sse += r[p * q + p].sqr();
    ls.residuals = Vec::new();
    Ok(ls)
}

#[cfg(test)]
mod tests {
    use super::super::polynomial;
    use super::*;
    use crate::stats::strd::{self, Problem};
    use std::path::Path;

    fn rel(a: f64, b: f64) -> f64 {
        if a == b {
            0.0
        } else {
            (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
        }
    }

    fn streamed(x: &[f64], y: &[f64], degree: usize, max_groups: usize) -> Result<Fit, StatsError> {
        let mut s = PolynomialStream::with_max_groups(degree, max_groups);
        for (&a, &b) in x.iter().zip(y) {
            s.push(a, b);
        }
        let mut s = s.second_pass();
        for (&a, &b) in x.iter().zip(y) {
            s.push(a, b);
        }
        s.fit()
    }

    /// The streamed fit against the whole-vector one: every printed number within `tol`.
    fn assert_same(x: &[f64], y: &[f64], degree: usize, max_groups: usize, tol: f64) {
        let a = polynomial(x, y, degree, true).unwrap();
        let b = streamed(x, y, degree, max_groups).unwrap();
        assert_eq!((a.n, a.df_residual), (b.n, b.df_residual));
        let mut pairs = vec![
            (a.r_squared, b.r_squared),
            (a.adj_r_squared, b.adj_r_squared),
            (a.ss_regression, b.ss_regression),
        ];
        // An exact fit (Wampler1: no residual at all) leaves rounding noise, about 1e-26 of
        // the response, as its residual SD in both fits: then only that both are noise.
        let exact = a.ss_residual <= 1e-30 * a.ss_regression;
        if exact {
            assert!(
                b.ss_residual <= 1e-30 * b.ss_regression,
                "{}",
                b.ss_residual
            );
        } else {
            pairs.extend([
                (a.residual_sd, b.residual_sd),
                (a.f, b.f),
                (a.ss_residual, b.ss_residual),
            ]);
        }
        for (ca, cb) in a.coefficients.iter().zip(&b.coefficients) {
            assert_eq!(ca.term, cb.term);
            pairs.push((ca.estimate, cb.estimate));
            if !exact {
                pairs.extend([(ca.std_error, cb.std_error), (ca.p, cb.p)]);
            }
        }
        let (lo, hi) = a.x_range.unwrap();
        for k in 0..=4 {
            let x0 = lo + (hi - lo) * k as f64 / 4.0;
            let (pa, pb) = (a.predict(x0, 0.95).unwrap(), b.predict(x0, 0.95).unwrap());
            pairs.extend([(pa.fit, pb.fit), (pa.ci[0], pb.ci[0]), (pa.pi[1], pb.pi[1])]);
            let (ia, ib) = (a.inverse(pa.fit, 0.95), b.inverse(pa.fit, 0.95));
            // Charges relative to the data's range (an inverse at x = 0 is rounding noise).
            let mut xs = Vec::new();
            if let (Ok(ia), Ok(ib)) = (ia, ib) {
                xs.push((ia.x, ib.x));
                for (ea, eb) in [(ia.ci, ib.ci), (ia.pi, ib.pi)] {
                    assert_eq!(ea.is_some(), eb.is_some());
                    if let (Some(ea), Some(eb)) = (ea, eb) {
                        xs.extend([(ea[0], eb[0]), (ea[1], eb[1])]);
                    }
                }
            }
            for (u, v) in xs {
                assert!((u - v).abs() <= tol * u.abs().max(hi - lo), "{u} vs {v}");
            }
        }
        for (i, (u, v)) in pairs.iter().enumerate() {
            assert!(rel(*v, *u) <= tol, "pair {i}: {u} vs {v}");
        }
    }

    /// A log-like data set: three charges repeated, velocities with noise from a fixed LCG.
    fn repeated_charges(n: usize) -> (Vec<f64>, Vec<f64>) {
        let mut state: u64 = 20161;
        let mut noise = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let charges = [60.0, 80.0, 96.0];
        (0..n)
            .map(|i| {
                let c = charges[i % 3];
                (c, 445.0 + 6.0 * c - 0.01 * c * c + 16.0 * noise())
            })
            .unzip()
    }

    #[test]
    fn grouped_and_row_block_fits_equal_the_per_shot_fit() {
        let (x, y) = repeated_charges(3000);
        for degree in 1..=2 {
            assert_same(&x, &y, degree, MAX_GROUPS, 1e-12);
            assert_same(&x, &y, degree, 0, 1e-12);
        }
        // Continuous charges: every x distinct.
        let xc: Vec<f64> = (0..2000).map(|i| 40.0 + 0.03125 * i as f64).collect();
        let yc: Vec<f64> = xc.iter().zip(&y).map(|(c, v)| v + 0.5 * c).collect();
        for degree in 1..=3 {
            assert_same(&xc, &yc, degree, 100, 1e-12);
            assert_same(&xc, &yc, degree, MAX_GROUPS, 1e-12);
        }
    }

    #[test]
    fn errors_are_those_of_the_per_shot_fit() {
        let (x, y) = repeated_charges(30);
        for (degree, max_groups) in [(0, MAX_GROUPS), (21, MAX_GROUPS), (3, MAX_GROUPS)] {
            let a = polynomial(&x, &y, degree, true).unwrap_err().to_string();
            let b = streamed(&x, &y, degree, max_groups)
                .unwrap_err()
                .to_string();
            assert_eq!(a, b, "degree {degree}");
        }
        let flat = vec![812.5; 30];
        let a = polynomial(&x, &flat, 1, true).unwrap_err().to_string();
        assert_eq!(
            a,
            streamed(&x, &flat, 1, MAX_GROUPS).unwrap_err().to_string()
        );
        let a = polynomial(&x[..2], &y[..2], 2, true)
            .unwrap_err()
            .to_string();
        assert_eq!(a, streamed(&x[..2], &y[..2], 2, 0).unwrap_err().to_string());
        assert!(streamed(&[], &[], 1, MAX_GROUPS).is_err());
    }

    #[test]
    fn nist_polynomial_sets_streamed() {
        // NIST StRD Pontius (x repeated: each load twice), Filip (some x repeated) and
        // Wampler1-5 (x distinct): the streamed fit, grouped and row-block, against the
        // whole-vector fit on the same f64 data, and against the certified values at the
        // suite's LRE thresholds (the whole-vector fit reads exact decimals; f64 input here).
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/strd");
        for name in [
            "Pontius", "Filip", "Wampler1", "Wampler2", "Wampler3", "Wampler4", "Wampler5",
        ] {
            let set = strd::parse(&dir.join(format!("{name}.dat"))).unwrap();
            let Problem::Regression {
                y, x, parameters, ..
            } = &set.problem
            else {
                panic!("{name}: not a regression");
            };
            let xs: Vec<f64> = x[0].1.iter().map(|d| d.to_dd().to_f64()).collect();
            let ys: Vec<f64> = y.iter().map(|d| d.to_dd().to_f64()).collect();
            let degree = parameters - 1;
            // Filip's condition number (about 1e15 in the monomial basis) leaves f64 input
            // about 7 digits; the two fits still agree far below the certification threshold.
            let tol = if name == "Filip" { 1e-9 } else { 1e-12 };
            assert_same(&xs, &ys, degree, MAX_GROUPS, tol);
            assert_same(&xs, &ys, degree, 0, tol);
            let fit = streamed(&xs, &ys, degree, MAX_GROUPS).unwrap();
            for (i, c) in fit.coefficients.iter().enumerate() {
                let (_, certified) = set
                    .certified
                    .iter()
                    .find(|(label, _)| label == &format!("B{i} estimate"))
                    .unwrap();
                let lre = strd::lre(c.estimate, *certified);
                assert!(
                    lre >= strd::threshold(name, &set.problem),
                    "{name} B{i}: {lre}"
                );
            }
        }
    }
}
