//! The velocity pipeline over a whole log: per-row timing checks, velocity and uncertainty, drag
//! extrapolation to the target face, then the whole-file checks; every row ends up either a good
//! shot or a reject with its reasons and source line.

use super::checks::{self, CheckOptions, RejectReason};
use super::join::DesignLevels;
use super::schema::{Cell, ShotLog, Timing};
use super::velocity::{
    decay_length_m, extrapolate, fit_decay, two_screen_sd, two_screen_velocity, Instrument,
    ScreenIssue,
};
use serde::Serialize;

/// Which drag model carries the velocity to the target face (`--drag`, `drag` in a study).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    clap::ValueEnum,
    serde::Deserialize,
    serde::Serialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum DragChoice {
    /// Fitted decay with three or more screens, else C_D when given with mass and diameter, else none.
    #[default]
    Auto,
    /// No drag: the impact velocity is the measured velocity.
    None,
    /// `lambda = 2 m / (rho_air C_D A)` from the user's C_D and each shot's mass and diameter.
    Cd,
    /// The decay fitted to three or more screens.
    Fitted,
}

/// Everything the pipeline needs besides the log.
#[derive(Debug, Clone, Default)]
pub struct VelocityOptions {
    /// Spacing tolerance and timer resolution.
    pub instrument: Instrument,
    /// The drag model.
    pub drag: DragChoice,
    /// Drag coefficient for [`DragChoice::Cd`] (and `Auto`).
    pub drag_coefficient: Option<f64>,
    /// Air density, kg/m^3 (None: 1.225, ISA sea level).
    pub air_density_kg_m3: Option<f64>,
    /// Relative standard uncertainty of C_D (None: 0.1).
    pub drag_rel_u: Option<f64>,
    /// Limits of the checks.
    pub checks: CheckOptions,
    /// Levels of a design, to reject shots with other levels.
    pub levels: Option<DesignLevels>,
}

/// The drag model actually applied to a shot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DragUsed {
    /// No extrapolation.
    None,
    /// From C_D, mass and diameter.
    Cd,
    /// From the fitted decay.
    Fitted,
    /// A model was asked for but the shot lacks what it needs (mass, diameter or distance).
    Unavailable,
}

/// A shot that passed every check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GoodShot {
    /// Row index in the log.
    #[serde(skip)]
    pub row: usize,
    /// Physical line in the file.
    pub line: u64,
    /// Measured velocity (two-screen midpoint, or the fitted decay at its reference point), m/s.
    pub velocity_m_s: f64,
    /// Its standard uncertainty, m/s.
    pub velocity_sd_m_s: f64,
    /// Distance from the velocity's reference point to the target face, m (None if unknown).
    pub distance_to_target_m: Option<f64>,
    /// Velocity at the target face, m/s (None when the drag model cannot be applied).
    pub impact_velocity_m_s: Option<f64>,
    /// Its standard uncertainty, m/s.
    pub impact_velocity_sd_m_s: Option<f64>,
    /// Drag model used.
    pub drag_model: DragUsed,
    /// Decay length used, m.
    pub decay_length_m: Option<f64>,
}

/// A rejected row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reject {
    /// Row index in the log.
    #[serde(skip)]
    pub row: usize,
    /// Physical line in the file (header = 1).
    pub line: u64,
    /// The shot id, where known.
    pub shot_id: Option<String>,
    /// Every reason found, in check order.
    pub reasons: Vec<RejectReason>,
}

