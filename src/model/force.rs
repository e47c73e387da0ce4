//! The differential-area force law: on every surface element inside the target and moving into
//! it, a cavity-expansion normal stress (Forrestal S fc + B rho v_n^2, or the paper's lambda form),
//! reduced near the free surface (none / ramp / spalled layer / the paper's reflection form),
//! switched on smoothly in depth and in normal velocity, plus regularised Coulomb friction. Sums
//! force and moment on the body, and with an eroding projectile (`deformation = "eroding"`) the
//! rate of mass loss: where the target's stress exceeds the projectile's flow stress the element
//! erodes and bears Tate's interface stress instead, or the flow stress alone with
//! `eroding_load = "flow-stress"` (see [`ForceLaw::contact`]). With a [`Tunnel`] (`shank_contact = "tunnel"`) a shank element is
//! loaded only by how far it lies outside the tunnel cut by the nose. The evaluation allocates
//! nothing.

use super::geometry::Projectile;
pub use super::params::LI_CHEN_ELEMENT_RAMP_CALIBRES;
use super::params::{
    Deformation, ErodingLoad, FreeSurface, ModelParams, SpallObliquityLaw, SpallVelocityLaw,
    StressLaw,
};
pub use super::smooth::smoothstep;
use super::surface::{Ring, Surface};
use super::target::Target;
use super::tunnel::{Head, Tunnel};

/// Elements of a ring that [`ForceLaw::eval`] computes side by side, branch-free, before adding
/// their contributions in element order.
const LANES: usize = 8;

/// What the elements of one ring share for one state: the state, the pitch and the ring's
/// rotated axial position and normal.
struct RingState {
    y: f64,
    vx: f64,
    vy: f64,
    om: f64,
    sn: f64,
    c: f64,
    xa_sn: f64,
    xa_c: f64,
    na_c: f64,
    na_sn: f64,
    static_pa: f64,
    area: f64,
    inv_veps: f64,
    veps2: f64,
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
    crater: bool,
    erode: bool,
    flow_stress_pa: f64,
    half_rho_p: f64,
    rho_p: f64,
    flow_rear: bool,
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
/// s = sin(alpha), c = cos(alpha), k^2 = 2 (1 - nu) / (1 - 2 nu). R = -1 at 0 and 90 deg (nu > 0).
pub fn p_wave_reflection(cos_a: f64, nu: f64) -> f64 {
    let c = cos_a.clamp(0.0, 1.0);
    let s2 = 1.0 - c * c;
    let k2 = 2.0 * (1.0 - nu) / (1.0 - 2.0 * nu);
    let a = 4.0 * s2 * c * (k2 - s2).sqrt();
    let b = (k2 - 2.0 * s2) * (k2 - 2.0 * s2);
    if a + b <= 0.0 {
        // Grazing incidence with nu = 0 (k^2 = 2): both terms vanish. Toward grazing a ~ 4c
        // outlasts b ~ 4c^4, so the limit is +1.
        return 1.0;
    }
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
/// h0 / cos(obliquity) (paper eq. 5) or h0 tan(obliquity) when scaled, times the velocity law's factor (see
/// [`spall_velocity_factor`]), capped at `spall_depth_max_calibres`.
pub fn spall_layer_depth_m(
    p: &Projectile,
    t: &Target,
    params: &ModelParams,
    obliquity_deg: f64,
    velocity_m_s: f64,
) -> f64 {
    let d = p.diameter_m;
    let mut h = params.spall_depth_calibres * d;
    if params.spall_scale_with_obliquity {
        let a = obliquity_deg.to_radians();
        match params.spall_obliquity_law {
            SpallObliquityLaw::Secant => h /= a.cos().max(1e-9),
            SpallObliquityLaw::Tangent => h *= a.tan(),
        }
    }
    h *= spall_velocity_factor(t, params, velocity_m_s);
    h.min(params.spall_depth_max_calibres * d)
}

/// Factor h(v) / h(v_ref) on the layer depth: (v / v_ref)^-n for the power law (1 when n = 0);
/// for the scab law v_ref sigma_m(v_ref) / (v sigma_m(v)) with sigma_m = S fc + B rho v^2.
///
/// The scab law is Rinehart's first-scab thickness for a triangular pulse reflected at a free
/// surface, delta = (lambda / 2) f_t / sigma_m: the tension behind the reflected front grows as
/// 2 sigma_m x / lambda and first reaches the tensile strength f_t at x = delta. The pulse is as
/// long as the nose takes to load the target, lambda ~ d c_p / v (as in `pulse_length_factor`),
/// and its amplitude is the cavity-expansion stress at the nose tip.
pub fn spall_velocity_factor(t: &Target, params: &ModelParams, velocity_m_s: f64) -> f64 {
    let v_ref = params.spall_reference_velocity_m_s;
    match params.spall_velocity_law {
        SpallVelocityLaw::Power if params.spall_velocity_exponent != 0.0 => {
            (velocity_m_s / v_ref).powf(-params.spall_velocity_exponent)
        }
        SpallVelocityLaw::Power => 1.0,
        SpallVelocityLaw::Scab => {
            let sigma_m =
                |v: f64| t.s * t.fc_pa + params.inertial_coefficient * t.density_kg_m3 * v * v;
            (v_ref * sigma_m(v_ref)) / (velocity_m_s * sigma_m(velocity_m_s))
        }
    }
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
                / (params
                    .ramp_depth_calibres
                    .unwrap_or(LI_CHEN_ELEMENT_RAMP_CALIBRES)
                    * d)
                    .max(1e-12),
            layer_depth: spall_layer_depth_m(p, t, params, obliquity_deg, velocity_m_s),
            inv_layer_width: 1.0 / (params.spall_smoothing_calibres * d),
            f_static: params.spall_factor,
            f_dyn: params.spall_dynamic_factor,
            v_eps: params.v_eps_m_s,
            thickness: t.thickness_m.unwrap_or(f64::INFINITY),
            inv_half_pulse: 1.0 / reflection_relief_depth_m(p, t, params, velocity_m_s).max(1e-12),
            poisson: t.poisson,
            crater: params.spall_crater_ramp,
            erode: params.deformation == Deformation::Eroding,
            flow_stress_pa: p.material.yield_strength_pa,
            half_rho_p: 0.5 * p.material.density_kg_m3,
            rho_p: p.material.density_kg_m3,
            flow_rear: params.eroding_load == ErodingLoad::FlowStress,
        }
    }

