//! End-to-end tests of `ricochet run` and `ricochet report` on the study files in `designs/`:
//! the real binary, real data files, the report folder checked file by file. Expected numbers
//! come from exact rational arithmetic done independently of this crate (see the statistics
//! issue): for the paper's Table 6 with column 4 as error SS(nose) = 518/3, SS(material) = 150,
//! SS(velocity) = 38/3, SS(error) = 50/3, F(nose) = 10.36, p = 0.0880281690140845; with velocity
//! pooled F(nose) = 259/22, p = 0.0210872572405755. The quadratic fit to Table 7 is
//! b0 = 76.20457826898486, b1 = -0.13257775269800512, b2 = 1.195730841555657e-4,
//! R^2 = 0.9930179165835569, 95 % PI at 800 m/s [40.531582135034526, 52.80671780527544].

use ricochet::plot::svg_check::check_svg;
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn ricochet(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the binary runs")
}

fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn run_study(study: &str, out: &Path) -> Value {
    let o = ricochet(
        &[
            "run",
            repo(study).to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &repo(""),
    );
    let (so, se) = text(&o);
    assert!(
        o.status.success(),
        "{study}: exit {:?}\n{so}\n{se}",
        o.status.code()
    );
    serde_json::from_str(&fs::read_to_string(out.join("results.json")).unwrap()).unwrap()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn anova_row<'a>(table: &'a Value, source: &str) -> &'a Value {
    table["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["source"] == source)
        .unwrap_or_else(|| panic!("no row {source} in {table}"))
}

/// Every SVG in the folder parses as XML, holds text labels and drawn series; the HTML page is
/// well formed and references nothing outside itself.
fn check_folder(dir: &Path) {
    let mut svgs = 0;
    for e in fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "svg") {
            svgs += 1;
            let s = check_svg(&fs::read_to_string(&p).unwrap())
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert_eq!(s.root, "svg");
            assert!(
                s.texts.len() >= 5,
                "{}: few labels {:?}",
                p.display(),
                s.texts
            );
            assert!(s.series_elements() >= 3, "{}: no series", p.display());
        }
    }
    assert!(svgs >= 2, "only {svgs} SVG files in {}", dir.display());
    let html = fs::read_to_string(dir.join("report.html")).unwrap();
    let s = check_svg(&html).unwrap_or_else(|e| panic!("report.html: {e}"));
    assert_eq!(s.root, "html");
    assert_eq!(s.count("svg"), svgs, "every figure is inline in the page");
    for bad in [
        "http:", "https:", "src=", "href=", "<script", "@import", "url(", "<link",
    ] {
        assert!(!html.contains(bad), "report.html holds {bad}");
    }
    for f in [
        "report.md",
        "results.json",
        "design.csv",
        "range.csv",
        "anova.csv",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    // Nothing half-written was left beside the folder.
    let parent = dir.parent().unwrap();
    for e in fs::read_dir(parent).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            !n.contains(".tmp-") && !n.contains(".old-"),
            "left over: {n}"
        );
    }
}

