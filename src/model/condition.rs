//! One model condition: the projectile (nose, shape, material, size), the target, friction, the
//! impact (velocity, obliquity, yaw) and the free-surface override, with every default in one
//! place ([`Condition::default`]: the paper's 10 mm 80 g 35CrMnSi ogive into a C40 half-space)
//! and one way to prepare it ([`Condition::prepare`]). The CLI flags, the planning stage's
//! `key=value` conditions and a study's runs all fill this type.

use super::geometry::{Nose, Projectile, ProjectileSpec, PAPER_DIAMETER_M};
use super::material::Material;
use super::params::{FreeSurface, ModelParams};
use super::prepared::Prepared;
use super::target::{forrestal_s, Target};
use super::ModelError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A model condition; `None` means the default of [`Condition::default`] (or of the material,
/// the target or the parameter set, as each field says).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Condition {
    /// Nose name (flat, hemispherical, ogive, conical and their aliases).
    pub nose: String,
    /// Material name (35CrMnSi, aluminium, tungsten and their aliases).
    pub material: String,
    /// Impact velocity, m/s.
    pub velocity_m_s: f64,
    /// Obliquity from the target normal, deg.
    pub obliquity_deg: f64,
    /// Shank diameter, mm (None: 10 mm, the paper's).
    pub diameter_mm: Option<f64>,
    /// Mass, g (None: the paper's 80 g steel body's length in this material).
    pub mass_g: Option<f64>,
    /// Total length, mm (None: from the mass and density).
    pub length_mm: Option<f64>,
    /// Calibre-radius-head of an ogive nose (None: 3).
    pub crh: Option<f64>,
    /// Cone length, calibres (None: 1.5).
    pub cone_length_calibres: Option<f64>,
    /// Cone half-angle, deg (instead of the length).
    pub cone_half_angle_deg: Option<f64>,
    /// Target unconfined compressive strength, MPa (None: 40, C40; S follows Forrestal's fit).
    pub target_fc_mpa: Option<f64>,
    /// Target density, kg/m^3 (None: 2400).
    pub target_density_kg_m3: Option<f64>,
    /// Strength coefficient S (None: Forrestal's 82.6 fc^-0.544).
    pub target_s: Option<f64>,
    /// Target thickness, mm (None: a half-space).
    pub target_thickness_mm: Option<f64>,
    /// Coulomb friction coefficient (None: 0.1).
    pub friction: Option<f64>,
    /// Free-surface treatment (None: the parameter set's).
    pub free_surface: Option<FreeSurface>,
    /// Yaw at impact, deg (None: the parameter set's).
    pub yaw_deg: Option<f64>,
}

impl Default for Condition {
    fn default() -> Self {
        Condition {
            nose: "ogive".into(),
            material: "35CrMnSi".into(),
            velocity_m_s: 900.0,
            obliquity_deg: 0.0,
            diameter_mm: None,
            mass_g: None,
            length_mm: None,
            crh: None,
            cone_length_calibres: None,
            cone_half_angle_deg: None,
            target_fc_mpa: None,
            target_density_kg_m3: None,
            target_s: None,
            target_thickness_mm: None,
            friction: None,
            free_surface: None,
            yaw_deg: None,
        }
    }
}

impl Condition {
    /// The default condition with this nose, material and velocity.
    pub fn new(nose: &str, material: &str, velocity_m_s: f64) -> Self {
        Condition {
            nose: nose.to_string(),
            material: material.to_string(),
            velocity_m_s,
            ..Condition::default()
        }
    }

    /// The nose with its shape settings; a shape setting for another nose, or both cone
    /// settings, is refused rather than ignored.
    pub fn nose_shape(&self) -> Result<Nose, ModelError> {
        let nose = Nose::from_name(&self.nose)?;
        let cone_set = self.cone_length_calibres.is_some() || self.cone_half_angle_deg.is_some();
        let refuse = |m: String| Err(ModelError::Domain(m));
        match nose {
            Nose::Ogive { .. } if cone_set => refuse(format!(
                "--cone-length-calibres and --cone-half-angle-deg apply to a conical nose, not to \
                 '{}' (cone_length_calibres, cone_half_angle_deg in a condition)",
                self.nose
            )),
            Nose::Ogive { .. } => Ok(self.crh.map_or(nose, |c| nose.with_psi(c))),
            Nose::Conical { .. } if self.crh.is_some() => refuse(format!(
                "--crh applies to an ogive nose, not to '{}' (crh in a condition)",
                self.nose
            )),
            Nose::Conical { .. } => match (self.cone_length_calibres, self.cone_half_angle_deg) {
                (Some(_), Some(_)) => refuse(
                    "--cone-length-calibres and --cone-half-angle-deg both set the cone: give one"
                        .into(),
                ),
                (Some(l), None) => Ok(nose.with_psi(l)),
                (None, Some(h)) => Nose::cone_from_half_angle_deg(h),
                (None, None) => Ok(nose),
            },
            _ if self.crh.is_some() => refuse(format!(
                "--crh applies to an ogive nose, not to '{}' (crh in a condition)",
                self.nose
            )),
            _ if cone_set => refuse(format!(
                "--cone-length-calibres and --cone-half-angle-deg apply to a conical nose, not to \
                 '{}' (cone_length_calibres, cone_half_angle_deg in a condition)",
                self.nose
            )),
            _ => Ok(nose),
        }
    }

