//! The differential-area force law: on every surface element inside the target and moving into
//! it, a cavity-expansion normal stress (Forrestal S fc + B rho v_n^2, or the paper's lambda form),
//! reduced near the free surface (none / ramp / spalled layer), switched on smoothly in depth and
//! in normal velocity, plus regularised Coulomb friction. Sums force and moment on the body.
//! With a [`Tunnel`] (`shank_contact = "tunnel"`) a shank element is loaded only by how far it
//! lies outside the tunnel cut by the nose. The evaluation allocates nothing.

use super::geometry::Projectile;
use super::params::{FreeSurface, ModelParams, StressLaw};
use super::surface::Surface;
use super::target::Target;
use super::tunnel::Tunnel;

/// C1 smooth step: 0 for x <= 0, 1 for x >= 1, 3x^2 - 2x^3 between.
#[inline]
pub fn smoothstep(x: f64) -> f64 {
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else {
        x * x * (3.0 - 2.0 * x)
    }
}

/// Everything the force evaluation needs, fixed for one shot.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceLaw {
    sfc: f64,
    rho: f64,
    b: f64,
    mu: f64,
    law: StressLaw,
    cp: f64,
    mode: FreeSurface,
    inv_z_switch: f64,
    inv_ramp_depth: f64,
    layer_depth: f64,
    inv_layer_width: f64,
    f_static: f64,
    f_dyn: f64,
    v_eps: f64,
    thickness: f64,
    inv_half_pulse: f64,
    poisson: f64,
}

/// Half the pulse length of `free_surface = "reflection"` at an impact velocity, m: the depth
/// beyond which the wave reflected at the free surface no longer overlaps the incident pulse.
pub fn reflection_relief_depth_m(
    p: &Projectile,
    t: &Target,
    params: &ModelParams,
    velocity_m_s: f64,
) -> f64 {
    0.5 * params.pulse_length_factor * p.diameter_m * t.p_wave_speed_m_s() / velocity_m_s.max(1.0)
}

/// Reflection coefficient of a plane P wave at a free surface for incidence `cos_a` = cos(alpha)
/// from the surface normal, Poisson's ratio `nu` (Achenbach, Wave propagation in elastic solids,
/// 5.7; the paper's eq. 1): R = (4 s^2 c sqrt(k^2 - s^2) - (k^2 - 2 s^2)^2) / (same, +), with
/// s = sin(alpha), c = cos(alpha), k^2 = 2 (1 - nu) / (1 - 2 nu). R = -1 at 0 and 90 deg.
pub fn p_wave_reflection(cos_a: f64, nu: f64) -> f64 {
    let c = cos_a.clamp(0.0, 1.0);
    let s2 = 1.0 - c * c;
    let k2 = 2.0 * (1.0 - nu) / (1.0 - 2.0 * nu);
    let a = 4.0 * s2 * c * (k2 - s2).sqrt();
    let b = (k2 - 2.0 * s2) * (k2 - 2.0 * s2);
    (a - b) / (a + b)
}

/// The paper's eq. (2): the largest principal stress of an incident plane wave of unit amplitude
/// superposed on a reflected one of amplitude `r`, the two `2 alpha` apart, as a fraction of the
/// incident stress: (1 + r + (1 - 2 nu) sqrt(1 + r^2 + 2 r cos 4 alpha)) / (2 (1 - nu)),
/// clamped to [0, 1].
pub fn superposed_stress_fraction(cos_a: f64, r: f64, nu: f64) -> f64 {
    let c2 = cos_a * cos_a;
    let cos4a = 8.0 * c2 * c2 - 8.0 * c2 + 1.0;
    let root = (1.0 + r * r + 2.0 * r * cos4a).max(0.0).sqrt();
    ((1.0 + r + (1.0 - 2.0 * nu) * root) / (2.0 * (1.0 - nu))).clamp(0.0, 1.0)
}

/// Depth of Li & Chen's crater, k = 0.707 + H/d, in calibres.
pub fn li_chen_k(p: &Projectile) -> f64 {
    0.707 + p.nose.length_calibres()
}

