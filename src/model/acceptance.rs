//! Acceptance tests of the model against closed forms and measurements (issue 4, "Tests that must
//! exist"). Expected values come from Li & Chen (2003), Forrestal et al. (1994) and the paper's
//! tables, via tests/reference/penetration/.

use super::geometry::{Nose, Projectile, ProjectileSpec};
use super::material::{Material, ALUMINIUM, STEEL_35CRMNSI, TUNGSTEN};
use super::params::{FreeSurface, ModelParams};
use super::target::Target;
use super::trajectory::{Mode, Prepared};
use super::{critical, critical_angle, ModelError};

/// Li & Chen (2003) eq. 15: normal penetration depth (m) with crater depth k = 0.707 + H/d.
fn li_chen_depth_m(p: &Projectile, t: &Target, v: f64) -> f64 {
    li_chen_depth_k_m(p, t, v, 0.707 + p.nose.length_calibres())
}

/// Li & Chen (2003) eq. 15 with a given crater depth k (calibres).
fn li_chen_depth_k_m(p: &Projectile, t: &Target, v: f64, k: f64) -> f64 {
    let d = p.diameter_m;
    let ns = p.nose.nstar_closed_form();
    let i = p.mass_kg * v * v / (t.s * d.powi(3) * t.fc_pa);
    let n = p.mass_kg / (ns * t.density_kg_m3 * d.powi(3));
    let pi = std::f64::consts::PI;
    let xd = if i <= pi * k / 4.0 {
        ((4.0 * k * i / pi) * (1.0 + k * pi / (4.0 * n)) / (1.0 + i / n)).sqrt()
    } else {
        (2.0 / pi) * n * ((1.0 + i / n) / (1.0 + k * pi / (4.0 * n))).ln() + k
    };
    xd * d
}

/// The Li & Chen crater as a differential-area law: each element's stress ramps in linearly over
/// 0.707 d of its own depth, so the whole nose carries the full tunnel stress exactly when the tip
/// is at Li & Chen's k d = (0.707 + H/d) d. No spalled layer, no friction.
fn crater_params() -> ModelParams {
    ModelParams {
        free_surface: FreeSurface::Ramp,
        ..ModelParams::uncalibrated()
    }
}

fn noses() -> [Nose; 4] {
    [
        Nose::Flat,
        Nose::Hemispherical,
        Nose::Ogive { crh: 3.0 },
        Nose::Conical {
            length_calibres: 1.5,
        },
    ]
}

#[test]
fn normal_depth_matches_li_chen_closed_form() {
    let mut t = Target::c40();
    t.friction = 0.0;
    let prm = crater_params();
    for nose in noses() {
        let p = Projectile::new(&ProjectileSpec::paper(nose)).unwrap();
        let prep = Prepared::new(&p, &t, &prm).unwrap();
        for v in (300..=1000).step_by(100) {
            let v = v as f64;
            let model = prep.shot(v, 0.0, Mode::Full, None).unwrap().tip_depth_m;
            let closed = li_chen_depth_m(&p, &t, v);
            let rel = model / closed - 1.0;
            // A cone's wetted area grows as the square of the tip depth while Li & Chen's crater
            // force is linear in it, so at 300 m/s (crater 20 % of the path) the cone is 2.2 %
            // deeper than the closed form; every other case is inside 2 %.
            let tol = if matches!(nose, Nose::Conical { .. }) && v < 350.0 {
                0.025
            } else {
                0.02
            };
            println!(
                "{} {v} m/s: model {:.4} m, Li & Chen {:.4} m ({:+.2} %)",
                nose.name(),
                model,
                closed,
                100.0 * rel
            );
            assert!(
                rel.abs() < tol,
                "{} at {v} m/s: {:+.2} %",
                nose.name(),
                100.0 * rel
            );
        }
    }
}

