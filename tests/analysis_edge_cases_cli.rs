//! End-to-end tests of the audit fixes to `anova`, `range`, `regress` and `ricochet run`: CSV at
//! full precision with empty cells, regression CSV sections, bad factor lists, the
//! smaller-the-better S/N of an all-zero run, and the study report's ANOVA titles, ranking
//! sentence, pooling warning, pure contributions, response unit and half-normal plot.

mod common;

use common::{refused, run, run_on, run_split, write};
use serde_json::Value;
use std::fs;
use std::path::Path;
use std::process::Output;

/// Table 6 of Xue, Shen & Wang (2016), with the L9's fourth column as a factor `d`.
const TABLE6: &str = "nose,material,velocity_m_s,d,eta_deg\n\
conical,aluminium,800,1,51\n\
conical,35CrMnSi,900,2,57\n\
conical,tungsten,1000,3,63\n\
hemispherical,aluminium,900,3,53\n\
hemispherical,35CrMnSi,1000,1,59\n\
hemispherical,tungsten,800,2,67\n\
ogive,aluminium,1000,2,65\n\
ogive,35CrMnSi,800,3,68\n\
ogive,tungsten,900,1,69\n";

fn stdout(o: &Output) -> String {
    assert!(
        o.status.success(),
        "exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A CSV section: its header and rows, split on commas (no quoted cells in these outputs).
fn csv_rows(section: &str) -> Vec<Vec<String>> {
    section
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// The cell of `column` in the row whose first cell is `key`.
fn cell(rows: &[Vec<String>], key: &str, column: &str) -> String {
    let c = rows[0].iter().position(|h| h == column).unwrap();
    rows.iter()
        .find(|r| r[0] == key)
        .unwrap_or_else(|| panic!("no row {key}"))[c]
        .clone()
}

#[test]
fn anova_csv_has_empty_cells_and_full_precision() {
    let tmp = tempfile::tempdir().unwrap();
    let f = write(tmp.path(), "t6.csv", TABLE6);
    let o = run_split(
        &["anova", f.to_str().unwrap()],
        "--response eta_deg --factors nose,material,velocity_m_s --format csv",
    );
    let out = stdout(&o);
    assert!(!out.contains('-'), "no '-' placeholders in CSV:\n{out}");
    let rows = csv_rows(&out);
    assert_eq!(cell(&rows, "Error", "f"), "");
    assert_eq!(cell(&rows, "Error", "p"), "");
    assert_eq!(cell(&rows, "Total", "ms"), "");
    assert_eq!(cell(&rows, "Total", "pure_contribution_pct"), "");
    // SS(nose) = 518/3 and p = 0.0880281690140845 (issue 3), printed in full.
    let ss: f64 = cell(&rows, "nose", "ss").parse().unwrap();
    assert!((ss - 518.0 / 3.0).abs() < 1e-12);
    assert_eq!(cell(&rows, "nose", "ss"), format!("{ss}"));
    assert!(cell(&rows, "nose", "ss").len() > 12, "{out}");
    let p: f64 = cell(&rows, "nose", "p").parse().unwrap();
    assert!((p - 0.0880281690140845).abs() < 1e-15, "{p}");
}

#[test]
fn range_csv_has_full_precision() {
    let out = stdout(&run_on(
        "t6.csv",
        TABLE6,
        "range",
        "--response eta_deg --factors nose,material --format csv",
    ));
    let rows = csv_rows(&out);
    // Mean of material = aluminium: (51 + 53 + 65)/3 = 56.333...
    let r = rows.iter().find(|r| r[1] == "aluminium").unwrap();
    assert_eq!(r[4], format!("{}", 169.0 / 3.0), "{out}");
}

#[test]
fn regress_csv_holds_fit_statistics_and_predictions() {
    let tmp = tempfile::tempdir().unwrap();
    let f = write(
        tmp.path(),
        "t7.csv",
        "v,eta\n652,40\n743,45\n858,50\n922,55\n1022,66\n",
    );
    let out = stdout(&run_split(
        &["regress", f.to_str().unwrap()],
        "--y eta --x v --degree 2 --predict 800 --format csv",
    ));
    let sections: Vec<&str> = out.split("\n\n").collect();
    assert_eq!(sections.len(), 3, "{out}");
    let coef = csv_rows(sections[0]);
    assert_eq!(coef[0], ["term", "estimate", "std_error", "t", "p"]);
    let b0: f64 = coef[1][1].parse().unwrap();
    assert!((b0 - 76.20457826898486).abs() < 1e-9, "{b0}");
    let stats = csv_rows(sections[1]);
    assert_eq!(stats[0], ["statistic", "value"]);
    let r2: f64 = cell(&stats, "r_squared", "value").parse().unwrap();
    assert!((r2 - 0.9930179165835569).abs() < 1e-13);
    assert_eq!(cell(&stats, "df_residual", "value"), "2");
    assert!(cell(&stats, "f", "value").parse::<f64>().is_ok());
    let pred = csv_rows(sections[2]);
    assert_eq!(
        pred[0],
        ["v", "fit", "se_fit", "level", "ci_low", "ci_high", "pi_low", "pi_high"]
    );
    let lo: f64 = cell(&pred, "800", "pi_low").parse().unwrap();
    let hi: f64 = cell(&pred, "800", "pi_high").parse().unwrap();
    assert!((lo - 40.531582135034526).abs() < 1e-9, "{lo}");
    assert!((hi - 52.80671780527544).abs() < 1e-9, "{hi}");
}

#[test]
fn smaller_the_better_sn_of_an_all_zero_run_is_refused() {
    let e = refused(&run_on(
        "z.csv",
        "a,b,y1,y2\n1,1,5,0\n1,2,3,4\n2,1,6,6\n2,2,0,0\n",
        "range",
        "--response y1,y2 --factors a,b --sn smaller",
    ));
    assert!(e.contains("z.csv"), "{e}");
    assert!(e.contains("run 4 (a=2, b=2) has every response 0"), "{e}");
}

#[test]
fn a_response_used_as_a_factor_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let f = write(tmp.path(), "t6.csv", TABLE6);
    for cmd in ["anova", "range"] {
        let e = refused(&run_split(
            &[cmd, f.to_str().unwrap()],
            "--response eta_deg --factors nose,eta_deg",
        ));
        assert!(
            e.contains("'eta_deg' is also the response column"),
            "{cmd}: {e}"
        );
    }
}

#[test]
fn a_factor_listed_twice_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let f = write(tmp.path(), "t6.csv", TABLE6);
    for cmd in ["anova", "range"] {
        let e = refused(&run_split(
            &[cmd, f.to_str().unwrap()],
            "--response eta_deg --factors nose,nose",
        ));
        assert!(e.contains("'nose' is listed twice"), "{cmd}: {e}");
    }
}

/// Runs a study written into `dir` and returns results.json.
fn run_study(dir: &Path, study: &str) -> Value {
    let s = write(dir, "study.toml", study);
    let out = dir.join("report");
    stdout(&run(&[
        "run",
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]));
    serde_json::from_str(&fs::read_to_string(out.join("results.json")).unwrap()).unwrap()
}

const L9_FACTORS: &str = "[design]\narray = \"L9\"\n\n\
[[factor]]\nname = \"nose\"\nlevels = [\"conical\", \"hemispherical\", \"ogive\"]\n\n\
[[factor]]\nname = \"material\"\nlevels = [\"aluminium\", \"35CrMnSi\", \"tungsten\"]\n\n\
[[factor]]\nname = \"velocity_m_s\"\nlevels = [800, 900, 1000]\n\n";

#[test]
fn saturated_study_says_no_test_was_possible_and_draws_the_half_normal_plot() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "t6.csv", TABLE6);
    let study = format!(
        "[study]\nname = \"sat\"\ntitle = \"saturated\"\n\n{L9_FACTORS}\
[[factor]]\nname = \"d\"\nlevels = [1, 2, 3]\n\n\
[response]\nsource = \"column\"\ndata = \"t6.csv\"\ncolumn = \"eta_deg\"\n"
    );
    let v = run_study(tmp.path(), &study);
    let title = v["anova"][0]["title"].as_str().unwrap();
    assert!(!title.contains("replicates"), "{title}");
    assert!(title.contains("saturated"), "{title}");
    let ranking = v["headline"].as_str().unwrap();
    assert!(!ranking.contains("No factor is significant"), "{ranking}");
    assert!(ranking.contains("No F test was possible"), "{ranking}");
    assert!(v["figures"]["half_normal"]["margin_of_error"].is_number());
    assert!(tmp.path().join("report/half_normal.svg").exists());
    let md = fs::read_to_string(tmp.path().join("report/report.md")).unwrap();
    assert!(md.contains("No F test was possible"));
    // A column response has no unit unless the study gives one.
    assert_eq!(v["response"]["unit"], "");
    assert!(md.contains("Response: **eta_deg**"), "{md}");
}

