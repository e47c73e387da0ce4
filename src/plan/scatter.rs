//! The shot-to-shot scatter of the critical angle implied by velocity and yaw spread, from the
//! model's sensitivity: `sqrt((d theta_c / d v * sd_v)^2 + (d theta_c / d yaw * sd_yaw)^2)`.
//!
//! The derivatives are central differences of the model's critical angle: +-25 m/s in velocity
//! (wide enough to be above the critical-angle search's 0.1 deg resolution), and +-sd_yaw in yaw
//! (the spread itself, as the yaw response is not linear at zero). It owns this arithmetic and
//! nothing of how the comparison uses it.

use super::seed::{model_critical_deg, Condition};
use super::PlanError;
use std::path::Path;

/// Velocity step of the central difference, m/s.
pub const VELOCITY_STEP_M_S: f64 = 25.0;

/// The scatter (deg) of the critical angle for velocity sd `v_sd` (m/s) and yaw sd `yaw_sd`
/// (deg) at a condition; an error when neither spread moves the model's angle.
pub fn derived_scatter_deg(
    c: &Condition,
    params: Option<&Path>,
    v_sd: f64,
    yaw_sd: f64,
) -> Result<f64, PlanError> {
    for (name, v) in [("velocity sd", v_sd), ("yaw sd", yaw_sd)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(PlanError::Spec(format!(
                "{name} {v}: expected a number >= 0"
            )));
        }
    }
    let crit = |c: &Condition| model_critical_deg(c, params);
    let mut total = 0.0;
    if v_sd > 0.0 {
        let dv = VELOCITY_STEP_M_S;
        let hi = crit(&Condition {
            velocity_m_s: c.velocity_m_s + dv,
            ..c.clone()
        })?;
        let lo = crit(&Condition {
            velocity_m_s: c.velocity_m_s - dv,
            ..c.clone()
        })?;
        total += ((hi - lo) / (2.0 * dv) * v_sd).powi(2);
    }
    if yaw_sd > 0.0 {
        let base = c.yaw_deg.unwrap_or(0.0);
        let hi = crit(&Condition {
            yaw_deg: Some(base + yaw_sd),
            ..c.clone()
        })?;
        let lo = crit(&Condition {
            yaw_deg: Some(base - yaw_sd),
            ..c.clone()
        })?;
        total += ((hi - lo) / 2.0).powi(2);
    }
    let s = total.sqrt();
    if s.is_nan() || s <= 0.0 {
        return Err(PlanError::Spec(
            "the velocity and yaw spreads give no scatter (the model's angle does not change); give --scatter-deg".into(),
        ));
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_scatter_is_the_central_difference_times_the_sd() {
        let c = Condition::parse("nose=ogive,material=35CrMnSi,velocity_m_s=900").unwrap();
        let s = derived_scatter_deg(&c, None, 10.0, 0.0).unwrap();
        let at = |v: f64| {
            model_critical_deg(
                &Condition {
                    velocity_m_s: v,
                    ..c.clone()
                },
                None,
            )
            .unwrap()
        };
        let want = ((at(925.0) - at(875.0)) / 50.0 * 10.0).abs();
        assert!((s - want).abs() < 1e-12, "{s} vs {want}");
        assert!(derived_scatter_deg(&c, None, 0.0, 0.0).is_err());
        assert!(derived_scatter_deg(&c, None, -1.0, 0.0).is_err());
    }
}
