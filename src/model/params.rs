//! Model parameters: force-law options, free-surface treatment, surface resolution, integrator
//! tolerances and critical-angle search settings, as one serde (TOML) struct. Owns the shipped
//! default set (calibrated on the paper's Table 1) and the names calibration may fit.

use super::discrepancy::Discrepancy;
pub use super::discrepancy::Residual;
use super::ModelError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Normal-stress law of the cavity expansion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum StressLaw {
    /// Forrestal: sigma_n = S fc + B rho v_n^2.
    #[default]
    Forrestal,
    /// Xue et al. eq. (17): sigma_n = lambda_s + lambda_d (1 - v_n / c_p) v_n, lambda_s = S fc,
    /// lambda_d = 2 rho c_p (acoustic form; v_n capped at c_p).
    Lambda,
}

/// Treatment of the free surface (y = 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum FreeSurface {
    /// No reduction beyond a thin smooth switch-on (`surface_switch_calibres`).
    None,
    /// Stress ramps linearly from 0 at the surface to full at `ramp_depth_calibres` of each
    /// element's depth (unset: 0.707, Li & Chen's crater: the whole nose then bears the full
    /// stress when the tip is at their k = 0.707 + H/d).
    Ramp,
    /// The paper's spalled layer (section 2.1): within depth h the static strength is multiplied by
    /// `spall_factor` and the inertial term by `spall_dynamic_factor`.
    #[default]
    Spall,
    /// The paper's reflection form (section 2.1, eqs. 1-2): the stress on an element is the
    /// principal stress of its incident wave superposed on the wave reflected at the free surface,
    /// R(alpha) from the element's normal, the reflected amplitude falling off over half the pulse
    /// length lambda = `pulse_length_factor` d c_p / v_impact.
    Reflection,
    /// Break-out of thin cover: an element whose outward normal points toward the free surface
    /// (n_y > 0) pushes on the concrete between it and the surface, a cover z / n_y thick along
    /// the normal; below a cover of h (the layer depth, with its velocity law) that concrete
    /// breaks out and keeps `spall_factor` of the stress, smoothly restored at cover h.
    Cover,
}

impl FreeSurface {
    /// Parses none | ramp | spall | reflection.
    pub fn from_name(name: &str) -> Result<FreeSurface, ModelError> {
        match name.trim().to_ascii_lowercase().as_str() {
            "none" => Ok(FreeSurface::None),
            "ramp" => Ok(FreeSurface::Ramp),
            "spall" => Ok(FreeSurface::Spall),
            "reflection" => Ok(FreeSurface::Reflection),
            "cover" => Ok(FreeSurface::Cover),
            _ => Err(ModelError::Domain(format!(
                "free-surface treatment '{name}': expected none, ramp, spall, reflection or cover"
            ))),
        }
    }
}

/// How the spalled layer's depth depends on the impact velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum SpallVelocityLaw {
    /// h ~ (v / v_ref)^-n with n = `spall_velocity_exponent` (0: no dependence).
    #[default]
    Power,
    /// First-scab thickness of a reflected triangular pulse (Rinehart): h ~ lambda f_t / sigma_m,
    /// pulse length lambda ~ d c_p / v and amplitude sigma_m = S fc + B rho v^2 (the nose-tip
    /// cavity-expansion stress), so h ~ 1 / [v (S fc + B rho v^2)], scaled to h0 at v_ref.
    Scab,
}

/// How the spalled layer's depth depends on the obliquity (with `spall_scale_with_obliquity`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum SpallObliquityLaw {
    /// h0 / cos(obliquity): the paper's h = xi / (2 cos alpha), eq. (5).
    #[default]
    Secant,
    /// h0 tan(obliquity): no layer at normal incidence, where Li & Chen's crater
    /// (`spall_crater_ramp`) is the whole free-surface effect. Empirical (params/README.md).
    Tangent,
}

/// Which shank elements bear on the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ShankContact {
    /// Every shank element inside the target and moving into it is loaded, like the nose.
    #[default]
    Surface,
    /// A shank element is loaded only where it lies outside the tunnel cut by the nose (a tube of
    /// radius d/2 around the path of the nose shoulder), ramped in over `tunnel_ramp_calibres`.
    Tunnel,
}

