//! Taguchi signal-to-noise ratios, in decibels, computed per run from its replicates:
//! - larger-the-better: -10 log10( mean(1/y^2) ) (every y non-zero);
//! - smaller-the-better: -10 log10( mean(y^2) );
//! - nominal-the-best type I: -10 log10( s^2 ) (needs at least 2 replicates);
//! - nominal-the-best type II: 10 log10( mean^2 / s^2 ) (needs at least 2 replicates, s > 0).
//!
//! A run is one distinct combination of factor levels; its replicates are every observation at
//! that combination (runs are numbered in first-seen order).

use super::decimal::Offset;
use super::factor::FactorColumn;
use super::sum;
use super::StatsError;
use serde::Serialize;

/// The kind of S/N ratio. One spelling everywhere: `larger-the-better`, `smaller-the-better`,
/// `nominal-i`, `nominal-ii` (a study file and `--sn`), with the CLI's earlier `larger`,
/// `smaller`, `nominal1`, `nominal2` as aliases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum SnKind {
    /// Larger the better.
    #[value(name = "larger-the-better", alias = "larger")]
    #[serde(alias = "larger")]
    LargerTheBetter,
    /// Smaller the better.
    #[value(name = "smaller-the-better", alias = "smaller")]
    #[serde(alias = "smaller")]
    SmallerTheBetter,
    /// Nominal the best, type I: -10 log10 s^2.
    #[value(name = "nominal-i", alias = "nominal1")]
    #[serde(rename = "nominal-i", alias = "nominal1")]
    NominalTypeI,
    /// Nominal the best, type II: 10 log10 (mean^2/s^2).
    #[value(name = "nominal-ii", alias = "nominal2")]
    #[serde(rename = "nominal-ii", alias = "nominal2")]
    NominalTypeII,
}

impl std::str::FromStr for SnKind {
    type Err = StatsError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        <SnKind as clap::ValueEnum>::from_str(s.trim(), true).map_err(|_| {
            StatsError::invalid(format!(
                "'{s}' is not larger-the-better, smaller-the-better, nominal-i or nominal-ii"
            ))
        })
    }
}

impl SnKind {
    /// Short name used in messages.
    pub fn name(self) -> &'static str {
        match self {
            SnKind::LargerTheBetter => "larger-the-better S/N",
            SnKind::SmallerTheBetter => "smaller-the-better S/N",
            SnKind::NominalTypeI => "nominal-the-best (type I) S/N",
            SnKind::NominalTypeII => "nominal-the-best (type II) S/N",
        }
    }
}

/// The S/N ratio of one run's replicates; `run` describes the run in messages.
pub fn ratio(kind: SnKind, y: &[f64], run: &str) -> Result<f64, StatsError> {
    ratio_in_frame(kind, y, &Offset::default(), run)
}

/// The S/N ratio of one run from replicates centred on `offset` (the factorial reader's
/// frame): the variance of the nominal-the-best ratios is taken from the centred values, where
/// no digit is lost to the offset, and the mean and the values of the other kinds from the
/// values restored in double-double.
pub fn ratio_in_frame(
    kind: SnKind,
    centred: &[f64],
    offset: &Offset,
    run: &str,
) -> Result<f64, StatsError> {
    let need = match kind {
        SnKind::NominalTypeI | SnKind::NominalTypeII => 2,
        _ => 1,
    };
    if centred.len() < need {
        return Err(StatsError::NeedsReplicates {
            what: kind.name().into(),
            run: run.into(),
            needed: need,
            found: centred.len(),
        });
    }
    let n = centred.len() as f64;
    let y: Vec<f64> = centred.iter().map(|&v| offset.restore(v)).collect();
    match kind {
        SnKind::LargerTheBetter => {
            if y.contains(&0.0) {
                return Err(StatsError::Domain(format!(
                    "{}: run {run} has a zero response (1/y^2 is undefined)",
                    kind.name()
                )));
            }
            let inv: Vec<f64> = y.iter().map(|v| 1.0 / (v * v)).collect();
            Ok(-10.0 * (sum::sum(&inv) / n).log10())
        }
        SnKind::SmallerTheBetter => {
            let sq: Vec<f64> = y.iter().map(|v| v * v).collect();
            let msd = sum::sum(&sq) / n;
            if msd <= 0.0 {
                return Err(StatsError::Domain(format!(
                    "{}: run {run} has every response 0 (mean(y^2) = 0, the ratio is infinite)",
                    kind.name()
                )));
            }
            Ok(-10.0 * msd.log10())
        }
        SnKind::NominalTypeI | SnKind::NominalTypeII => {
            let s2 = sum::variance(centred);
            if s2 <= 0.0 {
                return Err(StatsError::Domain(format!(
                    "{}: run {run} has identical replicates (variance 0, the ratio is infinite)",
                    kind.name()
                )));
            }
            if kind == SnKind::NominalTypeI {
                return Ok(-10.0 * s2.log10());
            }
            let m = offset.restore(sum::mean(centred));
            if m == 0.0 {
                return Err(StatsError::Domain(format!(
                    "{}: run {run} has mean 0 (10 log10(mean^2/s^2) is minus infinity); use nominal-i (-10 log10 s^2) for a response centred on zero",
                    kind.name()
                )));
            }
            Ok(10.0 * (m * m / s2).log10())
        }
    }
}

/// Observations grouped into runs (distinct level combinations).
#[derive(Debug, Clone, Serialize)]
pub struct Runs {
    /// The factors with one entry per run.
    #[serde(skip)]
    pub factors: Vec<FactorColumn>,
    /// Each run's level labels, one per factor.
    pub levels: Vec<Vec<String>>,
    /// Each run's replicates.
    pub replicates: Vec<Vec<f64>>,
}

