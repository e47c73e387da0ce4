//! Planning new firing tests: sequential sensitivity designs for the critical ricochet angle,
//! their seeding from the penetration model, the simulation study that compares them, and the
//! range-day run sheet.
//!
//! A sequential sensitivity test fires one shot at a time at a stimulus `x` (obliquity at fixed
//! velocity, or velocity at fixed obliquity) and records a binary outcome (ricochet = event).
//! Every design here implements [`SequentialDesign`]: from the history so far it gives the next
//! stimulus; the stopping rule and the estimate (the 50 % stimulus with its interval) are common
//! to all of them, so that methods are compared on equal terms. Designs are stateless: each
//! decision is recomputed from the history, which is what `ricochet plan next --history
//! shots.csv` needs.
//!
//! The interval ([`IntervalMethod`]) is by default the 95 % posterior interval of
//! [`posterior`] under the design's prior (weak for the classical designs); the profile
//! likelihood-ratio interval of [`crate::data::binary`] is the alternative (`lr`), which
//! undercovers at the stop (measured by `ricochet plan compare --intervals bayes,lr`). A series
//! stops when the interval is within the target half-width of the estimate, or at the shot
//! budget; one whose outcomes never overlap stops once its interval (which then holds the
//! bracket of the highest non-event and lowest event) is that narrow: the transition is sharper
//! than the shots resolve.
//!
//! - [`bruceton`]: up-and-down (Dixon & Mood 1948) with the Dixon-Mood estimate;
//! - [`langlie`]: Langlie's (1962) one-shot method;
//! - [`neyer`]: Neyer's (1994) D-optimality-based test;
//! - [`threepod`]: 3pod (Wu & Tian 2014);
//! - [`bayes`]: the Bayesian design on the model's predictive prior;
//! - [`posterior`]: the grid posterior behind the interval and the Bayesian design;
//! - [`prior`]: where the predictive prior of the critical angle comes from;
//! - [`next`]: one decision of `plan next` (start, prior, step, stop);
//! - [`seed`]: the start (first stimulus, bracket) from the model's critical angle;
//! - [`scatter`]: the shot-to-shot scatter implied by velocity and yaw spread, from the model;
//! - [`simulate`]: virtual test series and the seeded-versus-generic comparison;
//! - [`sheet`]: the printable run sheet in the log schema.
//!
//! ```
//! use ricochet::plan::{self, Method, Shot, Start, SequentialDesign, StopRule};
//! let design = plan::design(Method::Neyer, &Start::new(50.0, 70.0, 3.0).unwrap());
//! let mut history = Vec::new();
//! let x1 = design.next_stimulus(&history).stimulus;
//! assert_eq!(x1, 60.0);
//! history.push(Shot { stimulus: x1, event: true });
//! assert!(!design.stop(&history, &StopRule::default()).stop);
//! ```
//! It uses the data stage's binary fits and the model; it knows nothing of the CLI.

pub mod bayes;
pub mod bruceton;
pub mod dopt;
pub mod history;
pub mod langlie;
pub mod next;
pub mod neyer;
pub mod posterior;
pub mod prior;
pub mod scatter;
pub mod seed;
pub mod sheet;
pub mod simulate;
pub mod threepod;

use crate::data::binary::{self, Link, Separation};
use serde::Serialize;

/// The links the sequential designs support: logit and probit. Their posterior and their
/// up-and-down rules use the symmetry `1 - F(z) = F(-z)`, which the complementary log-log link
/// (a fit option of the data stage) does not have, so it is refused here by name.
pub fn symmetric_link(link: Link) -> Result<Link, PlanError> {
    match link {
        Link::Logit | Link::Probit => Ok(link),
        Link::Cloglog => Err(PlanError::Spec(
            "--link cloglog: the sequential designs support logit and probit only (their posterior uses the symmetry 1 - F(z) = F(-z), which cloglog lacks)".into(),
        )),
    }
}

