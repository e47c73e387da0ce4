//! Where the model stops being trustworthy: domain errors for inputs it cannot take, and warnings
//! for results it computes but should not be believed blindly (a rigid nose loaded above the
//! projectile's yield strength, an eroding body with less shank left than its model needs, yaw at
//! impact, a shot that never left the free-surface layer).

use super::params::{Deformation, FreeSurface};
use super::prepared::Prepared;
use super::shot::{Outcome, Shot};
use super::ModelError;

/// Yaw at impact above which a warning is given, deg (the model has no yaw-dependent data).
pub const YAW_WARN_DEG: f64 = 3.0;

/// Shank, calibres, that an eroding body (`deformation = "eroding"`) must keep for its model to
/// be in its domain. The model shortens the shank as the body erodes and moves its centre of
/// mass and inertia with it (src/model/geometry.rs, `Shortening`), but keeps the nose's shape and
/// Tate's quasi-steady erosion of a rod: once less than a calibre of shank is left the body is
/// no longer a rod behind a nose (the end phase of an eroding rod, when its rear elastic zone is
/// as short as its eroding head, which Tate's model does not describe), and the next step would
/// erode the nose itself, which this model cannot. For the paper's 13-calibre bodies that is
/// 11-12 calibres eroded.
pub const SHANK_LEFT_MIN_CALIBRES: f64 = 1.0;

/// Eroded mass as a length of shank, calibres: the shank length the shortened body has lost
/// (eroded volume over pi d^2 / 4, at the body's mean density), over d.
pub fn eroded_length_calibres(prep: &Prepared, eroded_mass_kg: f64) -> f64 {
    prep.shortening.shank_length_of_mass_m(eroded_mass_kg) / prep.projectile.diameter_m
}

/// Shank left after an eroding shot lost `eroded_mass_kg`, calibres (negative: the erosion
/// went past the shank into the nose).
pub fn shank_left_calibres(prep: &Prepared, eroded_mass_kg: f64) -> f64 {
    let p = &prep.projectile;
    (p.length_m - p.nose_length_m) / p.diameter_m - eroded_length_calibres(prep, eroded_mass_kg)
}

/// The warning for an eroding shot that left less than [`SHANK_LEFT_MIN_CALIBRES`] of shank, if
/// it did.
pub fn erosion_warning(prep: &Prepared, eroded_mass_kg: f64) -> Option<String> {
    let left = shank_left_calibres(prep, eroded_mass_kg);
    (prep.params.deformation == Deformation::Eroding && left < SHANK_LEFT_MIN_CALIBRES).then(|| {
        format!(
            "the nose eroded {:.1} g ({:.2} calibres of shank, {left:.2} left): with less than \
             {SHANK_LEFT_MIN_CALIBRES} calibre of shank the eroding model, a nose of fixed shape \
             on an eroding rod, is outside its domain",
            eroded_mass_kg * 1e3,
            eroded_length_calibres(prep, eroded_mass_kg)
        )
    })
}

/// Lowest impact velocity the model takes, m/s: below it the first step (a fraction of the
/// calibre over the velocity) is no longer a finite time (1e-320 m/s gave an infinite step).
pub const MIN_VELOCITY_M_S: f64 = 1.0;

/// Rejects velocities and obliquities outside the model's domain.
pub fn check_shot_domain(velocity_m_s: f64, obliquity_deg: f64) -> Result<(), ModelError> {
    if !(velocity_m_s.is_finite() && velocity_m_s > 0.0) {
        return Err(ModelError::Domain(format!(
            "velocity {velocity_m_s} m/s: expected a finite value > 0"
        )));
    }
    if velocity_m_s < MIN_VELOCITY_M_S {
        return Err(ModelError::Domain(format!(
            "velocity {velocity_m_s:?} m/s: expected at least {MIN_VELOCITY_M_S} m/s"
        )));
    }
    if velocity_m_s > 5000.0 {
        return Err(ModelError::Domain(format!(
            "velocity {velocity_m_s} m/s: above 5000 m/s a rigid-projectile model does not apply"
        )));
    }
    if !(obliquity_deg.is_finite() && (0.0..90.0).contains(&obliquity_deg)) {
        return Err(ModelError::Domain(format!(
            "obliquity {obliquity_deg} deg: expected 0 <= obliquity < 90 (measured from the target normal)"
        )));
    }
    Ok(())
}

