//! One shot: initial state from velocity, obliquity and yaw; planar rigid-body motion under the
//! force law, integrated by Dormand-Prince with event detection; the outcome by a stated rule.
//!
//! Outcome rule: a shot is a ricochet when the centre of mass's velocity normal to the target
//! reverses (v_y turns positive) before the deepest body point has passed the decision depth
//! (default: the projectile's length below the free-surface layer). Otherwise it penetrates: it is an embedment when the speed
//! falls below `v_stop_m_s`, a perforation when the whole body leaves the rear face of a slab.
//! After a ricochet decision the flight is followed until the whole body is above the surface,
//! to report the exit velocity and angle.
//!
//! Split as argmin splits a solver from its executor: [`Flight`] holds what the events need and
//! judges one accepted step ([`Flight::after_step`]) and the caps before the next
//! ([`Flight::before_step`]); [`Prepared::shot`] is the driver that steps the integrator, tells
//! the observers (the tunnel's shoulder path, the trajectory recorder) and stops on an
//! [`Ending`]; the validity checks run once on the ending ([`Prepared::finish`]).
//!
//! The state's position and velocity are those of the body's original centre of mass, a point
//! fixed in the body. An eroding body (`deformation = "eroding"`) is shortened as its mass goes
//! (src/model/geometry.rs, `Shortening`): its centre of mass moves aft of that point and its
//! inertia falls, and the equations of motion are those of a rigid body about a point that is
//! not its centre of mass ([`eroded_derivative`]). The outcome rule and the exit velocity use the
//! velocity of the body's current centre of mass.

use super::force::ForceLaw;
use super::geometry::Shortening;
use super::integrate::{DormandPrince, State, Step};
use super::params::ShankContact;
use super::shot::wrap_deg;
use super::surface::Surface;
use super::validity;
use super::ModelError;

pub use super::prepared::Prepared;
pub use super::shot::{Mode, Outcome, Shot, TrajectoryPoint};

/// How a shot ended: the outcome, where and when, and what the record must add to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Ending {
    /// Outcome.
    pub outcome: Outcome,
    /// Time of the ending, s.
    pub t_s: f64,
    /// State at the ending.
    pub state: State,
    /// Greatest depth of any body point, m.
    pub depth_m: f64,
    /// Greatest depth of the nose tip, m.
    pub tip_depth_m: f64,
    /// A warning the ending adds after the validity warnings.
    pub note: Option<String>,
    /// A ricochet that came to rest inside the target: no exit velocity or angle.
    pub at_rest: bool,
}

/// What the events of one shot need between steps: depths reached, entry, the decision.
#[derive(Debug, Clone)]
pub struct Flight<'a> {
    surf: &'a Surface,
    shortening: &'a Shortening,
    mode: Mode,
    decision_depth_m: f64,
    diameter_m: f64,
    thickness_m: Option<f64>,
    v_stop_m_s: f64,
    t_max_s: f64,
    max_steps: usize,
    depth_m: f64,
    tip_depth_m: f64,
    entered: bool,
    decided: Option<Outcome>,
    impact_speed_m_s: f64,
    rest_speed_m_s: f64,
}

/// Fraction of the impact speed below which a body still inside the target and undecided at the
/// time cap is a penetration ([`Flight::before_step`]).
pub const UNDECIDED_SPEED_FRACTION: f64 = 0.1;

impl<'a> Flight<'a> {
    /// A flight not yet in the target.
    pub fn new(
        prep: &'a Prepared,
        mode: Mode,
        decision_depth_m: f64,
        impact_speed_m_s: f64,
    ) -> Self {
        let prm = &prep.params;
        Flight {
            surf: &prep.surface,
            shortening: &prep.shortening,
            mode,
            decision_depth_m,
            diameter_m: prep.projectile.diameter_m,
            thickness_m: prep.target.thickness_m,
            v_stop_m_s: prm.v_stop_m_s,
            t_max_s: prm.t_max_s,
            max_steps: prm.max_steps,
            depth_m: 0.0,
            tip_depth_m: 0.0,
            entered: false,
            decided: None,
            impact_speed_m_s,
            rest_speed_m_s: prm.rest_speed_fraction * impact_speed_m_s,
        }
    }

