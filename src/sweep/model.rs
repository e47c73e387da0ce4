//! The one adapter between sweeps and the penetration model: every call the sweep stage makes
//! into `crate::model` is in this file (loading a parameter set; building a projectile, target
//! and parameter set from a cell's or a sample's inputs; one shot; one critical angle), so that
//! a change of the model's input types is re-pointed here and nowhere else. Inputs become a
//! [`Condition`], the model's one input type, so defaults and preparation are the model's own
//! (the target's S follows its strength by Forrestal's fit, as in `ricochet simulate`).

use super::types::Inputs;
use crate::model::{self, Condition, Mode, ModelError, ModelParams, Outcome, Prepared};

/// The paper's shank diameter, mm (10 mm).
pub const PAPER_DIAMETER_MM: f64 = model::geometry::PAPER_DIAMETER_M * 1e3;
/// C40 strength, MPa.
pub const C40_FC_MPA: f64 = model::target::C40_FC_PA / 1e6;
/// C40 density, kg/m^3.
pub const C40_DENSITY_KG_M3: f64 = model::target::C40_DENSITY_KG_M3;

/// What a sweep keeps of one shot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShotResult {
    /// Outcome name: ricochet, embed or perforate.
    pub outcome: &'static str,
    /// Whether the shot ricocheted.
    pub ricochet: bool,
    /// Greatest depth reached by any body point, m.
    pub depth_m: f64,
    /// Speed on leaving the target (0 when embedded), m/s.
    pub exit_velocity_m_s: f64,
    /// Exit angle above the face left through, deg (None when embedded or at rest).
    pub exit_angle_deg: Option<f64>,
}

/// Whether a model error is the input's fault (a sample outside the domain, a shot the caps
/// cannot follow) rather than an internal failure.
pub fn is_input_error(e: &ModelError) -> bool {
    matches!(
        e,
        ModelError::Domain(_) | ModelError::Params { .. } | ModelError::StepLimit(_)
    )
}

/// The shipped calibrated parameter set (params/default.toml).
pub fn default_params() -> ModelParams {
    ModelParams::default_calibrated()
}

/// Reads a parameter set; the error is the model's one-line message naming the file.
pub fn load_params(path: &std::path::Path) -> Result<ModelParams, String> {
    model::condition::load_params(Some(path)).map_err(|e| e.to_string())
}

/// The model's condition of `inp` (every input set; the rest at the model's defaults).
fn condition(inp: &Inputs) -> Condition {
    Condition {
        nose: inp.nose.clone(),
        material: inp.material.clone(),
        velocity_m_s: inp.velocity_m_s,
        obliquity_deg: inp.obliquity_deg,
        diameter_mm: Some(inp.diameter_mm),
        mass_g: inp.mass_g,
        target_fc_mpa: Some(inp.target_fc_mpa),
        target_density_kg_m3: Some(inp.target_density_kg_m3),
        yaw_deg: Some(inp.yaw_deg),
        ..Condition::default()
    }
}

fn prepare(inp: &Inputs, params: &ModelParams) -> Result<Prepared, ModelError> {
    condition(inp).prepare(params)
}

/// Checks that the model accepts `inp` (geometry, target, yaw and the shot's domain); the error
/// is the model's one-line message.
pub fn check(inp: &Inputs, params: &ModelParams) -> Result<(), String> {
    prepare(inp, params).map_err(|e| e.to_string())?;
    model::validity::check_shot_domain(inp.velocity_m_s, inp.obliquity_deg)
        .map_err(|e| e.to_string())
}

/// The model prepared for one cell: samples that change only velocity and obliquity reuse it;
/// the others (yaw, geometry, target) are prepared afresh.
pub struct CellModel {
    nominal: Inputs,
    prepared: Prepared,
}

impl CellModel {
    /// Prepares the cell's nominal inputs.
    pub fn new(nominal: &Inputs, params: &ModelParams) -> Result<CellModel, ModelError> {
        Ok(CellModel {
            nominal: nominal.clone(),
            prepared: prepare(nominal, params)?,
        })
    }

