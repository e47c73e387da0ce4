//! A projectile, target and parameter set made ready for many shots: the surface table built
//! once, the shortening data of an eroding body, the tunnel of tunnel contact, and the depths (spalled layer, decision depth) that the
//! driver and the validity checks read. The shot itself is in `trajectory`.

use super::force::{li_chen_k, reflection_relief_depth_m, spall_layer_depth_m};
use super::geometry::{Projectile, Shortening};
use super::params::{FreeSurface, ModelParams};
use super::surface::Surface;
use super::target::Target;
use super::tunnel::Tunnel;
use super::ModelError;

/// A projectile, target and parameter set with the surface table built once; reuse it for many
/// shots (it is Send + Sync and the shot loop allocates nothing unless recording, beyond the
/// shoulder-path history of tunnel contact).
#[derive(Debug, Clone)]
pub struct Prepared {
    /// Projectile.
    pub projectile: Projectile,
    /// Target.
    pub target: Target,
    /// Parameters.
    pub params: ModelParams,
    /// Surface elements.
    pub surface: Surface,
    /// Mass properties of the body as its shank erodes (`deformation = "eroding"`).
    pub shortening: Shortening,
}

impl Prepared {
    /// Validates the inputs and builds the surface table.
    pub fn new(
        projectile: &Projectile,
        target: &Target,
        params: &ModelParams,
    ) -> Result<Self, ModelError> {
        target.validate()?;
        params.validate()?;
        // A set that carries its own (fitted) friction applies it to the target.
        let target = &Target {
            friction: params.friction.unwrap_or(target.friction),
            ..target.clone()
        };
        let surface = Surface::build(
            projectile,
            params.n_nose,
            params.n_shank,
            params.n_theta_half,
            params.shank_static_factor,
        );
        Ok(Prepared {
            projectile: projectile.clone(),
            target: target.clone(),
            params: params.clone(),
            surface,
            shortening: Shortening::new(projectile),
        })
    }

    /// An empty tunnel for this projectile: shoulder at the end of the nose, radius d/2 plus
    /// `tunnel_clearance_calibres`, contact ramp `tunnel_ramp_calibres`.
    pub fn tunnel(&self) -> Tunnel {
        let p = &self.projectile;
        Tunnel::new(
            p.cg_from_tip_m - p.nose_length_m,
            (0.5 + self.params.tunnel_clearance_calibres) * p.diameter_m,
            self.params.tunnel_ramp_calibres * p.diameter_m,
        )
    }

    /// Depth of the deepest body point beyond which a shot still moving inward is a
    /// penetration, m: `decision_depth_calibres` when set, else the projectile's length below the
    /// free-surface layer (the spalled layer at this obliquity, or the ramp).
    pub fn decision_depth_m(&self, obliquity_deg: f64, velocity_m_s: f64) -> f64 {
        let p = &self.projectile;
        if let Some(c) = self.params.decision_depth_calibres {
            return c * p.diameter_m;
        }
        let layer = match self.params.free_surface {
            FreeSurface::Spall if self.params.spall_crater_ramp => {
                let crater = self
                    .params
                    .ramp_depth_calibres
                    .unwrap_or_else(|| li_chen_k(p))
                    * p.diameter_m;
                self.spall_depth_m(obliquity_deg, velocity_m_s).max(crater)
            }
            FreeSurface::Spall | FreeSurface::Cover => {
                self.spall_depth_m(obliquity_deg, velocity_m_s)
            }
            FreeSurface::Ramp => {
                self.params
                    .ramp_depth_calibres
                    .unwrap_or_else(|| li_chen_k(p))
                    * p.diameter_m
            }
            FreeSurface::Reflection => {
                reflection_relief_depth_m(p, &self.target, &self.params, velocity_m_s)
            }
            FreeSurface::None => 0.0,
        };
        p.length_m + layer
    }

    /// Depth of the spalled layer for this set at an obliquity and velocity, m.
    pub fn spall_depth_m(&self, obliquity_deg: f64, velocity_m_s: f64) -> f64 {
        spall_layer_depth_m(
            &self.projectile,
            &self.target,
            &self.params,
            obliquity_deg,
            velocity_m_s,
        )
    }
}