    /// Contact stress on an element and the speed at which its surface erodes, (Pa, m/s), for a
    /// target stress `sigma_t` = `r` + `k` v_n^2 at normal velocity `vn` (`r` the static part,
    /// `k` the inertial coefficient, both with their free-surface factors).
    ///
    /// A rigid projectile (or a stress at or below the projectile's flow stress Y) bears
    /// `sigma_t` and does not erode. Above Y the element erodes as in Tate (1967, J Mech Phys
    /// Solids 15:387) and Alekseevskii (1966): the interface moves into the target at u = v_n - w
    /// and the eroding surface recedes at w, with Y + rho_p w^2 / 2 = r + k u^2 (Bernoulli across
    /// the interface, the target's resistance being the cavity-expansion stress at u, as in the
    /// eroding-rod models of Rosenberg & Dekel, Terminal Ballistics, ch. 4). With A = rho_p / 2 - k,
    /// B = 2 k v_n, C = Y - sigma_t < 0 this is A w^2 + B w + C = 0, whose smaller positive root
    /// is w = -2C / (B + sqrt(B^2 - 4AC)) (written so that A may be 0 or negative). When even
    /// the hydrodynamic pressure Y + rho_p v_n^2 / 2 does not exceed the static resistance `r`, the
    /// interface stands (u = 0) and the whole normal velocity erodes.
    ///
    /// The stress returned is the one the body left bears. With `eroding_load = "interface"` it
    /// is the interface stress Y + rho_p w^2 / 2; with `"flow-stress"` it is Tate's Y: the rigid
    /// rear of an eroding rod decelerates under Y alone (rho_p L dv/dt = -Y), and the rest,
    /// rho_p w^2 / 2, is the momentum flux that stops the eroded material (which leaves the body)
    /// in the plastic zone at the head (params/README.md, "Tate's interface stress").
    #[inline(always)]
    pub fn contact(&self, sigma_t: f64, r: f64, k: f64, vn: f64) -> (f64, f64) {
        let y = self.flow_stress_pa;
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if !self.erode || !(sigma_t > y) {
            return (sigma_t, 0.0);
        }
        let hydro = y + self.half_rho_p * vn * vn;
        if hydro <= r {
            return (if self.flow_rear { y } else { hydro }, vn);
        }
        let a = self.half_rho_p - k;
        let b = 2.0 * k * vn;
        let c = y - sigma_t;
        let disc = (b * b - 4.0 * a * c).max(0.0);
        let w = (-2.0 * c / (b + disc.sqrt())).min(vn).max(0.0);
        if self.flow_rear {
            return (y, w);
        }
        (y + self.half_rho_p * w * w, w)
    }

    /// The inertial coefficient k of the target stress r + k v_n^2 (Forrestal: B rho; the
    /// lambda law is not of that form and is refused with erosion by the parameter check).
    #[inline(always)]
    fn inertial_coefficient(&self) -> f64 {
        self.b * self.rho
    }

    /// Factor of the paper's reflection form on an element at depth `z` whose outward normal has
    /// vertical component `ny` (toward the free surface when positive): the reflected amplitude
    /// R(alpha) (1 - 2 z / lambda) superposed on the incident pulse (see
    /// [`superposed_stress_fraction`]).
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

