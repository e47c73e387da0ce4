//! D- and I-optimal exact designs from a candidate set by Fedorov's exchange (Fedorov 1972;
//! the "modified" form of Cook & Nachtsheim 1980: each design point in turn is swapped for the
//! candidate that improves the criterion most), with seeded random starts, and the
//! prediction-variance profile of the result.
//!
//! Factors are `NAME=l1,l2,...`: all-numeric levels are a continuous factor coded linearly to
//! [-1, 1]; any other levels are categorical with orthonormal (Helmert) contrasts. The model is
//! main effects, main effects plus two-factor interactions, or the full quadratic (squares of
//! continuous factors with three or more levels). The candidate set is the full factorial of
//! the levels less the points that an exclusion matches (see [`Exclusion`] for the grammar).
//!
//! D-efficiency is `det(X'X / N)^(1/p)` (the definition of OApackage and JMP for coded
//! factors: 1 for an orthogonal two-level design); the I-criterion is the average over the
//! candidate set of the prediction variance `x' (X'X)^-1 x`. Exchanges use Sherman-Morrison
//! updates of `(X'X)^-1`; the final figures are recomputed from the design by QR.

use super::properties::{d_efficiency_of, helmert};
use super::DesignError;
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// One factor of an optimal design.
#[derive(Debug, Clone, PartialEq)]
pub struct OptFactor {
    /// Name.
    pub name: String,
    /// Level values as written.
    pub levels: Vec<String>,
    /// The numeric values when every level is a number (a continuous factor).
    pub numeric: Option<Vec<f64>>,
}

impl OptFactor {
    /// Parses `NAME=a,b,c` (at least two distinct levels).
    pub fn parse(spec: &str) -> Result<Self, DesignError> {
        let f = super::assign::Factor::parse(spec)?;
        let numeric: Option<Vec<f64>> = f.levels.iter().map(|l| l.parse::<f64>().ok()).collect();
        let numeric = numeric.filter(|v| v.iter().all(|x| x.is_finite()));
        Ok(Self {
            name: f.name,
            levels: f.levels,
            numeric,
        })
    }
    /// Coded value of level `l` of a continuous factor.
    fn coded(&self, l: usize) -> Option<f64> {
        let v = self.numeric.as_ref()?;
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        Some(if hi > lo {
            2.0 * (v[l] - lo) / (hi - lo) - 1.0
        } else {
            0.0
        })
    }
}

/// Which model the design is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// Intercept and main effects.
    Main,
    /// Main effects and every two-factor interaction.
    Interactions,
    /// Interactions plus the squares of continuous factors with three or more levels.
    Quadratic,
}

/// The optimality criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Criterion {
    /// Maximise det(X'X).
    D,
    /// Minimise the average prediction variance over the candidate set.
    I,
}

/// Comparison in an exclusion condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

/// An exclusion: points matching it are removed from the candidate set.
///
/// Grammar: `EXPR := CLAUSE ('|' CLAUSE)*`, `CLAUSE := COND ('&' COND)*`,
/// `COND := NAME OP VALUE` with OP one of `= == != < <= > >=`; `&` binds tighter than `|`.
/// `=`/`!=` compare level text (numerically when both sides are numbers); the order
/// comparisons need a numeric factor and a number. Example:
/// `nose=aluminium & velocity_m_s>900`.
#[derive(Debug, Clone, PartialEq)]
pub struct Exclusion {
    clauses: Vec<Vec<(usize, Op, String)>>,
    text: String,
}

