//! End-to-end tests of the model commands (`simulate`, `critical-angle`, `model calibrate`,
//! `model map`) through the real binary.

use std::path::Path;
use std::process::{Command, Output};

fn ricochet(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json_of(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

#[test]
fn simulate_prints_the_contract_fields() {
    let out = ricochet(&[
        "simulate",
        "--nose",
        "ogive",
        "--material",
        "35CrMnSi",
        "--velocity-m-s",
        "900",
        "--obliquity-deg",
        "60",
        "--format",
        "json",
    ]);
    let j = json_of(&out);
    let outcome = j["outcome"].as_str().unwrap();
    assert!(["ricochet", "embed", "perforate"].contains(&outcome));
    for k in [
        "depth_m",
        "exit_velocity_m_s",
        "eroded_mass_kg",
        "mass_kg",
        "diameter_m",
        "nose_psi",
        "target_fc_pa",
        "target_density_kg_m3",
        "target_s",
    ] {
        assert!(j[k].is_number(), "{k} missing: {j}");
    }
    assert!(j.get("exit_angle_deg").is_some());
    assert!(j["warnings"].is_array());
    // Defaults: the paper's 10 mm, 80 g steel projectile, CRH 3 ogive, C40 (fc 40 MPa, 2400 kg/m^3,
    // S = 82.6 * 40^-0.544 = 11.10).
    assert!((j["mass_kg"].as_f64().unwrap() - 0.080).abs() < 1e-9);
    assert!((j["diameter_m"].as_f64().unwrap() - 0.010).abs() < 1e-12);
    assert_eq!(j["nose_psi"].as_f64().unwrap(), 3.0);
    assert_eq!(j["target_fc_pa"].as_f64().unwrap(), 40e6);
    assert_eq!(j["target_density_kg_m3"].as_f64().unwrap(), 2400.0);
    assert!((j["target_s"].as_f64().unwrap() - 11.1035).abs() < 1e-3);
}

#[test]
fn simulate_flags_override_and_aliases_parse() {
    let out = ricochet(&[
        "simulate",
        "--nose",
        "cone",
        "--material",
        "wha",
        "--cone-length-calibres",
        "2",
        "--diameter-mm",
        "12",
        "--mass-g",
        "150",
        "--target-fc-mpa",
        "30",
        "--target-s",
        "9",
        "--target-density-kg-m3",
        "2300",
        "--friction",
        "0",
        "--free-surface",
        "none",
        "--velocity-m-s",
        "700",
        "--obliquity-deg",
        "20",
        "--format",
        "json",
    ]);
    let j = json_of(&out);
    assert_eq!(j["nose"], "conical");
    assert_eq!(j["nose_psi"].as_f64().unwrap(), 2.0);
    assert!((j["mass_kg"].as_f64().unwrap() - 0.150).abs() < 1e-12);
    assert_eq!(j["target_fc_pa"].as_f64().unwrap(), 30e6);
    assert_eq!(j["target_s"].as_f64().unwrap(), 9.0);
    assert_eq!(j["friction"].as_f64().unwrap(), 0.0);
    assert_eq!(j["free_surface"], "none");
    assert_eq!(j["outcome"], "embed", "20 deg at 700 m/s bites: {j}");
    for (nose, mat) in [
        ("hemisphere", "al"),
        ("flat", "aluminum"),
        ("hemispherical", "steel"),
    ] {
        let o = ricochet(&[
            "simulate",
            "--nose",
            nose,
            "--material",
            mat,
            "--velocity-m-s",
            "800",
            "--obliquity-deg",
            "10",
            "--format",
            "json",
        ]);
        json_of(&o);
    }
}

#[test]
fn out_of_domain_input_exits_2_with_a_message() {
    // Each case with what its message must name. A negative number after a flag is the flag's
    // value, so `--mass-g -80` is a domain error naming the mass, not clap's "unexpected
    // argument '-80'".
    let base = ["--velocity-m-s", "900", "--obliquity-deg", "30"];
    let cases: &[(&[&str], &[&str], &str)] = &[
        (
            &[],
            &["--velocity-m-s", "900", "--obliquity-deg", "90"],
            "obliquity 90 deg",
        ),
        (
            &[],
            &["--velocity-m-s", "-5", "--obliquity-deg", "30"],
            "velocity -5 m/s",
        ),
        (&base, &["--mass-g", "-80"], "mass -0.08 kg"),
        (
            &base,
            &["--nose", "cone", "--length-mm", "10"],
            "not shorter than the projectile length",
        ),
        (&base, &["--material", "brass"], "unknown material 'brass'"),
        (
            &base,
            &["--free-surface", "glue"],
            "free-surface treatment 'glue'",
        ),
    ];
    for (head, extra, needle) in cases {
        let mut args = vec!["simulate"];
        args.extend_from_slice(head);
        args.extend_from_slice(extra);
        let out = ricochet(&args);
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: "), "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
    }
}

#[test]
fn trajectory_csv_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("traj.csv");
    let out = ricochet(&[
        "simulate",
        "--nose",
        "ogive",
        "--velocity-m-s",
        "900",
        "--obliquity-deg",
        "75",
        "--trajectory",
        path.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let j = json_of(&out);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("t_s,tip_x_m,tip_y_m,cg_x_m,cg_y_m"),
        "{header}"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    assert!(rows.len() > 10);
    assert!(rows
        .iter()
        .all(|r| r.len() == 13 && r.iter().all(|x| x.is_finite())));
    // Time increases; the first speed is the impact speed.
    assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]));
    assert!((rows[0][7] - 900.0).abs() < 1e-6);
    let min_tip_y = rows.iter().map(|r| r[2]).fold(f64::INFINITY, f64::min);
    assert!((-min_tip_y - j["tip_depth_m"].as_f64().unwrap()).abs() < 1e-9);
}