    /// Factor of the cover break-out on an element at depth `z` whose outward normal has vertical
    /// component `ny`: the cover along the normal is z / ny (none to break when ny <= 0); below
    /// the layer depth h it keeps `spall_factor` of the stress, rising smoothly to 1 at cover h.
    #[inline]
    fn cover_factor(&self, z: f64, ny: f64) -> f64 {
        if ny <= 0.0 || self.layer_depth <= 0.0 {
            return 1.0;
        }
        // cover / h = z / (ny h), written without a division by ny.
        let q = smoothstep(z / (ny * self.layer_depth).max(1e-300));
        self.f_static + (1.0 - self.f_static) * q
    }

    /// Factor of the free surface (and of the rear face of a slab) at depth `z` below the front
    /// face: returns (factor on the whole stress, factor on the static term, on the inertial term).
    #[inline(always)]
    fn surface_factors(&self, z: f64) -> (f64, f64, f64) {
        let zb = self.thickness - z;
        match self.mode {
            FreeSurface::None | FreeSurface::Reflection | FreeSurface::Cover => (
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
                let g = if self.crater {
                    (z * self.inv_ramp_depth).min(1.0) * (zb * self.inv_ramp_depth).min(1.0)
                } else {
                    smoothstep(z * self.inv_z_switch) * smoothstep(zb * self.inv_z_switch)
                };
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
    ///
    /// A ring wholly above the surface (or below a slab) is skipped; the others are taken eight
    /// (`LANES`) elements at a time, each element's contribution computed without branches (an
    /// element out of the target or moving out of it contributes -0, which leaves a sum
    /// unchanged) and added in element order, so the sums are those of the element-by-element
    /// loop to the last bit.
    ///
    /// Returns [Fx, Fy, Mz, dm/dt] (N, N, N m, kg/s; dm/dt <= 0 is the eroded mass rate, 0 for a
    /// rigid body). `s` holds at least x, y, vx, vy, phi, omega (a 7-component state also works).
    pub fn eval(&self, surf: &Surface, s: &[f64], tunnel: Option<&Tunnel>) -> [f64; 4] {
        self.eval_cut(surf, s, tunnel, 0.0)
    }

    /// [`ForceLaw::eval`] on the body shortened by `cut_m` of shank (an eroded body; see
    /// [`Surface::ring_cut`]): every ring moved aft by `cut_m`, the shank cut at the tail. The
    /// force and moment are still about the state's reference point (the original centre of
    /// mass). `cut_m` = 0 is [`ForceLaw::eval`].
    pub fn eval_cut(
        &self,
        surf: &Surface,
        s: &[f64],
        tunnel: Option<&Tunnel>,
        cut_m: f64,
    ) -> [f64; 4] {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has just been found to support AVX2.
                return unsafe { self.eval_avx2((surf, cut_m), s, tunnel) };
            }
        }
        self.eval_generic((surf, cut_m), s, tunnel)
    }

    /// [`ForceLaw::eval`] compiled for AVX2 (4 lanes a vector instead of SSE2's 2). The same
    /// IEEE operations in the same order (Rust never fuses a multiply and an add on its own), so
    /// the same bits as on any other CPU. (AVX-512 was measured slower here.)
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,avx")]
    unsafe fn eval_avx2(&self, at: (&Surface, f64), s: &[f64], t: Option<&Tunnel>) -> [f64; 4] {
        self.eval_generic(at, s, t)
    }

    /// [`ForceLaw::eval_cut`] for any CPU (inlined into the AVX2 version); `at` is the surface
    /// table and the cut.
    #[inline(always)]
    fn eval_generic(&self, at: (&Surface, f64), s: &[f64], tunnel: Option<&Tunnel>) -> [f64; 4] {
        let (surf, cut_m) = at;
        let (y, vx, vy, phi, om) = (s[1], s[2], s[3], s[4], s[5]);
        let head = tunnel.map(|t| t.head(s));
        let (sn, c) = phi.sin_cos();
        let ac = c.abs();
        let (mut fx, mut fy, mut mz, mut dm) = (0.0, 0.0, 0.0, 0.0);
        let inv_veps = 1.0 / self.v_eps;
        let veps2 = self.v_eps * self.v_eps;
        for ring in &surf.rings {
            let Some((xa, area_factor)) = surf.ring_cut(ring, cut_m) else {
                continue;
            };
            let yc = y + xa * sn;
            let half = ring.r * ac;
            if yc - half >= 0.0 || yc + half <= -self.thickness {
                continue;
            }
            if let (Some(t), Some(h)) = (tunnel, head) {
                if !ring.nose {
                    [fx, fy, mz, dm] =
                        self.element_ring(surf, ring, s, Some((t, &h)), cut_m, [fx, fy, mz, dm]);
                    continue;
                }
            }
            let rs = RingState {
                y,
                vx,
                vy,
                om,
                sn,
                c,
                xa_sn: xa * sn,
                xa_c: xa * c,
                na_c: ring.na * c,
                na_sn: ring.na * sn,
                static_pa: self.sfc * ring.static_factor,
                area: ring.area * area_factor,
                inv_veps,
                veps2,
            };
            let mut i = ring.start;
            while i < ring.end {
                let n = (ring.end - i).min(LANES);
                // A full chunk straight from the tables, a short one padded with zeros.
                let (out, bears) = if n == LANES {
                    let take = |v: &[f64]| -> [f64; LANES] {
                        v[i..i + LANES]
                            .try_into()
                            .expect("a slice of LANES elements")
                    };
                    self.lanes(&rs, &take(&surf.xt), &take(&surf.nt), &take(&surf.nz), n)
                } else {
                    let pad = |v: &[f64]| -> [f64; LANES] {
                        let mut a = [0.0; LANES];
                        a[..n].copy_from_slice(&v[i..i + n]);
                        a
                    };
                    self.lanes(&rs, &pad(&surf.xt), &pad(&surf.nt), &pad(&surf.nz), n)
                };
                for l in 0..n {
                    if bears[l] {
                        fx += out[0][l];
                        fy += out[1][l];
                        mz += out[2][l];
                        dm += out[3][l];
                    }
                }
                i += n;
            }
        }
        [fx, fy, mz, dm]
    }

    /// Contributions (force x, force y, moment, mass rate) of up to [`LANES`] elements of one ring, and
    /// which of them bear (among the first `n`: inside the target, moving into it, not switched
    /// off). Written as passes over the lanes with no branch inside a pass, so each vectorises.
    #[inline(always)]
    fn lanes(
        &self,
        k: &RingState,
        xt: &[f64; LANES],
        nt: &[f64; LANES],
        nz: &[f64; LANES],
        n: usize,
    ) -> ([[f64; LANES]; 4], [bool; LANES]) {
        let mut ry = [0.0; LANES];
        let mut yi = [0.0; LANES];
        let mut rx = [0.0; LANES];
        let mut nx = [0.0; LANES];
        let mut ny = [0.0; LANES];
        let mut vix = [0.0; LANES];
        let mut viy = [0.0; LANES];
        let mut vn = [0.0; LANES];
        for l in 0..LANES {
            ry[l] = k.xa_sn + xt[l] * k.c;
            yi[l] = k.y + ry[l];
            rx[l] = k.xa_c - xt[l] * k.sn;
            nx[l] = k.na_c - nt[l] * k.sn;
            ny[l] = k.na_sn + nt[l] * k.c;
            vix[l] = k.vx - k.om * ry[l];
            viy[l] = k.vy + k.om * rx[l];
            vn[l] = vix[l] * nx[l] + viy[l] * ny[l];
        }
        let (mut g, g_s, g_d) = if self.thickness.is_finite() {
            self.surface_lanes::<true>(&yi)
        } else {
            self.surface_lanes::<false>(&yi)
        };
        if self.mode == FreeSurface::Reflection {
            for l in 0..LANES {
                g[l] *= self.reflection_factor(-yi[l], ny[l]);
            }
        }
        if self.mode == FreeSurface::Cover {
            for l in 0..LANES {
                g[l] *= self.cover_factor(-yi[l], ny[l]);
            }
        }
        let mut w = [0.0; LANES];
        let mut er = [0.0; LANES];
        let kin = self.inertial_coefficient();
        for l in 0..LANES {
            let stat = k.static_pa * smoothstep(vn[l] * k.inv_veps) * g_s[l];
            let dynm = self.dynamic_pa(vn[l]) * g_d[l];
            let (sigma, we) = self.contact(
                g[l] * (stat + dynm),
                g[l] * stat,
                g[l] * kin * g_d[l],
                vn[l],
            );
            w[l] = sigma * k.area;
            er[l] = -self.rho_p * we * k.area;
        }
        let mut ex = [0.0; LANES];
        let mut ey = [0.0; LANES];
        for l in 0..LANES {
            ex[l] = -w[l] * nx[l];
            ey[l] = -w[l] * ny[l];
        }
        if self.mu > 0.0 {
            for l in 0..LANES {
                let tx = vix[l] - vn[l] * nx[l];
                let ty = viy[l] - vn[l] * ny[l];
                let tz = -vn[l] * nz[l];
                let kf = self.mu * w[l] / (tx * tx + ty * ty + tz * tz + k.veps2).sqrt();
                ex[l] -= kf * tx;
                ey[l] -= kf * ty;
            }
        }
        let mut out = [[0.0; LANES]; 4];
        let mut bears = [false; LANES];
        for l in 0..LANES {
            // The element-by-element loop's skips, negated as they are written there, so that a
            // NaN skips nothing here either.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            let bear = l < n
                && !(yi[l] >= 0.0)
                && !(-yi[l] >= self.thickness)
                && !(vn[l] <= 0.0)
                && !(g[l] <= 0.0);
            bears[l] = bear;
            out[0][l] = ex[l];
            out[1][l] = ey[l];
            out[2][l] = rx[l] * ey[l] - ry[l] * ex[l];
            out[3][l] = er[l];
        }
        (out, bears)
    }

    /// [`ForceLaw::surface_factors`] for the lanes at heights `yi` (depth -yi); without a rear
    /// face (`SLAB` false) its factor, exactly 1, is left out.
    #[inline(always)]
    fn surface_lanes<const SLAB: bool>(
        &self,
        yi: &[f64; LANES],
    ) -> ([f64; LANES], [f64; LANES], [f64; LANES]) {
        let mut g = [1.0; LANES];
        let mut g_s = [1.0; LANES];
        let mut g_d = [1.0; LANES];
        match self.mode {
            FreeSurface::None
            | FreeSurface::Spall
            | FreeSurface::Reflection
            | FreeSurface::Cover => {
                if self.crater && self.mode == FreeSurface::Spall {
                    for l in 0..LANES {
                        let z = -yi[l];
                        g[l] = (z * self.inv_ramp_depth).min(1.0);
                        if SLAB {
                            g[l] *= ((self.thickness - z) * self.inv_ramp_depth).min(1.0);
                        }
                    }
                } else {
                    for l in 0..LANES {
                        let z = -yi[l];
                        g[l] = smoothstep(z * self.inv_z_switch);
                        if SLAB {
                            g[l] *= smoothstep((self.thickness - z) * self.inv_z_switch);
                        }
                    }
                }
                if self.mode == FreeSurface::Spall && self.layer_depth > 0.0 {
                    for l in 0..LANES {
                        let q = smoothstep((-yi[l] - self.layer_depth) * self.inv_layer_width);
                        g_s[l] = self.f_static + (1.0 - self.f_static) * q;
                        g_d[l] = self.f_dyn + (1.0 - self.f_dyn) * q;
                    }
                }
            }
            FreeSurface::Ramp => {
                for l in 0..LANES {
                    let z = -yi[l];
                    g[l] = (z * self.inv_ramp_depth).min(1.0);
                    if SLAB {
                        g[l] *= ((self.thickness - z) * self.inv_ramp_depth).min(1.0);
                    }
                }
            }
        }
        (g, g_s, g_d)
    }

    /// Dynamic (velocity-dependent) normal stress at normal velocity `vn`, Pa.
    #[inline(always)]
    fn dynamic_pa(&self, vn: f64) -> f64 {
        match self.law {
            StressLaw::Forrestal => self.b * self.rho * vn * vn,
            StressLaw::Lambda => {
                let v = vn.min(self.cp);
                2.0 * self.rho * self.cp * (1.0 - v / self.cp) * v
            }
        }
    }

    /// One ring element by element; with a tube (a shank ring under tunnel contact) an element
    /// bears by how far it lies outside the tunnel, through the segment of the shoulder path
    /// nearest to the ring's axis point, found on the first element that needs it. Adds the
    /// contributions to `acc` in element order. `cut_m` shortens the body as in
    /// [`ForceLaw::eval_cut`].
    fn element_ring(
        &self,
        surf: &Surface,
        ring: &Ring,
        s: &[f64],
        tube: Option<(&Tunnel, &Head)>,
        cut_m: f64,
        mut acc: [f64; 4],
    ) -> [f64; 4] {
        let Some((ring_xa, area_factor)) = surf.ring_cut(ring, cut_m) else {
            return acc;
        };
        let (x, y, vx, vy, phi, om) = (s[0], s[1], s[2], s[3], s[4], s[5]);
        let (sn, c) = phi.sin_cos();
        let inv_veps = 1.0 / self.v_eps;
        let veps2 = self.v_eps * self.v_eps;
        let mut seg: Option<usize> = None;
        for i in ring.start..ring.end {
            // Every element of a ring lies at the ring's axial position.
            let xa = ring_xa;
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
            if self.mode == FreeSurface::Cover {
                g *= self.cover_factor(z, ny);
            }
            if g <= 0.0 {
                continue;
            }
            if let Some((t, h)) = tube {
                let k = *seg.get_or_insert_with(|| {
                    let behind = t.shoulder_xa_m() - ring_xa;
                    t.nearest_segment(h, h.arc_m - behind, x + ring_xa * c, y + ring_xa * sn)
                });
                let zo = surf.xz[i];
                g *= t.contact_factor(t.outside_m(h, k, x + rx, yi, zo));
                if g <= 0.0 {
                    continue;
                }
            }
            let stat = self.sfc * surf.static_factor[i] * smoothstep(vn * inv_veps) * g_s;
            let dynm = self.dynamic_pa(vn) * g_d;
            let kin = self.inertial_coefficient() * g_d;
            let (sigma, we) = self.contact(g * (stat + dynm), g * stat, g * kin, vn);
            let area = surf.area[i] * area_factor;
            let w = sigma * area;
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
            acc[0] += ex;
            acc[1] += ey;
            acc[2] += rx * ey - ry * ex;
            acc[3] += -self.rho_p * we * area;
        }
        acc
    }
}

#[cfg(test)]
impl ForceLaw {
    /// The force law element by element, as first written: the reference that
    /// [`ForceLaw::eval`] must match to the last bit.
    fn eval_reference(&self, at: (&Surface, f64), s: &[f64], t: Option<&Tunnel>) -> [f64; 4] {
        let (surf, cut_m, tunnel) = (at.0, at.1, t);
        let (y, phi) = (s[1], s[4]);
        let head = tunnel.map(|t| t.head(s));
        let (sn, c) = phi.sin_cos();
        let ac = c.abs();
        let mut acc = [0.0; 4];
        for ring in &surf.rings {
            let Some((xa, _)) = surf.ring_cut(ring, cut_m) else {
                continue;
            };
            let yc = y + xa * sn;
            let half = ring.r * ac;
            if yc - half >= 0.0 || yc + half <= -self.thickness {
                continue;
            }
            let tube = match (tunnel, head.as_ref()) {
                (Some(t), Some(h)) if !ring.nose => Some((t, h)),
                _ => None,
            };
            acc = self.element_ring(surf, ring, s, tube, cut_m, acc);
        }
        acc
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

    /// Tate's interface on the paper's steel flat face at v_n = 1000 m/s in C40, by hand:
    /// r = S fc = 11.1035 x 40 MPa = 444.14 MPa, k = B rho = 2400, rho_p = 7850, Y = 1500 MPa.
    /// A = 3925 - 2400 = 1525, B = 4.8e6, C = 1500e6 - (444.14e6 + 2.4e9) = -1344.14e6;
    /// B^2 - 4AC = 2.304e13 + 8.19925e12 = 3.12393e13, root 5.58921e6;
    /// w = 2688.28e6 / 10.38921e6 = 258.757 m/s; stress Y + 3925 w^2 = 1762.8 MPa, which is also
    /// r + k (1000 - w)^2 = 444.14 + 2400 x 741.243^2 / 1e6 = 1762.8 MPa.
    #[test]
    fn tate_interface_of_an_eroding_flat_face_by_hand() {
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Flat)).unwrap();
        let t = Target::c40();
        let prm = ModelParams {
            deformation: Deformation::Eroding,
            ..ModelParams::uncalibrated()
        };
        let law = ForceLaw::new(&p, &t, &prm, 0.0, 1000.0);
        let r = t.s * t.fc_pa;
        let (sigma, w) = law.contact(r + 2400.0 * 1e6, r, 2400.0, 1000.0);
        assert!((w - 258.757).abs() < 2e-3, "{w}");
        assert!((sigma / 1762.8e6 - 1.0).abs() < 1e-4, "{sigma}");
        assert!((sigma - (r + 2400.0 * (1000.0 - w).powi(2))).abs() < 1e-3 * 1e6);
        // At or below the flow stress nothing erodes; a rigid body bears the target stress.
        assert_eq!(law.contact(1.4e9, r, 2400.0, 600.0), (1.4e9, 0.0));
        let rigid = ForceLaw::new(&p, &t, &ModelParams::uncalibrated(), 0.0, 1000.0);
        assert_eq!(rigid.contact(2.8e9, r, 2400.0, 1000.0), (2.8e9, 0.0));
        // A static resistance above even the hydrodynamic pressure: the interface stands still.
        let (sigma, w) = law.contact(3e9, 2.9e9, 2400.0, 100.0);
        assert_eq!(w, 100.0);
        assert!((sigma - (1.5e9 + 3925.0 * 1e4)).abs() < 1.0);
    }