/// Errors of the planning stage.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// A bracket, width or option that cannot be used, with what was expected.
    #[error("{0}")]
    Spec(String),
    /// A history file that cannot be used (file, line and column in the message).
    #[error("{0}")]
    History(String),
    /// The model failed while seeding or predicting.
    #[error("model: {0}")]
    Model(#[from] crate::model::ModelError),
    /// The data stage failed (reading a log, fitting).
    #[error(transparent)]
    Data(#[from] crate::data::DataError),
    /// The design engine failed (assignment, run sheet).
    #[error(transparent)]
    Design(#[from] crate::design::DesignError),
    /// The statistics engine failed (charge-velocity fit).
    #[error("charge-velocity fit: {0}")]
    Stats(String),
    /// Drawing the comparison plot failed.
    #[error("plot: {0}")]
    Plot(String),
}

/// One shot of a series: the stimulus and whether the event (ricochet) occurred.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Shot {
    /// Stimulus (obliquity in deg, or velocity in m/s).
    pub stimulus: f64,
    /// True for the event (ricochet).
    pub event: bool,
}

/// Where a design starts: a guessed bracket of the 50 % stimulus and a guess of the spread.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Start {
    /// Low end of the guessed bracket of the 50 % stimulus.
    pub low: f64,
    /// High end of the guessed bracket.
    pub high: f64,
    /// Guess of the response curve's spread (normal sigma), in stimulus units.
    pub sigma_guess: f64,
    /// Stimuli that can be fired: every next stimulus is clamped into `[limits[0], limits[1]]`.
    pub limits: [f64; 2],
}

impl Start {
    /// A start for obliquity (limits 0 to 89.9 deg), checked.
    pub fn new(low: f64, high: f64, sigma_guess: f64) -> Result<Self, PlanError> {
        Self::with_limits(low, high, sigma_guess, [0.0, 89.9])
    }

    /// A start with explicit limits of the stimulus, checked.
    pub fn with_limits(
        low: f64,
        high: f64,
        sigma_guess: f64,
        limits: [f64; 2],
    ) -> Result<Self, PlanError> {
        if !(low.is_finite() && high.is_finite() && low < high) {
            return Err(PlanError::Spec(format!(
                "bracket [{low}, {high}]: expected finite ends with low < high"
            )));
        }
        if !(sigma_guess.is_finite() && sigma_guess > 0.0) {
            return Err(PlanError::Spec(format!(
                "sigma guess {sigma_guess}: expected a positive number"
            )));
        }
        if limits[0].is_nan() || limits[0] >= limits[1] || low < limits[0] || high > limits[1] {
            return Err(PlanError::Spec(format!(
                "bracket [{low}, {high}] lies outside the stimulus limits [{}, {}]",
                limits[0], limits[1]
            )));
        }
        Ok(Self {
            low,
            high,
            sigma_guess,
            limits,
        })
    }

    /// The bracket's midpoint.
    pub fn mid(&self) -> f64 {
        0.5 * (self.low + self.high)
    }

    /// `x` clamped into the limits.
    pub fn clamp(&self, x: f64) -> f64 {
        x.clamp(self.limits[0], self.limits[1])
    }
}

/// The sequential methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Bruceton up-and-down (Dixon & Mood 1948).
    Bruceton,
    /// Langlie's one-shot method (1962).
    Langlie,
    /// Neyer's D-optimal procedure (1994).
    Neyer,
    /// 3pod, three-phase optimal design (Wu & Tian 2014).
    #[value(name = "3pod")]
    #[serde(rename = "3pod")]
    ThreePod,
    /// Bayesian design: the model's predictive prior, the shot of highest expected information.
    Bayes,
}

impl Method {
    /// Every method, in a fixed order.
    pub const ALL: [Method; 5] = [
        Method::Bruceton,
        Method::Langlie,
        Method::Neyer,
        Method::ThreePod,
        Method::Bayes,
    ];

    /// The method's name as typed on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Bruceton => "bruceton",
            Method::Langlie => "langlie",
            Method::Neyer => "neyer",
            Method::ThreePod => "3pod",
            Method::Bayes => "bayes",
        }
    }

    /// Parses a method name (case-insensitive).
    pub fn from_name(s: &str) -> Result<Method, PlanError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "bruceton" | "up-down" | "updown" => Ok(Method::Bruceton),
            "langlie" => Ok(Method::Langlie),
            "neyer" => Ok(Method::Neyer),
            "3pod" | "threepod" => Ok(Method::ThreePod),
            "bayes" | "bayesian" => Ok(Method::Bayes),
            _ => Err(PlanError::Spec(format!(
                "unknown method '{s}' (expected bruceton, langlie, neyer, 3pod or bayes)"
            ))),
        }
    }
}

