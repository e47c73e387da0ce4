//! The study's answer: the factors ranked by a stated effect measure with the ties its tests
//! cannot break, and the headline sentence made from that ranking (or, for a study whose
//! analysis is a curve fit, from the fitted curve).
//!
//! The rule. The effect measure is the F ratio of the final ANOVA (the pooled one when terms
//! were pooled): a factor's mean square over the error mean square; a pooled factor is placed by
//! the F its mean square would have against that error. Without any error degrees of freedom
//! there is no F, and the factors are placed by their mean squares, with no test at all.
//! A factor significant at the study's level ranks above every factor that is not. Two
//! significant factors cannot be told apart ("tied") when the ratio of their mean squares,
//! referred to F(df_larger, df_smaller), is not significant at that level (the F test of equal
//! mean squares); two factors that are not significant are always tied. No factor is ever said
//! to matter more than one it is tied with.

use crate::report::{fmt_num, RankEntry, RegressionSection};
use crate::stats::{anova::AnovaTable, f_p_value, range};

/// A p-value for reading: four significant digits, or "< 0.0001".
pub fn p_text(p: f64) -> String {
    let t = crate::report::fmt_p(p);
    if t.starts_with('<') {
        t
    } else {
        format!("= {t}")
    }
}

/// What the ranking is made from.
pub(crate) struct RankingInput<'a> {
    /// The range analysis, with its means on the stated basis.
    pub range: &'a range::RangeAnalysis,
    /// The ANOVA as designed (every term unpooled).
    pub base: &'a AnovaTable,
    /// The final ANOVA (pooled when terms were pooled, else the base).
    pub last: &'a AnovaTable,
    /// The confidence level of the study; the significance level is 1 - level.
    pub level: f64,
}

/// One factor's measure: mean square, df, and whether a test exists.
struct Measure {
    ms: f64,
    df: usize,
}

fn measure(input: &RankingInput<'_>, factor: &str) -> Option<Measure> {
    let row = input
        .last
        .row(factor)
        .filter(|r| r.ms.is_some())
        .or_else(|| input.base.row(factor))?;
    Some(Measure {
        ms: row
            .ms
            .or_else(|| (row.df > 0).then(|| row.ss / row.df as f64))?,
        df: row.df,
    })
}

/// The ranking: one entry per factor of the range analysis, best first.
pub(crate) fn rank(input: &RankingInput<'_>) -> Vec<RankEntry> {
    let alpha = 1.0 - input.level;
    let mut rows: Vec<(RankEntry, Option<Measure>)> = input
        .range
        .factors
        .iter()
        .map(|fr| {
            let m = measure(input, &fr.factor);
            let pooled = input.last.pooled.contains(&fr.factor);
            let last_row = input.last.row(&fr.factor);
            let (f, p) = match last_row.and_then(|r| r.f.zip(r.p)) {
                Some((f, p)) => (Some(f), Some(p)),
                None => (None, None),
            };
            let contribution = input
                .base
                .row(&fr.factor)
                .map(|r| r.percent)
                .filter(|v| v.is_finite());
            (
                RankEntry {
                    factor: fr.factor.clone(),
                    rank: 0,
                    range: fr.range_means,
                    contribution_pct: contribution,
                    f,
                    p,
                    significant: p.is_some_and(|p| p < alpha),
                    pooled,
                    tied_with: Vec::new(),
                    best_level: fr.best_level.clone(),
                },
                m,
            )
        })
        .collect();
    // Significant first, then the larger mean square (the F ratio, all against one error); a
    // factor without one (no df) last.
    rows.sort_by(|a, b| {
        let ka = a.1.as_ref().map_or(f64::NEG_INFINITY, |m| m.ms);
        let kb = b.1.as_ref().map_or(f64::NEG_INFINITY, |m| m.ms);
        b.0.significant
            .cmp(&a.0.significant)
            .then(kb.total_cmp(&ka))
    });
    let tested = input.last.row("Error").is_some_and(|r| r.df > 0);
    let n = rows.len();
    let mut ties = vec![Vec::new(); n];
    for i in 0..n {
        for j in i + 1..n {
            let (big, small) = (&rows[i], &rows[j]);
            let tied = match (tested, big.0.significant, small.0.significant) {
                (false, _, _) => true,
                (true, true, true) => match (&big.1, &small.1) {
                    (Some(a), Some(b)) if b.ms > 0.0 => {
                        f_p_value(a.ms / b.ms, a.df as f64, b.df as f64) >= alpha
                    }
                    _ => false,
                },
                (true, false, false) => true,
                _ => false,
            };
            if tied {
                let (a, b) = (rows[i].0.factor.clone(), rows[j].0.factor.clone());
                ties[i].push(b);
                ties[j].push(a);
            }
        }
    }
    rows.into_iter()
        .zip(ties)
        .enumerate()
        .map(|(k, ((mut e, _), t))| {
            e.rank = k + 1;
            e.tied_with = t;
            e
        })
        .collect()
}

