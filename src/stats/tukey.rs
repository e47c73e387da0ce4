//! The studentized range distribution: the distribution of `q = (max - min) / s` for `k` normal
//! means and an independent scale estimate `s` on `df` degrees of freedom (Tukey's HSD).
//!
//! Method: the double integral of Copenhaver & Holland (1988), written as
//! `P(q) = int_0^inf f_s(s) W(q s) ds`, `W(w) = k int phi(z) [Phi(z) - Phi(z - w)]^(k-1) dz`,
//! with `f_s` the density of `sqrt(chi^2_df / df)`. Both integrals are evaluated by composite
//! 10-point Gauss-Legendre quadrature on fixed panels: the inner, for the upper tail `1 - W`
//! directly (no cancellation), over z in [-8.5, 8.5 + w] (phi(z) or the tail term is below
//! 1e-16 outside) in panels of about 0.4, the outer over the bulk of `f_s` (from where its log
//! is 60 below the peak, through the mode, out to where it is 60 below again) in 72 panels. The
//! upper tail is the p-value. Quantiles invert `P` by bracketing and the Illinois false-position method.
//! Checked against scipy.stats.studentized_range (scripts/statsmodels_anova.py).

use super::StatsError;
use statrs::distribution::{Continuous, ContinuousCDF, Normal};
use statrs::function::gamma::ln_gamma;

/// Gauss-Legendre nodes and weights on [-1, 1], 10 points (Abramowitz & Stegun 25.4.30).
const GL_X: [f64; 5] = [
    0.148_874_338_981_631_2,
    0.433_395_394_129_247_2,
    0.679_409_568_299_024_4,
    0.865_063_366_688_984_5,
    0.973_906_528_517_171_7,
];
const GL_W: [f64; 5] = [
    0.295_524_224_714_752_9,
    0.269_266_719_309_996_4,
    0.219_086_362_515_982,
    0.149_451_349_150_580_6,
    0.066_671_344_308_688_1,
];

/// Integral of `f` over [a, b] in `panels` equal panels of 10-point Gauss-Legendre.
fn integrate(f: &dyn Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    let h = (b - a) / panels as f64;
    let mut total = super::sum::NeumaierSum::new();
    for p in 0..panels {
        let mid = a + h * (p as f64 + 0.5);
        let half = 0.5 * h;
        let mut s = 0.0;
        for (x, w) in GL_X.iter().zip(&GL_W) {
            s += w * (f(mid - half * x) + f(mid + half * x));
        }
        total.add(s * half);
    }
    total.total()
}

fn normal() -> Normal {
    Normal::new(0.0, 1.0).expect("the standard normal has valid parameters")
}

/// `1 - W(w)`: the probability that the range of `k` standard normals exceeds `w`, as
/// `k int phi(z) (Phi(z)^(k-1) - (Phi(z) - Phi(z - w))^(k-1)) dz` (since `k int phi Phi^(k-1)
/// = 1`), the difference of powers taken as `a^m (-expm1(m ln1p(-b/a)))` so that a small tail
/// keeps its digits.
fn range_sf(w: f64, k: f64) -> f64 {
    if w <= 0.0 {
        return 1.0;
    }
    let n = normal();
    let m = k - 1.0;
    let inner = |z: f64| {
        let a = n.cdf(z);
        let b = n.cdf(z - w);
        if a <= 0.0 {
            return 0.0;
        }
        n.pdf(z) * a.powf(m) * (-(m * (-b / a).ln_1p()).exp_m1())
    };
    (k * integrate(
        &inner,
        -8.5,
        8.5 + w.min(30.0),
        40 + (2.0 * w.min(30.0)) as usize,
    ))
    .clamp(0.0, 1.0)
}