/// How the interval of the 50 % stimulus is computed (the stop rule's and the report's).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum IntervalMethod {
    /// Equal-tailed posterior interval under the design's prior (weak for the classical designs:
    /// mu flat on the stimulus limits, log sigma ~ N(ln sigma guess, 1)); see [`posterior`].
    #[default]
    Bayes,
    /// Profile likelihood-ratio interval of the maximum-likelihood fit (chi-square cut-off).
    Lr,
}

impl IntervalMethod {
    /// The name as typed on the command line.
    pub fn name(self) -> &'static str {
        match self {
            IntervalMethod::Bayes => "bayes",
            IntervalMethod::Lr => "lr",
        }
    }
}

/// The next stimulus and the phase of the method that chose it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Step {
    /// Stimulus to fire next.
    pub stimulus: f64,
    /// The method's phase (e.g. "bracketing", "d-optimal").
    pub phase: &'static str,
}

/// When a series stops: the interval is narrow enough, or the shot budget is spent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StopRule {
    /// Stop when both ends of the interval are within this of the estimate (half-width).
    pub target_half_width: f64,
    /// Confidence (credible) level of the interval.
    pub level: f64,
    /// Stop after this many shots whatever the interval.
    pub max_shots: usize,
    /// Link of the fit.
    pub link: Link,
    /// How the interval is computed.
    pub interval: IntervalMethod,
}

impl Default for StopRule {
    fn default() -> Self {
        Self {
            target_half_width: 2.0,
            level: 0.95,
            max_shots: 60,
            link: Link::Logit,
            interval: IntervalMethod::Bayes,
        }
    }
}

/// The current estimate of the 50 % stimulus.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanEstimate {
    /// The 50 % stimulus (the critical angle when the stimulus is obliquity): the posterior
    /// median (bayes), the maximum-likelihood estimate (lr), or the bracket's midpoint when
    /// the outcomes do not overlap.
    pub x50: f64,
    /// Lower end of the interval (None: open).
    pub ci_low: Option<f64>,
    /// Upper end (None: open).
    pub ci_high: Option<f64>,
    /// Spread of the curve, stimulus units: the posterior median of sigma (bayes) or 1 / slope
    /// of the fit (lr); NaN when the outcomes do not overlap (lr).
    pub scale: f64,
    /// Level of the interval.
    pub level: f64,
    /// Link of the fit.
    pub link: Link,
    /// Shots used.
    pub n: usize,
    /// How the interval was computed.
    pub interval: IntervalMethod,
    /// True when no event lies below a non-event (the outcomes do not overlap).
    pub separated: bool,
    /// Highest stimulus without an event and lowest with one.
    pub bracket: [Option<f64>; 2],
}

impl PlanEstimate {
    /// The larger distance from the estimate to an interval end (None when an end is open).
    pub fn half_width(&self) -> Option<f64> {
        Some((self.x50 - self.ci_low?).max(self.ci_high? - self.x50))
    }

    /// True when the interval holds `x`.
    pub fn covers(&self, x: f64) -> bool {
        matches!((self.ci_low, self.ci_high), (Some(lo), Some(hi)) if lo <= x && x <= hi)
    }
}

/// Why a series stops or goes on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StopReason {
    /// The interval is within the target half-width.
    IntervalReached,
    /// The interval is within the target although the outcomes never overlapped: the
    /// transition is sharper than the shots can resolve, the interval holds the bracket.
    SharpTransition,
    /// The shot budget (`--max-shots`) is spent.
    ShotBudgetSpent,
    /// Not yet.
    Continue,
}

impl StopReason {
    /// A sentence for the range officer.
    pub fn text(self) -> &'static str {
        match self {
            StopReason::IntervalReached => "interval reached",
            StopReason::SharpTransition => {
                "interval reached without overlapping outcomes: the transition is sharper than the shots can resolve; the interval holds the bracket"
            }
            StopReason::ShotBudgetSpent => "shot budget spent (--max-shots) before the interval reached the target",
            StopReason::Continue => "continue",
        }
    }

    /// True when the interval target was reached.
    pub fn reached(self) -> bool {
        matches!(
            self,
            StopReason::IntervalReached | StopReason::SharpTransition
        )
    }
}

