//! The oblique-penetration and ricochet model (Xue, Shen & Wang 2016, section 2, made fast and
//! testable): a rigid body of revolution, a differential-area force law with cavity-expansion
//! normal stress on every wetted element, a free-surface treatment, friction, and planar
//! rigid-body motion integrated by an adaptive Dormand-Prince scheme with event detection.
//! Owns geometry, materials, target, the one model [`Condition`] (every default in one place),
//! force law, integrator, outcomes, the critical ricochet angle, validity flags, calibration, the
//! calibrated discrepancy with its predictive intervals ([`discrepancy`]) and their validation
//! against the paper's Tables 1 and 4 ([`validate`]). It knows nothing of the CLI or designs.
//!
//! Module order (no cycles): `smooth`, `integrate`, `material`, `geometry`, `target`, `discrepancy`,
//! `params`, `surface`, `tunnel`, `force`, `shot`, `prepared`, `validity`,
//! `trajectory`, `critical`, `condition`, `map`, `calibrate`, `validate`; each uses only those
//! before it.
//!
//! # API
//! ```
//! use ricochet::model::{self, ModelParams, Nose, Material, Projectile, ProjectileSpec, Target};
//! let spec = ProjectileSpec { material: Material::from_name("steel")?, ..ProjectileSpec::paper(Nose::from_name("ogive")?) };
//! let projectile = Projectile::new(&spec)?;
//! let params = ModelParams::default_calibrated();
//! let shot = model::simulate(&projectile, &Target::c40(), &params, 900.0, 30.0)?;
//! assert_eq!(shot.outcome, model::Outcome::Embed);
//! let crit = model::critical_angle(&projectile, &Target::c40(), &params, 900.0)?;
//! assert!(crit.critical_obliquity_deg.is_some());
//! # Ok::<(), model::ModelError>(())
//! ```
//! Every type is `Send + Sync`; for many shots on one projectile build a [`Prepared`] once (the
//! surface table) and call [`Prepared::shot`] or [`critical::search`] on it, e.g. under rayon.
//!
//! Conventions: SI units; the target is y < 0 with its free surface at y = 0; obliquity is
//! measured from the target normal (0 = normal impact); yaw is positive with the nose turned
//! toward the free surface.

pub mod calibrate;
pub mod condition;
pub mod critical;
pub mod discrepancy;
pub mod force;
pub mod geometry;
pub mod integrate;
pub mod map;
pub mod material;
pub mod params;
pub mod prepared;
pub mod shot;
pub mod smooth;
pub mod surface;
pub mod target;
pub mod trajectory;
pub mod tunnel;
pub mod validate;
pub mod validity;

#[cfg(test)]
mod acceptance;

pub use condition::Condition;
pub use critical::CriticalAngle;
pub use geometry::{Nose, Projectile, ProjectileSpec};
pub use material::Material;
pub use params::{
    Deformation, ErodingLoad, FreeSurface, ModelParams, ShankContact, SpallObliquityLaw,
    SpallVelocityLaw, StressLaw,
};
pub use target::Target;
pub use trajectory::{Mode, Outcome, Prepared, Shot, TrajectoryPoint};

/// Errors of the model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// An input outside the model's domain (obliquity >= 90, negative mass, ...).
    #[error("outside the model's domain: {0}")]
    Domain(String),
    /// A parameter file that cannot be read or is invalid.
    #[error("parameter set {path}: {message}")]
    Params {
        /// The file (or origin) of the set.
        path: String,
        /// What was wrong.
        message: String,
    },
    /// A calibration data file that cannot be read or is invalid.
    #[error("calibration data {path}: {message}")]
    Data {
        /// The file.
        path: String,
        /// What was wrong, naming line and field.
        message: String,
    },
    /// The integrator hit its step or time cap.
    #[error("integration stopped: {0}")]
    StepLimit(String),
    /// A numerical failure (step size collapse, non-finite state).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// An internal error.
    #[error("internal error: {0}")]
    Internal(String),
}

/// Simulates one shot (followed to exit, rest or perforation).
pub fn simulate(
    projectile: &Projectile,
    target: &Target,
    params: &ModelParams,
    velocity_m_s: f64,
    obliquity_deg: f64,
) -> Result<Shot, ModelError> {
    Prepared::new(projectile, target, params)?.shot(velocity_m_s, obliquity_deg, Mode::Full, None)
}

/// Critical ricochet obliquity at one velocity (scan + bisection, see [`critical`]).
pub fn critical_angle(
    projectile: &Projectile,
    target: &Target,
    params: &ModelParams,
    velocity_m_s: f64,
) -> Result<CriticalAngle, ModelError> {
    validity::check_shot_domain(velocity_m_s, 0.0)?;
    critical::search(&Prepared::new(projectile, target, params)?, velocity_m_s)
}