impl ShankContact {
    /// Parses surface | tunnel.
    pub fn from_name(name: &str) -> Result<ShankContact, ModelError> {
        match name.trim().to_ascii_lowercase().as_str() {
            "surface" => Ok(ShankContact::Surface),
            "tunnel" => Ok(ShankContact::Tunnel),
            _ => Err(ModelError::Domain(format!(
                "shank contact '{name}': expected surface or tunnel"
            ))),
        }
    }
}

/// How the projectile responds to the contact stress.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Deformation {
    /// A rigid body: every element bears the target's stress, whatever it is.
    #[default]
    Rigid,
    /// Where the target's stress exceeds the projectile's flow stress the surface erodes (Tate
    /// 1967, Alekseevskii 1966): it bears the interface stress, or Tate's flow stress with
    /// `eroding_load = "flow-stress"`, and loses mass (see
    /// [`crate::model::force::ForceLaw::contact`]); the body keeps its shape.
    Eroding,
}

impl Deformation {
    /// Parses rigid | eroding.
    pub fn from_name(name: &str) -> Result<Deformation, ModelError> {
        match name.trim().to_ascii_lowercase().as_str() {
            "rigid" => Ok(Deformation::Rigid),
            "eroding" | "erosion" => Ok(Deformation::Eroding),
            _ => Err(ModelError::Domain(format!(
                "deformation '{name}': expected rigid or eroding"
            ))),
        }
    }
}

/// What stress an eroding element (`deformation = "eroding"`) passes to the body left.
///
/// Tate (1967) and Alekseevskii (1966): the rod's rigid rear decelerates under the flow stress
/// alone, rho_p L dv/dt = -Y, while the interface carries Y + rho_p w^2 / 2 = R_t + rho_t u^2 / 2
/// (w = v - u the erosion speed). The extra rho_p w^2 / 2 is the momentum flux of the material
/// that crosses the plastic zone at the head: it decelerates that material from v to u, and that
/// material leaves the body (params/README.md, "Tate's interface stress").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ErodingLoad {
    /// The element passes the whole interface stress Y + rho_p w^2 / 2 to the body (every set
    /// made before issue 12's fourth session).
    #[default]
    Interface,
    /// The element passes the flow stress Y (Tate's rigid rear); the rest stops the eroded
    /// material.
    FlowStress,
}

impl ErodingLoad {
    /// Parses interface | flow-stress.
    pub fn from_name(name: &str) -> Result<ErodingLoad, ModelError> {
        match name.trim().to_ascii_lowercase().as_str() {
            "interface" => Ok(ErodingLoad::Interface),
            "flow-stress" | "flow_stress" => Ok(ErodingLoad::FlowStress),
            _ => Err(ModelError::Domain(format!(
                "eroding load '{name}': expected interface or flow-stress"
            ))),
        }
    }
}

/// How a parameter set was made (saved in the TOML).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Provenance {
    /// The exact command that produced the set.
    pub command: String,
    /// The method (e.g. Nelder-Mead on the sum of squared angle residuals).
    pub method: String,
    /// Names of the fitted parameters.
    pub fitted: Vec<String>,
    /// Root-mean-square residual, deg.
    pub rms_deg: f64,
    /// Residuals per data row.
    pub residuals: Vec<Residual>,
}