fn parse_cond(
    c: &str,
    factors: &[OptFactor],
    text: &str,
) -> Result<(usize, Op, String), DesignError> {
    let bad = |why: String| DesignError::Spec(format!("--exclude '{text}': {why}"));
    let pos = c
        .find(|ch| "=!<>".contains(ch))
        .ok_or_else(|| bad(format!("'{}' has no comparison (= != < <= > >=)", c.trim())))?;
    let name = c[..pos].trim();
    let rest = &c[pos..];
    let (op, len) = [
        ("==", Op::Eq),
        ("!=", Op::Ne),
        ("<=", Op::Le),
        (">=", Op::Ge),
        ("=", Op::Eq),
        ("<", Op::Lt),
        (">", Op::Gt),
    ]
    .iter()
    .find(|(s, _)| rest.starts_with(s))
    .map(|&(s, o)| (o, s.len()))
    .ok_or_else(|| bad(format!("'{}': unknown comparison", c.trim())))?;
    let value = rest[len..].trim().to_string();
    if value.is_empty() {
        return Err(bad(format!("'{}' has no value", c.trim())));
    }
    let f = factors.iter().position(|f| f.name == name).ok_or_else(|| {
        let names: Vec<&str> = factors.iter().map(|f| f.name.as_str()).collect();
        bad(format!(
            "unknown factor '{name}'; factors are {}",
            names.join(", ")
        ))
    })?;
    let ordered = !matches!(op, Op::Eq | Op::Ne);
    if ordered && (factors[f].numeric.is_none() || value.parse::<f64>().is_err()) {
        return Err(bad(format!(
            "'{}': < <= > >= need a numeric factor and a number",
            c.trim()
        )));
    }
    Ok((f, op, value))
}

impl Exclusion {
    /// Parses an exclusion over these factors (errors name the expression and the part).
    pub fn parse(text: &str, factors: &[OptFactor]) -> Result<Self, DesignError> {
        let mut clauses = Vec::new();
        for clause in text.split('|') {
            let conds: Vec<(usize, Op, String)> = clause
                .split('&')
                .map(|c| parse_cond(c, factors, text))
                .collect::<Result<_, _>>()?;
            clauses.push(conds);
        }
        Ok(Self {
            clauses,
            text: text.to_string(),
        })
    }
    /// Whether the point (level indices) is excluded.
    pub fn matches(&self, factors: &[OptFactor], point: &[usize]) -> bool {
        self.clauses.iter().any(|conds| {
            conds.iter().all(|(f, op, v)| {
                let level = &factors[*f].levels[point[*f]];
                let num = factors[*f].numeric.as_ref().map(|n| n[point[*f]]);
                let rhs = v.parse::<f64>().ok();
                match (op, num, rhs) {
                    (Op::Eq, Some(a), Some(b)) => a == b,
                    (Op::Ne, Some(a), Some(b)) => a != b,
                    (Op::Eq, _, _) => level == v,
                    (Op::Ne, _, _) => level != v,
                    (Op::Lt, Some(a), Some(b)) => a < b,
                    (Op::Le, Some(a), Some(b)) => a <= b,
                    (Op::Gt, Some(a), Some(b)) => a > b,
                    (Op::Ge, Some(a), Some(b)) => a >= b,
                    _ => false,
                }
            })
        })
    }
    /// The expression as written.
    pub fn text(&self) -> &str {
        &self.text
    }
}

/// The main-effect columns of one point: the coded value of a continuous factor, the
/// Helmert contrasts of a categorical one.
fn main_columns(factors: &[OptFactor], point: &[usize]) -> Vec<Vec<f64>> {
    factors
        .iter()
        .zip(point)
        .map(|(f, &l)| match f.coded(l) {
            Some(x) => vec![x],
            None => helmert(f.levels.len())[l].clone(),
        })
        .collect()
}

/// The model row of one point (level indices).
pub fn model_row(factors: &[OptFactor], model: Model, point: &[usize]) -> Vec<f64> {
    let mains = main_columns(factors, point);
    let mut row = vec![1.0];
    for m in &mains {
        row.extend(m);
    }
    if model != Model::Main {
        for i in 0..mains.len() {
            for j in (i + 1)..mains.len() {
                for a in &mains[i] {
                    for b in &mains[j] {
                        row.push(a * b);
                    }
                }
            }
        }
    }
    if model == Model::Quadratic {
        for (f, &l) in factors.iter().zip(point) {
            if let (Some(x), true) = (f.coded(l), f.levels.len() >= 3) {
                row.push(x * x);
            }
        }
    }
    row
}

/// The candidate points (level indices) of the full factorial less the exclusions.
pub fn candidates(factors: &[OptFactor], exclusions: &[Exclusion]) -> Vec<Vec<usize>> {
    let mut pts: Vec<Vec<usize>> = vec![Vec::new()];
    for f in factors {
        pts = pts
            .into_iter()
            .flat_map(|p| {
                (0..f.levels.len()).map(move |l| {
                    let mut q = p.clone();
                    q.push(l);
                    q
                })
            })
            .collect();
    }
    pts.retain(|p| !exclusions.iter().any(|e| e.matches(factors, p)));
    pts
}

