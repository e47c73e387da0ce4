//! The running posterior: the log-posterior of each `log sigma` slice kept on its `mu` grid from
//! shot to shot, so that a new shot adds one term per node instead of the whole history.
//!
//! The likelihood of a history depends on it only through the counts per distinct stimulus and
//! outcome (the sufficient statistics, kept as `(stimulus, +-1, count)`), and its log is a sum
//! over them, so after a shot at `x` with outcome `q` each node `mu` of slice `sigma` gains
//! `ln F(q (x - mu) / sigma)`: 97 table look-ups per slice and shot. A slice's grid is re-made
//! from every shot (the safeguarded Newton mode, started from the grid's own peak, and the
//! Newton edges of [`super`]) only when one of two rules says the grid no longer holds the
//! conditional well, checked after every shot:
//! - **truncated**: the end node of the grid lies within `LOG_DROP` (18) of the peak node and
//!   is not at the stimulus limit (the mass has moved out: the support must widen);
//! - **coarse**: fewer than `MIN_RANGE_CELLS` (48) cells lie between the first and the last
//!   node within 18 of the peak (the conditional has narrowed).
//!
//! A new grid has `GRID_CELLS` (96) cells on the range where the conditional is within 18 of
//! its mode, widened by an eighth of its width each side (clamped to the limits), so it holds
//! that range on about 77 cells and may narrow by a third or drift by an eighth before it is
//! re-made. By these rules every slice always has at least as many cells on its range as the
//! grid built afresh per shot had (48), and its ends are at least 18 below the peak, so the
//! posterior is at least as accurate; it depends on the order of the shots only through when
//! grids were re-made (differences at the grid's accuracy, far below 1e-3 deg). Every posterior
//! of a history is computed by feeding its shots in order ([`super::Posterior::new`] too), so
//! `plan next` and the simulation give the same numbers for the same shots.

use super::{
    table, Conditional, Link, MuPrior, Posterior, Prior, Slice, LOG_DROP, SIGMA_HALF_NODES,
    SIGMA_STEP,
};
use crate::plan::Shot;

/// Cells of a slice's grid when it is made.
pub(super) const GRID_CELLS: usize = 96;
/// Fewest cells between the first and last node within `LOG_DROP` of the peak.
const MIN_RANGE_CELLS: usize = 48;
/// The range of a new grid is widened by this share of its width at each end.
const SLACK: f64 = 0.125;

/// One `log sigma` slice: the unnormalised log-posterior (prior of `mu` plus log-likelihood)
/// at the nodes `a + i h`, `i = 0..=GRID_CELLS`.
#[derive(Debug, Clone)]
struct Grid {
    j: i32,
    sigma: f64,
    a: f64,
    b: f64,
    h: f64,
    values: Vec<f64>,
}

/// What the running posterior has done, for profiling (`plan compare` prints none of it).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Shots fed.
    pub shots: u64,
    /// Grids re-made (every slice counts).
    pub regrids: u64,
    /// Evaluations of one shot's term (table look-ups of `ln F` or its derivatives).
    pub term_evaluations: u64,
}

/// The running posterior of one series (see the module header).
#[derive(Debug, Clone)]
pub struct Running {
    link: Link,
    prior: Prior,
    history: Vec<Shot>,
    /// `(stimulus, +1 event / -1, count)` per distinct stimulus and outcome.
    shots: Vec<(f64, f64, f64)>,
    grids: Vec<Grid>,
    counters: Counters,
}

impl Running {
    /// The posterior before any shot: the prior, gridded.
    pub fn new(link: Link, prior: &Prior) -> Self {
        let mut r = Self {
            link,
            prior: *prior,
            history: Vec::new(),
            shots: Vec::new(),
            grids: Vec::with_capacity(2 * SIGMA_HALF_NODES as usize + 1),
            counters: Counters::default(),
        };
        let start = match prior.mu {
            MuPrior::Normal { mean, .. } => mean,
            MuPrior::Flat => 0.5 * (prior.limits[0] + prior.limits[1]),
        };
        for j in -SIGMA_HALF_NODES..=SIGMA_HALF_NODES {
            let sigma = prior.sigma_guess * (j as f64 * SIGMA_STEP * prior.log_sigma_sd).exp();
            let g = r.grid(j, sigma, start);
            r.grids.push(g);
        }
        r
    }

    /// True when this is the running posterior of `link` and `prior`.
    pub fn is_for(&self, link: Link, prior: &Prior) -> bool {
        self.link == link && self.prior == *prior
    }