#[test]
fn default_study_runs_from_any_folder_and_prints_its_timing() {
    let tmp = tempfile::tempdir().unwrap();
    let o = ricochet(&["run", "--jobs", "2"], tmp.path());
    let (so, se) = text(&o);
    assert!(o.status.success(), "{so}\n{se}");
    assert!(
        so.contains("time:") && so.contains(" s"),
        "no timing printed: {so}"
    );
    assert!(
        se.is_empty(),
        "stderr is not a terminal, so no progress bar: {se}"
    );
    let dir = tmp.path().join("reports").join("xue2016-l9");
    check_folder(&dir);
    for f in [
        "main_effects.svg",
        "main_effects_sn.svg",
        "contribution.svg",
        "regression.svg",
        "trajectories.svg",
        "critical_angle.svg",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let r: Value =
        serde_json::from_str(&fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    assert_eq!(r["design"]["array"], "L9(3^4)");
    assert_eq!(r["design"]["rows"].as_array().unwrap().len(), 9);
    for row in r["design"]["rows"].as_array().unwrap() {
        let a = num(&row["responses"][0]);
        assert!(
            a > 0.0 && a < 90.0,
            "critical obliquity {a} outside (0, 90)"
        );
    }
    // The published overlays come from the binary itself (no datasets/ in this folder).
    assert_eq!(
        r["figures"]["critical_angle"]["points"]
            .as_array()
            .unwrap()
            .len(),
        6
    );
    assert_eq!(
        r["figures"]["critical_angle"]["ranges"]
            .as_array()
            .unwrap()
            .len(),
        12
    );
    let svg = fs::read_to_string(dir.join("trajectories.svg")).unwrap();
    assert!(
        svg.contains("target face") && svg.contains("deg: "),
        "trajectory legend missing"
    );
}

#[test]
fn table6_report_holds_the_exact_anova_and_the_paper_check() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("t6");
    let r = run_study("designs/xue2016-table6.toml", &dir);
    check_folder(&dir);
    let a = &r["anova"][0];
    for (src, ss) in [
        ("nose", 518.0 / 3.0),
        ("material", 150.0),
        ("velocity_m_s", 38.0 / 3.0),
        ("Error", 50.0 / 3.0),
    ] {
        assert!(close(num(&anova_row(a, src)["ss"]), ss, 1e-12), "SS({src})");
    }
    assert_eq!(num(&anova_row(a, "Error")["df"]), 2.0);
    assert!(close(num(&anova_row(a, "nose")["f"]), 10.36, 1e-12));
    assert!(close(
        num(&anova_row(a, "nose")["p"]),
        0.0880281690140845,
        1e-9
    ));
    let pooled = &r["anova"][1];
    assert_eq!(pooled["pooled"], serde_json::json!(["velocity_m_s"]));
    assert!(close(
        num(&anova_row(pooled, "nose")["f"]),
        259.0 / 22.0,
        1e-12
    ));
    assert!(close(
        num(&anova_row(pooled, "nose")["p"]),
        0.0210872572405755,
        1e-9
    ));
    // Level sums: computed beside published, the five misprints flagged and only those.
    let sums: Vec<(String, String, f64, f64, bool)> = r["paper_check"]["level_sums"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["factor"].as_str().unwrap().into(),
                s["level"].as_str().unwrap().into(),
                num(&s["published"]),
                num(&s["computed"]),
                s["matches"].as_bool().unwrap(),
            )
        })
        .collect();
    let computed: Vec<f64> = sums.iter().map(|s| s.3).collect();
    assert_eq!(
        computed,
        vec![171.0, 179.0, 202.0, 169.0, 184.0, 199.0, 186.0, 179.0, 187.0]
    );
    let published: Vec<f64> = sums.iter().map(|s| s.2).collect();
    assert_eq!(
        published,
        vec![171.0, 179.0, 202.0, 172.0, 181.0, 199.0, 179.0, 183.0, 190.0]
    );
    let flags: Vec<bool> = sums.iter().map(|s| s.4).collect();
    assert_eq!(
        flags,
        vec![true, true, true, false, false, true, false, false, false]
    );
    // The published quadratic beside the refit of Table 7.
    let poly = &r["paper_check"]["polynomial"];
    assert_eq!(poly["published"], serde_json::json!([65.3, -0.1, 0.02]));
    assert!(close(num(&poly["refit"][0]), 76.20457826898486, 1e-9));
    // eq. (54) at 652 m/s: 65.3 - 65.2 + 0.02 * 652^2 = 8502.18 deg.
    assert!(close(num(&poly["rows"][0][2]), 8502.18, 1e-12));
    // Table 7 against Table 1 (ogive) at Table 1's velocities, Table 7 interpolated linearly:
    // 805: 45 + 5 * 62/115; 925: 55 + 11 * 3/100; 1020: 55 + 11 * 98/100.
    let rows = r["paper_check"]["comparisons"][0]["rows"]
        .as_array()
        .unwrap();
    let expect = [
        (805.0, 45.0 + 5.0 * 62.0 / 115.0, 58.0),
        (925.0, 55.0 + 0.33, 64.0),
        (1020.0, 55.0 + 10.78, 69.0),
    ];
    assert_eq!(rows.len(), 3);
    for (row, (x, a, b)) in rows.iter().zip(expect) {
        assert_eq!(num(&row[0]), x);
        assert!(
            close(num(&row[1]), a, 1e-12) && num(&row[3]) == b && close(num(&row[4]), b - a, 1e-12)
        );
    }
    let html = fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(
        html.contains("<td class=\"bad\">NO</td>"),
        "mismatches not flagged in the page"
    );
    assert!(
        html.contains("65.3 - 0.1 x + 0.02 x^2")
            && html.contains("76.2046 - 0.132578 x + 1.19573e-4 x^2")
    );
    let csv = fs::read_to_string(dir.join("anova.csv")).unwrap();
    assert!(
        csv.contains("nose,2,172.66666666666666,"),
        "CSV keeps every digit: {csv}"
    );
    // Nose and material are both significant (F 11.77 and 10.23 on 2 and 4 df) and their mean
    // squares' ratio 1.15 is far below F(2,2; 0.95) = 19: the headline says they cannot be told
    // apart; velocity (pooled) ranks after them.
    let rk = r["ranking"].as_array().unwrap();
    assert_eq!(rk[0]["factor"], "nose");
    assert_eq!(rk[0]["tied_with"], serde_json::json!(["material"]));
    assert_eq!(rk[2]["factor"], "velocity_m_s");
    assert_eq!(rk[2]["significant"], false);
    let headline = r["headline"].as_str().unwrap();
    assert!(headline.contains("cannot be told apart"), "{headline}");
}

