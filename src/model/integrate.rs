//! Adaptive Dormand-Prince 5(4) integrator for a 7-dimensional state, with per-component absolute
//! tolerances, a largest step, FSAL reuse and cubic Hermite interpolation for locating events.
//! The stepper advances one accepted step at a time; the driver (see `trajectory`) loops, checks
//! events and stops (the argmin split of step function and executor).

use super::ModelError;

/// State dimension: x, y, vx, vy, phi, omega and the mass left as a fraction of the initial
/// mass (1 for a rigid body; it falls when the nose erodes).
pub const DIM: usize = 7;
/// A state vector.
pub type State = [f64; DIM];

// Dormand & Prince (1980) coefficients, as tabulated in Hairer, Norsett & Wanner, Solving ODEs I,
// table 5.2 (the 5th-order solution b, the embedded 4th-order bs).
// The system is autonomous, so the nodes c_i are not needed.
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Error coefficients e = b - bs.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// One accepted step: the state and derivative at both ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Start time.
    pub t0: f64,
    /// End time.
    pub t1: f64,
    /// State at t0.
    pub y0: State,
    /// State at t1.
    pub y1: State,
    /// Derivative at t0.
    pub f0: State,
    /// Derivative at t1.
    pub f1: State,
}

impl Step {
    /// Cubic Hermite interpolation of the state at `t` in [t0, t1].
    pub fn interpolate(&self, t: f64) -> State {
        let h = self.t1 - self.t0;
        if h <= 0.0 {
            return self.y1;
        }
        let u = ((t - self.t0) / h).clamp(0.0, 1.0);
        let h00 = (1.0 + 2.0 * u) * (1.0 - u) * (1.0 - u);
        let h10 = u * (1.0 - u) * (1.0 - u);
        let h01 = u * u * (3.0 - 2.0 * u);
        let h11 = u * u * (u - 1.0);
        std::array::from_fn(|i| {
            h00 * self.y0[i] + h10 * h * self.f0[i] + h01 * self.y1[i] + h11 * h * self.f1[i]
        })
    }

    /// Time in [t0, t1] where `g` (negative at t0, positive at t1) crosses zero, by bisection on
    /// the interpolant (50 halvings, far below any tolerance of interest).
    pub fn locate(&self, g: impl Fn(&State) -> f64) -> f64 {
        let (mut lo, mut hi) = (self.t0, self.t1);
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            if g(&self.interpolate(mid)) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }
}

/// The adaptive stepper.
#[derive(Debug, Clone)]
pub struct DormandPrince {
    /// Current time.
    pub t: f64,
    /// Current state.
    pub y: State,
    /// Derivative at the current state (FSAL).
    pub f: State,
    /// Step size to try next.
    pub h: f64,
    /// Largest step allowed.
    pub h_max: f64,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance per component.
    pub atol: State,
    /// Accepted steps so far.
    pub accepted: usize,
    /// Rejected steps so far.
    pub rejected: usize,
    /// Right-hand-side evaluations so far.
    pub evaluations: usize,
}

#[inline]
fn axpy(y: &State, h: f64, terms: &[(f64, &State)]) -> State {
    let mut out = *y;
    for (c, k) in terms {
        for i in 0..DIM {
            out[i] += h * c * k[i];
        }
    }
    out
}

impl DormandPrince {
    /// Starts at (t0, y0) with a first trial step `h0`.
    pub fn new(
        rhs: &mut impl FnMut(&State) -> State,
        t0: f64,
        y0: State,
        h0: f64,
        h_max: f64,
        rtol: f64,
        atol: State,
    ) -> Self {
        let f = rhs(&y0);
        DormandPrince {
            t: t0,
            y: y0,
            f,
            h: h0.min(h_max),
            h_max,
            rtol,
            atol,
            accepted: 0,
            rejected: 0,
            evaluations: 1,
        }
    }

    /// Takes one accepted step (retrying smaller steps on rejection).
    pub fn step(&mut self, rhs: &mut impl FnMut(&State) -> State) -> Result<Step, ModelError> {
        let y = self.y;
        let k1 = self.f;
        loop {
            let h = self.h;
            if !(h.is_finite() && h > 1e-18) {
                return Err(ModelError::Numerical(format!(
                    "step size collapsed to {h:e} s at t = {:e} s",
                    self.t
                )));
            }
            let k2 = rhs(&axpy(&y, h, &[(A21, &k1)]));
            let k3 = rhs(&axpy(&y, h, &[(A31, &k1), (A32, &k2)]));
            let k4 = rhs(&axpy(&y, h, &[(A41, &k1), (A42, &k2), (A43, &k3)]));
            let k5 = rhs(&axpy(
                &y,
                h,
                &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)],
            ));
            let k6 = rhs(&axpy(
                &y,
                h,
                &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
            ));
            let y1 = axpy(
                &y,
                h,
                &[(B1, &k1), (B3, &k3), (B4, &k4), (B5, &k5), (B6, &k6)],
            );
            let k7 = rhs(&y1);
            self.evaluations += 6;
            let mut err: f64 = 0.0;
            for i in 0..DIM {
                let e = h
                    * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                let sc = self.atol[i] + self.rtol * y[i].abs().max(y1[i].abs());
                err = err.max((e / sc).abs());
            }
            if !err.is_finite() || y1.iter().any(|v| !v.is_finite()) {
                self.h *= 0.25;
                self.rejected += 1;
                continue;
            }
            let fac = if err == 0.0 {
                2.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 2.0)
            };
            if err <= 1.0 {
                let step = Step {
                    t0: self.t,
                    t1: self.t + h,
                    y0: y,
                    y1,
                    f0: k1,
                    f1: k7,
                };
                self.t += h;
                self.y = y1;
                self.f = k7;
                self.h = (h * fac).min(self.h_max);
                self.accepted += 1;
                return Ok(step);
            }
            self.h = h * fac.min(1.0);
            self.rejected += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonic_oscillator_to_tolerance() {
        // x'' = -x from x = 1, v = 0: x(t) = cos t. Components 0/2 carry the oscillator.
        let mut rhs = |s: &State| -> State { [s[2], 0.0, -s[0], 0.0, 0.0, 0.0, 0.0] };
        let mut dp = DormandPrince::new(
            &mut rhs,
            0.0,
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            1e-3,
            0.1,
            1e-9,
            [1e-12; DIM],
        );
        while dp.t < 10.0 {
            dp.step(&mut rhs).unwrap();
        }
        let t = dp.t;
        assert!(
            (dp.y[0] - t.cos()).abs() < 1e-7,
            "{} vs {}",
            dp.y[0],
            t.cos()
        );
        assert!((dp.y[2] + t.sin()).abs() < 1e-7);
    }

    #[test]
    fn event_location_on_interpolant() {
        // x' = 1 from -0.3: zero crossing at t = 0.3.
        let mut rhs = |_: &State| -> State { [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0] };
        let mut dp = DormandPrince::new(
            &mut rhs,
            0.0,
            [-0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
            1.0,
            1.0,
            1e-9,
            [1e-12; DIM],
        );
        let st = dp.step(&mut rhs).unwrap();
        let tz = st.locate(|s| s[0]);
        assert!((tz - 0.3).abs() < 1e-12);
    }
}