    /// The projectile of this condition.
    pub fn projectile(&self) -> Result<Projectile, ModelError> {
        let spec = ProjectileSpec {
            nose: self.nose_shape()?,
            material: Material::from_name(&self.material)?,
            diameter_m: self.diameter_mm.map_or(PAPER_DIAMETER_M, |d| d / 1e3),
            mass_kg: self.mass_g.map(|g| g / 1e3),
            length_m: self.length_mm.map(|l| l / 1e3),
            cg_from_tip_m: None,
        };
        Projectile::new(&spec)
    }

    /// The target of this condition (C40 with the overrides), validated.
    pub fn target(&self) -> Result<Target, ModelError> {
        let mut target = Target::c40();
        if let Some(fc) = self.target_fc_mpa {
            target.fc_pa = fc * 1e6;
            target.s = forrestal_s(target.fc_pa);
        }
        if let Some(rho) = self.target_density_kg_m3 {
            target.density_kg_m3 = rho;
        }
        if let Some(s) = self.target_s {
            target.s = s;
        }
        if let Some(t) = self.target_thickness_mm {
            target.thickness_m = Some(t / 1e3);
        }
        if let Some(mu) = self.friction {
            target.friction = mu;
        }
        target.validate()?;
        Ok(target)
    }

    /// `base` with this condition's overrides (free surface, yaw), validated.
    pub fn params(&self, base: &ModelParams) -> Result<ModelParams, ModelError> {
        let mut params = base.clone();
        if let Some(fs) = self.free_surface {
            params.free_surface = fs;
        }
        if let Some(y) = self.yaw_deg {
            params.yaw_deg = y;
        }
        // A friction named by the condition is the target's, and wins over the set's.
        if self.friction.is_some() {
            params.friction = None;
        }
        params.validate()?;
        Ok(params)
    }

    /// Projectile, target and parameters, prepared for shots.
    pub fn prepare(&self, base: &ModelParams) -> Result<Prepared, ModelError> {
        Prepared::new(&self.projectile()?, &self.target()?, &self.params(base)?)
    }
}

/// The parameter set in a file, or the shipped default set when none is named.
pub fn load_params(path: Option<&Path>) -> Result<ModelParams, ModelError> {
    match path {
        Some(p) => ModelParams::load(p),
        None => Ok(ModelParams::default_calibrated()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sets_friction_applies_unless_the_condition_names_one() {
        let base = ModelParams {
            friction: Some(0.02),
            ..ModelParams::uncalibrated()
        };
        let prep = Condition::default().prepare(&base).unwrap();
        assert_eq!(prep.target.friction, 0.02);
        let named = Condition {
            friction: Some(0.3),
            ..Condition::default()
        };
        assert_eq!(named.prepare(&base).unwrap().target.friction, 0.3);
        // A set without one keeps the target's (the paper's 0.1).
        let plain = Condition::default()
            .prepare(&ModelParams::uncalibrated())
            .unwrap();
        assert_eq!(plain.target.friction, 0.1);
        assert!(ModelParams::from_toml("friction = -0.1", "x").is_err());
    }

    #[test]
    fn default_condition_is_the_papers_shot() {
        let c = Condition::default();
        let p = c.projectile().unwrap();
        let paper = Projectile::new(&ProjectileSpec::paper(Nose::Ogive { crh: 3.0 })).unwrap();
        assert_eq!(p, paper);
        assert_eq!(c.target().unwrap(), Target::c40());
        let base = ModelParams::default_calibrated();
        assert_eq!(c.params(&base).unwrap(), base);
    }

    #[test]
    fn shape_settings_for_another_nose_are_refused() {
        let mut c = Condition::new("conical", "steel", 900.0);
        c.crh = Some(3.0);
        assert!(c
            .projectile()
            .unwrap_err()
            .to_string()
            .contains("--crh applies"));
        let mut c = Condition::new("ogive", "steel", 900.0);
        c.cone_length_calibres = Some(2.0);
        assert!(c.projectile().is_err());
        let mut c = Condition::new("flat", "steel", 900.0);
        c.crh = Some(2.0);
        assert!(c.projectile().is_err());
        let mut c = Condition::new("cone", "steel", 900.0);
        c.cone_length_calibres = Some(2.0);
        c.cone_half_angle_deg = Some(20.0);
        assert!(c.projectile().unwrap_err().to_string().contains("give one"));
        c.cone_half_angle_deg = None;
        assert_eq!(c.projectile().unwrap().nose.psi(), 2.0);
    }

    #[test]
    fn overrides_reach_target_and_params() {
        let c = Condition {
            target_fc_mpa: Some(60.0),
            target_thickness_mm: Some(200.0),
            friction: Some(0.0),
            yaw_deg: Some(1.5),
            free_surface: Some(FreeSurface::Ramp),
            ..Condition::default()
        };
        let t = c.target().unwrap();
        assert_eq!((t.fc_pa, t.s, t.friction), (60e6, forrestal_s(60e6), 0.0));
        assert_eq!(t.thickness_m, Some(0.2));
        let p = c.params(&ModelParams::uncalibrated()).unwrap();
        assert_eq!((p.yaw_deg, p.free_surface), (1.5, FreeSurface::Ramp));
    }
}