#[test]
fn table7_quadratic_matches_the_exact_fit() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("t7");
    let r = run_study("designs/xue2016-table7.toml", &dir);
    check_folder(&dir);
    let g = &r["regression"];
    let b: Vec<f64> = g["coefficients"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| num(&c["estimate"]))
        .collect();
    for (got, want) in b.iter().zip([
        76.20457826898486,
        -0.13257775269800512,
        1.195730841555657e-4,
    ]) {
        assert!(close(*got, want, 1e-9), "{got} vs {want}");
    }
    assert!(close(num(&g["r_squared"]), 0.9930179165835569, 1e-12));
    let p = &g["predictions"][0];
    assert_eq!(num(&p["x"]), 800.0);
    assert!(close(num(&p["pi"][0]), 40.531582135034526, 1e-9));
    assert!(close(num(&p["pi"][1]), 52.80671780527544, 1e-9));
    assert!(dir.join("regression.svg").is_file());
    // A curve-fit study leads with its curve: the quadratic, R^2 and the asked-for prediction
    // with its interval (the figures above, at four significant digits).
    let headline = r["headline"].as_str().unwrap();
    for part in [
        "Fitted curve (degree 2)",
        "R^2 = 0.993",
        "At velocity 800 m/s: 46.67 deg (95 % prediction interval 40.53 to 52.81 deg)",
    ] {
        assert!(headline.contains(part), "{part} not in: {headline}");
    }
    // One 5-level factor in 5 runs is saturated: no F test, a half-normal plot instead.
    assert!(dir.join("half_normal.svg").is_file());
    assert!(r["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("saturated")));
}

#[test]
fn example_timer_log_study_lists_every_record_it_leaves_out() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ex");
    let r = run_study("designs/example-timer-log.toml", &dir);
    check_folder(&dir);
    let w: Vec<&str> = r["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(
        w.iter()
            .any(|w| w.contains("line 10") && w.contains("interval_us is zero")),
        "{w:?}"
    );
    assert!(
        w.iter()
            .any(|w| w.contains("line 58") && w.contains("conical")),
        "{w:?}"
    );
    let n: usize = r["design"]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["responses"].as_array().unwrap().len())
        .sum();
    // 60 records: 9 rejected by the data checks, 1 with a nose the design lacks.
    assert_eq!(
        n + w
            .iter()
            .filter(|w| w.contains("rejected") || w.contains("left out"))
            .count(),
        60
    );
    // The headline is true to the tables: charge significant, nose not, and nose's
    // least-squares means (the design is unbalanced after the checks) inside each other's
    // intervals.
    let rk = r["ranking"].as_array().unwrap();
    assert_eq!(rk[0]["factor"], "charge_g");
    assert_eq!(rk[0]["significant"], true);
    assert_eq!(rk[1]["factor"], "nose");
    assert_eq!(rk[1]["significant"], false);
    let headline = r["headline"].as_str().unwrap();
    assert!(headline.contains("Not significant: nose"), "{headline}");
    assert!(!headline.contains("p = 0 "), "{headline}");
    let nose = r["range"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["factor"] == "nose")
        .unwrap();
    assert_eq!(nose["basis"], "least-squares");
    let m: Vec<f64> = serde_json::from_value(nose["means"].clone()).unwrap();
    let lo: Vec<f64> = serde_json::from_value(nose["low"].clone()).unwrap();
    let hi: Vec<f64> = serde_json::from_value(nose["high"].clone()).unwrap();
    assert!(
        m[0] > lo[1] && m[0] < hi[1] && m[1] > lo[0] && m[1] < hi[0],
        "{m:?} {lo:?} {hi:?}"
    );
}