#[test]
fn li_chen_worked_check_reproduced() {
    // Li & Chen (2003) Table 2, Forrestal shot: I = 8.45, N = 125.9, X/d = 6.21 with Forrestal's
    // k = 2 (README).
    let spec = ProjectileSpec {
        diameter_m: 0.0269,
        mass_kg: Some(0.906),
        ..ProjectileSpec::paper(Nose::Ogive { crh: 2.0 })
    };
    let p = Projectile::new(&spec).unwrap();
    let mut t = Target::new(35.2e6, 2370.0);
    t.s = 12.0;
    let xd = li_chen_depth_k_m(&p, &t, 277.0, 2.0) / 0.0269;
    assert!((xd - 6.21).abs() < 0.02, "X/d = {xd}");
}

#[test]
fn numerical_nose_factor_matches_closed_forms() {
    let prm = ModelParams::uncalibrated();
    for nose in noses().into_iter().chain([
        Nose::Ogive { crh: 1.5 },
        Nose::Ogive { crh: 6.0 },
        Nose::Conical {
            length_calibres: 0.8,
        },
    ]) {
        let p = Projectile::new(&ProjectileSpec::paper(nose)).unwrap();
        let prep = Prepared::new(&p, &Target::c40(), &prm).unwrap();
        let num = prep.surface.nstar(p.diameter_m);
        let closed = nose.nstar_closed_form();
        assert!((num - closed).abs() < 1e-3, "{nose:?}: {num} vs {closed}");
    }
}

/// Issue 12, lead 3: the joint set (params/joint-eroding-tangent.toml, not the default: it has a
/// penetration band near grazing, see params/README.md) gives depths at normal incidence with no
/// other flag switched: Li & Chen's closed form for the four noses at 300-1000 m/s and
/// Forrestal's measured shot, each within 10 % (the set's own friction and eroding nose included).
/// Li & Chen's form is for a rigid body; the model's eroding body is shortened as it erodes
/// (src/model/geometry.rs, `Shortening`), so its deepest point is the eroded face, short of the
/// rigid depth by about the eroded length. The guard is on the depth plus the eroded length of
/// shank, the depth of the uneroded tip, which is what the model reported before the shortened
/// body; the depth itself misses by 14 % for the flat steel body at 1000 m/s (params/README.md).
#[test]
fn the_joint_set_is_a_depth_model_too() {
    let prm = shipped_set("joint-eroding-tangent.toml");
    for nose in noses() {
        let p = Projectile::new(&ProjectileSpec::paper(nose)).unwrap();
        let prep = Prepared::new(&p, &Target::c40(), &prm).unwrap();
        for v in [300.0, 600.0, 1000.0] {
            let s = prep.shot(v, 0.0, Mode::Full, None).unwrap();
            let want = li_chen_depth_m(&p, &Target::c40(), v);
            let eroded_m = prep.shortening.shank_length_of_mass_m(s.eroded_mass_kg);
            println!(
                "{nose:?} {v}: {:.1} mm (+ {:.1} mm eroded), Li & Chen {:.1} mm",
                s.depth_m * 1e3,
                eroded_m * 1e3,
                want * 1e3
            );
            let uneroded = s.depth_m + eroded_m;
            assert!((uneroded / want - 1.0).abs() < 0.10, "{nose:?} {v}: {s:?}");
            assert!(s.depth_m <= want * 1.10, "{nose:?} {v}: {s:?}");
            assert!(
                !s.warnings.iter().any(|w| w.contains("spalled layer")),
                "{s:?}"
            );
        }
    }
    let spec = ProjectileSpec {
        diameter_m: 0.0269,
        mass_kg: Some(0.906),
        ..ProjectileSpec::paper(Nose::Ogive { crh: 2.0 })
    };
    let mut t = Target::new(35.2e6, 2370.0);
    t.s = 12.0;
    let p = Projectile::new(&spec).unwrap();
    let depth = super::simulate(&p, &t, &prm, 277.0, 0.0).unwrap().depth_m;
    assert!((depth / 0.173 - 1.0).abs() < 0.10, "Forrestal shot {depth}");
}