#[test]
fn study_with_error_df_gets_a_half_normal_plot_and_clamped_pure_contributions() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "t6.csv", TABLE6);
    let study = format!(
        "[study]\nname = \"t6\"\ntitle = \"table 6\"\n\n{L9_FACTORS}\
[response]\nsource = \"column\"\ndata = \"t6.csv\"\ncolumn = \"eta_deg\"\nunit = \"deg\"\n"
    );
    let v = run_study(tmp.path(), &study);
    assert_eq!(v["response"]["unit"], "deg");
    let h = &v["figures"]["half_normal"];
    assert_eq!(h["points"].as_array().unwrap().len(), 6, "{h}");
    assert!(h["margin_of_error"].is_null());
    assert!(tmp.path().join("report/half_normal.svg").exists());
    // Velocity's SS 38/3 is below 2 MSe = 50/3: its pure contribution is 0, not negative.
    let rows = v["anova"][0]["rows"].as_array().unwrap();
    let pure = |s: &str| {
        rows.iter().find(|r| r["source"] == s).unwrap()["pure_contribution_pct"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(pure("velocity_m_s"), 0.0);
    let sum: f64 = ["nose", "material", "velocity_m_s", "Error"]
        .iter()
        .map(|s| pure(s))
        .sum();
    assert!((sum - 100.0).abs() < 1e-9, "{sum}");
}

/// The auditor's L8 with A:B (s2): 16 rows of a 2^4, the 8 the L8 holds are matched.
const L8_DATA: &str = "A,B,C,D,resp\n\
lo,x,1,p,11.169\nlo,x,1,q,9.669\nlo,x,2,p,11.697\nlo,x,2,q,11.573\n\
lo,y,1,p,13.418\nlo,y,1,q,12.299\nlo,y,2,p,14.293\nlo,y,2,q,14.124\n\
hi,x,1,p,17.463\nhi,x,1,q,17.578\nhi,x,2,p,19.244\nhi,x,2,q,19.357\n\
hi,y,1,p,25.547\nhi,y,1,q,26.211\nhi,y,2,p,27.226\nhi,y,2,q,25.901\n";

fn l8_study(extra: &str) -> String {
    format!(
        "[study]\nname = \"l8\"\ntitle = \"L8 with interaction\"\n\n\
[design]\narray = \"L8\"\ninteractions = [[\"A\", \"B\"]]\n\n\
[[factor]]\nname = \"A\"\nlevels = [\"lo\", \"hi\"]\n\n\
[[factor]]\nname = \"B\"\nlevels = [\"x\", \"y\"]\n\n\
[[factor]]\nname = \"C\"\nlevels = [1, 2]\n\n\
[[factor]]\nname = \"D\"\nlevels = [\"p\", \"q\"]\n\n\
[response]\nsource = \"column\"\ndata = \"l8.csv\"\ncolumn = \"resp\"\nunmatched = \"warn\"\n\n\
[analysis]\n{extra}"
    )
}

fn anova_p(table: &Value, source: &str) -> Option<f64> {
    table["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["source"] == source)
        .and_then(|r| r["p"].as_f64())
}

#[test]
fn a_significant_interaction_is_named_in_the_ranking() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "l8.csv", L8_DATA);
    let v = run_study(tmp.path(), &l8_study(""));
    let p = anova_p(&v["anova"][0], "A:B").expect("A:B has a p-value");
    assert!(p < 0.05, "{p}");
    let ranking = v["headline"].as_str().unwrap();
    let sig = ranking
        .split("Significant interaction at the 5 % level:")
        .nth(1)
        .unwrap();
    assert!(sig.contains("A:B"), "{ranking}");
}

