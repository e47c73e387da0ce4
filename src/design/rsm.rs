//! Response-surface designs and the second-order fit: central composite designs (rotatable,
//! face-centred, orthogonally blocked axial distance), Box-Behnken designs, and the quadratic
//! model `y = b0 + sum b_i x_i + sum b_ii x_i^2 + sum_{i<j} b_ij x_i x_j` fitted by QR with its
//! stationary point, in coded and natural units. Coded levels are -1/+1 at the factorial
//! corners, 0 at the centre, +-alpha on the axes.
//!
//! Run counts and axial distances follow Montgomery, *Design and Analysis of Experiments*
//! (5th ed., 2001, section 11.4): CCD = F factorial + 2k axial + centre runs, rotatable alpha =
//! F^(1/4); orthogonal blocking in a factorial block (with n_f centre runs) and an axial block
//! (n_a centre runs) needs alpha = sqrt(F (2k + n_a) / (2 (F + n_f))). The factorial part is
//! the full 2^k for k <= 4 and the resolution-V (or higher) half fraction 2^(k-1) for k = 5..7.
//! Box-Behnken designs (Box & Behnken 1960) take a 2^2 (k = 3, 4, 5: every pair) or 2^3 (k = 6,
//! 7: blocks of a balanced incomplete block design) factorial on each block, the other factors
//! at 0.

use super::fractional::{minimum_aberration, Fraction};
use super::DesignError;
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::Serialize;

/// How the axial distance of a central composite design is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Alpha {
    /// alpha = F^(1/4): the prediction variance depends only on the distance from the centre.
    Rotatable,
    /// alpha = 1: axial runs on the faces of the cube (three levels per factor).
    Face,
    /// alpha that makes the factorial and axial blocks orthogonal to the block effect.
    Orthogonal,
}

/// A coded response-surface design.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SurfaceDesign {
    /// `ccd` or `bbd`.
    pub kind: String,
    /// Factors k.
    pub factors: usize,
    /// Runs in all.
    pub runs: usize,
    /// The axial distance (1 for Box-Behnken, whose runs sit on edge midpoints).
    pub alpha: f64,
    /// Centre runs.
    pub center: usize,
    /// Coded runs, one row each (standard order: factorial, axial, centre).
    pub matrix: Vec<Vec<f64>>,
    /// 1-based block of each run (all 1 unless orthogonally blocked).
    pub block: Vec<usize>,
}

/// Default centre runs of a CCD (Montgomery's uniform-precision choice, Table 11.? of the 5th
/// ed.: k = 2: 5, 3: 6, 4: 7, 5 (half fraction): 6, 6 (half): 9, 7 (half): 14).
pub fn default_ccd_center(k: usize) -> usize {
    match k {
        2 => 5,
        3 => 6,
        4 => 7,
        5 => 6,
        6 => 9,
        _ => 14,
    }
}

/// Default centre runs of a Box-Behnken design (Box & Behnken 1960: 3 for k = 3, 4; 6 beyond).
pub fn default_bbd_center(k: usize) -> usize {
    if k <= 4 {
        3
    } else {
        6
    }
}

fn factorial_part(k: usize) -> Result<Vec<Vec<f64>>, DesignError> {
    let f: Fraction = if k <= 4 {
        Fraction::new(k, &[])?
    } else {
        minimum_aberration(k, 1 << (k - 1))?
    };
    Ok(f.matrix()
        .into_iter()
        .map(|r| r.into_iter().map(f64::from).collect())
        .collect())
}

/// Most centre runs a design takes (`--center`): 2^64 - 1 overflowed the run count.
pub const MAX_CENTER_RUNS: usize = 1000;

/// Refuses more than [`MAX_CENTER_RUNS`] centre runs.
pub fn check_center(construction: &str, center: usize) -> Result<(), DesignError> {
    if center > MAX_CENTER_RUNS {
        return Err(DesignError::Parameters {
            construction: construction.into(),
            detail: format!("--center {center}: expected at most {MAX_CENTER_RUNS}"),
        });
    }
    Ok(())
}