#[test]
fn forrestal_shot_within_ten_percent() {
    // Forrestal et al. 1994 shot (anchors.csv): 0.906 kg, 26.9 mm, CRH 2, 277 m/s into 35.2 MPa,
    // rho 2370, S = 12: 173 mm measured. Forrestal's tunnel force has no friction.
    let spec = ProjectileSpec {
        diameter_m: 0.0269,
        mass_kg: Some(0.906),
        ..ProjectileSpec::paper(Nose::Ogive { crh: 2.0 })
    };
    let p = Projectile::new(&spec).unwrap();
    let mut t = Target::new(35.2e6, 2370.0);
    t.s = 12.0;
    t.friction = 0.0;
    let prep = Prepared::new(&p, &t, &crater_params()).unwrap();
    let depth = prep.shot(277.0, 0.0, Mode::Full, None).unwrap().tip_depth_m;
    println!(
        "Forrestal shot: model {:.1} mm, measured 173 mm",
        depth * 1e3
    );
    assert!((depth / 0.173 - 1.0).abs() < 0.10, "{depth}");
}

#[test]
fn domain_errors_are_clear() {
    let p = Projectile::new(&ProjectileSpec::paper(Nose::Flat)).unwrap();
    let prm = ModelParams::uncalibrated();
    let t = Target::c40();
    for (v, ob) in [
        (900.0, 90.0),
        (900.0, 95.0),
        (-10.0, 30.0),
        (f64::NAN, 30.0),
        (900.0, -1.0),
    ] {
        match super::simulate(&p, &t, &prm, v, ob) {
            Err(ModelError::Domain(msg)) => assert!(!msg.is_empty()),
            other => panic!("({v}, {ob}) gave {other:?}"),
        }
    }
}

#[test]
fn no_nan_and_bounded_work_over_a_grid() {
    let prm = ModelParams::default_calibrated();
    let t = Target::c40();
    for nose in noses() {
        for mat in [ALUMINIUM, STEEL_35CRMNSI, TUNGSTEN] {
            let spec = ProjectileSpec {
                material: mat,
                ..ProjectileSpec::paper(nose)
            };
            let p = Projectile::new(&spec).unwrap();
            let prep = Prepared::new(&p, &t, &prm).unwrap();
            for (v, ob) in [
                (150.0, 5.0),
                (600.0, 45.0),
                (1000.0, 70.0),
                (1500.0, 85.0),
                (700.0, 89.9),
            ] {
                let s = prep.shot(v, ob, Mode::Full, None).unwrap();
                assert!(s.depth_m.is_finite() && s.exit_velocity_m_s.is_finite());
                assert!(s.final_yaw_deg.is_finite());
                assert!(
                    s.exit_velocity_m_s <= v * (1.0 + 1e-9),
                    "no energy from nowhere"
                );
                assert!(s.steps < prm.max_steps);
            }
        }
    }
}

#[test]
fn step_cap_gives_a_clear_error() {
    let p = Projectile::new(&ProjectileSpec::paper(Nose::Flat)).unwrap();
    let prm = ModelParams {
        max_steps: 5,
        ..ModelParams::uncalibrated()
    };
    let e = super::simulate(&p, &Target::c40(), &prm, 900.0, 10.0).unwrap_err();
    assert!(matches!(e, ModelError::StepLimit(_)), "{e}");
}

fn crit(nose: Nose, mat: Material, v: f64, prm: &ModelParams) -> f64 {
    let spec = ProjectileSpec {
        material: mat,
        ..ProjectileSpec::paper(nose)
    };
    let p = Projectile::new(&spec).unwrap();
    critical_angle(&p, &Target::c40(), prm, v)
        .unwrap()
        .critical_obliquity_deg
        .unwrap_or(90.0)
}