    /// What it has done so far.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The posterior of `history`: the shots not yet fed are fed in order (a history that does
    /// not extend the one fed so far starts it again from the prior).
    pub fn posterior(&mut self, history: &[Shot]) -> Posterior {
        let seen = self.history.len();
        if history.len() < seen || history[..seen] != self.history[..] {
            let counters = self.counters;
            *self = Self::new(self.link, &self.prior);
            self.counters.regrids += counters.regrids;
            self.counters.term_evaluations += counters.term_evaluations;
        }
        for &shot in &history[self.history.len()..] {
            self.push(shot);
        }
        self.snapshot()
    }

    /// Adds one shot: its term at every node, then the grid rules.
    fn push(&mut self, shot: Shot) {
        let q = if shot.event { 1.0 } else { -1.0 };
        let x = shot.stimulus;
        match self.shots.iter_mut().find(|s| s.0 == x && s.1 == q) {
            Some(s) => s.2 += 1.0,
            None => self.shots.push((x, q, 1.0)),
        }
        self.history.push(shot);
        self.counters.shots += 1;
        let t = table(self.link);
        for k in 0..self.grids.len() {
            let g = &mut self.grids[k];
            let inv = 1.0 / g.sigma;
            for (i, v) in g.values.iter_mut().enumerate() {
                let mu = g.a + i as f64 * g.h;
                *v += t.value(self.link, q * (x - mu) * inv);
            }
            self.counters.term_evaluations += g.values.len() as u64;
            if let Some(peak_at) = self.needs_regrid(k) {
                let (j, sigma) = (self.grids[k].j, self.grids[k].sigma);
                self.grids[k] = self.grid(j, sigma, peak_at);
            }
        }
    }

    /// None when grid `k` still holds its conditional (see the module header), else where its
    /// peak node is (the start of the new grid's mode search).
    fn needs_regrid(&self, k: usize) -> Option<f64> {
        let g = &self.grids[k];
        let [lo, hi] = self.prior.limits;
        let (mut peak, mut at) = (f64::NEG_INFINITY, 0);
        for (i, &v) in g.values.iter().enumerate() {
            if v > peak {
                (peak, at) = (v, i);
            }
        }
        let level = peak - LOG_DROP;
        let first = g.values.iter().position(|&v| v >= level)?;
        let last = g.values.iter().rposition(|&v| v >= level)?;
        let n = g.values.len() - 1;
        let truncated = (first == 0 && g.a > lo) || (last == n && g.b < hi);
        // A grid at the narrowest width a grid is made with stays (it cannot resolve more).
        let coarse = last - first < MIN_RANGE_CELLS && g.b - g.a > 4e-9 * (1.0 + g.a.abs());
        (truncated || coarse || !peak.is_finite()).then_some(g.a + at as f64 * g.h)
    }

    /// A new grid for slice `j` from every shot: the conditional's mode (Newton from `start`),
    /// its edges 18 below the mode, widened by `SLACK` each side within the limits.
    fn grid(&mut self, j: i32, sigma: f64, start: f64) -> Grid {
        let [lo, hi] = self.prior.limits;
        let c = Conditional {
            shots: &self.shots,
            sigma,
            link: self.link,
            table: table(self.link),
            prior: &self.prior,
        };
        let (mode, evaluations) = c.mode_counted(lo, hi, start);
        let top = c.value(mode);
        let (_, curvature) = c.slope(mode);
        let (ea, ne_a) = c.edge_counted(mode, top, lo, curvature);
        let (eb, ne_b) = c.edge_counted(mode, top, hi, curvature);
        let (a, b) = if eb - ea > 1e-12 * (1.0 + mode.abs()) {
            let w = eb - ea;
            ((ea - SLACK * w).max(lo), (eb + SLACK * w).min(hi))
        } else {
            let w = 1e-9 * (1.0 + mode.abs());
            ((mode - w).max(lo), (mode + w).min(hi))
        };
        let h = (b - a) / GRID_CELLS as f64;
        let values: Vec<f64> = (0..=GRID_CELLS)
            .map(|i| c.value(a + i as f64 * h))
            .collect();
        let per_pass = self.shots.len() as u64;
        self.counters.regrids += 1;
        self.counters.term_evaluations +=
            per_pass * (evaluations + ne_a + ne_b + 2 + values.len() as u64);
        Grid {
            j,
            sigma,
            a,
            b,
            h,
            values,
        }
    }