/// The decision of the stopping rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StopDecision {
    /// True when the series should stop.
    pub stop: bool,
    /// Why.
    pub reason: StopReason,
    /// The estimate it was based on.
    pub estimate: Option<PlanEstimate>,
}

/// The Wald half-width of the maximum-likelihood 50 % stimulus (delta method), if the fit exists.
fn wald_half_width(e: &binary::Estimate) -> f64 {
    let (b0, b1) = (e.intercept, e.slope);
    let g0 = -1.0 / b1;
    let g1 = b0 / (b1 * b1);
    let var = g0 * g0 * e.se_intercept.powi(2)
        + g1 * g1 * e.se_slope.powi(2)
        + 2.0 * g0 * g1 * e.cov_intercept_slope;
    1.96 * var.max(0.0).sqrt()
}

/// Maximum-likelihood fit of the history with its likelihood-ratio interval; the estimate exists
/// once events and non-events overlap. The profile interval is only computed when `wald_screen`
/// is None or the Wald half-width is below it (a cheap screen used by the simulation).
pub fn estimate_with(
    history: &[Shot],
    link: Link,
    level: f64,
    wald_screen: Option<f64>,
) -> Option<PlanEstimate> {
    if history.len() < 2 {
        return None;
    }
    let x: Vec<f64> = history.iter().map(|s| s.stimulus).collect();
    let y: Vec<bool> = history.iter().map(|s| s.event).collect();
    let fit = binary::fit(&x, &y, link).ok()?;
    if fit.separation != Separation::Overlap {
        return None;
    }
    let e = fit.estimate?;
    if e.slope.is_nan() || e.slope <= 0.0 {
        return None;
    }
    let x50 = fit.quantile(0.5)?;
    let (mut ci_low, mut ci_high) = (None, None);
    let wald = wald_half_width(&e);
    if wald_screen.is_none_or(|limit| wald.is_finite() && wald <= limit) {
        if let Some(ci) = fit.quantile_interval(0.5, level) {
            ci_low = ci.low;
            ci_high = ci.high;
        }
    }
    let (m0, m1) = gap(history);
    Some(PlanEstimate {
        x50,
        ci_low,
        ci_high,
        scale: 1.0 / e.slope,
        level,
        link,
        n: history.len(),
        interval: IntervalMethod::Lr,
        separated: false,
        bracket: [m0, m1],
    })
}

/// True when both outcomes occurred and every non-event lies strictly below every event. (An
/// event and a non-event at the same stimulus, and none crossing, is quasi-separation: no
/// bracket of positive width, so not a sharp transition.)
fn is_separated(history: &[Shot]) -> bool {
    matches!(gap(history), (Some(m0), Some(m1)) if m0 < m1)
}

/// The posterior estimate: median and equal-tailed interval of `mu` (the hull with the bracket
/// when the outcomes do not overlap).
pub fn posterior_estimate(
    history: &[Shot],
    rule: &StopRule,
    post: &posterior::Posterior,
) -> PlanEstimate {
    let (mut lo, mut hi) = post.interval(rule.level);
    let separated = is_separated(history);
    let (m0, m1) = gap(history);
    if separated {
        if let (Some(a), Some(b)) = (m0, m1) {
            lo = lo.min(a);
            hi = hi.max(b);
        }
    }
    PlanEstimate {
        x50: post.median(),
        ci_low: Some(lo),
        ci_high: Some(hi),
        scale: post.sigma_median(),
        level: rule.level,
        link: rule.link,
        n: history.len(),
        interval: IntervalMethod::Bayes,
        separated,
        bracket: [m0, m1],
    }
}

/// The estimate by the rule's interval method (`prior` for the posterior; see
/// [`estimate_cached`]).
pub fn estimate(
    history: &[Shot],
    rule: &StopRule,
    prior: &posterior::Prior,
    screen: Option<f64>,
) -> Option<PlanEstimate> {
    estimate_cached(history, rule, prior, screen, &mut posterior::Cache::new())
}