    /// Length of shank eroded at state `q`, m (0 for a body that lost nothing).
    fn cut_m(&self, q: &State) -> f64 {
        self.shortening.eroded_length_m(q[6])
    }

    /// Velocity normal to the target (v_y) of the current centre of mass at state `q`.
    fn cg_vy(&self, q: &State) -> f64 {
        cg_velocity(q, self.shortening)[1]
    }

    fn ending(&self, outcome: Outcome, t_s: f64, state: State) -> Ending {
        Ending {
            outcome,
            t_s,
            state,
            depth_m: self.depth_m,
            tip_depth_m: self.tip_depth_m,
            note: None,
            at_rest: false,
        }
    }

    /// The caps, checked before each step: an ending (grazing, or the time cap after a
    /// decision), an error (step or time cap without a decision), or None to go on.
    pub fn before_step(&self, dp: &DormandPrince) -> Result<Option<Ending>, ModelError> {
        // The whole time cap gone with nothing decided and the body never a calibre deep: it
        // has grazed the surface (an obliquity a hair under 90 deg) and moves on along it.
        if dp.t >= self.t_max_s && self.decided.is_none() && self.depth_m < self.diameter_m {
            let mut e = self.ending(Outcome::Ricochet, dp.t, dp.y);
            e.note = Some(format!(
                "the body grazed the surface: after {:.3e} s it was never more than {:.2} mm \
                 deep and still moving along it; counted as a ricochet",
                dp.t,
                self.depth_m * 1e3
            ));
            return Ok(Some(e));
        }
        if dp.accepted >= self.max_steps {
            return Err(ModelError::StepLimit(format!(
                "{} steps at t = {:.3e} s without a decision (max_steps in the parameter set)",
                dp.accepted, dp.t
            )));
        }
        if let (true, Some(outcome)) = (dp.t >= self.t_max_s, self.decided) {
            let s = dp.y;
            let mut e = self.ending(outcome, dp.t, s);
            e.note = Some(format!(
                "still moving at {:.1} m/s inside the target when the time cap t_max_s = {} s \
                 was reached; the outcome ({}) had been decided",
                s[2].hypot(s[3]),
                self.t_max_s,
                outcome.as_str()
            ));
            return Ok(Some(e));
        }
        let [vx, vy] = cg_velocity(&dp.y, self.shortening);
        let speed = vx.hypot(vy);
        if dp.t >= self.t_max_s && speed < UNDECIDED_SPEED_FRACTION * self.impact_speed_m_s {
            // Inside the target (more than a calibre deep), never turned back, and 99 % of the
            // impact energy gone: by the outcome rule a penetration. (Seen with an eroded body
            // moving tail first through a strengthless layer: the model has no base face to
            // stop it.)
            let mut e = self.ending(Outcome::Embed, dp.t, dp.y);
            e.note = Some(format!(
                "still moving at {speed:.1} m/s inside the target ({:.1} mm deep) when the time \
                 cap t_max_s = {} s was reached, never having turned back: counted as a \
                 penetration",
                self.depth_m * 1e3,
                self.t_max_s
            ));
            return Ok(Some(e));
        }
        if dp.t >= self.t_max_s {
            return Err(ModelError::StepLimit(format!(
                "simulated time reached t_max_s = {} s without a decision",
                self.t_max_s
            )));
        }
        Ok(None)
    }