/// A request for an optimal design.
#[derive(Debug, Clone)]
pub struct Request {
    /// The factors.
    pub factors: Vec<OptFactor>,
    /// Points removed from the candidate set.
    pub exclusions: Vec<Exclusion>,
    /// Runs N.
    pub runs: usize,
    /// The model.
    pub model: Model,
    /// The criterion.
    pub criterion: Criterion,
    /// Seed of the random starts.
    pub seed: u64,
    /// Random starts.
    pub starts: usize,
}

/// Summary of the scaled prediction variance `N x'(X'X)^-1 x` over the candidate set.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct VarianceProfile {
    /// Smallest.
    pub min: f64,
    /// Mean (N times the I-criterion).
    pub mean: f64,
    /// Largest (G-criterion).
    pub max: f64,
    /// Quantiles at 0, 10, ..., 100 % of the candidate set (the fraction-of-design-space curve).
    pub quantiles: Vec<f64>,
}

/// A level as printed: a number for a continuous factor, else its text.
#[derive(Debug, Clone, Serialize, PartialEq)]
#[serde(untagged)]
pub enum LevelValue {
    /// A numeric level.
    Number(f64),
    /// A categorical level.
    Text(String),
}

/// An optimal exact design.
#[derive(Debug, Clone, Serialize)]
pub struct OptimalDesign {
    /// Runs N.
    pub runs: usize,
    /// The criterion optimised.
    pub criterion: Criterion,
    /// The model.
    pub model: Model,
    /// Factor names, in the order of the matrix columns.
    pub factors: Vec<String>,
    /// The runs, one row each, as level values.
    pub matrix: Vec<Vec<LevelValue>>,
    /// Model terms p.
    pub terms: usize,
    /// Candidate points after the exclusions.
    pub candidates: usize,
    /// D-efficiency det(X'X / N)^(1/p).
    pub d_efficiency: f64,
    /// Average prediction variance over the candidates, x'(X'X)^-1 x.
    pub i_criterion: f64,
    /// The scaled prediction-variance profile.
    pub prediction_variance: VarianceProfile,
    /// Level indices (0-based) of each run.
    pub points: Vec<Vec<usize>>,
}

/// The state of one exchange run.
struct Exchange<'a> {
    cand: &'a DMatrix<f64>,
    moments: &'a DMatrix<f64>,
    criterion: Criterion,
}

impl Exchange<'_> {
    fn row(&self, j: usize) -> DVector<f64> {
        self.cand.row(j).transpose()
    }

    fn info(&self, design: &[usize]) -> DMatrix<f64> {
        let p = self.cand.ncols();
        let mut m = DMatrix::zeros(p, p);
        for &j in design {
            let x = self.row(j);
            m += &x * x.transpose();
        }
        m
    }

    /// One pass over the design points; true when some swap improved the criterion.
    fn pass(&self, design: &mut [usize], ainv: &mut DMatrix<f64>) -> bool {
        let mut improved = false;
        let c = self.cand.nrows();
        for slot in design.iter_mut() {
            let xi = self.row(*slot);
            let axi = &*ainv * &xi;
            let di = xi.dot(&axi);
            if 1.0 - di <= 1e-10 {
                continue;
            }
            let a1 = &*ainv + (&axi * axi.transpose()) / (1.0 - di);
            let tr1 = (&a1 * self.moments).trace();
            let cur = match self.criterion {
                Criterion::D => 1.0,
                Criterion::I => (&*ainv * self.moments).trace(),
            };
            let mut best = (cur, None);
            for j in 0..c {
                if j == *slot {
                    continue;
                }
                let xj = self.row(j);
                let u = &a1 * &xj;
                let dj = xj.dot(&u);
                let value = match self.criterion {
                    // det ratio new / old.
                    Criterion::D => (1.0 - di) * (1.0 + dj),
                    Criterion::I => tr1 - (u.transpose() * self.moments * &u)[(0, 0)] / (1.0 + dj),
                };
                let better = match self.criterion {
                    Criterion::D => value > best.0 * (1.0 + 1e-9),
                    Criterion::I => value < best.0 * (1.0 - 1e-9),
                };
                if better {
                    best = (value, Some((j, u, dj)));
                }
            }
            if let Some((j, u, dj)) = best.1 {
                *ainv = &a1 - (&u * u.transpose()) / (1.0 + dj);
                *slot = j;
                improved = true;
            }
        }
        improved
    }
}