    /// Simulates one shot with `inp`, followed to exit, rest or perforation.
    pub fn shoot(&self, inp: &Inputs) -> Result<ShotResult, ModelError> {
        let n = &self.nominal;
        let same_body = inp.nose == n.nose
            && inp.material == n.material
            && inp.diameter_mm == n.diameter_mm
            && inp.mass_g == n.mass_g
            && inp.target_fc_mpa == n.target_fc_mpa
            && inp.target_density_kg_m3 == n.target_density_kg_m3
            && inp.yaw_deg == n.yaw_deg;
        let fresh;
        let prep = if same_body {
            &self.prepared
        } else {
            fresh = prepare(inp, &self.prepared.params)?;
            &fresh
        };
        let shot = prep.shot(inp.velocity_m_s, inp.obliquity_deg, Mode::Full, None)?;
        Ok(ShotResult {
            outcome: shot.outcome.as_str(),
            ricochet: shot.outcome == Outcome::Ricochet,
            depth_m: shot.depth_m,
            exit_velocity_m_s: shot.exit_velocity_m_s,
            exit_angle_deg: shot.exit_angle_deg,
        })
    }
}

/// The deterministic critical ricochet obliquity at `inp` (its obliquity ignored), deg; None
/// when the search finds no transition.
pub fn critical_angle_deg(inp: &Inputs, params: &ModelParams) -> Result<Option<f64>, ModelError> {
    let prep = prepare(inp, params)?;
    Ok(model::critical::search(&prep, inp.velocity_m_s)?.critical_obliquity_deg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Nose, Projectile, ProjectileSpec, Target};

    fn paper(v: f64, b: f64) -> Inputs {
        Inputs {
            nose: "ogive".into(),
            material: "35CrMnSi".into(),
            diameter_mm: PAPER_DIAMETER_MM,
            mass_g: None,
            target_fc_mpa: C40_FC_MPA,
            target_density_kg_m3: C40_DENSITY_KG_M3,
            yaw_deg: ModelParams::default_calibrated().yaw_deg,
            velocity_m_s: v,
            obliquity_deg: b,
        }
    }

    #[test]
    fn the_adapter_gives_the_models_own_shot() {
        // The same shot through `model::simulate` with the paper's projectile and C40.
        let prm = ModelParams::default_calibrated();
        let p = Projectile::new(&ProjectileSpec::paper(Nose::from_name("ogive").unwrap())).unwrap();
        for (v, b) in [(900.0, 30.0), (900.0, 75.0)] {
            let direct = model::simulate(&p, &Target::c40(), &prm, v, b).unwrap();
            let cell = CellModel::new(&paper(v, b), &prm).unwrap();
            let s = cell.shoot(&paper(v, b)).unwrap();
            assert_eq!(s.outcome, direct.outcome.as_str());
            assert_eq!(s.depth_m, direct.depth_m);
            assert_eq!(s.exit_angle_deg, direct.exit_angle_deg);
            // A yaw that differs from the cell's is prepared afresh and gives the model's answer.
            let mut yawed = paper(v, b);
            yawed.yaw_deg = 1.0;
            let prm1 = ModelParams {
                yaw_deg: 1.0,
                ..prm.clone()
            };
            let d1 = model::simulate(&p, &Target::c40(), &prm1, v, b).unwrap();
            assert_eq!(cell.shoot(&yawed).unwrap().depth_m, d1.depth_m);
        }
    }

    #[test]
    fn check_names_what_is_outside_the_domain() {
        let prm = ModelParams::default_calibrated();
        assert!(check(&paper(900.0, 60.0), &prm).is_ok());
        assert!(check(&paper(900.0, 90.0), &prm)
            .unwrap_err()
            .contains("obliquity"));
        let mut neg = paper(900.0, 60.0);
        neg.diameter_mm = -1.0;
        assert!(check(&neg, &prm).unwrap_err().contains("diameter"));
    }
}