#[test]
fn every_study_in_designs_parses_and_names_existing_data() {
    for e in fs::read_dir(repo("designs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let s = ricochet::study::Study::load(&p).unwrap_or_else(|e| panic!("{e}"));
            let text = fs::read_to_string(&p).unwrap();
            for line in text.lines().filter(|l| l.contains(".csv\"")) {
                let rel = line.split('"').nth(1).unwrap();
                assert!(
                    s.base_dir.join(rel).is_file(),
                    "{}: {rel} does not exist",
                    p.display()
                );
            }
        }
    }
}

#[test]
fn report_regenerates_the_folder_from_results_json() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("t6");
    run_study("designs/xue2016-table6.toml", &dir);
    let json = fs::read(dir.join("results.json")).unwrap();
    let html = fs::read(dir.join("report.html")).unwrap();
    fs::remove_file(dir.join("report.html")).unwrap();
    fs::remove_file(dir.join("main_effects.svg")).unwrap();
    let o = ricochet(&["report", dir.to_str().unwrap()], tmp.path());
    assert!(o.status.success(), "{:?}", text(&o));
    // results.json is kept byte for byte; the page is drawn again identically.
    assert!(
        fs::read(dir.join("results.json")).unwrap() == json,
        "results.json changed"
    );
    assert!(
        fs::read(dir.join("report.html")).unwrap() == html,
        "report.html differs"
    );
    assert!(dir.join("main_effects.svg").is_file());
    // A folder without results.json is bad input.
    let o = ricochet(&["report", tmp.path().to_str().unwrap()], tmp.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).1.contains("results.json"));
}

/// Writes a study into a fresh folder (with the repo's datasets reachable as ../datasets) and
/// runs it; returns (exit code, stderr, whether the report folder exists, stray temp folders).
fn bad_study(body: &str) -> (Option<i32>, String, bool, usize) {
    let tmp = tempfile::tempdir().unwrap();
    let designs = tmp.path().join("designs");
    fs::create_dir(&designs).unwrap();
    let data = tmp.path().join("datasets");
    fs::create_dir(&data).unwrap();
    fs::copy(
        repo("datasets/paper_table6_l9.csv"),
        data.join("paper_table6_l9.csv"),
    )
    .unwrap();
    let study = designs.join("bad.toml");
    fs::write(&study, body).unwrap();
    let out = tmp.path().join("out");
    let o = ricochet(
        &[
            "run",
            study.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        tmp.path(),
    );
    let stray = fs::read_dir(tmp.path())
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with('.')
        })
        .count();
    (o.status.code(), text(&o).1, out.exists(), stray)
}

const GOOD: &str = r#"[study]
title = "t"

[design]
array = "L9"

[[factor]]
name = "nose"
levels = ["conical", "hemispherical", "ogive"]

[[factor]]
name = "material"
levels = ["aluminum alloy", "35CrMnSi", "tungsten alloy"]

[[factor]]
name = "velocity_m_s"
levels = [800, 900, 1000]

[response]
source = "column"
data = "../datasets/paper_table6_l9.csv"
column = "ricochet_angle_deg"
"#;

fn assert_refused(body: &str, wants: &[&str]) {
    let (code, err, exists, stray) = bad_study(body);
    assert_eq!(code, Some(2), "exit code for {wants:?}: {err}");
    for w in wants {
        assert!(err.contains(w), "message lacks {w:?}: {err}");
    }
    assert!(
        !err.contains('\n') || err.trim_end().lines().count() == 1,
        "one line: {err}"
    );
    assert!(!exists, "a report folder was left: {err}");
    assert_eq!(stray, 0, "temporary folders left");
}

#[test]
fn the_good_base_study_of_the_bad_cases_runs() {
    let (code, err, exists, _) = bad_study(GOOD);
    assert_eq!(code, Some(0), "{err}");
    assert!(exists);
}

