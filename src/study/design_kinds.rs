//! The study's designs beyond orthogonal arrays (`[design] kind = "fractional" | "ccd" |
//! "bbd" | "optimal" | "dsd"`): which `[design]` keys each kind takes, the coded design from
//! the design engine mapped to the factors' natural values, and the model the design supports
//! (main effects plus the clear two-factor interactions for a fraction, the full quadratic for
//! a response surface, main effects plus the requested interactions for optimal and
//! definitive screening designs). The fit itself is `surface.rs`'s.
//!
//! Coded levels: a numeric factor's two levels are its low and high, coded -1 and +1 (for a
//! CCD with `levels_at = "axial"`, -alpha and +alpha); a natural value the design adds (an
//! axial point, a centre) is rounded to two decimals more than the levels as written, and the
//! analysis codes the value as rounded, so the fit is at the settings fired. Runs that repeat a
//! design point (centre runs, a repeated optimal point) are one run of the study with that many
//! design replicates: data rows for it are its replicates, the model gives it one value.

use super::resolve::ResolvedFactor;
use super::spec::{AlphaSpec, DesignKind, LevelsAt, ModelRole};
use super::{Study, StudyError};
use crate::design::{dsd, optimal, rsm};
use serde::Serialize;

mod fraction;

/// How a factor's levels enter the fitted model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum FactorCoding {
    /// A numeric factor: coded = (natural - centre) / half_range.
    Numeric {
        /// The natural value at coded 0.
        centre: f64,
        /// The natural distance from coded 0 to coded 1.
        half_range: f64,
    },
    /// A categorical factor: orthonormal (Helmert) contrasts of its levels.
    Categorical,
}

/// One term of the model a design supports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Term {
    /// A main effect (factor index).
    Main(usize),
    /// The square of a numeric factor.
    Square(usize),
    /// A two-factor interaction (factor indices, first < second).
    Product(usize, usize),
    /// Centre points against the factorial points (a two-level design with centre runs).
    Curvature,
}

/// The design of a study that is not an orthogonal array, and the model it supports.
#[derive(Debug, Clone)]
pub struct DesignModel {
    /// The kind.
    pub kind: DesignKind,
    /// Facts of the design for the report (generators, resolution, alpha, D-efficiency, ...).
    pub properties: Vec<(String, String)>,
    /// Alias sets of the main effects and two-factor interactions (fractions), in factor names.
    pub aliases: Vec<(String, Vec<String>)>,
    /// How each factor is coded.
    pub coding: Vec<FactorCoding>,
    /// The model's terms, in the order they are fitted.
    pub terms: Vec<Term>,
    /// The model in words.
    pub model_text: String,
    /// Design replicates of each (distinct) run.
    pub replicates: Vec<usize>,
    /// The coded half-width of the region explored, per coordinate (alpha for a CCD, else 1).
    pub region: f64,
    /// Whether the model is the full quadratic (stationary point and canonical analysis).
    pub quadratic: bool,
    /// For a blocked design: the index of the `block` factor the plan appends after the study's
    /// factors (a categorical effect fitted first, not ranked among the factors).
    pub block: Option<usize>,
}

impl DesignModel {
    /// Whether plan factor `f` is the block factor rather than one of the study's factors.
    pub fn is_block(&self, f: usize) -> bool {
        self.block == Some(f)
    }
    /// The study's own factors among the plan's `n` (the block factor, last, left out).
    pub fn factor_count(&self, n: usize) -> usize {
        self.block.map_or(n, |b| b.min(n))
    }

    /// A term's name in the study's factor names (`velocity_m_s`, `velocity_m_s^2`,
    /// `nose:velocity_m_s`, `curvature`).
    pub fn term_name(&self, t: Term, factors: &[ResolvedFactor]) -> String {
        match t {
            Term::Main(f) => factors[f].name.clone(),
            Term::Square(f) => format!("{}^2", factors[f].name),
            Term::Product(a, b) => format!("{}:{}", factors[a].name, factors[b].name),
            Term::Curvature => "curvature".into(),
        }
    }
}