/// Mean pressure on the nose at normal impact, Pa: S fc + N* B rho V^2 (the tunnel force over the
/// shank section), compared with the yield strength for the rigid-body check.
pub fn mean_nose_pressure_pa(prep: &Prepared, velocity_m_s: f64) -> f64 {
    let t = &prep.target;
    t.s * t.fc_pa
        + prep.projectile.nose.nstar_closed_form()
            * prep.params.inertial_coefficient
            * t.density_kg_m3
            * velocity_m_s
            * velocity_m_s
}

/// The warning for a mean nose pressure above the projectile's yield strength at this velocity
/// (the rigid-body assumption fails), if it is. None for an eroding body (`deformation =
/// "eroding"`), whose model takes stresses above the yield strength; its own limit, the shank
/// left, is checked on each shot ([`erosion_warning`]).
pub fn nose_pressure_warning(prep: &Prepared, velocity_m_s: f64) -> Option<String> {
    if prep.params.deformation == Deformation::Eroding {
        return None;
    }
    let p = &prep.projectile;
    let pn = mean_nose_pressure_pa(prep, velocity_m_s);
    (pn > p.material.yield_strength_pa).then(|| {
        format!(
            "mean nose pressure {:.0} MPa exceeds the {} yield strength {:.0} MPa: the nose deforms, \
             the rigid-body model is outside its domain",
            pn / 1e6,
            p.material.name,
            p.material.yield_strength_pa / 1e6
        )
    })
}

/// Warnings for one shot.
pub fn warnings(
    prep: &Prepared,
    velocity_m_s: f64,
    obliquity_deg: f64,
    shot: &Shot,
) -> Vec<String> {
    let mut w: Vec<String> = nose_pressure_warning(prep, velocity_m_s)
        .into_iter()
        .chain(erosion_warning(prep, shot.eroded_mass_kg))
        .collect();
    let p = &prep.projectile;
    let yaw = prep.params.yaw_deg;
    if yaw.abs() > YAW_WARN_DEG {
        w.push(format!(
            "yaw at impact {yaw:.1} deg exceeds {YAW_WARN_DEG} deg: no measurement checks the model there"
        ));
    }
    w.extend(calibration_range_warnings(prep, velocity_m_s));
    if prep.params.free_surface == FreeSurface::Spall && prep.params.spall_depth_calibres > 0.0 {
        let h = prep.spall_depth_m(obliquity_deg, velocity_m_s);
        if h > 0.0 && shot.depth_m <= h {
            w.push(format!(
                "the shot stayed inside the spalled layer ({:.1} mm deep at this obliquity): the \
                 outcome rests on the layer's calibrated strength, not on intact concrete",
                h * 1e3
            ));
        }
        // A layer that vanishes at this obliquity (the tangent law at normal incidence) leaves
        // Li & Chen's crater or the bare half-space: nothing fitted to angles in the depth.
        if h > 0.0 && shot.outcome != Outcome::Ricochet {
            w.push(format!(
                "depth_m includes a spalled layer ({:.1} mm) fitted to critical angles, not to \
                 depths: for a depth of penetration use --free-surface ramp --yaw-deg 0 (Li & \
                 Chen's crater, within 2 % of their closed form at normal incidence)",
                h * 1e3
            ));
        }
        if h >= prep.params.spall_depth_max_calibres * p.diameter_m * (1.0 - 1e-9) {
            w.push(format!(
                "the spalled-layer depth (h0 scaled by the obliquity and velocity laws) is capped at {:.0} calibres at this \
                 obliquity: the layer model is extrapolated",
                prep.params.spall_depth_max_calibres
            ));
        }
    }
    w
}

