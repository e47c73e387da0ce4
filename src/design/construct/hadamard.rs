//! Two-level orthogonal arrays OA(N, N-1, 2, 2) from Hadamard matrices: Sylvester (N = 2^n),
//! Paley I (N = q + 1, q = 3 mod 4), Paley II (N = 2(q + 1), q = 1 mod 4), doubling
//! [[H, H], [H, -H]], and the cyclic generators published by Plackett & Burman (1946).
//! N = 2 and every N = 4m <= 256 except 92, 116, 156, 172, 184, 188, 232, 236 are reached
//! (those need Williamson or other constructions, not built here); see [`supported_orders`].

use super::{oa_name, Construction};
use crate::design::{
    array::OrthogonalArray, galois::prime_power, galois::GaloisField, DesignError,
};

/// Which Hadamard construction to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HadamardMethod {
    /// Sylvester's H(2^n).
    Sylvester,
    /// Paley's first construction, N = q + 1 with q = 3 (mod 4).
    PaleyI,
    /// Paley's second construction, N = 2(q + 1) with q = 1 (mod 4).
    PaleyII,
    /// [[H, H], [H, -H]] from H(N/2).
    Doubling,
}

/// Picks the method for N: Sylvester, then Paley I, Paley II, doubling.
pub fn method_for(n: usize) -> Option<HadamardMethod> {
    let pp = |q: usize| prime_power(q).is_some() && GaloisField::new(q).is_ok();
    if n < 2 {
        // Below 2 there is no array; also stops the doubling recursion at 0.
        None
    } else if n.is_power_of_two() {
        Some(HadamardMethod::Sylvester)
    } else if n % 4 != 0 {
        None
    } else if pp(n - 1) && (n - 1) % 4 == 3 {
        Some(HadamardMethod::PaleyI)
    } else if pp(n / 2 - 1) && (n / 2 - 1) % 4 == 1 {
        Some(HadamardMethod::PaleyII)
    } else if method_for(n / 2).is_some() && (n / 2) % 4 == 0 {
        Some(HadamardMethod::Doubling)
    } else {
        None
    }
}

pub(crate) type Matrix = Vec<Vec<i8>>;

/// Largest order N built (N x N matrix, checked in O(N^3)): 1024 runs, 1023 columns, well beyond
/// any firing test, and under a second to build and check.
pub const MAX_HADAMARD_RUNS: usize = 1024;

/// The Jacobsthal matrix Q_ab = chi(b - a) of GF(q) (chi the quadratic character).
pub(crate) fn jacobsthal(f: &GaloisField) -> Matrix {
    let q = f.order() as u8;
    (0..q)
        .map(|a| (0..q).map(|b| f.chi(f.sub(b, a))).collect())
        .collect()
}

/// The orders N <= `limit` that the Hadamard constructions here reach.
pub fn supported_orders(limit: usize) -> Vec<usize> {
    (2..=limit).filter(|&n| method_for(n).is_some()).collect()
}

/// The error for an order no method reaches, listing what is reached (computed, not typed).
fn unsupported(n: usize) -> DesignError {
    let limit = 256;
    let missing: Vec<String> = (1..=limit / 4)
        .map(|m| 4 * m)
        .filter(|&m| method_for(m).is_none())
        .map(|m| m.to_string())
        .collect();
    DesignError::Parameters {
        construction: "hadamard".into(),
        detail: format!(
            "no Sylvester, Paley or doubling construction for N = {n}; expected N = 2 or a multiple of 4: up to {limit} every multiple of 4 except {}, and every power of 2",
            missing.join(", ")
        ),
    }
}

fn hadamard_matrix(n: usize) -> Result<Matrix, DesignError> {
    if n > MAX_HADAMARD_RUNS {
        return Err(DesignError::Parameters {
            construction: "hadamard".into(),
            detail: format!("N = {n} runs: expected at most {MAX_HADAMARD_RUNS}"),
        });
    }
    let err = || unsupported(n);
    match method_for(n).ok_or_else(err)? {
        HadamardMethod::Sylvester => Ok((0..n)
            .map(|i| {
                (0..n)
                    .map(|j| if (i & j).count_ones() % 2 == 0 { 1 } else { -1 })
                    .collect()
            })
            .collect()),
        HadamardMethod::PaleyI => {
            let q = jacobsthal(&GaloisField::new(n - 1)?);
            // H = I + [[0, 1'], [-1, Q]].
            let mut h = vec![vec![0i8; n]; n];
            for i in 0..n {
                for j in 0..n {
                    let s = match (i, j) {
                        (0, 0) => 0,
                        (0, _) => 1,
                        (_, 0) => -1,
                        _ => q[i - 1][j - 1],
                    };
                    h[i][j] = s + i8::from(i == j);
                }
            }
            Ok(h)
        }
        HadamardMethod::PaleyII => {
            let m = n / 2;
            let q = jacobsthal(&GaloisField::new(m - 1)?);
            // C = [[0, 1'], [1, Q]]; H = C (x) [[1, 1], [1, -1]] + I (x) [[1, -1], [-1, -1]].
            let c = |i: usize, j: usize| match (i, j) {
                (0, 0) => 0,
                (0, _) | (_, 0) => 1,
                _ => q[i - 1][j - 1],
            };
            let a = [[1i8, 1], [1, -1]];
            let b = [[1i8, -1], [-1, -1]];
            Ok((0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| {
                            let (bi, bj, si, sj) = (i / 2, j / 2, i % 2, j % 2);
                            c(bi, bj) * a[si][sj] + if bi == bj { b[si][sj] } else { 0 }
                        })
                        .collect()
                })
                .collect())
        }
        HadamardMethod::Doubling => {
            let h = hadamard_matrix(n / 2)?;
            let m = n / 2;
            Ok((0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| {
                            let v = h[i % m][j % m];
                            if i >= m && j >= m {
                                -v
                            } else {
                                v
                            }
                        })
                        .collect()
                })
                .collect())
        }
    }
}