/// A central composite design of `k` factors (2..=7) with `center` centre runs.
pub fn ccd(k: usize, alpha: Alpha, center: usize) -> Result<SurfaceDesign, DesignError> {
    check_center("central composite design", center)?;
    if !(2..=7).contains(&k) {
        return Err(DesignError::Parameters {
            construction: "central composite design".into(),
            detail: format!("{k} factors: expected 2 to 7"),
        });
    }
    let fact = factorial_part(k)?;
    let nf = fact.len() as f64;
    // Orthogonal blocking: two thirds of the centre runs (rounded up) in the factorial block.
    let c_fact = (2 * center).div_ceil(3);
    let c_axial = center - c_fact;
    let a = match alpha {
        Alpha::Rotatable => nf.powf(0.25),
        Alpha::Face => 1.0,
        Alpha::Orthogonal => {
            (nf * (2.0 * k as f64 + c_axial as f64) / (2.0 * (nf + c_fact as f64))).sqrt()
        }
    };
    let mut m = fact;
    let mut block = vec![1usize; m.len()];
    let blocked = alpha == Alpha::Orthogonal;
    if blocked {
        m.extend(std::iter::repeat_n(vec![0.0; k], c_fact));
        block.extend(std::iter::repeat_n(1, c_fact));
    }
    for i in 0..k {
        for s in [-a, a] {
            let mut r = vec![0.0; k];
            r[i] = s;
            m.push(r);
            block.push(if blocked { 2 } else { 1 });
        }
    }
    let rest = if blocked { c_axial } else { center };
    m.extend(std::iter::repeat_n(vec![0.0; k], rest));
    block.extend(std::iter::repeat_n(if blocked { 2 } else { 1 }, rest));
    Ok(SurfaceDesign {
        kind: "ccd".into(),
        factors: k,
        runs: m.len(),
        alpha: a,
        center,
        matrix: m,
        block,
    })
}

/// Box & Behnken (1960): the six blocks of three factors of the k = 6 design (a BIBD).
#[rustfmt::skip]
const BBD6_BLOCKS: [[usize; 3]; 6] = [[0, 1, 3], [1, 2, 4], [2, 3, 5], [0, 3, 4], [1, 4, 5], [0, 2, 5]];
/// The seven blocks of three factors of the k = 7 design (the Fano plane).
#[rustfmt::skip]
const BBD7_BLOCKS: [[usize; 3]; 7] = [[3, 4, 5], [0, 5, 6], [1, 4, 6], [0, 1, 3], [2, 3, 6], [1, 2, 5], [0, 2, 4]];

/// The blocks as vectors.
fn triples(blocks: &[[usize; 3]]) -> Vec<Vec<usize>> {
    blocks.iter().map(|b| b.to_vec()).collect()
}

/// The blocks of factors a Box-Behnken design runs factorials on (0-based factor indices).
fn bbd_blocks(k: usize) -> Option<Vec<Vec<usize>>> {
    match k {
        3..=5 => Some(
            (0..k)
                .flat_map(|i| ((i + 1)..k).map(move |j| vec![i, j]))
                .collect(),
        ),
        // Box & Behnken (1960), Table: k = 6 on a BIBD of six blocks of three.
        6 => Some(triples(&BBD6_BLOCKS)),
        // k = 7 on the Fano plane (seven blocks of three).
        7 => Some(triples(&BBD7_BLOCKS)),
        _ => None,
    }
}

/// A Box-Behnken design of `k` factors (3..=7) with `center` centre runs.
pub fn bbd(k: usize, center: usize) -> Result<SurfaceDesign, DesignError> {
    check_center("Box-Behnken design", center)?;
    let blocks = bbd_blocks(k).ok_or_else(|| DesignError::Parameters {
        construction: "Box-Behnken design".into(),
        detail: format!("{k} factors: expected 3 to 7"),
    })?;
    let mut m = Vec::new();
    for b in &blocks {
        for corner in 0..(1usize << b.len()) {
            let mut r = vec![0.0; k];
            for (i, &f) in b.iter().enumerate() {
                r[f] = if corner >> i & 1 == 1 { 1.0 } else { -1.0 };
            }
            m.push(r);
        }
    }
    m.extend(std::iter::repeat_n(vec![0.0; k], center));
    Ok(SurfaceDesign {
        kind: "bbd".into(),
        factors: k,
        runs: m.len(),
        alpha: 1.0,
        center,
        block: vec![1; m.len()],
        matrix: m,
    })
}