#[test]
fn critical_angle_search_is_monotone_checked_and_converged() {
    let prm = ModelParams::default_calibrated();
    let p = Projectile::new(&ProjectileSpec::paper(Nose::Ogive { crh: 3.0 })).unwrap();
    let prep = Prepared::new(&p, &Target::c40(), &prm).unwrap();
    let c = critical::search(&prep, 900.0).unwrap();
    let a = c.critical_obliquity_deg.unwrap();
    assert!(c.bracket_deg[1] - c.bracket_deg[0] <= prm.tol_deg + 1e-12);
    // The outcome really changes across the bracket.
    let lo = prep
        .shot(900.0, c.bracket_deg[0], Mode::Decide, None)
        .unwrap();
    let hi = prep
        .shot(900.0, c.bracket_deg[1], Mode::Decide, None)
        .unwrap();
    assert_ne!(lo.outcome, hi.outcome, "bracket {:?}", c.bracket_deg);
    // A finer surface moves the angle by less than 0.5 deg.
    let fine = ModelParams {
        n_nose: 2 * prm.n_nose,
        n_shank: 2 * prm.n_shank,
        n_theta_half: 2 * prm.n_theta_half,
        ..prm.clone()
    };
    let b = critical::search(&Prepared::new(&p, &Target::c40(), &fine).unwrap(), 900.0)
        .unwrap()
        .critical_obliquity_deg
        .unwrap();
    println!("critical angle at default resolution {a:.2}, doubled {b:.2}");
    assert!((a - b).abs() < 0.5, "{a} vs {b}");
}

/// Critical angles for a list of (nose, material, velocity) in parallel.
fn crit_many(cases: &[(Nose, Material, f64)], prm: &ModelParams) -> Vec<f64> {
    use rayon::prelude::*;
    cases
        .par_iter()
        .map(|&(n, m, v)| crit(n, m, v, prm))
        .collect()
}

/// What a comparison with the paper's tables found.
struct Comparison {
    rms_deg: f64,
    rise_flat: f64,
    rise_ogive: f64,
    worst_table4_gap_deg: f64,
}

