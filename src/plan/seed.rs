//! Model seeding: the first stimulus and the initial bracket of a sequential test from the
//! penetration model's critical angle for the condition.
//!
//! The seeded start is `[theta_m - w, theta_m + w]` (clamped to 0-89.9 deg), `theta_m` the
//! model's critical obliquity at the condition's velocity and `w` a stated prior width (default
//! 8 deg: about 2.7 times the model's 3 deg RMS error on the paper's Table 1, the calibration
//! target of the model). Every method's first shot is then at (or, for 3pod, around) `theta_m`.
//! The parameter set is the model's default calibrated one unless a file is given (`--params`).
//!
//! What a seed can save (measured by `ricochet plan compare`, mean shots to first estimate in
//! its table): only the search for overlapping outcomes. Neyer and 3pod halve their bracket, so
//! a 16 deg seeded bracket instead of a 59 deg generic one saves about log2(59 / 16), two shots;
//! Langlie returns to its limits whenever a run is unbalanced, so narrow limits save more;
//! Bruceton walks in fixed steps and saves the distance from the generic midpoint in steps.
//! The shots that narrow the interval once the fit exists are nearly the same from either start
//! (about one more for 3pod from the generic bracket, whose first shots lie far out).
//!
//! A condition is written `nose=ogive,material=35CrMnSi,velocity_m_s=900`; the optional keys
//! `mass_g`, `diameter_mm`, `crh` and `yaw_deg` change the projectile or the impact yaw.

use super::{PlanError, Start};
use crate::model::{self, ModelParams, Projectile, Target};
use serde::Serialize;
use std::path::Path;

/// Default prior half-width of the seeded bracket, deg.
pub const DEFAULT_PRIOR_WIDTH_DEG: f64 = 8.0;

/// A test condition: projectile, velocity and the model's parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Condition {
    /// Nose name as given.
    pub nose: String,
    /// Material name as given.
    pub material: String,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Projectile mass, g (None: the model's default for the nose and material).
    pub mass_g: Option<f64>,
    /// Diameter, mm (None: 10 mm, the paper's).
    pub diameter_mm: Option<f64>,
    /// CRH of an ogive (None: the model's default).
    pub crh: Option<f64>,
    /// Impact yaw, deg (None: the parameter set's).
    pub yaw_deg: Option<f64>,
}

fn number(key: &str, value: &str) -> Result<f64, PlanError> {
    value
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| {
            PlanError::Spec(format!(
                "condition: {key} = '{value}' is not a number (expected e.g. {key}=900)"
            ))
        })
}

impl Condition {
    /// Parses `key=value,key=value` (keys: nose, material, velocity_m_s, mass_g, diameter_mm,
    /// crh, yaw_deg; nose and material default to ogive and 35CrMnSi, velocity is required).
    pub fn parse(text: &str) -> Result<Self, PlanError> {
        let mut c = Condition {
            nose: "ogive".into(),
            material: "35CrMnSi".into(),
            velocity_m_s: f64::NAN,
            mass_g: None,
            diameter_mm: None,
            crh: None,
            yaw_deg: None,
        };
        for part in text.split(',').filter(|p| !p.trim().is_empty()) {
            let (k, v) = part.split_once('=').ok_or_else(|| {
                PlanError::Spec(format!(
                    "condition: '{part}' is not key=value (expected e.g. nose=ogive,material=35CrMnSi,velocity_m_s=900)"
                ))
            })?;
            let (k, v) = (k.trim(), v.trim());
            match k {
                "nose" => c.nose = v.to_string(),
                "material" => c.material = v.to_string(),
                "velocity_m_s" => c.velocity_m_s = number(k, v)?,
                "mass_g" => c.mass_g = Some(number(k, v)?),
                "diameter_mm" => c.diameter_mm = Some(number(k, v)?),
                "crh" => c.crh = Some(number(k, v)?),
                "yaw_deg" => c.yaw_deg = Some(number(k, v)?),
                _ => {
                    return Err(PlanError::Spec(format!(
                        "condition: unknown key '{k}' (expected nose, material, velocity_m_s, mass_g, diameter_mm, crh, yaw_deg)"
                    )))
                }
            }
        }
        if !c.velocity_m_s.is_finite() {
            return Err(PlanError::Spec(
                "condition: velocity_m_s is required (e.g. velocity_m_s=900)".into(),
            ));
        }
        Ok(c)
    }