#[test]
fn pooling_a_significant_term_is_warned() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "l8.csv", L8_DATA);
    let v = run_study(tmp.path(), &l8_study("pool = [\"A\"]\n"));
    assert!(anova_p(&v["anova"][0], "A").unwrap() < 0.05);
    let warnings = v["warnings"].to_string();
    assert!(
        warnings.contains("pooled term A is itself significant"),
        "{warnings}"
    );
    // The ranking sentence says it too, beside its verdict on the pooled tests.
    let ranking = v["headline"].as_str().unwrap();
    assert!(
        ranking.contains(
            "Pooled into the error but significant on its own against the unpooled error: A (p = "
        ),
        "{ranking}"
    );
    // Pooling D (p = 0.16, not significant) gives no such warning.
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "l8.csv", L8_DATA);
    let v = run_study(tmp.path(), &l8_study("pool = [\"D\"]\n"));
    assert!(anova_p(&v["anova"][0], "D").unwrap() >= 0.05);
    assert!(!v["warnings"].to_string().contains("itself significant"));
    assert!(!v["headline"]
        .as_str()
        .unwrap()
        .contains("Pooled into the error"));
}

// ---------------------------------------------------------------------------------------------
// Issue 13: refusals in the user's words (exit 2) and digits kept.

fn anova_args<'a>(file: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "anova",
        file,
        "--response",
        "y",
        "--factors",
        "a",
        "--format",
        "json",
    ];
    v.extend_from_slice(extra);
    v
}