/// Depth of the spalled layer at a given obliquity and impact velocity, m:
/// h0 / cos(obliquity) (paper eq. 5) when scaled, times (v / v_ref)^-n when a velocity exponent
/// n is set (an empirical, fitted dependence: see `spall_velocity_exponent`), capped at
/// `spall_depth_max_calibres`.
pub fn spall_layer_depth_m(
    p: &Projectile,
    params: &ModelParams,
    obliquity_deg: f64,
    velocity_m_s: f64,
) -> f64 {
    let d = p.diameter_m;
    let mut h = params.spall_depth_calibres * d;
    if params.spall_scale_with_obliquity {
        h /= obliquity_deg.to_radians().cos().max(1e-9);
    }
    if params.spall_velocity_exponent != 0.0 {
        h *= (velocity_m_s / params.spall_reference_velocity_m_s)
            .powf(-params.spall_velocity_exponent);
    }
    h.min(params.spall_depth_max_calibres * d)
}

impl ForceLaw {
    /// Fixes the law for one projectile, target, parameter set, obliquity and impact velocity.
    pub fn new(
        p: &Projectile,
        t: &Target,
        params: &ModelParams,
        obliquity_deg: f64,
        velocity_m_s: f64,
    ) -> Self {
        let d = p.diameter_m;
        ForceLaw {
            sfc: t.s * t.fc_pa,
            rho: t.density_kg_m3,
            b: params.inertial_coefficient,
            mu: t.friction,
            law: params.stress_law,
            cp: t.p_wave_speed_m_s(),
            mode: params.free_surface,
            inv_z_switch: 1.0 / (params.surface_switch_calibres * d).max(1e-12),
            inv_ramp_depth: 1.0
                / (params.ramp_depth_calibres.unwrap_or_else(|| li_chen_k(p)) * d).max(1e-12),
            layer_depth: spall_layer_depth_m(p, params, obliquity_deg, velocity_m_s),
            inv_layer_width: 1.0 / (params.spall_smoothing_calibres * d),
            f_static: params.spall_factor,
            f_dyn: params.spall_dynamic_factor,
            v_eps: params.v_eps_m_s,
            thickness: t.thickness_m.unwrap_or(f64::INFINITY),
            inv_half_pulse: 1.0 / reflection_relief_depth_m(p, t, params, velocity_m_s).max(1e-12),
            poisson: t.poisson,
        }
    }

    /// Factor of the paper's reflection form on an element at depth `z` whose outward normal has
    /// vertical component `ny` (toward the free surface when positive): the reflected amplitude R(alpha) (1 - 2 z / lambda) superposed on the
    /// incident pulse (see [`superposed_stress_fraction`]).
    #[inline]
    fn reflection_factor(&self, z: f64, ny: f64) -> f64 {
        let overlap = 1.0 - z * self.inv_half_pulse;
        // A pulse sent downward (ny <= 0: the normal, along which the element pushes the target,
        // points away from the free surface) is not reflected back to it.
        if overlap <= 0.0 || ny <= 0.0 {
            return 1.0;
        }
        let cos_a = ny;
        let r = p_wave_reflection(cos_a, self.poisson) * overlap;
        superposed_stress_fraction(cos_a, r, self.poisson)
    }

    /// Factor of the free surface (and of the rear face of a slab) at depth `z` below the front
    /// face: returns (factor on the whole stress, factor on the static term, on the inertial term).
    #[inline]
    fn surface_factors(&self, z: f64) -> (f64, f64, f64) {
        let zb = self.thickness - z;
        match self.mode {
            FreeSurface::None | FreeSurface::Reflection => (
                smoothstep(z * self.inv_z_switch) * smoothstep(zb * self.inv_z_switch),
                1.0,
                1.0,
            ),
            FreeSurface::Ramp => (
                (z * self.inv_ramp_depth).min(1.0) * (zb * self.inv_ramp_depth).min(1.0),
                1.0,
                1.0,
            ),
            FreeSurface::Spall => {
                let g = smoothstep(z * self.inv_z_switch) * smoothstep(zb * self.inv_z_switch);
                if self.layer_depth <= 0.0 {
                    return (g, 1.0, 1.0);
                }
                let q = smoothstep((z - self.layer_depth) * self.inv_layer_width);
                (
                    g,
                    self.f_static + (1.0 - self.f_static) * q,
                    self.f_dyn + (1.0 - self.f_dyn) * q,
                )
            }
        }
    }

