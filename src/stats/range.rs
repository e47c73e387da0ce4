//! Range (K/R) analysis: per factor the level sums K, level means k, the range R of the means
//! and of the sums, the rank of the factors by R of the means (1 = largest), and the best level
//! (largest mean when larger is better, smallest otherwise).
//!
//! Works with any level counts, unbalanced data and replicates (every observation counts at
//! its levels). With unequal level counts the range of sums mixes effect and count, so the rank
//! uses the range of means.
//!
//! When the factors are not orthogonal in the data (a missing run, unequal replicates), the raw
//! level means of one factor carry the effects of the others; [`use_marginal_means`] then puts
//! the least-squares (estimated marginal) means of a fitted model in their place, with standard
//! errors and intervals, and ranks by them. In an orthogonal layout the two are the same and the
//! raw means are kept, exactly.

use super::dd::Dd;
use super::decimal::Offset;
use super::factor::FactorColumn;
use super::sum::NeumaierSum;
use super::StatsError;
use serde::Serialize;

/// Which direction is better for the response.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum Goal {
    /// Larger is better (the default; also for S/N ratios).
    #[default]
    Larger,
    /// Smaller is better.
    Smaller,
}

/// Options of the range analysis.
#[derive(Debug, Clone, Copy, Default)]
pub struct RangeOptions {
    /// Direction of improvement, for the best level.
    pub goal: Goal,
}

/// The range table of one factor.
#[derive(Debug, Clone, Serialize)]
pub struct FactorRange {
    /// Factor name.
    pub factor: String,
    /// Level labels in order.
    pub levels: Vec<String>,
    /// Observations per level.
    pub counts: Vec<usize>,
    /// Level sums K.
    pub sums: Vec<f64>,
    /// Level means k.
    pub means: Vec<f64>,
    /// Range of the level means (max - min).
    pub range_means: f64,
    /// Range of the level sums.
    pub range_sums: f64,
    /// Rank by range of means, 1 = most influential.
    pub rank: usize,
    /// The best level under the goal.
    pub best_level: String,
    /// Which means `means`, `range_means`, `rank` and `best_level` are made of.
    pub basis: MeansBasis,
    /// The raw level means K/n (equal to `means` when `basis` is raw).
    pub raw_means: Vec<f64>,
    /// Standard error of each mean, from the fitted model's error (null without error df or
    /// before a model is fitted).
    pub std_errors: Vec<Option<f64>>,
    /// Lower confidence bound of each mean (null where the standard error is).
    pub low: Vec<Option<f64>>,
    /// Upper confidence bound of each mean.
    pub high: Vec<Option<f64>>,
}

/// What the level means of a range table are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MeansBasis {
    /// Raw level means K/n: the factors are orthogonal in the data, so these are also the
    /// least-squares means.
    #[default]
    Raw,
    /// Least-squares (estimated marginal) means of the fitted model: the data are not
    /// orthogonal, so raw means would mix in the other factors' effects.
    LeastSquares,
}

impl MeansBasis {
    /// The basis in words, for reports.
    pub fn describe(self) -> &'static str {
        match self {
            MeansBasis::Raw => "raw level means (the factors are orthogonal in the data, so these equal the least-squares means)",
            MeansBasis::LeastSquares => "least-squares (estimated marginal) means of the fitted model (the factors are not orthogonal in the data, so raw means would mix in the other factors' effects)",
        }
    }
}

/// Range analysis of all factors.
#[derive(Debug, Clone, Serialize)]
pub struct RangeAnalysis {
    /// One table per factor, in input order.
    pub factors: Vec<FactorRange>,
    /// Grand mean.
    pub grand_mean: f64,
    /// Number of observations.
    pub n: usize,
    /// The goal used for the best levels.
    pub goal: Goal,
}

/// Range analysis of `y` over the factors. Sums and means are compensated; `offset` is added
/// back to every sum and mean (pass 0 for plain data, or the reference of centred data).
pub fn analyse_with_offset(
    factors: &[FactorColumn],
    y: &[f64],
    offset: f64,
    options: RangeOptions,
) -> Result<RangeAnalysis, StatsError> {
    analyse_dd(factors, y, Dd::from_f64(offset), options)
}

/// Range analysis of responses centred on an exact reference (the factorial reader's frame):
/// ranges are differences of centred sums and means, taken before the offset is added back (in
/// double-double), so no digit of the spread is lost to a large offset.
pub fn analyse_in_frame(
    factors: &[FactorColumn],
    y: &[f64],
    offset: &Offset,
    options: RangeOptions,
) -> Result<RangeAnalysis, StatsError> {
    analyse_dd(factors, y, offset.to_dd(), options)
}