/// The estimate by the rule's interval method, the posterior from the series' running one in
/// `cache` ([`posterior::Running`]: the same numbers as a posterior made afresh, at the cost
/// of the new shots only). With `screen`, the interval is only computed when a cheap necessary
/// sign says it may be within `screen`: the Wald half-width of the fit, or half the bracket
/// when the outcomes do not overlap.
pub fn estimate_cached(
    history: &[Shot],
    rule: &StopRule,
    prior: &posterior::Prior,
    screen: Option<f64>,
    cache: &mut posterior::Cache,
) -> Option<PlanEstimate> {
    match rule.interval {
        IntervalMethod::Lr => estimate_with(history, rule.link, rule.level, screen)
            .or_else(|| bracket_estimate(history, rule)),
        IntervalMethod::Bayes => {
            let (m0, m1) = gap(history);
            let (Some(m0), Some(m1)) = (m0, m1) else {
                return None;
            };
            if let Some(limit) = screen {
                if m0 <= m1 {
                    if 0.5 * (m1 - m0) > limit {
                        return None;
                    }
                } else {
                    let x: Vec<f64> = history.iter().map(|s| s.stimulus).collect();
                    let y: Vec<bool> = history.iter().map(|s| s.event).collect();
                    let wald = binary::fit(&x, &y, rule.link)
                        .ok()
                        .and_then(|f| f.estimate)
                        .map(|e| wald_half_width(&e));
                    if wald.is_some_and(|w| w.is_nan() || w > limit) {
                        return None;
                    }
                }
            }
            let post = cache.posterior(history, rule.link, prior);
            Some(posterior_estimate(history, rule, &post))
        }
    }
}

/// For the likelihood-ratio interval without overlap: the bracket itself as the interval, once
/// it is narrower than the target half-width and at least three events and three non-events lie
/// within that distance of it (the transition has been probed closely and is sharper than the
/// shots resolve). Without the second condition a binary search that halves a wide bracket
/// stops after a few shots against a smooth curve (measured: 40-65 % coverage).
fn bracket_estimate(history: &[Shot], rule: &StopRule) -> Option<PlanEstimate> {
    let (Some(m0), Some(m1)) = gap(history) else {
        return None;
    };
    let h = rule.target_half_width;
    let near = |event: bool| {
        history
            .iter()
            .filter(|s| s.event == event && s.stimulus >= m0 - h && s.stimulus <= m1 + h)
            .count()
    };
    // m0 == m1 (quasi-separation: an event and a non-event at the same stimulus, the ML fit
    // undefined) is no bracket: before this check it gave a zero-width interval, and half of
    // Bruceton's lr series stopped on it covering nothing (`plan compare --intervals lr`).
    if m0 >= m1 || m1 - m0 > h || near(true) < 3 || near(false) < 3 {
        return None;
    }
    Some(PlanEstimate {
        x50: 0.5 * (m0 + m1),
        ci_low: Some(m0),
        ci_high: Some(m1),
        scale: f64::NAN,
        level: rule.level,
        link: rule.link,
        n: history.len(),
        interval: IntervalMethod::Lr,
        separated: true,
        bracket: [Some(m0), Some(m1)],
    })
}

/// The stop decision for an estimate (see [`StopRule`]).
pub fn decide(history: &[Shot], rule: &StopRule, estimate: Option<PlanEstimate>) -> StopDecision {
    let reached = estimate
        .and_then(|e| e.half_width())
        .is_some_and(|h| h <= rule.target_half_width);
    let reason = if reached {
        if estimate.is_some_and(|e| e.separated) {
            StopReason::SharpTransition
        } else {
            StopReason::IntervalReached
        }
    } else if history.len() >= rule.max_shots {
        StopReason::ShotBudgetSpent
    } else {
        StopReason::Continue
    };
    StopDecision {
        stop: reason != StopReason::Continue,
        reason,
        estimate,
    }
}

/// The common stopping rule (see [`StopRule`]; `screen` as in [`estimate`]).
pub fn stop_rule(
    history: &[Shot],
    rule: &StopRule,
    prior: &posterior::Prior,
    screen: Option<f64>,
) -> StopDecision {
    decide(history, rule, estimate(history, rule, prior, screen))
}