/// Warnings for a shot outside what the parameter set was calibrated on (its provenance's
/// residuals): a velocity more than 5 % outside their range, or a nose none of them had. Empty for
/// a hand-written set.
pub fn calibration_range_warnings(prep: &Prepared, velocity_m_s: f64) -> Vec<String> {
    let cal = &prep.params.provenance.residuals;
    let mut w = Vec::new();
    if cal.is_empty() {
        return w;
    }
    let lo = cal
        .iter()
        .map(|r| r.velocity_m_s)
        .fold(f64::INFINITY, f64::min);
    let hi = cal
        .iter()
        .map(|r| r.velocity_m_s)
        .fold(f64::NEG_INFINITY, f64::max);
    if velocity_m_s < 0.95 * lo || velocity_m_s > 1.05 * hi {
        w.push(format!(
            "velocity {velocity_m_s:.0} m/s is outside the {lo:.0}-{hi:.0} m/s of the data the \
             parameter set '{}' was calibrated on: its fitted values are extrapolated",
            prep.params.name
        ));
    }
    let nose = prep.projectile.nose.name();
    if !cal.iter().any(|r| r.nose == nose) {
        let mut noses: Vec<&str> = cal.iter().map(|r| r.nose.as_str()).collect();
        noses.sort_unstable();
        noses.dedup();
        w.push(format!(
            "the {nose} nose is not among those the parameter set '{}' was calibrated on ({}): \
             a hold-out prediction",
            prep.params.name,
            noses.join(", ")
        ));
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::{Nose, ProjectileSpec};
    use crate::model::params::ModelParams;
    use crate::model::target::Target;
    use crate::model::Projectile;

    fn prepared(nose: Nose, params: ModelParams) -> Prepared {
        let p = Projectile::new(&ProjectileSpec::paper(nose)).unwrap();
        Prepared::new(&p, &Target::c40(), &params).unwrap()
    }

    /// The default set was fitted to flat and ogive noses at 805-1020 m/s (Table 1).
    #[test]
    fn outside_the_calibration_data_is_flagged() {
        let ogive = prepared(Nose::Ogive { crh: 3.0 }, ModelParams::default_calibrated());
        assert!(calibration_range_warnings(&ogive, 900.0).is_empty());
        assert!(
            calibration_range_warnings(&ogive, 780.0).is_empty(),
            "within 5 %"
        );
        let low = calibration_range_warnings(&ogive, 600.0);
        assert!(low.len() == 1 && low[0].contains("805-1020 m/s"), "{low:?}");
        let cone = prepared(
            Nose::from_name("conical").unwrap(),
            ModelParams::default_calibrated(),
        );
        let w = calibration_range_warnings(&cone, 900.0);
        assert!(w.len() == 1 && w[0].contains("(flat, ogive)"), "{w:?}");
        // A hand-written set claims no calibration range.
        let hand = prepared(Nose::Ogive { crh: 3.0 }, ModelParams::uncalibrated());
        assert!(calibration_range_warnings(&hand, 600.0).is_empty());
    }

    /// The eroding model's domain: a paper steel flat body (129.7 mm, 80 g, 12.97 calibres of
    /// shank) that lost 8 g lost a tenth of its length, 1.30 calibres, and keeps 11.67; it
    /// warns only past 11.97 calibres eroded, 80 g x 11.97 / 12.97 = 73.8 g (73 g and 74 g
    /// bracket it).
    #[test]
    fn the_eroding_domain_is_a_calibre_of_shank_left() {
        let prm = ModelParams {
            deformation: Deformation::Eroding,
            ..ModelParams::uncalibrated()
        };
        let flat = prepared(Nose::Flat, prm);
        let l = flat.projectile.length_m / flat.projectile.diameter_m;
        assert!((eroded_length_calibres(&flat, 0.008) - 0.1 * l).abs() < 1e-9);
        assert!((shank_left_calibres(&flat, 0.008) - 0.9 * l).abs() < 1e-9);
        assert!(erosion_warning(&flat, 0.008).is_none());
        assert!(erosion_warning(&flat, 0.073).is_none());
        let w = erosion_warning(&flat, 0.074).expect("past the domain");
        assert!(w.contains("outside its domain"), "{w}");
    }
}