    /// The posterior from the grids: each slice normalised, weighted by the prior of its
    /// `log sigma` node times its integral, slices of weight under 1e-12 left out.
    fn snapshot(&self) -> Posterior {
        let mut raw: Vec<(Slice, f64)> = Vec::with_capacity(self.grids.len());
        for g in &self.grids {
            let peak = g.values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let mut log_d: Vec<f64> = g.values.iter().map(|v| v - peak).collect();
            let n = log_d.len() - 1;
            let mut cdf = vec![0.0; n + 1];
            let mut e0 = log_d[0].exp();
            for i in 0..n {
                let e1 = log_d[i + 1].exp();
                cdf[i + 1] = cdf[i] + whole_cell_mass(log_d[i], log_d[i + 1], e0, e1, g.h);
                e0 = e1;
            }
            let z = cdf[n];
            let ln_z = z.ln();
            for i in 0..=n {
                log_d[i] -= ln_z;
                cdf[i] /= z;
            }
            let log_w = -0.5 * (g.j as f64 * SIGMA_STEP).powi(2) + peak + ln_z;
            raw.push((
                Slice {
                    sigma: g.sigma,
                    weight: 0.0,
                    a: g.a,
                    h: g.h,
                    log_density: log_d,
                    cdf,
                },
                log_w,
            ));
        }
        let top = raw
            .iter()
            .map(|(_, w)| *w)
            .fold(f64::NEG_INFINITY, f64::max);
        let total: f64 = raw.iter().map(|(_, w)| (w - top).exp()).sum();
        let slices = raw
            .into_iter()
            .map(|(mut s, w)| {
                s.weight = (w - top).exp() / total;
                s
            })
            .filter(|s| s.weight > 1e-12)
            .collect();
        Posterior {
            slices,
            lo: self.prior.limits[0],
            hi: self.prior.limits[1],
            link: self.link,
        }
    }
}

/// `cell_mass(l0, l1, h, 1)` from `e0 = exp(l0)` and `e1 = exp(l1)`, one exponential per
/// node instead of two per cell: `h (e1 - e0) / (l1 - l0)`, or its Taylor form
/// `h e0 (1 + r / 2 + r^2 / 6)` for `|r| = |l1 - l0| < 1e-4` (error under `r^3 / 24 = 4e-14`
/// relative, where the difference would lose `1e-16 / r` to cancellation).
fn whole_cell_mass(l0: f64, l1: f64, e0: f64, e1: f64, h: f64) -> f64 {
    let r = l1 - l0;
    if r.abs() < 1e-4 {
        h * e0 * (1.0 + r * (0.5 + r / 6.0))
    } else {
        h * (e1 - e0) / r
    }
}

/// A series' running posterior, made for the link and prior it is first asked with and made
/// again when asked with others.
#[derive(Debug, Clone, Default)]
pub struct Cache {
    running: Option<Running>,
}