/// What a kind builds: the factors with the levels the design uses, the distinct runs, the
/// model and the design's notes.
pub(super) struct Built {
    /// Factors with the natural levels that occur, in ascending order for numeric ones.
    pub factors: Vec<ResolvedFactor>,
    /// The design's name.
    pub array: String,
    /// Level index of each factor in each distinct run.
    pub runs: Vec<Vec<usize>>,
    /// The model.
    pub model: DesignModel,
    /// Notes for the report.
    pub warnings: Vec<String>,
}

/// The `[design]` keys other than `kind` and where each applies.
const KEYS: [(&str, &[DesignKind]); 13] = {
    use DesignKind::*;
    [
        ("array", &[Array]),
        ("interactions", &[Array, Fractional, Optimal, Dsd]),
        ("runs", &[Fractional, Optimal]),
        ("generators", &[Fractional]),
        ("resolution", &[Fractional]),
        ("center", &[Fractional, Ccd, Bbd]),
        ("alpha", &[Ccd]),
        ("levels_at", &[Ccd]),
        ("criterion", &[Optimal]),
        ("exclude", &[Optimal]),
        ("blocks", &[Fractional, Ccd]),
        ("fold_over", &[Fractional]),
        ("fold_over_block", &[Fractional]),
    ]
};

/// Refuses a `[design]` key given for a kind it does not apply to (also `starts`).
pub(super) fn check_keys(study: &Study) -> Result<(), StudyError> {
    let d = &study.spec.design;
    let given = [
        d.array.is_some(),
        !d.interactions.is_empty(),
        d.runs.is_some(),
        d.generators.is_some(),
        d.resolution.is_some(),
        d.center.is_some(),
        d.alpha.is_some(),
        d.levels_at.is_some(),
        d.criterion.is_some(),
        !d.exclude.is_empty(),
        d.blocks.is_some(),
        d.fold_over.is_some(),
        d.fold_over_block.is_some(),
    ];
    let mut keys: Vec<(&str, &[DesignKind], bool)> = KEYS
        .iter()
        .zip(given)
        .map(|((k, kinds), g)| (*k, *kinds, g))
        .collect();
    keys.push(("starts", &[DesignKind::Optimal], d.starts.is_some()));
    for (key, kinds, g) in keys {
        if g && !kinds.contains(&d.kind) {
            return Err(key_error(
                study,
                key,
                format!(
                    "`{key}` does not apply to kind = \"{}\" (it applies to {})",
                    d.kind.name(),
                    kinds
                        .iter()
                        .map(|k| k.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    if d.kind == DesignKind::Array && d.array.is_none() {
        return Err(study.invalid(
            "design.array",
            "[design]",
            "kind = \"array\" (the default) needs `array = \"NAME\"` (a catalogue name, \"auto\" or \"full\"), or name another kind: fractional, ccd, bbd, optimal, dsd",
        ));
    }
    Ok(())
}

/// An error at `[design] key`, with the key's line.
fn key_error(study: &Study, key: &str, message: String) -> StudyError {
    let full = format!("design.{key}");
    StudyError::Invalid {
        path: study.origin.clone(),
        line: super::spec::key_line(&study.text, &full)
            .or_else(|| super::spec::line_of(&study.text, "[design]")),
        key: full,
        message,
    }
}

/// A design-engine error at `[design] key`.
fn engine_error<'a>(
    study: &'a Study,
    key: &str,
) -> impl Fn(crate::design::DesignError) -> StudyError + 'a {
    let key = key.to_string();
    move |e| key_error(study, &key, e.to_string())
}

/// The error for a factor's levels that the design kind cannot take (`factor.levels` of the
/// named factor), with the message `why`.
fn levels_error(study: &Study, f: &ResolvedFactor, why: String) -> StudyError {
    study.invalid("factor.levels", &format!("\"{}\"", f.name), why)
}

/// The numeric values of a factor's levels, or an error naming the factor and the kind.
fn numeric_levels(study: &Study, f: &ResolvedFactor, what: &str) -> Result<Vec<f64>, StudyError> {
    f.levels
        .iter()
        .map(|l| l.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<Vec<f64>>>()
        .ok_or_else(|| {
            levels_error(
                study,
                f,
                format!(
                    "factor '{}': {what} needs numeric levels, got {}",
                    f.name,
                    f.levels.join(", ")
                ),
            )
        })
}

/// Decimals of a number as written (`800` 0, `12.5` 1).
fn decimals(text: &str) -> usize {
    text.trim().split_once('.').map_or(0, |(_, d)| {
        d.chars().take_while(char::is_ascii_digit).count()
    })
}

/// One numeric factor of a coded design: its coding and its written levels.
struct NumericFactor {
    coding: FactorCoding,
    written: Vec<(f64, String)>,
    digits: usize,
}

impl NumericFactor {
    /// The low/high levels of `f`, coded at +-`at` (1 for the cube, alpha for axial levels).
    fn low_high(
        study: &Study,
        f: &ResolvedFactor,
        what: &str,
        at: f64,
    ) -> Result<Self, StudyError> {
        let v = numeric_levels(study, f, what)?;
        if v.len() != 2 || v[0] == v[1] {
            return Err(levels_error(study, f, format!(
                    "factor '{}': {what} needs two levels, the low and the high (coded -1 and +1), got {}",
                    f.name,
                    f.levels.len()
                ),
            ));
        }
        let (lo, hi) = (v[0].min(v[1]), v[0].max(v[1]));
        Ok(Self {
            coding: FactorCoding::Numeric {
                centre: (lo + hi) / 2.0,
                half_range: (hi - lo) / 2.0 / at,
            },
            written: v.into_iter().zip(f.levels.iter().cloned()).collect(),
            digits: f.levels.iter().map(|l| decimals(l)).max().unwrap_or(0) + 2,
        })
    }

    /// The label of coded value `c`: a written level when it is one, else the natural value
    /// rounded to `digits` decimals.
    fn label(&self, c: f64) -> String {
        let FactorCoding::Numeric { centre, half_range } = self.coding else {
            unreachable!("numeric factors only")
        };
        let v = centre + half_range * c;
        if let Some((_, t)) = self
            .written
            .iter()
            .find(|(w, _)| (w - v).abs() <= 1e-9 * w.abs().max(1.0))
        {
            return t.clone();
        }
        let s = format!("{v:.*}", self.digits);
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        };
        if s == "-0" {
            "0".into()
        } else {
            s
        }
    }
}

/// The factors with the levels a coded design uses, its distinct runs (level indices) and the
/// design replicates of each.
type CodedRuns = (Vec<ResolvedFactor>, Vec<Vec<usize>>, Vec<usize>);

/// Builds the study's design of a coded kind from a coded matrix (rows of runs, one column per
/// factor): every factor numeric (`numeric[f]`), or two-level categorical (-1 the first level,
/// +1 the second) where `numeric[f]` is `None`.
fn from_coded(
    study: &Study,
    factors: &[ResolvedFactor],
    numeric: &[Option<NumericFactor>],
    coded: &[Vec<f64>],
    block: Option<&[usize]>,
) -> Result<CodedRuns, StudyError> {
    let mut out: Vec<ResolvedFactor> = Vec::new();
    let mut labels: Vec<Vec<String>> = vec![Vec::new(); coded.len()];
    for (f, fac) in factors.iter().enumerate() {
        let col: Vec<String> = coded
            .iter()
            .map(|row| match &numeric[f] {
                Some(n) => n.label(row[f]),
                None => fac.levels[usize::from(row[f] > 0.0)].clone(),
            })
            .collect();
        let mut levels: Vec<String> = Vec::new();
        for l in &col {
            if !levels.contains(l) {
                levels.push(l.clone());
            }
        }
        if numeric[f].is_some() {
            levels.sort_by(|a, b| {
                let (x, y) = (
                    a.parse::<f64>().unwrap_or(0.0),
                    b.parse::<f64>().unwrap_or(0.0),
                );
                x.total_cmp(&y)
            });
            if matches!(
                fac.model,
                Some(ModelRole::VelocityMS | ModelRole::DiameterMm)
            ) {
                if let Some(bad) = levels
                    .iter()
                    .find(|l| l.parse::<f64>().map_or(true, |v| v <= 0.0))
                {
                    return Err(levels_error(study, fac, format!("factor '{}': the design puts it at {bad}, which the model cannot take (not a positive number); narrow the levels or lower alpha", fac.name),
                    ));
                }
            }
        } else {
            levels = fac.levels.clone();
        }
        for (r, l) in col.into_iter().enumerate() {
            labels[r].push(l);
        }
        out.push(ResolvedFactor {
            levels,
            ..fac.clone()
        });
    }
    if let Some(b) = block {
        out.push(block_factor(study, factors, b)?);
        for (r, &x) in b.iter().enumerate() {
            labels[r].push(x.to_string());
        }
    }
    let mut runs: Vec<Vec<usize>> = Vec::new();
    let mut replicates: Vec<usize> = Vec::new();
    for row in &labels {
        let idx: Vec<usize> = row
            .iter()
            .zip(&out)
            .map(|(l, f)| {
                f.levels
                    .iter()
                    .position(|x| x == l)
                    .expect("the label is one of the levels")
            })
            .collect();
        match runs.iter().position(|r| *r == idx) {
            Some(p) => replicates[p] += 1,
            None => {
                runs.push(idx);
                replicates.push(1);
            }
        }
    }
    Ok((out, runs, replicates))
}

/// The `block` factor of a blocked design (levels 1..=B, data column `block`), refused when a
/// study factor already has that name or column.
fn block_factor(
    study: &Study,
    factors: &[ResolvedFactor],
    block: &[usize],
) -> Result<ResolvedFactor, StudyError> {
    if let Some(f) = factors
        .iter()
        .find(|f| f.name == BLOCK || f.column == BLOCK)
    {
        return Err(key_error(study, "blocks", format!("the design has blocks, which the run sheet and the data name `{BLOCK}`, but factor '{}' already uses that name: rename it", f.name)));
    }
    let n = block.iter().copied().max().unwrap_or(1);
    Ok(ResolvedFactor {
        name: BLOCK.into(),
        levels: (1..=n).map(|b| b.to_string()).collect(),
        model: None,
        column: BLOCK.into(),
    })
}

/// The name (and data column) of the block factor.
pub const BLOCK: &str = crate::design::runsheet::DESIGN_BLOCK;

/// Resolves a design of kind other than `array` for the checked `factors` and the requested
/// `interactions` (factor index pairs).
pub(super) fn build(
    study: &Study,
    factors: &[ResolvedFactor],
    interactions: &[(usize, usize)],
) -> Result<Built, StudyError> {
    match study.spec.design.kind {
        DesignKind::Fractional => fraction::fraction(study, factors, interactions),
        DesignKind::Ccd | DesignKind::Bbd => surface(study, factors),
        DesignKind::Optimal => optimal_design(study, factors, interactions),
        DesignKind::Dsd => screening(study, factors, interactions),
        DesignKind::Array => unreachable!("arrays are resolved by resolve::plan"),
    }
}

fn codings(numeric: &[Option<NumericFactor>]) -> Vec<FactorCoding> {
    numeric
        .iter()
        .map(|n| n.as_ref().map_or(FactorCoding::Categorical, |n| n.coding))
        .collect()
}

fn main_terms(k: usize) -> Vec<Term> {
    (0..k).map(Term::Main).collect()
}

fn list(items: &[String]) -> String {
    match items.len() {
        0 => String::new(),
        1 => items[0].clone(),
        n => format!("{} and {}", items[..n - 1].join(", "), items[n - 1]),
    }
}

/// The CCD's axial distance from `alpha` (default rotatable) and `blocks`: `blocks = 2` is the
/// orthogonally blocked CCD (Montgomery, DAE section 11.4.3; Box & Draper): a factorial block
/// and an axial block, each with centre runs, at the alpha that makes the block effect
/// orthogonal to the quadratic model. So `blocks = 2` implies `alpha = "orthogonal"` and is
/// refused with any other alpha, and `alpha = "orthogonal"` means the two blocks.
fn alpha_of(study: &Study) -> Result<(rsm::Alpha, Option<f64>), StudyError> {
    let d = &study.spec.design;
    let named = |n: &str| matches!(&d.alpha, Some(AlphaSpec::Named(x)) if x == n);
    match (d.blocks, named("orthogonal")) {
        (None | Some(1), false) => {}
        (None | Some(2), true) => return Ok((rsm::Alpha::Orthogonal, None)),
        (Some(2), false) if d.alpha.is_none() => return Ok((rsm::Alpha::Orthogonal, None)),
        (Some(1), true) => return Err(key_error(study, "blocks", "blocks = 1 with alpha = \"orthogonal\": the orthogonal alpha is that of the CCD in two blocks (factorial and axial); remove `blocks` or choose another alpha".into())),
        (Some(2), false) => return Err(key_error(study, "blocks", "blocks = 2 splits a CCD into its factorial and axial blocks, whose block effect is orthogonal to the quadratic only at alpha = \"orthogonal\" (Montgomery, DAE 11.4.3): remove `alpha` or set it to \"orthogonal\"".into())),
        (Some(n), _) => return Err(key_error(study, "blocks", format!("blocks = {n}: a CCD here takes 1 block or 2 (the factorial and axial blocks, orthogonal alpha)"))),
    }
    match &d.alpha {
        None => Ok((rsm::Alpha::Rotatable, None)),
        Some(AlphaSpec::Named(n)) => match n.as_str() {
            "rotatable" => Ok((rsm::Alpha::Rotatable, None)),
            "face" => Ok((rsm::Alpha::Face, None)),
            other => Err(key_error(study, "alpha", format!("alpha = \"{other}\": expected \"rotatable\", \"face\", \"orthogonal\" or a number"))),
        },
        Some(AlphaSpec::Value(a)) if a.is_finite() && *a > 0.0 && *a <= 10.0 => Ok((rsm::Alpha::Face, Some(*a))),
        Some(AlphaSpec::Value(a)) => Err(key_error(study, "alpha", format!("alpha = {a}: expected a number above 0 and at most 10"))),
    }
}

/// Centre runs of a surface design in block `b`.
fn centre_in(sd: &rsm::SurfaceDesign, b: usize) -> usize {
    sd.matrix
        .iter()
        .zip(&sd.block)
        .filter(|(r, &x)| x == b && r.iter().all(|v| *v == 0.0))
        .count()
}

/// A central composite or Box-Behnken design on the factors' low/high levels.
fn surface(study: &Study, factors: &[ResolvedFactor]) -> Result<Built, StudyError> {
    let d = &study.spec.design;
    let k = factors.len();
    let ccd = d.kind == DesignKind::Ccd;
    let mut blocked = false;
    let (mut sd, what) = if ccd {
        let (alpha, value) = alpha_of(study)?;
        blocked = alpha == rsm::Alpha::Orthogonal;
        let center = d.center.unwrap_or_else(|| rsm::default_ccd_center(k));
        let mut sd = rsm::ccd(k, alpha, center).map_err(engine_error(study, "center"))?;
        if let Some(a) = value {
            // Axial runs are the rows with one non-zero coordinate (a face CCD has them at 1).
            for row in &mut sd.matrix {
                if row.iter().filter(|v| **v != 0.0).count() == 1 {
                    row.iter_mut().for_each(|v| *v *= a);
                }
            }
            sd.alpha = a;
        }
        (sd, "a central composite design")
    } else {
        let center = d.center.unwrap_or_else(|| rsm::default_bbd_center(k));
        (
            rsm::bbd(k, center).map_err(engine_error(study, "center"))?,
            "a Box-Behnken design",
        )
    };
    let at = if d.levels_at == Some(LevelsAt::Axial) {
        sd.alpha
    } else {
        1.0
    };
    let numeric: Vec<Option<NumericFactor>> = factors
        .iter()
        .map(|f| NumericFactor::low_high(study, f, what, at).map(Some))
        .collect::<Result<_, _>>()?;
    let (out, runs, replicates) = from_coded(
        study,
        factors,
        &numeric,
        &sd.matrix,
        blocked.then_some(sd.block.as_slice()),
    )?;
    sd.runs = sd.matrix.len();
    let mut terms = if blocked {
        vec![Term::Main(k)]
    } else {
        Vec::new()
    };
    terms.extend(main_terms(k));
    terms.extend((0..k).map(Term::Square));
    for i in 0..k {
        for j in (i + 1)..k {
            terms.push(Term::Product(i, j));
        }
    }
    let model_text = format!(
        "{}the full quadratic in coded units: intercept, {k} linear, {k} square and {} cross-product terms",
        if blocked {
            "a block effect (2 blocks, 1 df, fitted first) and "
        } else {
            ""
        },
        k * (k - 1) / 2
    );
    let kind_text = surface_kind_text(d, &sd, ccd, blocked, k);
    let coding_text = factors
        .iter()
        .zip(&numeric)
        .map(|(f, n)| match n.as_ref().map(|n| n.coding) {
            Some(FactorCoding::Numeric { centre, half_range }) => format!(
                "{} = {} + {} x",
                f.name,
                crate::report::fmt_num(centre),
                crate::report::fmt_num(half_range)
            ),
            _ => f.name.clone(),
        })
        .collect::<Vec<_>>()
        .join("; ");
    let properties = vec![
        ("design".to_string(), kind_text),
        ("runs".to_string(), sd.runs.to_string()),
        (
            "coding (natural = centre + half-range x coded)".to_string(),
            coding_text,
        ),
        (
            "factor levels are".to_string(),
            if at == 1.0 {
                "the cube points (coded -1 and +1)".into()
            } else {
                "the axial points (coded -alpha and +alpha)".into()
            },
        ),
        ("model".to_string(), model_text.clone()),
    ];
    let name = if ccd {
        format!(
            "CCD, {} runs, alpha {}",
            sd.runs,
            crate::report::fmt_num(sd.alpha)
        )
    } else {
        format!("Box-Behnken, {} runs", sd.runs)
    };
    Ok(Built {
        factors: out,
        array: name,
        runs,
        warnings: Vec::new(),
        model: DesignModel {
            kind: d.kind,
            properties,
            aliases: Vec::new(),
            coding: {
                let mut c = codings(&numeric);
                if blocked {
                    c.push(FactorCoding::Categorical);
                }
                c
            },
            terms,
            model_text,
            replicates,
            region: if ccd { sd.alpha.max(1.0) } else { 1.0 },
            quadratic: true,
            block: blocked.then_some(k),
        },
    })
}

/// The design's description in the report: its kind, run counts and axial distance, with
/// the blocking of an orthogonally blocked CCD.
fn surface_kind_text(
    d: &super::spec::DesignSpec,
    sd: &rsm::SurfaceDesign,
    ccd: bool,
    blocked: bool,
    k: usize,
) -> String {
    if ccd {
        format!(
            "central composite, {} cube + {} axial + {} centre runs, alpha = {}{}",
            sd.runs - 2 * k - sd.center,
            2 * k,
            sd.center,
            crate::report::fmt_num(sd.alpha),
            match &d.alpha {
                Some(AlphaSpec::Value(_)) => " (given)".to_string(),
                _ if blocked => format!(
                    " (orthogonal blocking: block 1 the {} cube and {} centre runs, block 2 the {} axial and {} centre runs)",
                    sd.block.iter().filter(|&&b| b == 1).count() - centre_in(sd, 1),
                    centre_in(sd, 1),
                    2 * k,
                    centre_in(sd, 2)
                ),
                Some(AlphaSpec::Named(n)) => format!(" ({n})"),
                None => " (rotatable)".to_string(),
            }
        )
    } else {
        format!(
            "Box-Behnken, {} edge-midpoint + {} centre runs",
            sd.runs - sd.center,
            sd.center
        )
    }
}

fn pair_terms(factors: &[ResolvedFactor], interactions: &[(usize, usize)]) -> (Vec<Term>, String) {
    let pairs: Vec<(usize, usize)> = interactions
        .iter()
        .map(|&(a, b)| (a.min(b), a.max(b)))
        .collect();
    let mut terms = main_terms(factors.len());
    terms.extend(pairs.iter().map(|&(a, b)| Term::Product(a, b)));
    let names: Vec<String> = pairs
        .iter()
        .map(|&(a, b)| format!("{}:{}", factors[a].name, factors[b].name))
        .collect();
    let text = if names.is_empty() {
        "main effects".to_string()
    } else {
        format!(
            "main effects and the requested interaction{} {}",
            if names.len() > 1 { "s" } else { "" },
            list(&names)
        )
    };
    (terms, text)
}

/// A D- or I-optimal design over the full factorial of the levels less the exclusions.
fn optimal_design(
    study: &Study,
    factors: &[ResolvedFactor],
    interactions: &[(usize, usize)],
) -> Result<Built, StudyError> {
    let d = &study.spec.design;
    let runs = d.runs.ok_or_else(|| {
        study.invalid(
            "design.runs",
            "[design]",
            "kind = \"optimal\" needs `runs = N`",
        )
    })?;
    let ofs: Vec<optimal::OptFactor> = factors
        .iter()
        .map(|f| {
            let numeric: Option<Vec<f64>> = f
                .levels
                .iter()
                .map(|l| l.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
                .collect();
            optimal::OptFactor {
                name: f.name.clone(),
                levels: f.levels.clone(),
                numeric,
            }
        })
        .collect();
    let exclusions = d
        .exclude
        .iter()
        .map(|e| optimal::Exclusion::parse(e, &ofs))
        .collect::<Result<Vec<_>, _>>()
        .map_err(engine_error(study, "exclude"))?;
    let starts = d.starts.unwrap_or(20);
    if !(1..=optimal::MAX_STARTS).contains(&starts) {
        return Err(key_error(
            study,
            "starts",
            format!("starts = {starts}: expected 1 to {}", optimal::MAX_STARTS),
        ));
    }
    if runs > optimal::MAX_RUNS {
        return Err(key_error(
            study,
            "runs",
            format!("runs = {runs}: expected at most {}", optimal::MAX_RUNS),
        ));
    }
    let req = optimal::Request {
        factors: ofs.clone(),
        exclusions,
        runs,
        model: optimal::Model::Main,
        criterion: d.criterion.unwrap_or(optimal::Criterion::D),
        seed: study.spec.study.seed.unwrap_or(1),
        starts,
    };
    let pairs: Vec<(usize, usize)> = interactions
        .iter()
        .map(|&(a, b)| (a.min(b), a.max(b)))
        .collect();
    let od = optimal::optimal_with_pairs(&req, &pairs).map_err(engine_error(study, "runs"))?;
    let mut runs_idx: Vec<Vec<usize>> = Vec::new();
    let mut replicates = Vec::new();
    for p in &od.points {
        match runs_idx.iter().position(|r| r == p) {
            Some(i) => replicates[i] += 1,
            None => {
                runs_idx.push(p.clone());
                replicates.push(1);
            }
        }
    }
    let coding = ofs
        .iter()
        .map(|f| match &f.numeric {
            Some(v) => {
                let (lo, hi) = v
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                        (a.min(x), b.max(x))
                    });
                FactorCoding::Numeric {
                    centre: (lo + hi) / 2.0,
                    half_range: ((hi - lo) / 2.0).max(f64::MIN_POSITIVE),
                }
            }
            None => FactorCoding::Categorical,
        })
        .collect();
    let (terms, model_text) = pair_terms(factors, interactions);
    let crit = match req.criterion {
        optimal::Criterion::D => "D",
        optimal::Criterion::I => "I",
    };
    let properties = vec![
        ("design".to_string(), format!("{crit}-optimal exact design, {runs} runs ({} distinct points), modified Fedorov exchange, {starts} seeded starts (seed {})", runs_idx.len(), req.seed)),
        ("candidate set".to_string(), format!("{} points (the full factorial of the levels{})", od.candidates, if d.exclude.is_empty() { String::new() } else { format!(" less: {}", d.exclude.join(" | ")) })),
        ("D-efficiency".to_string(), crate::report::fmt_num(od.d_efficiency)),
        ("I-criterion (average prediction variance / sigma^2)".to_string(), crate::report::fmt_num(od.i_criterion)),
        ("scaled prediction variance N x'(X'X)^-1 x over the candidates".to_string(), format!("min {}, mean {}, max {}", crate::report::fmt_num(od.prediction_variance.min), crate::report::fmt_num(od.prediction_variance.mean), crate::report::fmt_num(od.prediction_variance.max))),
        ("model".to_string(), model_text.clone()),
    ];
    let mut warnings = Vec::new();
    if runs_idx.len() < runs {
        warnings.push(format!("the optimal design repeats points: {runs} runs at {} distinct points; with the model as the response source each distinct point is computed once", runs_idx.len()));
    }
    Ok(Built {
        factors: factors.to_vec(),
        array: format!("{crit}-optimal, {runs} runs"),
        runs: runs_idx,
        warnings,
        model: DesignModel {
            kind: DesignKind::Optimal,
            properties,
            aliases: Vec::new(),
            coding,
            terms,
            model_text,
            replicates,
            region: 1.0,
            quadratic: false,
            block: None,
        },
    })
}

/// A definitive screening design: numeric factors with two levels (the middle is their
/// midpoint) or three (low, middle, high).
fn screening(
    study: &Study,
    factors: &[ResolvedFactor],
    interactions: &[(usize, usize)],
) -> Result<Built, StudyError> {
    let k = factors.len();
    let m = dsd::dsd(k).map_err(|e| study.invalid("factor", "[[factor]]", e.to_string()))?;
    let coded: Vec<Vec<f64>> = m
        .into_iter()
        .map(|r| r.into_iter().map(f64::from).collect())
        .collect();
    let mut numeric = Vec::new();
    let mut three: Vec<Option<Vec<String>>> = Vec::new();
    for f in factors {
        let v = numeric_levels(study, f, "a definitive screening design")?;
        match v.len() {
            2 => {
                numeric.push(Some(NumericFactor::low_high(
                    study,
                    f,
                    "a definitive screening design",
                    1.0,
                )?));
                three.push(None);
            }
            3 if v[0] < v[1] && v[1] < v[2] => {
                let lh = ResolvedFactor {
                    levels: vec![f.levels[0].clone(), f.levels[2].clone()],
                    ..f.clone()
                };
                numeric.push(Some(NumericFactor::low_high(
                    study,
                    &lh,
                    "a definitive screening design",
                    1.0,
                )?));
                three.push(Some(f.levels.clone()));
            }
            _ => {
                return Err(levels_error(study, f, format!("factor '{}': a definitive screening design needs two levels (low, high) or three ascending (low, middle, high), got {}", f.name, f.levels.join(", "))));
            }
        }
    }
    let (mut out, runs, replicates) = from_coded(study, factors, &numeric, &coded, None)?;
    // A written middle level replaces the computed midpoint.
    for (f, t) in three.iter().enumerate() {
        if let Some(levels) = t {
            let mid = numeric[f].as_ref().map(|n| n.label(0.0)).expect("numeric");
            let at = out[f].levels.iter().position(|l| *l == mid);
            if let Some(at) = at {
                out[f].levels[at] = levels[1].clone();
            }
        }
    }
    let (terms, model_text) = pair_terms(factors, interactions);
    let properties = vec![
        ("design".to_string(), format!("definitive screening design (Jones & Nachtsheim 2011), {} runs: conference-matrix fold-over plus one centre run", coded.len())),
        ("properties".to_string(), "main effects orthogonal to each other and to every two-factor interaction and square".to_string()),
        ("model".to_string(), model_text.clone()),
    ];
    Ok(Built {
        factors: out,
        array: format!("definitive screening, {} runs", coded.len()),
        runs,
        warnings: Vec::new(),
        model: DesignModel {
            kind: DesignKind::Dsd,
            properties,
            aliases: Vec::new(),
            coding: codings(&numeric),
            terms,
            model_text,
            replicates,
            region: 1.0,
            quadratic: false,
            block: None,
        },
    })
}