    /// Judges one accepted step: depths, entry, the ricochet or penetration decision, exit
    /// through either face and rest. Some(ending) stops the shot.
    pub fn after_step(&mut self, step: &Step) -> Option<Ending> {
        let surf = self.surf;
        let s = step.y1;
        let cut = self.cut_m(&s);
        let low = surf.lowest_y(s[1], s[4], cut);
        self.depth_m = self.depth_m.max(-low);
        self.tip_depth_m = self
            .tip_depth_m
            .max(-(s[1] + (surf.tip_xa - cut) * s[4].sin()));
        if low < 0.0 {
            self.entered = true;
        }
        // Ricochet decision: v_y reverses at shallow depth, with the body still moving (faster
        // than the set's `rest_speed_fraction` of its impact speed).
        let vy1 = self.cg_vy(&s);
        if self.decided.is_none() && self.cg_vy(&step.y0) <= 0.0 && vy1 > 0.0 && self.entered {
            let tr = step.locate(|q| self.cg_vy(q));
            let q = step.interpolate(tr);
            let [vx_r, vy_r] = cg_velocity(&q, self.shortening);
            let moving = vx_r.hypot(vy_r) >= self.rest_speed_m_s;
            if self.depth_m < self.decision_depth_m && moving {
                self.decided = Some(Outcome::Ricochet);
                if self.mode == Mode::Decide {
                    return Some(self.ending(Outcome::Ricochet, tr, q));
                }
            }
        }
        if self.decided.is_none() && self.depth_m >= self.decision_depth_m {
            self.decided = Some(Outcome::Embed);
            if self.mode == Mode::Decide {
                return Some(self.ending(Outcome::Embed, step.t1, s));
            }
        }
        // Whole body above the surface, moving outward: it has left the target.
        if self.entered && vy1 > 0.0 && low > 0.0 {
            let t_exit = step.locate(|q| surf.lowest_y(q[1], q[4], self.cut_m(q)));
            let q = step.interpolate(t_exit);
            let mut e = self.ending(Outcome::Ricochet, t_exit, q);
            if self.decided != Some(Outcome::Ricochet) {
                e.note = Some(format!(
                    "the body turned back only after passing the decision depth ({:.1} mm) and \
                     then left the target: the critical-angle search counts this as penetration",
                    self.decision_depth_m * 1e3
                ));
            }
            return Some(e);
        }
        if let Some(t) = self.thickness_m {
            if surf.highest_y(s[1], s[4], cut) < -t && vy1 < 0.0 {
                // Through the slab: the depth of penetration is its thickness (the body's
                // deepest point, now past the rear face, is no depth in the target).
                let mut e = self.ending(Outcome::Perforate, step.t1, s);
                e.depth_m = e.depth_m.min(t);
                e.tip_depth_m = e.tip_depth_m.min(t);
                return Some(e);
            }
        }
        let [vx1, _] = cg_velocity(&s, self.shortening);
        if vx1.hypot(vy1) < self.v_stop_m_s {
            let ricochet = self.decided == Some(Outcome::Ricochet);
            let outcome = if ricochet {
                Outcome::Ricochet
            } else {
                Outcome::Embed
            };
            let mut e = self.ending(outcome, step.t1, s);
            if ricochet {
                // It turned back out (the ricochet rule) but never left: no exit to report.
                e.at_rest = true;
                e.note = Some(
                    "ricochet decided (the normal velocity reversed at shallow depth) but the \
                     body came to rest before leaving the target: no exit velocity or angle"
                        .into(),
                );
            }
            return Some(e);
        }
        None
    }
}

/// Told of every accepted state of a shot (after the initial one when recording).
pub trait Observer {
    /// The state `s` and its derivative `f` at time `t_s`.
    fn observe(&mut self, t_s: f64, s: &State, f: &State);
}

/// Records trajectory points.
pub struct Recorder<'a> {
    points: &'a mut Vec<TrajectoryPoint>,
    tip_xa_m: f64,
    mass_kg: f64,
    inertia_kg_m2: f64,
    shortening: &'a Shortening,
}

