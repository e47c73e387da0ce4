//! End-to-end tests of the data engine's commands (`velocity`, `summary`, `critical-angle --data`)
//! on the real files in tests/data/ and datasets/, run through the built binary.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn dataset(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("datasets")
        .join(name)
}

/// Runs the binary: (exit code, stdout, stderr).
fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args(args)
        .output()
        .expect("the ricochet binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json_of(args: &[&str]) -> Value {
    let (code, stdout, stderr) = run(args);
    assert_eq!(code, 0, "{args:?}: {stderr}");
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{args:?}: not JSON ({e}): {stdout}"))
}

fn p(path: &Path) -> &str {
    path.to_str().expect("test paths are UTF-8")
}

fn close(a: &Value, b: f64, tol: f64) -> bool {
    a.as_f64().is_some_and(|x| (x - b).abs() <= tol)
}

/// The shot object with this id.
fn shot<'a>(v: &'a Value, id: &str) -> &'a Value {
    v["shots"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["shot_id"] == id)
        .unwrap_or_else(|| panic!("no shot {id} in {v}"))
}

/// (line, shot_id, codes) of every rejected row.
fn rejected(v: &Value) -> Vec<(u64, Option<String>, Vec<String>)> {
    v["rejected"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["line"].as_u64().unwrap(),
                r["shot_id"].as_str().map(String::from),
                r["codes"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|c| c.as_str().unwrap().to_string())
                    .collect(),
            )
        })
        .collect()
}

#[test]
fn velocity_and_uncertainty_match_hand_values() {
    let v = json_of(&["velocity", p(&data("log_rejects.csv")), "--format", "json"]);
    // G1: 1 m / 1250 us = 800 m/s; u = 800 sqrt((0.001/sqrt3)^2 + (0.1/sqrt6/1250)^2) = 0.4626186334336308.
    let g1 = shot(&v, "G1");
    assert_eq!(g1["velocity_m_s"], 800.0);
    assert!(close(&g1["velocity_sd_m_s"], 0.4626186334336308, 1e-12));
    assert_eq!(g1["line"], 4);
    // No --cd: no drag model, the impact velocity is the measured one.
    assert_eq!(g1["impact_velocity_m_s"], 800.0);
    assert_eq!(g1["drag_model"], "none");
    // G2: 2 m / 2500 us = 800 m/s; u = 800 sqrt((0.001/sqrt3/2)^2 + (0.1/sqrt6/2500)^2) = 0.2313093167168154.
    assert!(close(
        &shot(&v, "G2")["velocity_sd_m_s"],
        0.2313093167168154,
        1e-12
    ));
    // G3: 1 m / 1000 us = 1000 m/s; u = 1000 sqrt(3.35e-7) = 0.5787918451395113.
    let g3 = shot(&v, "G3");
    assert_eq!(g3["velocity_m_s"], 1000.0);
    assert!(close(&g3["velocity_sd_m_s"], 0.5787918451395113, 1e-12));
    assert_eq!(
        v["shots"].as_array().unwrap().len(),
        4,
        "G1-G3 and LEVEL (no design given)"
    );
    // CSV carries the same numbers in full (the table rounds them).
    let (code, csv, err) = run(&["velocity", p(&data("log_rejects.csv")), "--format", "csv"]);
    assert_eq!(code, 0, "{err}");
    let g1_row: Vec<&str> = csv
        .lines()
        .find(|l| l.starts_with("G1,"))
        .unwrap()
        .split(',')
        .collect();
    assert_eq!(g1_row[3].parse::<f64>().unwrap(), 0.4626186334336308);
}