#[test]
fn out_of_range_and_constant_inputs_are_refused() {
    let d = tempfile::tempdir().unwrap();
    for (bad, what) in [
        ("1e400", "outside the range"),
        ("1e-400", "outside the range"),
    ] {
        let f = common::write(
            d.path(),
            "big.csv",
            &format!("a,y\nx,1\nx,2\nz,{bad}\nz,3\n"),
        );
        let out = common::run(&anova_args(f.to_str().unwrap(), &[]));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains("line 4") && err.contains("'y'") && err.contains(what),
            "{err}"
        );
    }
    let f = common::write(d.path(), "const.csv", "x,y\n1,5\n2,5\n3,5\n4,5\n");
    let out = common::run(&["regress", f.to_str().unwrap(), "--y", "y", "--x", "x"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("column 'y'") && err.contains("constant"),
        "{err}"
    );
    let f = common::write(d.path(), "line.csv", "x,y\n1,1\n2,2.1\n3,2.9\n4,4.2\n");
    let out = common::run_split(
        &["regress", f.to_str().unwrap()],
        "--y y --x x --predict nan",
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a finite number"));
}

#[test]
fn invalid_terms_and_empty_interaction_cells_are_named() {
    let d = tempfile::tempdir().unwrap();
    // 2 x 2 with one empty cell (a=a2, b=b2) and replicates elsewhere.
    let f = common::write(
        d.path(),
        "cells.csv",
        "a,b,y\na1,b1,1\na1,b1,1.5\na1,b2,2\na1,b2,2.5\na2,b1,3\na2,b1,3.2\n",
    );
    let p = f.to_str().unwrap();
    let out = common::run_split(
        &["anova", p],
        "--response y --factors a,b --interaction a:b",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("a=a2, b=b2") && !err.contains("a:b[a"),
        "{err}"
    );
    let out = common::run_split(
        &["anova", p],
        "--response y --factors a,b --interaction a:a",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(err.contains("names factor 'a' twice"), "{err}");
}

#[test]
fn same_number_labels_are_one_level_and_inputs_echo_as_written() {
    let d = tempfile::tempdir().unwrap();
    let f = common::write(
        d.path(),
        "lv.csv",
        "a,y\n1,12.0041\n1.0,12.0043\n2,12.0045\n2,12.0047\n",
    );
    let v: serde_json::Value = {
        let out = common::run(&anova_args(f.to_str().unwrap(), &[]));
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    assert_eq!(v["rows"][0]["df"], 1, "'1' and '1.0' are one level");
    assert!(v["notes"]
        .to_string()
        .contains("'1' and '1.0' are the same number"));
    // Level 1's mean is (12.0041 + 12.0043) / 2 = 12.0042 exactly in decimal: printed so.
    let m = &v["lsmeans"][0];
    assert_eq!(m["mean"].to_string(), "12.0042");
}

#[test]
fn nominal_type_ii_refuses_a_zero_mean_run() {
    let d = tempfile::tempdir().unwrap();
    let f = common::write(d.path(), "sn.csv", "a,y1,y2\nx,-1,1\nz,2,3\n");
    let out = common::run_split(
        &["range", f.to_str().unwrap()],
        "--response y1,y2 --factors a --sn nominal2",
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("has mean 0"), "{err}");
}
