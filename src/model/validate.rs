//! Validation of a parameter set's predictions: leave-one-out over the calibration data (the
//! paper's Table 1 by default) and the hold-out ranges of the paper's Table 4, physics angles and
//! the calibrated discrepancy's predictive intervals side by side. Owns the reader of the Table 4
//! ranges format and the predictive step added to a critical angle.
//!
//! Leave-one-out is honest for the discrepancy: for each row, delta is refitted on the other
//! rows only (priors from the set). The physics parameters stay as calibrated (they were fitted
//! to the same rows, which this check does not undo; said in its output).

use super::calibrate::{load_measurements, parse_measurements, Measurement};
use super::critical::search;
use super::discrepancy::{Discrepancy, Prediction};
use super::geometry::{Nose, Projectile, ProjectileSpec};
use super::params::{ModelParams, Residual};
use super::prepared::Prepared;
use super::target::Target;
use super::ModelError;
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

/// The paper's Table 1 (measured critical angles), embedded at build time.
pub const TABLE1_CSV: &str = include_str!("../../datasets/paper_table1_critical_angles.csv");
/// The paper's Table 4 (simulated critical-angle ranges), embedded at build time.
pub const TABLE4_CSV: &str = include_str!("../../datasets/paper_table4_simulated_ranges.csv");

/// One range of the hold-out table: the critical angle lies in [low, high] deg.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeRow {
    /// Nose name.
    pub nose: String,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Lower end of the range, deg.
    pub low_deg: f64,
    /// Upper end, deg.
    pub high_deg: f64,
}

/// Reads ranges (columns `nose`, `velocity_m_s`, `low_deg`, `high_deg`; `#` lines skipped).
pub fn parse_ranges(text: &str, origin: &str) -> Result<Vec<RangeRow>, ModelError> {
    let err = |line: usize, message: String| ModelError::Data {
        path: origin.to_string(),
        message: format!("line {line}: {message}"),
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (h, header) = lines.next().ok_or_else(|| err(1, "empty file".into()))?;
    let cols: Vec<String> = header
        .split(',')
        .map(|c| c.trim().to_ascii_lowercase())
        .collect();
    let col = |name: &str| {
        cols.iter()
            .position(|c| c == name)
            .ok_or_else(|| err(h + 1, format!("no '{name}' column")))
    };
    let (cn, cv, cl, ch) = (
        col("nose")?,
        col("velocity_m_s")?,
        col("low_deg")?,
        col("high_deg")?,
    );
    let mut out = Vec::new();
    for (i, raw) in lines {
        let line = i + 1;
        let f: Vec<&str> = raw.split(',').map(str::trim).collect();
        let field = |c: usize, name: &str| -> Result<&str, ModelError> {
            f.get(c)
                .copied()
                .filter(|s| !s.is_empty())
                .ok_or_else(|| err(line, format!("field '{name}' is empty")))
        };
        let num = |c: usize, name: &str| -> Result<f64, ModelError> {
            let s = field(c, name)?;
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(line, format!("field '{name}' = '{s}': expected a number")))
        };
        let nose = field(cn, "nose")?;
        Nose::from_name(nose).map_err(|e| err(line, e.to_string()))?;
        let row = RangeRow {
            nose: nose.to_string(),
            velocity_m_s: num(cv, "velocity_m_s")?,
            low_deg: num(cl, "low_deg")?,
            high_deg: num(ch, "high_deg")?,
        };
        if !(row.velocity_m_s > 0.0 && row.low_deg <= row.high_deg) {
            return Err(err(
                line,
                format!(
                    "velocity {} m/s, range {}-{} deg: expected velocity > 0 and low <= high",
                    row.velocity_m_s, row.low_deg, row.high_deg
                ),
            ));
        }
        out.push(row);
    }
    if out.is_empty() {
        return Err(err(1, "no range rows".into()));
    }
    Ok(out)
}

/// A leave-one-out row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LooRow {
    /// Nose name.
    pub nose: String,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Measured critical angle, deg.
    pub measured_deg: f64,
    /// Physics-only critical angle, deg.
    pub physics_deg: f64,
    /// Predictive mean without this row, deg.
    pub predicted_deg: f64,
    /// Predictive sd, deg.
    pub sd_deg: f64,
    /// Lower end of the interval, deg.
    pub low_deg: f64,
    /// Upper end of the interval, deg.
    pub high_deg: f64,
}

