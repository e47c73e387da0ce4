//! Definitive screening designs (Jones & Nachtsheim 2011, J. Quality Technology 43(1); the
//! conference-matrix construction of Xiao, Lin & Bai 2012): for k factors take a conference
//! matrix C of order m >= k (zero diagonal, +-1 elsewhere, C'C = (m - 1) I), stack C, -C and a
//! centre run, and keep the first k columns: 2m + 1 runs at three levels -1, 0, +1. Main effects
//! are orthogonal to each other and to every square and two-factor interaction (the fold-over
//! makes every odd-even product sum to zero).
//!
//! Conference matrices come from Paley's construction on GF(q), m = q + 1: symmetric for q = 1
//! (mod 4), antisymmetric for q = 3 (mod 4). m is the smallest even order >= k that it reaches
//! (k even: m = k when k - 1 is a prime power; otherwise the next one, the columns dropped, as
//! Jones & Nachtsheim do for orders without a conference matrix).

use super::construct::hadamard::jacobsthal;
use super::galois::{prime_power, GaloisField};
use super::DesignError;

/// The most factors supported (GF(q) is tabulated up to q = 255).
pub const MAX_FACTORS: usize = 256;

/// A conference matrix of order q + 1 by Paley's construction (checked: C'C = q I).
pub fn conference_matrix(q: usize) -> Result<Vec<Vec<i8>>, DesignError> {
    let f = GaloisField::new(q)?;
    let jac = jacobsthal(&f);
    let m = q + 1;
    let sign: i8 = if q % 4 == 1 { 1 } else { -1 };
    let c: Vec<Vec<i8>> = (0..m)
        .map(|i| {
            (0..m)
                .map(|j| match (i, j) {
                    (0, 0) => 0,
                    (0, _) => 1,
                    (_, 0) => sign,
                    _ => jac[i - 1][j - 1],
                })
                .collect()
        })
        .collect();
    for i in 0..m {
        for j in 0..m {
            let dot: i64 = (0..m).map(|r| (c[r][i] * c[r][j]) as i64).sum();
            if dot != if i == j { q as i64 } else { 0 } {
                return Err(DesignError::Verification {
                    name: format!("conference matrix of order {m}"),
                    expected: 2,
                    got: 0,
                });
            }
        }
    }
    Ok(c)
}

/// The order of the conference matrix used for k factors.
pub fn order_for(k: usize) -> Option<usize> {
    let start = k.max(2) + k % 2;
    (start..=MAX_FACTORS)
        .step_by(2)
        .find(|&m| prime_power(m - 1).is_some() && GaloisField::new(m - 1).is_ok())
}

/// The definitive screening design of k factors: rows of -1/0/+1, C then -C then the centre.
pub fn dsd(k: usize) -> Result<Vec<Vec<i8>>, DesignError> {
    let err = || DesignError::Parameters {
        construction: "definitive screening design".into(),
        detail: format!("{k} factors: expected 2 to {}", MAX_FACTORS - 1),
    };
    if !(2..MAX_FACTORS).contains(&k) {
        return Err(err());
    }
    let m = order_for(k).ok_or_else(err)?;
    let c = conference_matrix(m - 1)?;
    let mut out: Vec<Vec<i8>> = c.iter().map(|r| r[..k].to_vec()).collect();
    out.extend(
        c.iter()
            .map(|r| r[..k].iter().map(|v| -v).collect::<Vec<i8>>()),
    );
    out.push(vec![0; k]);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dot(d: &[Vec<i8>], f: impl Fn(&[i8]) -> i64, g: impl Fn(&[i8]) -> i64) -> i64 {
        d.iter().map(|r| f(r) * g(r)).sum()
    }

    #[test]
    fn run_counts_follow_jones_and_nachtsheim() {
        // k = 6: 13 runs; k = 5 uses order 6 too (13 runs); k = 8: 17; k = 10: 21 (2k + 1 for
        // even k with a conference matrix of order k; Jones & Nachtsheim 2011, Table 1).
        for (k, runs) in [
            (4, 9),
            (5, 13),
            (6, 13),
            (8, 17),
            (10, 21),
            (12, 25),
            (14, 29),
        ] {
            let d = dsd(k).unwrap();
            assert_eq!((d.len(), d[0].len()), (runs, k), "k = {k}");
        }
        // Order 16 (15 is not a prime power): k = 16 takes order 18 and drops two columns.
        assert_eq!(order_for(16), Some(18));
    }

    #[test]
    fn main_effects_are_clear_of_each_other_and_of_second_order_terms() {
        for k in [4, 6, 7, 10] {
            let d = dsd(k).unwrap();
            for i in 0..k {
                // Each column: m - 1 entries of each sign over C and -C, and 3 zeros.
                assert_eq!(d.iter().filter(|r| r[i] == 0).count(), 3, "k = {k}");
                for j in 0..k {
                    if i != j {
                        assert_eq!(dot(&d, |r| r[i] as i64, |r| r[j] as i64), 0);
                    }
                    assert_eq!(dot(&d, |r| r[i] as i64, |r| (r[j] as i64).pow(2)), 0);
                    for l in (j + 1)..k {
                        assert_eq!(dot(&d, |r| r[i] as i64, |r| r[j] as i64 * r[l] as i64), 0);
                    }
                }
            }
        }
    }
}