/// Prints the comparison with Tables 1, 4 and 7 for a parameter set.
fn compare_with_tables(prm: &ModelParams) -> Comparison {
    // Measured and tabulated angles: Xue et al. 2016 Table 1 (experiment, also in anchors.csv),
    // Table 4 (finite elements, ranges), Table 7 (the paper's own model, ogive steel).
    let (flat, hemi, ogive, cone) = (
        Nose::Flat,
        Nose::Hemispherical,
        Nose::Ogive { crh: 3.0 },
        Nose::Conical {
            length_calibres: 1.5,
        },
    );
    let steel = STEEL_35CRMNSI;
    let t1 = [
        (flat, 805.0, 51.0),
        (flat, 925.0, 57.0),
        (flat, 1020.0, 64.0),
        (ogive, 805.0, 58.0),
        (ogive, 925.0, 64.0),
        (ogive, 1020.0, 69.0),
    ];
    let t4 = [
        (hemi, 800.0, 51.0, 56.0),
        (hemi, 900.0, 55.0, 60.0),
        (hemi, 1000.0, 65.0, 70.0),
        (cone, 800.0, 53.0, 57.0),
        (cone, 900.0, 57.0, 63.0),
        (cone, 1000.0, 64.0, 70.0),
    ];
    let t7 = [
        (652.0, 40.0),
        (743.0, 45.0),
        (858.0, 50.0),
        (922.0, 55.0),
        (1022.0, 66.0),
    ];
    // Table 6, the L9 orthogonal test (nose, material, velocity, angle), rows 1-9.
    let t6 = [
        (cone, ALUMINIUM, 800.0, 51.0),
        (cone, steel, 900.0, 57.0),
        (cone, TUNGSTEN, 1000.0, 63.0),
        (hemi, ALUMINIUM, 900.0, 53.0),
        (hemi, steel, 1000.0, 59.0),
        (hemi, TUNGSTEN, 800.0, 67.0),
        (ogive, ALUMINIUM, 1000.0, 65.0),
        (ogive, steel, 800.0, 68.0),
        (ogive, TUNGSTEN, 900.0, 69.0),
    ];
    let mut cases: Vec<(Nose, Material, f64)> = t1.iter().map(|&(n, v, _)| (n, steel, v)).collect();
    cases.extend(t4.iter().map(|&(n, v, _, _)| (n, steel, v)));
    cases.extend(t7.iter().map(|&(v, _)| (ogive, steel, v)));
    cases.extend(t6.iter().map(|&(n, m, v, _)| (n, m, v)));
    let got = crit_many(&cases, prm);
    let (g1, rest) = got.split_at(t1.len());
    let (g4, rest) = rest.split_at(t4.len());
    let (g7, g6) = rest.split_at(t7.len());
    println!(
        "== parameter set: {} ({})",
        prm.name, prm.provenance.command
    );
    println!("Table 1 (measured)      nose   v_m_s measured model  diff");
    let mut ss = 0.0;
    for ((n, v, m), g) in t1.iter().zip(g1) {
        println!(
            "                        {:<6} {v:>5} {m:>8} {g:>5.1} {:>+5.1}",
            n.name(),
            g - m
        );
        ss += (g - m).powi(2);
    }
    let rms = (ss / t1.len() as f64).sqrt();
    let slope = |a: f64, b: f64| 100.0 * (b - a) / (1020.0 - 805.0);
    let (sf, so) = (slope(g1[0], g1[2]), slope(g1[3], g1[5]));
    let (mf, mo) = (slope(51.0, 64.0), slope(58.0, 69.0));
    println!("Table 1 RMS {rms:.2} deg (criterion 3 deg)");
    println!(
        "rise per 100 m/s: flat model {sf:.1} measured {mf:.1}; ogive model {so:.1} measured {mo:.1} (criterion: within 30 %)"
    );
    println!("Table 4 hold-out (FE)   nose          v_m_s range  model  gap");
    let mut worst_gap: f64 = 0.0;
    for ((n, v, lo, hi), g) in t4.iter().zip(g4) {
        let gap = if g < lo {
            lo - g
        } else if g > hi {
            g - hi
        } else {
            0.0
        };
        worst_gap = worst_gap.max(gap);
        println!(
            "                        {:<13} {v:>5} {lo}-{hi}  {g:>5.1} {gap:>4.1}",
            n.name()
        );
    }
    println!("Table 4 worst gap {worst_gap:.1} deg (criterion 2 deg)");
    println!("Table 7 (the paper's own model, ogive steel; it contradicts the paper's Table 1: 55 deg at 922 m/s against 64 measured at 925, so no model can match both)");
    for ((v, a), g) in t7.iter().zip(g7) {
        println!("                        {v:>6} m/s paper-model {a:>4} this model {g:>5.1}");
    }
    // Its velocity range R (mean of the rows at 1000 m/s less the mean at 800) is 3.7 deg, where
    // Tables 1 and 4 rise 10-14 deg over the same span; its row 8 (ogive, steel, 800 m/s) says
    // 68 deg where Table 1 measures 58 at 805 and Table 4 gives 56-61.
    println!("Table 6 (the paper's L9 test; not a criterion: it contradicts Tables 1 and 4, ogive steel 800 m/s 68 deg against 58 measured at 805, velocity range 3.7 deg over 800-1000 m/s against 10-14)");
    let mut ss6 = 0.0;
    for ((n, m, v, a), g) in t6.iter().zip(g6) {
        println!(
            "                        {:<13} {:<9} {v:>5} table {a:>4} model {g:>5.1} {:>+5.1}",
            n.name(),
            m.name,
            g - a
        );
        ss6 += (g - a).powi(2);
    }
    let level_mean = |v: f64| {
        let at: Vec<f64> = t6
            .iter()
            .zip(g6)
            .filter(|((_, _, tv, _), _)| *tv == v)
            .map(|(_, g)| *g)
            .collect();
        at.iter().sum::<f64>() / at.len() as f64
    };
    println!(
        "Table 6 RMS {:.1} deg; velocity range R: table 3.7 deg, model {:.1} deg",
        (ss6 / t6.len() as f64).sqrt(),
        level_mean(1000.0) - level_mean(800.0)
    );
    Comparison {
        rms_deg: rms,
        rise_flat: sf,
        rise_ogive: so,
        worst_table4_gap_deg: worst_gap,
    }
}

/// A parameter set shipped in params/.
fn shipped_set(file: &str) -> ModelParams {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("params")
        .join(file);
    ModelParams::load(&path).unwrap()
}