/// A hold-out row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HoldoutRow {
    /// Nose name.
    pub nose: String,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Lower end of the published range, deg.
    pub range_low_deg: f64,
    /// Upper end of the published range, deg.
    pub range_high_deg: f64,
    /// Physics-only critical angle, deg.
    pub physics_deg: f64,
    /// Predictive mean (fit on every calibration row), deg.
    pub predicted_deg: f64,
    /// Lower end of the interval, deg.
    pub low_deg: f64,
    /// Upper end of the interval, deg.
    pub high_deg: f64,
}

/// The whole validation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Validation {
    /// Leave-one-out rows.
    pub loo: Vec<LooRow>,
    /// RMS of measured minus leave-one-out predicted, deg.
    pub rms_deg: f64,
    /// Fraction of leave-one-out rows whose measured angle lies in its interval.
    pub coverage: f64,
    /// Leave-one-out rows covered.
    pub loo_covered: usize,
    /// Hold-out rows: ranges of noses without calibration data.
    pub holdout: Vec<HoldoutRow>,
    /// Hold-out ranges the interval overlaps.
    pub holdout_overlap: usize,
    /// RMS of measured minus physics angle over the calibration rows, deg.
    pub physics_rms_deg: f64,
    /// Hold-out cells whose physics angle lies within 2 deg of the range.
    pub physics_holdout_within_2_deg: usize,
    /// Probability content of the intervals.
    pub level: f64,
    /// "the parameter set's" or "default (the set has no `[discrepancy]`)".
    pub priors: String,
    /// Parameter set name.
    pub params: String,
}

/// Physics critical angle of the paper's projectile of `spec` (no ricochet counts as 90 deg).
fn physics_angle(
    spec: &ProjectileSpec,
    target: &Target,
    params: &ModelParams,
    v: f64,
) -> Result<f64, ModelError> {
    let prep = Prepared::new(&Projectile::new(spec)?, target, params)?;
    Ok(search(&prep, v)?.critical_obliquity_deg.unwrap_or(90.0))
}

/// Physics angles of the measurements, as discrepancy rows.
pub fn physics_rows(
    data: &[Measurement],
    params: &ModelParams,
) -> Result<Vec<Residual>, ModelError> {
    data.par_iter()
        .map(|m| {
            Ok(Residual {
                nose: m.spec.nose.name().to_string(),
                material: m.spec.material.name.to_string(),
                velocity_m_s: m.velocity_m_s,
                measured_deg: m.critical_deg,
                model_deg: physics_angle(&m.spec, &m.target, params, m.velocity_m_s)?,
            })
        })
        .collect()
}

/// `params` with its discrepancy fitted on `data`: the physics angles of the rows computed with
/// `params`, the priors kept from the set's own `[discrepancy]` (or the defaults).
pub fn with_discrepancy(
    params: &ModelParams,
    data: &[Measurement],
) -> Result<ModelParams, ModelError> {
    let rows = physics_rows(data, params)?;
    let mut out = params.clone();
    let mut d = params.discrepancy.clone().unwrap_or_default();
    d.data = rows;
    d.validate()?;
    out.discrepancy = Some(d);
    Ok(out)
}

