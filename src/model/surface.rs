//! Surface element tables of a projectile, built once: area, outward normal and position of each
//! element in the body frame, grouped in rings (one meridian segment, all azimuths) so the force
//! loop can skip a whole ring that is out of the target; a ring also carries what all its elements
//! share (axial normal, area, static factor). Only the half surface on one side of the
//! plane of fire is stored; areas are doubled (the plane of fire is a plane of symmetry).
//! An eroded body ([`Surface::ring_cut`]) is the same table moved aft by the eroded length, its
//! rearmost shank rings cut at the tail.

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
    /// Axial position of the tail from the centre of mass, m (negative).
    pub tail_xa: f64,
    /// Half the axial length of a shank ring's segment, m.
    pub shank_half_m: f64,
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
            tail_xa: p.cg_from_tip_m - p.length_m,
            shank_half_m: 0.5 * (p.length_m - h) / n_shank as f64,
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

    /// Axial position and area factor of a ring of the body shortened by `cut_m` of shank
    /// (src/model/geometry.rs, `Shortening`), or None when the ring is gone. The body left is the
    /// same nose on a shorter shank from the same tail, which in the body frame is every ring
    /// moved aft by `cut_m` with the shank cut at the tail: a ring wholly behind the tail is
    /// gone, one across it keeps the part ahead of the tail (area factor: that part's fraction
    /// of its segment; position: that part's middle). With `cut_m` = 0 every ring is as built,
    /// bit for bit.
    #[inline(always)]
    pub fn ring_cut(&self, ring: &Ring, cut_m: f64) -> Option<(f64, f64)> {
        if cut_m == 0.0 {
            return Some((ring.xa, 1.0));
        }
        let xa = ring.xa - cut_m;
        if ring.nose || xa - self.shank_half_m >= self.tail_xa {
            return Some((xa, 1.0));
        }
        let front = xa + self.shank_half_m;
        if front <= self.tail_xa {
            return None;
        }
        Some((
            0.5 * (front + self.tail_xa),
            (front - self.tail_xa) / (2.0 * self.shank_half_m),
        ))
    }

    /// Lowest y of any element (or ring edge) for a body at height `y` and pitch `phi`,
    /// shortened by `cut_m` of shank (0 for the whole body).
    pub fn lowest_y(&self, y: f64, phi: f64, cut_m: f64) -> f64 {
        let (s, c) = phi.sin_cos();
        let mut lo = f64::INFINITY;
        for ring in &self.rings {
            if let Some((xa, _)) = self.ring_cut(ring, cut_m) {
                lo = lo.min(y + xa * s - ring.r * c.abs());
            }
        }
        lo
    }

    /// Highest y of any ring edge for a body at height `y` and pitch `phi`, shortened by
    /// `cut_m` of shank (0 for the whole body).
    pub fn highest_y(&self, y: f64, phi: f64, cut_m: f64) -> f64 {
        let (s, c) = phi.sin_cos();
        let mut hi = f64::NEG_INFINITY;
        for ring in &self.rings {
            if let Some((xa, _)) = self.ring_cut(ring, cut_m) {
                hi = hi.max(y + xa * s + ring.r * c.abs());
            }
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

    #[test]
    fn a_cut_moves_the_rings_aft_and_cuts_the_tail() {
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Flat)).unwrap();
        let s = Surface::build(&p, 24, 32, 8, 1.0);
        let seg = 2.0 * s.shank_half_m;
        // Half a segment cut: every ring half a segment aft, the last shank ring half gone
        // (its remaining half's middle a quarter segment ahead of the tail).
        let cut = 0.5 * seg;
        let last = s.rings.last().unwrap();
        let (xa, w) = s.ring_cut(last, cut).unwrap();
        assert!((w - 0.5).abs() < 1e-9, "{w}");
        assert!((xa - (s.tail_xa + 0.25 * seg)).abs() < 1e-12);
        let first = &s.rings[0];
        assert_eq!(s.ring_cut(first, cut), Some((first.xa - cut, 1.0)));
        assert_eq!(s.ring_cut(first, 0.0), Some((first.xa, 1.0)));
        // Two segments cut: the last two rings are gone; the wetted area left is the shank's
        // area over the length left (the flat face is not cut).
        let cut = 2.0 * seg;
        let gone = s
            .rings
            .iter()
            .filter(|r| s.ring_cut(r, cut).is_none())
            .count();
        assert_eq!(gone, 2);
        let shank_area: f64 = s
            .rings
            .iter()
            .filter(|r| !r.nose)
            .filter_map(|r| {
                s.ring_cut(r, cut)
                    .map(|(_, w)| w * r.area * (r.end - r.start) as f64)
            })
            .sum();
        let want = 2.0 * PI * 0.005 * (p.length_m - cut);
        assert!(
            (shank_area / want - 1.0).abs() < 1e-9,
            "{shank_area} vs {want}"
        );
        // The tip moved aft with the cut: the lowest point of a level body is unchanged, that of
        // a pitched one rises by the cut times the pitch's sine.
        let phi = -0.3_f64;
        let d = s.lowest_y(0.0, phi, cut) - s.lowest_y(0.0, phi, 0.0);
        assert!((d - cut * 0.3_f64.sin()).abs() < 1e-12, "{d}");
    }
}
