//! The simulation study: many virtual test series per method, each fired against a known
//! response curve, run until the common stopping rule is met; the number of shots it took, with
//! and without model seeding, and how often the interval at the stop holds the truth.
//!
//! The comparison runs over a set of conditions (the CLI's default: the paper's nine L9 runs), each
//! with its own model angle as the centre of its truths, and reports per condition and pooled:
//! a single condition would judge the generic bracket by how close its centre happens to be.
//! Truth of series `i`: the 50 % angle is drawn from the model's predictive distribution,
//! `N(model angle, tau^2)` (`tau` the condition's predictive sd unless `model_error_deg` is
//! given), and `P(ricochet | x)` follows a normal or logistic curve with standard deviation
//! `scatter_deg` (the shot-to-shot spread from yaw and velocity scatter). The same truth and
//! the same uniform draws serve every method, start and interval of series `i` (common random
//! numbers), so differences come from the designs, not from luck. The seeded start of the
//! classical designs is the model's bracket `theta_m -+ prior width`, that of the Bayesian design
//! the predictive prior `N(theta_m, tau^2)`; the generic one a fixed bracket (default 30-89 deg;
//! for the Bayesian design `N(midpoint, half-width^2)`). A series that does not reach the
//! interval within the shot budget counts with the budget (censored) and lowers the "reached"
//! share. When the Bayesian design is compared, it is also run seeded against truths two
//! predictive sd from the model's angle (half above, half below): its coverage when the model is
//! wrong. Series run in parallel (rayon); each has its own ChaCha8 stream, so results do not
//! depend on the thread count.

use super::posterior::Prior;
use super::{
    bayes, design_with, IntervalMethod, Method, PlanError, SequentialDesign, Shot, Start, StopRule,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

/// Shape of the true response curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum, Default)]
#[serde(rename_all = "lowercase")]
pub enum Response {
    /// Normal CDF with standard deviation sigma.
    #[default]
    Normal,
    /// Logistic with the same standard deviation (scale sigma sqrt(3) / pi).
    Logistic,
}

/// A true response curve: `P(event | x)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Truth {
    /// The true 50 % stimulus.
    pub x50: f64,
    /// Standard deviation of the tolerance distribution (0: a sharp transition, ricochet
    /// exactly above `x50`).
    pub sigma: f64,
    /// Normal or logistic.
    pub response: Response,
}

impl Truth {
    /// Probability of the event at `x`.
    pub fn p(&self, x: f64) -> f64 {
        if self.sigma == 0.0 {
            return if x > self.x50 { 1.0 } else { 0.0 };
        }
        let z = (x - self.x50) / self.sigma;
        match self.response {
            Response::Normal => super::dopt::big_phi(z),
            Response::Logistic => {
                let s = 3f64.sqrt() / std::f64::consts::PI;
                1.0 / (1.0 + (-z / s).exp())
            }
        }
    }
}

/// How one series ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeriesResult {
    /// Shots fired.
    pub shots: usize,
    /// True when the interval target was reached (not the budget).
    pub reached: bool,
    /// True when the final interval holds the true 50 % stimulus.
    pub covered: bool,
    /// Final estimate of the 50 % stimulus, if any.
    pub x50: Option<f64>,
    /// Half-width of the final interval (None: open or no estimate).
    pub half_width: Option<f64>,
    /// Shots until both outcomes had occurred with overlap (the fit's first existence); the
    /// series' shots when that never happened.
    pub shots_to_estimate: usize,
    /// True when the series stopped on the sharp-transition rule (outcomes never overlapped).
    pub sharp_stop: bool,
}

/// True when some event lies below some non-event.
fn overlaps(h: &[Shot]) -> bool {
    matches!(super::gap(h), (Some(m0), Some(m1)) if m0 > m1)
}

/// Runs one series against `truth` until the stopping rule says stop (screened, see
/// [`run_series_with`]).
pub fn run_series(
    d: &dyn SequentialDesign,
    truth: &Truth,
    rule: &StopRule,
    rng: &mut ChaCha8Rng,
) -> SeriesResult {
    run_series_with(d, truth, rule, rng, true)
}