impl Cache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// The posterior of `history` under `prior` with the link's curve (see [`Running`]).
    pub fn posterior(&mut self, history: &[Shot], link: Link, prior: &Prior) -> Posterior {
        match &mut self.running {
            Some(r) if r.is_for(link, prior) => r.posterior(history),
            slot => slot.insert(Running::new(link, prior)).posterior(history),
        }
    }

    /// What the running posterior has done (zero before its first use).
    pub fn counters(&self) -> Counters {
        self.running
            .as_ref()
            .map_or(Counters::default(), |r| r.counters())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::simulate::{Response, Truth};
    use crate::plan::{design, Method, Start};
    use rand::{Rng, SeedableRng};

    /// The same history with every grid made afresh from all its shots (what each shot's
    /// posterior was before the running one).
    fn fresh(link: Link, prior: &Prior, history: &[Shot]) -> Posterior {
        let mut r = Running::new(link, prior);
        for &shot in history {
            let q = if shot.event { 1.0 } else { -1.0 };
            match r
                .shots
                .iter_mut()
                .find(|s| s.0 == shot.stimulus && s.1 == q)
            {
                Some(s) => s.2 += 1.0,
                None => r.shots.push((shot.stimulus, q, 1.0)),
            }
        }
        let start = 0.5 * (prior.limits[0] + prior.limits[1]);
        for k in 0..r.grids.len() {
            let (j, sigma) = (r.grids[k].j, r.grids[k].sigma);
            r.grids[k] = r.grid(j, sigma, start);
        }
        r.snapshot()
    }

    /// Series of every method against a logistic truth (x50 = 62 deg, sd 2 deg, generic
    /// 30-89 deg start, 40 shots, both links): after every shot each grid holds its
    /// conditional by the module's rules (at least 48 cells within 18 of the peak node, or the
    /// narrowest grid; ends 18 below the peak or at the limits), and the running posterior's
    /// 95 % interval and median agree with those of grids made afresh from the same shots to
    /// 0.05 deg, 2.5 % of the 2 deg target (measured worst 0.027 deg over 3200 prefixes; both
    /// grids resolve the conditional on at least 48 cells, what differs is where the nodes
    /// fall). Prints the shots fed, the grids re-made and the term
    /// evaluations per shot against those of making every grid afresh at every shot.
    #[test]
    fn the_running_grids_hold_the_posterior_of_grids_made_afresh() {
        let truth = Truth {
            x50: 62.0,
            sigma: 2.0,
            response: Response::Logistic,
        };
        let start = Start::new(30.0, 89.0, 3.0).unwrap();
        let (mut worst, mut checked) = (0.0_f64, 0);
        for link in [Link::Logit, Link::Probit] {
            for m in Method::ALL {
                let d = design(m, &start);
                let prior = d.prior();
                let (mut fed, mut afresh) = (Counters::default(), 0u64);
                for i in 0..8u64 {
                    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(20261218);
                    rng.set_stream(i);
                    let mut running = Running::new(link, &prior);
                    let mut h: Vec<Shot> = Vec::new();
                    while h.len() < 40 {
                        let x = d.next_stimulus(&h).stimulus;
                        let u: f64 = rng.gen();
                        h.push(Shot {
                            stimulus: x,
                            event: u < truth.p(x),
                        });
                        let p = running.posterior(&h);
                        for g in &running.grids {
                            let peak = g.values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                            let level = peak - LOG_DROP;
                            let first = g.values.iter().position(|&v| v >= level).unwrap();
                            let last = g.values.iter().rposition(|&v| v >= level).unwrap();
                            let narrowest = g.b - g.a <= 4e-9 * (1.0 + g.a.abs());
                            assert!(last - first >= MIN_RANGE_CELLS || narrowest);
                            assert!(narrowest || first > 0 || g.a == prior.limits[0]);
                            assert!(narrowest || last < GRID_CELLS || g.b == prior.limits[1]);
                        }
                        let q = fresh(link, &prior, &h);
                        let (a, b) = (p.interval(0.95), q.interval(0.95));
                        let diff = (a.0 - b.0)
                            .abs()
                            .max((a.1 - b.1).abs())
                            .max((p.median() - q.median()).abs());
                        worst = worst.max(diff);
                        checked += 1;
                        afresh += (2 * SIGMA_HALF_NODES as u64 + 1)
                            * (GRID_CELLS as u64 + 1)
                            * q_shots(&h);
                    }
                    let c = running.counters();
                    fed.shots += c.shots;
                    fed.regrids += c.regrids;
                    fed.term_evaluations += c.term_evaluations;
                }
                eprintln!(
                    "{} {link:?}: {} shots, {:.2} grids re-made per shot, {:.0} term evaluations per shot (grids made afresh: {:.0})",
                    m.name(),
                    fed.shots,
                    fed.regrids as f64 / fed.shots as f64,
                    fed.term_evaluations as f64 / fed.shots as f64,
                    afresh as f64 / fed.shots as f64
                );
            }
        }
        eprintln!(
            "running against afresh: worst difference {worst:.2e} deg over {checked} prefixes"
        );
        assert!(checked >= 3000);
        assert!(worst < 0.05, "worst difference {worst} deg");
    }

    /// Distinct (stimulus, outcome) pairs of a history: the terms of its likelihood.
    fn q_shots(h: &[Shot]) -> u64 {
        let mut seen: Vec<(f64, bool)> = Vec::new();
        for s in h {
            if !seen.contains(&(s.stimulus, s.event)) {
                seen.push((s.stimulus, s.event));
            }
        }
        seen.len() as u64
    }

    #[test]
    fn a_history_that_is_not_an_extension_starts_again() {
        let prior = Prior::weak(3.0, [0.0, 89.9]);
        let h: Vec<Shot> = [(55.0, false), (62.0, true), (58.0, true), (60.0, false)]
            .iter()
            .map(|&(stimulus, event)| Shot { stimulus, event })
            .collect();
        let mut r = Running::new(Link::Logit, &prior);
        let _ = r.posterior(&h);
        let mut other = h.clone();
        other[1].event = false;
        let a = r.posterior(&other).interval(0.95);
        let b = Posterior::new(&other, Link::Logit, &prior).interval(0.95);
        assert_eq!(a, b);
        // A cache made for one prior is made again for another.
        let mut cache = Cache::new();
        let _ = cache.posterior(&h, Link::Logit, &prior);
        let normal = Prior::normal(60.0, 2.0, 3.0, [0.0, 89.9]);
        assert_eq!(
            cache.posterior(&h, Link::Logit, &normal).interval(0.95),
            Posterior::new(&h, Link::Logit, &normal).interval(0.95)
        );
    }
}