/// The second-order model matrix of coded runs: 1, x_i, x_i^2, then x_i x_j (i < j).
pub fn quadratic_matrix(x: &[Vec<f64>]) -> DMatrix<f64> {
    let k = x.first().map_or(0, |r| r.len());
    let p = 1 + 2 * k + k * (k - 1) / 2;
    DMatrix::from_fn(x.len(), p, |r, c| {
        let row = &x[r];
        if c == 0 {
            1.0
        } else if c <= k {
            row[c - 1]
        } else if c <= 2 * k {
            row[c - k - 1].powi(2)
        } else {
            let mut t = c - 2 * k - 1;
            for i in 0..k {
                let w = k - 1 - i;
                if t < w {
                    return row[i] * row[i + 1 + t];
                }
                t -= w;
            }
            unreachable!("column index within the model")
        }
    })
}

/// The coding of one factor: natural = centre + half_range * coded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Coding {
    /// The natural value at coded 0.
    pub centre: f64,
    /// The natural distance from coded 0 to coded 1.
    pub half_range: f64,
}

impl Coding {
    /// The coding that puts `low` at -1 and `high` at +1.
    pub fn from_low_high(low: f64, high: f64) -> Self {
        Self {
            centre: (low + high) / 2.0,
            half_range: (high - low) / 2.0,
        }
    }
    /// Coded value of a natural one.
    pub fn code(&self, natural: f64) -> f64 {
        (natural - self.centre) / self.half_range
    }
    /// Natural value of a coded one.
    pub fn natural(&self, coded: f64) -> f64 {
        self.centre + self.half_range * coded
    }
}

/// A fitted second-order model with its stationary point.
#[derive(Debug, Clone, Serialize)]
pub struct QuadraticFit {
    /// Coded coefficients: b0, b_1..b_k, b_11..b_kk, then b_ij (i < j) in order.
    pub coefficients: Vec<f64>,
    /// Residual sum of squares.
    pub residual_ss: f64,
    /// Residual degrees of freedom.
    pub residual_df: usize,
    /// Stationary point in coded units (absent when B is singular).
    pub stationary_coded: Option<Vec<f64>>,
    /// Stationary point in natural units.
    pub stationary_natural: Option<Vec<f64>>,
    /// Predicted response at the stationary point.
    pub stationary_response: Option<f64>,
    /// Eigenvalues of B (canonical analysis): all < 0 maximum, all > 0 minimum, mixed saddle.
    pub eigenvalues: Vec<f64>,
    /// `maximum`, `minimum` or `saddle`.
    pub nature: String,
    /// The same model in natural units: intercept, linear, squares, cross products (same order).
    pub natural_coefficients: Vec<f64>,
}

/// Errors of the quadratic fit.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// Fewer runs than model terms, or a rank-deficient design.
    #[error("the second-order model has {terms} terms but the {runs} runs estimate only {rank}")]
    NotEstimable {
        /// Terms p.
        terms: usize,
        /// Runs N.
        runs: usize,
        /// Rank reached.
        rank: usize,
    },
    /// Mismatched lengths.
    #[error("{0}")]
    Shape(String),
}

/// Fits the second-order model to coded runs `x` and responses `y` by Householder QR, and finds
/// the stationary point `x_s = -B^-1 b / 2` and the eigenvalues of B; `coding` maps to natural
/// units (one per factor).
pub fn fit_quadratic(
    x: &[Vec<f64>],
    y: &[f64],
    coding: &[Coding],
) -> Result<QuadraticFit, FitError> {
    let k = x.first().map_or(0, |r| r.len());
    if x.len() != y.len() || coding.len() != k || x.iter().any(|r| r.len() != k) {
        return Err(FitError::Shape(format!(
            "{} runs, {} responses, {} codings for {k} factors",
            x.len(),
            y.len(),
            coding.len()
        )));
    }
    let xm = quadratic_matrix(x);
    let (n, p) = xm.shape();
    let qr = xm.clone().qr();
    let r = qr.r();
    let scale = (0..p.min(n)).map(|i| r[(i, i)].abs()).fold(0.0, f64::max);
    let rank = (0..p.min(n))
        .filter(|&i| r[(i, i)].abs() > 1e-10 * scale.max(1.0))
        .count();
    if n < p || rank < p {
        return Err(FitError::NotEstimable {
            terms: p,
            runs: n,
            rank,
        });
    }
    let yv = DVector::from_column_slice(y);
    let qty = qr.q().transpose() * &yv;
    let b = r
        .solve_upper_triangular(&qty.rows(0, p).into_owned())
        .ok_or(FitError::NotEstimable {
            terms: p,
            runs: n,
            rank,
        })?;
    let resid = &yv - &xm * &b;
    let coefficients: Vec<f64> = b.iter().copied().collect();
    let lin = DVector::from_fn(k, |i, _| coefficients[1 + i]);
    let bmat = b_matrix(&coefficients, k);
    let eig = SymmetricEigen::new(bmat.clone());
    let eigenvalues: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    let nature = if eigenvalues.iter().all(|&v| v < 0.0) {
        "maximum"
    } else if eigenvalues.iter().all(|&v| v > 0.0) {
        "minimum"
    } else {
        "saddle"
    };
    let xs = bmat.clone().lu().solve(&(-0.5 * &lin));
    let stationary_response = xs.as_ref().map(|s| coefficients[0] + 0.5 * lin.dot(s));
    let stationary_coded: Option<Vec<f64>> = xs.map(|s| s.iter().copied().collect());
    let stationary_natural = stationary_coded
        .as_ref()
        .map(|s| s.iter().zip(coding).map(|(v, c)| c.natural(*v)).collect());
    Ok(QuadraticFit {
        residual_ss: resid.norm_squared(),
        residual_df: n - p,
        natural_coefficients: to_natural(&coefficients, coding),
        coefficients,
        stationary_coded,
        stationary_natural,
        stationary_response,
        eigenvalues,
        nature: nature.into(),
    })
}