impl Observer for Recorder<'_> {
    fn observe(&mut self, t_s: f64, s: &State, f: &State) {
        if s[6] == 1.0 {
            let speed = s[2].hypot(s[3]);
            let tip = self.tip_xa_m;
            self.points.push(TrajectoryPoint {
                t_s,
                tip_x_m: s[0] + tip * s[4].cos(),
                tip_y_m: s[1] + tip * s[4].sin(),
                cg_x_m: s[0],
                cg_y_m: s[1],
                vx_m_s: s[2],
                vy_m_s: s[3],
                speed_m_s: speed,
                pitch_deg: s[4].to_degrees(),
                yaw_deg: wrap_deg((s[4] - s[3].atan2(s[2])).to_degrees()),
                force_x_n: f[2] * self.mass_kg,
                force_y_n: f[3] * self.mass_kg,
                moment_n_m: f[5] * self.inertia_kg_m2,
            });
            return;
        }
        // An eroded body: the current centre of mass and tip, the centre of mass's velocity,
        // and the force and moment (about the current centre of mass) from its acceleration.
        let cut = self.shortening.eroded_length_m(s[6]);
        let body = self.shortening.at(cut);
        let (sn, cs) = s[4].sin_cos();
        let (rx, ry) = (
            body.cg_ahead_of_original_m * cs,
            body.cg_ahead_of_original_m * sn,
        );
        let [vx, vy] = cg_velocity(s, self.shortening);
        let om2 = s[5] * s[5];
        let (ax, ay) = (f[2] - f[5] * ry - om2 * rx, f[3] + f[5] * rx - om2 * ry);
        let mass = self.mass_kg * s[6];
        let tip = self.tip_xa_m - cut;
        self.points.push(TrajectoryPoint {
            t_s,
            tip_x_m: s[0] + tip * cs,
            tip_y_m: s[1] + tip * sn,
            cg_x_m: s[0] + rx,
            cg_y_m: s[1] + ry,
            vx_m_s: vx,
            vy_m_s: vy,
            speed_m_s: vx.hypot(vy),
            pitch_deg: s[4].to_degrees(),
            yaw_deg: wrap_deg((s[4] - vy.atan2(vx)).to_degrees()),
            force_x_n: ax * mass,
            force_y_n: ay * mass,
            moment_n_m: f[5] * body.transverse_inertia_kg_m2,
        });
    }
}

/// Velocity (v_x, v_y) of the current centre of mass of the body at state `s`, whose position
/// and velocity are those of the original centre of mass: v_O + omega x r_OC, with r_OC = c
/// (cos phi, sin phi) and c the centre of mass's shift ahead along the axis. The state's own
/// velocity, bit for bit, for a body that lost nothing.
pub fn cg_velocity(s: &State, shortening: &Shortening) -> [f64; 2] {
    if s[6] == 1.0 {
        return [s[2], s[3]];
    }
    let c = shortening
        .at(shortening.eroded_length_m(s[6]))
        .cg_ahead_of_original_m;
    let (sn, cs) = s[4].sin_cos();
    [s[2] - s[5] * c * sn, s[3] + s[5] * c * cs]
}

/// The state derivative of an eroded body with mass `mass_kg` left (the shortened body's mass
/// properties `body`), given the force `f` = [Fx, Fy, M_O, dm/dt] of the force law about the
/// state's reference point O (the original centre of mass) and the original mass `mass0_kg`.
///
/// Derivation: the material left at an instant is a rigid body whose eroded material leaves
/// with its own velocity (it carries its momentum away and exerts no thrust), so over the
/// instant it obeys the rigid-body laws with its current mass m', centre of mass C and inertia
/// I'_C: m' a_C = F and I'_C alpha = M_C, with M_C = M_O - r_OC x F. O and C are points of the
/// same rigid body, r_OC = c (cos phi, sin phi) fixed in it over the instant, so
/// a_O = a_C - alpha x r_OC + omega^2 r_OC; in the plane alpha x r = (-alpha r_y, alpha r_x).
/// With c = 0 and I'_C = I this is the rigid body's F / m, M / I.
pub fn eroded_derivative(
    s: &State,
    f: &[f64; 4],
    mass_kg: f64,
    mass0_kg: f64,
    body: &super::geometry::ShortenedBody,
) -> State {
    let (sn, cs) = s[4].sin_cos();
    let (rx, ry) = (
        body.cg_ahead_of_original_m * cs,
        body.cg_ahead_of_original_m * sn,
    );
    let m_c = f[2] - (rx * f[1] - ry * f[0]);
    let alpha = m_c / body.transverse_inertia_kg_m2;
    let om2 = s[5] * s[5];
    [
        s[2],
        s[3],
        f[0] / mass_kg + alpha * ry + om2 * rx,
        f[1] / mass_kg - alpha * rx + om2 * ry,
        s[5],
        alpha,
        f[3] / mass0_kg,
    ]
}