/// Every tunable of the model. Missing TOML keys take the values of [`ModelParams::uncalibrated`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelParams {
    /// Name of the parameter set.
    pub name: String,
    /// One line on what the set is for.
    pub description: String,
    /// Normal-stress law.
    pub stress_law: StressLaw,
    /// Coefficient B of the inertial term (Forrestal law).
    pub inertial_coefficient: f64,
    /// Free-surface treatment.
    pub free_surface: FreeSurface,
    /// Depth over which the stress switches on smoothly at the surface, calibres (all modes).
    pub surface_switch_calibres: f64,
    /// Ramp depth for `free_surface = "ramp"`, calibres of each element's depth (unset: 0.707,
    /// Li & Chen's crater k = 0.707 + H/d at the tip).
    pub ramp_depth_calibres: Option<f64>,
    /// Spalled-layer depth at normal incidence, calibres.
    pub spall_depth_calibres: f64,
    /// Scale the layer depth with the obliquity (by `spall_obliquity_law`).
    pub spall_scale_with_obliquity: bool,
    /// The obliquity law of the layer depth: secant (the paper's eq. 5) or tangent.
    pub spall_obliquity_law: SpallObliquityLaw,
    /// With `free_surface = "spall"`, also ramp the whole stress in over Li & Chen's crater
    /// (as `free_surface = "ramp"` does, `ramp_depth_calibres`) instead of the thin switch-on.
    pub spall_crater_ramp: bool,
    /// Exponent n of a velocity dependence of the layer depth, h ~ (v / v_ref)^-n (0: none).
    /// Not from the paper: n = 1 stands for cracks that run at a finite speed for the time the
    /// projectile takes to arrive (~ 1 / v); other values are empirical.
    pub spall_velocity_exponent: f64,
    /// Velocity law of the layer depth: power (with `spall_velocity_exponent`) or scab.
    pub spall_velocity_law: SpallVelocityLaw,
    /// Reference velocity v_ref of that dependence, m/s.
    pub spall_reference_velocity_m_s: f64,
    /// Cap on the scaled layer depth, calibres.
    pub spall_depth_max_calibres: f64,
    /// Factor on the static strength S fc inside the layer.
    pub spall_factor: f64,
    /// Factor on the inertial term inside the layer.
    pub spall_dynamic_factor: f64,
    /// Width of the smooth transition at the bottom of the layer, calibres.
    pub spall_smoothing_calibres: f64,
    /// Pulse-length factor k of `free_surface = "reflection"`: the stress pulse an element sends
    /// into the target is lambda = k d c_p / v_impact long (k = 1: the time to travel a calibre).
    pub pulse_length_factor: f64,
    /// Factor on S fc for shank elements (1: shank loaded like the nose).
    pub shank_static_factor: f64,
    /// Which shank elements bear on the target (surface: all wetted ones; tunnel: only outside
    /// the tunnel cut by the nose).
    pub shank_contact: ShankContact,
    /// Depth outside the tunnel over which a shank element's contact ramps in, calibres
    /// (`shank_contact = "tunnel"` only).
    pub tunnel_ramp_calibres: f64,
    /// Radial clearance of the tunnel beyond the shank radius d/2, calibres (0: the tube the nose
    /// shoulder cuts; more stands for a cavity widened by crushing and spalling of its wall).
    pub tunnel_clearance_calibres: f64,
    /// Normal velocity over which the static term switches on, m/s (regularises v_n = 0).
    pub v_eps_m_s: f64,
    /// Rigid body, or a surface that erodes above the projectile's flow stress (Tate).
    pub deformation: Deformation,
    /// The stress an eroding element passes to the body left (interface: Y + rho_p w^2 / 2;
    /// flow-stress: Tate's Y). Rigid sets are untouched by it.
    pub eroding_load: ErodingLoad,
    /// Coulomb friction of this set (a fitted value); None: the target's (0.1, the paper's).
    /// A condition that names its own friction (`--friction`) overrides it.
    pub friction: Option<f64>,
    /// Yaw at impact, deg (positive: nose turned toward the free surface).
    pub yaw_deg: f64,
    /// Depth of the deepest body point beyond which a shot still moving inward is a penetration,
    /// calibres (unset: the projectile's length below the free-surface layer).
    pub decision_depth_calibres: Option<f64>,
    /// Meridian segments on the nose.
    pub n_nose: usize,
    /// Meridian segments on the shank.
    pub n_shank: usize,
    /// Azimuthal segments on the half surface (the plane of fire is a plane of symmetry).
    pub n_theta_half: usize,
    /// Relative tolerance of the adaptive integrator.
    pub rtol: f64,
    /// Largest step, in the time the projectile takes to travel this many calibres at impact
    /// (at its current speed with `max_step_at_current_speed`).
    pub max_step_calibres: f64,
    /// Cap the step by `max_step_calibres` of travel at the current speed rather than at the
    /// impact speed (false: the cap of every set made before issue 12's second session). A
    /// slow tail in a layer without strength then takes steps of the same path length, not of
    /// the same time (params/README.md, "Speed of the joint set").
    pub max_step_at_current_speed: bool,
    /// Hard cap on simulated time, s.
    pub t_max_s: f64,
    /// Hard cap on integrator steps.
    pub max_steps: usize,
    /// Fraction of the impact speed below which a reversal of the normal velocity is the body
    /// coming to rest, not a ricochet (0: every reversal at shallow depth is a ricochet, the rule
    /// of every set made before issue 12's fourth session). With 99 % of its kinetic energy gone
    /// the sign of a body's last few m/s decides nothing: the eroding joint set's flat body at
    /// 920 m/s and 20 deg stops 110 mm deep and the step that stops it overshoots v = 0 (42 to
    /// -1.2 m/s), and at 40-50 deg it turns tail first at 5-8 m/s 130-200 mm deep; both were
    /// counted as ricochets (params/README.md, "Issue 12, fourth session").
    pub rest_speed_fraction: f64,
    /// Speed below which the projectile is at rest (embedded), m/s.
    pub v_stop_m_s: f64,
    /// Lowest obliquity of the critical-angle scan, deg.
    pub scan_lo_deg: f64,
    /// Highest obliquity of the critical-angle scan, deg.
    pub scan_hi_deg: f64,
    /// Scan step, deg.
    pub scan_step_deg: f64,
    /// Bisection tolerance, deg.
    pub tol_deg: f64,
    /// How the set was made (empty for hand-written sets).
    pub provenance: Provenance,
    /// The calibrated discrepancy of the critical angle (predictive intervals); None: no fit.
    pub discrepancy: Option<Discrepancy>,
}