/// Runs one series; with `screened`, the interval is only computed once cheap signs say it may
/// be within the target (the Wald half-width or half the bracket within twice the target, then
/// the posterior's pass-1 bound; see [`super::estimate`]); without, at every shot.
pub fn run_series_with(
    d: &dyn SequentialDesign,
    truth: &Truth,
    rule: &StopRule,
    rng: &mut ChaCha8Rng,
    screened: bool,
) -> SeriesResult {
    let mut h: Vec<Shot> = Vec::with_capacity(rule.max_shots);
    let screen = screened.then_some(2.0 * rule.target_half_width);
    let mut first_estimate = None;
    let mut cache = super::posterior::Cache::new();
    loop {
        let (dec, step) = d.advance_cached(&h, rule, screen, &mut cache);
        if dec.stop {
            let est = dec
                .estimate
                .filter(|e| e.ci_low.is_some() && e.ci_high.is_some())
                .or_else(|| super::estimate(&h, rule, &d.prior(), None));
            return SeriesResult {
                shots: h.len(),
                reached: dec.reason.reached(),
                covered: est.is_some_and(|e| e.covers(truth.x50)),
                x50: est.map(|e| e.x50),
                half_width: est.and_then(|e| e.half_width()),
                shots_to_estimate: first_estimate.unwrap_or(h.len()),
                sharp_stop: dec.reason == super::StopReason::SharpTransition,
            };
        }
        let x = step.expect("a step when the rule says go on").stimulus;
        let u: f64 = rng.gen();
        h.push(Shot {
            stimulus: x,
            event: u < truth.p(x),
        });
        if first_estimate.is_none() && overlaps(&h) {
            first_estimate = Some(h.len());
        }
    }
}

/// One test condition of the comparison: its label and the model's predictive distribution there.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareCondition {
    /// Label, e.g. `ogive/35CrMnSi/900`.
    pub label: String,
    /// The model's critical angle for the condition, deg (the centre of its truth).
    pub model_critical_deg: f64,
    /// The model's predictive sd there, deg (the Bayesian design's prior sd).
    pub predictive_sd_deg: f64,
    /// Standard deviation of the true response curve at this condition, deg.
    pub scatter_deg: f64,
}

/// Settings of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareOptions {
    /// Methods to compare.
    pub methods: Vec<Method>,
    /// Interval methods to compare (each one is also the stop rule's interval of its rows).
    pub intervals: Vec<IntervalMethod>,
    /// Series per method, start, interval and condition.
    pub series: usize,
    /// Seed of every random stream.
    pub seed: u64,
    /// Shape of the true response curve.
    pub response: Response,
    /// The conditions; every one gets `series` series per method and start.
    pub conditions: Vec<CompareCondition>,
    /// Standard deviation of the model's error against the truth, deg (None: each condition's
    /// predictive sd, so that truths are drawn from the predictive distribution).
    pub model_error_deg: Option<f64>,
    /// Half-width of the seeded bracket of the classical designs, deg.
    pub prior_width_deg: f64,
    /// Sigma guess given to every method (both starts), deg.
    pub sigma_guess_deg: f64,
    /// The generic bracket, deg.
    pub generic_bracket_deg: [f64; 2],
    /// The stopping rule (target half-width, level, budget, link; its interval is replaced by
    /// each of `intervals`).
    pub rule: StopRule,
    /// Compute the interval at every shot instead of behind the cheap screens (slower; the
    /// results are those of the screened run unless a screen skipped a stop).
    pub unscreened: bool,
}

/// Summary of one method, start and interval.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareRow {
    /// Method name.
    pub method: String,
    /// "seeded" or "generic".
    pub start: String,
    /// Interval method of the stop rule and the coverage.
    pub interval: String,
    /// Number of series.
    pub series: usize,
    /// Share of series that reached the interval within the budget, %.
    pub reached_pct: f64,
    /// Mean shots (censored series count with the budget).
    pub mean_shots: f64,
    /// Median shots.
    pub median_shots: f64,
    /// 90th percentile of shots.
    pub p90_shots: f64,
    /// Share of series whose final interval holds the true 50 % angle, %.
    pub coverage_pct: f64,
    /// Mean half-width of the final interval, deg (series with a closed interval).
    pub mean_half_width: f64,
    /// Mean shots until the outcomes first overlapped (the search, where a start matters
    /// most); the rest of `mean_shots` narrowed the interval.
    pub mean_shots_to_estimate: f64,
    /// Share of series that stopped on the sharp-transition rule (no overlap, the bracket as
    /// the interval), %.
    pub sharp_stop_pct: f64,
    /// Coverage of those series, % (None when none).
    pub sharp_coverage_pct: Option<f64>,
    /// Coverage of the other series, % (None when none).
    pub other_coverage_pct: Option<f64>,
}

/// Seeded against generic for one method and interval.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reduction {
    /// Method name.
    pub method: String,
    /// Interval method.
    pub interval: String,
    /// Mean shots from the model-seeded start.
    pub seeded_mean_shots: f64,
    /// Mean shots from the generic bracket.
    pub generic_mean_shots: f64,
    /// `1 - seeded / generic`, %.
    pub reduction_pct: f64,
    /// True when the reduction is at least 30 % (the goal of the seeding issue).
    pub meets_30_pct_goal: bool,
}