    /// Force (Fx, Fy) and moment Mz on the body for state [x, y, vx, vy, phi, omega]; with a
    /// tunnel, shank elements bear only where they lie outside it.
    pub fn eval(&self, surf: &Surface, s: &[f64; 6], tunnel: Option<&Tunnel>) -> [f64; 3] {
        let (x, y, vx, vy, phi, om) = (s[0], s[1], s[2], s[3], s[4], s[5]);
        let head = tunnel.map(|t| t.head(s));
        let (sn, c) = phi.sin_cos();
        let ac = c.abs();
        let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
        let inv_veps = 1.0 / self.v_eps;
        let veps2 = self.v_eps * self.v_eps;
        for ring in &surf.rings {
            let yc = y + ring.xa * sn;
            let half = ring.r * ac;
            if yc - half >= 0.0 || yc + half <= -self.thickness {
                continue;
            }
            // Tunnel contact: the segment of the shoulder path nearest to this ring's axis point,
            // found on the first element that needs it.
            let tube = match (tunnel, head) {
                (Some(t), Some(h)) if !ring.nose => Some((t, h)),
                _ => None,
            };
            let mut seg: Option<usize> = None;
            for i in ring.start..ring.end {
                let xa = surf.xa[i];
                let xt = surf.xt[i];
                let ry = xa * sn + xt * c;
                let yi = y + ry;
                if yi >= 0.0 {
                    continue;
                }
                let z = -yi;
                if z >= self.thickness {
                    continue;
                }
                let rx = xa * c - xt * sn;
                let nx = surf.na[i] * c - surf.nt[i] * sn;
                let ny = surf.na[i] * sn + surf.nt[i] * c;
                let vix = vx - om * ry;
                let viy = vy + om * rx;
                let vn = vix * nx + viy * ny;
                if vn <= 0.0 {
                    continue;
                }
                let (mut g, g_s, g_d) = self.surface_factors(z);
                if self.mode == FreeSurface::Reflection {
                    g *= self.reflection_factor(z, ny);
                }
                if g <= 0.0 {
                    continue;
                }
                if let Some((t, h)) = tube {
                    let k = *seg.get_or_insert_with(|| {
                        let behind = t.shoulder_xa_m() - ring.xa;
                        t.nearest_segment(&h, h.arc_m - behind, x + ring.xa * c, y + ring.xa * sn)
                    });
                    let zo = surf.xz[i];
                    g *= t.contact_factor(t.outside_m(&h, k, x + rx, yi, zo));
                    if g <= 0.0 {
                        continue;
                    }
                }
                let stat = self.sfc * surf.static_factor[i] * smoothstep(vn * inv_veps) * g_s;
                let dynm = match self.law {
                    StressLaw::Forrestal => self.b * self.rho * vn * vn,
                    StressLaw::Lambda => {
                        let v = vn.min(self.cp);
                        2.0 * self.rho * self.cp * (1.0 - v / self.cp) * v
                    }
                } * g_d;
                let w = g * (stat + dynm) * surf.area[i];
                let mut ex = -w * nx;
                let mut ey = -w * ny;
                if self.mu > 0.0 {
                    let tx = vix - vn * nx;
                    let ty = viy - vn * ny;
                    let tz = -vn * surf.nz[i];
                    let k = self.mu * w / (tx * tx + ty * ty + tz * tz + veps2).sqrt();
                    ex -= k * tx;
                    ey -= k * ty;
                }
                fx += ex;
                fy += ey;
                mz += rx * ey - ry * ex;
            }
        }
        [fx, fy, mz]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::{Nose, ProjectileSpec};
    use crate::model::params::ShankContact;
    use crate::model::trajectory::Prepared;

    /// The paper's ogive deep in a C40 half-space (no free-surface effect), tunnel contact, with
    /// a shoulder path laid straight along +x at y = -1 m up to the shoulder at x = 0.1 m.
    fn deep_straight() -> (Prepared, ForceLaw, Tunnel, Surface) {
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Ogive { crh: 3.0 })).unwrap();
        let prm = ModelParams {
            free_surface: FreeSurface::None,
            shank_contact: ShankContact::Tunnel,
            ..ModelParams::uncalibrated()
        };
        let prep = Prepared::new(&p, &Target::c40(), &prm).unwrap();
        let law = ForceLaw::new(&p, &prep.target, &prm, 0.0, 800.0);
        let mut tunnel = prep.tunnel();
        let xs = tunnel.shoulder_xa_m();
        tunnel.start(&[-xs, -1.0, 800.0, 0.0, 0.0, 0.0], 0.3);
        for i in 1..=20 {
            tunnel.push(&[0.005 * i as f64 - xs, -1.0, 800.0, 0.0, 0.0, 0.0]);
        }
        let mut shank = prep.surface.clone();
        shank.rings.retain(|r| !r.nose);
        (prep, law, tunnel, shank)
    }

    #[test]
    fn body_moving_along_its_own_tunnel_gets_no_shank_force() {
        let (_, law, tunnel, shank) = deep_straight();
        let xs = tunnel.shoulder_xa_m();
        // Aligned with the tunnel and pitching at 2000 rad/s: the surface law loads the shank
        // elements swinging outward; inside its own tunnel the shank touches nothing.
        let s = [0.1 - xs, -1.0, 800.0, 0.0, 0.0, 2000.0];
        let f = law.eval(&shank, &s, Some(&tunnel));
        // Zero up to rounding of the distance to the tube wall (1e-18 m).
        assert!(f.iter().all(|v| v.abs() < 1e-12), "{f:?}");
        let g = law.eval(&shank, &s, None);
        assert!(g[1].abs() > 100.0 && g[2].abs() > 1.0, "{g:?}");
        // Straight along the axis, no pitch rate: also zero, and the nose is still loaded.
        let s = [0.1 - xs, -1.0, 800.0, 0.0, 0.0, 0.0];
        let f = law.eval(&shank, &s, Some(&tunnel));
        assert!(f.iter().all(|v| v.abs() < 1e-12), "{f:?}");
        let (prep, ..) = deep_straight();
        let all = law.eval(&prep.surface, &s, Some(&tunnel));
        assert!(all[0] < -1e4, "nose drag {all:?}");
    }

    #[test]
    fn pitched_body_gets_tail_force_on_the_side_it_swings_out() {
        let (prep, law, tunnel, shank) = deep_straight();
        let xs = tunnel.shoulder_xa_m();
        let (sx, sy) = (0.1, -1.0);
        for eps_deg in [1.0f64, -1.0] {
            let e = eps_deg.to_radians();
            // Pitched by eps about the shoulder, which sits at the end of the path.
            let s = [sx - xs * e.cos(), sy - xs * e.sin(), 800.0, 0.0, e, 0.0];
            let f = law.eval(&shank, &s, Some(&tunnel));
            // Nose up (eps > 0): the tail dips into the tunnel's lower wall, which pushes it up
            // and turns the nose back down (negative moment); mirrored for eps < 0.
            assert!(f[1] * eps_deg > 100.0, "eps {eps_deg}: {f:?}");
            assert!(f[2] * eps_deg < 0.0, "eps {eps_deg}: {f:?}");
            // Only the part outside the tunnel bears: less than the whole wetted shank.
            let g = law.eval(&shank, &s, None);
            assert!(f[1].abs() < g[1].abs(), "{f:?} vs {g:?}");
            // The tail, which swings furthest out, bears nearly as on the whole wetted surface;
            // the first 10 mm behind the shoulder, barely out of the tube, bears much less.
            let part = |keep: &dyn Fn(f64) -> bool| {
                let mut sub = prep.surface.clone();
                sub.rings.retain(|r| !r.nose && keep(xs - r.xa));
                let t = law.eval(&sub, &s, Some(&tunnel))[1];
                let w = law.eval(&sub, &s, None)[1];
                t / w
            };
            let front = part(&|b| b < 0.01);
            let tail = part(&|b| b > 0.06);
            println!("eps {eps_deg}: load fraction front {front:.3}, tail {tail:.3}");
            assert!(front < 0.6 && tail > 0.8, "front {front}, tail {tail}");
        }
    }

    #[test]
    fn tunnel_clearance_frees_a_slightly_pitched_tail() {
        // With 1 calibre of clearance the tail of a body pitched 1 deg (at most 2 mm out of line)
        // stays inside the widened tunnel.
        let (mut prep, _, _, shank) = deep_straight();
        prep.params.tunnel_clearance_calibres = 1.0;
        let law = ForceLaw::new(&prep.projectile, &prep.target, &prep.params, 0.0, 800.0);
        let mut tunnel = prep.tunnel();
        let xs = tunnel.shoulder_xa_m();
        tunnel.start(&[-xs, -1.0, 800.0, 0.0, 0.0, 0.0], 0.3);
        tunnel.push(&[0.1 - xs, -1.0, 800.0, 0.0, 0.0, 0.0]);
        let e = 1f64.to_radians();
        let s = [0.1 - xs * e.cos(), -1.0 - xs * e.sin(), 800.0, 0.0, e, 0.0];
        assert_eq!(law.eval(&shank, &s, Some(&tunnel)), [0.0, 0.0, 0.0]);
        assert!(law.eval(&shank, &s, None)[1] > 100.0);
    }

    /// R = -1 at normal and grazing incidence, |R| <= 1 between. Hand check at nu = 0.25,
    /// alpha = 45 deg: k^2 = 3, s^2 = 1/2, c = 0.70711; 4 s^2 c sqrt(k^2 - s^2) = 1.41421 x 1.58114
    /// = 2.23607; (k^2 - 2 s^2)^2 = 4; R = (2.23607 - 4) / (2.23607 + 4) = -0.28286.
    #[test]
    fn p_wave_reflection_limits_and_a_hand_value() {
        assert!((p_wave_reflection(1.0, 0.2) + 1.0).abs() < 1e-12);
        assert!((p_wave_reflection(0.0, 0.2) + 1.0).abs() < 1e-12);
        for i in 0..=90 {
            let r = p_wave_reflection((i as f64).to_radians().cos(), 0.2);
            assert!(r.abs() <= 1.0 + 1e-12, "{i} deg: {r}");
        }
        let r = p_wave_reflection(45f64.to_radians().cos(), 0.25);
        assert!((r + 0.28286).abs() < 1e-4, "{r}");
    }

    /// Eq. (2): no reflected wave leaves the incident stress; a full reflection with R = -1 at
    /// normal incidence cancels it (the free surface carries no normal stress).
    #[test]
    fn superposed_stress_of_no_and_of_full_reflection() {
        for c in [1.0, 0.8, 0.5, 0.1] {
            assert!((superposed_stress_fraction(c, 0.0, 0.2) - 1.0).abs() < 1e-12);
        }
        assert!(superposed_stress_fraction(1.0, -1.0, 0.2).abs() < 1e-12);
        // Half the reflected amplitude at normal incidence leaves half the stress: (1 - 1/2).
        assert!((superposed_stress_fraction(1.0, -0.5, 0.2) - 0.5).abs() < 1e-12);
    }

    /// The reflection form relieves an element facing the free surface at the surface, not one
    /// facing away from it, and nothing below half the pulse length.
    #[test]
    fn reflection_factor_by_depth_and_facing() {
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Ogive { crh: 3.0 })).unwrap();
        let prm = ModelParams {
            free_surface: FreeSurface::Reflection,
            pulse_length_factor: 4.0,
            ..ModelParams::uncalibrated()
        };
        let t = Target::c40();
        let law = ForceLaw::new(&p, &t, &prm, 60.0, 900.0);
        let half = reflection_relief_depth_m(&p, &t, &prm, 900.0);
        // 0.5 x 4 x 0.01 m x c_p / 900 m/s.
        assert!((half - 0.02 * t.p_wave_speed_m_s() / 900.0).abs() < 1e-15);
        assert!(law.reflection_factor(0.0, 1.0).abs() < 1e-12);
        assert!((law.reflection_factor(0.5 * half, 1.0) - 0.5).abs() < 1e-12);
        assert_eq!(law.reflection_factor(half, 1.0), 1.0);
        assert_eq!(law.reflection_factor(0.0, -0.3), 1.0);
    }
}