impl Prepared {
    /// Simulates one shot; `record` collects the trajectory when given.
    pub fn shot(
        &self,
        velocity_m_s: f64,
        obliquity_deg: f64,
        mode: Mode,
        record: Option<&mut Vec<TrajectoryPoint>>,
    ) -> Result<Shot, ModelError> {
        validity::check_shot_domain(velocity_m_s, obliquity_deg)?;
        let p = &self.projectile;
        let prm = &self.params;
        let surf = &self.surface;
        let law = ForceLaw::new(p, &self.target, prm, obliquity_deg, velocity_m_s);
        let (m, inertia) = (p.mass_kg, p.transverse_inertia_kg_m2);
        let d = p.diameter_m;
        let v0 = velocity_m_s;
        let beta = obliquity_deg.to_radians();
        let psi_v = -(std::f64::consts::FRAC_PI_2 - beta);
        let phi0 = psi_v + prm.yaw_deg.to_radians();
        let y0 = -surf.lowest_y(0.0, phi0, 0.0) + 1e-6 * d;
        let s0: State = [0.0, y0, v0 * psi_v.cos(), v0 * psi_v.sin(), phi0, 0.0, 1.0];
        let tunnel = (prm.shank_contact == ShankContact::Tunnel).then(|| {
            let mut t = self.tunnel();
            t.start(&s0, 2.0 * p.length_m);
            std::cell::RefCell::new(t)
        });
        let shortening = &self.shortening;
        let mut rhs = |s: &State| -> State {
            let guard = tunnel.as_ref().map(|t| t.borrow());
            if s[6] == 1.0 {
                // Nothing eroded (always so for a rigid body): the whole body.
                let f = law.eval(surf, s, guard.as_deref());
                return [
                    s[2],
                    s[3],
                    f[0] / m,
                    f[1] / m,
                    s[5],
                    f[2] / inertia,
                    f[3] / m,
                ];
            }
            // An eroded body: the shank shortened by the eroded length (see `eroded_derivative`).
            let cut = shortening.eroded_length_m(s[6]);
            let f = law.eval_cut(surf, s, guard.as_deref(), cut);
            eroded_derivative(s, &f, m * s[6], m, &shortening.at(cut))
        };
        // Absolute tolerances on the natural scales (calibre, impact speed, radian, V/d), so that
        // rtol alone sets the accuracy.
        let r = prm.rtol;
        let atol = [r * d, r * d, r * v0, r * v0, r, r * v0 / d, r];
        let h_max = prm.max_step_calibres * d / v0;
        let mut dp = DormandPrince::new(&mut rhs, 0.0, s0, 0.02 * d / v0, h_max, prm.rtol, atol);
        let mut flight = Flight::new(self, mode, self.decision_depth_m(obliquity_deg, v0), v0);
        let mut recorder = record.map(|points| Recorder {
            points,
            tip_xa_m: surf.tip_xa,
            mass_kg: m,
            inertia_kg_m2: inertia,
            shortening,
        });
        if let Some(rec) = recorder.as_mut() {
            rec.observe(0.0, &dp.y, &dp.f);
        }
        let ending = loop {
            if let Some(e) = flight.before_step(&dp)? {
                break e;
            }
            if prm.max_step_at_current_speed {
                // The step cap is `max_step_calibres` of travel at the current speed (never
                // below `v_stop_m_s`, where the shot ends): a body slowed to a tenth of its
                // impact speed may take steps ten times longer in time for the same path.
                dp.h_max = prm.max_step_calibres * d / dp.y[2].hypot(dp.y[3]).max(prm.v_stop_m_s);
                dp.h = dp.h.min(dp.h_max);
            }
            let step: Step = dp.step(&mut rhs)?;
            if let Some(t) = &tunnel {
                t.borrow_mut().push(&step.y1);
            }
            if let Some(rec) = recorder.as_mut() {
                rec.observe(step.t1, &step.y1, &step.f1);
            }
            if let Some(e) = flight.after_step(&step) {
                break e;
            }
        };
        Ok(self.finish(&ending, &dp, velocity_m_s, obliquity_deg))
    }