#[test]
fn table_comparison_after_calibration() {
    // Issue 12's joint set (params/joint-eroding-tangent.toml: eroding nose, a layer h0
    // tan(obliquity) (900 / v) over Li & Chen's crater, fitted jointly to Table 1 and the
    // depths; not the default because of its penetration band near grazing). What it achieves is
    // asserted as a regression guard; the physics-only criteria it does NOT meet are printed and
    // reported: RMS 4.3 > 3 deg, a rise of 1.3-1.9 deg per 100 m/s against 5-6, a Table 4 gap 4.2.
    let c = compare_with_tables(&shipped_set("joint-eroding-tangent.toml"));
    assert!(c.rms_deg < 4.6, "Table 1 RMS {}", c.rms_deg);
    assert!(c.rise_flat > 1.0 && c.rise_ogive > 1.0);
    assert!(c.worst_table4_gap_deg < 5.0, "{}", c.worst_table4_gap_deg);
    // The shipped default (params/default.toml, a copy of params/table1-crack-speed.toml: the
    // layer by the secant, + yaw 4 deg, rigid), guarded at what it measured: RMS 3.59, rise
    // 1.8 / 1.3, gap 6.0.
    let c = compare_with_tables(&ModelParams::default_calibrated());
    assert!(c.rms_deg < 3.8, "Table 1 RMS {}", c.rms_deg);
    assert!(
        c.rise_flat > 1.0 && c.rise_ogive > 1.0,
        "angle must rise with velocity on Table 1: flat {} ogive {}",
        c.rise_flat,
        c.rise_ogive
    );
    assert!(c.worst_table4_gap_deg < 7.0, "{}", c.worst_table4_gap_deg);
    // The alternative set with an empirical layer depth ~ v^-6.8 (params/table1-velocity-fit.toml)
    // reaches Table 1 and its velocity rise, but the exponent has no physical basis and the set
    // behaves erratically away from the fitted points (non-monotone bands, see the report).
    let a = compare_with_tables(&shipped_set("table1-velocity-fit.toml"));
    assert!(a.rms_deg < 1.5, "velocity-fit RMS {}", a.rms_deg);
    // The scab law (params/table1-scab.toml: layer depth ~ 1 / [v (S fc + B rho v^2)], Rinehart's
    // first-scab thickness) meets the RMS criterion and comes closer on the other two, but its
    // layer grows so fast below the calibrated velocities that it swamps normal penetration from
    // 500 m/s down (see params/README.md), so it is not the default. Guarded at what it
    // measured: RMS 2.12, rise 3.7 / 2.7, gap 4.7.
    let scab = compare_with_tables(&shipped_set("table1-scab.toml"));
    assert!(scab.rms_deg < 2.5, "scab RMS {}", scab.rms_deg);
    assert!(
        scab.rise_flat > 3.0 && scab.rise_ogive > 2.0,
        "scab rise {} {}",
        scab.rise_flat,
        scab.rise_ogive
    );
    assert!(
        scab.worst_table4_gap_deg < 5.5,
        "{}",
        scab.worst_table4_gap_deg
    );
    let rise = |model: f64, measured: f64| (model / measured - 1.0).abs();
    assert!(
        rise(a.rise_flat, 100.0 * 13.0 / 215.0) < 0.3
            && rise(a.rise_ogive, 100.0 * 11.0 / 215.0) < 0.3
    );
}

/// Counts over the four noses at 800 and 1000 m/s: tungsten above steel, steel above aluminium
/// (both velocities), and of the 12 nose-material pairs those whose angle rises 800 -> 1000 m/s.
fn trends(prm: &ModelParams) -> (usize, usize, usize) {
    let mut cases = Vec::new();
    for n in noses() {
        for m in [ALUMINIUM, STEEL_35CRMNSI, TUNGSTEN] {
            for v in [800.0, 1000.0] {
                cases.push((n, m, v));
            }
        }
    }
    let got = crit_many(&cases, prm);
    println!(
        "{}: critical angle (deg)  nose  al 800/1000   steel 800/1000   tungsten 800/1000",
        prm.name
    );
    for (i, n) in noses().iter().enumerate() {
        let g = &got[6 * i..6 * i + 6];
        println!(
            "  {:<14} {:>5.1} {:>5.1}   {:>5.1} {:>5.1}   {:>5.1} {:>5.1}",
            n.name(),
            g[0],
            g[1],
            g[2],
            g[3],
            g[4],
            g[5]
        );
    }
    let holds_w_steel = (0..4)
        .filter(|i| got[6 * i + 4] > got[6 * i + 2] && got[6 * i + 5] > got[6 * i + 3])
        .count();
    let holds_steel_al = (0..4)
        .filter(|i| got[6 * i + 2] > got[6 * i] && got[6 * i + 3] > got[6 * i + 1])
        .count();
    let rises = (0..12).filter(|k| got[2 * k + 1] > got[2 * k]).count();
    println!("tungsten > steel for {holds_w_steel}/4 noses, steel > aluminium for {holds_steel_al}/4, rise 800->1000 in {rises}/12 nose-material pairs");
    (holds_w_steel, holds_steel_al, rises)
}

