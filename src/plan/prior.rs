//! Where the Bayesian design's prior on the critical angle comes from: the model's predictive
//! distribution for a condition (mean and sd, deg), behind one small trait so that the source can
//! be changed in one place.
//!
//! [`PhysicsPrior`] (the default) takes the mean from the physics model's critical angle
//! ([`super::seed::model_critical_deg`]) and a stated sd: 3.6 deg, the RMS error of the default
//! calibrated parameter set against the paper's Table 1 (README, "Known limits"). A source that
//! reads a calibrated predictive interval (the model's `prediction: {mean_deg, sd_deg}`) replaces
//! it by implementing [`PriorSource`].

use super::seed::{self, Condition};
use super::PlanError;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The default predictive sd of the physics model's critical angle, deg: the default parameter
/// set's RMS error against the paper's Table 1.
pub const DEFAULT_PREDICTIVE_SD_DEG: f64 = 3.6;

/// The model's predictive distribution of the critical angle for a condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Predictive {
    /// Predictive mean, deg.
    pub mean_deg: f64,
    /// Predictive standard deviation, deg.
    pub sd_deg: f64,
    /// Where the numbers come from.
    pub source: String,
}

/// A source of predictive priors.
pub trait PriorSource: Send + Sync {
    /// The predictive distribution of the critical angle at `condition`.
    fn predictive(&self, condition: &Condition) -> Result<Predictive, PlanError>;
}

/// The physics model's critical angle with a stated sd.
#[derive(Debug, Clone, PartialEq)]
pub struct PhysicsPrior {
    /// Model parameter set (None: the default calibrated one).
    pub params: Option<PathBuf>,
    /// The stated predictive sd, deg.
    pub sd_deg: f64,
}

impl PhysicsPrior {
    /// The physics prior with the default sd ([`DEFAULT_PREDICTIVE_SD_DEG`]).
    pub fn new(params: Option<&Path>) -> Self {
        Self {
            params: params.map(Path::to_path_buf),
            sd_deg: DEFAULT_PREDICTIVE_SD_DEG,
        }
    }

    /// The same with another sd, checked.
    pub fn with_sd(mut self, sd_deg: f64) -> Result<Self, PlanError> {
        if !(sd_deg.is_finite() && sd_deg > 0.0) {
            return Err(PlanError::Spec(format!(
                "predictive sd {sd_deg} deg: expected a positive number"
            )));
        }
        self.sd_deg = sd_deg;
        Ok(self)
    }
}

impl PriorSource for PhysicsPrior {
    fn predictive(&self, condition: &Condition) -> Result<Predictive, PlanError> {
        Ok(Predictive {
            mean_deg: seed::model_critical_deg(condition, self.params.as_deref())?,
            sd_deg: self.sd_deg,
            source: format!(
                "physics model critical angle, stated sd {} deg (the default set's RMS error on the paper's Table 1)",
                self.sd_deg
            ),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn physics_prior_is_the_model_angle_with_the_stated_sd() {
        let c = Condition::parse("nose=ogive,material=35CrMnSi,velocity_m_s=900").unwrap();
        let p = PhysicsPrior::new(None).predictive(&c).unwrap();
        assert_eq!(p.mean_deg, seed::model_critical_deg(&c, None).unwrap());
        assert_eq!(p.sd_deg, 3.6);
        assert!(PhysicsPrior::new(None).with_sd(0.0).is_err());
    }
}