/// The model row of one point for main effects plus the two-factor interactions of the
/// given factor pairs only (each pair's columns the products of the two factors' columns).
pub fn model_row_pairs(
    factors: &[OptFactor],
    pairs: &[(usize, usize)],
    point: &[usize],
) -> Vec<f64> {
    let mains = main_columns(factors, point);
    let mut row = model_row(factors, Model::Main, point);
    for &(i, j) in pairs {
        for a in &mains[i] {
            for b in &mains[j] {
                row.push(a * b);
            }
        }
    }
    row
}

/// Finds the optimal exact design (see the module header).
pub fn optimal(req: &Request) -> Result<OptimalDesign, DesignError> {
    optimal_by(req, &|pt| model_row(&req.factors, req.model, pt))
}

/// Finds the optimal exact design for main effects plus the interactions of `pairs` (factor
/// index pairs); `req.model` is ignored.
pub fn optimal_with_pairs(
    req: &Request,
    pairs: &[(usize, usize)],
) -> Result<OptimalDesign, DesignError> {
    if let Some(&(i, j)) = pairs
        .iter()
        .find(|&&(i, j)| i == j || i >= req.factors.len() || j >= req.factors.len())
    {
        return Err(DesignError::Spec(format!(
            "interaction ({i}, {j}): expected two different factors"
        )));
    }
    let req = Request {
        model: if pairs.is_empty() {
            Model::Main
        } else {
            Model::Interactions
        },
        ..req.clone()
    };
    optimal_by(&req, &|pt| model_row_pairs(&req.factors, pairs, pt))
}

/// Most points of the candidate set (the full factorial of the levels, before exclusions):
/// each exchange pass scans them all for every run.
pub const MAX_CANDIDATES: usize = 100_000;
/// Most runs of an optimal design.
pub const MAX_RUNS: usize = 10_000;
/// Most random starts of the exchange.
pub const MAX_STARTS: usize = 1000;

/// Refuses a request beyond [`MAX_CANDIDATES`], [`MAX_RUNS`] or [`MAX_STARTS`] before any
/// point is built.
pub fn check_limits(req: &Request) -> Result<(), DesignError> {
    let full = req
        .factors
        .iter()
        .try_fold(1usize, |acc, f| acc.checked_mul(f.levels.len()))
        .filter(|&n| n <= MAX_CANDIDATES);
    if full.is_none() {
        return Err(DesignError::Spec(format!(
            "the full factorial of the levels ({}) has more than {MAX_CANDIDATES} candidate points",
            req.factors
                .iter()
                .map(|f| f.levels.len().to_string())
                .collect::<Vec<_>>()
                .join(" x ")
        )));
    }
    if req.runs > MAX_RUNS {
        return Err(DesignError::Spec(format!(
            "{} runs: expected at most {MAX_RUNS}",
            req.runs
        )));
    }
    if req.starts > MAX_STARTS {
        return Err(DesignError::Spec(format!(
            "{} starts: expected at most {MAX_STARTS}",
            req.starts
        )));
    }
    Ok(())
}