/// The Bayesian design's saving from the predictive prior, beside the bound, and its coverage
/// when the model is wrong by two predictive sd.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BayesSaving {
    /// Interval method of these figures.
    pub interval: String,
    /// Mean shots with the predictive prior (truths drawn from it).
    pub seeded_mean_shots: f64,
    /// Mean shots with the generic prior on the same truths.
    pub generic_mean_shots: f64,
    /// `generic - seeded`, shots.
    pub saving_shots: f64,
    /// `1 - seeded / generic`, %.
    pub saving_pct: f64,
    /// The prior's worth at the median, `1.6 (sigma / tau)^2` shots (mean over the conditions).
    pub bound_shots: f64,
    /// Offset of the truth from the model's angle in the misspecified runs, in predictive sd.
    pub misspecified_offset_sd: f64,
    /// Series run with the model wrong by that offset.
    pub misspecified_series: usize,
    /// Their coverage, %.
    pub misspecified_coverage_pct: f64,
    /// Their mean shots.
    pub misspecified_mean_shots: f64,
    /// Their share that reached the interval, %.
    pub misspecified_reached_pct: f64,
}

/// The result at one condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConditionComparison {
    /// The condition.
    pub condition: CompareCondition,
    /// One row per method, start and interval.
    pub rows: Vec<CompareRow>,
    /// One per method and interval.
    pub reductions: Vec<Reduction>,
}

/// The comparison's result: pooled over the conditions, and per condition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The settings used.
    pub options: CompareOptions,
    /// One row per method, start and interval, pooled over every series of every condition.
    pub rows: Vec<CompareRow>,
    /// One per method and interval, pooled (the ratio of the pooled mean shots).
    pub reductions: Vec<Reduction>,
    /// The Bayesian design's saving and bound, per interval (empty without `bayes`).
    pub bayes: Vec<BayesSaving>,
    /// The same per condition, in the order of `options.conditions`.
    pub per_condition: Vec<ConditionComparison>,
}

/// The seed of condition `k`'s streams: `seed` for the first, so that a one-condition
/// comparison draws what it always drew, then a fixed odd stride.
fn condition_seed(seed: u64, k: usize) -> u64 {
    seed.wrapping_add((k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// The standard normal deviate of series `i` at condition `k` (Box-Muller from two uniforms).
fn deviate(opt: &CompareOptions, k: usize, i: usize) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(condition_seed(opt.seed, k));
    rng.set_stream(2 * i as u64 + 1);
    let (u1, u2): (f64, f64) = (rng.gen::<f64>().max(f64::MIN_POSITIVE), rng.gen());
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// The model's error sd at condition `k`, deg.
fn error_sd(opt: &CompareOptions, k: usize) -> f64 {
    opt.model_error_deg
        .unwrap_or(opt.conditions[k].predictive_sd_deg)
}

/// The truth of series `i` at condition `k` (same for every method and start).
pub fn truth_of(opt: &CompareOptions, k: usize, i: usize) -> Truth {
    let c = &opt.conditions[k];
    Truth {
        x50: (c.model_critical_deg + error_sd(opt, k) * deviate(opt, k, i)).clamp(1.0, 89.0),
        sigma: c.scatter_deg,
        response: opt.response,
    }
}

/// The truth of misspecified series `i` at condition `k`: two predictive sd above the model's
/// angle for even `i`, below for odd.
fn misspecified_truth(opt: &CompareOptions, k: usize, i: usize) -> Truth {
    let c = &opt.conditions[k];
    let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
    Truth {
        x50: (c.model_critical_deg + sign * MISSPECIFIED_SD * c.predictive_sd_deg).clamp(1.0, 89.0),
        sigma: c.scatter_deg,
        response: opt.response,
    }
}

/// How far the model is wrong in the misspecified runs, in predictive sd.
pub const MISSPECIFIED_SD: f64 = 2.0;

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (pos - lo as f64) * (sorted[hi] - sorted[lo])
}

fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        f64::NAN
    } else {
        crate::stats::sum::sum(xs) / xs.len() as f64
    }
}

fn summarise(key: &Key, results: &[SeriesResult]) -> CompareRow {
    let n = results.len().max(1) as f64;
    let mut shots: Vec<f64> = results.iter().map(|r| r.shots as f64).collect();
    shots.sort_by(f64::total_cmp);
    let widths: Vec<f64> = results.iter().filter_map(|r| r.half_width).collect();
    let to_estimate: Vec<f64> = results.iter().map(|r| r.shots_to_estimate as f64).collect();
    CompareRow {
        method: key.method.name().to_string(),
        start: STARTS[key.start].to_string(),
        interval: key.interval.name().to_string(),
        series: results.len(),
        reached_pct: 100.0 * results.iter().filter(|r| r.reached).count() as f64 / n,
        mean_shots: mean(&shots),
        median_shots: quantile(&shots, 0.5),
        p90_shots: quantile(&shots, 0.9),
        coverage_pct: 100.0 * results.iter().filter(|r| r.covered).count() as f64 / n,
        mean_half_width: mean(&widths),
        mean_shots_to_estimate: mean(&to_estimate),
        sharp_stop_pct: 100.0 * results.iter().filter(|r| r.sharp_stop).count() as f64 / n,
        sharp_coverage_pct: coverage_pct(results.iter().filter(|r| r.sharp_stop)),
        other_coverage_pct: coverage_pct(results.iter().filter(|r| !r.sharp_stop)),
    }
}

