//! The report's Taguchi section (issue 14 item 4, what Minitab's "Analyze Taguchi Design"
//! gives): its data as stored in `results.json`, its tables (response tables for means and
//! S/N, standardized effects, the confirmation prediction, interaction estimability, notes)
//! and its figures (Pareto chart, the four residual plots, the interaction plots the study did
//! not already draw). It owns presentation only; the numbers come from `stats::taguchi`.

use super::tables::{ReportCell, ReportTable};
use super::{fmt_num, Figure, ReportError};
use crate::plot;
use crate::stats::taguchi::{Confirmation, ResponseTable, Taguchi};
use serde::{Deserialize, Serialize};

/// The Taguchi analysis of a study with the labels its tables and figures need.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct TaguchiSection {
    /// The statistics.
    pub analysis: Taguchi,
    /// The response's axis name with its unit, e.g. `critical obliquity (deg)`.
    pub response_label: String,
    /// The response's unit (may be empty).
    pub unit: String,
    /// Each factor's axis name with its unit, as (factor, label), e.g. (`velocity_m_s`,
    /// `velocity (m/s)`).
    pub factor_labels: Vec<(String, String)>,
    /// The S/N ratio's kind, when one was analysed.
    pub sn_kind: Option<String>,
    /// Interactions already drawn elsewhere in the report, as (A, B).
    pub drawn_elsewhere: Vec<(String, String)>,
}

impl TaguchiSection {
    /// The axis name of a factor (its name when no label is stored).
    pub fn label_of(&self, factor: &str) -> String {
        self.factor_labels
            .iter()
            .find(|(f, _)| f == factor)
            .map(|(_, l)| l.clone())
            .unwrap_or_else(|| factor.to_string())
    }
}

fn text(s: impl Into<String>) -> ReportCell {
    ReportCell::Text(s.into())
}

/// Minitab's response table: one row per level, then Delta, Rank and the level labels.
fn response_table(id: &str, title: String, t: &ResponseTable) -> ReportTable {
    let mut header = vec!["level".to_string()];
    header.extend(t.factors.iter().map(|c| c.factor.clone()));
    let max_levels = t.factors.iter().map(|c| c.levels.len()).max().unwrap_or(0);
    let mut rows = Vec::new();
    for i in 0..max_levels {
        let mut r = vec![text((i + 1).to_string())];
        for c in &t.factors {
            r.push(
                c.means
                    .get(i)
                    .map_or(ReportCell::Empty, |&m| ReportCell::Num(m)),
            );
        }
        rows.push(r);
    }
    let mut delta = vec![text("Delta")];
    delta.extend(t.factors.iter().map(|c| ReportCell::Num(c.delta)));
    rows.push(delta);
    let mut rank = vec![text("Rank")];
    rank.extend(t.factors.iter().map(|c| {
        if c.tied_with.is_empty() {
            text(c.rank.to_string())
        } else {
            text(format!("{} (tied with {})", c.rank, c.tied_with.join(", ")))
        }
    }));
    rows.push(rank);
    for i in 0..max_levels {
        let mut r = vec![text(format!("level {} is", i + 1))];
        r.extend(
            t.factors
                .iter()
                .map(|c| c.levels.get(i).map_or(ReportCell::Empty, text)),
        );
        rows.push(r);
    }
    ReportTable {
        id: id.into(),
        title,
        header,
        rows,
    }
}

fn means_kind(t: &ResponseTable) -> &'static str {
    if t.balanced {
        "least-squares means; the data are balanced, so they equal the raw level means"
    } else {
        "least-squares means of the fitted model; the data are unbalanced, so raw level means (in results.json) differ"
    }
}