fn optimal_by(
    req: &Request,
    row: &dyn Fn(&[usize]) -> Vec<f64>,
) -> Result<OptimalDesign, DesignError> {
    check_limits(req)?;
    let pts = candidates(&req.factors, &req.exclusions);
    let p = row(&vec![0; req.factors.len()]).len();
    if pts.is_empty() {
        return Err(DesignError::Spec(
            "the exclusions remove every candidate point".into(),
        ));
    }
    let rows: Vec<Vec<f64>> = pts.iter().map(|pt| row(pt)).collect();
    let cand = DMatrix::from_fn(pts.len(), p, |r, c| rows[r][c]);
    let rank = cand.clone().svd(false, false).rank(1e-9 * pts.len() as f64);
    if rank < p {
        return Err(DesignError::Spec(format!(
            "the candidate set ({} points) supports only {rank} of the model's {p} terms: exclusions remove too much",
            pts.len()
        )));
    }
    if req.runs < p {
        return Err(DesignError::Spec(format!(
            "--runs {}: the model has {p} terms, so at least {p} runs are needed",
            req.runs
        )));
    }
    let moments = (cand.transpose() * &cand) / pts.len() as f64;
    let ex = Exchange {
        cand: &cand,
        moments: &moments,
        criterion: req.criterion,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(req.seed);
    let mut best: Option<(f64, Vec<usize>)> = None;
    for _ in 0..req.starts.max(1) {
        let mut design: Vec<usize> = (0..req.runs).map(|_| rng.gen_range(0..pts.len())).collect();
        // A small ridge makes a singular random start invertible; exchanges remove it.
        let m = ex.info(&design) + DMatrix::identity(p, p) * 1e-6;
        let Some(mut ainv) = m.try_inverse() else {
            continue;
        };
        for _ in 0..100 {
            if !ex.pass(&mut design, &mut ainv) {
                break;
            }
        }
        let Some(score) = score(&ex, &design) else {
            continue;
        };
        if best.as_ref().is_none_or(|(b, _)| score > *b) {
            best = Some((score, design));
        }
    }
    let (_, mut design) =
        best.ok_or_else(|| DesignError::Spec("no start gave an estimable design".into()))?;
    design.sort_unstable();
    let x = DMatrix::from_fn(req.runs, p, |r, c| cand[(design[r], c)]);
    let info_inv = (x.transpose() * &x)
        .try_inverse()
        .ok_or_else(|| DesignError::Spec("the design found is singular".into()))?;
    let mut spv: Vec<f64> = (0..pts.len())
        .map(|j| {
            let xj = cand.row(j).transpose();
            req.runs as f64 * xj.dot(&(&info_inv * &xj))
        })
        .collect();
    spv.sort_by(f64::total_cmp);
    let mean = spv.iter().sum::<f64>() / spv.len() as f64;
    let q = |f: f64| spv[((spv.len() - 1) as f64 * f).round() as usize];
    let matrix = design
        .iter()
        .map(|&j| {
            pts[j]
                .iter()
                .zip(&req.factors)
                .map(|(&l, f)| match &f.numeric {
                    Some(v) => LevelValue::Number(v[l]),
                    None => LevelValue::Text(f.levels[l].clone()),
                })
                .collect()
        })
        .collect();
    Ok(OptimalDesign {
        runs: req.runs,
        criterion: req.criterion,
        model: req.model,
        factors: req.factors.iter().map(|f| f.name.clone()).collect(),
        matrix,
        terms: p,
        candidates: pts.len(),
        d_efficiency: d_efficiency_of(&x),
        i_criterion: mean / req.runs as f64,
        prediction_variance: VarianceProfile {
            min: spv[0],
            mean,
            max: spv[spv.len() - 1],
            quantiles: (0..=10).map(|i| q(i as f64 / 10.0)).collect(),
        },
        points: design.iter().map(|&j| pts[j].clone()).collect(),
    })
}

/// Larger is better: log det for D, minus the average variance for I; `None` when singular.
fn score(ex: &Exchange, design: &[usize]) -> Option<f64> {
    let m = ex.info(design);
    match ex.criterion {
        Criterion::D => {
            let chol = m.cholesky()?;
            Some(chol.l().diagonal().iter().map(|v| 2.0 * v.ln()).sum())
        }
        Criterion::I => Some(-(m.try_inverse()? * ex.moments).trace()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(spec: &str) -> OptFactor {
        OptFactor::parse(spec).unwrap()
    }

    fn req(factors: Vec<OptFactor>, runs: usize, model: Model, criterion: Criterion) -> Request {
        Request {
            factors,
            exclusions: vec![],
            runs,
            model,
            criterion,
            seed: 1,
            starts: 10,
        }
    }

    #[test]
    fn limits_are_refused_before_any_point_is_built() {
        let big = OptFactor::parse(&format!(
            "a={}",
            (0..1000)
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(",")
        ))
        .unwrap();
        let req = Request {
            factors: vec![
                big.clone(),
                OptFactor {
                    name: "b".into(),
                    ..big
                },
            ],
            exclusions: Vec::new(),
            runs: 10,
            model: Model::Main,
            criterion: Criterion::D,
            seed: 1,
            starts: 1,
        };
        let e = optimal(&req).unwrap_err().to_string();
        assert!(e.contains("1000 x 1000") && e.contains("100000"), "{e}");
    }

    #[test]
    fn two_level_main_effects_in_eight_runs_are_orthogonal() {
        // Four 2-level factors, main effects, 8 runs: an orthogonal 2^(4-1) exists, D = 1.
        let fs = (0..4).map(|i| f(&format!("x{i}=-1,1"))).collect();
        let d = optimal(&req(fs, 8, Model::Main, Criterion::D)).unwrap();
        assert!((d.d_efficiency - 1.0).abs() < 1e-9, "{}", d.d_efficiency);
        // Every run's scaled prediction variance is p = 5 at most on an orthogonal design...
        // and the average of x'(X'X)^-1 x over the 16 corners is p / N = 5/8.
        assert!((d.i_criterion - 5.0 / 8.0).abs() < 1e-9);
    }

    #[test]
    fn quadratic_in_one_factor_puts_a_third_of_the_runs_at_each_level() {
        // D-optimal for y = b0 + b1 x + b2 x^2 on {-1, 0, 1} with N = 6: two runs at each
        // level (the classical result: equal weights 1/3 at -1, 0, 1). D = det(X'X/N)^(1/3)
        // with X'X/N = [[1, 0, 2/3], [0, 2/3, 0], [2/3, 0, 2/3]]: det = 2/3 * (2/3 - 4/9) = 4/27.
        let d = optimal(&req(
            vec![f("v=800,900,1000")],
            6,
            Model::Quadratic,
            Criterion::D,
        ))
        .unwrap();
        for l in 0..3 {
            assert_eq!(d.points.iter().filter(|p| p[0] == l).count(), 2);
        }
        assert!((d.d_efficiency - (4.0f64 / 27.0).powf(1.0 / 3.0)).abs() < 1e-9);
    }

    #[test]
    fn reaches_oapackage_doptimize_within_one_percent() {
        // OApackage 2.7.21 `Doptimize(arraydata_t(2, N, 0, k), 40, [1, 0, 0], 0)` run on this
        // machine (scripts/bench-oa prints the same): best D-efficiency of the main effects +
        // two-factor interaction model, det(X'X/N)^(1/p) with X coded -1/+1.
        for (n, k, theirs) in [
            (12, 4, 0.857776598672955),
            (16, 5, 1.0),
            (20, 5, 0.9513656920021777),
            (24, 6, 0.9170892831584698),
            (28, 6, 0.9337967157401689),
            (32, 7, 0.886799936718725),
        ] {
            let fs = (0..k).map(|i| f(&format!("x{i}=-1,1"))).collect();
            let mut r = req(fs, n, Model::Interactions, Criterion::D);
            r.starts = 40;
            let d = optimal(&r).unwrap();
            assert!(
                d.d_efficiency >= 0.99 * theirs,
                "N={n} k={k}: {} vs {theirs}",
                d.d_efficiency
            );
        }
    }

    #[test]
    fn exclusions_remove_points_and_bad_ones_are_named() {
        let fs = vec![f("nose=steel,aluminium"), f("velocity_m_s=800,900,1000")];
        let e = Exclusion::parse("nose=aluminium & velocity_m_s>900", &fs).unwrap();
        let c = candidates(&fs, &[e]);
        assert_eq!(c.len(), 5);
        assert!(!c.contains(&vec![1, 2]));
        let e = Exclusion::parse("nose = steel | velocity_m_s <= 800", &fs).unwrap();
        assert_eq!(candidates(&fs, &[e]).len(), 2);
        for bad in ["colour=red", "nose>steel", "velocity_m_s", "nose="] {
            let msg = Exclusion::parse(bad, &fs).unwrap_err().to_string();
            assert!(msg.contains(bad), "{msg}");
        }
    }
}
