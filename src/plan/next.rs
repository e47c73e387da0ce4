//! One decision of a sequential test, as `ricochet plan next` and a sequential run sheet need
//! it: where the start (and the Bayesian design's prior) comes from, the next stimulus, the stop
//! decision and the estimate, from the shots so far.
//!
//! The start: an explicit bracket, else the model's bracket around its critical angle for the
//! condition (seeding), else the generic 30-89 deg. The Bayesian design's prior: the model's
//! predictive distribution for the condition ([`super::prior::PriorSource`]), else the
//! bracket's (`N(midpoint, half-width^2)`). It owns this resolution and nothing of the output.

use super::bruceton::{self, DixonMood};
use super::posterior::Prior;
use super::prior::{Predictive, PriorSource};
use super::seed::{self, Condition};
use super::{design_with, Method, PlanError, Shot, Start, Step, StopDecision, StopRule};
use serde::Serialize;
use std::path::Path;

/// The generic bracket used without a model or explicit bracket, deg.
pub const GENERIC_BRACKET_DEG: [f64; 2] = [30.0, 89.0];

/// What one decision is asked with.
#[derive(Debug, Clone)]
pub struct NextRequest<'a> {
    /// The method.
    pub method: Method,
    /// The condition (seeding, prior), if any.
    pub condition: Option<&'a Condition>,
    /// Model parameter set (None: the calibrated default).
    pub params: Option<&'a Path>,
    /// An explicit bracket `[low, high]`.
    pub bracket: Option<[f64; 2]>,
    /// Guess of sigma, deg.
    pub sigma_guess: f64,
    /// Half-width of the model-seeded bracket, deg.
    pub prior_width_deg: f64,
    /// The stop rule.
    pub rule: StopRule,
}

/// Where the start came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StartInfo {
    /// "flags", "model" or "generic".
    pub source: &'static str,
    /// The start.
    pub start: Start,
    /// The model's critical angle, when seeded.
    pub model_critical_deg: Option<f64>,
}

/// One decision.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NextAnswer {
    /// The method.
    pub method: Method,
    /// The next stimulus and phase.
    pub step: Step,
    /// Stop or not, why, and the estimate.
    pub decision: StopDecision,
    /// Where the start came from.
    pub start: StartInfo,
    /// The prior of the Bayesian design (None for the classical designs, whose interval uses
    /// the weak prior of their start).
    pub prior: Option<Prior>,
    /// The predictive distribution the prior came from, when it came from the model.
    pub predictive: Option<Predictive>,
    /// The Dixon-Mood estimate (Bruceton only).
    pub dixon_mood: Option<DixonMood>,
    /// Shots used.
    pub n_shots: usize,
}

/// The start of a request (see the module header).
pub fn resolve_start(req: &NextRequest) -> Result<StartInfo, PlanError> {
    if let Some([lo, hi]) = req.bracket {
        return Ok(StartInfo {
            source: "flags",
            start: Start::new(lo, hi, req.sigma_guess)?,
            model_critical_deg: None,
        });
    }
    if let Some(c) = req.condition {
        let s = seed::seed(c, req.params, req.prior_width_deg, req.sigma_guess)?;
        return Ok(StartInfo {
            source: "model",
            start: s.start,
            model_critical_deg: Some(s.model_critical_deg),
        });
    }
    Ok(StartInfo {
        source: "generic",
        start: Start::new(
            GENERIC_BRACKET_DEG[0],
            GENERIC_BRACKET_DEG[1],
            req.sigma_guess,
        )?,
        model_critical_deg: None,
    })
}

/// The next stimulus, the stop decision and the estimate for `shots` (the Bayesian design's
/// predictive prior from `source` when the request has a condition and no explicit bracket).
pub fn next(
    req: &NextRequest,
    source: &dyn PriorSource,
    shots: &[Shot],
) -> Result<NextAnswer, PlanError> {
    let start = resolve_start(req)?;
    let (prior, predictive) = if req.method == Method::Bayes {
        match (req.condition, req.bracket) {
            (Some(c), None) => {
                let p = source.predictive(c)?;
                let prior =
                    Prior::normal(p.mean_deg, p.sd_deg, req.sigma_guess, start.start.limits);
                (Some(prior), Some(p))
            }
            _ => (Some(super::bayes::bracket_prior(&start.start)), None),
        }
    } else {
        (None, None)
    };
    let d = design_with(req.method, &start.start, prior, req.rule.link);
    let (decision, step) = d.advance(shots, &req.rule, None);
    let step = step.unwrap_or_else(|| d.next_stimulus(shots));
    let dixon_mood = (req.method == Method::Bruceton)
        .then(|| bruceton::Bruceton::new(start.start).dixon_mood(shots))
        .flatten();
    Ok(NextAnswer {
        method: req.method,
        step,
        decision,
        start,
        prior,
        predictive,
        dixon_mood,
        n_shots: shots.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::super::prior::PhysicsPrior;
    use super::*;

    fn request(method: Method) -> NextRequest<'static> {
        NextRequest {
            method,
            condition: None,
            params: None,
            bracket: None,
            sigma_guess: 3.0,
            prior_width_deg: 8.0,
            rule: StopRule::default(),
        }
    }

    #[test]
    fn the_start_comes_from_flags_then_the_model_then_the_generic_bracket() {
        let c = Condition::parse("nose=ogive,material=35CrMnSi,velocity_m_s=900").unwrap();
        let mut r = request(Method::Neyer);
        assert_eq!(resolve_start(&r).unwrap().source, "generic");
        r.condition = Some(&c);
        let s = resolve_start(&r).unwrap();
        assert_eq!(s.source, "model");
        assert!((s.start.mid() - s.model_critical_deg.unwrap()).abs() < 1e-9);
        r.bracket = Some([50.0, 70.0]);
        assert_eq!(resolve_start(&r).unwrap().source, "flags");
    }

    #[test]
    fn the_bayesian_first_shot_is_the_predictive_mean() {
        let c = Condition::parse("nose=ogive,material=35CrMnSi,velocity_m_s=900").unwrap();
        let mut r = request(Method::Bayes);
        r.condition = Some(&c);
        let source = PhysicsPrior::new(None);
        let a = next(&r, &source, &[]).unwrap();
        let p = a.predictive.clone().unwrap();
        assert_eq!(p.sd_deg, 3.6);
        assert!((a.step.stimulus - p.mean_deg).abs() < 0.05, "{a:?}");
        assert!(!a.decision.stop);
    }
}
