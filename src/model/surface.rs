//! Surface element tables of a projectile, built once: area, outward normal and position of each
//! element in the body frame, grouped in rings (one meridian segment, all azimuths) so the force
//! loop can skip a whole ring that is out of the target; a ring also carries what all its elements
//! share (axial normal, area, static factor). Only the half surface on one side of the
//! plane of fire is stored; areas are doubled (the plane of fire is a plane of symmetry).

use super::geometry::Projectile;
use std::f64::consts::PI;

/// One ring of elements: a meridian segment swept over the half circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ring {
    /// Axial position of the ring's midpoint from the centre of mass, m (+ toward the nose).
    pub xa: f64,
    /// Radius of the ring's midpoint, m.
    pub r: f64,
    /// First element index.
    pub start: usize,
    /// One past the last element index.
    pub end: usize,
    /// True for nose rings.
    pub nose: bool,
    /// Axial component of the outward normal, the same on every element of the ring.
    pub na: f64,
    /// Area of each element of the ring (doubled for the mirror half), m^2.
    pub area: f64,
    /// Factor on the static strength of every element of the ring.
    pub static_factor: f64,
}

/// Structure-of-arrays element table in the body frame (axial a, in-plane transverse t,
/// out-of-plane z).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Surface {
    /// Axial position from the centre of mass, m.
    pub xa: Vec<f64>,
    /// In-plane transverse position, m.
    pub xt: Vec<f64>,
    /// Out-of-plane position (>= 0 on the stored half), m.
    pub xz: Vec<f64>,
    /// Axial component of the outward normal.
    pub na: Vec<f64>,
    /// In-plane transverse component of the outward normal.
    pub nt: Vec<f64>,
    /// Out-of-plane component of the outward normal (enters only the friction direction's norm).
    pub nz: Vec<f64>,
    /// Element area (doubled for the mirror half), m^2.
    pub area: Vec<f64>,
    /// Factor on the static strength (nose 1, shank `shank_static_factor`).
    pub static_factor: Vec<f64>,
    /// Rings.
    pub rings: Vec<Ring>,
    /// Axial position of the tip from the centre of mass, m.
    pub tip_xa: f64,
}

impl Surface {
    /// Builds the table: `n_nose` meridian segments on the nose, `n_shank` on the shank,
    /// `n_theta_half` azimuthal segments on the half circle.
    pub fn build(
        p: &Projectile,
        n_nose: usize,
        n_shank: usize,
        n_theta_half: usize,
        shank_static_factor: f64,
    ) -> Surface {
        let a = p.diameter_m / 2.0;
        let mut meridian = p.nose.meridian(a, n_nose);
        let n_shank = n_shank.max(1);
        let h = p.nose_length_m;
        for i in 1..=n_shank {
            let s = h + (p.length_m - h) * i as f64 / n_shank as f64;
            meridian.push((s, a));
        }
        let mut out = Surface {
            tip_xa: p.cg_from_tip_m,
            ..Surface::default()
        };
        let nt_half = n_theta_half.max(1);
        let dth = PI / nt_half as f64;
        for w in meridian.windows(2) {
            let ((s0, r0), (s1, r1)) = (w[0], w[1]);
            let ds = s1 - s0;
            let dr = r1 - r0;
            let dl = ds.hypot(dr);
            if dl <= 0.0 {
                continue;
            }
            let sm = 0.5 * (s0 + s1);
            let rm = 0.5 * (r0 + r1);
            // Outward normal: axial component dr/dl (forward), radial ds/dl.
            let n_ax = dr / dl;
            let n_rad = ds / dl;
            let is_nose = if h > 0.0 {
                sm <= h * (1.0 + 1e-12)
            } else {
                ds == 0.0
            };
            let start = out.xa.len();
            // Area of the segment's full-circle band is 2 pi rm dl; each of the 2 nt_half
            // azimuthal cells gets dth rm dl, doubled for the mirror half.
            let area = 2.0 * dth * rm * dl;
            let static_factor = if is_nose { 1.0 } else { shank_static_factor };
            for j in 0..nt_half {
                let th = (j as f64 + 0.5) * dth;
                let (st, ct) = th.sin_cos();
                out.xa.push(p.cg_from_tip_m - sm);
                out.xt.push(rm * ct);
                out.xz.push(rm * st);
                out.na.push(n_ax);
                out.nt.push(n_rad * ct);
                out.nz.push(n_rad * st);
                out.area.push(area);
                out.static_factor.push(static_factor);
            }
            out.rings.push(Ring {
                xa: p.cg_from_tip_m - sm,
                r: r0.max(r1),
                start,
                end: out.xa.len(),
                nose: is_nose,
                na: n_ax,
                area,
                static_factor,
            });
        }
        out
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.xa.len()
    }

    /// True if there are no elements.
    pub fn is_empty(&self) -> bool {
        self.xa.is_empty()
    }

    /// Nose factor N* by quadrature over the nose elements: the axial dynamic force on a nose
    /// moving axially at unit speed through unit density, over the shank area,
    /// N* = sum(n_a^3 dA) / (pi a^2).
    pub fn nstar(&self, diameter_m: f64) -> f64 {
        let a = diameter_m / 2.0;
        let mut sum = 0.0;
        for ring in self.rings.iter().filter(|r| r.nose) {
            for i in ring.start..ring.end {
                sum += self.na[i].powi(3) * self.area[i];
            }
        }
        sum / (PI * a * a)
    }

    /// Lowest y of any element (or ring edge) for a body at height `y` and pitch `phi`.
    pub fn lowest_y(&self, y: f64, phi: f64) -> f64 {
        let (s, c) = phi.sin_cos();
        let mut lo = f64::INFINITY;
        for ring in &self.rings {
            let yc = y + ring.xa * s;
            lo = lo.min(yc - ring.r * c.abs());
        }
        lo
    }

    /// Highest y of any ring edge for a body at height `y` and pitch `phi`.
    pub fn highest_y(&self, y: f64, phi: f64) -> f64 {
        let (s, c) = phi.sin_cos();
        let mut hi = f64::NEG_INFINITY;
        for ring in &self.rings {
            let yc = y + ring.xa * s;
            hi = hi.max(yc + ring.r * c.abs());
        }
        hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::{Nose, ProjectileSpec};

    #[test]
    fn static_nose_area_projects_to_the_shank_section() {
        // int n_a dA over any nose = pi a^2 exactly for a polyline meridian.
        for nose in [
            Nose::Flat,
            Nose::Hemispherical,
            Nose::Ogive { crh: 3.0 },
            Nose::Conical {
                length_calibres: 1.5,
            },
        ] {
            let p = Projectile::new(&ProjectileSpec::paper(nose)).unwrap();
            let s = Surface::build(&p, 24, 24, 8, 1.0);
            let mut sum = 0.0;
            for r in s.rings.iter().filter(|r| r.nose) {
                for i in r.start..r.end {
                    sum += s.na[i] * s.area[i];
                }
            }
            let a = 0.005;
            assert!((sum / (PI * a * a) - 1.0).abs() < 1e-12, "{nose:?}");
        }
    }
}