#[test]
fn critical_angle_prints_angle_and_bracket() {
    let out = ricochet(&[
        "critical-angle",
        "--nose",
        "ogive",
        "--material",
        "35CrMnSi",
        "--velocity-m-s",
        "900",
        "--format",
        "json",
    ]);
    let j = json_of(&out);
    let a = j["critical_obliquity_deg"].as_f64().unwrap();
    let b = j["bracket_deg"].as_array().unwrap();
    let (lo, hi) = (b[0].as_f64().unwrap(), b[1].as_f64().unwrap());
    assert!(lo <= a && a <= hi && hi - lo <= 0.1 + 1e-9, "{j}");
    // What the monotone flag was checked at, in the default set: every 5 deg.
    assert_eq!(j["scan_step_deg"], 5.0, "{j}");
    assert!(j["monotone"].is_boolean());
    // Just below the bracket the shot bites, just above it ricochets.
    let shot = |ob: f64| {
        let o = ricochet(&[
            "simulate",
            "--nose",
            "ogive",
            "--velocity-m-s",
            "900",
            "--obliquity-deg",
            &format!("{ob}"),
            "--format",
            "json",
        ]);
        json_of(&o)["outcome"].as_str().unwrap().to_string()
    };
    assert_eq!(shot(hi + 0.5), "ricochet");
    assert_ne!(shot(lo - 0.5), "ricochet");
}

/// Without --params the fit starts from the shipped default set and improves on it; from a set
/// where the fitted parameters do nothing (no layer, so its strength factor is inert) it says so.
#[test]
fn calibrate_starts_from_the_default_and_warns_on_an_inert_start() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("two.csv");
    std::fs::write(
        &data,
        "nose,velocity_m_s,measured\nogive,800,56\nogive,1000,68\n",
    )
    .unwrap();
    let inert = dir.path().join("inert.toml");
    std::fs::write(&inert, "name = \"inert\"\nspall_depth_calibres = 0.0\n").unwrap();
    let fit = |start: Option<&std::path::Path>, out: &str| {
        let out_p = dir.path().join(out);
        let mut args = vec![
            "model".to_string(),
            "calibrate".into(),
            "--data".into(),
            data.to_str().unwrap().into(),
            "--fit".into(),
            "spall_depth,spall_factor".into(),
            "--out".into(),
            out_p.to_str().unwrap().into(),
            "--max-evaluations".into(),
            "12".into(),
            "--format".into(),
            "json".into(),
        ];
        if let Some(p) = start {
            args.push("--params".into());
            args.push(p.to_str().unwrap().into());
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        ricochet(&refs)
    };
    let from_default = fit(None, "a.toml");
    let err = String::from_utf8_lossy(&from_default.stderr).to_string();
    assert!(
        !err.contains("warning: the fit found nothing better"),
        "{err}"
    );
    let from_inert = fit(Some(&inert), "b.toml");
    let err = String::from_utf8_lossy(&from_inert.stderr).to_string();
    assert!(
        err.contains("warning: the fit found nothing better"),
        "{err}"
    );
    assert!(
        json_of(&from_default)["rms_deg"].as_f64().unwrap()
            < json_of(&from_inert)["rms_deg"].as_f64().unwrap()
    );
}