impl Reject {
    /// All reasons as one line, separated by "; ".
    pub fn reason(&self) -> String {
        self.reasons
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// Good shots and rejects; together they cover every row exactly once.
#[derive(Debug, Clone, Default)]
pub struct Processed {
    /// Shots that passed, in file order.
    pub shots: Vec<GoodShot>,
    /// Rejected rows, in file order.
    pub rejected: Vec<Reject>,
}

/// Velocity at the reference point: `(v, sd, distance to target if known, fitted decay)`.
struct Measured {
    v: f64,
    sd: f64,
    distance_m: Option<f64>,
    fitted: Option<super::velocity::DecayFit>,
}

fn cell_reason(column: &str, cell: &Cell) -> Option<RejectReason> {
    match cell {
        Cell::Value(v) if v.is_finite() => None,
        Cell::Value(v) => Some(RejectReason::NotANumber {
            column: column.into(),
            value: v.to_string(),
        }),
        Cell::Text(s) => Some(RejectReason::NotANumber {
            column: column.into(),
            value: s.to_string(),
        }),
        Cell::NoTrigger(_) | Cell::Empty => None,
    }
}

fn positive_distance(column: &str, cell: &Cell, reasons: &mut Vec<RejectReason>) -> Option<f64> {
    match cell {
        Cell::Value(v) if v.is_finite() && *v > 0.0 => Some(*v),
        Cell::Value(v) if v.is_finite() => {
            reasons.push(RejectReason::SpacingInvalid {
                column: column.into(),
                found: v.to_string(),
            });
            None
        }
        Cell::Empty | Cell::NoTrigger(_) => {
            reasons.push(RejectReason::SpacingInvalid {
                column: column.into(),
                found: "empty".into(),
            });
            None
        }
        other => {
            reasons.extend(cell_reason(column, other));
            None
        }
    }
}

fn timing_value(column: &str, cell: &Cell, reasons: &mut Vec<RejectReason>) -> Option<f64> {
    match cell {
        Cell::Value(v) if v.is_finite() => Some(*v),
        Cell::NoTrigger(m) => {
            reasons.push(RejectReason::ChannelNotTriggered {
                column: column.into(),
                mark: Some(m.to_string()),
            });
            None
        }
        Cell::Empty if column == "interval_us" => {
            reasons.push(RejectReason::IntervalMissing);
            None
        }
        Cell::Empty => {
            reasons.push(RejectReason::ChannelNotTriggered {
                column: column.into(),
                mark: None,
            });
            None
        }
        other => {
            reasons.extend(cell_reason(column, other));
            None
        }
    }
}

fn measure(
    log: &ShotLog,
    row: usize,
    inst: &Instrument,
    reasons: &mut Vec<RejectReason>,
) -> Option<Measured> {
    let to_target = log.number("screen_to_target_m", row);
    match &log.timing {
        Timing::Interval {
            spacing_m,
            interval_us,
        } => {
            let l = positive_distance("spacing_m", &spacing_m[row], reasons);
            let t = timing_value("interval_us", &interval_us[row], reasons);
            let t = match t {
                Some(0.0) => {
                    reasons.push(RejectReason::IntervalZero);
                    None
                }
                Some(t) if t < 0.0 => {
                    reasons.push(RejectReason::IntervalNegative { interval_us: t });
                    None
                }
                other => other,
            };
            let (l, t) = (l?, t?);
            Some(Measured {
                v: two_screen_velocity(l, t),
                sd: two_screen_sd(l, t, inst),
                distance_m: to_target.map(|d| d + 0.5 * l),
                fitted: None,
            })
        }
        Timing::Screens {
            positions_m,
            times_us,
        } => {
            let mut xs = Vec::with_capacity(positions_m.len());
            let mut ts = Vec::with_capacity(times_us.len());
            for (k, (p, t)) in positions_m.iter().zip(times_us).enumerate() {
                let pc = format!("screen{}_m", k + 1);
                let x = match &p[row] {
                    Cell::Value(v) if v.is_finite() => Some(*v),
                    Cell::Empty | Cell::NoTrigger(_) => {
                        reasons.push(RejectReason::SpacingInvalid {
                            column: pc,
                            found: "empty".into(),
                        });
                        None
                    }
                    other => {
                        reasons.extend(cell_reason(&pc, other));
                        None
                    }
                };
                let t = timing_value(&format!("t{}_us", k + 1), &t[row], reasons);
                if let (Some(x), Some(t)) = (x, t) {
                    xs.push(x);
                    ts.push(t);
                }
            }
            if !reasons.is_empty() {
                return None;
            }
            match fit_decay(&xs, &ts, inst) {
                Ok(fit) => {
                    let last = xs[xs.len() - 1];
                    Some(Measured {
                        v: fit.v_ref_m_s,
                        sd: fit.v_ref_m_s * fit.var_ln_v_ref.sqrt(),
                        distance_m: to_target.map(|d| last + d - fit.x_ref_m),
                        fitted: (fit.segments >= 2).then_some(fit),
                    })
                }
                Err(issue) => {
                    let detail = match issue {
                        ScreenIssue::PositionsOutOfOrder(a, b) => {
                            format!("screen{b}_m is not beyond screen{a}_m")
                        }
                        ScreenIssue::TimesOutOfOrder(a, b) => {
                            format!("t{b}_us is not after t{a}_us (channels swapped?)")
                        }
                    };
                    reasons.push(RejectReason::ScreensOutOfOrder { detail });
                    None
                }
            }
        }
    }
}

fn to_impact(log: &ShotLog, row: usize, m: &Measured, options: &VelocityOptions) -> GoodShot {
    let rho = options.air_density_kg_m3.unwrap_or(1.225);
    let rel_u = options.drag_rel_u.unwrap_or(0.1);
    let cd_lambda = || {
        let cd = options.drag_coefficient?;
        let mass = log.number("mass_g", row)?;
        let diameter = log.number("diameter_mm", row)?;
        Some(decay_length_m(mass, diameter, cd, rho))
    };
    let choice = match options.drag {
        DragChoice::Auto if m.fitted.is_some() => DragChoice::Fitted,
        DragChoice::Auto if options.drag_coefficient.is_some() => DragChoice::Cd,
        DragChoice::Auto => DragChoice::None,
        other => other,
    };
    let base = GoodShot {
        row,
        line: log.lines[row],
        velocity_m_s: m.v,
        velocity_sd_m_s: m.sd,
        distance_to_target_m: m.distance_m,
        impact_velocity_m_s: None,
        impact_velocity_sd_m_s: None,
        drag_model: DragUsed::Unavailable,
        decay_length_m: None,
    };
    match (choice, m.distance_m) {
        (DragChoice::None, _) | (DragChoice::Auto, _) => GoodShot {
            impact_velocity_m_s: Some(m.v),
            impact_velocity_sd_m_s: Some(m.sd),
            drag_model: DragUsed::None,
            ..base
        },
        (DragChoice::Fitted, Some(d)) => match m.fitted {
            Some(fit) => {
                let (v, u) = fit.velocity_at(fit.x_ref_m + d);
                GoodShot {
                    impact_velocity_m_s: Some(v),
                    impact_velocity_sd_m_s: Some(u),
                    drag_model: DragUsed::Fitted,
                    decay_length_m: fit.decay_length_m(),
                    ..base
                }
            }
            None => base,
        },
        (DragChoice::Cd, Some(d)) => match cd_lambda() {
            Some(lambda) => {
                let (v, u) = extrapolate(m.v, m.sd, d, lambda, rel_u);
                GoodShot {
                    impact_velocity_m_s: Some(v),
                    impact_velocity_sd_m_s: Some(u),
                    drag_model: DragUsed::Cd,
                    decay_length_m: Some(lambda),
                    ..base
                }
            }
            None => base,
        },
        (_, None) => base,
    }
}

/// Runs the checks and velocities over every row of `log`.
///
/// The rows are checked in parallel (each written in place) while the whole-file checks
/// (duplicate ids, mass lots, design levels) run beside them; then one pass in file order adds
/// the file checks' reasons (a row's reasons in the order row checks, duplicate, mass, level) and
/// compacts the good shots in the same buffer.
pub fn process(log: &ShotLog, options: &VelocityOptions) -> Processed {
    use rayon::prelude::*;
    let n = log.height();
    let numeric: Vec<(&str, &[Cell])> = log
        .numbers
        .iter()
        .map(|(k, v)| (*k, v.as_slice()))
        .collect();
    let (file_reasons, outcomes) = rayon::join(
        || {
            let mut reasons = checks::duplicate_ids(log);
            reasons.extend(checks::mass_off_lot(log, &options.checks));
            if let Some(levels) = &options.levels {
                reasons.extend(checks::levels_not_in_design(log, levels));
            }
            reasons.sort_by_key(|(row, _)| *row);
            reasons
        },
        || {
            (0..n)
                .into_par_iter()
                .with_min_len(4096)
                .map(|row| check_row(log, options, &numeric, row))
                .collect::<Vec<RowOutcome>>()
        },
    );
    let mut pending = file_reasons.into_iter().peekable();
    let mut rejected = Vec::new();
    let reject = |row: usize, reasons: Vec<RejectReason>| Reject {
        row,
        line: log.lines[row],
        shot_id: log.shot_id.get(row).map(str::to_string),
        reasons,
    };
    let shots: Vec<GoodShot> = outcomes
        .into_iter()
        .enumerate()
        .filter_map(|(row, outcome)| {
            let mut reasons = match outcome {
                RowOutcome::Good(shot) => {
                    if pending.peek().is_none_or(|(r, _)| *r != row) {
                        return Some(shot);
                    }
                    Vec::new()
                }
                RowOutcome::Rejected(reasons) => reasons,
            };
            while let Some((_, r)) = pending.next_if(|(r, _)| *r == row) {
                reasons.push(r);
            }
            rejected.push(reject(row, reasons));
            None
        })
        .collect();
    Processed { shots, rejected }
}

/// What the per-row checks made of one row.
pub(crate) enum RowOutcome {
    /// A shot with its velocities.
    Good(GoodShot),
    /// The reasons the row fails.
    Rejected(Vec<RejectReason>),
}

/// The per-row checks and velocities of `row` (no whole-file checks).
pub(crate) fn check_row(
    log: &ShotLog,
    options: &VelocityOptions,
    numeric: &[(&str, &[Cell])],
    row: usize,
) -> RowOutcome {
    let c = &options.checks;
    let mut reasons = Vec::new();
    if log.shot_id.get(row).is_none() {
        reasons.push(RejectReason::MissingShotId);
    }
    for (name, cells) in numeric {
        if let Some(r) = cell_reason(name, &cells[row]) {
            reasons.push(r);
        } else if let Cell::Value(v) = cells[row] {
            reasons.extend(checks::domain_reason(name, v));
        }
    }
    let m = measure(log, row, &options.instrument, &mut reasons);
    if let Some(m) = &m {
        if !(c.v_min_m_s..=c.v_max_m_s).contains(&m.v) {
            reasons.push(RejectReason::VelocityOutOfRange {
                velocity_m_s: m.v,
                min_m_s: c.v_min_m_s,
                max_m_s: c.v_max_m_s,
            });
        }
    }
    match (reasons.is_empty(), m) {
        (true, Some(m)) => RowOutcome::Good(to_impact(log, row, &m, options)),
        _ => RowOutcome::Rejected(reasons),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::schema::{log_from_text, ColumnMap};

    fn run(text: &str, options: &VelocityOptions) -> Processed {
        process(
            &log_from_text(text, &ColumnMap::default()).unwrap(),
            options,
        )
    }

    #[test]
    fn chunks_merge_in_file_order_with_file_checks() {
        // 10 000 rows span several parallel chunks; rows 0 and 9000 share an id, row 5000 has a
        // zero interval: both duplicates and the bad row are rejected, the rest stay in order.
        let mut text = String::from("shot_id,spacing_m,interval_us\n");
        for row in 0..10_000 {
            let id = if row == 9000 { 0 } else { row };
            let interval = if row == 5000 { 0 } else { 1250 };
            text.push_str(&format!("S{id},1,{interval}\n"));
        }
        let p = run(&text, &VelocityOptions::default());
        let rejected: Vec<usize> = p.rejected.iter().map(|r| r.row).collect();
        assert_eq!(rejected, vec![0, 5000, 9000]);
        assert_eq!(p.rejected[0].line, 2);
        assert!(matches!(
            p.rejected[2].reasons[..],
            [RejectReason::DuplicateShotId { .. }]
        ));
        assert_eq!(p.shots.len(), 9997);
        assert!(p.shots.windows(2).all(|w| w[0].row < w[1].row));
        // 1 m over 1250 us: 800 m/s.
        assert!(p
            .shots
            .iter()
            .all(|s| (s.velocity_m_s - 800.0).abs() < 1e-9));
    }

    #[test]
    fn every_row_is_a_shot_or_a_reject() {
        let p = run(
            "shot_id,spacing_m,interval_us\nA,1,1250\nB,1,0\nC,1,-1250\nD,1,\nE,1,x\nA,1,1300\n,1,1250\nF,1,100000\n",
            &VelocityOptions::default(),
        );
        assert_eq!(p.shots.len(), 0);
        let codes: Vec<Vec<&str>> = p
            .rejected
            .iter()
            .map(|r| r.reasons.iter().map(RejectReason::code).collect())
            .collect();
        assert_eq!(
            codes,
            vec![
                vec!["duplicate_shot_id"],
                vec!["interval_zero"],
                vec!["interval_negative"],
                vec!["interval_missing"],
                vec!["not_a_number"],
                vec!["duplicate_shot_id"],
                vec!["missing_shot_id"],
                vec!["velocity_out_of_range"],
            ]
        );
        assert_eq!(p.rejected[0].line, 2);
        assert_eq!(p.rejected[5].reason(), "duplicate shot_id 'A' (lines 2, 7)");
    }

    #[test]
    fn cd_drag_extrapolates_from_the_midpoint() {
        // 80 g, 10 mm, C_D 0.3: lambda = 5543.355841023838 m (see velocity.rs); the midpoint of a
        // 1 m base is 0.5 m before the last screen, so x = 4.5 + 0.5 = 5 m.
        let options = VelocityOptions {
            drag: DragChoice::Cd,
            drag_coefficient: Some(0.3),
            ..Default::default()
        };
        let p = run(
            "shot_id,spacing_m,interval_us,mass_g,diameter_mm,screen_to_target_m\nA,1,1250,80,10,4.5\nB,1,1250,80,,4.5\n",
            &options,
        );
        let a = &p.shots[0];
        assert_eq!(a.velocity_m_s, 800.0);
        assert_eq!(a.distance_to_target_m, Some(5.0));
        let expect = 800.0 * (-5.0f64 / 5543.355841023838).exp();
        assert!((a.impact_velocity_m_s.unwrap() - expect).abs() < 1e-9);
        assert_eq!(a.drag_model, DragUsed::Cd);
        assert_eq!(p.shots[1].drag_model, DragUsed::Unavailable);
        assert_eq!(p.shots[1].impact_velocity_m_s, None);
    }

    #[test]
    fn three_screens_use_the_fitted_decay() {
        let p = run(
            "shot_id,screen1_m,t1_us,screen2_m,t2_us,screen3_m,t3_us,screen_to_target_m\nA,0,0,1,1250,2,2500,1\nB,0,0,1,1250,2,,1\nC,0,0,1,1250,2,1000,1\n",
            &VelocityOptions::default(),
        );
        assert_eq!(p.shots.len(), 1);
        let a = &p.shots[0];
        assert_eq!(a.drag_model, DragUsed::Fitted);
        // x_ref = 1 m, target at 3 m: d = 2 m; see velocity.rs for the variances.
        assert_eq!(a.distance_to_target_m, Some(2.0));
        assert!((a.impact_velocity_sd_m_s.unwrap() - 800.0 * 2.8424e-6f64.sqrt()).abs() < 1e-9);
        assert_eq!(p.rejected[0].reasons[0].code(), "channel_not_triggered");
        assert_eq!(p.rejected[1].reasons[0].code(), "screens_out_of_order");
    }
}