    /// The shot record of an ending, with the validity warnings, then the ending's own note.
    pub fn finish(
        &self,
        e: &Ending,
        dp: &DormandPrince,
        velocity_m_s: f64,
        obliquity_deg: f64,
    ) -> Shot {
        let s = &e.state;
        let [vx, vy] = cg_velocity(s, &self.shortening);
        let speed = vx.hypot(vy);
        let (exit_v, exit_a) = match e.outcome {
            Outcome::Embed => (0.0, None),
            Outcome::Ricochet => (speed, Some(vy.atan2(vx.abs()).to_degrees())),
            Outcome::Perforate => (speed, Some((-vy).atan2(vx.abs()).to_degrees())),
        };
        let mut shot = Shot {
            outcome: e.outcome,
            depth_m: e.depth_m,
            tip_depth_m: e.tip_depth_m,
            exit_velocity_m_s: exit_v,
            exit_angle_deg: exit_a,
            final_yaw_deg: wrap_deg((s[4] - vy.atan2(vx)).to_degrees()),
            final_pitch_deg: s[4].to_degrees(),
            duration_s: e.t_s,
            eroded_mass_kg: self.projectile.mass_kg * (1.0 - s[6]),
            steps: dp.accepted,
            evaluations: dp.evaluations,
            warnings: Vec::new(),
        };
        shot.warnings = validity::warnings(self, velocity_m_s, obliquity_deg, &shot);
        if e.at_rest {
            shot.exit_velocity_m_s = 0.0;
            shot.exit_angle_deg = None;
        }
        shot.warnings.extend(e.note.clone());
        shot
    }
}

#[cfg(test)]
mod tests {
    use crate::model::geometry::{Nose, Projectile, ProjectileSpec};
    use crate::model::{Mode, ModelParams, Prepared, Target};

    /// Issue 12's joint set (eroding nose, strengthless layer by tan(obliquity)).
    fn joint() -> ModelParams {
        ModelParams::from_toml(
            include_str!("../../params/joint-eroding-tangent.toml"),
            "params/joint-eroding-tangent.toml",
        )
        .expect("the joint set loads")
    }

    /// The paper's body in aluminium with the given nose.
    fn aluminium(nose: Nose) -> Projectile {
        let spec = ProjectileSpec {
            material: crate::model::material::ALUMINIUM,
            ..ProjectileSpec::paper(nose)
        };
        Projectile::new(&spec).expect("projectile")
    }