#[test]
fn drag_extrapolation_to_the_target_face() {
    // --cd 0.3, 80 g, 10 mm, rho 1.225: lambda = 0.16 / (1.225 * 0.3 * pi * 1e-4 / 4)
    // = 5543.355841023838 m; G1's midpoint is 0.5 + 4.5 = 5 m from the face:
    // v_i = 800 exp(-5 / lambda) = 799.2787407672331; with 10 % on C_D,
    // u_i = hypot(0.4626186334336308 e^{-x/l}, v_i (x/l) 0.1) = 0.46779026256835865.
    let v = json_of(&[
        "velocity",
        p(&data("log_rejects.csv")),
        "--cd",
        "0.3",
        "--format",
        "json",
    ]);
    let g1 = shot(&v, "G1");
    assert_eq!(g1["drag_model"], "cd");
    assert!(close(&g1["decay_length_m"], 5543.355841023838, 1e-9));
    assert!(close(&g1["impact_velocity_m_s"], 799.2787407672331, 1e-9));
    assert!(close(
        &g1["impact_velocity_sd_m_s"],
        0.46779026256835865,
        1e-12
    ));
    // G2 (80.1 g, lambda = 2 * 0.0801 / (1.225 * 0.3 * pi * 1e-4 / 4) = 5550.285035825118 m) has a 2 m base:
    // 1 + 4.5 = 5.5 m: 800 exp(-5.5 / lambda) = 799.2076405764165.
    assert!(close(
        &shot(&v, "G2")["impact_velocity_m_s"],
        799.2076405764165,
        1e-9
    ));
}

#[test]
fn every_reject_reason_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let rejects = dir.path().join("rejects.csv");
    let log = data("log_rejects.csv");
    let before = std::fs::read(&log).unwrap();
    let v = json_of(&[
        "velocity",
        p(&log),
        "--design",
        p(&data("design.csv")),
        "--rejects",
        p(&rejects),
        "--format",
        "json",
    ]);
    let r = rejected(&v);
    let expect: &[(u64, Option<&str>, &str)] = &[
        (7, Some("ZERO"), "interval_zero"),
        (8, Some("NEG"), "interval_negative"),
        (9, Some("MISS"), "interval_missing"),
        (10, Some("NOTRIG"), "channel_not_triggered"),
        (11, Some("FAST"), "velocity_out_of_range"),
        (12, Some("DUP"), "duplicate_shot_id"),
        (13, Some("DUP"), "duplicate_shot_id"),
        (14, Some("HEAVY"), "mass_off_lot"),
        (15, Some("TEXT"), "not_a_number"),
        (16, None, "missing_shot_id"),
        (17, Some("NOBASE"), "spacing_invalid"),
        (18, Some("LEVEL"), "level_not_in_design"),
    ];
    assert_eq!(r.len(), expect.len(), "{r:?}");
    for ((line, id, codes), (el, eid, ecode)) in r.iter().zip(expect) {
        assert_eq!(line, el);
        assert_eq!(id.as_deref(), *eid);
        assert_eq!(codes[0], *ecode, "line {line}: {codes:?}");
    }
    let reasons: Vec<&str> = v["rejected"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["reason"].as_str().unwrap())
        .collect();
    assert_eq!(
        reasons[3],
        "channel did not trigger: interval_us reads 'NT'"
    );
    assert_eq!(reasons[5], "duplicate shot_id 'DUP' (lines 12, 13)");
    assert_eq!(
        reasons[8].split("; ").next(),
        Some("charge_g: '6O' is not a number")
    );
    assert_eq!(
        reasons[11],
        "nose 'flat' is not a level of the design (levels: ogive)"
    );
    assert_eq!(v["shots"].as_array().unwrap().len(), 3);
    // The rejects file has the same rows, and the log is untouched.
    let text = std::fs::read_to_string(&rejects).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[1], "line,shot_id,code,reason");
    assert_eq!(lines[2], "7,ZERO,interval_zero,interval_us is zero");
    assert_eq!(lines.len(), 2 + expect.len());
    assert_eq!(std::fs::read(&log).unwrap(), before);
}