#[test]
fn unknown_key_is_an_error_with_its_line() {
    let body = GOOD.replace("array = \"L9\"\n", "array = \"L9\"\ncolums = [1, 2, 3]\n");
    assert_refused(&body, &["bad.toml", "line 6", "colums"]);
}

#[test]
fn unknown_factor_is_an_error_with_its_line() {
    let body = format!("{GOOD}\n[analysis]\npool = [\"velocity\"]\n");
    assert_refused(
        &body,
        &[
            "bad.toml",
            "line 25",
            "analysis.pool",
            "unknown term 'velocity'",
        ],
    );
    let body = GOOD.replace(
        "array = \"L9\"\n",
        "array = \"L9\"\ninteractions = [[\"nose\", \"speed\"]]\n",
    );
    assert_refused(&body, &["line 6", "unknown factor 'speed'"]);
}

#[test]
fn a_level_count_no_array_fits_is_an_error() {
    // 1200 levels: past every array, and the full factorial (10800 runs) past the 10000 limit
    // (issue 18: `auto` weighs the full factorial, which 17 levels would fit in 153 runs).
    let levels: Vec<String> = (1..=1200).map(|i| format!("\"l{i}\"")).collect();
    let body = GOOD.replace("array = \"L9\"", "array = \"auto\"").replace(
        "levels = [\"conical\", \"hemispherical\", \"ogive\"]",
        &format!("levels = [{}]", levels.join(", ")),
    );
    assert_refused(&body, &["bad.toml", "design.array"]);
    let body = GOOD.replace("array = \"L9\"", "array = \"L4\"");
    assert_refused(&body, &["L4", "no free 3-level column"]);
}

#[test]
fn a_missing_data_file_is_an_error() {
    let body = GOOD.replace("paper_table6_l9.csv", "no_such_file.csv");
    assert_refused(
        &body,
        &[
            "line 21",
            "response.data",
            "no_such_file.csv",
            "does not exist",
        ],
    );
}

#[test]
fn a_missing_response_column_is_an_error() {
    let body = GOOD.replace("column = \"ricochet_angle_deg\"", "column = \"eta_deg\"");
    assert_refused(
        &body,
        &[
            "paper_table6_l9.csv",
            "no column 'eta_deg'",
            "ricochet_angle_deg",
        ],
    );
}

#[test]
fn a_level_missing_from_the_data_is_an_error_naming_the_line() {
    let body = GOOD.replace("\"tungsten alloy\"", "\"tungsten\"");
    assert_refused(&body, &["paper_table6_l9.csv", "line 1", "tungsten alloy"]);
}

#[test]
fn a_folder_that_is_not_a_report_is_never_replaced() {
    let tmp = tempfile::tempdir().unwrap();
    fs::write(tmp.path().join("notes.txt"), "keep me").unwrap();
    let o = ricochet(
        &[
            "run",
            repo("designs/xue2016-table7.toml").to_str().unwrap(),
            "--out",
            tmp.path().to_str().unwrap(),
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{:?}", text(&o));
    assert_eq!(
        fs::read_to_string(tmp.path().join("notes.txt")).unwrap(),
        "keep me"
    );
}

#[test]
fn quiet_prints_nothing_and_jobs_zero_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("q");
    let o = ricochet(
        &[
            "run",
            repo("designs/xue2016-table7.toml").to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        tmp.path(),
    );
    assert!(o.status.success());
    assert!(o.stdout.is_empty() && o.stderr.is_empty());
    let o = ricochet(
        &[
            "run",
            repo("designs/xue2016-table7.toml").to_str().unwrap(),
            "--jobs",
            "0",
        ],
        tmp.path(),
    );
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn an_out_path_that_is_a_file_and_an_unknown_format_are_input_errors() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("afile");
    fs::write(&file, "mine").unwrap();
    let study = repo("designs/xue2016-l9.toml");
    let o = ricochet(
        &[
            "run",
            study.to_str().unwrap(),
            "--out",
            file.to_str().unwrap(),
            "--quiet",
        ],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{:?}", text(&o));
    assert!(text(&o).1.contains("exists and is not a folder"));
    assert_eq!(fs::read_to_string(&file).unwrap(), "mine");
    // run prints a summary as a table or JSON; csv is refused, not ignored.
    let o = ricochet(
        &["run", study.to_str().unwrap(), "--format", "csv"],
        d.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{:?}", text(&o));
}
