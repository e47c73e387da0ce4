//! The tunnel cut by the nose, for `shank_contact = "tunnel"`: the path of the centre of the nose
//! shoulder (the widest nose section, radius d/2) recorded at accepted integrator steps, a
//! polyline closed by a live segment to the shoulder's current position. A shank element bears on
//! the target only by how far it lies outside the tube of radius d/2 around that path, with a
//! smooth ramp over `tunnel_ramp_calibres` so the integrator does not stall.
//!
//! Before impact the shoulder moves straight along the impact velocity, so the history starts
//! with that straight line (twice the body length long) behind the shoulder's impact position.
//! The tube is a first-order model of the cavity: a yawed nose cuts a slightly wider cavity and
//! the cavity wall relaxes elastically behind the nose; both are ignored.
//!
//! Nearest-point search is local: an element a distance b behind the shoulder (along the axis)
//! lies near the path point of arc length (current arc - b), found by bisection on the cumulative
//! arc length, then refined by walking to neighbouring segments while the distance falls.

/// The shoulder path of one shot and the tube around it.
#[derive(Debug, Clone, PartialEq)]
pub struct Tunnel {
    /// Axial position of the shoulder from the centre of mass, m (+ toward the nose).
    shoulder_xa_m: f64,
    /// Tube radius, m (the shank radius d/2).
    radius_m: f64,
    /// 1 / ramp length, 1/m.
    inv_ramp_m: f64,
    /// Recorded shoulder positions, m.
    px: Vec<f64>,
    py: Vec<f64>,
    /// Cumulative arc length at each recorded point, m.
    arc: Vec<f64>,
}