#[test]
fn screens_layout_fit_and_its_rejects() {
    let v = json_of(&["velocity", p(&data("log_screens.csv")), "--format", "json"]);
    // A: screens 0, 1, 2 m at 0, 1250, 2500 us: 800 m/s at x_ref = 1 m; the target is 1 m past
    // the last screen (3 m): var ln v = 1.672e-7 + 2^2 * 6.688e-7 (see src/data/velocity.rs).
    let a = shot(&v, "A");
    assert!(close(&a["velocity_m_s"], 800.0, 1e-9));
    assert_eq!(a["drag_model"], "fitted");
    assert!(close(
        &a["impact_velocity_sd_m_s"],
        800.0 * 2.8424e-6f64.sqrt(),
        1e-9
    ));
    let r = rejected(&v);
    assert_eq!(r[0].0, 3);
    assert_eq!(r[0].2, vec!["channel_not_triggered"]);
    assert_eq!(r[1].2, vec!["screens_out_of_order"]);
    assert_eq!(r[2].2, vec!["screens_out_of_order"]);
    let reasons: Vec<&str> = v["rejected"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["reason"].as_str().unwrap())
        .collect();
    assert_eq!(reasons[0], "channel did not trigger: t3_us is empty");
    assert_eq!(
        reasons[1],
        "screens out of order: screen3_m is not beyond screen2_m"
    );
    assert_eq!(
        reasons[2],
        "screens out of order: t3_us is not after t2_us (channels swapped?)"
    );
}

#[test]
fn column_map_renames_and_scales() {
    let v = json_of(&[
        "velocity",
        p(&data("log_mapped.csv")),
        "--map",
        p(&data("map.toml")),
        "--format",
        "json",
    ]);
    // 1.25 ms = 1250 us over 1 m: 800 m/s; 1.00 ms: 1000 m/s.
    assert_eq!(shot(&v, "A")["velocity_m_s"], 800.0);
    assert_eq!(shot(&v, "B")["velocity_m_s"], 1000.0);
    assert_eq!(shot(&v, "B")["charge_g"], 80.0);
    let (code, _, err) = run(&["velocity", p(&data("log_mapped.csv")), "--format", "json"]);
    assert_eq!(code, 2);
    assert!(err.contains("shot_id is required"), "{err}");
}

#[test]
fn unreadable_files_exit_2_with_file_and_line() {
    let cases: &[(&str, &str)] = &[
        (
            "ragged.csv",
            "ragged.csv: line 3: 2 fields where the header has 3",
        ),
        (
            "semicolon.csv",
            "line 1: the header looks semicolon-separated",
        ),
        ("tab.csv", "line 1: the header looks tab-separated"),
        ("empty.csv", "empty.csv: the file is empty"),
        (
            "header_only.csv",
            "header_only.csv: line 1: only a header, no data rows",
        ),
        ("no_timing.csv", "no timing columns"),
        ("does_not_exist.csv", "does_not_exist.csv: cannot read file"),
    ];
    for (file, message) in cases {
        let (code, stdout, stderr) = run(&["velocity", p(&data(file)), "--format", "json"]);
        assert_eq!(code, 2, "{file}: {stderr}");
        assert!(stderr.contains(message), "{file}: {stderr}");
        assert!(stdout.is_empty(), "{file}: {stdout}");
    }
}

#[test]
fn bom_and_crlf_files_read_with_true_lines() {
    for (file, line) in [("bom.csv", 3), ("crlf.csv", 4)] {
        let v = json_of(&["velocity", p(&data(file)), "--format", "json"]);
        assert_eq!(shot(&v, "A")["velocity_m_s"], 800.0, "{file}");
        let r = rejected(&v);
        assert_eq!(
            r,
            vec![(
                line,
                Some("B".to_string()),
                vec!["interval_zero".to_string()]
            )],
            "{file}"
        );
    }
}

#[test]
fn rejects_file_never_overwrites_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    std::fs::copy(data("log_rejects.csv"), &log).unwrap();
    let before = std::fs::read(&log).unwrap();
    let (code, _, err) = run(&["velocity", p(&log), "--rejects", p(&log)]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("refusing to overwrite"), "{err}");
    assert_eq!(std::fs::read(&log).unwrap(), before);
}

#[test]
fn summary_by_charge() {
    let v = json_of(&[
        "summary",
        p(&data("log_rejects.csv")),
        "--by",
        "charge_g",
        "--format",
        "json",
    ]);
    let groups = v["groups"].as_array().unwrap();
    // Good shots: G1, G2 and LEVEL at 60 g (800 m/s each), G3 at 80 g (1000 m/s).
    assert_eq!(groups.len(), 2);
    assert_eq!(groups[0]["charge_g"], 60.0);
    assert_eq!(groups[0]["n"], 3);
    assert_eq!(groups[0]["mean_velocity_m_s"], 800.0);
    assert_eq!(groups[0]["sd_velocity_m_s"], 0.0);
    assert_eq!(groups[1]["n"], 1);
    assert_eq!(groups[1]["sd_velocity_m_s"], Value::Null);
    assert_eq!(v["rejected"].as_array().unwrap().len(), 11);
    // CSV: the same numbers in full, the absent SD empty (the table writes "-").
    let (code, csv, err) = run(&[
        "summary",
        p(&data("log_rejects.csv")),
        "--by",
        "charge_g",
        "--format",
        "csv",
    ]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows[0][2], "800");
    assert_eq!(rows[1][3], "");
}

