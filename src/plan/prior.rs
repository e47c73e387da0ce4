//! Where the Bayesian design's prior on the critical angle (and the centre of the seeded start)
//! comes from: the model's predictive distribution for a condition (mean and sd, deg), behind one
//! small trait so that the source can be changed in one place.
//!
//! [`ModelPrior`] (the default) takes mean and sd from the calibrated prediction of the parameter
//! set (`prediction: {mean_deg, sd_deg, ...}` of `ricochet critical-angle --format json`, the
//! Kennedy & O'Hagan discrepancy of [`crate::model::discrepancy`]) when the set has a
//! `[discrepancy]` fit, and otherwise falls back to the physics model's critical angle
//! ([`super::seed::model_critical_deg`]) with a stated sd: 3.6 deg, the RMS error of the default
//! calibrated parameter set against the paper's Table 1 (README, "Known limits"). Which of the two
//! was used is in [`Predictive::basis`]. An explicit sd (`--prior-sd-deg`) replaces the sd of
//! either. (The calibrated sd is that of a new *measured* critical angle, scatter of a measurement
//! included: the prior is a little wider than the model's uncertainty about the true angle alone.)

use super::seed::{self, Condition};
use super::PlanError;
use crate::model;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The fallback predictive sd of the physics model's critical angle, deg: the default parameter
/// set's RMS error against the paper's Table 1.
pub const DEFAULT_PREDICTIVE_SD_DEG: f64 = 3.6;

/// What a predictive distribution was taken from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PriorBasis {
    /// The parameter set's calibrated prediction (mean and sd of its discrepancy fit).
    CalibratedPrediction,
    /// The physics model's critical angle with the stated sd (the set has no discrepancy fit).
    PhysicsFallback,
}

/// The model's predictive distribution of the critical angle for a condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Predictive {
    /// Predictive mean, deg.
    pub mean_deg: f64,
    /// Predictive standard deviation, deg.
    pub sd_deg: f64,
    /// The physics model's critical angle, deg (the mean of the fallback).
    pub physics_deg: f64,
    /// Which distribution the mean and sd were taken from.
    pub basis: PriorBasis,
    /// Where the numbers come from, in words.
    pub source: String,
}

/// A source of predictive priors.
pub trait PriorSource: Send + Sync {
    /// The predictive distribution of the critical angle at `condition`.
    fn predictive(&self, condition: &Condition) -> Result<Predictive, PlanError>;
}

/// The model's predictive distribution: the calibrated prediction when the parameter set has a
/// discrepancy fit, else the physics angle with the stated fallback sd (see the module header).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelPrior {
    /// Model parameter set (None: the default calibrated one).
    pub params: Option<PathBuf>,
    /// The sd of the physics fallback, deg.
    pub fallback_sd_deg: f64,
    /// An sd that replaces the prediction's (and the fallback's), deg.
    pub sd_override_deg: Option<f64>,
}

impl ModelPrior {
    /// The model prior with the default fallback sd ([`DEFAULT_PREDICTIVE_SD_DEG`]).
    pub fn new(params: Option<&Path>) -> Self {
        Self {
            params: params.map(Path::to_path_buf),
            fallback_sd_deg: DEFAULT_PREDICTIVE_SD_DEG,
            sd_override_deg: None,
        }
    }

    /// The same with an sd that replaces the predictive one, checked.
    pub fn with_sd(mut self, sd_deg: f64) -> Result<Self, PlanError> {
        if !(sd_deg.is_finite() && sd_deg > 0.0) {
            return Err(PlanError::Spec(format!(
                "predictive sd {sd_deg} deg: expected a positive number"
            )));
        }
        self.sd_override_deg = Some(sd_deg);
        Ok(self)
    }
}

impl PriorSource for ModelPrior {
    fn predictive(&self, condition: &Condition) -> Result<Predictive, PlanError> {
        let params = self.params.as_deref();
        let physics_deg = seed::model_critical_deg(condition, params)?;
        let prm = condition.params(params)?;
        let projectile = condition.projectile()?;
        let prediction = model::validate::prediction(
            &prm,
            &projectile,
            condition.velocity_m_s,
            Some(physics_deg),
        )?;
        let set = params.map_or("the default parameter set".to_string(), |p| {
            p.display().to_string()
        });
        let (mean_deg, sd_deg, basis, mut source) = match prediction {
            Some(p) if p.mean_deg.is_finite() && p.sd_deg.is_finite() && p.sd_deg > 0.0 => (
                p.mean_deg,
                p.sd_deg,
                PriorBasis::CalibratedPrediction,
                format!(
                    "calibrated prediction of {set} (discrepancy fit): mean {:.2} deg, sd {:.2} deg (physics angle {physics_deg:.2} deg)",
                    p.mean_deg, p.sd_deg
                ),
            ),
            _ => (
                physics_deg,
                self.fallback_sd_deg,
                PriorBasis::PhysicsFallback,
                format!(
                    "physics critical angle of {set} ({physics_deg:.2} deg; the set has no discrepancy fit), stated sd {} deg (the default set's RMS error on the paper's Table 1)",
                    self.fallback_sd_deg
                ),
            ),
        };
        let sd_deg = match self.sd_override_deg {
            Some(sd) => {
                source.push_str(&format!("; sd replaced by --prior-sd-deg {sd}"));
                sd
            }
            None => sd_deg,
        };
        Ok(Predictive {
            mean_deg,
            sd_deg,
            physics_deg,
            basis,
            source,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prior_is_the_calibrated_prediction_when_the_set_has_one() {
        // The default set carries a discrepancy fit: mean and sd are exactly those of the
        // model's own prediction (what `critical-angle --format json` prints).
        let c = Condition::parse("nose=ogive,material=35CrMnSi,velocity_m_s=900").unwrap();
        let p = ModelPrior::new(None).predictive(&c).unwrap();
        let physics = seed::model_critical_deg(&c, None).unwrap();
        let want = model::validate::prediction(
            &c.params(None).unwrap(),
            &c.projectile().unwrap(),
            900.0,
            Some(physics),
        )
        .unwrap()
        .expect("the default set has a discrepancy fit");
        assert_eq!(p.basis, PriorBasis::CalibratedPrediction);
        assert_eq!((p.mean_deg, p.sd_deg), (want.mean_deg, want.sd_deg));
        assert_eq!(p.physics_deg, physics);
        let q = ModelPrior::new(None)
            .with_sd(2.5)
            .unwrap()
            .predictive(&c)
            .unwrap();
        assert_eq!((q.mean_deg, q.sd_deg), (want.mean_deg, 2.5));
        assert!(ModelPrior::new(None).with_sd(0.0).is_err());
    }

    #[test]
    fn a_set_without_a_discrepancy_fit_falls_back_to_the_physics_angle() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("params/table1-scab.toml");
        let c = Condition::parse("nose=ogive,material=35CrMnSi,velocity_m_s=900").unwrap();
        let p = ModelPrior::new(Some(&path)).predictive(&c).unwrap();
        assert_eq!(p.basis, PriorBasis::PhysicsFallback);
        assert_eq!(
            p.mean_deg,
            seed::model_critical_deg(&c, Some(&path)).unwrap()
        );
        assert_eq!(p.sd_deg, DEFAULT_PREDICTIVE_SD_DEG);
        assert!(p.source.contains("no discrepancy fit"), "{}", p.source);
    }
}