fn confirmation_table(s: &TaguchiSection) -> ReportTable {
    let c0 = s.analysis.confirmation.first();
    let pct = c0.map_or("95%".to_string(), |c| format!("{:.0}%", 100.0 * c.level));
    let row = |c: &Confirmation| {
        let settings = c
            .levels
            .iter()
            .map(|(f, l)| format!("{f} = {l}"))
            .collect::<Vec<_>>()
            .join(", ");
        vec![
            text(&c.of),
            text(settings),
            ReportCell::Num(c.predicted),
            ReportCell::Num(c.n as f64),
            ReportCell::Num(c.df_prediction as f64),
            ReportCell::Num(c.n_eff_taguchi),
            ReportCell::Num(c.n_eff),
            ReportCell::Num(c.df_error as f64),
            ReportCell::Num(c.v_error),
            ReportCell::Num(c.ci_mean[0]),
            ReportCell::Num(c.ci_mean[1]),
            ReportCell::Num(c.r as f64),
            ReportCell::Num(c.ci_confirmation[0]),
            ReportCell::Num(c.ci_confirmation[1]),
        ]
    };
    ReportTable {
        id: "taguchi_confirmation".into(),
        title: "Prediction at the best settings with Taguchi's confirmation interval: n_eff = N / (1 + df of the terms in the prediction), CI = +- sqrt(F(1, df_e) V_e (1/n_eff + 1/r)) (Ross 1996, Taguchi Techniques for Quality Engineering, ch. 8); r = replicates per run for the mean, 1 for the S/N; n_eff used = V_e / Var(prediction) of the least-squares fit, equal to N / (1 + df) when balanced".to_string(),
        header: vec![
            "predicted".into(),
            "best settings".into(),
            "value".into(),
            "N".into(),
            "df in prediction".into(),
            "n_eff N/(1+df)".into(),
            "n_eff used".into(),
            "df error".into(),
            "V_e".into(),
            format!("mean CI {pct} low"),
            format!("mean CI {pct} high"),
            "r".into(),
            format!("confirmation {pct} low"),
            format!("confirmation {pct} high"),
        ],
        rows: s.analysis.confirmation.iter().map(row).collect(),
    }
}

/// The Taguchi section's tables, in display order.
pub fn tables(s: &TaguchiSection) -> Vec<ReportTable> {
    let a = &s.analysis;
    let mut t = vec![response_table(
        "taguchi_means",
        format!(
            "Response table for means of {} ({})",
            s.response_label,
            means_kind(&a.means)
        ),
        &a.means,
    )];
    if let Some(sn) = &a.sn {
        t.push(response_table(
            "taguchi_sn",
            format!(
                "Response table for S/N ratios ({}, dB; {})",
                s.sn_kind.as_deref().unwrap_or("S/N"),
                means_kind(sn)
            ),
            sn,
        ));
    }
    if let Some(p) = &a.pareto {
        t.push(ReportTable {
            id: "taguchi_effects".into(),
            title: format!("Standardized effects ({})", p.method),
            header: ["term", "df", "standardized effect", "significant", "pooled"]
                .map(String::from)
                .to_vec(),
            rows: p
                .bars
                .iter()
                .map(|b| {
                    vec![
                        text(&b.term),
                        ReportCell::Num(b.df as f64),
                        ReportCell::Num(b.value),
                        text(if b.significant { "yes" } else { "no" }),
                        text(if b.pooled { "pooled" } else { "" }),
                    ]
                })
                .collect(),
        });
    }
    if !a.confirmation.is_empty() {
        t.push(confirmation_table(s));
    }
    t.push(ReportTable {
        id: "taguchi_interactions".into(),
        title: "Two-factor interactions: which the design can estimate".into(),
        header: ["pair", "declared in the study", "estimable", "aliased with"]
            .map(String::from)
            .to_vec(),
        rows: a
            .pairs
            .iter()
            .map(|p| {
                vec![
                    text(format!("{} x {}", p.a, p.b)),
                    text(if p.declared { "yes" } else { "no" }),
                    text(if p.estimable { "yes" } else { "no" }),
                    text(if p.estimable {
                        String::new()
                    } else if p.aliased_with.is_empty() {
                        "other terms (partially)".to_string()
                    } else {
                        p.aliased_with.join(", ")
                    }),
                ]
            })
            .collect(),
    });
    if !a.notes.is_empty() {
        t.push(ReportTable {
            id: "taguchi_notes".into(),
            title: "Taguchi analysis notes".into(),
            header: vec!["note".into()],
            rows: a.notes.iter().map(|n| vec![text(n)]).collect(),
        });
    }
    t
}