/// The rule in words, for the report.
pub(crate) fn rule_text(input: &RankingInput<'_>) -> String {
    let pct = fmt_num(100.0 * (1.0 - input.level));
    if input.last.row("Error").is_some_and(|r| r.df > 0) {
        format!(
            "Factors are ranked by the F ratio of the {} ANOVA (a pooled factor by the F its mean square would have). A factor significant at the {pct} % level ranks above every one that is not; two significant factors are tied when the F test of their mean squares (larger over smaller) is not significant at that level; factors that are not significant are tied with each other.",
            if input.last.pooled.is_empty() { "designed" } else { "pooled" }
        )
    } else {
        "The design has no error degrees of freedom, so there is no F test: factors are listed by their mean squares, and none can be said to matter more than another.".to_string()
    }
}

/// One factor in words: its F test and its share of the variation, `share` saying what the
/// share is of (`of the variation`, or with the terms that hold the factor).
fn describe(e: &RankEntry, share: &str) -> String {
    let mut parts = Vec::new();
    match (e.f, e.p) {
        (Some(f), Some(p)) => parts.push(format!("F = {}, p {}", fmt_num(f), p_text(p))),
        _ if e.pooled => parts.push("pooled into the error".to_string()),
        _ => {}
    }
    if let Some(c) = e.contribution_pct {
        parts.push(format!("{} % {share}", fmt_num(c)));
    }
    if parts.is_empty() {
        e.factor.clone()
    } else {
        format!("{} ({})", e.factor, parts.join(", "))
    }
}

fn list(items: &[String]) -> String {
    match items.len() {
        0 => String::new(),
        1 => items[0].clone(),
        _ => format!(
            "{} and {}",
            items[..items.len() - 1].join(", "),
            items[items.len() - 1]
        ),
    }
}

/// The headline of a factor-ranking study, made from `ranking` alone (plus the significant
/// interactions and the goal); `share` says what each factor's contribution is a share of.
pub(crate) fn headline(
    ranking: &[RankEntry],
    interactions_significant: &[String],
    level: f64,
    goal: range::Goal,
    tested: bool,
    share: &str,
) -> String {
    let pct = fmt_num(100.0 * (1.0 - level));
    if !tested {
        let by: Vec<String> = ranking.iter().map(|e| describe(e, share)).collect();
        return format!(
            "No F test was possible: the design is saturated (no error degrees of freedom), so the data cannot rank the factors. By mean square: {}. Pool terms into the error (analysis.pool or analysis.pool_auto), or judge the effects on the half-normal plot against Lenth's margin of error.",
            list(&by)
        );
    }
    let significant: Vec<&RankEntry> = ranking.iter().filter(|e| e.significant).collect();
    let rest: Vec<String> = ranking
        .iter()
        .filter(|e| !e.significant)
        .map(|e| describe(e, share))
        .collect();
    if significant.is_empty() {
        return format!(
            "No factor is significant at the {pct} % level: {} cannot be told apart, so the data do not rank them.{}",
            list(&rest),
            interaction_note(interactions_significant, &pct)
        );
    }
    let mut out = String::new();
    let first = significant[0];
    let top: Vec<&RankEntry> = significant
        .iter()
        .copied()
        .filter(|e| e.factor == first.factor || first.tied_with.contains(&e.factor))
        .collect();
    if top.len() == 1 {
        out.push_str(&format!("{} matters most", describe(first, share)));
    } else {
        out.push_str(&format!(
            "{} matter most and cannot be told apart",
            list(&top.iter().map(|e| describe(e, share)).collect::<Vec<_>>())
        ));
    }
    let others: Vec<&RankEntry> = significant
        .iter()
        .copied()
        .filter(|e| !top.iter().any(|t| t.factor == e.factor))
        .collect();
    if !others.is_empty() {
        out.push_str(&format!(
            "; also significant: {}",
            list(
                &others
                    .iter()
                    .map(|e| describe(e, share))
                    .collect::<Vec<_>>()
            )
        ));
    }
    out.push_str(&format!(" (significant at the {pct} % level)."));
    if !rest.is_empty() {
        out.push_str(&format!(" Not significant: {}.", list(&rest)));
    }
    let best: Vec<String> = significant
        .iter()
        .map(|e| format!("{} = {}", e.factor, e.best_level))
        .collect();
    out.push_str(&format!(
        " Best level{} of the significant factor{} ({} is better): {}.",
        if best.len() > 1 { "s" } else { "" },
        if best.len() > 1 { "s" } else { "" },
        if goal == range::Goal::Larger {
            "larger"
        } else {
            "smaller"
        },
        best.join(", ")
    ));
    out + &interaction_note(interactions_significant, &pct)
}

fn interaction_note(interactions: &[String], pct: &str) -> String {
    if interactions.is_empty() {
        String::new()
    } else {
        format!(
            " Significant interaction{} at the {pct} % level: {}.",
            if interactions.len() > 1 { "s" } else { "" },
            list(interactions)
        )
    }
}

