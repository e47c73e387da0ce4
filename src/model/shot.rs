//! What one shot gives: its outcome, the result record and the points of a recorded
//! trajectory, and how far a shot is followed. Plain data, shared by the driver
//! (`trajectory`), the validity checks and the critical-angle search.

use serde::Serialize;

/// What happened to the projectile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Turned back out of the target.
    Ricochet,
    /// Came to rest in the target.
    Embed,
    /// Left through the rear face of a slab.
    Perforate,
}

impl Outcome {
    /// "ricochet", "embed" or "perforate".
    pub fn as_str(&self) -> &'static str {
        match self {
            Outcome::Ricochet => "ricochet",
            Outcome::Embed => "embed",
            Outcome::Perforate => "perforate",
        }
    }
}

/// One recorded point of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrajectoryPoint {
    /// Time since first contact setup, s.
    pub t_s: f64,
    /// Nose tip x, m.
    pub tip_x_m: f64,
    /// Nose tip y, m (negative inside the target).
    pub tip_y_m: f64,
    /// Centre of mass x, m.
    pub cg_x_m: f64,
    /// Centre of mass y, m.
    pub cg_y_m: f64,
    /// Centre-of-mass velocity x, m/s.
    pub vx_m_s: f64,
    /// Centre-of-mass velocity y, m/s.
    pub vy_m_s: f64,
    /// Speed, m/s.
    pub speed_m_s: f64,
    /// Pitch of the body axis from the +x axis, deg.
    pub pitch_deg: f64,
    /// Yaw: body axis minus velocity direction, deg.
    pub yaw_deg: f64,
    /// Force x, N.
    pub force_x_n: f64,
    /// Force y, N.
    pub force_y_n: f64,
    /// Moment about the centre of mass, N m.
    pub moment_n_m: f64,
}

/// The result of one simulated shot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Shot {
    /// Outcome.
    pub outcome: Outcome,
    /// Greatest depth reached by any body point, m.
    pub depth_m: f64,
    /// Greatest depth of the nose tip, m.
    pub tip_depth_m: f64,
    /// Speed when the body left the target (0 when embedded), m/s.
    pub exit_velocity_m_s: f64,
    /// Angle of the exit velocity above the face it left through, deg (None when embedded).
    pub exit_angle_deg: Option<f64>,
    /// Yaw (body axis minus velocity direction) at the end, deg.
    pub final_yaw_deg: f64,
    /// Pitch of the body axis at the end, deg.
    pub final_pitch_deg: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Mass lost by erosion (`deformation = "eroding"`; 0 for a rigid body), kg.
    pub eroded_mass_kg: f64,
    /// Accepted integrator steps.
    pub steps: usize,
    /// Force evaluations.
    pub evaluations: usize,
    /// Validity warnings.
    pub warnings: Vec<String>,
}

/// How far to follow a shot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Stop as soon as ricochet or penetration is decided (critical-angle search).
    Decide,
    /// Follow to exit, rest or perforation.
    Full,
}

/// An angle wrapped into (-180, 180], deg.
pub(crate) fn wrap_deg(a: f64) -> f64 {
    let mut a = a % 360.0;
    if a > 180.0 {
        a -= 360.0;
    } else if a <= -180.0 {
        a += 360.0;
    }
    a
}