/// Upper-tail probability `P(Q > q)` of the studentized range for `k` means and `df` error
/// degrees of freedom: Tukey's adjusted p-value.
pub fn sf(q: f64, k: usize, df: f64) -> f64 {
    if q <= 0.0 || k < 2 || df <= 0.0 {
        return 1.0;
    }
    if !q.is_finite() {
        return 0.0;
    }
    let kf = k as f64;
    // log density of s = sqrt(chi2_df / df): c + (df - 1) ln s - df s^2 / 2.
    let c = (df / 2.0) * df.ln() - ln_gamma(df / 2.0) - (df / 2.0 - 1.0) * std::f64::consts::LN_2;
    let log_f = |s: f64| c + (df - 1.0) * s.ln() - df * s * s / 2.0;
    let mode = if df > 1.0 {
        ((df - 1.0) / df).sqrt()
    } else {
        0.0
    };
    let peak = if mode > 0.0 { log_f(mode) } else { c };
    // Limits where log f falls 60 below the peak (doubling above, bisection below the mode).
    let below = |s: f64| s <= 0.0 || log_f(s) < peak - 60.0;
    let mut hi = mode.max(1.0);
    while !below(hi) {
        hi *= 1.5;
    }
    let lo = if mode <= 0.0 {
        0.0
    } else {
        let (mut a, mut b) = (0.0, mode);
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if below(m) {
                a = m;
            } else {
                b = m;
            }
        }
        a
    };
    let outer = |s: f64| {
        if s <= 0.0 {
            0.0
        } else {
            log_f(s).exp() * range_sf(q * s, kf)
        }
    };
    // Two pieces, split at the mode, so that narrow densities (large df) get their panels.
    let left = if mode > lo {
        integrate(&outer, lo, mode, 24)
    } else {
        0.0
    };
    let right = integrate(&outer, mode.max(lo), hi, 48);
    (left + right).clamp(0.0, 1.0)
}

/// Lower-tail probability `P(Q <= q)`.
pub fn cdf(q: f64, k: usize, df: f64) -> f64 {
    1.0 - sf(q, k, df)
}

/// The `level` quantile of the studentized range (for example 0.95 for a 95 % HSD interval).
pub fn quantile(level: f64, k: usize, df: f64) -> Result<f64, StatsError> {
    if !(level > 0.0 && level < 1.0) {
        return Err(StatsError::invalid(format!(
            "confidence level {level} is not between 0 and 1"
        )));
    }
    if k < 2 || df < 1.0 {
        return Err(StatsError::invalid(
            "the studentized range needs at least 2 means and 1 error degree of freedom",
        ));
    }
    // Solved on the upper tail, where the digits are.
    let g = |q: f64| (1.0 - level) - sf(q, k, df);
    let (mut a, mut b) = (0.0, 2.0);
    while g(b) < 0.0 {
        a = b;
        b *= 2.0;
        if b > 1e6 {
            return Err(StatsError::invalid(
                "studentized range quantile out of reach",
            ));
        }
    }
    let (mut fa, mut fb) = (g(a), g(b));
    let mut side = 0;
    for _ in 0..100 {
        let m = (a * fb - b * fa) / (fb - fa);
        let fm = g(m);
        if fm == 0.0 || (b - a).abs() < 1e-13 * b {
            return Ok(m);
        }
        if (fm < 0.0) == (fa < 0.0) {
            a = m;
            fa = fm;
            if side == -1 {
                fb /= 2.0;
            }
            side = -1;
        } else {
            b = m;
            fb = fm;
            if side == 1 {
                fa /= 2.0;
            }
            side = 1;
        }
    }
    Ok(0.5 * (a + b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upper_tail_matches_scipy() {
        // scipy.stats.studentized_range.sf (scripts/statsmodels_anova.py, "ptukey"); mpmath at
        // 20 digits gives 0.0771033108384118 for the first.
        for (q, k, df, p) in [
            (3.5, 3, 10.0, 0.07710331083841038),
            (2.0, 5, 20.0, 0.6260775124099192),
            (4.2, 4, 14.0, 0.0445097621722782),
            (1.0, 2, 3.0, 0.5304777709329568),
            (6.0, 10, 60.0, 0.002905262951117482),
        ] {
            let s = sf(q, k, df);
            assert!((s - p).abs() <= 1e-9 * p, "q {q} k {k} df {df}: {s} vs {p}");
        }
    }

    #[test]
    fn quantiles_match_scipy() {
        for (k, df, q) in [
            (3, 10.0, 3.876776750013158),
            (4, 14.0, 4.110506357652315),
            (5, 100.0, 3.928937113614696),
        ] {
            let x = quantile(0.95, k, df).unwrap();
            assert!((x - q).abs() <= 1e-9 * q, "k {k} df {df}: {x} vs {q}");
        }
    }
}