/// Groups observations by their level combination, runs in first-seen order.
pub fn group_runs(factors: &[FactorColumn], y: &[f64]) -> Runs {
    let mut keys: Vec<Vec<usize>> = Vec::new();
    let mut reps: Vec<Vec<f64>> = Vec::new();
    let mut index = std::collections::HashMap::new();
    for (i, &v) in y.iter().enumerate() {
        let key: Vec<usize> = factors.iter().map(|f| f.codes[i]).collect();
        let r = *index.entry(key.clone()).or_insert_with(|| {
            keys.push(key);
            reps.push(Vec::new());
            reps.len() - 1
        });
        reps[r].push(v);
    }
    let run_factors = factors
        .iter()
        .enumerate()
        .map(|(j, f)| FactorColumn {
            name: f.name.clone(),
            levels: f.levels.clone(),
            codes: keys.iter().map(|k| k[j]).collect(),
        })
        .collect();
    let levels = keys
        .iter()
        .map(|k| {
            k.iter()
                .zip(factors)
                .map(|(&c, f)| f.levels[c].clone())
                .collect()
        })
        .collect();
    Runs {
        factors: run_factors,
        levels,
        replicates: reps,
    }
}

/// The S/N ratio of every run.
pub fn ratios(kind: SnKind, runs: &Runs) -> Result<Vec<f64>, StatsError> {
    ratios_in_frame(kind, runs, &Offset::default())
}

/// The S/N ratio of every run whose replicates are centred on `offset` (see
/// [`ratio_in_frame`]).
pub fn ratios_in_frame(kind: SnKind, runs: &Runs, offset: &Offset) -> Result<Vec<f64>, StatsError> {
    runs.replicates
        .iter()
        .zip(&runs.levels)
        .enumerate()
        .map(|(i, (r, lv))| {
            let names: Vec<String> = runs
                .factors
                .iter()
                .zip(lv)
                .map(|(f, l)| format!("{}={l}", f.name))
                .collect();
            ratio_in_frame(
                kind,
                r,
                offset,
                &format!("{} ({})", i + 1, names.join(", ")),
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratios_by_hand() {
        // y = 1, 2: mean(1/y^2) = (1 + 1/4)/2 = 0.625 -> -10 log10 0.625 = 2.0412;
        // mean(y^2) = 2.5 -> -3.9794; s^2 = 0.5 -> 3.0103; mean^2/s^2 = 2.25/0.5 = 4.5 -> 6.5321.
        let y = [1.0, 2.0];
        let r = |k| ratio(k, &y, "1").unwrap();
        assert!((r(SnKind::LargerTheBetter) - 2.041199826559248).abs() < 1e-12);
        assert!((r(SnKind::SmallerTheBetter) + 3.979400086720376).abs() < 1e-12);
        assert!((r(SnKind::NominalTypeI) - 3.010299956639812).abs() < 1e-12);
        assert!((r(SnKind::NominalTypeII) - 6.532125137753437).abs() < 1e-12);
    }

    #[test]
    fn nominal_needs_replicates() {
        let e = ratio(SnKind::NominalTypeI, &[5.0], "3 (A=1)").unwrap_err();
        assert!(
            e.to_string().contains("run 3 (A=1) has 1 observation"),
            "{e}"
        );
    }

    #[test]
    fn smaller_the_better_rejects_all_zero_run() {
        let e = ratio(SnKind::SmallerTheBetter, &[0.0, 0.0], "4 (a=2, b=2)").unwrap_err();
        assert!(
            e.to_string()
                .contains("run 4 (a=2, b=2) has every response 0"),
            "{e}"
        );
        // One zero among non-zero replicates is fine.
        assert!(ratio(SnKind::SmallerTheBetter, &[5.0, 0.0], "1")
            .unwrap()
            .is_finite());
    }

    #[test]
    fn nominal_type_ii_refuses_a_zero_mean_run() {
        let e = ratio(SnKind::NominalTypeII, &[-1.0, 1.0], "2 (a=1)").unwrap_err();
        assert!(e.to_string().contains("run 2 (a=1) has mean 0"), "{e}");
    }

    #[test]
    fn nominal_variance_is_taken_in_the_offset_frame() {
        // Replicates 1000000000.0001 and 1000000000.0003 (centred on the first: 0 and 2e-4):
        // s^2 = (2e-4)^2 / 2 = 2e-8 exactly in decimal, so type I = -10 log10(2e-8)
        // = 80 - 10 log10 2 = 76.98970004336019. As raw f64 values the spread keeps 4 digits.
        let off = Offset::at(crate::stats::decimal::Decimal::parse("1000000000.0001").unwrap());
        let centred = [0.0, 2e-4];
        let r = ratio_in_frame(SnKind::NominalTypeI, &centred, &off, "1").unwrap();
        assert!((r - (80.0 - 10.0 * 2f64.log10())).abs() < 1e-9, "{r}");
        let raw = ratio(
            SnKind::NominalTypeI,
            &[1000000000.0001, 1000000000.0003],
            "1",
        )
        .unwrap();
        assert!(
            (raw - r).abs() > 1e-6,
            "the raw path should lose digits: {raw} vs {r}"
        );
    }

    #[test]
    fn runs_group_replicates() {
        let f = FactorColumn::from_labels("A", ["x", "y", "x", "y"]);
        let runs = group_runs(&[f], &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(runs.replicates, vec![vec![1.0, 3.0], vec![2.0, 4.0]]);
        assert_eq!(runs.factors[0].codes, vec![0, 1]);
    }
}