#[test]
fn material_and_velocity_trends() {
    // The default set (table1-crack-speed, rigid): tungsten > steel for all 4 noses, steel >
    // aluminium for 2 of 4 (the light aluminium flat and hemispherical bodies stop inside the
    // spalled layer before reaching the intact concrete they would bounce off, so they ricochet
    // only near grazing; the flat one falls with velocity; see params/README.md), and the angle
    // rises from 800 to 1000 m/s in 11 of 12 nose-material pairs. Guard what holds.
    let (w_steel, steel_al, rises) = trends(&ModelParams::default_calibrated());
    assert!(w_steel == 4, "tungsten > steel for {w_steel}/4");
    assert!(steel_al >= 2, "steel > aluminium for {steel_al}/4");
    assert!(rises >= 11, "rises in {rises}/12");
    // Issue 12's joint set (eroding nose): the order aluminium < steel < tungsten holds for every
    // nose at 800 and 1000 m/s, and the angle rises in 10 of 12 pairs: flat tungsten falls by
    // about 1 deg, and with the shortened eroding body (issue 12, third session) flat aluminium
    // falls too, 38.9 -> 35.4 deg, erratic with velocity (it rose, unconverged, 39.3 -> 43.0
    // with the shape-keeping body; see params/README.md).
    let (w_steel, steel_al, rises) = trends(&shipped_set("joint-eroding-tangent.toml"));
    assert!(w_steel == 4, "tungsten > steel for {w_steel}/4");
    assert!(steel_al == 4, "steel > aluminium for {steel_al}/4");
    assert!(rises >= 10, "rises in {rises}/12");
}

#[test]
fn yaw_bounded_set_matches_the_default_without_its_yaw_warning() {
    // params/table1-crack-yaw3.toml: the default's layer law refitted with the yaw fixed at
    // 3 deg (issue 12: the fitted yaw must stay <= 3 deg). Measured when made: Table 1 RMS 3.61
    // deg (the default's 3.59), rise 1.7 flat / 1.3 ogive deg per 100 m/s, Table 4 worst gap
    // 6.5 deg. Guarded at those figures; the Table 1 shots carry no yaw warning.
    let prm = shipped_set("table1-crack-yaw3.toml");
    assert!(prm.yaw_deg.abs() <= super::validity::YAW_WARN_DEG);
    let c = compare_with_tables(&prm);
    assert!(c.rms_deg < 3.8, "Table 1 RMS {}", c.rms_deg);
    assert!(
        c.rise_flat > 1.0 && c.rise_ogive > 1.0,
        "{} {}",
        c.rise_flat,
        c.rise_ogive
    );
    assert!(c.worst_table4_gap_deg < 7.0, "{}", c.worst_table4_gap_deg);
    for (nose, v) in [(Nose::Flat, 805.0), (Nose::Ogive { crh: 3.0 }, 1020.0)] {
        let p = Projectile::new(&ProjectileSpec::paper(nose)).unwrap();
        let shot = super::simulate(&p, &Target::c40(), &prm, v, 60.0).unwrap();
        assert!(
            !shot.warnings.iter().any(|w| w.contains("yaw at impact")),
            "{:?}",
            shot.warnings
        );
    }
    // The set carries its discrepancy, refitted by `model calibrate` on its own physics angles.
    let d = prm.discrepancy.as_ref().expect("discrepancy");
    assert_eq!(d.data.len(), 6);
    assert_eq!(d.data, prm.provenance.residuals);
}