/// The share of `results` whose interval holds the truth, % (None for none).
fn coverage_pct<'a>(results: impl Iterator<Item = &'a SeriesResult>) -> Option<f64> {
    let (mut n, mut covered) = (0usize, 0usize);
    for r in results {
        n += 1;
        covered += usize::from(r.covered);
    }
    (n > 0).then(|| 100.0 * covered as f64 / n as f64)
}

const STARTS: [&str; 2] = ["seeded", "generic"];
/// Start index of the misspecified Bayesian runs (not a row of the table).
const MISSPECIFIED: usize = 2;

/// What one series is: condition, method, start (0 seeded, 1 generic, 2 misspecified), interval.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key {
    condition: usize,
    method: Method,
    start: usize,
    interval: IntervalMethod,
}

/// Rows and reductions of the results that `keep` selects (by condition index).
fn tabulate(
    opt: &CompareOptions,
    results: &[(Key, SeriesResult)],
    keep: impl Fn(usize) -> bool,
) -> (Vec<CompareRow>, Vec<Reduction>) {
    let mut rows = Vec::new();
    let mut reductions = Vec::new();
    for &m in &opt.methods {
        for &iv in &opt.intervals {
            let mut pair = Vec::new();
            for si in 0..STARTS.len() {
                let key = Key {
                    condition: 0,
                    method: m,
                    start: si,
                    interval: iv,
                };
                let r: Vec<SeriesResult> = results
                    .iter()
                    .filter(|(k, _)| {
                        keep(k.condition) && k.method == m && k.start == si && k.interval == iv
                    })
                    .map(|(_, r)| *r)
                    .collect();
                let row = summarise(&key, &r);
                pair.push(row.mean_shots);
                rows.push(row);
            }
            let reduction_pct = 100.0 * (1.0 - pair[0] / pair[1]);
            reductions.push(Reduction {
                method: m.name().to_string(),
                interval: iv.name().to_string(),
                seeded_mean_shots: pair[0],
                generic_mean_shots: pair[1],
                reduction_pct,
                meets_30_pct_goal: reduction_pct >= 30.0,
            });
        }
    }
    (rows, reductions)
}

/// The Bayesian design's saving, bound and misspecified coverage, per interval.
fn bayes_savings(opt: &CompareOptions, results: &[(Key, SeriesResult)]) -> Vec<BayesSaving> {
    if !opt.methods.contains(&Method::Bayes) {
        return Vec::new();
    }
    let bound = mean(
        &opt.conditions
            .iter()
            .map(|c| bayes::prior_worth_shots(c.scatter_deg, c.predictive_sd_deg))
            .collect::<Vec<f64>>(),
    );
    opt.intervals
        .iter()
        .map(|&iv| {
            let shots_of = |start: usize| -> Vec<SeriesResult> {
                results
                    .iter()
                    .filter(|(k, _)| {
                        k.method == Method::Bayes && k.start == start && k.interval == iv
                    })
                    .map(|(_, r)| *r)
                    .collect()
            };
            let shots =
                |r: &[SeriesResult]| mean(&r.iter().map(|x| x.shots as f64).collect::<Vec<_>>());
            let (seeded, generic, wrong) = (shots_of(0), shots_of(1), shots_of(MISSPECIFIED));
            let (s, g) = (shots(&seeded), shots(&generic));
            let n = wrong.len().max(1) as f64;
            BayesSaving {
                interval: iv.name().to_string(),
                seeded_mean_shots: s,
                generic_mean_shots: g,
                saving_shots: g - s,
                saving_pct: 100.0 * (1.0 - s / g),
                bound_shots: bound,
                misspecified_offset_sd: MISSPECIFIED_SD,
                misspecified_series: wrong.len(),
                misspecified_coverage_pct: 100.0
                    * wrong.iter().filter(|r| r.covered).count() as f64
                    / n,
                misspecified_mean_shots: shots(&wrong),
                misspecified_reached_pct: 100.0 * wrong.iter().filter(|r| r.reached).count() as f64
                    / n,
            }
        })
        .collect()
}