#[test]
fn calibrate_writes_a_loadable_named_set() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("one.csv");
    std::fs::write(&data, "nose,velocity_m_s,measured\nogive,900,70\n").unwrap();
    let out_p = dir.path().join("fit.toml");
    let out = ricochet(&[
        "model",
        "calibrate",
        "--data",
        data.to_str().unwrap(),
        "--fit",
        "spall_factor",
        "--out",
        out_p.to_str().unwrap(),
        "--max-evaluations",
        "6",
        "--name",
        "tiny",
        "--format",
        "json",
    ]);
    let j = json_of(&out);
    assert_eq!(j["name"], "tiny");
    let text = std::fs::read_to_string(&out_p).unwrap();
    assert!(text.contains("name = \"tiny\""));
    assert!(text.contains("model calibrate"), "the command is saved");
    let sim = ricochet(&[
        "critical-angle",
        "--velocity-m-s",
        "900",
        "--params",
        out_p.to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(json_of(&sim)["params"], "tiny");
    // Overwriting the input is refused.
    let bad = ricochet(&[
        "model",
        "calibrate",
        "--data",
        data.to_str().unwrap(),
        "--fit",
        "spall_factor",
        "--out",
        data.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    // An unknown parameter name is an input error.
    let bad = ricochet(&[
        "model",
        "calibrate",
        "--data",
        data.to_str().unwrap(),
        "--fit",
        "colour",
        "--out",
        out_p.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
}

/// `simulate` at 900 m/s and 30 deg with the parameter set in `p`.
fn simulate_with_params(p: &Path) -> Output {
    ricochet(&[
        "simulate",
        "--velocity-m-s",
        "900",
        "--obliquity-deg",
        "30",
        "--params",
        p.to_str().unwrap(),
    ])
}

#[test]
fn bad_params_file_exits_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, "spall_factor = \"lots\"\n").unwrap();
    let out = simulate_with_params(&p);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("bad.toml"));
    assert!(Path::new(&p).exists());
}

#[test]
fn model_map_small_grid() {
    let out = ricochet(&[
        "model",
        "map",
        "--velocity-lo-m-s",
        "800",
        "--velocity-hi-m-s",
        "1000",
        "--velocities",
        "2",
        "--format",
        "json",
    ]);
    let j = json_of(&out);
    let cells = j.as_array().unwrap();
    assert_eq!(cells.len(), 4 * 3 * 2);
    assert!(String::from_utf8_lossy(&out.stderr).contains("critical angles in"));
    // The CSV carries the same angles in full.
    let csv = ricochet(&[
        "model",
        "map",
        "--velocity-lo-m-s",
        "800",
        "--velocity-hi-m-s",
        "1000",
        "--velocities",
        "2",
        "--format",
        "csv",
    ]);
    let text = String::from_utf8_lossy(&csv.stdout).into_owned();
    let first: Vec<&str> = text.lines().nth(1).unwrap().split(',').collect();
    let from_json = cells
        .iter()
        .find(|c| {
            c["nose"] == first[0]
                && c["material"] == first[1]
                && c["critical"]["velocity_m_s"] == 800.0
        })
        .unwrap()["critical"]["critical_obliquity_deg"]
        .as_f64()
        .unwrap();
    assert_eq!(first[3].parse::<f64>().unwrap(), from_json, "{text}");
}

#[test]
fn tunnel_shank_contact_loads_from_a_params_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("tunnel.toml");
    std::fs::write(
        &p,
        "name = \"tunnel-none\"\nfree_surface = \"none\"\nshank_contact = \"tunnel\"\n",
    )
    .unwrap();
    let out = ricochet(&[
        "critical-angle",
        "--nose",
        "ogive",
        "--velocity-m-s",
        "900",
        "--params",
        p.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let j = json_of(&out);
    assert_eq!(j["params"], "tunnel-none");
    let a = j["critical_obliquity_deg"].as_f64().unwrap();
    assert!((20.0..90.0).contains(&a), "{j}");
    // A misspelt contact mode is an input error naming the file.
    std::fs::write(&p, "shank_contact = \"tube\"\n").unwrap();
    let bad = simulate_with_params(&p);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("tunnel.toml") && err.contains("tube"), "{err}");
}

/// Li & Chen's crater with nothing else: a rigid set (the previous default), the ramp free
/// surface, no friction, no yaw (JSON out).
const CRATER_FLAGS: [&str; 10] = [
    "--params",
    "params/table1-crack-speed.toml",
    "--free-surface",
    "ramp",
    "--friction",
    "0",
    "--yaw-deg",
    "0",
    "--format",
    "json",
];

/// Li & Chen (2003) closed-form depth, m, of a rigid projectile at normal incidence (deep form,
/// X/d > k; the shallow form for X/d <= k): I = M V^2 / (S d^3 fc), N = M / (N* rho d^3),
/// k = 0.707 + H/d. Written out here from the reference README, independently of the crate.
fn li_chen_depth_m(m: f64, d: f64, v: f64, s_fc: f64, rho: f64, nstar: f64, h_over_d: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let i = m * v * v / (s_fc * d.powi(3));
    let n = m / (nstar * rho * d.powi(3));
    let k = 0.707 + h_over_d;
    let deep = (2.0 / pi) * n * ((1.0 + i / n) / (1.0 + k * pi / (4.0 * n))).ln() + k;
    let xd = if deep > k {
        deep
    } else {
        ((4.0 * k * i / pi) * (1.0 + k * pi / (4.0 * n)) / (1.0 + i / n)).sqrt()
    };
    xd * d
}

/// Issue 12's joint depth-and-ricochet set.
const JOINT_SET: &str = "params/joint-eroding-tangent.toml";

/// The four paper noses with Li & Chen's N* and H/d (see
/// `normal_depth_from_the_cli_matches_li_chen_with_the_crater_ramp` for their derivation).
fn li_chen_noses() -> [(&'static str, f64, f64); 4] {
    [
        ("flat", 1.0, 0.0),
        ("hemispherical", 0.5, 0.5),
        ("ogive", 1.0 / 9.0 - 1.0 / 216.0, (2.75f64).sqrt()),
        ("conical", 0.1, 1.5),
    ]
}

/// Depth of Forrestal's shot (anchors.csv: 0.906 kg, 26.9 mm, CRH 2, 277 m/s at normal
/// incidence into fc 35.2 MPa, rho 2370, S = 12; 173 mm measured) by `simulate` with `flags`.
fn forrestal_depth_m(flags: &[&str]) -> f64 {
    let mut args = vec![
        "simulate",
        "--nose",
        "ogive",
        "--crh",
        "2",
        "--diameter-mm",
        "26.9",
        "--mass-g",
        "906",
        "--velocity-m-s",
        "277",
        "--obliquity-deg",
        "0",
        "--target-fc-mpa",
        "35.2",
        "--target-density-kg-m3",
        "2370",
        "--target-s",
        "12",
    ];
    args.extend(flags);
    json_of(&ricochet(&args))["depth_m"].as_f64().unwrap()
}

#[test]
fn the_joint_set_gives_depths_with_no_other_flags() {
    // Issue 12: `simulate --obliquity-deg 0` with the joint set (params/joint-eroding-tangent.toml;
    // not the default, see params/README.md) is a depth model, within 10 % of Li & Chen's closed
    // form (written out above, independently of the crate) for the four noses at 300-1000 m/s,
    // and of Forrestal's measured 173 mm; no other flag switched, no layer warning. Li & Chen's
    // form is for a rigid body: the eroding body is shortened as it erodes, so its deepest point
    // is the eroded face. The check is on the depth plus the eroded length of shank (eroded mass
    // over the steel's 7850 kg/m^3 and the 10 mm section), the uneroded tip's depth that the
    // model reported before the shortened body; the flat body at 1000 m/s erodes 2.5 calibres and
    // its depth alone is 14 % short (params/README.md).
    let s_fc = 82.6 * 40f64.powf(-0.544) * 40e6;
    let section_m2 = std::f64::consts::FRAC_PI_4 * 0.01 * 0.01;
    for (nose, nstar, h) in li_chen_noses() {
        for v in ["300", "1000"] {
            let out = json_of(&ricochet(&[
                "simulate",
                "--params",
                JOINT_SET,
                "--nose",
                nose,
                "--velocity-m-s",
                v,
                "--obliquity-deg",
                "0",
                "--format",
                "json",
            ]));
            let eroded_m = out["eroded_mass_kg"].as_f64().unwrap() / (7850.0 * section_m2);
            let got = out["depth_m"].as_f64().unwrap() + eroded_m;
            let want = li_chen_depth_m(0.08, 0.01, v.parse().unwrap(), s_fc, 2400.0, nstar, h);
            assert!(
                (got / want - 1.0).abs() < 0.10,
                "{nose} {v}: {got} vs {want}"
            );
            assert!(
                !out["warnings"].to_string().contains("spalled layer"),
                "{out}"
            );
        }
    }
    let got = forrestal_depth_m(&["--params", JOINT_SET, "--format", "json"]);
    assert!((got / 0.173 - 1.0).abs() < 0.10, "Forrestal shot {got} m");
}

#[test]
fn normal_depth_from_the_cli_matches_li_chen_with_the_crater_ramp() {
    // `--free-surface ramp` (Li & Chen's crater), no friction, no yaw: the paper's 10 mm, 80 g
    // bodies into C40 (S fc = 82.6 fc^-0.544 fc, fc = 40 MPa, rho 2400) within 2 % for all four
    // noses at 300-1000 m/s. N*: flat 1, hemisphere 1/2, ogive CRH 3 1/9 - 1/216, cone 1.5
    // calibres 1/(1 + 4 * 1.5^2) = 1/10; H/d: 0, 1/2, sqrt(3 - 1/4), 1.5.
    let s_fc = 82.6 * 40f64.powf(-0.544) * 40e6;
    for (nose, nstar, h) in li_chen_noses() {
        for v in [300.0, 600.0, 1000.0] {
            let vs = v.to_string();
            let mut args = vec![
                "simulate",
                "--nose",
                nose,
                "--velocity-m-s",
                &vs,
                "--obliquity-deg",
                "0",
            ];
            args.extend(CRATER_FLAGS);
            let out = json_of(&ricochet(&args));
            let got = out["depth_m"].as_f64().unwrap();
            let want = li_chen_depth_m(0.08, 0.01, v, s_fc, 2400.0, nstar, h);
            assert!(
                (got / want - 1.0).abs() < 0.02,
                "{nose} {v}: model {got} m, Li & Chen {want} m"
            );
        }
    }
    // Forrestal's shot (anchors.csv): 0.906 kg, 26.9 mm, CRH 2, 277 m/s, fc 35.2 MPa, rho 2370,
    // S = 12: 173 mm measured; the same flags within 10 %.
    let got = forrestal_depth_m(&CRATER_FLAGS);
    assert!((got / 0.173 - 1.0).abs() < 0.10, "Forrestal shot {got} m");
}

#[test]
fn a_grazing_shot_is_a_ricochet_and_an_unfollowable_one_is_an_input_error() {
    // 89.995 deg is inside the domain (< 90): with the previous default set the body skims the
    // surface for the whole time cap without a decision, which is a ricochet, not an internal
    // failure. (The default set turns it out within 15 ms, a plain ricochet.)
    let out = json_of(&ricochet(&[
        "simulate",
        "--params",
        "params/table1-crack-speed.toml",
        "--velocity-m-s",
        "900",
        "--obliquity-deg",
        "89.995",
        "--format",
        "json",
    ]));
    assert_eq!(out["outcome"], "ricochet");
    let warnings = out["warnings"].to_string();
    assert!(warnings.contains("grazed the surface"), "{warnings}");
    // A 1000 kg, 10 mm body (1.6 km long) outruns the caps: exit 2 naming them.
    let o = ricochet(&[
        "simulate",
        "--velocity-m-s",
        "900",
        "--obliquity-deg",
        "30",
        "--mass-g",
        "1e6",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("t_max_s and max_steps"));
}

#[test]
fn a_ricochet_that_comes_to_rest_reports_no_exit() {
    // With the previous default set, 900 m/s at 65 deg reverses its normal velocity at shallow
    // depth (a ricochet by the stated rule) but stops inside the target: no exit to report.
    let out = json_of(&ricochet(&[
        "simulate",
        "--params",
        "params/table1-crack-speed.toml",
        "--velocity-m-s",
        "900",
        "--obliquity-deg",
        "65",
        "--format",
        "json",
    ]));
    assert_eq!(out["outcome"], "ricochet");
    assert!(
        out["warnings"].to_string().contains("came to rest"),
        "{out}"
    );
    assert_eq!(out["exit_velocity_m_s"], 0.0);
    assert!(out["exit_angle_deg"].is_null());
}

#[test]
fn flags_that_would_be_ignored_are_refused() {
    let data = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/reference/penetration/anchors.csv"
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.toml");
    let out = out.to_str().unwrap();
    let folder = dir.path().to_str().unwrap();
    for (args, says) in [
        (
            vec!["simulate", "--nose", "conical", "--crh", "3"],
            "--crh applies to an ogive",
        ),
        (
            vec!["simulate", "--nose", "ogive", "--cone-length-calibres", "2"],
            "apply to a conical nose",
        ),
        (
            vec![
                "simulate",
                "--nose",
                "conical",
                "--cone-length-calibres",
                "2",
                "--cone-half-angle-deg",
                "20",
            ],
            "give one",
        ),
        (
            vec![
                "model",
                "calibrate",
                "--data",
                data,
                "--fit",
                "yaw_deg,yaw_deg",
                "--out",
                out,
            ],
            "listed twice",
        ),
        (
            vec![
                "model",
                "calibrate",
                "--data",
                data,
                "--fit",
                "yaw_deg",
                "--out",
                folder,
            ],
            "is a folder",
        ),
        (
            vec![
                "model",
                "calibrate",
                "--data",
                data,
                "--fit",
                "yaw_deg",
                "--out",
                out,
                "--max-evaluations",
                "0",
            ],
            "max-evaluations",
        ),
    ] {
        let mut full = args.clone();
        if args[0] == "simulate" {
            full.extend(["--velocity-m-s", "900", "--obliquity-deg", "60"]);
        }
        let o = ricochet(&full);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{full:?}: {err}");
        assert!(err.contains(says), "{full:?}: {err}");
    }
    assert!(!dir.path().join("p.toml").exists());
}

#[test]
fn a_depth_from_the_calibrated_layer_says_where_to_get_a_depth() {
    // The previous default's spalled layer (by the secant, there at normal incidence too) was
    // fitted to critical angles; an embedment reports a depth through it, and the warning names
    // the crater settings that reproduce Li & Chen.
    let out = json_of(&ricochet(&[
        "simulate",
        "--params",
        "params/table1-crack-speed.toml",
        "--velocity-m-s",
        "300",
        "--obliquity-deg",
        "0",
        "--format",
        "json",
    ]));
    assert_eq!(out["outcome"], "embed");
    let w = out["warnings"].to_string();
    assert!(
        w.contains("fitted to critical angles, not to depths"),
        "{w}"
    );
    assert!(w.contains("--free-surface ramp --yaw-deg 0"), "{w}");
}

#[test]
fn a_thin_slab_is_perforated_and_a_thick_one_is_not() {
    let shot = |mm: &str| {
        json_of(&ricochet(&[
            "simulate",
            "--velocity-m-s",
            "900",
            "--obliquity-deg",
            "0",
            "--free-surface",
            "ramp",
            "--yaw-deg",
            "0",
            "--target-thickness-mm",
            mm,
            "--format",
            "json",
        ]))
    };
    let thin = shot("20");
    assert_eq!(thin["outcome"], "perforate", "{thin}");
    // Through the slab, the depth of penetration is the slab.
    assert_eq!(thin["depth_m"], 0.02, "{thin}");
    let v = thin["exit_velocity_m_s"].as_f64().unwrap();
    assert!(0.0 < v && v < 900.0, "{thin}");
    let thicker = shot("60");
    assert_eq!(thicker["outcome"], "perforate", "{thicker}");
    assert!(
        thicker["exit_velocity_m_s"].as_f64().unwrap() < v,
        "{thicker}"
    );
    let thick = shot("800");
    assert_eq!(thick["outcome"], "embed", "{thick}");
}

#[test]
fn model_validate_prints_the_contract_and_meets_its_targets() {
    // Issue 12: leave-one-out over Table 1 and the Table 4 hold-out (the hemispherical and
    // conical noses, which Table 1 does not have), the default set, no flags.
    let j = json_of(&ricochet(&["model", "validate", "--format", "json"]));
    let loo = j["loo"].as_array().unwrap();
    assert_eq!(loo.len(), 6, "{j}");
    for r in loo {
        for k in [
            "velocity_m_s",
            "measured_deg",
            "predicted_deg",
            "sd_deg",
            "low_deg",
            "high_deg",
        ] {
            assert!(r[k].is_number(), "{k}: {r}");
        }
        assert!(r["nose"].is_string());
        let (lo, p, hi) = (
            r["low_deg"].as_f64().unwrap(),
            r["predicted_deg"].as_f64().unwrap(),
            r["high_deg"].as_f64().unwrap(),
        );
        assert!(
            lo < p && p < hi && r["sd_deg"].as_f64().unwrap() > 0.0,
            "{r}"
        );
    }
    let holdout = j["holdout"].as_array().unwrap();
    assert_eq!(holdout.len(), 6, "{j}");
    for r in holdout {
        let nose = r["nose"].as_str().unwrap();
        assert!(nose == "hemispherical" || nose == "conical", "{r}");
        for k in [
            "velocity_m_s",
            "range_low_deg",
            "range_high_deg",
            "predicted_deg",
            "low_deg",
            "high_deg",
        ] {
            assert!(r[k].is_number(), "{k}: {r}");
        }
    }
    // The targets of issue 12 (computed here from the rows, not read from the summary fields).
    let f = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap();
    let rms = (loo
        .iter()
        .map(|r| (f(r, "measured_deg") - f(r, "predicted_deg")).powi(2))
        .sum::<f64>()
        / 6.0)
        .sqrt();
    assert!((rms - f(&j, "rms_deg")).abs() < 1e-9);
    assert!(rms <= 3.0, "leave-one-out RMS {rms}");
    let covered = loo
        .iter()
        .filter(|r| {
            f(r, "low_deg") <= f(r, "measured_deg") && f(r, "measured_deg") <= f(r, "high_deg")
        })
        .count();
    assert!((f(&j, "coverage") - covered as f64 / 6.0).abs() < 1e-12);
    assert!(covered >= 5, "{covered} of 6 covered: {j}");
    let overlap = holdout
        .iter()
        .filter(|r| {
            f(r, "low_deg") <= f(r, "range_high_deg") && f(r, "range_low_deg") <= f(r, "high_deg")
        })
        .count();
    assert!(overlap >= 5, "{overlap} of 6 overlapped: {j}");
}

#[test]
fn model_validate_leave_one_out_does_not_see_the_left_out_row() {
    // Moving one measured angle by 10 deg changes every other row's prediction and not its own:
    // its own prediction is fitted without it.
    let dir = tempfile::tempdir().unwrap();
    let table = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/datasets/paper_table1_critical_angles.csv"
    ))
    .unwrap();
    let moved = table.replace("ogive,925,64", "ogive,925,74");
    assert_ne!(moved, table);
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    std::fs::write(&a, &table).unwrap();
    std::fs::write(&b, &moved).unwrap();
    let run = |p: &Path| {
        json_of(&ricochet(&[
            "model",
            "validate",
            "--data",
            p.to_str().unwrap(),
            "--format",
            "json",
        ]))
    };
    let (ja, jb) = (run(&a), run(&b));
    for (ra, rb) in ja["loo"]
        .as_array()
        .unwrap()
        .iter()
        .zip(jb["loo"].as_array().unwrap())
    {
        let moved_row = ra["nose"] == "ogive" && ra["velocity_m_s"] == 925.0;
        let (pa, pb) = (
            ra["predicted_deg"].as_f64().unwrap(),
            rb["predicted_deg"].as_f64().unwrap(),
        );
        if moved_row {
            assert_eq!(pa, pb, "{ra} / {rb}");
            assert_eq!(rb["measured_deg"], 74.0);
        } else {
            assert!((pa - pb).abs() > 1e-3, "{ra} / {rb}");
        }
    }
}

#[test]
fn model_validate_names_a_bad_holdout_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t4.csv");
    std::fs::write(
        &p,
        "nose,velocity_m_s,low_deg,high_deg\nconical,900,57,abc\n",
    )
    .unwrap();
    let out = ricochet(&["model", "validate", "--holdout", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("t4.csv") && err.contains("line 2") && err.contains("high_deg"),
        "{err}"
    );
}

#[test]
fn critical_angle_json_carries_the_prediction() {
    let j = json_of(&ricochet(&[
        "critical-angle",
        "--nose",
        "conical",
        "--velocity-m-s",
        "900",
        "--format",
        "json",
    ]));
    assert!(j["critical_obliquity_deg"].is_number(), "{j}");
    let p = &j["prediction"];
    let f = |k: &str| p[k].as_f64().unwrap_or_else(|| panic!("{k}: {j}"));
    assert_eq!(f("level"), 0.95);
    assert!(
        f("low_deg") < f("mean_deg") && f("mean_deg") < f("high_deg"),
        "{p}"
    );
    assert!(f("sd_deg") > 0.0);
    // An interval of about +-1.96 sd (a mixture of normals over the scatter: close to it).
    let half = 0.5 * (f("high_deg") - f("low_deg"));
    assert!((half / f("sd_deg") - 1.96).abs() < 0.3, "{p}");
    // A set without a discrepancy fit: null.
    let dir = tempfile::tempdir().unwrap();
    let bare = dir.path().join("bare.toml");
    std::fs::write(&bare, "name = \"bare\"\n").unwrap();
    let j = json_of(&ricochet(&[
        "critical-angle",
        "--nose",
        "ogive",
        "--velocity-m-s",
        "900",
        "--params",
        bare.to_str().unwrap(),
        "--format",
        "json",
    ]));
    assert!(j["prediction"].is_null(), "{j}");
}

#[test]
fn the_tate_set_erodes_a_flat_rod_as_tate_and_counts_no_rest_as_a_ricochet() {
    // params/joint-eroding-tate.toml (issue 12, fourth session). The flat steel rod at 1000 m/s
    // and normal incidence against the Tate-Alekseevskii rod with the same target resistance
    // (S fc, B = 1) and Li & Chen's crater ramp over 0.707 calibres: 342.9 mm deep, 2.75
    // calibres eroded, integrated on its own by `tate_flat` in params/must_holds.py (Python,
    // RK4 with a 2e-8 s step; `python3 params/must_holds.py BINARY params/joint-eroding-tate.toml`,
    // run 2026-12-18).
    let tate_set = "params/joint-eroding-tate.toml";
    let normal = json_of(&ricochet(&[
        "simulate",
        "--params",
        tate_set,
        "--nose",
        "flat",
        "--velocity-m-s",
        "1000",
        "--obliquity-deg",
        "0",
        "--format",
        "json",
    ]));
    let depth = normal["depth_m"].as_f64().unwrap();
    assert!((depth / 0.3429 - 1.0).abs() < 0.01, "{normal}");
    let section_m2 = std::f64::consts::FRAC_PI_4 * 0.01 * 0.01;
    let eroded_cal = normal["eroded_mass_kg"].as_f64().unwrap() / (7850.0 * section_m2) / 0.01;
    assert!((eroded_cal / 2.75 - 1.0).abs() < 0.03, "{normal}");
    // The flat aluminium body at 920 m/s and 20 deg stops 110 mm deep; the joint set counts the
    // reversal of its last m/s as a ricochet (at rest), the Tate set's rest rule as what it is.
    let oblique = |set: &str| {
        json_of(&ricochet(&[
            "simulate",
            "--params",
            set,
            "--nose",
            "flat",
            "--material",
            "aluminium",
            "--velocity-m-s",
            "920",
            "--obliquity-deg",
            "20",
            "--format",
            "json",
        ]))
    };
    assert_eq!(oblique(JOINT_SET)["outcome"], "ricochet");
    assert_eq!(oblique(tate_set)["outcome"], "embed");
}

/// The first row (t, tip y, speed) of a trajectory CSV whose normal velocity turns outward
/// inside the target, and the speed of the row before it.
fn first_reversal(path: &Path) -> Option<(f64, f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    // Columns: t_s 0, tip_y_m 2, vy_m_s 6, speed_m_s 7.
    rows.windows(2)
        .find(|w| w[0][6] <= 0.0 && w[1][6] > 0.0 && w[0][2] < 0.0)
        .map(|w| (w[0][7], w[1][7], -w[0][2]))
}

#[test]
fn a_default_set_rest_reversal_is_a_rest_under_the_rest_rule() {
    // The default set (table1-crack-speed), hemispherical aluminium at 800 m/s and 55 deg: the
    // old rule calls it a ricochet that "came to rest", which puts the default map's critical
    // angle at 54.96 deg (all ricochet only above 75.74 deg). Hand check of the JSON and the
    // trajectory CSV (params/README.md, issue 12 fifth session): the normal velocity reverses in
    // the step where the speed falls from 32.50 to 17.33 m/s (27 m/s interpolated, 3.4 % of the
    // impact speed, 0.11 % of its kinetic energy) with the tip 104.1 mm (10.4 calibres) deep,
    // and the body then stops there (3.5 m/s at the last step); depth 109.3 mm. With
    // `rest_speed_fraction = 0.1` (80 m/s here) the same path is an embed. The depth and the
    // reversal's speed and place are the model's own output, pinned as regression values; what
    // the test holds independently is the rule: a reversal at 3.4 % of the impact speed, below
    // the 10 % threshold, is a rest, and the path is the same under both rules.
    let dir = tempfile::tempdir().unwrap();
    let shot = |params: Option<&Path>, traj: &Path| {
        let mut args = vec![
            "simulate",
            "--nose",
            "hemispherical",
            "--material",
            "aluminium",
            "--velocity-m-s",
            "800",
            "--obliquity-deg",
            "55",
            "--trajectory",
            traj.to_str().unwrap(),
            "--format",
            "json",
        ];
        if let Some(p) = params {
            args.extend(["--params", p.to_str().unwrap()]);
        }
        json_of(&ricochet(&args))
    };
    let old_path = dir.path().join("old.csv");
    let old = shot(None, &old_path);
    assert_eq!(old["params"], "table1-crack-speed", "{old}");
    assert_eq!(old["outcome"], "ricochet", "{old}");
    assert!(
        old["warnings"].to_string().contains("came to rest"),
        "{old}"
    );
    let depth_mm = old["depth_m"].as_f64().unwrap() * 1e3;
    assert!((depth_mm - 109.3).abs() < 1.0, "{depth_mm}");
    let (before, after, tip_depth_m) = first_reversal(&old_path).expect("a reversal");
    assert!(
        before < 40.0 && after > 5.0 && after < before,
        "{before} {after}"
    );
    assert!(tip_depth_m > 0.10 && tip_depth_m < 0.11, "{tip_depth_m}");

    let text = std::fs::read_to_string("params/default.toml").unwrap();
    let with_rule = text.replacen(
        "\n[provenance]",
        "\nrest_speed_fraction = 0.1\n\n[provenance]",
        1,
    );
    assert_ne!(with_rule, text);
    let set = dir.path().join("rest.toml");
    std::fs::write(&set, with_rule).unwrap();
    let new_path = dir.path().join("new.csv");
    let new = shot(Some(&set), &new_path);
    assert_eq!(new["outcome"], "embed", "{new}");
    assert!(
        !new["warnings"].to_string().contains("came to rest"),
        "{new}"
    );
    // The same path: the rule changes only the name of its ending.
    assert!((new["depth_m"].as_f64().unwrap() * 1e3 - depth_mm).abs() < 1e-6);
    assert_eq!(
        first_reversal(&new_path),
        Some((before, after, tip_depth_m))
    );
}