#[test]
fn summary_charge_regression_and_inverse() {
    // Good shots (charge, v): (60, 800) x3 and (80, 1000): the least-squares line passes through
    // both group means: v = 800 + 10 (charge - 60), so 900 m/s needs 70 g.
    let v = json_of(&[
        "summary",
        p(&data("log_rejects.csv")),
        "--by",
        "charge_g",
        "--target-velocity-m-s",
        "900",
        "--format",
        "json",
    ]);
    let reg = &v["charge_regression"];
    assert!(
        close(&reg["coefficients"][1]["estimate"], 10.0, 1e-9),
        "{reg}"
    );
    assert!(close(&reg["inverse"][0]["charge_g"], 70.0, 1e-6), "{reg}");
}

#[test]
fn critical_angle_from_outcomes_per_group() {
    let v = json_of(&[
        "critical-angle",
        "--data",
        p(&data("shots_binary.csv")),
        "--by",
        "nose,material",
        "--format",
        "json",
    ]);
    let groups = v.as_array().unwrap();
    let find = |nose: &str| groups.iter().find(|g| g["nose"] == nose).unwrap();
    // Ogive, logit: statsmodels gives x50 = 59.24488220336144 (scripts/statsmodels_binary.py), the
    // profile interval by scipy [54.39236793904132, 63.99596287427352]; 16 shots (no-test left out).
    let ogive = find("ogive");
    assert_eq!(ogive["material"], "steel");
    assert_eq!(ogive["n"], 16);
    assert!(close(
        &ogive["critical_obliquity_deg"],
        59.24488220336144,
        1e-8
    ));
    assert!(close(&ogive["ci_low"], 54.39236793904132, 1e-6));
    assert!(close(&ogive["ci_high"], 63.99596287427352, 1e-6));
    assert!(ogive.get("bracket").is_none());
    // Hemispherical: 52, 54, 56 no ricochet; 58, 60 ricochet: separated, bracket [56, 58].
    let hemi = find("hemispherical");
    assert_eq!(hemi["critical_obliquity_deg"], Value::Null);
    assert_eq!(hemi["bracket"], serde_json::json!([56.0, 58.0]));
    // Conical: only ricochets: [null, lowest ricochet].
    assert_eq!(find("conical")["bracket"], serde_json::json!([null, 60.0]));
    let probit = json_of(&[
        "critical-angle",
        "--data",
        p(&data("shots_binary.csv")),
        "--by",
        "nose",
        "--link",
        "probit",
        "--format",
        "json",
    ]);
    let ogive = probit
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["nose"] == "ogive")
        .unwrap();
    // statsmodels Probit: x50 = 59.208709849937904; scipy profile [54.53167218177494, 63.85187753581335].
    assert!(close(
        &ogive["critical_obliquity_deg"],
        59.208709849937904,
        1e-8
    ));
    assert!(close(&ogive["ci_low"], 54.53167218177494, 1e-6));
    assert!(ogive.get("material").is_none());
}

