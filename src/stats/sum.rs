//! Compensated summation (Neumaier's variant of Kahan) and two-pass mean and sum of squared
//! deviations, used by every statistic that adds many numbers.

pub use crate::sum::NeumaierSum;

/// Compensated sum of a slice.
pub fn sum(xs: &[f64]) -> f64 {
    let mut s = NeumaierSum::new();
    for &x in xs {
        s.add(x);
    }
    s.total()
}

/// Mean by compensated sum (NaN for an empty slice).
pub fn mean(xs: &[f64]) -> f64 {
    sum(xs) / xs.len() as f64
}

/// Two-pass sum of squared deviations from the mean, with the first-pass correction term
/// (Chan, Golub & LeVeque 1983): `sum (x - m)^2 - (sum (x - m))^2 / n`.
pub fn sum_sq_dev(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        return 0.0;
    }
    let m = mean(xs);
    let mut ss = NeumaierSum::new();
    let mut d = NeumaierSum::new();
    for &x in xs {
        let e = x - m;
        ss.add(e * e);
        d.add(e);
    }
    let dd = d.total();
    ss.total() - dd * dd / xs.len() as f64
}

/// Sample variance (n - 1 divisor); NaN when fewer than two values.
pub fn variance(xs: &[f64]) -> f64 {
    if xs.len() < 2 {
        return f64::NAN;
    }
    sum_sq_dev(xs) / (xs.len() - 1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compensated_sum_recovers_small_terms() {
        // 1 + 1e100 + 1 - 1e100 = 2 exactly; plain f64 summation gives 0.
        assert_eq!(sum(&[1.0, 1e100, 1.0, -1e100]), 2.0);
    }

    #[test]
    fn two_pass_variance_of_offset_data() {
        // Data 1e9 + {4, 7, 13, 16}: deviations -6, -3, 3, 6 from mean 1e9 + 10, SS = 90.
        let xs = [1e9 + 4.0, 1e9 + 7.0, 1e9 + 13.0, 1e9 + 16.0];
        assert_eq!(sum_sq_dev(&xs), 90.0);
        assert_eq!(variance(&xs), 30.0);
    }
}