/// Squared distance from (qx, qy) to the segment (ax, ay)-(bx, by), m^2.
#[inline]
fn seg_dist2(qx: f64, qy: f64, ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    let (ux, uy) = (bx - ax, by - ay);
    let (wx, wy) = (qx - ax, qy - ay);
    let l2 = ux * ux + uy * uy;
    let t = if l2 > 0.0 {
        ((wx * ux + wy * uy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (dx, dy) = (wx - t * ux, wy - t * uy);
    dx * dx + dy * dy
}

/// The shoulder's position and arc length at one state (the end of the live segment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Head {
    /// Shoulder centre x, m.
    pub x_m: f64,
    /// Shoulder centre y, m.
    pub y_m: f64,
    /// Arc length of the path up to the shoulder, m.
    pub arc_m: f64,
}

impl Tunnel {
    /// An empty tunnel for a shoulder at `shoulder_xa_m` from the centre of mass, tube radius
    /// `radius_m` and contact ramp `ramp_m`; call [`Tunnel::start`] before use.
    pub fn new(shoulder_xa_m: f64, radius_m: f64, ramp_m: f64) -> Self {
        let cap = 512;
        Tunnel {
            shoulder_xa_m,
            radius_m,
            inv_ramp_m: 1.0 / ramp_m.max(1e-15),
            px: Vec::with_capacity(cap),
            py: Vec::with_capacity(cap),
            arc: Vec::with_capacity(cap),
        }
    }

    /// Axial position of the shoulder from the centre of mass, m.
    pub fn shoulder_xa_m(&self) -> f64 {
        self.shoulder_xa_m
    }

    /// Shoulder centre position for state [x, y, vx, vy, phi, omega], m.
    #[inline]
    pub fn shoulder(&self, s: &[f64]) -> (f64, f64) {
        let (sn, c) = s[4].sin_cos();
        (
            s[0] + self.shoulder_xa_m * c,
            s[1] + self.shoulder_xa_m * sn,
        )
    }

    /// Clears the history and lays the straight flight in air: `back_m` of path along the
    /// velocity of `s0` ending at the shoulder's position in `s0`.
    pub fn start(&mut self, s0: &[f64], back_m: f64) {
        self.px.clear();
        self.py.clear();
        self.arc.clear();
        let (x, y) = self.shoulder(s0);
        let v = s0[2].hypot(s0[3]);
        let (ux, uy) = if v > 0.0 {
            (s0[2] / v, s0[3] / v)
        } else {
            (s0[4].cos(), s0[4].sin())
        };
        self.px.push(x - back_m * ux);
        self.py.push(y - back_m * uy);
        self.arc.push(0.0);
        self.px.push(x);
        self.py.push(y);
        self.arc.push(back_m);
    }

    /// Appends the shoulder position of an accepted state (skipped when it moved less than
    /// 1e-9 m, so the polyline has no degenerate segments).
    pub fn push(&mut self, s: &[f64]) {
        let (x, y) = self.shoulder(s);
        let n = self.px.len();
        let l = (x - self.px[n - 1]).hypot(y - self.py[n - 1]);
        if l > 1e-9 {
            self.px.push(x);
            self.py.push(y);
            self.arc.push(self.arc[n - 1] + l);
        }
    }

    /// Number of recorded points.
    pub fn len(&self) -> usize {
        self.px.len()
    }

    /// True before [`Tunnel::start`].
    pub fn is_empty(&self) -> bool {
        self.px.is_empty()
    }

    /// The live end of the path for state `s`.
    #[inline]
    pub fn head(&self, s: &[f64]) -> Head {
        let (x, y) = self.shoulder(s);
        let n = self.px.len();
        let l = (x - self.px[n - 1]).hypot(y - self.py[n - 1]);
        Head {
            x_m: x,
            y_m: y,
            arc_m: self.arc[n - 1] + l,
        }
    }

    /// Number of segments, the live one included.
    #[inline]
    fn segments(&self) -> usize {
        self.px.len()
    }

    /// Squared distance from (qx, qy) to segment k (k = len - 1 is the live segment), m^2.
    #[inline]
    fn dist2(&self, k: usize, head: &Head, qx: f64, qy: f64) -> f64 {
        let (bx, by) = if k + 1 < self.px.len() {
            (self.px[k + 1], self.py[k + 1])
        } else {
            (head.x_m, head.y_m)
        };
        seg_dist2(qx, qy, self.px[k], self.py[k], bx, by)
    }

    /// Index of the segment nearest to (qx, qy), searched from the segment holding arc length
    /// `arc_m` and walking while the distance falls.
    pub fn nearest_segment(&self, head: &Head, arc_m: f64, qx: f64, qy: f64) -> usize {
        let n = self.segments();
        let mut k = self.arc.partition_point(|&a| a <= arc_m).saturating_sub(1);
        k = k.min(n - 1);
        let mut best = self.dist2(k, head, qx, qy);
        while k + 1 < n {
            let d = self.dist2(k + 1, head, qx, qy);
            if d < best {
                best = d;
                k += 1;
            } else {
                break;
            }
        }
        while k > 0 {
            let d = self.dist2(k - 1, head, qx, qy);
            if d < best {
                best = d;
                k -= 1;
            } else {
                break;
            }
        }
        k
    }

    /// How far the point (qx, qy, z) lies outside the tube, m (negative inside), measured to the
    /// segments k-1, k, k+1 around a segment `k` found by [`Tunnel::nearest_segment`].
    #[inline]
    pub fn outside_m(&self, head: &Head, k: usize, qx: f64, qy: f64, z: f64) -> f64 {
        let n = self.segments();
        let lo = k.saturating_sub(1);
        let hi = (k + 1).min(n - 1);
        let mut d2 = f64::INFINITY;
        for j in lo..=hi {
            d2 = d2.min(self.dist2(j, head, qx, qy));
        }
        (d2 + z * z).sqrt() - self.radius_m
    }

    /// Contact factor for a shank element `outside_m` outside the tube: 0 inside, rising smoothly
    /// to 1 over the ramp length.
    #[inline]
    pub fn contact_factor(&self, outside_m: f64) -> f64 {
        super::smooth::smoothstep(outside_m * self.inv_ramp_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tunnel whose shoulder (at the centre of mass, shoulder_xa 0) followed a circle of radius
    /// `r_m` about the origin, from angle pi (at (-r, 0)) to pi/2 in `n` accepted steps.
    fn circular(r_m: f64, n: usize) -> (Tunnel, [f64; 6]) {
        let mut t = Tunnel::new(0.0, 0.005, 0.0005);
        let at = |th: f64| -> [f64; 6] {
            let (s, c) = th.sin_cos();
            // Moving clockwise: velocity (sin th, -cos th) * v.
            [
                r_m * c,
                r_m * s,
                100.0 * s,
                -100.0 * c,
                th - std::f64::consts::FRAC_PI_2,
                0.0,
            ]
        };
        let th0 = std::f64::consts::PI;
        t.start(&at(th0), 0.2);
        let mut last = at(th0);
        for i in 1..=n {
            let th = th0 - (std::f64::consts::FRAC_PI_2) * i as f64 / n as f64;
            last = at(th);
            t.push(&last);
        }
        (t, last)
    }

    #[test]
    fn distance_to_a_curved_path_is_the_radial_offset() {
        let r = 1.0;
        let (t, last) = circular(r, 2000);
        let head = t.head(&last);
        assert!((head.arc_m - (0.2 + r * std::f64::consts::FRAC_PI_2)).abs() < 1e-6);
        // A point 7 mm outside the circle at 135 deg (arc 0.2 + r pi/4 from the start) and 3 mm
        // out of plane: distance sqrt(7^2 + 3^2) mm to the path, so 2.616 mm outside the tube.
        let th = 0.75 * std::f64::consts::PI;
        let (qx, qy) = ((r + 0.007) * th.cos(), (r + 0.007) * th.sin());
        // Start the search 30 mm off along the arc: the local walk must still find it.
        let k = t.nearest_segment(&head, 0.2 + r * std::f64::consts::FRAC_PI_4 - 0.03, qx, qy);
        let out = t.outside_m(&head, k, qx, qy, 0.003);
        let expect = (0.007f64.hypot(0.003)) - 0.005;
        assert!((out - expect).abs() < 1e-6, "{out} vs {expect}");
        // Inside the tube on the inner side.
        let (qx, qy) = ((r - 0.002) * th.cos(), (r - 0.002) * th.sin());
        let k = t.nearest_segment(&head, 0.2 + r * std::f64::consts::FRAC_PI_4, qx, qy);
        assert!((t.outside_m(&head, k, qx, qy, 0.0) + 0.003).abs() < 1e-6);
        assert_eq!(t.contact_factor(-0.003), 0.0);
        assert_eq!(t.contact_factor(0.001), 1.0);
    }

    #[test]
    fn straight_flight_in_air_lies_behind_the_impact_point() {
        let mut t = Tunnel::new(0.05, 0.005, 0.0005);
        let s0 = [0.0, 0.0, 600.0, -800.0, -0.9273, 0.0];
        t.start(&s0, 0.3);
        assert_eq!(t.len(), 2);
        let head = t.head(&s0);
        assert!((head.arc_m - 0.3).abs() < 1e-12);
        // A point 0.1 m back along the velocity line from the shoulder, 5 mm to the side: on the
        // tube wall.
        let (sx, sy) = t.shoulder(&s0);
        let (qx, qy) = (sx - 0.06 + 0.004, sy + 0.08 + 0.003);
        let k = t.nearest_segment(&head, 0.2, qx, qy);
        assert!(t.outside_m(&head, k, qx, qy, 0.0).abs() < 1e-12);
        // A repeated state adds no degenerate point.
        t.push(&s0);
        assert_eq!(t.len(), 2);
    }

    #[test]
    fn normal_shot_inside_its_own_tunnel_matches_surface_contact() {
        // At normal incidence without yaw the shank follows the nose straight down its tunnel:
        // tunnel contact must leave the depth as it is (the shank has v_n = 0 under either law),
        // and the nose, which cuts the tunnel, must stay loaded (inside the tube it would not be).
        use crate::model::geometry::{Nose, Projectile, ProjectileSpec};
        use crate::model::params::{FreeSurface, ModelParams, ShankContact};
        use crate::model::target::Target;
        use crate::model::trajectory::{Mode, Prepared};
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Ogive { crh: 3.0 })).unwrap();
        let depth = |contact: ShankContact| {
            let prm = ModelParams {
                free_surface: FreeSurface::Ramp,
                shank_contact: contact,
                ..ModelParams::uncalibrated()
            };
            let prep = Prepared::new(&p, &Target::c40(), &prm).unwrap();
            prep.shot(800.0, 0.0, Mode::Full, None).unwrap().tip_depth_m
        };
        let (a, b) = (depth(ShankContact::Surface), depth(ShankContact::Tunnel));
        assert!((a / b - 1.0).abs() < 1e-3, "surface {a} m, tunnel {b} m");
    }
}