#[test]
fn critical_angle_text_obliquity_names_the_line() {
    let (code, _, err) = run(&[
        "critical-angle",
        "--data",
        p(&data("shots_text_obliquity.csv")),
        "--by",
        "nose",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("line 3: column 'obliquity_deg': 'sixty' is not a number"),
        "{err}"
    );
}

#[test]
fn example_log_has_its_documented_broken_records() {
    // datasets/example_timer_log.csv is synthetic (examples/gen_timer_log.rs --seed 2026 --rows 60
    // --broken) with nine records broken on purpose, each a different way (duplicate: two rows).
    let v = json_of(&[
        "velocity",
        p(&dataset("example_timer_log.csv")),
        "--design",
        p(&dataset("example_design.csv")),
        "--format",
        "json",
    ]);
    let mut codes: Vec<String> = rejected(&v)
        .into_iter()
        .map(|(_, _, c)| c[0].clone())
        .collect();
    codes.dedup();
    assert_eq!(
        codes,
        [
            "interval_zero",
            "interval_negative",
            "interval_missing",
            "channel_not_triggered",
            "velocity_out_of_range",
            "duplicate_shot_id",
            "mass_off_lot",
            "not_a_number",
            "level_not_in_design"
        ]
    );
    assert_eq!(v["shots"].as_array().unwrap().len(), 50);
}

#[test]
fn paper_table6_sums_follow_from_its_results() {
    // The figures: from the nine results, material sums 169/184/199 and velocity sums
    // 186/179/187 (the paper prints 172/181/199 and 179/183/190); nose 171/179/202 as printed.
    let t =
        ricochet::table::read_table(&dataset("paper_table6_l9.csv"), Default::default()).unwrap();
    let eta = t.required_numbers("ricochet_angle_deg").unwrap();
    for (factor, expect) in [
        ("A", [171.0, 179.0, 202.0]),
        ("B", [169.0, 184.0, 199.0]),
        ("C", [186.0, 179.0, 187.0]),
    ] {
        let level = t.required_numbers(factor).unwrap();
        let mut sums = [0.0; 3];
        for (l, e) in level.iter().zip(&eta) {
            sums[*l as usize - 1] += e;
        }
        assert_eq!(sums, expect, "factor {factor}");
    }
    let t7 = ricochet::table::read_table(
        &dataset("paper_table7_angle_vs_velocity.csv"),
        Default::default(),
    )
    .unwrap();
    assert_eq!(
        t7.required_numbers("velocity_m_s").unwrap(),
        [652.0, 743.0, 858.0, 922.0, 1022.0]
    );
    assert_eq!(
        t7.required_numbers("ricochet_angle_deg").unwrap(),
        [40.0, 45.0, 50.0, 55.0, 66.0]
    );
    let t1 = ricochet::table::read_table(
        &dataset("paper_table1_critical_angles.csv"),
        Default::default(),
    )
    .unwrap();
    assert_eq!(
        t1.required_numbers("critical_obliquity_deg").unwrap(),
        [51.0, 57.0, 64.0, 58.0, 64.0, 69.0]
    );
    let t4 = ricochet::table::read_table(
        &dataset("paper_table4_simulated_ranges.csv"),
        Default::default(),
    )
    .unwrap();
    assert_eq!(t4.height(), 12);
}

#[test]
fn a_log_piped_to_dev_stdin_reads_like_the_file() {
    // A pipe cannot be memory-mapped and reports no length: it must be read, not taken as empty.
    let log = dataset("example_timer_log.csv");
    let from_file = json_of(&["velocity", p(&log), "--format", "json"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args(["velocity", "/dev/stdin", "--format", "json"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let bytes = std::fs::read(&log).unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || std::io::Write::write_all(&mut stdin, &bytes));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let from_pipe: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(from_pipe["shots"], from_file["shots"]);
    assert_eq!(from_pipe["rejected"], from_file["rejected"]);
}

#[test]
fn out_of_domain_numbers_are_rejected_by_line_and_unknown_outcomes_warned() {
    // An obliquity of 95 or -5 deg and a negative mass are bad records: each is rejected with
    // its line and reason. An outcome no test records keeps its (good) velocity and is warned
    // about by line, the one rule every command applies to outcome words (data::outcome).
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("log.csv");
    std::fs::write(
        &log,
        "shot_id,spacing_m,interval_us,nose,material,mass_g,outcome,obliquity_deg\n\
         OK,1,1000,ogive,steel,80,Ricochet,60\n\
         STEEP,1,1000,ogive,steel,80,ricochet,95\n\
         NEGOBL,1,1000,ogive,steel,80,embed,-5\n\
         NEGMASS,1,1000,ogive,steel,-80,embed,60\n\
         BOUNCE,1,1000,ogive,steel,80,bounced,60\n",
    )
    .unwrap();
    let (code, out, err) = run(&["velocity", p(&log), "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("line 6: column 'outcome': 'bounced' is not one of ricochet,"),
        "{err}"
    );
    let v: Value = serde_json::from_str(&out).unwrap();
    let r = rejected(&v);
    let codes: Vec<(u64, &str)> = r.iter().map(|(l, _, c)| (*l, c[0].as_str())).collect();
    assert_eq!(
        codes,
        [
            (3, "out_of_domain"),
            (4, "out_of_domain"),
            (5, "out_of_domain")
        ]
    );
    let reasons: Vec<&str> = v["rejected"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["reason"].as_str().unwrap())
        .collect();
    assert_eq!(
        reasons[0],
        "obliquity_deg is 95 (expected 0 <= obliquity < 90 deg)"
    );
    assert_eq!(
        reasons[2].split("; ").next(),
        Some("mass_g is -80 (expected a value > 0)")
    );
    let shots = v["shots"].as_array().unwrap();
    assert_eq!(shots.len(), 2);
    // The outcome is written in its canonical spelling; an unknown word as written.
    assert_eq!(shots[0]["outcome"], "ricochet");
    assert_eq!(shots[1]["outcome"], "bounced");
}

#[test]
fn critical_angle_data_leaves_out_repeated_ids_and_refuses_impossible_obliquities() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path
    };
    let header = "shot_id,nose,obliquity_deg,outcome\n";
    // A repeated id: both of its rows are left out with a warning, as `velocity` rejects
    // them; the other four shots are fitted.
    let dup = write(
        "dup.csv",
        &format!("{header}A1,ogive,60,ricochet\nA2,ogive,55,embed\nA1,ogive,50,embed\nA3,ogive,65,ricochet\nA4,ogive,58,ricochet\nA5,ogive,62,embed\n"),
    );
    let (code, out, err) = run(&[
        "critical-angle",
        "--data",
        p(&dup),
        "--by",
        "nose",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("lines 2, 4: duplicate shot_id 'A1'; rows left out"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v[0]["n"], 4);
    let steep = write(
        "steep.csv",
        &format!("{header}A1,ogive,60,ricochet\nA2,ogive,95,ricochet\n"),
    );
    let (code, _, err) = run(&["critical-angle", "--data", p(&steep), "--by", "nose"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("line 3: column 'obliquity_deg': 95 is outside 0 <= obliquity < 90 deg"),
        "{err}"
    );
}

#[test]
fn critical_angle_data_warns_on_unknown_outcomes_and_orders_numeric_groups() {
    // "bounced" is a non-event by the contract, but not silently. Groups keyed by a numeric
    // column come out by value (800 before 1000), and CSV carries the numbers in full.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("shots.csv");
    let mut text = String::from("velocity_m_s,obliquity_deg,outcome\n");
    for (v, x, o) in [
        (1000, 50, "embed"),
        (1000, 55, "ricochet"),
        (1000, 60, "bounced"),
        (1000, 65, "ricochet"),
        (800, 45, "embed"),
        (800, 50, "ricochet"),
        (800, 55, "embed"),
        (800, 60, "ricochet"),
    ] {
        text.push_str(&format!("{v},{x},{o}\n"));
    }
    std::fs::write(&path, text).unwrap();
    let (code, out, err) = run(&[
        "critical-angle",
        "--data",
        p(&path),
        "--by",
        "velocity_m_s",
        "--format",
        "csv",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("line 4: column 'outcome': 'bounced' is not one of"),
        "{err}"
    );
    let rows: Vec<Vec<&str>> = out
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 2, "{out}");
    assert_eq!(rows[0][0].parse::<f64>().unwrap(), 800.0);
    assert_eq!(rows[1][0].parse::<f64>().unwrap(), 1000.0);
    assert_eq!((rows[0][1], rows[0][2]), ("4", "2"));
    // Full precision: the estimate parses back to the JSON value exactly.
    let v = json_of(&[
        "critical-angle",
        "--data",
        p(&path),
        "--by",
        "velocity_m_s",
        "--format",
        "json",
    ]);
    let json_800 = v[0]["critical_obliquity_deg"].as_f64().unwrap();
    assert_eq!(rows[0][3].parse::<f64>().unwrap(), json_800);
}