fn analyse_dd(
    factors: &[FactorColumn],
    y: &[f64],
    offset: Dd,
    options: RangeOptions,
) -> Result<RangeAnalysis, StatsError> {
    let n = y.len();
    if n == 0 {
        return Err(StatsError::TooFewObservations {
            what: "range analysis".into(),
            needed: 1,
            found: 0,
        });
    }
    let mut out = Vec::with_capacity(factors.len());
    for f in factors {
        if f.codes.len() != n {
            return Err(StatsError::invalid(format!(
                "factor '{}' has {} values but the response has {n}",
                f.name,
                f.codes.len()
            )));
        }
        f.check_no_empty_level()?;
        let mut acc = vec![NeumaierSum::new(); f.n_levels()];
        for (&c, &v) in f.codes.iter().zip(y) {
            acc[c].add(v);
        }
        let counts = f.counts();
        let centred_means: Vec<f64> = acc
            .iter()
            .zip(&counts)
            .map(|(s, &k)| s.total() / k as f64)
            .collect();
        // Sums restored in double-double: sum_i = centred_i + k_i offset, exact to ~32 digits,
        // and their range taken there before rounding.
        let sums_dd: Vec<Dd> = acc
            .iter()
            .zip(&counts)
            .map(|(s, &k)| Dd::from_f64(s.total()) + offset * Dd::from_f64(k as f64))
            .collect();
        let sums: Vec<f64> = sums_dd.iter().map(|s| s.to_f64()).collect();
        let means: Vec<f64> = centred_means
            .iter()
            .map(|&m| (Dd::from_f64(m) + offset).to_f64())
            .collect();
        let (lo, hi) = min_max(&centred_means);
        let range_sums = {
            let lo = sums_dd
                .iter()
                .copied()
                .fold(None, |a: Option<Dd>, s| match a {
                    Some(a) if (a - s).hi <= 0.0 => Some(a),
                    _ => Some(s),
                });
            let hi = sums_dd
                .iter()
                .copied()
                .fold(None, |a: Option<Dd>, s| match a {
                    Some(a) if (a - s).hi >= 0.0 => Some(a),
                    _ => Some(s),
                });
            match (lo, hi) {
                (Some(l), Some(h)) => (h - l).to_f64(),
                _ => f64::NAN,
            }
        };
        let best = match options.goal {
            Goal::Larger => argbest(&centred_means, |a, b| a > b),
            Goal::Smaller => argbest(&centred_means, |a, b| a < b),
        };
        out.push(FactorRange {
            factor: f.name.clone(),
            levels: f.levels.clone(),
            counts,
            sums,
            range_means: hi - lo,
            range_sums,
            rank: 0,
            best_level: f.levels[best].clone(),
            basis: MeansBasis::Raw,
            raw_means: means.clone(),
            std_errors: vec![None; f.n_levels()],
            low: vec![None; f.n_levels()],
            high: vec![None; f.n_levels()],
            means,
        });
    }
    rank_by_range(&mut out);
    let mut g = NeumaierSum::new();
    for &v in y {
        g.add(v);
    }
    Ok(RangeAnalysis {
        factors: out,
        grand_mean: (Dd::from_f64(g.total() / n as f64) + offset).to_f64(),
        n,
        goal: options.goal,
    })
}

/// Range analysis of plain (uncentred) data.
pub fn analyse(
    factors: &[FactorColumn],
    y: &[f64],
    options: RangeOptions,
) -> Result<RangeAnalysis, StatsError> {
    analyse_with_offset(factors, y, 0.0, options)
}

/// Ranks the factors by the range of their means, 1 = largest.
fn rank_by_range(out: &mut [FactorRange]) {
    let mut order: Vec<usize> = (0..out.len()).collect();
    order.sort_by(|&a, &b| out[b].range_means.total_cmp(&out[a].range_means));
    for (r, &i) in order.iter().enumerate() {
        out[i].rank = r + 1;
    }
}

/// Whether every pair of factors is orthogonal in the data: the table of counts of each pair
/// is proportional, `n_ij n = n_i. n_.j`. Then the raw level means of a main-effects model are
/// its least-squares means.
pub fn factors_orthogonal(factors: &[FactorColumn]) -> bool {
    let n = factors.first().map_or(0, |f| f.codes.len()) as u128;
    for (i, a) in factors.iter().enumerate() {
        let ca = a.counts();
        for b in &factors[i + 1..] {
            let cb = b.counts();
            let mut cells: std::collections::HashMap<(usize, usize), u128> =
                std::collections::HashMap::new();
            for (&x, &y) in a.codes.iter().zip(&b.codes) {
                *cells.entry((x, y)).or_default() += 1;
            }
            // Every pair of levels must hold its share, the empty ones included.
            let full = cells.len() == ca.len() * cb.len();
            if !full
                || cells
                    .iter()
                    .any(|(&(x, y), &k)| k * n != ca[x] as u128 * cb[y] as u128)
            {
                return false;
            }
        }
    }
    true
}