    #[test]
    fn an_eroding_body_loses_mass_where_a_rigid_one_does_not() {
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Flat)).unwrap();
        let shot = |deformation| {
            let prm = ModelParams {
                deformation,
                free_surface: FreeSurface::Ramp,
                ..ModelParams::uncalibrated()
            };
            Prepared::new(&p, &Target::c40(), &prm)
                .unwrap()
                .shot(1000.0, 0.0, crate::model::Mode::Full, None)
                .unwrap()
        };
        let (rigid, eroding) = (shot(Deformation::Rigid), shot(Deformation::Eroding));
        assert_eq!(rigid.eroded_mass_kg, 0.0);
        // Some grams lost (the face bears above 1500 MPa until the speed falls to ~660 m/s) and
        // a shallower hole than the rigid body's.
        assert!(
            eroding.eroded_mass_kg > 1e-3 && eroding.eroded_mass_kg < 0.04,
            "{eroding:?}"
        );
        assert!(eroding.depth_m < rigid.depth_m, "{eroding:?} vs {rigid:?}");
    }

    #[test]
    fn tangent_layer_vanishes_at_normal_incidence_and_the_crater_ramps_in() {
        // h0 = 2 calibres, no velocity law: tan(0) = 0, tan(45 deg) = 1, tan(60 deg) = sqrt(3).
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Ogive { crh: 3.0 })).unwrap();
        let t = Target::c40();
        let prm = ModelParams {
            spall_depth_calibres: 2.0,
            spall_obliquity_law: SpallObliquityLaw::Tangent,
            spall_crater_ramp: true,
            spall_factor: 0.0,
            ..ModelParams::uncalibrated()
        };
        assert_eq!(spall_layer_depth_m(&p, &t, &prm, 0.0, 900.0), 0.0);
        assert!((spall_layer_depth_m(&p, &t, &prm, 45.0, 900.0) - 0.02).abs() < 1e-15);
        let h60 = spall_layer_depth_m(&p, &t, &prm, 60.0, 900.0);
        assert!((h60 - 0.02 * 3f64.sqrt()).abs() < 1e-12, "{h60}");
        // At normal incidence the whole stress ramps in over 0.707 calibres of depth (Li & Chen's
        // crater, as free_surface = "ramp"), with no layer factor.
        let law = ForceLaw::new(&p, &t, &prm, 0.0, 900.0);
        let (g, g_s, g_d) = law.surface_factors(0.5 * 0.707 * 0.01);
        assert!(
            (g - 0.5).abs() < 1e-12 && g_s == 1.0 && g_d == 1.0,
            "{g} {g_s} {g_d}"
        );
        let ramp = ForceLaw::new(
            &p,
            &t,
            &ModelParams {
                free_surface: FreeSurface::Ramp,
                ..ModelParams::uncalibrated()
            },
            0.0,
            900.0,
        );
        assert_eq!(law.surface_factors(0.003).0, ramp.surface_factors(0.003).0);
        // At 60 deg the layer is there: no strength inside it, full strength below.
        let law = ForceLaw::new(&p, &t, &prm, 60.0, 900.0);
        assert_eq!(law.surface_factors(0.5 * h60).1, 0.0);
        assert_eq!(law.surface_factors(h60 + 0.01).1, 1.0);
    }

    #[test]
    fn cover_break_out_by_the_cover_along_the_normal() {
        // Layer depth h = 2 calibres = 20 mm (no obliquity or velocity scaling), 10 % left.
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Ogive { crh: 3.0 })).unwrap();
        let prm = ModelParams {
            free_surface: FreeSurface::Cover,
            spall_depth_calibres: 2.0,
            spall_scale_with_obliquity: false,
            spall_factor: 0.1,
            ..ModelParams::uncalibrated()
        };
        let law = ForceLaw::new(&p, &Target::c40(), &prm, 60.0, 900.0);
        let h = 0.02;
        // Pushing down or sideways (ny <= 0): no cover to break.
        assert_eq!(law.cover_factor(0.001, -0.5), 1.0);
        assert_eq!(law.cover_factor(0.001, 0.0), 1.0);
        // Straight up (ny = 1): the cover is the depth. At the surface 10 %, at h whole, and
        // halfway smoothstep(1/2) = 1/2 of the way: 0.1 + 0.9 / 2.
        assert!((law.cover_factor(0.0, 1.0) - 0.1).abs() < 1e-15);
        assert_eq!(law.cover_factor(h, 1.0), 1.0);
        assert!((law.cover_factor(h / 2.0, 1.0) - 0.55).abs() < 1e-12);
        // A normal at 60 deg from the vertical (ny = 1/2) sees twice the cover: at depth h/4
        // the cover is h/2, the same factor.
        assert!((law.cover_factor(h / 4.0, 0.5) - 0.55).abs() < 1e-12);
        assert_eq!(FreeSurface::from_name("Cover").unwrap(), FreeSurface::Cover);
    }

    #[test]
    fn scab_law_has_the_exponents_of_its_two_limits() {
        // Rinehart's scab thickness ~ 1 / (v sigma_m): with no strength (S = 0) sigma_m ~ v^2 and
        // h ~ v^-3; with no inertia (rho = 0) sigma_m is constant and h ~ v^-1. At v_ref the
        // factor is 1, and it falls with velocity in between.
        let prm = ModelParams {
            spall_velocity_law: SpallVelocityLaw::Scab,
            ..ModelParams::uncalibrated()
        };
        let v_ref = prm.spall_reference_velocity_m_s;
        let c40 = Target::c40();
        assert!((spall_velocity_factor(&c40, &prm, v_ref) - 1.0).abs() < 1e-15);
        let no_strength = Target { s: 0.0, ..c40 };
        let no_inertia = Target {
            density_kg_m3: 0.0,
            ..c40
        };
        for v in [450.0, 700.0, 1200.0, 1800.0] {
            let r = v / v_ref;
            let f = spall_velocity_factor(&no_strength, &prm, v);
            assert!((f - r.powi(-3)).abs() < 1e-12 * f, "{v}: {f}");
            let f = spall_velocity_factor(&no_inertia, &prm, v);
            assert!((f - 1.0 / r).abs() < 1e-12 * f, "{v}: {f}");
            let f = spall_velocity_factor(&c40, &prm, v);
            let (lo, hi) = if r > 1.0 {
                (r.powi(-3), 1.0 / r)
            } else {
                (1.0 / r, r.powi(-3))
            };
            assert!(lo < f && f < hi, "{v}: {f} not in ({lo}, {hi})");
        }
        // The power law is untouched by the target and is 1 without an exponent.
        let power = ModelParams::uncalibrated();
        assert_eq!(spall_velocity_factor(&c40, &power, 1200.0), 1.0);
        let power = ModelParams {
            spall_velocity_exponent: 2.0,
            ..power
        };
        assert!((spall_velocity_factor(&c40, &power, 1800.0) - 0.25).abs() < 1e-15);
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
        assert_eq!(law.eval(&shank, &s, Some(&tunnel)), [0.0; 4]);
        assert!(law.eval(&shank, &s, None)[1] > 100.0);
    }

    #[test]
    fn eval_matches_the_element_loop_bit_for_bit() {
        // Every free-surface mode, both stress laws, friction on and off, a half-space and a
        // slab, surface contact and tunnel contact, at the states of real trajectories with
        // pitch rates added: the lane-wise evaluation gives the same bits as the plain loop.
        let mut cases = 0;
        for nose in ["flat", "ogive", "hemispherical"] {
            let p =
                Projectile::new(&ProjectileSpec::paper(Nose::from_name(nose).unwrap())).unwrap();
            for (free_surface, law, contact) in [
                (
                    FreeSurface::Spall,
                    StressLaw::Forrestal,
                    ShankContact::Surface,
                ),
                (
                    FreeSurface::Spall,
                    StressLaw::Forrestal,
                    ShankContact::Tunnel,
                ),
                (FreeSurface::Ramp, StressLaw::Lambda, ShankContact::Surface),
                (
                    FreeSurface::Reflection,
                    StressLaw::Forrestal,
                    ShankContact::Tunnel,
                ),
                (
                    FreeSurface::Cover,
                    StressLaw::Forrestal,
                    ShankContact::Surface,
                ),
                (
                    FreeSurface::None,
                    StressLaw::Forrestal,
                    ShankContact::Surface,
                ),
            ] {
                for deformation in [Deformation::Rigid, Deformation::Eroding] {
                    if deformation == Deformation::Eroding
                        && (law != StressLaw::Forrestal || contact == ShankContact::Tunnel)
                    {
                        continue;
                    }
                    let prm = ModelParams {
                        free_surface,
                        stress_law: law,
                        shank_contact: contact,
                        deformation,
                        ..ModelParams::default_calibrated()
                    };
                    for (thickness_m, friction) in [(None, 0.1), (Some(0.12), 0.0)] {
                        let target = Target {
                            thickness_m,
                            friction,
                            ..Target::c40()
                        };
                        let prep = Prepared::new(&p, &target, &prm).unwrap();
                        let mut rec = Vec::new();
                        prep.shot(900.0, 60.0, crate::model::Mode::Full, Some(&mut rec))
                            .unwrap();
                        let law = ForceLaw::new(&p, &prep.target, &prm, 60.0, 900.0);
                        let mut tunnel = prep.tunnel();
                        for (k, pt) in rec.iter().enumerate() {
                            let om = [0.0, 300.0, -2000.0][k % 3];
                            let s = [
                                pt.cg_x_m,
                                pt.cg_y_m,
                                pt.vx_m_s,
                                pt.vy_m_s,
                                pt.pitch_deg.to_radians(),
                                om,
                            ];
                            let t = if contact == ShankContact::Tunnel {
                                if k == 0 {
                                    tunnel.start(&s, 2.0 * p.length_m);
                                } else {
                                    tunnel.push(&s);
                                }
                                Some(&tunnel)
                            } else {
                                None
                            };
                            // An eroding body also shortened by 1.3 calibres (a ring cut
                            // across the tail).
                            let cuts: &[f64] = if deformation == Deformation::Eroding {
                                &[0.0, 0.013]
                            } else {
                                &[0.0]
                            };
                            for &cut in cuts {
                                let fast = law.eval_cut(&prep.surface, &s, t, cut);
                                let slow = law.eval_reference((&prep.surface, cut), &s, t);
                                let bits = |f: [f64; 4]| f.map(f64::to_bits);
                                assert_eq!(
                                    bits(fast),
                                    bits(slow),
                                    "{nose} {free_surface:?} {s:?} {cut}"
                                );
                                let generic = law.eval_generic((&prep.surface, cut), &s, t);
                                assert_eq!(bits(generic), bits(slow));
                                cases += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(cases > 1000, "{cases}");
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
        // nu = 0 at grazing incidence: 0/0 in the formula, +1 in the limit (no NaN).
        assert_eq!(p_wave_reflection(0.0, 0.0), 1.0);
        assert!((p_wave_reflection(1e-4, 0.0) - 1.0).abs() < 1e-6);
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
