//! The generalized word-length pattern (Xu & Wu 2001) of a mixed-level array, computed exactly
//! through the MacWilliams-type identity from the distance distribution between runs, and the
//! strength and resolution that follow from it (strength t exactly when A_1 = ... = A_t = 0;
//! resolution the first j with A_j > 0).
//!
//! Columns are grouped by level count s_g (k_g columns each). With n(d) the number of ordered
//! pairs of runs (a run with itself included) that differ in d_g columns of every group g,
//! `N^2 A_j = sum_d n(d) * sum_{j_1 + ... = j} prod_g P_{j_g}(d_g; k_g, s_g)`, where
//! `P_j(x; k, s) = sum_l (-1)^l (s-1)^(j-l) C(x, l) C(k-x, j-l)` are the Krawtchouk polynomials.
//! Every sum is done in arbitrary-precision integers (`num-bigint`): the Krawtchouk values grow
//! like C(k, k/2) (s-1)^(k/2), past `i128` from about 120 two-level columns and past `f64` from
//! about 1000, so no fixed width would hold the high orders. The result is the exact rational
//! `N^2 A_j / N^2` ([`Gwlp::exact`]); the `f64` view is rounded from it.
//!
//! Cost: O(N^2 k) byte comparisons for the distances (they vectorise and run in parallel), then
//! for each distinct distance vector (few: a regular array has a handful) one Krawtchouk column
//! per group and a convolution over the groups. The transform never touches distances that no
//! pair of runs has.

use super::array::OrthogonalArray;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{ToPrimitive, Zero};
use rayon::prelude::*;
use std::collections::HashMap;

/// The exact generalized word-length pattern of one array.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Gwlp {
    /// N^2 * A_j for j = 0..=k (integers).
    counts: Vec<BigInt>,
    /// N^2.
    runs_squared: BigInt,
}

impl Gwlp {
    /// Computes the pattern of an array.
    pub fn of(a: &OrthogonalArray) -> Self {
        let n = a.runs() as u64;
        Self {
            counts: word_counts(a),
            runs_squared: BigInt::from(n) * BigInt::from(n),
        }
    }
    /// The exact A_j (j = 0..=k) as reduced fractions.
    pub fn exact(&self) -> Vec<BigRational> {
        self.counts
            .iter()
            .map(|c| BigRational::new(c.clone(), self.runs_squared.clone()))
            .collect()
    }
    /// The exact A_j written as `p` or `p/q` (for JSON, where `f64` would round).
    pub fn exact_strings(&self) -> Vec<String> {
        self.exact().iter().map(|r| r.to_string()).collect()
    }
    /// A_j rounded to the nearest `f64` (infinite only beyond 1.8e308).
    pub fn values(&self) -> Vec<f64> {
        self.exact()
            .iter()
            .map(|r| r.to_f64().unwrap_or(f64::INFINITY))
            .collect()
    }
    /// The strength: the largest t with A_1 = ... = A_t = 0 (exact).
    pub fn strength(&self) -> usize {
        self.counts
            .iter()
            .skip(1)
            .position(|c| !c.is_zero())
            .unwrap_or(self.counts.len() - 1)
    }
    /// The resolution: the first j >= 1 with A_j > 0 (exact); `None` when every A_j is 0.
    pub fn resolution(&self) -> Option<usize> {
        self.counts
            .iter()
            .skip(1)
            .position(|c| !c.is_zero())
            .map(|j| j + 1)
    }
}

/// The Krawtchouk values P_j(x; k, s) for j = 0..=k at one x, by the three-term recurrence in j
/// `(j+1) P_{j+1} = ((k-j)(s-1) + j - s x) P_j - (s-1)(k-j+1) P_{j-1}` (the division is exact).
fn krawtchouk_column(k: usize, s: usize, x: usize) -> Vec<BigInt> {
    let (ki, si, xi) = (k as i64, s as i64, x as i64);
    let mut col = Vec::with_capacity(k + 1);
    col.push(BigInt::from(1));
    if k == 0 {
        return col;
    }
    col.push(BigInt::from(ki * (si - 1) - si * xi));
    for j in 1..k {
        let ji = j as i64;
        let a = (ki - ji) * (si - 1) + ji - si * xi;
        let c = (si - 1) * (ki - ji + 1);
        let next = (&col[j] * a - &col[j - 1] * c) / (ji + 1);
        col.push(next);
    }
    col
}