    /// This condition as the model's one condition type (C40 target, impact at this velocity).
    pub fn model_condition(&self) -> model::Condition {
        model::Condition {
            mass_g: self.mass_g,
            diameter_mm: self.diameter_mm,
            crh: self.crh,
            yaw_deg: self.yaw_deg,
            ..model::Condition::new(&self.nose, &self.material, self.velocity_m_s)
        }
    }

    /// The model's projectile for this condition.
    pub fn projectile(&self) -> Result<Projectile, PlanError> {
        Ok(self.model_condition().projectile()?)
    }

    /// The parameter set (from `params` or the default calibrated one), with this yaw.
    pub fn params(&self, params: Option<&Path>) -> Result<ModelParams, PlanError> {
        let base = model::condition::load_params(params)?;
        Ok(self.model_condition().params(&base)?)
    }
}

/// A model-seeded start and where it came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Seeded {
    /// The start handed to the design.
    pub start: Start,
    /// The model's critical obliquity, deg.
    pub model_critical_deg: f64,
    /// The prior half-width used, deg.
    pub prior_width_deg: f64,
    /// Name of the model's parameter set.
    pub params: String,
}

/// The model's critical obliquity for a condition (C40 target).
pub fn model_critical_deg(condition: &Condition, params: Option<&Path>) -> Result<f64, PlanError> {
    let projectile = condition.projectile()?;
    let prm = condition.params(params)?;
    let crit = model::critical_angle(&projectile, &Target::c40(), &prm, condition.velocity_m_s)?;
    crit.critical_obliquity_deg.ok_or_else(|| {
        PlanError::Spec(format!(
            "the model predicts no ricochet at {} m/s for {} {} ({}): no critical angle to seed from",
            condition.velocity_m_s, condition.nose, condition.material, crit.status
        ))
    })
}

/// The seeded start around a model critical angle `theta_m`.
pub fn start_around(
    theta_m: f64,
    prior_width_deg: f64,
    sigma_guess: f64,
) -> Result<Start, PlanError> {
    if !(prior_width_deg.is_finite() && prior_width_deg > 0.0) {
        return Err(PlanError::Spec(format!(
            "prior width {prior_width_deg} deg: expected a positive number"
        )));
    }
    let low = (theta_m - prior_width_deg).max(0.0);
    let high = (theta_m + prior_width_deg).min(89.9);
    Start::new(low, high, sigma_guess)
}

/// Seeds a start from the model for a condition.
pub fn seed(
    condition: &Condition,
    params: Option<&Path>,
    prior_width_deg: f64,
    sigma_guess: f64,
) -> Result<Seeded, PlanError> {
    let theta = model_critical_deg(condition, params)?;
    let prm = condition.params(params)?;
    Ok(Seeded {
        start: start_around(theta, prior_width_deg, sigma_guess)?,
        model_critical_deg: theta,
        prior_width_deg,
        params: prm.name,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn condition_parses_and_rejects() {
        let c = Condition::parse("nose=ogive,material=35CrMnSi,velocity_m_s=900").unwrap();
        assert_eq!((c.nose.as_str(), c.velocity_m_s), ("ogive", 900.0));
        assert!(Condition::parse("nose=ogive").is_err());
        assert!(Condition::parse("velocity_m_s=fast").is_err());
        assert!(Condition::parse("velocity_m_s=900,colour=red").is_err());
    }

    #[test]
    fn start_is_centred_on_the_model_and_clamped() {
        let s = start_around(62.0, 8.0, 3.0).unwrap();
        assert_eq!((s.low, s.high, s.mid()), (54.0, 70.0, 62.0));
        let s = start_around(85.0, 8.0, 3.0).unwrap();
        assert_eq!((s.low, s.high), (77.0, 89.9));
    }

    #[test]
    fn seeding_uses_the_model_critical_angle() {
        let c = Condition::parse("nose=ogive,material=35CrMnSi,velocity_m_s=900").unwrap();
        let s = seed(&c, None, 8.0, 3.0).unwrap();
        let projectile = c.projectile().unwrap();
        let direct = model::critical_angle(
            &projectile,
            &Target::c40(),
            &ModelParams::default_calibrated(),
            900.0,
        )
        .unwrap()
        .critical_obliquity_deg
        .unwrap();
        assert_eq!(s.model_critical_deg, direct);
        assert!((s.start.mid() - direct).abs() < 1e-9 || s.start.high == 89.9);
    }
}