/// A sequential sensitivity design: next stimulus from the history; stop and estimate are common.
pub trait SequentialDesign: Send + Sync {
    /// Which method this is.
    fn method(&self) -> Method;

    /// The next stimulus given the shots so far (the first shot for an empty history).
    fn next_stimulus(&self, history: &[Shot]) -> Step;

    /// The prior of the posterior interval (the weak one for the classical designs).
    fn prior(&self) -> posterior::Prior;

    /// Whether to stop, by the common rule.
    fn stop(&self, history: &[Shot], rule: &StopRule) -> StopDecision {
        stop_rule(history, rule, &self.prior(), None)
    }

    /// The current estimate with its interval.
    fn estimate(&self, history: &[Shot], rule: &StopRule) -> Option<PlanEstimate> {
        estimate(history, rule, &self.prior(), None)
    }

    /// The stop decision and, unless it says stop, the next step (`screen` as in [`estimate`]).
    fn advance(
        &self,
        history: &[Shot],
        rule: &StopRule,
        screen: Option<f64>,
    ) -> (StopDecision, Option<Step>) {
        self.advance_cached(history, rule, screen, &mut posterior::Cache::new())
    }

    /// [`SequentialDesign::advance`] with the series' running posterior in `cache` (what a
    /// series that calls it at every shot needs: each shot is fed once).
    fn advance_cached(
        &self,
        history: &[Shot],
        rule: &StopRule,
        screen: Option<f64>,
        cache: &mut posterior::Cache,
    ) -> (StopDecision, Option<Step>) {
        let estimate = estimate_cached(history, rule, &self.prior(), screen, cache);
        let d = decide(history, rule, estimate);
        let step = (!d.stop).then(|| self.next_stimulus(history));
        (d, step)
    }
}

/// The weak prior of a start: `mu` flat on its limits, `log sigma ~ N(ln sigma_guess, 1)`.
pub fn weak_prior(start: &Start) -> posterior::Prior {
    posterior::Prior::weak(start.sigma_guess, start.limits)
}

/// Builds a method's design from a start (the Bayesian design's prior: normal with the
/// bracket's midpoint as mean and its half-width as sd; logit curve).
pub fn design(method: Method, start: &Start) -> Box<dyn SequentialDesign> {
    design_with(method, start, None, Link::Logit)
}

/// Builds a method's design; `prior` (the Bayesian design's prior of `mu`, None: from the
/// bracket) and `link` are used by the Bayesian design only.
pub fn design_with(
    method: Method,
    start: &Start,
    prior: Option<posterior::Prior>,
    link: Link,
) -> Box<dyn SequentialDesign> {
    match method {
        Method::Bruceton => Box::new(bruceton::Bruceton::new(*start)),
        Method::Langlie => Box::new(langlie::Langlie::new(*start)),
        Method::Neyer => Box::new(neyer::Neyer::new(*start)),
        Method::ThreePod => Box::new(threepod::ThreePod::new(*start)),
        Method::Bayes => Box::new(bayes::Bayes::new(
            *start,
            prior.unwrap_or_else(|| bayes::bracket_prior(start)),
            link,
        )),
    }
}

