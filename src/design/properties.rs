//! Properties of any array (catalogue, constructed or read from a user's file): strength, balance,
//! pairwise orthogonality, GWLP, resolution, main-effects D-efficiency and distinct runs.
//!
//! Strength, resolution and GWLP come exactly from the distance distribution (see [`super::gwlp`],
//! computed once per call); the counting check [`has_strength_by_counting`] is the independent
//! brute-force definition used by the tests. This module uses `gwlp`; `gwlp` uses nothing here.

use super::array::OrthogonalArray;
use super::gwlp;
use nalgebra::DMatrix;
use serde::Serialize;

/// Everything `oa verify` reports about an array.
#[derive(Debug, Clone, Serialize)]
pub struct Properties {
    /// Number of runs N.
    pub runs: usize,
    /// Number of columns k.
    pub columns: usize,
    /// Level count of each column.
    pub levels: Vec<usize>,
    /// Strength t: every t columns hold every level combination equally often.
    pub strength: usize,
    /// Every column holds each of its levels equally often.
    pub balanced: bool,
    /// 1-based columns that are not balanced.
    pub unbalanced_columns: Vec<usize>,
    /// Every pair of columns holds every level pair equally often.
    pub orthogonal: bool,
    /// 1-based pairs of columns that are not orthogonal.
    pub non_orthogonal_pairs: Vec<(usize, usize)>,
    /// Generalized word-length pattern, A_0 = 1 first (Xu & Wu 2001), rounded from the exact values.
    pub gwlp: Vec<f64>,
    /// The same pattern exactly, each A_j as `p` or `p/q`.
    pub gwlp_exact: Vec<String>,
    /// Resolution: the smallest j >= 1 with A_j > 0, decided exactly (absent when every A_j is 0).
    pub resolution: Option<usize>,
    /// Main-effects D-efficiency with orthonormal (Helmert) contrasts, 1 for an orthogonal array.
    pub d_efficiency: f64,
    /// Number of distinct runs.
    pub distinct_rows: usize,
}

/// The array stored column by column, for counting.
fn columns_of(a: &OrthogonalArray) -> Vec<Vec<u8>> {
    (0..a.columns()).map(|c| a.column(c)).collect()
}

/// Whether the columns `cols` hold every level combination equally often (mixed-radix counts).
fn uniform(a: &OrthogonalArray, cols: &[&[u8]], levels: &[usize]) -> bool {
    let cells: usize = levels.iter().product();
    if cells == 0 || a.runs() % cells != 0 {
        return false;
    }
    let want = a.runs() / cells;
    let mut counts = vec![0usize; cells];
    for r in 0..a.runs() {
        let mut idx = 0;
        for (c, &s) in cols.iter().zip(levels) {
            idx = idx * s + c[r] as usize;
        }
        counts[idx] += 1;
        if counts[idx] > want {
            return false;
        }
    }
    true
}

/// Brute force: every t-subset of columns holds every level combination equally often.
pub fn has_strength_by_counting(a: &OrthogonalArray, t: usize) -> bool {
    if t == 0 {
        return true;
    }
    if t > a.columns() {
        return false;
    }
    let cols = columns_of(a);
    let mut idx: Vec<usize> = (0..t).collect();
    loop {
        let sel: Vec<&[u8]> = idx.iter().map(|&c| cols[c].as_slice()).collect();
        let lv: Vec<usize> = idx.iter().map(|&c| a.levels()[c] as usize).collect();
        if !uniform(a, &sel, &lv) {
            return false;
        }
        // Next t-subset in lexicographic order.
        let k = a.columns();
        let mut i = t;
        while i > 0 && idx[i - 1] == k - t + i - 1 {
            i -= 1;
        }
        if i == 0 {
            return true;
        }
        idx[i - 1] += 1;
        for j in i..t {
            idx[j] = idx[j - 1] + 1;
        }
    }
}

/// The strength by counting alone (largest t passing [`has_strength_by_counting`]).
pub fn strength_by_counting(a: &OrthogonalArray) -> usize {
    (1..=a.columns())
        .take_while(|&t| has_strength_by_counting(a, t))
        .last()
        .unwrap_or(0)
}

/// 1-based columns whose levels are not equally frequent.
pub fn unbalanced_columns(a: &OrthogonalArray) -> Vec<usize> {
    let cols = columns_of(a);
    (0..a.columns())
        .filter(|&c| !uniform(a, &[&cols[c]], &[a.levels()[c] as usize]))
        .map(|c| c + 1)
        .collect()
}

/// 1-based pairs of columns that do not hold every level pair equally often.
pub fn non_orthogonal_pairs(a: &OrthogonalArray) -> Vec<(usize, usize)> {
    let cols = columns_of(a);
    let mut out = Vec::new();
    for i in 0..a.columns() {
        for j in (i + 1)..a.columns() {
            let lv = [a.levels()[i] as usize, a.levels()[j] as usize];
            if !uniform(a, &[&cols[i], &cols[j]], &lv) {
                out.push((i + 1, j + 1));
            }
        }
    }
    out
}