/// Counts positions where the two byte slices agree (vectorises: 255-byte blocks of u8 sums).
#[inline]
fn coincidences(a: &[u8], b: &[u8]) -> usize {
    let mut total = 0usize;
    for (ca, cb) in a.chunks(255).zip(b.chunks(255)) {
        let s = ca
            .iter()
            .zip(cb)
            .fold(0u8, |acc, (x, y)| acc.wrapping_add((x == y) as u8));
        total += s as usize;
    }
    total
}

/// The column groups (level count, number of columns) and the runs with columns regrouped.
struct Grouped {
    groups: Vec<(usize, usize)>,
    rows: Vec<u8>,
    k: usize,
}

fn group(a: &OrthogonalArray) -> Grouped {
    let mut lv: Vec<u8> = a.levels().to_vec();
    lv.sort_unstable();
    lv.dedup();
    let mut order = Vec::new();
    let mut groups = Vec::new();
    for &s in &lv {
        let cols: Vec<usize> = (0..a.columns()).filter(|&c| a.levels()[c] == s).collect();
        groups.push((s as usize, cols.len()));
        order.extend(cols);
    }
    let k = a.columns();
    let mut rows = Vec::with_capacity(a.runs() * k);
    for r in 0..a.runs() {
        let row = a.row(r);
        rows.extend(order.iter().map(|&c| row[c]));
    }
    Grouped { groups, rows, k }
}

/// n(d): ordered pairs of runs by their distance vector, flattened in mixed radix (k_g + 1).
fn distance_distribution(g: &Grouped, n: usize) -> Vec<u64> {
    let dims: Vec<usize> = g.groups.iter().map(|&(_, k)| k + 1).collect();
    let size: usize = dims.iter().product();
    let bounds: Vec<(usize, usize)> = g
        .groups
        .iter()
        .scan(0, |start, &(_, k)| {
            let b = (*start, *start + k);
            *start += k;
            Some(b)
        })
        .collect();
    let strides: Vec<usize> = dims
        .iter()
        .scan(1, |acc, &d| {
            let s = *acc;
            *acc *= d;
            Some(s)
        })
        .collect();
    let kk = g.k;
    let one_row = |i: usize| -> Vec<u64> {
        let mut hist = vec![0u64; size];
        let a = &g.rows[i * kk..(i + 1) * kk];
        for j in (i + 1)..n {
            let b = &g.rows[j * kk..(j + 1) * kk];
            let mut idx = 0;
            for (gi, &(lo, hi)) in bounds.iter().enumerate() {
                let d = (hi - lo) - coincidences(&a[lo..hi], &b[lo..hi]);
                idx += d * strides[gi];
            }
            hist[idx] += 2;
        }
        hist
    };
    let mut hist = if (n as u64) * (n as u64) * (kk as u64) > 4_000_000 {
        (0..n)
            .into_par_iter()
            .fold(
                || vec![0u64; size],
                |mut acc, i| {
                    for (x, y) in acc.iter_mut().zip(one_row(i)) {
                        *x += y;
                    }
                    acc
                },
            )
            .reduce(
                || vec![0u64; size],
                |mut x, y| {
                    for (a, b) in x.iter_mut().zip(y) {
                        *a += b;
                    }
                    x
                },
            )
    } else {
        let mut h = vec![0u64; size];
        for i in 0..n {
            for (x, y) in h.iter_mut().zip(one_row(i)) {
                *x += y;
            }
        }
        h
    };
    hist[0] += n as u64;
    hist
}

/// Multiplies two polynomials in the word length (coefficient j = order j).
fn convolve(p: &[BigInt], q: &[BigInt]) -> Vec<BigInt> {
    let mut out = vec![BigInt::zero(); p.len() + q.len() - 1];
    for (i, a) in p.iter().enumerate() {
        if a.is_zero() {
            continue;
        }
        for (j, b) in q.iter().enumerate() {
            if !b.is_zero() {
                out[i + j] += a * b;
            }
        }
    }
    out
}

/// The word counts N^2 * A_j, exactly, for j = 0..=k.
fn word_counts(a: &OrthogonalArray) -> Vec<BigInt> {
    let g = group(a);
    let hist = distance_distribution(&g, a.runs());
    let dims: Vec<usize> = g.groups.iter().map(|&(_, k)| k + 1).collect();
    let mut cache: HashMap<(usize, usize), Vec<BigInt>> = HashMap::new();
    let mut out = vec![BigInt::zero(); a.columns() + 1];
    for (idx, &count) in hist.iter().enumerate() {
        if count == 0 {
            continue;
        }
        let mut rem = idx;
        let mut poly = vec![BigInt::from(count)];
        for (gi, &(s, k)) in g.groups.iter().enumerate() {
            let d = rem % dims[gi];
            rem /= dims[gi];
            let col = cache
                .entry((gi, d))
                .or_insert_with(|| krawtchouk_column(k, s, d));
            poly = convolve(&poly, col);
        }
        for (j, v) in poly.into_iter().enumerate() {
            out[j] += v;
        }
    }
    out
}

