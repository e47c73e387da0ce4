//! The concrete target: a half-space or a slab of finite thickness, with its unconfined strength,
//! density, Poisson's ratio, strength coefficient S and projectile-target friction.

use super::ModelError;
use serde::Serialize;

/// A concrete target. The free surface is y = 0, the concrete is y < 0.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Target {
    /// Unconfined compressive strength fc, Pa.
    pub fc_pa: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Poisson's ratio.
    pub poisson: f64,
    /// Strength coefficient S of the cavity-expansion stress S fc (dimensionless).
    pub s: f64,
    /// Slab thickness in m; `None` is a half-space.
    pub thickness_m: Option<f64>,
    /// Coulomb friction coefficient between projectile and concrete.
    pub friction: f64,
}

/// C40 nominal strength, Pa (grade C40: characteristic strength 40 MPa, GB 50010).
pub const C40_FC_PA: f64 = 40e6;
/// C40 density, kg/m^3 (Xue et al. 2016 Table 3: 2.4 g/cm^3).
pub const C40_DENSITY_KG_M3: f64 = 2400.0;
/// Poisson's ratio of concrete (0.2, the usual design value, e.g. Eurocode 2 section 3.1.3).
pub const CONCRETE_POISSON: f64 = 0.2;
/// Default friction coefficient: the dynamic contact friction 0.1 of Xue et al. 2016 section 4.
pub const DEFAULT_FRICTION: f64 = 0.1;

/// Forrestal's strength coefficient S = 82.6 fc^-0.544 (fc in MPa), as quoted by Li & Chen 2003.
pub fn forrestal_s(fc_pa: f64) -> f64 {
    82.6 * (fc_pa / 1e6).powf(-0.544)
}

impl Target {
    /// The paper's C40 half-space with Forrestal's S and friction 0.1.
    pub fn c40() -> Target {
        Target::new(C40_FC_PA, C40_DENSITY_KG_M3)
    }

    /// A half-space of strength `fc_pa` and density `density_kg_m3`, S from Forrestal's fit.
    pub fn new(fc_pa: f64, density_kg_m3: f64) -> Target {
        Target {
            fc_pa,
            density_kg_m3,
            poisson: CONCRETE_POISSON,
            s: forrestal_s(fc_pa),
            thickness_m: None,
            friction: DEFAULT_FRICTION,
        }
    }

    /// Checks that every value is inside the model's domain.
    pub fn validate(&self) -> Result<(), ModelError> {
        let pos = |v: f64, what: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ModelError::Domain(format!(
                    "{what} {v}: expected a finite value > 0"
                )))
            }
        };
        pos(self.fc_pa, "target fc (Pa)")?;
        pos(self.density_kg_m3, "target density (kg/m^3)")?;
        pos(self.s, "target S")?;
        if !(self.poisson.is_finite() && self.poisson >= 0.0 && self.poisson < 0.5) {
            return Err(ModelError::Domain(format!(
                "target Poisson's ratio {}: expected 0 <= nu < 0.5",
                self.poisson
            )));
        }
        if !(self.friction.is_finite() && self.friction >= 0.0 && self.friction <= 2.0) {
            return Err(ModelError::Domain(format!(
                "friction {}: expected 0 <= mu <= 2",
                self.friction
            )));
        }
        if let Some(t) = self.thickness_m {
            pos(t, "target thickness (m)")?;
        }
        Ok(())
    }

    /// Elastic modulus of the concrete, Pa: E = 4.7 sqrt(fc in MPa) GPa (ACI 318-19, 19.2.2.1).
    pub fn youngs_modulus_pa(&self) -> f64 {
        4.7e9 * (self.fc_pa / 1e6).sqrt()
    }

    /// Longitudinal (P) wave speed of the concrete, m/s, from E, nu and rho.
    pub fn p_wave_speed_m_s(&self) -> f64 {
        let nu = self.poisson;
        (self.youngs_modulus_pa() * (1.0 - nu)
            / (self.density_kg_m3 * (1.0 + nu) * (1.0 - 2.0 * nu)))
            .sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forrestal_s_of_c40_and_of_li_chen_check() {
        // 82.6 * 40^-0.544 = 82.6 * exp(-0.544 * 3.68888) = 82.6 * 0.134425 = 11.1035.
        assert!(
            (forrestal_s(40e6) - 11.1035).abs() < 1e-3,
            "{}",
            forrestal_s(40e6)
        );
        assert!(Target::c40().validate().is_ok());
        let mut t = Target::c40();
        t.poisson = 0.6;
        assert!(t.validate().is_err());
    }
}