/// The Taguchi section's figures: Pareto chart, residual plots, interaction plots.
pub fn figures(s: &TaguchiSection) -> Result<Vec<Figure>, ReportError> {
    let a = &s.analysis;
    let mut out = Vec::new();
    if let Some(p) = a.pareto.as_ref().filter(|p| !p.bars.is_empty()) {
        let bars: Vec<plot::EffectBar> = p
            .bars
            .iter()
            .map(|b| plot::EffectBar {
                label: b.term.clone(),
                value: b.value,
                pooled: b.pooled,
            })
            .collect();
        let title = format!(
            "Pareto chart of standardized effects on {}",
            s.response_label
        );
        let line = format!(
            "dashed line: significance at {} (crit. {}){}",
            if p.method.contains("Lenth") {
                "Lenth's margin of error".to_string()
            } else {
                format!("t, {} error df", fmt_num(p.df_error))
            },
            fmt_num(p.critical),
            if p.bars.iter().any(|b| b.pooled) {
                "; grey: pooled into the error"
            } else {
                ""
            }
        );
        let svg = plot::pareto_svg(
            &title,
            "standardized effect (|t|)",
            &bars,
            p.critical,
            &line,
        )?;
        out.push(Figure {
            file: "taguchi_pareto.svg".into(),
            caption: format!("{title}: {}", p.method),
            svg,
        });
    }
    if let Some(r) = &a.residuals {
        let rl = super::with_unit("residual", &s.unit);
        let fl = super::with_unit("fitted value", &s.unit);
        let panel = plot::ResidualPanel {
            fitted: &r.fitted,
            residuals: &r.residuals,
            normal_scores: &r.normal_scores,
            residual_sd: r.residual_sd,
            residual_label: &rl,
            fitted_label: &fl,
        };
        let title = format!("Residual plots for {}", s.response_label);
        out.push(Figure {
            file: "taguchi_residuals.svg".into(),
            caption: format!(
                "{title} (raw residuals of the final model; normal scores by Blom's formula, the line has slope 1/s; order = the design's run order, replicates in turn)"
            ),
            svg: plot::residuals_svg(&title, &panel)?,
        });
    }
    for (k, p) in a.pairs.iter().enumerate() {
        let done = s
            .drawn_elsewhere
            .iter()
            .any(|(x, y)| (x == &p.a && y == &p.b) || (x == &p.b && y == &p.a));
        if done {
            continue;
        }
        let d = plot::InteractionData {
            factor_a: s.label_of(&p.a),
            factor_b: p.b.clone(),
            levels_a: p.levels_a.clone(),
            levels_b: p.levels_b.clone(),
            cell_means: p.cell_means.clone(),
        };
        let title = if p.estimable {
            format!("Interaction {} x {}", p.a, p.b)
        } else {
            format!(
                "{} x {}: aliased with {}",
                p.a,
                p.b,
                if p.aliased_with.is_empty() {
                    "other terms".to_string()
                } else {
                    p.aliased_with.join(", ")
                }
            )
        };
        let caption = if p.estimable {
            format!("{title} (cell means)")
        } else {
            format!("{title}: not estimable in this design, the cell means mix the interaction with the aliased effect")
        };
        out.push(Figure {
            // Numbered, not named by the factors: a factor name may hold any character, a file
            // name in the report folder may not.
            file: format!("taguchi_interaction_{}.svg", k + 1),
            caption,
            svg: plot::interaction_svg(&title, &s.response_label, &d)?,
        });
    }
    Ok(out)
}