/// The generalized word-length pattern `[A_0 = 1, A_1, ..., A_k]` (Xu & Wu 2001), each value
/// rounded from the exact rational (see [`Gwlp`] for the exact values).
pub fn gwlp(a: &OrthogonalArray) -> Vec<f64> {
    Gwlp::of(a).values()
}

/// The strength t: the largest t with A_1 = ... = A_t = 0, decided exactly.
pub fn strength(a: &OrthogonalArray) -> usize {
    Gwlp::of(a).strength()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ints(v: &[BigInt]) -> Vec<i64> {
        v.iter().map(|b| b.to_i64().unwrap()).collect()
    }

    #[test]
    fn krawtchouk_small_values_by_hand() {
        // P_1(x; k, s) = (s-1)(k-x) - x; for k = 4, s = 3: P_1(0) = 8, P_1(1) = 5, P_1(4) = -4.
        assert_eq!(ints(&krawtchouk_column(4, 3, 0))[1], 8);
        assert_eq!(ints(&krawtchouk_column(4, 3, 1))[1], 5);
        assert_eq!(ints(&krawtchouk_column(4, 3, 4))[1], -4);
        // P_0 = 1 everywhere.
        assert!((0..=4).all(|x| ints(&krawtchouk_column(4, 3, x))[0] == 1));
        // P_2(x; k, s) = sum_l (-1)^l (s-1)^(2-l) C(x,l) C(k-x,2-l); k=4, s=3, x=1:
        // 4 * C(3,2) - 2 * 1 * 3 + 0 = 12 - 6 = 6.
        assert_eq!(ints(&krawtchouk_column(4, 3, 1))[2], 6);
        // P_4(4; 4, 3) = (-1)^4 C(4,4) = 1.
        assert_eq!(ints(&krawtchouk_column(4, 3, 4))[4], 1);
        // At x = 0, P_j = C(k, j) (s-1)^j: k = 4, s = 3 gives 1, 8, 24, 32, 16.
        assert_eq!(ints(&krawtchouk_column(4, 3, 0)), vec![1, 8, 24, 32, 16]);
    }

    #[test]
    fn full_factorial_has_all_words_zero() {
        // The 2^2 full factorial has strength 2 and A_1 = A_2 = 0.
        let a = OrthogonalArray::new("2^2", vec![2, 2], vec![0, 0, 0, 1, 1, 0, 1, 1]).unwrap();
        assert_eq!(gwlp(&a), vec![1.0, 0.0, 0.0]);
        assert_eq!(strength(&a), 2);
        assert_eq!(Gwlp::of(&a).resolution(), None);
    }

    #[test]
    fn repeated_column_is_a_word_of_length_two() {
        // Two identical 2-level balanced columns: the word c1*c2 is the whole of A_2 = 1.
        let a = OrthogonalArray::new("dup", vec![2, 2], vec![0, 0, 1, 1]).unwrap();
        assert_eq!(gwlp(&a), vec![1.0, 0.0, 1.0]);
        assert_eq!(strength(&a), 1);
        assert_eq!(Gwlp::of(&a).resolution(), Some(2));
    }

    #[test]
    fn half_fraction_has_one_word_of_length_three() {
        // 2^(3-1) with C = AB (levels 0/1 and C = A xor B): defining relation I = ABC, so
        // A_3 = 1 and the rest 0; resolution III, strength 2.
        let a = OrthogonalArray::new(
            "2^(3-1)",
            vec![2, 2, 2],
            vec![0, 0, 0, 0, 1, 1, 1, 0, 1, 1, 1, 0],
        )
        .unwrap();
        let g = Gwlp::of(&a);
        assert_eq!(g.exact_strings(), vec!["1", "0", "0", "1"]);
        assert_eq!((g.strength(), g.resolution()), (2, Some(3)));
    }

    #[test]
    fn fractional_values_are_exact_rationals() {
        // One 3-level column with levels 0, 0, 1 (unbalanced, N = 3): A_1 = (1/N^2) sum over
        // ordered pairs of P_1(d; 1, 3) = (9 pairs: d = 0 for 5 of them, d = 1 for 4) gives
        // (5 * 2 + 4 * (-1)) / 9 = 6/9 = 2/3.
        let a = OrthogonalArray::new("u", vec![3], vec![0, 0, 1]).unwrap();
        assert_eq!(Gwlp::of(&a).exact_strings(), vec!["1", "2/3"]);
    }
}
