//! Projectile materials: one table of density, yield strength and elastic constants, each value
//! with its source beside it. Owns name parsing (aliases) for the CLI and the design rows.

use super::ModelError;
use serde::Serialize;

/// A projectile material with the constants the model and its validity checks need.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Material {
    /// Canonical name.
    pub name: &'static str,
    /// Density in kg/m^3.
    pub density_kg_m3: f64,
    /// Yield strength in Pa: the flow stress Y of Tate's erosion (`deformation = "eroding"`), and
    /// what the rigid-body validity check compares the nose pressure to.
    pub yield_strength_pa: f64,
    /// Young's modulus in Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson: f64,
}

/// Aluminium alloy 7075-T6. Density 2810 kg/m^3, 0.2 % yield 503 MPa, E 71.7 GPa, nu 0.33:
/// ASM Aerospace Specification Metals data sheet for 7075-T6 (MatWeb), the common gun-test alloy.
pub const ALUMINIUM: Material = Material {
    name: "aluminium",
    density_kg_m3: 2810.0,
    yield_strength_pa: 503e6,
    youngs_modulus_pa: 71.7e9,
    poisson: 0.33,
};

/// 35CrMnSiA steel, quenched (HRC 45). Density 7850 kg/m^3, E 204 GPa, nu 0.33: Xue et al. 2016
/// Table 2; yield strength 1500 MPa: Xue et al. 2016 section 3 (Table 2's 1900 MPa is the FE
/// model's flow stress, the lower value is the conservative one for the validity check).
pub const STEEL_35CRMNSI: Material = Material {
    name: "35CrMnSiA",
    density_kg_m3: 7850.0,
    yield_strength_pa: 1500e6,
    youngs_modulus_pa: 204e9,
    poisson: 0.33,
};

/// Tungsten heavy alloy, 90W-7Ni-3Fe: density 17000 kg/m^3 (ASTM B777 class 1: 16.85-17.25),
/// E 310 GPa and nu 0.28 (typical published values for 90 % W liquid-phase-sintered alloys).
/// Yield strength 1500 MPa: the least the paper allows. Xue et al. 2016 section 5 chose aluminium
/// alloy, 35CrMnSi and tungsten alloy so that "the material yield strength and hardness
/// increase" in that order, so their tungsten alloy yields at no less than their steel's 1500 MPa
/// (section 3). ASTM B777's 517 MPa is the minimum of as-sintered bar, weaker than the steel,
/// which the paper rules out (with it, Tate erosion takes 92 % of the paper's tungsten body at
/// 1000 m/s and normal incidence).
pub const TUNGSTEN: Material = Material {
    name: "tungsten",
    density_kg_m3: 17000.0,
    yield_strength_pa: 1500e6,
    youngs_modulus_pa: 310e9,
    poisson: 0.28,
};

impl Material {
    /// Looks a material up by name or alias (case-insensitive): 35CrMnSi, 35CrMnSiA, steel;
    /// aluminium, aluminum, al; tungsten, wha.
    pub fn from_name(name: &str) -> Result<Material, ModelError> {
        let key = name.trim().to_ascii_lowercase();
        match key.as_str() {
            "35crmnsi" | "35crmnsia" | "steel" => Ok(STEEL_35CRMNSI),
            "aluminium" | "aluminum" | "al" | "aluminium alloy" | "aluminum alloy" => Ok(ALUMINIUM),
            "tungsten" | "wha" | "tungsten alloy" | "tungsten heavy alloy" => Ok(TUNGSTEN),
            _ => Err(ModelError::Domain(format!(
                "unknown material '{name}': expected 35CrMnSi (35CrMnSiA, steel), aluminium \
                 (aluminum, al) or tungsten (wha)"
            ))),
        }
    }

    /// Every material in the table.
    pub fn all() -> [Material; 3] {
        [ALUMINIUM, STEEL_35CRMNSI, TUNGSTEN]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aliases_resolve_and_unknown_names_fail() {
        for n in ["35CrMnSi", "35crmnsia", "STEEL"] {
            assert_eq!(Material::from_name(n).unwrap().name, "35CrMnSiA");
        }
        for n in ["aluminium", "Aluminum", "al"] {
            assert_eq!(Material::from_name(n).unwrap().name, "aluminium");
        }
        for n in ["tungsten", "WHA"] {
            assert_eq!(Material::from_name(n).unwrap().name, "tungsten");
        }
        assert!(Material::from_name("brass").is_err());
    }
}