/// The highest stimulus without an event and the lowest with one.
pub(crate) fn gap(history: &[Shot]) -> (Option<f64>, Option<f64>) {
    let m0 = history
        .iter()
        .filter(|s| !s.event)
        .map(|s| s.stimulus)
        .reduce(f64::max);
    let m1 = history
        .iter()
        .filter(|s| s.event)
        .map(|s| s.stimulus)
        .reduce(f64::min);
    (m0, m1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_is_checked() {
        assert!(Start::new(60.0, 50.0, 3.0).is_err());
        assert!(Start::new(50.0, 60.0, 0.0).is_err());
        assert!(Start::new(50.0, 95.0, 3.0).is_err());
        let s = Start::new(50.0, 60.0, 3.0).unwrap();
        assert_eq!(s.mid(), 55.0);
        assert_eq!(s.clamp(100.0), 89.9);
    }

    #[test]
    fn method_names_round_trip() {
        for m in Method::ALL {
            assert_eq!(Method::from_name(m.name()).unwrap(), m);
        }
        assert_eq!(Method::from_name("Bayes").unwrap(), Method::Bayes);
        assert!(Method::from_name("probit").is_err());
    }

    #[test]
    fn no_estimate_without_overlap_in_lr() {
        let h = [
            Shot {
                stimulus: 50.0,
                event: false,
            },
            Shot {
                stimulus: 60.0,
                event: true,
            },
        ];
        assert!(estimate_with(&h, Link::Logit, 0.95, None).is_none());
        let rule = StopRule {
            interval: IntervalMethod::Lr,
            ..StopRule::default()
        };
        let prior = posterior::Prior::weak(3.0, [0.0, 89.9]);
        // No maximum-likelihood estimate, and a 10 deg bracket is no interval: go on.
        let d = stop_rule(&h, &rule, &prior, None);
        assert!(!d.stop && d.estimate.is_none());
        // Three of each within 2 deg of a 1 deg bracket [60, 61]: the bracket is the interval.
        let close: Vec<Shot> = [59.0, 59.5, 60.0, 61.0, 61.5, 62.0]
            .iter()
            .map(|&x| Shot {
                stimulus: x,
                event: x > 60.5,
            })
            .collect();
        let d = stop_rule(&close, &rule, &prior, None);
        let e = d.estimate.unwrap();
        assert!(d.stop && e.separated && e.ci_low == Some(60.0) && e.ci_high == Some(61.0));
        assert_eq!(d.reason, StopReason::SharpTransition);
        // Quasi-separation (an event and a non-event both at 60, none crossing) is no bracket:
        // no zero-width interval, no stop.
        let quasi: Vec<Shot> = [58.0, 59.0, 60.0, 60.0, 61.0, 62.0]
            .iter()
            .enumerate()
            .map(|(i, &x)| Shot {
                stimulus: x,
                event: x > 60.0 || (x == 60.0 && i == 3),
            })
            .collect();
        let d = stop_rule(&quasi, &rule, &prior, None);
        assert!(!d.stop, "{d:?}");
        let rule = StopRule {
            max_shots: 2,
            ..rule
        };
        assert_eq!(
            stop_rule(&h, &rule, &prior, None).reason,
            StopReason::ShotBudgetSpent
        );
    }

    /// A deterministic transition at 62 deg (ricochet exactly above it): every method stops
    /// within 40 shots, and its interval holds 62 (the bracket always does, and the reported
    /// interval holds the bracket). Before the sharp-transition rule, Neyer narrowed to
    /// 61.99-62.01 deg and went on with "overlap search" past 40 shots. (With the lr interval,
    /// Bruceton is left out: its fixed 3 deg step never makes the bracket narrower than the
    /// 2 deg target, so only the posterior interval, the default, ends its series.)
    #[test]
    fn a_sharp_transition_stops_within_40_shots_with_the_truth_inside() {
        let rule = StopRule {
            max_shots: 40,
            ..StopRule::default()
        };
        for interval in [IntervalMethod::Bayes, IntervalMethod::Lr] {
            let rule = StopRule { interval, ..rule };
            for m in Method::ALL {
                if interval == IntervalMethod::Lr && m == Method::Bruceton {
                    continue;
                }
                let d = design(m, &Start::new(30.0, 89.0, 3.0).unwrap());
                let mut h = Vec::new();
                let decision = loop {
                    let (dec, step) = d.advance(&h, &rule, None);
                    if dec.stop {
                        break dec;
                    }
                    let x = step.expect("a step when not stopping").stimulus;
                    h.push(Shot {
                        stimulus: x,
                        event: x > 62.0,
                    });
                };
                assert!(
                    decision.reason.reached(),
                    "{} {}: {:?} after {} shots",
                    m.name(),
                    interval.name(),
                    decision.reason,
                    h.len()
                );
                assert!(h.len() <= 40);
                let e = decision.estimate.expect("an estimate at a reached stop");
                assert!(e.covers(62.0), "{} {}: {e:?}", m.name(), interval.name());
                assert!(e.separated && decision.reason == StopReason::SharpTransition);
            }
        }
    }
}
