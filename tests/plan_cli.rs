//! End-to-end tests of `ricochet plan next|compare|sheet` on real files (tests/data/plan/).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ricochet"))
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/plan")
        .join(name)
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

fn json_of(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout: {}\nstderr: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

/// `ricochet plan sheet ARGS --out DIR`, which must succeed.
fn sheet(args: &[&str], dir: &Path) -> Output {
    let mut all = vec!["plan", "sheet"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", dir.to_str().unwrap()]);
    let out = run(&all);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The header and rows of `run_sheet.csv` in `dir` (the sheet has no quoted fields).
fn read_sheet(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let csv = std::fs::read_to_string(dir.join("run_sheet.csv")).unwrap();
    let mut rows = csv
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>());
    let header = rows.next().expect("a header line");
    (header, rows.collect())
}

const CONDITION: &str = "nose=ogive,material=35CrMnSi,velocity_m_s=900";

/// `ricochet critical-angle` for CONDITION (with `extra` flags): the physics angle, and the
/// calibrated prediction's mean and sd (None without a discrepancy fit in the set).
fn model_angle(extra: &[&str]) -> (f64, Option<(f64, f64)>) {
    let mut args = vec![
        "critical-angle",
        "--nose",
        "ogive",
        "--material",
        "35CrMnSi",
        "--velocity-m-s",
        "900",
        "--format",
        "json",
    ];
    args.extend_from_slice(extra);
    let v = json_of(&run(&args));
    let p = &v["prediction"];
    let prediction = (!p.is_null()).then(|| {
        (
            p["mean_deg"].as_f64().unwrap(),
            p["sd_deg"].as_f64().unwrap(),
        )
    });
    (v["critical_obliquity_deg"].as_f64().unwrap(), prediction)
}

/// The centre of a model-seeded start: the default set's calibrated predictive mean (the set
/// has a discrepancy fit), as `ricochet critical-angle` prints it.
fn model_critical() -> f64 {
    model_angle(&[])
        .1
        .expect("the default set has a discrepancy fit")
        .0
}

#[test]
fn empty_history_gives_the_model_seeded_first_shot() {
    // A header-only log is an empty history; with --condition and no bracket, Neyer's and
    // Bruceton's first shot is the bracket's midpoint, which seeding puts at the model's
    // predictive mean (read independently from `ricochet critical-angle`'s `prediction`).
    let theta = model_critical();
    for method in ["neyer", "bruceton", "langlie"] {
        let v = json_of(&run(&[
            "plan",
            "next",
            "--method",
            method,
            "--history",
            data("history_empty.csv").to_str().unwrap(),
            "--condition",
            CONDITION,
            "--format",
            "json",
        ]));
        assert!(
            (v["next_obliquity_deg"].as_f64().unwrap() - theta).abs() < 1e-9,
            "{method}: {v}"
        );
        assert_eq!(v["stop"], Value::Bool(false));
        assert!(v["estimate"].is_null());
        assert_eq!(v["start"]["source"], "model");
        assert_eq!(v["start"]["low_deg"].as_f64().unwrap(), theta - 8.0);
    }
    // 3pod starts at the lower quarter point of the seeded bracket: theta - 8 + 0.25 * 16.
    let v = json_of(&run(&[
        "plan",
        "next",
        "--method",
        "3pod",
        "--history",
        data("history_empty.csv").to_str().unwrap(),
        "--condition",
        CONDITION,
        "--format",
        "json",
    ]));
    assert!((v["next_obliquity_deg"].as_f64().unwrap() - (theta - 4.0)).abs() < 1e-9);
}

#[test]
fn langlie_next_follows_the_hand_traced_rule() {
    // history_langlie.csv: 60 embed, 70 ricochet, a no-test row (skipped), 65 ricochet.
    // Langlie with L = 40, U = 80 (hand-traced in src/plan/langlie.rs): next = (65 + 40)/2 = 52.5.
    let v = json_of(&run(&[
        "plan",
        "next",
        "--method",
        "langlie",
        "--history",
        data("history_langlie.csv").to_str().unwrap(),
        "--low",
        "40",
        "--high",
        "80",
        "--format",
        "json",
    ]));
    assert_eq!(v["next_obliquity_deg"].as_f64().unwrap(), 52.5);
    assert_eq!(v["n_shots"], 3);
    assert_eq!(v["skipped"]["no_test"], 1);
    assert_eq!(v["start"]["source"], "flags");
}

#[test]
fn estimate_matches_statsmodels_and_other_noses_are_left_out() {
    // The ogive shots of history_overlap.csv are the ogive group of tests/data/shots_binary.csv;
    // statsmodels (scripts/statsmodels_binary.py, see src/data/binary.rs) gives the logit
    // x50 = 59.24488220336144 with the profile interval [54.39236793904132, 63.99596287427352].
    // The flat row is left out by --condition. (`--interval lr`: the default is the posterior
    // interval, checked below.)
    let v = json_of(&run(&[
        "plan",
        "next",
        "--method",
        "neyer",
        "--history",
        data("history_overlap.csv").to_str().unwrap(),
        "--condition",
        CONDITION,
        "--interval",
        "lr",
        "--format",
        "json",
    ]));
    let e = &v["estimate"];
    assert!((e["critical_obliquity_deg"].as_f64().unwrap() - 59.24488220336144).abs() < 1e-7);
    assert!((e["ci_low"].as_f64().unwrap() - 54.39236793904132).abs() < 1e-5);
    assert!((e["ci_high"].as_f64().unwrap() - 63.99596287427352).abs() < 1e-5);
    assert_eq!(v["skipped"]["other_condition"], 1);
    assert_eq!(v["n_shots"], 16);
    assert_eq!(v["phase"], "d-optimal");
    // Half-width 4.8 deg > 2: not yet; with a 5 deg target it stops.
    assert_eq!(v["stop"], Value::Bool(false));
    // The default interval is the posterior one: it holds its median, and under the weak prior
    // its median lies within the likelihood interval and its ends beyond the fit's 2 deg.
    let v = json_of(&run(&[
        "plan",
        "next",
        "--method",
        "neyer",
        "--history",
        data("history_overlap.csv").to_str().unwrap(),
        "--condition",
        CONDITION,
        "--format",
        "json",
    ]));
    let e = &v["estimate"];
    assert_eq!(e["interval"], "bayes");
    let (lo, mid, hi) = (
        e["ci_low"].as_f64().unwrap(),
        e["critical_obliquity_deg"].as_f64().unwrap(),
        e["ci_high"].as_f64().unwrap(),
    );
    assert!(lo < mid && mid < hi && (54.39..63.99).contains(&mid), "{e}");
    assert!(hi - lo > 4.0, "{e}");
    assert_eq!(v["stop"], Value::Bool(false));
    let v = json_of(&run(&[
        "plan",
        "next",
        "--method",
        "bruceton",
        "--history",
        data("history_overlap.csv").to_str().unwrap(),
        "--condition",
        CONDITION,
        "--target-half-width-deg",
        "5",
        "--interval",
        "lr",
        "--format",
        "json",
    ]));
    assert_eq!(v["stop"], Value::Bool(true));
    assert_eq!(v["stop_reason"], "interval reached");
    assert!(v["dixon_mood"]["mu"].is_f64());
}

#[test]
fn bad_input_exits_2_with_a_message() {
    let cases: Vec<Vec<String>> = vec![
        // The data stage's cloglog link has no symmetric curve for the sequential designs.
        vec![
            "--history".into(),
            data("history_empty.csv").display().to_string(),
            "--link".into(),
            "cloglog".into(),
        ],
        vec![
            "--history".into(),
            data("missing.csv").display().to_string(),
        ],
        vec![
            "--history".into(),
            data("history_empty.csv").display().to_string(),
            "--low".into(),
            "40".into(),
        ],
        vec![
            "--history".into(),
            data("history_empty.csv").display().to_string(),
            "--condition".into(),
            "nose=ogive,velocity_m_s=fast".into(),
        ],
    ];
    for extra in cases {
        let mut args = vec!["plan", "next", "--method", "neyer"];
        args.extend(extra.iter().map(String::as_str));
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: "), "{err}");
    }
    let out = run(&[
        "plan",
        "next",
        "--method",
        "neyer",
        "--history",
        data("history_bad_outcome.csv").to_str().unwrap(),
    ]);
    // An unknown outcome word is a non-event with a warning naming its line, as in every
    // command that reads outcomes (crate::data::outcome), not an error.
    assert_eq!(out.status.code(), Some(0));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning") && err.contains("line 3") && err.contains("bounced"),
        "{err}"
    );
}

#[test]
fn compare_writes_table_json_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("cmp");
    let v = json_of(&run(&[
        "plan",
        "compare",
        "--condition",
        CONDITION,
        "--methods",
        "neyer,bruceton",
        "--series",
        "12",
        "--seed",
        "3",
        "--out",
        out_dir.to_str().unwrap(),
        "--format",
        "json",
    ]));
    let rows = v["comparison"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    for r in rows {
        assert_eq!(r["series"], 12);
        let mean = r["mean_shots"].as_f64().unwrap();
        assert!((2.0..=80.0).contains(&mean), "{r}");
    }
    assert!((v["model_critical_deg"].as_f64().unwrap() - model_critical()).abs() < 1e-9);
    let svg = std::fs::read_to_string(out_dir.join("compare.svg")).unwrap();
    let summary = ricochet::plot::svg_check::check_svg(&svg).expect("well-formed SVG");
    assert!(summary.texts.iter().any(|t| t.contains("neyer")));
    assert!(summary.texts.iter().any(|t| t.contains("model-seeded")));
    let csv = std::fs::read_to_string(out_dir.join("compare.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    // Same seed, same numbers (parallel series are independent streams).
    let again = json_of(&run(&[
        "plan",
        "compare",
        "--condition",
        CONDITION,
        "--methods",
        "neyer,bruceton",
        "--series",
        "12",
        "--seed",
        "3",
        "--format",
        "json",
    ]));
    assert_eq!(again["comparison"]["rows"], v["comparison"]["rows"]);
}

#[test]
fn compare_pools_the_papers_l9_conditions_by_default() {
    // With no --condition, the comparison runs the nine L9 conditions of the paper's study
    // (designs/xue2016-l9.toml), each centred on its own model angle, and pools them.
    let v = json_of(&run(&[
        "plan",
        "compare",
        "--methods",
        "neyer",
        "--series",
        "3",
        "--seed",
        "5",
        "--format",
        "json",
    ]));
    let conditions = v["conditions"].as_array().unwrap();
    assert_eq!(conditions.len(), 9, "{v}");
    assert!(v["condition_set"].as_str().unwrap().contains("L9"));
    assert!(v["model_critical_deg"].is_null());
    // Each condition's centre is that condition's predictive mean, and the physics angle is
    // beside it (checked for the ogive/35CrMnSi row at 800 m/s against `ricochet
    // critical-angle`: its `prediction.mean_deg` and `critical_obliquity_deg`).
    let ogive = conditions
        .iter()
        .find(|c| c["label"] == "ogive/35CrMnSi/800")
        .expect("the L9 holds ogive/35CrMnSi/800");
    let direct = json_of(&run(&[
        "critical-angle",
        "--nose",
        "ogive",
        "--material",
        "35CrMnSi",
        "--velocity-m-s",
        "800",
        "--format",
        "json",
    ]));
    let mean = direct["prediction"]["mean_deg"].as_f64().unwrap();
    let physics = direct["critical_obliquity_deg"].as_f64().unwrap();
    assert!((ogive["model_critical_deg"].as_f64().unwrap() - mean).abs() < 1e-9);
    assert!((ogive["physics_critical_deg"].as_f64().unwrap() - physics).abs() < 1e-9);
    assert_eq!(
        ogive["predictive_sd_deg"].as_f64().unwrap(),
        direct["prediction"]["sd_deg"].as_f64().unwrap()
    );
    let centres: Vec<f64> = conditions
        .iter()
        .map(|c| c["model_critical_deg"].as_f64().unwrap())
        .collect();
    assert!(centres.iter().any(|&t| (t - centres[0]).abs() > 1.0));
    // Pooled rows hold every series of every condition; their mean is the mean of the nine.
    let per = v["comparison"]["per_condition"].as_array().unwrap();
    assert_eq!(per.len(), 9);
    for (k, row) in v["comparison"]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        assert_eq!(row["series"], 27);
        let mean_of_means = per
            .iter()
            .map(|p| p["rows"][k]["mean_shots"].as_f64().unwrap())
            .sum::<f64>()
            / 9.0;
        assert!((row["mean_shots"].as_f64().unwrap() - mean_of_means).abs() < 1e-9);
    }
    // A list of conditions is taken as given.
    let v = json_of(&run(&[
        "plan",
        "compare",
        "--conditions",
        "nose=ogive,velocity_m_s=900; nose=conical,velocity_m_s=800",
        "--methods",
        "neyer",
        "--series",
        "2",
        "--format",
        "json",
    ]));
    assert_eq!(v["conditions"].as_array().unwrap().len(), 2);
    assert_eq!(v["conditions"][1]["label"], "conical/35CrMnSi/800");
}

#[test]
fn run_sheet_filled_in_is_a_valid_velocity_log() {
    let dir = tempfile::tempdir().unwrap();
    sheet(
        &[
            "--factor",
            "obliquity_deg=55,65",
            "--factor",
            "nose=ogive,flat",
            "--fixed",
            "material=35CrMnSi,velocity_m_s=900",
            "--replicates",
            "2",
            "--seed",
            "11",
            "--spacing-m",
            "1.0",
            "--log",
            data("earlier_log.csv").to_str().unwrap(),
        ],
        dir.path(),
    );
    let html = std::fs::read_to_string(dir.path().join("run_sheet.html")).unwrap();
    assert!(html.contains("<table>") && html.contains("S008"));
    let (header, rows) = read_sheet(dir.path());
    assert_eq!(
        header,
        [
            "shot_id",
            "date",
            "charge_g",
            "nose",
            "material",
            "mass_g",
            "diameter_mm",
            "spacing_m",
            "interval_us",
            "screen_to_target_m",
            "obliquity_deg",
            "yaw_deg",
            "outcome",
            "notes",
            "velocity_m_s"
        ]
    );
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // The range fills in the interval for 900 m/s over 1 m and an outcome.
    let mut filled = header.join(",");
    filled.push('\n');
    assert_eq!(rows.len(), 8);
    for (k, mut r) in rows.into_iter().enumerate() {
        // earlier_log.csv lies exactly on v = 300 + 5 charge_g: 900 m/s needs 120 g.
        assert_eq!(r[col("charge_g")], "120.00");
        assert_eq!(r[col("velocity_m_s")], "900");
        assert_eq!(r[col("interval_us")], "");
        assert_eq!(r[col("outcome")], "");
        assert!(r[col("notes")].contains("model: "), "{:?}", r);
        r[col("interval_us")] = "1111.1111".into();
        r[col("outcome")] = if k % 2 == 0 { "ricochet" } else { "embed" }.into();
        filled.push_str(&r.join(","));
        filled.push('\n');
    }
    let filled_path = dir.path().join("filled.csv");
    std::fs::write(&filled_path, filled).unwrap();
    let v = json_of(&run(&[
        "velocity",
        filled_path.to_str().unwrap(),
        "--format",
        "json",
    ]));
    assert_eq!(v["rejected"].as_array().unwrap().len(), 0, "{v}");
    let shots = v["shots"].as_array().unwrap();
    assert_eq!(shots.len(), 8);
    for s in shots {
        // 1 m / 1111.1111 us = 900.00001 m/s.
        assert!((s["velocity_m_s"].as_f64().unwrap() - 900.0).abs() < 1e-3);
    }
    // And the filled sheet is a history for the next shot.
    let v = json_of(&run(&[
        "plan",
        "next",
        "--method",
        "neyer",
        "--history",
        filled_path.to_str().unwrap(),
        "--format",
        "json",
    ]));
    assert_eq!(v["n_shots"], 8);
    // The sheet is never written over its inputs.
    let sheet_csv = dir.path().join("run_sheet.csv");
    let out = run(&[
        "plan",
        "sheet",
        "--factor",
        "obliquity_deg=55,65",
        "--fixed",
        "velocity_m_s=900",
        "--log",
        sheet_csv.to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("refusing to overwrite"));
    // A factor needs two levels.
    let out_bad = run(&[
        "plan",
        "sheet",
        "--factor",
        "obliquity_deg=55",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(out_bad.status.code(), Some(2));
}

#[test]
fn sheet_from_a_study_file_takes_its_factors_and_levels() {
    let dir = tempfile::tempdir().unwrap();
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/designs/xue2016-l9.toml");
    sheet(
        &["--study", study, "--fixed", "obliquity_deg=60"],
        dir.path(),
    );
    let (header, rows) = read_sheet(dir.path());
    let csv = std::fs::read_to_string(dir.path().join("run_sheet.csv")).unwrap();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (nose, material, notes) = (col("nose"), col("material"), col("notes"));
    // The study's three 3-level factors fill an L9: nine runs, each level three times.
    assert_eq!(rows.len(), 9, "{csv}");
    for (c, levels) in [
        (nose, ["conical", "hemispherical", "ogive"]),
        (material, ["aluminium", "35CrMnSi", "tungsten"]),
    ] {
        for level in levels {
            let n = rows.iter().filter(|r| r[c] == level).count();
            assert_eq!(n, 3, "{level} in {csv}");
        }
    }
    // The log schema has no velocity column: the set velocity goes to the notes.
    for v in ["800", "900", "1000"] {
        let tag = format!("velocity {v} m/s");
        let n = rows.iter().filter(|r| r[notes].contains(&tag)).count();
        assert_eq!(n, 3, "{tag} in {csv}");
    }
    // A study file and --factor are two answers to one question.
    let both = run(&[
        "plan",
        "sheet",
        "--study",
        study,
        "--factor",
        "obliquity_deg=55,65",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(both.status.code(), Some(2));
}

#[test]
fn sheet_from_a_study_file_uses_the_studys_array() {
    // A study naming an L18 with one 2-level and three 3-level factors: the sheet has the
    // study's 18 runs (each diameter 9 times), not the 9 of the smallest array the levels fit
    // (an L9 with the 2-level factor on a 3-level column, one level doubled).
    let dir = tempfile::tempdir().unwrap();
    let study = dir.path().join("l18.toml");
    std::fs::write(
        &study,
        r#"[study]
name = "sheet-l18"
title = "Run sheet of an L18 study"
seed = 11

[design]
array = "L18"

[[factor]]
name = "diameter_mm"
levels = [8, 12]
model = "diameter_mm"

[[factor]]
name = "nose"
levels = ["flat", "conical", "hemispherical"]
model = "nose"

[[factor]]
name = "material"
levels = ["tungsten", "aluminium", "35CrMnSi"]
model = "material"

[[factor]]
name = "velocity_m_s"
levels = [850, 950, 1050]
model = "velocity_m_s"

[response]
source = "model-critical-angle"
"#,
    )
    .unwrap();
    let sheet_dir = dir.path().join("sheet");
    let out = sheet(
        &[
            "--study",
            study.to_str().unwrap(),
            "--fixed",
            "obliquity_deg=55",
        ],
        &sheet_dir,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.starts_with("18 shots (L18"), "{stdout}");
    let (header, rows) = read_sheet(&sheet_dir);
    let d = header.iter().position(|h| h == "diameter_mm").unwrap();
    assert_eq!(rows.len(), 18);
    for level in ["8", "12"] {
        assert_eq!(rows.iter().filter(|r| r[d] == level).count(), 9, "{level}");
    }
}

#[test]
fn a_negative_number_after_a_plan_flag_is_its_value() {
    // `--sigma-guess -3` is the value -3, refused by its domain check (which names it), not an
    // unknown flag '-3'.
    let out = run(&[
        "plan",
        "next",
        "--method",
        "neyer",
        "--history",
        data("history_empty.csv").to_str().unwrap(),
        "--condition",
        CONDITION,
        "--sigma-guess",
        "-3",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("sigma guess -3"), "{err}");
}

#[test]
fn compare_csv_carries_the_reductions_in_full() {
    let args = |format: &str| {
        run(&[
            "plan",
            "compare",
            "--series",
            "5",
            "--seed",
            "1",
            "--methods",
            "bruceton",
            "--condition",
            CONDITION,
            "--format",
            format,
        ])
    };
    let v = json_of(&args("json"));
    let want = v["comparison"]["reductions"][0]["reduction_pct"]
        .as_f64()
        .unwrap();
    let out = args("csv");
    let csv = String::from_utf8_lossy(&out.stdout).into_owned();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "reduction_pct").unwrap();
    let seeded = csv
        .lines()
        .find(|l| l.contains(",seeded,"))
        .unwrap()
        .split(',')
        .nth(col)
        .unwrap()
        .to_string();
    assert_eq!(seeded.parse::<f64>().unwrap(), want, "{csv}");
}

/// `plan next` once, as the range would run it, with the shots so far in a CSV.
fn next_json(method: &str, history: &Path, extra: &[&str]) -> Value {
    let mut args = vec![
        "plan",
        "next",
        "--method",
        method,
        "--history",
        history.to_str().unwrap(),
        "--format",
        "json",
    ];
    args.extend_from_slice(extra);
    json_of(&run(&args))
}

#[test]
fn a_sharp_transition_ends_within_40_shots_with_the_truth_in_the_interval() {
    // Ricochet exactly above 62 deg, fired as `plan next` says, one shot at a time. Every
    // method stops within 40 shots, says why, and its interval holds 62.
    let dir = tempfile::tempdir().unwrap();
    let history = dir.path().join("shots.csv");
    for method in ["neyer", "bruceton", "langlie", "3pod", "bayes"] {
        let mut csv = String::from("obliquity_deg,outcome\n");
        std::fs::write(&history, &csv).unwrap();
        let mut shots = 0;
        let v = loop {
            let v = next_json(method, &history, &["--max-shots", "40"]);
            if v["stop"] == Value::Bool(true) {
                break v;
            }
            let x = v["next_obliquity_deg"].as_f64().unwrap();
            let outcome = if x > 62.0 { "ricochet" } else { "embed" };
            csv.push_str(&format!("{x},{outcome}\n"));
            std::fs::write(&history, &csv).unwrap();
            shots += 1;
            assert!(shots <= 40, "{method}: no stop after 40 shots");
        };
        assert!(
            v["stop_reason"].as_str().unwrap().contains("sharper"),
            "{method}: {v}"
        );
        let e = &v["estimate"];
        assert!(e["separated"] == Value::Bool(true), "{method}: {e}");
        let (lo, hi) = (
            e["ci_low"].as_f64().unwrap(),
            e["ci_high"].as_f64().unwrap(),
        );
        assert!(lo <= 62.0 && 62.0 <= hi, "{method}: {e}");
    }
    // The shot budget ends a series too, and says so.
    let csv = "obliquity_deg,outcome\n50,embed\n70,ricochet\n";
    std::fs::write(&history, csv).unwrap();
    let v = next_json("neyer", &history, &["--max-shots", "2"]);
    assert_eq!(v["stop"], Value::Bool(true));
    assert!(
        v["stop_reason"].as_str().unwrap().contains("--max-shots"),
        "{v}"
    );
}

#[test]
fn bayes_next_starts_at_the_predictive_mean_and_prints_a_table() {
    let dir = tempfile::tempdir().unwrap();
    let history = dir.path().join("shots.csv");
    std::fs::write(&history, "obliquity_deg,outcome\n").unwrap();
    let v = next_json("bayes", &history, &["--condition", CONDITION]);
    // The prior is the calibrated prediction of `critical-angle`, and says so.
    let (physics, prediction) = model_angle(&[]);
    let (theta, sd) = prediction.expect("the default set has a discrepancy fit");
    assert_eq!(v["predictive"]["mean_deg"].as_f64().unwrap(), theta);
    assert_eq!(v["predictive"]["sd_deg"].as_f64().unwrap(), sd);
    assert_eq!(v["predictive"]["physics_deg"].as_f64().unwrap(), physics);
    assert_eq!(v["predictive"]["basis"], "calibrated-prediction");
    assert_eq!(v["prior"]["mu"]["sd"].as_f64().unwrap(), sd);
    // A set without a discrepancy fit: the physics angle with the stated 3.6 deg.
    let scab = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("params/table1-scab.toml");
    let scab = scab.to_str().unwrap();
    let (physics_scab, none) = model_angle(&["--params", scab]);
    assert!(none.is_none());
    let w = next_json(
        "bayes",
        &history,
        &["--condition", CONDITION, "--params", scab],
    );
    assert_eq!(w["predictive"]["mean_deg"].as_f64().unwrap(), physics_scab);
    assert_eq!(w["predictive"]["sd_deg"].as_f64().unwrap(), 3.6);
    assert_eq!(w["predictive"]["basis"], "physics-fallback");
    assert!(
        (v["next_obliquity_deg"].as_f64().unwrap() - theta).abs() < 0.1,
        "{v}"
    );
    // --prior-sd-deg changes the prior.
    let v = next_json(
        "bayes",
        &history,
        &["--condition", CONDITION, "--prior-sd-deg", "1.5"],
    );
    assert_eq!(v["prior"]["mu"]["sd"].as_f64().unwrap(), 1.5);
    // The table is rows of names and values, no JSON.
    let out = run(&[
        "plan",
        "next",
        "--method",
        "neyer",
        "--history",
        data("history_overlap.csv").to_str().unwrap(),
        "--condition",
        CONDITION,
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains('{') && !text.contains('"'), "{text}");
    assert!(
        text.contains("estimate.ci_low") && text.contains("start.source"),
        "{text}"
    );
}

#[test]
fn compare_puts_bayes_and_the_interval_candidates_side_by_side() {
    let v = json_of(&run(&[
        "plan",
        "compare",
        "--condition",
        CONDITION,
        "--methods",
        "neyer,bayes",
        "--intervals",
        "bayes,lr",
        "--series",
        "4",
        "--quiet",
        "--format",
        "json",
    ]));
    let rows = v["comparison"]["rows"].as_array().unwrap();
    // Two methods, two intervals, two starts.
    assert_eq!(rows.len(), 8);
    for m in ["neyer", "bayes"] {
        for iv in ["bayes", "lr"] {
            assert!(rows.iter().any(|r| r["method"] == m && r["interval"] == iv));
        }
    }
    let b = &v["comparison"]["bayes"][0];
    // tau is the calibrated predictive sd of `critical-angle`; sigma 2 deg (default scatter):
    // the bound sigma^2 / (0.637 tau^2) = (2 / tau)^2 pi / 2 shots.
    let (_, prediction) = model_angle(&[]);
    let (mean, tau) = prediction.expect("the default set has a discrepancy fit");
    let bound = (2.0 / tau).powi(2) * std::f64::consts::FRAC_PI_2;
    assert!(
        (b["bound_shots"].as_f64().unwrap() - bound).abs() < 1e-9,
        "{b} vs {bound}"
    );
    assert_eq!(b["misspecified_series"], 4);
    assert_eq!(
        v["conditions"][0]["predictive_sd_deg"].as_f64().unwrap(),
        tau
    );
    assert_eq!(
        v["conditions"][0]["model_critical_deg"].as_f64().unwrap(),
        mean
    );
    assert_eq!(v["conditions"][0]["prior_basis"], "calibrated-prediction");
}

#[test]
fn a_sequential_sheet_is_the_next_shot_with_both_follow_ups() {
    let dir = tempfile::tempdir().unwrap();
    sheet(
        &[
            "--method",
            "bayes",
            "--condition",
            CONDITION,
            "--history",
            data("history_overlap.csv").to_str().unwrap(),
        ],
        dir.path(),
    );
    let (header, rows) = read_sheet(dir.path());
    assert_eq!(rows.len(), 1);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let v = next_json(
        "bayes",
        &data("history_overlap.csv"),
        &["--condition", CONDITION],
    );
    let x = v["next_obliquity_deg"].as_f64().unwrap();
    assert_eq!(rows[0][col("obliquity_deg")], format!("{x:.2}"));
    assert_eq!(rows[0][col("velocity_m_s")], "900");
    assert_eq!(rows[0][col("shot_id")], "S017");
    let notes = &rows[0][col("notes")];
    assert!(
        notes.contains("after a ricochet next") && notes.contains("otherwise next"),
        "{notes}"
    );
}