/// The headline of a study whose analysis is a curve fit: the equation, R^2 and adjusted R^2,
/// and each asked-for prediction with its prediction interval.
pub(crate) fn curve_headline(reg: &RegressionSection, y_unit: &str) -> String {
    let mut out = format!(
        "Fitted curve (degree {}): {}; R^2 = {}, adjusted R^2 = {}.",
        reg.degree,
        reg.equation,
        fmt_num(reg.r_squared),
        adj_text(Some(reg.adj_r_squared).filter(|v| v.is_finite()))
    );
    let pct = fmt_num(100.0 * reg.level);
    let (x_name, x_unit) = split_unit(&super::analysis::pretty(&reg.x));
    let unit = |u: &str| {
        if u.is_empty() {
            String::new()
        } else {
            format!(" {u}")
        }
    };
    for p in &reg.predictions {
        out.push_str(&format!(
            " At {x_name} {}{}: {}{} ({pct} % prediction interval {} to {}{}).",
            fmt_num(p.x),
            unit(&x_unit),
            fmt_num(p.fit),
            unit(y_unit),
            fmt_num(p.pi[0]),
            fmt_num(p.pi[1]),
            unit(y_unit)
        ));
    }
    out + &weak_fit_note(reg)
}

/// `velocity (m/s)` -> (`velocity`, `m/s`).
fn split_unit(pretty: &str) -> (String, String) {
    match pretty.strip_suffix(')').and_then(|s| s.split_once(" (")) {
        Some((name, unit)) => (name.to_string(), unit.to_string()),
        None => (pretty.to_string(), String::new()),
    }
}

fn adj_text(v: Option<f64>) -> String {
    v.map(fmt_num).unwrap_or_else(|| "undefined".into())
}

/// The flag of a fit that explains too little to predict from (adjusted R^2 below 0.5).
pub(crate) fn weak_fit_note(reg: &RegressionSection) -> String {
    match Some(reg.adj_r_squared).filter(|v| v.is_finite()) {
        Some(a) if a < 0.5 => format!(
            " The fit explains little of the variation (adjusted R^2 = {} < 0.5): do not use its predictions.",
            fmt_num(a)
        ),
        None => " The fit has no residual degrees of freedom (adjusted R^2 undefined): its predictions carry no interval.".to_string(),
        _ => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::anova;

    /// The paper's Table 6 (Xue, Shen & Wang 2016): L9 results 51 57 63 53 59 67 65 68 69 with
    /// velocity pooled. Hand check of the rule: SS nose = (171^2+179^2+202^2)/3 - 552^2/9 =
    /// 172.67, material 150, velocity 12.67 (df 2 each); SST = 34208 - 552^2/9 = 352, so the
    /// residual is 16.67 on 2 df; pooled error = 12.67 + 16.67 = 29.33 on 4 df, MSe 7.333.
    /// F nose = 86.33/7.333 = 11.77, material 75/7.333 = 10.23: both significant at 5 %
    /// (F(2,4; 0.95) = 6.94). Nose over material: 86.33/75 = 1.15 against F(2,2; 0.95) = 19:
    /// not significant, so nose and material are tied.
    #[test]
    fn table6_nose_and_material_are_significant_and_tied() {
        let (f, y) = crate::stats::fixtures::table6_l9();
        let base = anova::analyse(&f, &y, &Default::default()).unwrap();
        let pooled = anova::analyse(
            &f,
            &y,
            &anova::AnovaOptions {
                pool: vec!["velocity".into()],
                ..Default::default()
            },
        )
        .unwrap();
        let ra = range::analyse(&f, &y, Default::default()).unwrap();
        let input = RankingInput {
            range: &ra,
            base: &base,
            last: &pooled,
            level: 0.95,
        };
        let r = rank(&input);
        let names: Vec<&str> = r.iter().map(|e| e.factor.as_str()).collect();
        assert_eq!(names, ["nose", "material", "velocity"]);
        assert!(r[0].significant && r[1].significant && !r[2].significant);
        assert!(r[2].pooled);
        assert!((r[0].f.unwrap() - (518.0 / 6.0) / (88.0 / 12.0)).abs() < 1e-9);
        assert_eq!(r[0].tied_with, ["material"]);
        assert_eq!(r[1].tied_with, ["nose"]);
        // Velocity is pooled (not significant), so it ranks below both and is tied with none.
        assert!(r[2].tied_with.is_empty());
        let h = headline(&r, &[], 0.95, range::Goal::Larger, true, "of the variation");
        assert!(h.contains("cannot be told apart"), "{h}");
        assert!(h.starts_with("nose (F = 11.77, p = 0.02109"), "{h}");
        assert!(
            h.contains("Not significant: velocity (pooled into the error"),
            "{h}"
        );
    }

    #[test]
    fn p_values_below_1e4_are_written_as_a_bound() {
        assert_eq!(p_text(3e-7), "< 0.0001");
        assert_eq!(p_text(0.2629), "= 0.2629");
        assert_eq!(p_text(0.911_04), "= 0.911");
        assert_eq!(
            split_unit("velocity (m/s)"),
            ("velocity".into(), "m/s".into())
        );
        assert_eq!(split_unit("nose"), ("nose".into(), String::new()));
    }
}