/// B: b_ii on the diagonal, b_ij / 2 off it.
fn b_matrix(c: &[f64], k: usize) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(k, k);
    let mut at = 1 + 2 * k;
    for i in 0..k {
        m[(i, i)] = c[1 + k + i];
        for j in (i + 1)..k {
            m[(i, j)] = c[at] / 2.0;
            m[(j, i)] = c[at] / 2.0;
            at += 1;
        }
    }
    m
}

/// Rewrites coded coefficients in natural units by substituting x_i = (X_i - c_i) / h_i.
fn to_natural(c: &[f64], coding: &[Coding]) -> Vec<f64> {
    let k = coding.len();
    let mut out = vec![0.0; c.len()];
    // Linear and square terms: b_i (X - c)/h and b_ii (X - c)^2 / h^2.
    out[0] = c[0];
    for i in 0..k {
        let (ci, hi) = (coding[i].centre, coding[i].half_range);
        out[0] += -c[1 + i] * ci / hi + c[1 + k + i] * ci * ci / (hi * hi);
        out[1 + i] += c[1 + i] / hi - 2.0 * c[1 + k + i] * ci / (hi * hi);
        out[1 + k + i] += c[1 + k + i] / (hi * hi);
    }
    let mut at = 1 + 2 * k;
    for i in 0..k {
        for j in (i + 1)..k {
            let (ci, hi, cj, hj) = (
                coding[i].centre,
                coding[i].half_range,
                coding[j].centre,
                coding[j].half_range,
            );
            let b = c[at] / (hi * hj);
            out[at] += b;
            out[1 + i] -= b * cj;
            out[1 + j] -= b * ci;
            out[0] += b * ci * cj;
            at += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn textbook_run_counts_and_axial_distances() {
        // Montgomery (2001) section 11.4: k = 3 rotatable CCD, 8 + 6 + 6 = 20 runs, alpha 1.682.
        let c = ccd(3, Alpha::Rotatable, 6).unwrap();
        assert_eq!(c.runs, 20);
        assert!((c.alpha - 1.682).abs() < 5e-4, "{}", c.alpha);
        // k = 2: alpha = 4^(1/4) = 1.414; k = 4: 16^(1/4) = 2.
        assert!((ccd(2, Alpha::Rotatable, 5).unwrap().alpha - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(ccd(4, Alpha::Rotatable, 7).unwrap().alpha, 2.0);
        // Orthogonal blocks for k = 3 with 4 + 2 centre runs: alpha = sqrt(8 * 8 / 24) = 1.633.
        let o = ccd(3, Alpha::Orthogonal, 6).unwrap();
        assert!((o.alpha - (64.0f64 / 24.0).sqrt()).abs() < 1e-12);
        assert_eq!(o.block.iter().filter(|&&b| b == 1).count(), 12);
        assert_eq!(ccd(3, Alpha::Face, 6).unwrap().alpha, 1.0);
        // Box-Behnken: k = 3 gives 12 + 3 = 15, k = 4 gives 24 + 3 = 27, k = 5 gives 40 + 6 = 46,
        // k = 6 gives 48 + 6 = 54 (Box & Behnken 1960).
        assert_eq!(bbd(3, 3).unwrap().runs, 15);
        assert_eq!(bbd(4, 3).unwrap().runs, 27);
        assert_eq!(bbd(5, 6).unwrap().runs, 46);
        assert_eq!(bbd(6, 6).unwrap().runs, 54);
        assert!(ccd(1, Alpha::Face, 1).is_err() && bbd(2, 1).is_err());
    }

    #[test]
    fn orthogonal_blocking_makes_the_block_column_orthogonal_to_the_model() {
        // With the orthogonal alpha, the centred block indicator is orthogonal to every
        // column of the second-order model (the condition that defines the alpha).
        let o = ccd(3, Alpha::Orthogonal, 6).unwrap();
        let x = quadratic_matrix(&o.matrix);
        let n = o.runs as f64;
        let mean = o.block.iter().filter(|&&b| b == 1).count() as f64 / n;
        for c in 1..x.ncols() {
            let col_mean = x.column(c).sum() / n;
            let dot: f64 = (0..o.runs)
                .map(|r| (f64::from(u8::from(o.block[r] == 1)) - mean) * (x[(r, c)] - col_mean))
                .sum();
            assert!(dot.abs() < 1e-9, "column {c}: {dot}");
        }
    }

    #[test]
    fn montgomery_chemical_process_ccd() {
        // Montgomery, Design and Analysis of Experiments, 5th ed. (2001), Example 11-1 p. 431
        // (also reliawiki.org "Central Composite Response Surface Method"): time 80-90 min,
        // temperature 170-180 F, alpha 1.414, five centre runs. Published: yield =
        // -1430.52285 + 7.80749 time + 13.27053 temp - 0.05505 time^2 - 0.04005 temp^2
        // + 0.01 time temp; maximum 80.21 at time 87 min (86.95), temperature 176.5 F (176.53).
        // The book's coded runs use alpha = 1.414; the natural equation above (DOE++ on the
        // same example) comes from alpha = sqrt(2) exactly (its intercept is sensitive to that).
        let fit = |a: f64| {
            let runs = [
                (-1.0, -1.0, 76.5),
                (-1.0, 1.0, 77.0),
                (1.0, -1.0, 78.0),
                (1.0, 1.0, 79.5),
                (0.0, 0.0, 79.9),
                (0.0, 0.0, 80.3),
                (0.0, 0.0, 80.0),
                (0.0, 0.0, 79.7),
                (0.0, 0.0, 79.8),
                (a, 0.0, 78.4),
                (-a, 0.0, 75.6),
                (0.0, a, 78.5),
                (0.0, -a, 77.0),
            ];
            let x: Vec<Vec<f64>> = runs.iter().map(|r| vec![r.0, r.1]).collect();
            let y: Vec<f64> = runs.iter().map(|r| r.2).collect();
            let coding = [
                Coding::from_low_high(80.0, 90.0),
                Coding::from_low_high(170.0, 180.0),
            ];
            fit_quadratic(&x, &y, &coding).unwrap()
        };
        // Natural coefficients in the order 1, time, temp, time^2, temp^2, time*temp.
        let want = [-1430.52285, 7.80749, 13.27053, -0.05505, -0.04005, 0.01];
        for (got, w) in fit(2f64.sqrt()).natural_coefficients.iter().zip(want) {
            assert!((got - w).abs() <= 1e-5 * w.abs().max(1.0), "{got} vs {w}");
        }
        let f = fit(1.414);
        // Coded: 79.94 + 0.995 x1 + 0.515 x2 - 1.376 x1^2 - 1.001 x2^2 + 0.250 x1 x2.
        let coded = [79.94, 0.995, 0.515, -1.376, -1.001, 0.250];
        for (got, w) in f.coefficients.iter().zip(coded) {
            assert!((got - w).abs() < 0.0015, "{got} vs {w}");
        }
        let s = f.stationary_natural.unwrap();
        assert!(
            (s[0] - 86.95).abs() < 0.01 && (s[1] - 176.53).abs() < 0.01,
            "{s:?}"
        );
        assert!((f.stationary_response.unwrap() - 80.21).abs() < 0.005);
        assert_eq!(f.nature, "maximum");
        assert_eq!(f.residual_df, 7);
        // The published residual sum of squares, 0.50 (ANOVA table of the example).
        assert!((f.residual_ss - 0.50).abs() < 0.005, "{}", f.residual_ss);
    }
}
