//! The `fractional` kind of a study: the two-level fraction by `runs` (minimum aberration) or
//! `generators`, optionally followed by its fold-over (`fold_over = "full"` or a factor name)
//! and split into blocks (`blocks = N`, `fold_over_block`), with the model it supports: main
//! effects plus the two-factor interactions that are clear of main effects, of other
//! two-factor interactions and of blocks. The generators, defining relation, resolution and
//! aliases are those of the design fired (the fold-over included), from the design engine.

use super::{
    codings, engine_error, from_coded, key_error, levels_error, list, main_terms, numeric_levels,
    Built, DesignModel, NumericFactor, Term,
};
use crate::design::fold::{self, Fold};
use crate::design::fractional::{self, Blocking, Fraction};
use crate::design::rsm;
use crate::study::resolve::ResolvedFactor;
use crate::study::spec::DesignKind;
use crate::study::{Study, StudyError};

/// The fraction named by `runs` or `generators`.
fn choose(study: &Study, k: usize) -> Result<Fraction, StudyError> {
    let d = &study.spec.design;
    match (&d.generators, d.runs) {
        (Some(_), Some(_)) | (None, None) => Err(key_error(study, if d.runs.is_some() { "runs" } else { "generators" }, "kind = \"fractional\" takes either `runs` (the minimum-aberration fraction) or `generators` (e.g. [\"D = ABC\"]), not both and not neither".into())),
        (Some(g), None) => fractional::from_generators(k, g).map_err(engine_error(study, "generators")),
        (None, Some(n)) => fractional::minimum_aberration(k, n).map_err(engine_error(study, "runs")),
    }
}