    /// Tate-Alekseevskii for a rod at normal incidence, integrated here on its own (classical
    /// RK4, fixed step) from the textbook equations rather than from the force law: the rigid
    /// rear of length l decelerates under the flow stress, rho_b l dv/dt = -Y; the rod erodes
    /// at w = v - u, where the interface speed u solves Y + rho_p (v - u)^2 / 2 = R + k u^2 (the
    /// target's cavity-expansion stress at u: R = S fc, k = B rho_t), taken here as the smaller
    /// root of (rho_p / 2 - k) u^2 - rho_p v u + rho_p v^2 / 2 + Y - R = 0; the rear loses
    /// length at rho_p w / rho_b (rho_b the body's mean density, the model's shortening); the
    /// depth grows at u. Once R + k v^2 <= Y nothing erodes and the rod penetrates rigidly,
    /// rho_b l dv/dt = -(R + k v^2), depth rate v. Stops at `v_stop`. Returns (depth, eroded
    /// length), m. `rod` is (Y, rho_p, rho_b, l0), `target` (R, k).
    fn tate_rod(v0: f64, rod: [f64; 4], target: [f64; 2], v_stop: f64) -> (f64, f64) {
        let [y, rho_p, rho_b, l0] = rod;
        let [r, k] = target;
        let u_of = |v: f64| -> f64 {
            if r + k * v * v <= y {
                return v;
            }
            let a = 0.5 * rho_p - k;
            let b = -rho_p * v;
            let c = 0.5 * rho_p * v * v + y - r;
            let u = if a.abs() < 1e-9 {
                -c / b
            } else {
                (-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a)
            };
            assert!((y + 0.5 * rho_p * (v - u).powi(2) - r - k * u * u).abs() < 1e-3 * y);
            u
        };
        let f = |z: [f64; 3]| -> [f64; 3] {
            let (v, l) = (z[0], z[1]);
            let u = u_of(v);
            let stress = if u < v { y } else { r + k * v * v };
            [-stress / (rho_b * l), -rho_p * (v - u) / rho_b, u]
        };
        let dt = 2e-9;
        let mut z = [v0, l0, 0.0];
        while z[0] > v_stop {
            let k1 = f(z);
            let at = |k: [f64; 3], h: f64| [z[0] + h * k[0], z[1] + h * k[1], z[2] + h * k[2]];
            let k2 = f(at(k1, dt / 2.0));
            let k3 = f(at(k2, dt / 2.0));
            let k4 = f(at(k3, dt));
            for i in 0..3 {
                z[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        (z[2], l0 - z[1])
    }

    #[test]
    fn a_flat_rod_at_normal_incidence_with_the_flow_stress_load_is_tates_rod() {
        // The paper's flat steel body (a 129.7 mm cylinder) and a tungsten one at 1000 and
        // 1400 m/s into a C40 half-space with no free-surface relief and no friction, so that
        // only the flat face bears: with `eroding_load = "flow-stress"` the shortened eroding
        // body is Tate's rod, and its depth and eroded length are Tate's; with the whole
        // interface stress on the body it stops shallower.
        use crate::model::params::{Deformation, ErodingLoad, FreeSurface};
        for (material, v0) in [
            (crate::model::material::STEEL_35CRMNSI, 1000.0),
            (crate::model::material::STEEL_35CRMNSI, 1400.0),
            (crate::model::material::TUNGSTEN, 1400.0),
        ] {
            let spec = ProjectileSpec {
                material,
                ..ProjectileSpec::paper(Nose::Flat)
            };
            let p = Projectile::new(&spec).expect("projectile");
            let target = Target {
                friction: 0.0,
                ..Target::c40()
            };
            let prm = |eroding_load| ModelParams {
                deformation: Deformation::Eroding,
                eroding_load,
                free_surface: FreeSurface::None,
                surface_switch_calibres: 1e-4,
                rtol: 1e-8,
                ..ModelParams::uncalibrated()
            };
            let run = |load| {
                Prepared::new(&p, &target, &prm(load))
                    .expect("prepared")
                    .shot(v0, 0.0, Mode::Full, None)
                    .expect("shot")
            };
            let shot = run(ErodingLoad::FlowStress);
            let area = std::f64::consts::PI * 0.25 * p.diameter_m * p.diameter_m;
            let rho_b = p.mass_kg / (area * p.length_m);
            let (depth, eroded) = tate_rod(
                v0,
                [
                    material.yield_strength_pa,
                    material.density_kg_m3,
                    rho_b,
                    p.length_m,
                ],
                [
                    target.s * target.fc_pa,
                    ModelParams::uncalibrated().inertial_coefficient * target.density_kg_m3,
                ],
                ModelParams::uncalibrated().v_stop_m_s,
            );
            let eroded_model = shot.eroded_mass_kg / (rho_b * area);
            println!(
                "{} {v0}: depth {:.2} mm (Tate {:.2}), eroded {:.2} mm (Tate {:.2})",
                material.name,
                shot.depth_m * 1e3,
                depth * 1e3,
                eroded_model * 1e3,
                eroded * 1e3
            );
            assert!(eroded > 0.005, "the rod erodes: {eroded}");
            assert!(
                (shot.depth_m / depth - 1.0).abs() < 2e-3,
                "{shot:?} vs {depth}"
            );
            assert!(
                (eroded_model / eroded - 1.0).abs() < 2e-3,
                "{eroded_model} vs {eroded}"
            );
            // The whole interface stress on the body slows the rear more: it erodes less, and
            // its depth moves (shallower at 1000 m/s, deeper at 1400 m/s, where the shorter
            // erosion outweighs the slower rear) by more than the 0.2 % the two integrations
            // agree to.
            let interface = run(ErodingLoad::Interface);
            println!(
                "  interface load: depth {:.2} mm, eroded {:.2} mm",
                interface.depth_m * 1e3,
                interface.eroded_mass_kg / (rho_b * area) * 1e3
            );
            assert!(
                (interface.depth_m / depth - 1.0).abs() > 4e-3,
                "{interface:?}"
            );
            assert!(interface.eroded_mass_kg < shot.eroded_mass_kg);
        }
    }

    #[test]
    fn a_reversal_of_a_body_coming_to_rest_is_no_ricochet_with_a_rest_speed_fraction() {
        // The joint set's flat aluminium body at 920 m/s and 20 deg decelerates along its axis
        // (pitch -70.0 to -70.2 deg) to rest 110 mm deep; the step that stops it takes the
        // velocity from about 42 m/s to 1.2 m/s reversed, which the plain rule counts as a
        // ricochet (at rest inside the target). Below a tenth of the impact speed the reversal
        // is the body coming to rest: a penetration.
        let p = aluminium(Nose::Flat);
        let shot = |fraction| {
            let prm = ModelParams {
                rest_speed_fraction: fraction,
                ..joint()
            };
            Prepared::new(&p, &Target::c40(), &prm)
                .expect("prepared")
                .shot(920.0, 20.0, Mode::Full, None)
                .expect("no error")
        };
        let plain = shot(0.0);
        assert_eq!(plain.outcome, crate::model::Outcome::Ricochet, "{plain:?}");
        assert!(plain.warnings.iter().any(|w| w.contains("came to rest")));
        assert!(plain.depth_m > 0.1, "{plain:?}");
        let rest = shot(0.1);
        assert_eq!(rest.outcome, crate::model::Outcome::Embed, "{rest:?}");
        // The same flight to the same depth: only its judgement differs.
        assert!(
            (rest.depth_m / plain.depth_m - 1.0).abs() < 1e-2,
            "{rest:?}"
        );
    }

    #[test]
    fn an_undecided_slow_body_at_the_time_cap_is_a_penetration() {
        // Found by the critical-angle search of the shortened eroding body: hemispherical
        // aluminium at 800 m/s and 46.875 deg in the joint set stops 0.22 m deep within 1 ms,
        // rebounds tail first at about 8 m/s (1 % of its impact speed) and, with no base face to
        // resist it, drifts on without turning back until the time cap, which used to be an
        // error that stopped the whole map.
        let p = aluminium(Nose::Hemispherical);
        let prep = Prepared::new(&p, &Target::c40(), &joint()).expect("prepared");
        let s = prep
            .shot(800.0, 46.875, Mode::Decide, None)
            .expect("no error");
        assert_eq!(s.outcome, crate::model::Outcome::Embed);
        assert!(
            s.warnings
                .iter()
                .any(|w| w.contains("never having turned back")),
            "{s:?}"
        );
    }

    #[test]
    fn the_current_speed_step_cap_follows_a_slow_tail_in_few_steps_to_the_same_depth() {
        // The flat steel body at 900 m/s and 85 deg slows for about 0.085 s in the joint set's
        // strengthless layer and embeds. Reference: the impact-speed cap a tenth as long and
        // rtol 1e-8 (472 steps). The current-speed cap at rtol 1e-7 must land within 1.5 % of
        // it in far fewer steps than the impact-speed cap at the same rtol. (Within 0.5 % with
        // the shape-keeping eroding body; the shortened body, whose slowly eroding tail moves its
        // centre of mass and inertia, is 1.19 % off at rtol 1e-7: 285.5 against 282.2 mm.)
        let p = Projectile::new(&ProjectileSpec::paper(Nose::Flat)).expect("projectile");
        let run = |prm: ModelParams| {
            Prepared::new(&p, &Target::c40(), &prm)
                .expect("prepared")
                .shot(900.0, 85.0, Mode::Full, None)
                .expect("shot")
        };
        let reference = run(ModelParams {
            rtol: 1e-8,
            max_step_calibres: 0.5,
            ..joint()
        });
        let by_impact = run(ModelParams {
            rtol: 1e-7,
            max_step_at_current_speed: false,
            ..joint()
        });
        let by_current = run(ModelParams {
            rtol: 1e-7,
            max_step_at_current_speed: true,
            ..joint()
        });
        assert_eq!(by_current.outcome, reference.outcome);
        let rel = (by_current.depth_m / reference.depth_m - 1.0).abs();
        assert!(
            rel < 1.5e-2,
            "{} vs {} m",
            by_current.depth_m,
            reference.depth_m
        );
        assert!(
            5 * by_current.steps < by_impact.steps,
            "{} vs {} steps",
            by_current.steps,
            by_impact.steps
        );
    }
}