/// Normalises the first column to +1, drops it and codes +1 as level index 0, -1 as 1.
fn to_array(h: &Matrix) -> Result<OrthogonalArray, DesignError> {
    let n = h.len();
    let mut data = Vec::with_capacity(n * (n - 1));
    for row in h {
        let sign = row[0];
        data.extend(row[1..].iter().map(|&v| u8::from(v * sign < 0)));
    }
    OrthogonalArray::new("", vec![2; n - 1], data)
}

/// OA(N, N-1, 2, 2) from a Hadamard matrix of order N.
#[derive(Debug, Clone, Copy)]
pub struct Hadamard {
    /// Runs N.
    pub runs: usize,
}

impl Construction for Hadamard {
    fn name(&self) -> String {
        oa_name(self.runs, &vec![2; self.runs.saturating_sub(1).max(1)], 2)
    }
    fn strength(&self) -> usize {
        2
    }
    fn generate(&self) -> Result<OrthogonalArray, DesignError> {
        let h = hadamard_matrix(self.runs)?;
        let n = self.runs;
        // Check H H' = N I before use.
        for i in 0..n {
            for j in 0..n {
                let dot: i32 = (0..n).map(|k| h[i][k] as i32 * h[j][k] as i32).sum();
                if dot != if i == j { n as i32 } else { 0 } {
                    return Err(DesignError::Verification {
                        name: format!("Hadamard({n})"),
                        expected: 2,
                        got: 0,
                    });
                }
            }
        }
        to_array(&h)
    }
}

/// Plackett & Burman's (1946) cyclic generators; `+` is coded as level 2.
const PB_GENERATORS: [(usize, &str); 5] = [
    (8, "+++-+--"),
    (12, "++-+++---+-"),
    (16, "++++-+-++--+---"),
    (20, "++--++++-+-+----++-"),
    (24, "+++++-+-++--++--+-+----"),
];

/// Plackett-Burman OA(N, N-1, 2, 2): the N-1 cyclic shifts of the published generator and a row
/// of minus signs (for N = 8, 12, 16, 20, 24); other N fall back to [`Hadamard`].
#[derive(Debug, Clone, Copy)]
pub struct PlackettBurman {
    /// Runs N.
    pub runs: usize,
}

impl Construction for PlackettBurman {
    fn name(&self) -> String {
        Hadamard { runs: self.runs }.name()
    }
    fn strength(&self) -> usize {
        2
    }
    fn generate(&self) -> Result<OrthogonalArray, DesignError> {
        let Some((_, g)) = PB_GENERATORS.iter().find(|(n, _)| *n == self.runs) else {
            return Hadamard { runs: self.runs }.generate();
        };
        let g: Vec<u8> = g.bytes().map(|b| u8::from(b == b'+')).collect();
        let m = g.len();
        let mut data = Vec::with_capacity(self.runs * m);
        for k in 0..m {
            data.extend((0..m).map(|j| g[(j + m - k) % m]));
        }
        data.extend(std::iter::repeat_n(0u8, m));
        OrthogonalArray::new("", vec![2; m], data)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_zero_one_and_huge_are_refused_not_overflowed() {
        // Issue 16: N = 0 overflowed (n - 1) and recursed without end; 2^40 allocated 26 TB.
        for n in [0usize, 1, 3, 1 << 40, usize::MAX] {
            assert!(Hadamard { runs: n }.generate().is_err(), "N = {n}");
            assert!(PlackettBurman { runs: n }.generate().is_err(), "N = {n}");
        }
    }

    #[test]
    fn every_multiple_of_four_up_to_100_but_92_is_reached() {
        let missing: Vec<usize> = (1..=25)
            .map(|m| 4 * m)
            .filter(|&n| method_for(n).is_none())
            .collect();
        assert_eq!(missing, vec![92]);
    }

    #[test]
    fn order_two_and_the_message_lists_what_is_reached() {
        let a = Hadamard { runs: 2 }.build().unwrap();
        assert_eq!((a.runs(), a.columns()), (2, 1));
        assert!(supported_orders(8) == vec![2, 4, 8]);
        let e = Hadamard { runs: 92 }.build().unwrap_err().to_string();
        assert!(e.contains("except 92, 116,"), "{e}");
        // Every order named as missing is really missing, every other multiple of 4 is reached.
        let listed = e.split("except ").nth(1).unwrap();
        let listed: Vec<usize> = listed
            .split(", and every")
            .next()
            .unwrap()
            .split(", ")
            .map(|x| x.parse().unwrap())
            .collect();
        let reached = supported_orders(256);
        for m in (4..=256).step_by(4) {
            assert_eq!(reached.contains(&m), !listed.contains(&m), "{m}");
        }
    }

    #[test]
    fn all_hadamard_orders_give_strength_two() {
        for n in (4..=100).step_by(4).filter(|&n| n != 92) {
            let a = Hadamard { runs: n }
                .build()
                .unwrap_or_else(|e| panic!("N={n}: {e}"));
            assert_eq!((a.runs(), a.columns()), (n, n - 1));
            assert!(
                crate::design::properties::has_strength_by_counting(&a, 2),
                "N={n}"
            );
        }
    }

    #[test]
    fn plackett_burman_generators_are_orthogonal() {
        for (n, _) in PB_GENERATORS {
            let a = PlackettBurman { runs: n }
                .build()
                .unwrap_or_else(|e| panic!("N={n}: {e}"));
            assert!(
                crate::design::properties::has_strength_by_counting(&a, 2),
                "N={n}"
            );
        }
    }
}
