//! One decision of a sequential test, as `ricochet plan next` and a sequential run sheet need
//! it: where the start (and the Bayesian design's prior) comes from, the next stimulus, the stop
//! decision and the estimate, from the shots so far.
//!
//! The start: an explicit bracket, else the model's bracket around its predictive mean for the
//! condition (seeding: the calibrated prediction when the parameter set has one, else the physics
//! critical angle; [`super::prior::PriorSource`]), else the generic 30-89 deg. The Bayesian
//! design's prior: the model's predictive distribution for the condition, else the bracket's
//! (`N(midpoint, half-width^2)`). It owns this resolution and nothing of the output.

use super::bruceton::{self, DixonMood};
use super::posterior::Prior;
use super::prior::{Predictive, PriorBasis, PriorSource};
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
    /// The centre of the seeded bracket (the model's predictive mean), when seeded.
    pub model_critical_deg: Option<f64>,
    /// What that centre was taken from, when seeded.
    pub basis: Option<PriorBasis>,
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
    /// The predictive distribution the prior (or the seeded start) came from, when from the model.
    pub predictive: Option<Predictive>,
    /// The Dixon-Mood estimate (Bruceton only).
    pub dixon_mood: Option<DixonMood>,
    /// Shots used.
    pub n_shots: usize,
}

/// The start of a request and, when seeded, the predictive distribution it is centred on (see
/// the module header).
pub fn resolve_start(
    req: &NextRequest,
    source: &dyn PriorSource,
) -> Result<(StartInfo, Option<Predictive>), PlanError> {
    if let Some([lo, hi]) = req.bracket {
        let info = StartInfo {
            source: "flags",
            start: Start::new(lo, hi, req.sigma_guess)?,
            model_critical_deg: None,
            basis: None,
        };
        return Ok((info, None));
    }
    if let Some(c) = req.condition {
        let p = source.predictive(c)?;
        let info = StartInfo {
            source: "model",
            start: seed::start_around(p.mean_deg, req.prior_width_deg, req.sigma_guess)?,
            model_critical_deg: Some(p.mean_deg),
            basis: Some(p.basis),
        };
        return Ok((info, Some(p)));
    }
    let info = StartInfo {
        source: "generic",
        start: Start::new(
            GENERIC_BRACKET_DEG[0],
            GENERIC_BRACKET_DEG[1],
            req.sigma_guess,
        )?,
        model_critical_deg: None,
        basis: None,
    };
    Ok((info, None))
}

/// The next stimulus, the stop decision and the estimate for `shots` (the Bayesian design's
/// predictive prior from `source` when the request has a condition and no explicit bracket).
pub fn next(
    req: &NextRequest,
    source: &dyn PriorSource,
    shots: &[Shot],
) -> Result<NextAnswer, PlanError> {
    let (start, seeded) = resolve_start(req, source)?;
    let (prior, predictive) = match (req.method, seeded) {
        (Method::Bayes, Some(p)) => {
            let prior = Prior::normal(p.mean_deg, p.sd_deg, req.sigma_guess, start.start.limits);
            (Some(prior), Some(p))
        }
        (Method::Bayes, None) => (Some(super::bayes::bracket_prior(&start.start)), None),
        (_, p) => (None, p),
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
    use super::super::prior::PriorSource;
    use super::super::prior::{ModelPrior, PriorBasis};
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
        let source = ModelPrior::new(None);
        let mut r = request(Method::Neyer);
        assert_eq!(resolve_start(&r, &source).unwrap().0.source, "generic");
        r.condition = Some(&c);
        let (s, p) = resolve_start(&r, &source).unwrap();
        assert_eq!(s.source, "model");
        // Seeded on the predictive mean (the calibrated prediction of the default set).
        let p = p.expect("a seeded start has its predictive distribution");
        assert_eq!(s.model_critical_deg, Some(p.mean_deg));
        assert_eq!(s.basis, Some(PriorBasis::CalibratedPrediction));
        assert!((s.start.mid() - p.mean_deg).abs() < 1e-9);
        r.bracket = Some([50.0, 70.0]);
        assert_eq!(resolve_start(&r, &source).unwrap().0.source, "flags");
    }

    #[test]
    fn the_bayesian_first_shot_is_the_predictive_mean() {
        let c = Condition::parse("nose=ogive,material=35CrMnSi,velocity_m_s=900").unwrap();
        let mut r = request(Method::Bayes);
        r.condition = Some(&c);
        let source = ModelPrior::new(None);
        let a = next(&r, &source, &[]).unwrap();
        let p = a.predictive.clone().unwrap();
        assert_eq!(p, source.predictive(&c).unwrap());
        assert_eq!(
            a.prior.unwrap().mu,
            super::super::posterior::MuPrior::Normal {
                mean: p.mean_deg,
                sd: p.sd_deg
            }
        );
        assert!((a.step.stimulus - p.mean_deg).abs() < 0.05, "{a:?}");
        assert!(!a.decision.stop);
    }
}