/// Puts the least-squares means of `model` (fitted to the same observations, with every factor
/// a term) beside the raw means, with standard errors and `level` intervals; when the factors
/// are not orthogonal in the data the means, ranges, ranks and best levels are remade from the
/// least-squares means. `restore` turns a centred model mean into the response's units.
pub fn use_marginal_means(
    analysis: &mut RangeAnalysis,
    factors: &[FactorColumn],
    model: &super::lsmeans::CellFit,
    level: f64,
    restore: &dyn Fn(f64) -> f64,
) -> Result<(), StatsError> {
    let t = if model.dfe > 0 {
        Some(super::t_quantile(level, model.dfe as f64)?)
    } else {
        None
    };
    let orthogonal = factors_orthogonal(factors);
    let nf = model.factor_names.len();
    for fr in &mut analysis.factors {
        let Some(fi) = model.factor_names.iter().position(|n| n == &fr.factor) else {
            continue;
        };
        let mut ls = Vec::with_capacity(fr.levels.len());
        let mut centred = Vec::with_capacity(fr.levels.len());
        for i in 0..fr.levels.len() {
            let mut lv = vec![None; nf];
            lv[fi] = Some(i);
            let (m, se) = model.estimate(&lv);
            let half = se.zip(t).map(|(s, t)| s * t);
            // `estimate` adds the model's centre; the range is taken before `restore`.
            centred.push(m);
            ls.push(restore(m));
            fr.std_errors[i] = se;
            fr.low[i] = half.map(|h| restore(m) - h);
            fr.high[i] = half.map(|h| restore(m) + h);
        }
        if orthogonal {
            continue;
        }
        let (lo, hi) = min_max(&centred);
        let best = match analysis.goal {
            Goal::Larger => argbest(&centred, |a, b| a > b),
            Goal::Smaller => argbest(&centred, |a, b| a < b),
        };
        fr.range_means = hi - lo;
        fr.best_level = fr.levels[best].clone();
        fr.means = ls;
        fr.basis = MeansBasis::LeastSquares;
    }
    if !orthogonal {
        rank_by_range(&mut analysis.factors);
    }
    Ok(())
}

fn min_max(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

fn argbest(v: &[f64], better: impl Fn(f64, f64) -> bool) -> usize {
    let mut best = 0;
    for (i, &x) in v.iter().enumerate() {
        if better(x, v[best]) {
            best = i;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table6_level_sums_follow_from_the_nine_results() {
        // Results of Table 6 (paper): 51 57 63 53 59 67 65 68 69 in L9 order. Correct sums per
        // issue 3: nose 171/179/202 (as printed), material 169/184/199, velocity 186/179/187
        // (the paper prints 172/181/199 and 179/183/190).
        let (f, y) = crate::stats::fixtures::table6_l9();
        let r = analyse(&f, &y, RangeOptions::default()).unwrap();
        assert_eq!(r.factors[0].sums, vec![171.0, 179.0, 202.0]);
        assert_eq!(r.factors[1].sums, vec![169.0, 184.0, 199.0]);
        assert_eq!(r.factors[2].sums, vec![186.0, 179.0, 187.0]);
        // Range of means: nose (202-171)/3 = 31/3, material 30/3 = 10, velocity 8/3.
        assert!((r.factors[0].range_means - 31.0 / 3.0).abs() < 1e-13);
        assert!((r.factors[1].range_means - 10.0).abs() < 1e-13);
        assert_eq!(r.factors[2].range_sums, 8.0);
        assert_eq!(
            r.factors.iter().map(|f| f.rank).collect::<Vec<_>>(),
            vec![1, 2, 3]
        );
        assert_eq!(r.factors[0].best_level, "3");
        assert_eq!(r.factors[2].best_level, "3");
        let s = analyse(
            &f,
            &y,
            RangeOptions {
                goal: Goal::Smaller,
            },
        )
        .unwrap();
        assert_eq!(s.factors[2].best_level, "2");
    }

    #[test]
    fn ranges_are_taken_in_the_offset_frame() {
        // Responses 1000000000.1234567 + d for d = 0, 1e-7, 2e-7, 3e-7 with factor levels
        // a, a, b, b (counts 2 and 2): sums 2000000000.2469134 + 1e-7 and + 5e-7, so the range
        // of sums is 4e-7 exactly, the range of means 2e-7. Differencing the restored sums in
        // f64 (spacing 2.4e-7 at 2e9) would give a multiple of 2.4e-7.
        let off = Offset::at(crate::stats::decimal::Decimal::parse("1000000000.1234567").unwrap());
        let f = FactorColumn::from_labels("A", ["a", "a", "b", "b"]);
        let y = [0.0, 1e-7, 2e-7, 3e-7];
        let r = analyse_in_frame(&[f], &y, &off, RangeOptions::default()).unwrap();
        assert!(
            (r.factors[0].range_sums - 4e-7).abs() < 1e-20,
            "{}",
            r.factors[0].range_sums
        );
        assert!((r.factors[0].range_means - 2e-7).abs() < 1e-20);
        assert_eq!(
            r.factors[0].means[0],
            "1000000000.12345675".parse::<f64>().unwrap()
        );
    }

    #[test]
    fn empty_level_is_an_error() {
        let f = FactorColumn {
            name: "f".into(),
            levels: vec!["a".into(), "b".into()],
            codes: vec![0, 0],
        };
        let e = analyse(&[f], &[1.0, 2.0], RangeOptions::default()).unwrap_err();
        assert!(matches!(e, StatsError::EmptyGroup { .. }));
    }
}