/// The design of a series: the classical designs from their bracket, the Bayesian one from its
/// prior (predictive when seeded, the generic bracket's otherwise).
fn series_design(
    opt: &CompareOptions,
    key: &Key,
    generic: &Start,
) -> Result<Box<dyn SequentialDesign>, PlanError> {
    let c = &opt.conditions[key.condition];
    let seeded = key.start != 1;
    if key.method == Method::Bayes {
        let prior = if seeded {
            Prior::normal(
                c.model_critical_deg,
                c.predictive_sd_deg,
                opt.sigma_guess_deg,
                generic.limits,
            )
        } else {
            bayes::bracket_prior(generic)
        };
        return Ok(design_with(key.method, generic, Some(prior), opt.rule.link));
    }
    let start = if seeded {
        super::seed::start_around(
            c.model_critical_deg,
            opt.prior_width_deg,
            opt.sigma_guess_deg,
        )?
    } else {
        *generic
    };
    Ok(design_with(key.method, &start, None, opt.rule.link))
}

/// Checks the options and lists every series to run.
fn tasks(opt: &CompareOptions) -> Result<Vec<(Key, usize)>, PlanError> {
    if opt.series == 0 {
        return Err(PlanError::Spec("--series must be at least 1".into()));
    }
    if opt.conditions.is_empty() {
        return Err(PlanError::Spec(
            "the comparison needs at least one condition".into(),
        ));
    }
    if opt.intervals.is_empty() || opt.methods.is_empty() {
        return Err(PlanError::Spec(
            "the comparison needs at least one method and one interval".into(),
        ));
    }
    let mut out = Vec::new();
    for (k, c) in opt.conditions.iter().enumerate() {
        for (name, v) in [
            ("scatter", c.scatter_deg),
            ("predictive sd", c.predictive_sd_deg),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(PlanError::Spec(format!(
                    "{name} {v} deg at {}: expected a positive number",
                    c.label
                )));
            }
        }
        for &method in &opt.methods {
            let starts = if method == Method::Bayes { 3 } else { 2 };
            for &interval in &opt.intervals {
                for start in 0..starts {
                    for i in 0..opt.series {
                        let key = Key {
                            condition: k,
                            method,
                            start,
                            interval,
                        };
                        out.push((key, i));
                    }
                }
            }
        }
    }
    Ok(out)
}

/// The number of series [`compare`] runs for these options (for a progress bar).
pub fn series_count(opt: &CompareOptions) -> usize {
    tasks(opt).map_or(0, |t| t.len())
}

/// Runs the comparison.
pub fn compare(opt: &CompareOptions) -> Result<Comparison, PlanError> {
    compare_with_progress(opt, &|| {})
}

/// Runs the comparison, calling `tick` after every series (from any thread).
pub fn compare_with_progress(
    opt: &CompareOptions,
    tick: &(dyn Fn() + Sync),
) -> Result<Comparison, PlanError> {
    let tasks = tasks(opt)?;
    let generic = Start::new(
        opt.generic_bracket_deg[0],
        opt.generic_bracket_deg[1],
        opt.sigma_guess_deg,
    )?;
    let designs: Vec<Box<dyn SequentialDesign>> = tasks
        .iter()
        .filter(|(_, i)| *i == 0)
        .map(|(key, _)| series_design(opt, key, &generic))
        .collect::<Result<_, _>>()?;
    let results: Vec<(Key, SeriesResult)> = tasks
        .par_iter()
        .enumerate()
        .map(|(t, &(key, i))| {
            let d = &designs[t / opt.series];
            let truth = if key.start == MISSPECIFIED {
                misspecified_truth(opt, key.condition, i)
            } else {
                truth_of(opt, key.condition, i)
            };
            let mut rng = ChaCha8Rng::seed_from_u64(condition_seed(opt.seed, key.condition));
            rng.set_stream(2 * i as u64 + 2);
            let rule = StopRule {
                interval: key.interval,
                ..opt.rule
            };
            let r = run_series_with(d.as_ref(), &truth, &rule, &mut rng, !opt.unscreened);
            tick();
            (key, r)
        })
        .collect();
    let (rows, reductions) = tabulate(opt, &results, |_| true);
    let per_condition = opt
        .conditions
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let (rows, reductions) = tabulate(opt, &results, |kk| kk == k);
            ConditionComparison {
                condition: c.clone(),
                rows,
                reductions,
            }
        })
        .collect();
    Ok(Comparison {
        options: opt.clone(),
        rows,
        reductions,
        bayes: bayes_savings(opt, &results),
        per_condition,
    })
}