/// Leave-one-out and hold-out validation of `params` on `data` and `ranges`; the hold-out is
/// every range whose nose has no calibration row.
pub fn validate(
    params: &ModelParams,
    data: &[Measurement],
    ranges: &[RangeRow],
) -> Result<Validation, ModelError> {
    let (disc, priors) = match &params.discrepancy {
        Some(d) => (d.clone(), "the parameter set's".to_string()),
        None => (
            Discrepancy::default(),
            "default (the set has no [discrepancy])".to_string(),
        ),
    };
    let rows = physics_rows(data, params)?;
    let mut loo = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let others: Vec<Residual> = rows
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, r)| r.clone())
            .collect();
        let p = disc
            .fit(&others)?
            .predict(&r.nose, &r.material, r.velocity_m_s, r.model_deg);
        loo.push(LooRow {
            nose: r.nose.clone(),
            velocity_m_s: r.velocity_m_s,
            measured_deg: r.measured_deg,
            physics_deg: r.model_deg,
            predicted_deg: p.mean_deg,
            sd_deg: p.sd_deg,
            low_deg: p.low_deg,
            high_deg: p.high_deg,
        });
    }
    let rms = |v: Vec<f64>| (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt();
    let rms_deg = rms(loo
        .iter()
        .map(|r| r.measured_deg - r.predicted_deg)
        .collect());
    let physics_rms_deg = rms(rows.iter().map(|r| r.measured_deg - r.model_deg).collect());
    let loo_covered = loo
        .iter()
        .filter(|r| r.low_deg <= r.measured_deg && r.measured_deg <= r.high_deg)
        .count();
    let full = disc.fit(&rows)?;
    let seen: Vec<&str> = rows.iter().map(|r| r.nose.as_str()).collect();
    let held: Vec<&RangeRow> = ranges
        .iter()
        .filter(|g| {
            Nose::from_name(&g.nose)
                .map(|n| !seen.contains(&n.name()))
                .unwrap_or(false)
        })
        .collect();
    let holdout: Vec<HoldoutRow> = held
        .par_iter()
        .map(|g| {
            let nose = Nose::from_name(&g.nose)?;
            let spec = ProjectileSpec::paper(nose);
            let phys = physics_angle(&spec, &Target::c40(), params, g.velocity_m_s)?;
            let p = full.predict(nose.name(), spec.material.name, g.velocity_m_s, phys);
            Ok(HoldoutRow {
                nose: nose.name().to_string(),
                velocity_m_s: g.velocity_m_s,
                range_low_deg: g.low_deg,
                range_high_deg: g.high_deg,
                physics_deg: phys,
                predicted_deg: p.mean_deg,
                low_deg: p.low_deg,
                high_deg: p.high_deg,
            })
        })
        .collect::<Result<_, ModelError>>()?;
    let holdout_overlap = holdout
        .iter()
        .filter(|h| h.low_deg <= h.range_high_deg && h.range_low_deg <= h.high_deg)
        .count();
    let physics_holdout_within_2_deg = holdout
        .iter()
        .filter(|h| {
            h.physics_deg >= h.range_low_deg - 2.0 && h.physics_deg <= h.range_high_deg + 2.0
        })
        .count();
    Ok(Validation {
        coverage: loo_covered as f64 / loo.len().max(1) as f64,
        loo,
        rms_deg,
        loo_covered,
        holdout,
        holdout_overlap,
        physics_rms_deg,
        physics_holdout_within_2_deg,
        level: disc.level,
        priors,
        params: params.name.clone(),
    })
}

/// [`validate`] on files, or on the embedded Tables 1 and 4 where a path is None.
pub fn validate_files(
    params: &ModelParams,
    data: Option<&Path>,
    ranges: Option<&Path>,
) -> Result<Validation, ModelError> {
    let data = match data {
        Some(p) => load_measurements(p)?,
        None => parse_measurements(TABLE1_CSV, "datasets/paper_table1_critical_angles.csv")?,
    };
    let ranges = match ranges {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| ModelError::Data {
                path: p.display().to_string(),
                message: e.to_string(),
            })?;
            parse_ranges(&text, &p.display().to_string())?
        }
        None => parse_ranges(TABLE4_CSV, "datasets/paper_table4_simulated_ranges.csv")?,
    };
    validate(params, &data, &ranges)
}

/// The predictive distribution of a measured critical angle of a projectile at v for a physics
/// angle,
/// when the set has a discrepancy fit (None otherwise, or without a physics angle).
pub fn prediction(
    params: &ModelParams,
    projectile: &Projectile,
    velocity_m_s: f64,
    physics_deg: Option<f64>,
) -> Result<Option<Prediction>, ModelError> {
    let (nose, material) = (projectile.nose.name(), projectile.material.name);
    match (&params.discrepancy, physics_deg) {
        (Some(d), Some(a)) => Ok(Some(d.predict(nose, material, velocity_m_s, a)?)),
        _ => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_read_and_bad_rows_named() {
        let r = parse_ranges(TABLE4_CSV, "t4").unwrap();
        assert_eq!(r.len(), 12);
        assert_eq!(
            (r[0].nose.as_str(), r[0].low_deg, r[0].high_deg),
            ("flat", 50.0, 50.0)
        );
        let e = parse_ranges(
            "nose,velocity_m_s,low_deg,high_deg\nflat,800,x,5\n",
            "f.csv",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("f.csv") && e.contains("line 2") && e.contains("low_deg"),
            "{e}"
        );
        let e = parse_ranges(
            "nose,velocity_m_s,low_deg,high_deg\nflat,800,60,50\n",
            "f.csv",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("low <= high"), "{e}");
        assert!(parse_ranges("nose,velocity_m_s,low_deg\n", "f.csv").is_err());
    }

    #[test]
    fn table1_is_read_with_its_comment_lines() {
        let d = parse_measurements(TABLE1_CSV, "t1").unwrap();
        assert_eq!(d.len(), 6);
        assert_eq!((d[0].velocity_m_s, d[0].critical_deg), (805.0, 51.0));
        // Line numbers are the file's, comments counted.
        assert_eq!(
            d[0].line,
            TABLE1_CSV
                .lines()
                .position(|l| l.starts_with("flat,805"))
                .unwrap()
                + 1
        );
    }
}