/// Orthonormal Helmert contrasts for s levels: `s - 1` columns, each with mean 0 and mean square
/// 1 over equally frequent levels. Row `l` gives the contrast values of level `l`.
pub fn helmert(s: usize) -> Vec<Vec<f64>> {
    (0..s)
        .map(|l| {
            (1..s)
                .map(|m| {
                    let a = (s as f64 / (m * (m + 1)) as f64).sqrt();
                    match l.cmp(&m) {
                        std::cmp::Ordering::Less => a,
                        std::cmp::Ordering::Equal => -(m as f64) * a,
                        std::cmp::Ordering::Greater => 0.0,
                    }
                })
                .collect()
        })
        .collect()
}

/// The main-effects model matrix: intercept, then Helmert contrasts of every column.
pub fn main_effects_matrix(a: &OrthogonalArray) -> DMatrix<f64> {
    let contrasts: Vec<Vec<Vec<f64>>> = a.levels().iter().map(|&s| helmert(s as usize)).collect();
    let p = 1 + a.levels().iter().map(|&s| s as usize - 1).sum::<usize>();
    DMatrix::from_fn(a.runs(), p, |r, j| {
        if j == 0 {
            return 1.0;
        }
        let mut j = j - 1;
        for (c, con) in contrasts.iter().enumerate() {
            let w = con[0].len();
            if j < w {
                return con[a.level(r, c) as usize][j];
            }
            j -= w;
        }
        0.0
    })
}

/// Main-effects D-efficiency `det(X'X / N)^(1/p)`, through the QR factor of X (no normal
/// equations): `det(X'X) = prod R_ii^2`. Zero when the model is not estimable (p > N or rank loss).
pub fn d_efficiency(a: &OrthogonalArray) -> f64 {
    d_efficiency_of(&main_effects_matrix(a))
}

/// D-efficiency `det(X'X / N)^(1/p)` of any model matrix X (N x p), through its QR factor;
/// zero when p > N or X loses rank.
pub fn d_efficiency_of(x: &DMatrix<f64>) -> f64 {
    let (n, p) = x.shape();
    if p > n {
        return 0.0;
    }
    let r = x.clone().qr().r();
    let mut log_sum = 0.0;
    for i in 0..p {
        let d = r[(i, i)].abs();
        if d < 1e-10 * (n as f64).sqrt() {
            return 0.0;
        }
        log_sum += 2.0 * d.ln();
    }
    ((log_sum - p as f64 * (n as f64).ln()) / p as f64).exp()
}

/// Number of distinct runs.
pub fn distinct_rows(a: &OrthogonalArray) -> usize {
    let mut rows: Vec<&[u8]> = (0..a.runs()).map(|r| a.row(r)).collect();
    rows.sort_unstable();
    rows.dedup();
    rows.len()
}

/// Computes every property. Pair and column lists are skipped (known empty) at strength >= 2.
pub fn properties(a: &OrthogonalArray) -> Properties {
    let g = gwlp::Gwlp::of(a);
    let strength = g.strength();
    let (unbalanced, pairs) = if strength >= 2 {
        (Vec::new(), Vec::new())
    } else {
        (unbalanced_columns(a), non_orthogonal_pairs(a))
    };
    Properties {
        runs: a.runs(),
        columns: a.columns(),
        levels: a.levels().iter().map(|&s| s as usize).collect(),
        strength,
        balanced: unbalanced.is_empty(),
        unbalanced_columns: unbalanced,
        orthogonal: pairs.is_empty(),
        non_orthogonal_pairs: pairs,
        resolution: g.resolution(),
        gwlp: g.values(),
        gwlp_exact: g.exact_strings(),
        // Strength 2 makes the orthonormal contrasts mutually orthogonal (X'X = N I), so D = 1
        // exactly; the QR (O(N p^2), 9e10 flops for OA(4096, 65, 64, 2)) is only needed below.
        d_efficiency: if strength >= 2 { 1.0 } else { d_efficiency(a) },
        distinct_rows: distinct_rows(a),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helmert_contrasts_are_orthonormal_over_levels() {
        for s in 2..=7 {
            let h = helmert(s);
            for i in 0..s - 1 {
                for j in 0..s - 1 {
                    let dot: f64 = (0..s).map(|l| h[l][i] * h[l][j]).sum::<f64>() / s as f64;
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!((dot - want).abs() < 1e-12, "s={s} i={i} j={j} dot={dot}");
                }
                let mean: f64 = (0..s).map(|l| h[l][i]).sum::<f64>();
                assert!(mean.abs() < 1e-12);
            }
        }
    }

    #[test]
    fn balanced_but_not_orthogonal_is_caught() {
        // Two copies of one balanced 2-level column: each balanced, the pair not orthogonal.
        let a = OrthogonalArray::new("bad", vec![2, 2], vec![0, 0, 0, 0, 1, 1, 1, 1]).unwrap();
        let p = properties(&a);
        assert!(p.balanced);
        assert!(!p.orthogonal);
        assert_eq!(p.non_orthogonal_pairs, vec![(1, 2)]);
        assert_eq!(p.strength, 1);
        assert_eq!(p.d_efficiency, 0.0);
    }
}