/// Draws the comparison as SVG: per method, a bar of the mean shots from each start side by
/// side, with the median (dot) and the 90th percentile (tick).
pub fn comparison_svg(c: &Comparison) -> Result<String, PlanError> {
    use plotters::prelude::*;
    let methods: Vec<String> = c
        .options
        .methods
        .iter()
        .map(|m| m.name().to_string())
        .collect();
    // With several interval methods, the chart shows the first one's rows.
    let first = c
        .options
        .intervals
        .first()
        .map_or("", |iv| iv.name())
        .to_string();
    let n = methods.len();
    if n == 0 || c.rows.iter().any(|r| !r.mean_shots.is_finite()) {
        return Err(PlanError::Plot("no finite results to draw".into()));
    }
    let y_max = c
        .rows
        .iter()
        .map(|r| r.p90_shots.max(r.mean_shots))
        .fold(1.0_f64, f64::max)
        * 1.15;
    // Okabe & Ito colours, as in src/plot/.
    let colours = [RGBColor(0, 114, 178), RGBColor(213, 94, 0)];
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (720, 440)).into_drawing_area();
        let draw = || -> Result<(), Box<dyn std::error::Error>> {
            root.fill(&WHITE)?;
            let title = format!(
                "Shots to a {:.0} % interval of +-{} deg ({} series x {} conditions)",
                100.0 * c.options.rule.level,
                c.options.rule.target_half_width,
                c.options.series,
                c.options.conditions.len()
            );
            let mut chart = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(44)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..n as f64, 0.0..y_max)?;
            let names = methods.clone();
            let fmt = move |v: &f64| {
                let k = (v - 0.5).round();
                if (v - 0.5 - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < names.len() {
                    names[k as usize].clone()
                } else {
                    String::new()
                }
            };
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(2 * n + 1)
                .x_label_formatter(&fmt)
                .label_style(("sans-serif", 13))
                .axis_desc_style(("sans-serif", 14))
                .x_desc("method")
                .y_desc("shots (bar: mean, dot: median, tick: 90th percentile)")
                .draw()?;
            for (si, start) in ["seeded", "generic"].iter().enumerate() {
                let col = colours[si];
                let rows: Vec<&CompareRow> = c
                    .rows
                    .iter()
                    .filter(|r| r.start == *start && r.interval == first)
                    .collect();
                chart
                    .draw_series(rows.iter().enumerate().map(|(k, r)| {
                        let x0 = k as f64 + 0.12 + 0.38 * si as f64;
                        Rectangle::new(
                            [(x0, 0.0), (x0 + 0.36, r.mean_shots)],
                            col.mix(0.75).filled(),
                        )
                    }))?
                    .label(if si == 0 {
                        "model-seeded start".to_string()
                    } else {
                        format!(
                            "generic bracket {}-{} deg",
                            c.options.generic_bracket_deg[0], c.options.generic_bracket_deg[1]
                        )
                    })
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 12, y + 5)], col.filled())
                    });
                chart.draw_series(rows.iter().enumerate().map(|(k, r)| {
                    let xc = k as f64 + 0.30 + 0.38 * si as f64;
                    Circle::new((xc, r.median_shots), 4, BLACK.filled())
                }))?;
                chart.draw_series(rows.iter().enumerate().map(|(k, r)| {
                    let xc = k as f64 + 0.30 + 0.38 * si as f64;
                    PathElement::new(
                        vec![(xc - 0.1, r.p90_shots), (xc + 0.1, r.p90_shots)],
                        BLACK,
                    )
                }))?;
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .position(SeriesLabelPosition::UpperRight)
                .draw()?;
            root.present()?;
            Ok(())
        };
        draw().map_err(|e| PlanError::Plot(e.to_string()))?;
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::super::{design, seed};
    use super::*;

    #[test]
    fn truth_curves_have_the_stated_median_and_spread() {
        for response in [Response::Normal, Response::Logistic] {
            let t = Truth {
                x50: 60.0,
                sigma: 2.0,
                response,
            };
            assert!((t.p(60.0) - 0.5).abs() < 1e-12);
            assert!(t.p(66.0) > 0.99 && t.p(54.0) < 0.01);
        }
        // Normal: P(x50 + sigma) = Phi(1) = 0.841345.
        let t = Truth {
            x50: 60.0,
            sigma: 2.0,
            response: Response::Normal,
        };
        assert!((t.p(62.0) - 0.841345).abs() < 1e-6);
        let sharp = Truth { sigma: 0.0, ..t };
        assert_eq!((sharp.p(60.0), sharp.p(60.001)), (0.0, 1.0));
    }

    fn options(conditions: &[(f64, f64)]) -> CompareOptions {
        CompareOptions {
            methods: vec![Method::Neyer],
            intervals: vec![IntervalMethod::Bayes],
            series: 6,
            seed: 11,
            response: Response::Normal,
            conditions: conditions
                .iter()
                .enumerate()
                .map(|(k, &(theta, scatter))| CompareCondition {
                    label: format!("c{k}"),
                    model_critical_deg: theta,
                    predictive_sd_deg: 3.0,
                    scatter_deg: scatter,
                })
                .collect(),
            model_error_deg: None,
            prior_width_deg: 8.0,
            sigma_guess_deg: 3.0,
            generic_bracket_deg: [30.0, 89.0],
            rule: StopRule::default(),
            unscreened: false,
        }
    }

    #[test]
    fn shots_to_estimate_is_where_the_outcomes_first_overlap() {
        // Replays series with the same streams by hand: the first prefix with overlap.
        let rule = StopRule::default();
        let truth = Truth {
            x50: 63.0,
            sigma: 2.0,
            response: Response::Normal,
        };
        let d = design(Method::Neyer, &Start::new(30.0, 89.0, 3.0).unwrap());
        for i in 0..5u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            rng.set_stream(i);
            let r = run_series(d.as_ref(), &truth, &rule, &mut rng);
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            rng.set_stream(i);
            let mut h = Vec::new();
            let mut first = None;
            while h.len() < r.shots {
                let x = d.next_stimulus(&h).stimulus;
                let u: f64 = rng.gen();
                h.push(Shot {
                    stimulus: x,
                    event: u < truth.p(x),
                });
                if first.is_none() && overlaps(&h) {
                    first = Some(h.len());
                }
            }
            assert_eq!(Some(r.shots_to_estimate), first, "series {i}");
            assert!(r.shots_to_estimate >= 3 && r.shots_to_estimate <= r.shots);
            // The stop of the screened simulation is the unscreened rule's: the series stops at
            // the first prefix whose interval is narrow enough.
            let unscreened = |n: usize| d.stop(&h[..n], &rule).stop;
            assert!(unscreened(r.shots) || r.shots == rule.max_shots);
            assert!((2..r.shots).all(|n| !unscreened(n)), "series {i}");
        }
    }

    #[test]
    fn conditions_have_their_own_truths_and_pool() {
        let opt = options(&[(60.0, 2.0), (75.0, 1.5)]);
        // The first condition draws what a one-condition comparison draws.
        let one = compare(&options(&[(60.0, 2.0)])).unwrap();
        let two = compare(&opt).unwrap();
        assert_eq!(two.per_condition[0].rows, one.rows);
        // The second is centred on its own angle, with its own scatter and its own draws.
        for i in 0..6 {
            let (a, b) = (truth_of(&opt, 0, i), truth_of(&opt, 1, i));
            assert!((a.x50 - 60.0).abs() < 15.0 && (b.x50 - 75.0).abs() < 15.0);
            assert_eq!(b.sigma, 1.5);
            assert!(((a.x50 - 60.0) - (b.x50 - 75.0)).abs() > 1e-9);
        }
        // Pooled: every series of both, the mean of the two means (equal counts).
        for (k, row) in two.rows.iter().enumerate() {
            assert_eq!(row.series, 12);
            let m = 0.5
                * (two.per_condition[0].rows[k].mean_shots
                    + two.per_condition[1].rows[k].mean_shots);
            assert!((row.mean_shots - m).abs() < 1e-9);
        }
        assert!(compare(&options(&[])).is_err());
        assert!(compare(&options(&[(60.0, 0.0)])).is_err());
        assert!(two.bayes.is_empty());
    }

    /// The screens (Wald half-width, half the bracket, the posterior's pass-1 bound) only skip
    /// work: every method, both intervals, two conditions, the same rows with and without them.
    #[test]
    fn the_screens_change_no_result() {
        let opt = CompareOptions {
            methods: Method::ALL.to_vec(),
            intervals: vec![IntervalMethod::Bayes, IntervalMethod::Lr],
            series: 12,
            ..options(&[(60.0, 2.0), (72.0, 1.0)])
        };
        let screened = compare(&opt).unwrap();
        let unscreened = compare(&CompareOptions {
            unscreened: true,
            ..opt.clone()
        })
        .unwrap();
        assert_eq!(screened.rows, unscreened.rows);
        assert_eq!(screened.bayes, unscreened.bayes);
    }

    #[test]
    fn the_bayesian_rows_carry_the_saving_and_the_misspecified_runs() {
        let opt = CompareOptions {
            methods: vec![Method::Bayes],
            series: 8,
            ..options(&[(60.0, 2.0)])
        };
        let c = compare(&opt).unwrap();
        assert_eq!(c.rows.len(), 2);
        let b = &c.bayes[0];
        assert_eq!(b.misspecified_series, 8);
        assert!((b.bound_shots - bayes::prior_worth_shots(2.0, 3.0)).abs() < 1e-12);
        assert!((b.saving_shots - (c.rows[1].mean_shots - c.rows[0].mean_shots)).abs() < 1e-9);
        // Misspecified truths sit two predictive sd either side of the model's angle.
        assert_eq!(misspecified_truth(&opt, 0, 0).x50, 66.0);
        assert_eq!(misspecified_truth(&opt, 0, 1).x50, 54.0);
    }

    /// A model wrong by more than the prior width: the truth 14 deg (7 sd of the curve) above or
    /// below the model's angle, outside the seeded bracket of +-8 deg. Every method must leave
    /// the bracket, reach the interval within the budget and cover the truth in most of 40
    /// seeded series per side. We claim per series P(reached) >= 0.95 and P(covered) >= 0.7;
    /// requiring 33 and 20 of 40 fails by chance with P(Bin(40, 0.95) <= 32) = 7.1e-4 and
    /// P(Bin(40, 0.7) <= 19) = 2.4e-3 (exact binomial sums), under 3 % over the 20 checks. A
    /// design that stays inside the bracket (Langlie without its extension) never gets both
    /// outcomes and reaches none. The Bayesian design gets a prior N(60, 8^2).
    #[test]
    fn seeded_starts_find_a_truth_outside_the_prior_bracket() {
        let rule = StopRule {
            max_shots: 80,
            ..StopRule::default()
        };
        let start = seed::start_around(60.0, 8.0, 3.0).unwrap();
        for m in Method::ALL {
            let d = design(m, &start);
            for x50 in [74.0, 46.0] {
                let truth = Truth {
                    x50,
                    sigma: 2.0,
                    response: Response::Normal,
                };
                let results: Vec<SeriesResult> = (0..40u64)
                    .into_par_iter()
                    .map(|i| {
                        let mut rng = ChaCha8Rng::seed_from_u64(20261216);
                        rng.set_stream(i);
                        run_series(d.as_ref(), &truth, &rule, &mut rng)
                    })
                    .collect();
                let reached = results.iter().filter(|r| r.reached).count();
                let covered = results.iter().filter(|r| r.covered).count();
                let mean = results.iter().map(|r| r.shots as f64).sum::<f64>() / 40.0;
                eprintln!(
                    "{} truth {x50}: reached {reached}/40, covered {covered}/40, mean shots {mean:.1}",
                    m.name()
                );
                assert!(reached >= 33, "{} at {x50}: reached {reached}/40", m.name());
                assert!(covered >= 20, "{} at {x50}: covered {covered}/40", m.name());
            }
        }
    }

    /// Every method, fed outcomes from a known curve (logistic, x50 = 62 deg, sd 2 deg), ends
    /// with a 95 % posterior interval holding the true x50 in most of 200 seeded series.
    ///
    /// We claim at least 90 % coverage for every method, and that at least 80 % of the series
    /// reach the interval within 80 shots (3pod, whose last phase gathers its shots at the
    /// median and so learns sigma slowly, reaches 89 % here). Under those floors,
    /// P(Bin(200, 0.9) <= 165) = 7.8e-4 and P(Bin(200, 0.8) <= 141) = 8.7e-4 (exact binomial
    /// sums): requiring 166 and 142 gives a false-failure rate below 0.2 % per method. A broken design (one that never overlaps, or converges to
    /// the wrong place) covers far fewer. Seeded, so the outcome is deterministic.
    #[test]
    fn every_method_converges_to_the_true_median() {
        let rule = StopRule {
            max_shots: 80,
            ..StopRule::default()
        };
        let truth = Truth {
            x50: 62.0,
            sigma: 2.0,
            response: Response::Logistic,
        };
        let start = Start::new(50.0, 70.0, 3.0).unwrap();
        let mut summary = Vec::new();
        for m in Method::ALL {
            let d = design(m, &start);
            let results: Vec<SeriesResult> = (0..200u64)
                .into_par_iter()
                .map(|i| {
                    let mut rng = ChaCha8Rng::seed_from_u64(20261212);
                    rng.set_stream(i);
                    run_series(d.as_ref(), &truth, &rule, &mut rng)
                })
                .collect();
            let covered = results.iter().filter(|r| r.covered).count();
            let reached = results.iter().filter(|r| r.reached).count();
            let mean_shots =
                results.iter().map(|r| r.shots as f64).sum::<f64>() / results.len() as f64;
            eprintln!(
                "{}: covered {covered}/200, reached {reached}/200, mean shots {mean_shots:.1}",
                m.name()
            );
            summary.push((m, covered, reached));
        }
        for (m, covered, reached) in summary {
            assert!(covered >= 166, "{}: covered {covered}/200", m.name());
            assert!(reached >= 142, "{}: reached {reached}/200", m.name());
        }
    }
}
