//! The charge-to-velocity regression of a timer log, with inverse prediction ("what charge for
//! 900 m/s?"): the polynomial fit of each good shot's velocity on its `charge_g`, as
//! `ricochet summary` reports it. This module owns choosing the shots and shaping the answer;
//! the fit and its intervals are [`super::regress`]'s.

use super::regress::{Coefficient, Fit, PolynomialStream};
use super::StatsError;
use crate::data::process::Processed;
use crate::data::schema::ShotLog;
use serde::Serialize;

/// The fit, or why there is none.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum ChargeRegression {
    /// The fit and the inverse predictions asked for.
    Fit(ChargeFit),
    /// The log has a charge column but the fit is not possible (too few shots, ...).
    Note {
        /// Why, in words.
        note: String,
    },
}

/// A charge-to-velocity fit.
#[derive(Debug, Clone, Serialize)]
pub struct ChargeFit {
    /// Always `velocity_m_s`.
    pub response: &'static str,
    /// Always `charge_g`.
    pub predictor: &'static str,
    /// Polynomial degree.
    pub degree: usize,
    /// Shots in the fit.
    pub n: usize,
    /// Coefficients, constant first.
    pub coefficients: Vec<Coefficient>,
    /// Residual standard deviation, m/s.
    pub residual_sd_m_s: f64,
    /// Coefficient of determination.
    pub r_squared: f64,
    /// Residual degrees of freedom.
    pub df_residual: usize,
    /// The charge for each target velocity.
    pub inverse: Vec<InverseCharge>,
}

/// The charge that gives a target velocity.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum InverseCharge {
    /// Found, with its confidence and prediction intervals.
    Found {
        /// The target velocity, m/s.
        velocity_m_s: f64,
        /// The charge, g.
        charge_g: f64,
        /// Confidence interval of the charge, g (None when open in the search range).
        ci_charge_g: Option<[f64; 2]>,
        /// Prediction interval of the charge, g (None when open).
        pi_charge_g: Option<[f64; 2]>,
        /// Confidence level.
        level: f64,
    },
    /// Not found, with the reason.
    Missing {
        /// The target velocity, m/s.
        velocity_m_s: f64,
        /// Always null.
        charge_g: Option<f64>,
        /// Why, in words.
        note: String,
    },
}

/// Fits velocity on charge over the good shots; `None` when the log has no `charge_g` column.
pub fn charge_regression(
    log: &ShotLog,
    processed: &Processed,
    degree: usize,
    level: f64,
    target_velocities_m_s: &[f64],
) -> Option<ChargeRegression> {
    log.number_column("charge_g")?;
    let pairs = || {
        processed
            .shots
            .iter()
            .filter_map(|s| log.number("charge_g", s.row).map(|c| (c, s.velocity_m_s)))
    };
    let mut first = PolynomialStream::new(degree);
    pairs().for_each(|(c, v)| first.push(c, v));
    let mut second = first.second_pass();
    pairs().for_each(|(c, v)| second.push(c, v));
    Some(charge_regression_from_fit(
        second.fit(),
        degree,
        level,
        target_velocities_m_s,
    ))
}

/// Shapes the fit of velocity on charge (the good shots that have a charge: a
/// [`PolynomialStream`] fed twice, in memory that does not grow with the log) into the answer,
/// with the inverse predictions; a failed fit becomes a note.
pub fn charge_regression_from_fit(
    fit: Result<Fit, StatsError>,
    degree: usize,
    level: f64,
    target_velocities_m_s: &[f64],
) -> ChargeRegression {
    let fit = match fit {
        Ok(f) => f,
        Err(e) => {
            return ChargeRegression::Note {
                note: format!("no charge-to-velocity fit: {e}"),
            }
        }
    };
    let inverse = target_velocities_m_s
        .iter()
        .map(|&v| match fit.inverse(v, level) {
            Ok(inv) => InverseCharge::Found {
                velocity_m_s: v,
                charge_g: inv.x,
                ci_charge_g: inv.ci,
                pi_charge_g: inv.pi,
                level: inv.level,
            },
            Err(e) => InverseCharge::Missing {
                velocity_m_s: v,
                charge_g: None,
                note: e.to_string(),
            },
        })
        .collect();
    ChargeRegression::Fit(ChargeFit {
        response: "velocity_m_s",
        predictor: "charge_g",
        degree,
        n: fit.n,
        coefficients: fit.coefficients,
        residual_sd_m_s: fit.residual_sd,
        r_squared: fit.r_squared,
        df_residual: fit.df_residual,
        inverse,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::process::{process, VelocityOptions};
    use crate::data::schema::{log_from_text, ColumnMap};

    #[test]
    fn a_line_through_three_charges_and_its_inverse() {
        // v = 5 charge + 600 exactly (1 m base: interval = 1e6 / v us: 800, 1000, 1600 m/s at
        // 40, 80, 200 g), so 900 m/s needs 60 g.
        let text = "shot_id,charge_g,spacing_m,interval_us\n\
                    A,40,1,1250\nB,80,1,1000\nC,200,1,625\nD,40,1,1250\n";
        let log = log_from_text(text, &ColumnMap::default()).unwrap();
        let p = process(&log, &VelocityOptions::default());
        let Some(ChargeRegression::Fit(f)) = charge_regression(&log, &p, 1, 0.95, &[900.0]) else {
            panic!("no fit");
        };
        assert_eq!(f.n, 4);
        assert!((f.coefficients[1].estimate - 5.0).abs() < 1e-9);
        match &f.inverse[0] {
            InverseCharge::Found { charge_g, .. } => assert!((charge_g - 60.0).abs() < 1e-6),
            other => panic!("{other:?}"),
        }
        let no_charge = log_from_text(
            "shot_id,spacing_m,interval_us\nA,1,1000\n",
            &ColumnMap::default(),
        )
        .unwrap();
        let p = process(&no_charge, &VelocityOptions::default());
        assert!(charge_regression(&no_charge, &p, 1, 0.95, &[900.0]).is_none());
    }
}