/// The fold-over the study asks for: `"full"` or a factor's name.
fn fold_of(study: &Study, factors: &[ResolvedFactor]) -> Result<Option<Fold>, StudyError> {
    let d = &study.spec.design;
    let Some(text) = &d.fold_over else {
        if d.fold_over_block.is_some() {
            return Err(key_error(
                study,
                "fold_over_block",
                "`fold_over_block` applies only with `fold_over`".into(),
            ));
        }
        return Ok(None);
    };
    if text == "full" {
        return Ok(Some(Fold::Full));
    }
    match factors.iter().position(|f| f.name == *text) {
        Some(i) => Ok(Some(Fold::Factor(i))),
        None => Err(key_error(
            study,
            "fold_over",
            format!(
                "fold_over = \"{text}\": expected \"full\" (every sign reversed) or a factor's name ({})",
                factors
                    .iter()
                    .map(|f| f.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )),
    }
}

/// The blocking of the design fired: with a fold-over fired as its own block (the default),
/// `blocks` (default 2) counts the fold's two halves and any split within them.
fn blocking_of(
    study: &Study,
    design: &Fraction,
    folded: bool,
) -> Result<Option<Blocking>, StudyError> {
    let d = &study.spec.design;
    let fold_block = folded && d.fold_over_block.unwrap_or(true);
    let blocks = d.blocks.unwrap_or(if fold_block { 2 } else { 1 });
    if blocks == 0 || (fold_block && blocks == 1) {
        return Err(key_error(study, "blocks", format!("blocks = {blocks}: expected a power of 2 of at least {} (set fold_over_block = false to fire the fold-over in the same block)", if fold_block { 2 } else { 1 })));
    }
    if blocks == 1 {
        return Ok(None);
    }
    let forced: Vec<u32> = if fold_block {
        vec![fold::half_generator(design)]
    } else {
        Vec::new()
    };
    fractional::block_with(design, blocks, &forced)
        .map(Some)
        .map_err(engine_error(study, "blocks"))
}

/// The factors' letters as their study names (`AB` as `nose:velocity_m_s`).
fn name_of(factors: &[ResolvedFactor], letters: &str) -> String {
    letters
        .chars()
        .map(|c| factors[letter_index(c)].name.clone())
        .collect::<Vec<_>>()
        .join(":")
}

fn letter_index(c: char) -> usize {
    fractional::LETTERS
        .iter()
        .position(|&l| l == c)
        .expect("a factor letter")
}

/// The pair of factor indices of a two-letter effect.
fn pair_of(effect: &str) -> (usize, usize) {
    let v: Vec<usize> = effect.chars().map(letter_index).collect();
    (v[0].min(v[1]), v[0].max(v[1]))
}

/// The two-level factors, numeric where every level is a number.
fn numeric_factors(
    study: &Study,
    factors: &[ResolvedFactor],
    center: usize,
) -> Result<Vec<Option<NumericFactor>>, StudyError> {
    let mut numeric = Vec::new();
    for fac in factors {
        if fac.levels.len() != 2 {
            return Err(levels_error(
                study,
                fac,
                format!(
                    "factor '{}': a two-level fraction needs two levels, got {}",
                    fac.name,
                    fac.levels.len()
                ),
            ));
        }
        let all_numeric = numeric_levels(study, fac, "a fraction").is_ok();
        if center > 0 && !all_numeric {
            return Err(key_error(study, "center", format!("centre runs need every factor numeric (the centre is the midpoint of low and high); factor '{}' has levels {}", fac.name, fac.levels.join(", "))));
        }
        numeric.push(if all_numeric {
            Some(NumericFactor::low_high(study, fac, "a fraction", 1.0)?)
        } else {
            None
        });
    }
    Ok(numeric)
}

/// The two-factor interactions the model holds: clear of main effects, of every other
/// two-factor interaction and of blocks; a requested one that is not is refused.
fn clear_pairs(
    study: &Study,
    factors: &[ResolvedFactor],
    design: &Fraction,
    blocking: Option<&Blocking>,
    interactions: &[(usize, usize)],
) -> Result<Vec<(usize, usize)>, StudyError> {
    let sets = design.aliases();
    let confounded: Vec<(usize, usize)> = blocking
        .map(|b| b.confounded_two_factor.iter().map(|e| pair_of(e)).collect())
        .unwrap_or_default();
    let clear: Vec<(usize, usize)> = sets
        .iter()
        .filter(|a| a.effect.len() == 2 && a.aliases.iter().all(|x| x.len() > 2))
        .map(|a| pair_of(&a.effect))
        .filter(|p| !confounded.contains(p))
        .collect();
    for &(a, b) in interactions {
        let key = (a.min(b), a.max(b));
        if clear.contains(&key) {
            continue;
        }
        let pair = format!("{}:{}", factors[key.0].name, factors[key.1].name);
        let why = if confounded.contains(&key) {
            "confounded with blocks".to_string()
        } else {
            let set = sets
                .iter()
                .find(|s| s.effect.len() == 2 && pair_of(&s.effect) == key);
            format!(
                "aliased with {}",
                set.map(|s| s
                    .aliases
                    .iter()
                    .filter(|x| x.len() <= 2)
                    .map(|x| name_of(factors, x))
                    .collect::<Vec<_>>()
                    .join(", "))
                    .unwrap_or_default()
            )
        };
        return Err(study.invalid("design.interactions", &format!("\"{}\"", factors[a].name), format!(
            "the interaction {pair} is not clear in this fraction ({why}); the model of a fraction holds main effects and the clear two-factor interactions only: choose other generators, more runs, another fold-over or fewer blocks"
        )));
    }
    Ok(clear)
}

/// The model's terms and the model in words.
fn model_of(
    factors: &[ResolvedFactor],
    design: &Fraction,
    clear: &[(usize, usize)],
    blocking: Option<&Blocking>,
    center: usize,
) -> (Vec<Term>, String) {
    let k = factors.len();
    let mut terms = Vec::new();
    let mut text = String::new();
    if let Some(b) = blocking {
        terms.push(Term::Main(k));
        text.push_str(&format!(
            "a block effect ({} blocks, {} df, fitted first), ",
            b.blocks,
            b.blocks - 1
        ));
    }
    terms.extend(main_terms(k));
    terms.extend(clear.iter().map(|&(a, b)| Term::Product(a, b)));
    let names: Vec<String> = clear
        .iter()
        .map(|&(a, b)| format!("{}:{}", factors[a].name, factors[b].name))
        .collect();
    text.push_str(&if names.is_empty() {
        match design.resolution() {
            Some(3) => "main effects only (resolution III: main effects are aliased with two-factor interactions, so a large interaction biases them)".to_string(),
            Some(_) if blocking.is_some() => "main effects only (no two-factor interaction is clear: each is aliased with another or with blocks)".to_string(),
            Some(_) => "main effects only (no two-factor interaction is clear: each is aliased with another)".to_string(),
            None => "main effects only".to_string(),
        }
    } else {
        format!(
            "main effects and the two-factor interaction{} clear of main effects{}: {}",
            if names.len() > 1 { "s" } else { "" },
            if blocking.is_some() {
                ", of every other two-factor interaction and of blocks"
            } else {
                " and of every other two-factor interaction"
            },
            list(&names)
        )
    });
    if let Some(b) = blocking.filter(|b| !b.confounded_two_factor.is_empty()) {
        let lost: Vec<String> = b
            .confounded_two_factor
            .iter()
            .map(|e| name_of(factors, e))
            .collect();
        text.push_str(&format!("; {} confounded with blocks and left out of the model (not estimable apart from the block effect)", list(&lost)));
    }
    if center > 0 {
        terms.push(Term::Curvature);
        text.push_str("; a curvature term (the centre runs against the factorial runs, one degree of freedom)");
    }
    (terms, text)
}

/// What the design fired is: the fraction, its fold-over and its blocks.
struct Fired<'a> {
    base: &'a Fraction,
    design: &'a Fraction,
    fold: Option<&'a Fold>,
    blocking: Option<&'a Blocking>,
    center: usize,
}

/// The design's facts for the report.
fn properties(study: &Study, factors: &[ResolvedFactor], x: &Fired) -> Vec<(String, String)> {
    let (f, g) = (x.base, x.design);
    let k = factors.len();
    let p_of = |h: &Fraction| k - h.runs().trailing_zeros() as usize;
    let mut what = format!("2^({k}-{}) fraction, {} runs", p_of(f), f.runs());
    if let Some(fo) = x.fold {
        what.push_str(&format!(
            ", followed by its {} ({} runs in all: a 2^({k}-{}) design)",
            match fo {
                Fold::Full => "full fold-over (every sign reversed)".to_string(),
                Fold::Factor(j) =>
                    format!("fold-over on {} (its signs reversed)", factors[*j].name),
            },
            g.runs(),
            p_of(g)
        ));
    }
    if x.center > 0 {
        what.push_str(&format!(" and {} centre runs", x.center));
    }
    let mut props = vec![
        ("design".to_string(), what),
        (
            "factor letters".to_string(),
            factors
                .iter()
                .zip(fractional::LETTERS)
                .map(|(x, l)| format!("{l} = {}", x.name))
                .collect::<Vec<_>>()
                .join(", "),
        ),
        (
            "generators".to_string(),
            if g.generators().is_empty() {
                "none (full factorial)".into()
            } else {
                g.generators().join(", ")
            },
        ),
        ("defining relation".to_string(), g.defining_relation()),
        (
            "resolution".to_string(),
            g.resolution()
                .map_or("full factorial (no defining word)".into(), |r| {
                    r.to_string()
                }),
        ),
        (
            "wordlength pattern A_1..A_k".to_string(),
            format!("{:?}", g.wordlength_pattern()),
        ),
    ];
    if x.fold.is_some() {
        props.push((
            "before the fold-over".to_string(),
            format!(
                "generators {}; {}; resolution {}",
                f.generators().join(", "),
                f.defining_relation(),
                f.resolution().map_or("-".into(), |r| r.to_string())
            ),
        ));
    }
    if let Some(b) = x.blocking {
        props.push((
            "blocks".to_string(),
            format!(
                "{} blocks{}, generators {}; two-factor interactions confounded with blocks: {}",
                b.blocks,
                if x.fold.is_some() && study.spec.design.fold_over_block.unwrap_or(true) {
                    " (the fold-over fired as its own block)"
                } else {
                    ""
                },
                b.generators.join(", "),
                if b.confounded_two_factor.is_empty() {
                    "none".to_string()
                } else {
                    list(
                        &b.confounded_two_factor
                            .iter()
                            .map(|e| name_of(factors, e))
                            .collect::<Vec<_>>(),
                    )
                }
            ),
        ));
    }
    props.push((
        "chosen".to_string(),
        if study.spec.design.generators.is_some() {
            "by the generators in the study".into()
        } else {
            "minimum aberration for the factors and runs".into()
        },
    ));
    props
}

/// A two-level fraction: by `runs` (the minimum-aberration one) or by `generators`, folded
/// over and blocked as the study says.
pub(super) fn fraction(
    study: &Study,
    factors: &[ResolvedFactor],
    interactions: &[(usize, usize)],
) -> Result<Built, StudyError> {
    let d = &study.spec.design;
    let k = factors.len();
    let center = d.center.unwrap_or(0);
    rsm::check_center("fractional factorial", center).map_err(engine_error(study, "center"))?;
    let f = choose(study, k)?;
    let fo = fold_of(study, factors)?;
    let g = match &fo {
        Some(which) => fold::fold(&f, which).map_err(engine_error(study, "fold_over"))?,
        None => f.clone(),
    };
    if let (Some(want), Some(got)) = (d.resolution, g.resolution()) {
        if got < want {
            return Err(key_error(
                study,
                "resolution",
                format!(
                    "the fraction has resolution {got}, below the {want} asked for ({})",
                    g.defining_relation()
                ),
            ));
        }
    }
    let blocking = blocking_of(study, &g, fo.is_some())?;
    let numeric = numeric_factors(study, factors, center)?;
    let mut coded: Vec<Vec<f64>> = g
        .matrix()
        .into_iter()
        .map(|r| r.into_iter().map(f64::from).collect())
        .collect();
    coded.extend(std::iter::repeat_n(vec![0.0; k], center));
    let block: Option<Vec<usize>> = blocking.as_ref().map(|b| {
        let mut v = b.block_of_run.clone();
        v.extend((0..center).map(|i| 1 + i % b.blocks));
        v
    });
    let (out, runs, replicates) = from_coded(study, factors, &numeric, &coded, block.as_deref())?;
    let aliases: Vec<(String, Vec<String>)> = g
        .aliases()
        .into_iter()
        .map(|a| {
            (
                name_of(factors, &a.effect),
                a.aliases.iter().map(|x| name_of(factors, x)).collect(),
            )
        })
        .collect();
    let clear = clear_pairs(study, factors, &g, blocking.as_ref(), interactions)?;
    let (terms, model_text) = model_of(factors, &g, &clear, blocking.as_ref(), center);
    let fired = Fired {
        base: &f,
        design: &g,
        fold: fo.as_ref(),
        blocking: blocking.as_ref(),
        center,
    };
    let mut properties = properties(study, factors, &fired);
    properties.push(("model".into(), model_text.clone()));
    let res = g.resolution();
    // A fold-over is named by the fraction it was made of and the runs fired (the 2^(4-1)
    // with its mirror image is the full 2^4: "2^(4-1) fraction and its fold-over, 16 runs").
    let p_fired = k - g.runs().trailing_zeros() as usize;
    let array = format!(
        "{}{}{}",
        match fo {
            Some(_) => format!(
                "2^({k}-{}) fraction and its fold-over, {} runs{}",
                k - f.runs().trailing_zeros() as usize,
                g.runs(),
                if p_fired == 0 {
                    " (the full factorial)".to_string()
                } else {
                    String::new()
                }
            ),
            None => format!("2^({k}-{p_fired}) fraction"),
        },
        res.map_or(String::new(), |r| format!(", resolution {r}")),
        blocking
            .as_ref()
            .map_or(String::new(), |b| format!(", {} blocks", b.blocks))
    );
    Ok(Built {
        factors: out,
        array,
        runs,
        warnings: Vec::new(),
        model: DesignModel {
            kind: DesignKind::Fractional,
            properties,
            aliases,
            coding: {
                let mut c = codings(&numeric);
                if blocking.is_some() {
                    c.push(super::FactorCoding::Categorical);
                }
                c
            },
            terms,
            model_text,
            replicates,
            region: 1.0,
            quadratic: false,
            block: blocking.as_ref().map(|_| k),
        },
    })
}