impl Default for ModelParams {
    fn default() -> Self {
        Self::uncalibrated()
    }
}

/// The 1-based line of the top-level `key = ...` assignment whose key starts a validation
/// message (after its "outside the model's domain: " prefix), if the text has one.
fn key_line(text: &str, message: &str) -> Option<usize> {
    let body = message
        .strip_prefix("outside the model's domain: ")
        .unwrap_or(message);
    let key: String = body
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect();
    if key.is_empty() {
        return None;
    }
    text.lines()
        .position(|l| {
            l.trim_start()
                .strip_prefix(key.as_str())
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map(|i| i + 1)
}

/// Default ramp of `free_surface = "ramp"`, calibres of each element's own depth: Li & Chen's
/// crater as a differential-area law. The nose's elements lie up to H/d behind the tip, so the
/// whole nose bears the full tunnel stress exactly when the tip is at k d = (0.707 + H/d) d.
pub const LI_CHEN_ELEMENT_RAMP_CALIBRES: f64 = 0.707;

/// The shipped default parameter set (calibrated on Table 1), embedded at build time.
const DEFAULT_PARAMS_TOML: &str = include_str!("../../params/default.toml");

/// Largest factor on a stress term (`inertial_coefficient`, `spall_factor`,
/// `spall_dynamic_factor`, `shank_static_factor`): ten times the Forrestal law's; 1e300 made the
/// integrator's step collapse.
pub const MAX_FORCE_FACTOR: f64 = 10.0;
/// Largest depth or length in calibres (layer depths, ramps, clearances).
pub const MAX_DEPTH_CALIBRES: f64 = 1000.0;
/// Tightest integrator tolerance: below about 1e-10 the step falls under the rounding of t.
pub const MIN_RTOL: f64 = 1e-10;
/// Loosest integrator tolerance (10 % per step).
pub const MAX_RTOL: f64 = 0.1;
/// Finest critical-angle scan step, deg: at most 900 scan points over 0-90 deg (0.01 took 38 s)
/// (`scan_step_deg = 1e-9` asked for 552 GB).
pub const MIN_SCAN_STEP_DEG: f64 = 0.1;
/// Finest bisection tolerance, deg (27 halvings of 90 deg; 1e-300 never ended).
pub const MIN_TOL_DEG: f64 = 1e-6;

/// Parameters that calibration may fit, with their bounds (lo, hi).
pub const FITTABLE: &[(&str, f64, f64)] = &[
    ("spall_depth", 0.0, 40.0),
    ("spall_factor", 0.0, 1.0),
    ("spall_dynamic_factor", 0.0, 1.0),
    ("spall_velocity_exponent", 0.0, 12.0),
    ("ramp_depth", 0.05, 40.0),
    ("pulse_length", 0.05, 60.0),
    ("shank_static_factor", 0.0, 1.0),
    ("inertial_coefficient", 0.2, 3.0),
    ("yaw_deg", -10.0, 10.0),
    ("friction", 0.0, 0.5),
];

impl ModelParams {
    /// Hand-set parameters with no calibration: spall layer off (depth 0), friction from the target.
    pub fn uncalibrated() -> Self {
        Self {
            name: "uncalibrated".into(),
            description: "Forrestal stress, no spalled layer; nothing fitted".into(),
            stress_law: StressLaw::Forrestal,
            inertial_coefficient: 1.0,
            free_surface: FreeSurface::Spall,
            surface_switch_calibres: 0.05,
            ramp_depth_calibres: None,
            spall_depth_calibres: 0.0,
            spall_scale_with_obliquity: true,
            spall_obliquity_law: SpallObliquityLaw::Secant,
            spall_crater_ramp: false,
            spall_velocity_exponent: 0.0,
            spall_velocity_law: SpallVelocityLaw::Power,
            spall_reference_velocity_m_s: 900.0,
            spall_depth_max_calibres: 40.0,
            spall_factor: 1.0,
            spall_dynamic_factor: 1.0,
            spall_smoothing_calibres: 0.1,
            pulse_length_factor: 1.0,
            shank_static_factor: 1.0,
            shank_contact: ShankContact::Surface,
            tunnel_ramp_calibres: 0.02,
            tunnel_clearance_calibres: 0.0,
            v_eps_m_s: 2.0,
            deformation: Deformation::Rigid,
            eroding_load: ErodingLoad::Interface,
            friction: None,
            yaw_deg: 0.0,
            decision_depth_calibres: None,
            n_nose: 24,
            n_shank: 24,
            n_theta_half: 8,
            rtol: 1e-5,
            max_step_calibres: 5.0,
            max_step_at_current_speed: false,
            t_max_s: 0.05,
            max_steps: 200_000,
            v_stop_m_s: 5.0,
            rest_speed_fraction: 0.0,
            scan_lo_deg: 20.0,
            scan_hi_deg: 89.0,
            scan_step_deg: 5.0,
            tol_deg: 0.1,
            provenance: Provenance::default(),
            discrepancy: None,
        }
    }

    /// The shipped default set, calibrated on Table 1 (`params/default.toml`).
    pub fn default_calibrated() -> Self {
        Self::from_toml(DEFAULT_PARAMS_TOML, "params/default.toml")
            .expect("params/default.toml is checked by a unit test")
    }

    /// Parses a TOML parameter set; `origin` names the source in error messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ModelError> {
        let p: ModelParams = toml::from_str(text).map_err(|e| ModelError::Params {
            path: origin.to_string(),
            message: e.to_string().replace('\n', " "),
        })?;
        p.validate().map_err(|e| {
            let message = e.to_string();
            // Name the line of the key the message is about, when the file sets it.
            let line = key_line(text, &message);
            ModelError::Params {
                path: origin.to_string(),
                message: match line {
                    Some(n) => format!("line {n}: {message}"),
                    None => message,
                },
            }
        })?;
        Ok(p)
    }

    /// Loads a TOML parameter set from a file.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Params {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Serialises to TOML.
    pub fn to_toml(&self) -> Result<String, ModelError> {
        toml::to_string_pretty(self).map_err(|e| ModelError::Internal(e.to_string()))
    }

    /// Checks ranges.
    pub fn validate(&self) -> Result<(), ModelError> {
        let nonneg = [
            ("inertial_coefficient", self.inertial_coefficient),
            ("surface_switch_calibres", self.surface_switch_calibres),
            ("spall_depth_calibres", self.spall_depth_calibres),
            ("spall_factor", self.spall_factor),
            ("spall_dynamic_factor", self.spall_dynamic_factor),
            ("shank_static_factor", self.shank_static_factor),
            ("tunnel_clearance_calibres", self.tunnel_clearance_calibres),
        ];
        for (n, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ModelError::Domain(format!(
                    "{n} = {v}: expected a finite value >= 0"
                )));
            }
        }
        let pos = [
            ("spall_smoothing_calibres", self.spall_smoothing_calibres),
            ("pulse_length_factor", self.pulse_length_factor),
            ("tunnel_ramp_calibres", self.tunnel_ramp_calibres),
            ("spall_depth_max_calibres", self.spall_depth_max_calibres),
            (
                "spall_reference_velocity_m_s",
                self.spall_reference_velocity_m_s,
            ),
            ("v_eps_m_s", self.v_eps_m_s),
            ("rtol", self.rtol),
            ("max_step_calibres", self.max_step_calibres),
            ("t_max_s", self.t_max_s),
            ("v_stop_m_s", self.v_stop_m_s),
            ("scan_step_deg", self.scan_step_deg),
            ("tol_deg", self.tol_deg),
            (
                "ramp_depth_calibres",
                self.ramp_depth_calibres.unwrap_or(1.0),
            ),
            (
                "decision_depth_calibres",
                self.decision_depth_calibres.unwrap_or(1.0),
            ),
        ];
        for (n, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(ModelError::Domain(format!(
                    "{n} = {v}: expected a finite value > 0"
                )));
            }
        }
        self.check_ranges()?;
        if self.spall_velocity_law == SpallVelocityLaw::Scab && self.spall_velocity_exponent != 0.0
        {
            return Err(ModelError::Domain(format!(
                "spall_velocity_exponent = {}: it applies to spall_velocity_law = \"power\" only; the \
                 scab law fixes the dependence (set the exponent to 0 or the law to power)",
                self.spall_velocity_exponent
            )));
        }
        if let Some(mu) = self.friction {
            if !(mu.is_finite() && (0.0..=2.0).contains(&mu)) {
                return Err(ModelError::Domain(format!(
                    "friction = {mu}: expected 0 <= friction <= 2"
                )));
            }
        }
        if self.deformation == Deformation::Eroding && self.stress_law != StressLaw::Forrestal {
            return Err(ModelError::Domain(
                "deformation = \"eroding\" needs stress_law = \"forrestal\" (Tate's interface \
                 condition is written for a target stress S fc + B rho v^2)"
                    .into(),
            ));
        }
        if self.deformation == Deformation::Eroding && self.shank_contact == ShankContact::Tunnel {
            return Err(ModelError::Domain(
                "deformation = \"eroding\" with shank_contact = \"tunnel\": the tunnel follows \
                 the original nose shoulder, which an eroding body moves aft (use shank_contact \
                 = \"surface\")"
                    .into(),
            ));
        }
        if self.n_nose == 0 || self.n_shank == 0 || self.n_theta_half == 0 || self.max_steps == 0 {
            return Err(ModelError::Domain(
                "n_nose, n_shank, n_theta_half and max_steps must be >= 1".into(),
            ));
        }
        // Caps far above any converged resolution (the default is 24 + 32 segments, 8 around
        // the half), so that a typo cannot ask for gigabytes or hours.
        let caps = [
            ("n_nose", self.n_nose, 4096),
            ("n_shank", self.n_shank, 4096),
            ("n_theta_half", self.n_theta_half, 1024),
            ("max_steps", self.max_steps, 10_000_000),
        ];
        for (n, v, cap) in caps {
            if v > cap {
                return Err(ModelError::Domain(format!(
                    "{n} = {v}: expected at most {cap}"
                )));
            }
        }
        let elements = (self.n_nose + self.n_shank) * 2 * self.n_theta_half;
        if elements > 1_000_000 {
            return Err(ModelError::Domain(format!(
                "(n_nose + n_shank) x 2 n_theta_half = {elements} surface elements: expected at \
                 most a million (the default set has 896)"
            )));
        }
        if self.t_max_s > 10.0 {
            return Err(ModelError::Domain(format!(
                "t_max_s = {}: expected at most 10 s (a penetration lasts milliseconds)",
                self.t_max_s
            )));
        }
        if !(self.yaw_deg.is_finite() && self.yaw_deg.abs() < 45.0) {
            return Err(ModelError::Domain(format!(
                "yaw_deg = {}: expected |yaw| < 45",
                self.yaw_deg
            )));
        }
        if let Some(d) = &self.discrepancy {
            d.validate()?;
        }
        if !(0.0 <= self.scan_lo_deg
            && self.scan_lo_deg < self.scan_hi_deg
            && self.scan_hi_deg < 90.0)
        {
            return Err(ModelError::Domain(format!(
                "scan range [{}, {}] deg: expected 0 <= lo < hi < 90",
                self.scan_lo_deg, self.scan_hi_deg
            )));
        }
        Ok(())
    }

    /// Checks every number against its range (the table in `docs/limits.md`):
    /// bounds far outside any physical set, so that a typo cannot ask for a 552 GB scan
    /// (`scan_step_deg = 1e-9`), a bisection that never ends (`tol_deg = 1e-300`) or an
    /// integrator whose step collapses (`rtol = 1e-300`, force factors of 1e300).
    fn check_ranges(&self) -> Result<(), ModelError> {
        let ranges = [
            (
                "inertial_coefficient",
                self.inertial_coefficient,
                0.0,
                MAX_FORCE_FACTOR,
            ),
            ("spall_factor", self.spall_factor, 0.0, MAX_FORCE_FACTOR),
            (
                "spall_dynamic_factor",
                self.spall_dynamic_factor,
                0.0,
                MAX_FORCE_FACTOR,
            ),
            (
                "shank_static_factor",
                self.shank_static_factor,
                0.0,
                MAX_FORCE_FACTOR,
            ),
            (
                "surface_switch_calibres",
                self.surface_switch_calibres,
                0.0,
                MAX_DEPTH_CALIBRES,
            ),
            (
                "spall_depth_calibres",
                self.spall_depth_calibres,
                0.0,
                MAX_DEPTH_CALIBRES,
            ),
            (
                "spall_depth_max_calibres",
                self.spall_depth_max_calibres,
                0.0,
                MAX_DEPTH_CALIBRES,
            ),
            (
                "spall_smoothing_calibres",
                self.spall_smoothing_calibres,
                0.0,
                MAX_DEPTH_CALIBRES,
            ),
            (
                "tunnel_ramp_calibres",
                self.tunnel_ramp_calibres,
                0.0,
                MAX_DEPTH_CALIBRES,
            ),
            (
                "tunnel_clearance_calibres",
                self.tunnel_clearance_calibres,
                0.0,
                MAX_DEPTH_CALIBRES,
            ),
            (
                "ramp_depth_calibres",
                self.ramp_depth_calibres.unwrap_or(1.0),
                0.0,
                MAX_DEPTH_CALIBRES,
            ),
            (
                "decision_depth_calibres",
                self.decision_depth_calibres.unwrap_or(1.0),
                0.0,
                MAX_DEPTH_CALIBRES,
            ),
            ("pulse_length_factor", self.pulse_length_factor, 0.0, 1000.0),
            (
                "spall_velocity_exponent",
                self.spall_velocity_exponent,
                -20.0,
                20.0,
            ),
            (
                "spall_reference_velocity_m_s",
                self.spall_reference_velocity_m_s,
                1.0,
                5000.0,
            ),
            ("v_eps_m_s", self.v_eps_m_s, 0.0, 100.0),
            ("v_stop_m_s", self.v_stop_m_s, 0.0, 1000.0),
            ("rest_speed_fraction", self.rest_speed_fraction, 0.0, 1.0),
            ("rtol", self.rtol, MIN_RTOL, MAX_RTOL),
            ("max_step_calibres", self.max_step_calibres, 1e-3, 100.0),
            ("scan_step_deg", self.scan_step_deg, MIN_SCAN_STEP_DEG, 90.0),
            ("tol_deg", self.tol_deg, MIN_TOL_DEG, 10.0),
        ];
        for (n, v, lo, hi) in ranges {
            if !(v.is_finite() && lo <= v && v <= hi) {
                return Err(ModelError::Domain(format!(
                    "{n} = {v:?}: expected a finite value from {lo:?} to {hi:?}"
                )));
            }
        }
        Ok(())
    }

    /// Reads a fittable parameter by name (see [`FITTABLE`]); friction lives on the target and is
    /// handled by the caller.
    pub fn get(&self, name: &str) -> Option<f64> {
        Some(match name {
            "spall_depth" => self.spall_depth_calibres,
            "spall_factor" => self.spall_factor,
            "spall_dynamic_factor" => self.spall_dynamic_factor,
            "spall_velocity_exponent" => self.spall_velocity_exponent,
            "ramp_depth" => self
                .ramp_depth_calibres
                .unwrap_or(LI_CHEN_ELEMENT_RAMP_CALIBRES),
            "pulse_length" => self.pulse_length_factor,
            "shank_static_factor" => self.shank_static_factor,
            "inertial_coefficient" => self.inertial_coefficient,
            "yaw_deg" => self.yaw_deg,
            "friction" => self.friction?,
            _ => return None,
        })
    }

    /// Sets a fittable parameter by name; false if the name is unknown.
    pub fn set(&mut self, name: &str, value: f64) -> bool {
        match name {
            "spall_depth" => self.spall_depth_calibres = value,
            "spall_factor" => self.spall_factor = value,
            "spall_dynamic_factor" => self.spall_dynamic_factor = value,
            "spall_velocity_exponent" => self.spall_velocity_exponent = value,
            "ramp_depth" => self.ramp_depth_calibres = Some(value),
            "pulse_length" => self.pulse_length_factor = value,
            "shank_static_factor" => self.shank_static_factor = value,
            "inertial_coefficient" => self.inertial_coefficient = value,
            "yaw_deg" => self.yaw_deg = value,
            "friction" => self.friction = Some(value),
            _ => return false,
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_default_parses_and_round_trips() {
        let p = ModelParams::default_calibrated();
        let text = p.to_toml().unwrap();
        let q = ModelParams::from_toml(&text, "round trip").unwrap();
        assert_eq!(p, q);
        assert!(
            !p.provenance.command.is_empty(),
            "default set must name its command"
        );
    }

    #[test]
    fn a_bad_value_names_its_line() {
        let e = ModelParams::from_toml("name = \"x\"\n\nspall_depth_calibres = -3\n", "p.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("parameter set p.toml: line 3: ") && e.contains("spall_depth_calibres"),
            "{e}"
        );
    }

    #[test]
    fn resolutions_and_time_caps_are_bounded() {
        for text in [
            "n_nose = 1000000000",
            "n_theta_half = 100000",
            "n_nose = 4000\nn_shank = 4000\nn_theta_half = 1000",
            "t_max_s = 1e9",
        ] {
            let e = ModelParams::from_toml(text, "x").unwrap_err().to_string();
            assert!(e.contains("expected at most"), "{text}: {e}");
        }
        assert!(
            ModelParams::from_toml("n_nose = 48\nn_shank = 64\nn_theta_half = 16", "x").is_ok()
        );
    }

    #[test]
    fn unknown_keys_and_bad_values_are_rejected() {
        assert!(ModelParams::from_toml("spall_depht = 1.0", "x").is_err());
        assert!(ModelParams::from_toml("spall_factor = -1.0", "x").is_err());
        let p = ModelParams::from_toml("spall_factor = 0.5", "x").unwrap();
        assert_eq!(p.spall_factor, 0.5);
        assert_eq!(p.n_nose, ModelParams::uncalibrated().n_nose);
    }

    #[test]
    fn shank_contact_defaults_to_surface_and_parses_tunnel() {
        // Files written before the option existed keep today's behaviour.
        assert_eq!(
            ModelParams::default_calibrated().shank_contact,
            ShankContact::Surface
        );
        let p = ModelParams::from_toml("shank_contact = \"tunnel\"", "x").unwrap();
        assert_eq!(p.shank_contact, ShankContact::Tunnel);
        assert!(ModelParams::from_toml("shank_contact = \"tube\"", "x").is_err());
        assert!(ModelParams::from_toml("tunnel_ramp_calibres = 0.0", "x").is_err());
        assert_eq!(
            ShankContact::from_name(" Tunnel ").unwrap(),
            ShankContact::Tunnel
        );
        assert!(ShankContact::from_name("x").is_err());
    }

    #[test]
    fn spall_velocity_law_defaults_to_power_and_scab_refuses_an_exponent() {
        // Files written before the option existed keep the power law.
        assert_eq!(
            ModelParams::default_calibrated().spall_velocity_law,
            SpallVelocityLaw::Power
        );
        let p = ModelParams::from_toml("spall_velocity_law = \"scab\"", "x").unwrap();
        assert_eq!(p.spall_velocity_law, SpallVelocityLaw::Scab);
        let both = "spall_velocity_law = \"scab\"\nspall_velocity_exponent = 1.0";
        let err = ModelParams::from_toml(both, "x").unwrap_err().to_string();
        assert!(err.contains("spall_velocity_exponent"), "{err}");
        assert!(ModelParams::from_toml("spall_velocity_law = \"rinehart\"", "x").is_err());
    }
}
