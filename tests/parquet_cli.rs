//! Parquet input as safe as CSV (issue 16 item 4), through the built binary on the files of
//! tests/data/parquet/ (written by its make.py with pyarrow 26.0.1): DECIMAL columns read as
//! the doubles a CSV of the same numbers gives (with a note), every other type a command cannot
//! read refused naming the file and the column (exit 2), corrupt files exit 2 naming the file,
//! and never a panic, in `velocity`, `summary`, `critical-angle --data`, `anova`, `range`,
//! `regress` and a study run.

mod common;

use serde_json::Value;
use std::path::{Path, PathBuf};

fn pq(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/parquet")
        .join(name)
}

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn run(args: &[&str]) -> (i32, String, String) {
    let out = common::run(args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The JSON a command prints, without its `notes` (which say how the file was read).
fn json_without_notes(args: &[&str]) -> Value {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    let mut v: Value = serde_json::from_str(&out).unwrap();
    if let Some(o) = v.as_object_mut() {
        o.remove("notes");
        // A CSV row's line counts its file's comment lines; a Parquet row's is its row number
        // plus the header's line, so the two files' observation lines differ by design.
        if let Some(obs) = o
            .get_mut("diagnostics")
            .and_then(|d| d.get_mut("observations"))
            .and_then(Value::as_array_mut)
        {
            obs.iter_mut()
                .filter_map(Value::as_object_mut)
                .for_each(|ob| drop(ob.remove("line")));
        }
    }
    v
}

/// Every analysis command's arguments on a file (`{}` is replaced by the file).
fn commands_on(file: &str) -> Vec<Vec<String>> {
    let lines: [&[&str]; 7] = [
        &["velocity", "{}"],
        &["summary", "{}"],
        &["critical-angle", "--data", "{}"],
        &[
            "anova",
            "{}",
            "--response",
            "ricochet_angle_deg",
            "--factors",
            "nose,material",
        ],
        &[
            "range",
            "{}",
            "--response",
            "ricochet_angle_deg",
            "--factors",
            "nose,material",
        ],
        &[
            "regress",
            "{}",
            "--y",
            "ricochet_angle_deg",
            "--x",
            "velocity_m_s",
        ],
        &["velocity", "{}", "--format", "json"],
    ];
    lines
        .iter()
        .map(|l| l.iter().map(|a| a.replace("{}", file)).collect())
        .collect()
}

#[test]
fn a_decimal_log_reads_as_its_doubles_with_a_note() {
    for args in [
        vec!["velocity", "--format", "json"],
        vec!["velocity", "--format", "table"],
        vec!["summary", "--format", "json"],
    ] {
        let (code_d, out_d, err_d) =
            run(&[&[args[0], s(&pq("log_decimal.parquet"))], &args[1..]].concat());
        let (code_f, out_f, _) =
            run(&[&[args[0], s(&pq("log_double.parquet"))], &args[1..]].concat());
        assert_eq!((code_d, code_f), (0, 0), "{err_d}");
        assert_eq!(out_d, out_f, "{args:?}");
        assert!(
            err_d.contains("note: ")
                && err_d.contains("log_decimal.parquet: column 'interval_us' is decimal")
                && err_d.contains("read as the nearest double-precision numbers")
                && err_d.contains("column 'charge_g' is decimal"),
            "{err_d}"
        );
        assert!(!err_d.contains("panicked"), "{err_d}");
    }
    // The velocities are those of the CSV the file was made from (its lines differ: the CSV
    // has two comment lines above its header).
    let v: Value = serde_json::from_str(
        &run(&[
            "velocity",
            s(&pq("log_decimal.parquet")),
            "--format",
            "json",
        ])
        .1,
    )
    .unwrap();
    let c: Value = serde_json::from_str(
        &run(&[
            "velocity",
            s(&repo("datasets/example_timer_log.csv")),
            "--format",
            "json",
        ])
        .1,
    )
    .unwrap();
    let velocities = |v: &Value| -> Vec<(String, f64)> {
        v["shots"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                (
                    s["shot_id"].as_str().unwrap().to_string(),
                    s["impact_velocity_m_s"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    assert_eq!(velocities(&v), velocities(&c));
    assert!(velocities(&v).len() > 40);
}

#[test]
fn decimal_responses_and_obliquities_analyse_as_the_csv() {
    let csv = repo("datasets/paper_table6_l9.csv");
    let dec = pq("table6_decimal.parquet");
    for (cmd, rest) in [
        (
            "anova",
            vec![
                "--response",
                "ricochet_angle_deg",
                "--factors",
                "nose,material,velocity_m_s",
                "--pool",
                "velocity_m_s",
            ],
        ),
        (
            "range",
            vec![
                "--response",
                "ricochet_angle_deg",
                "--factors",
                "nose,material,velocity_m_s",
            ],
        ),
        (
            "regress",
            vec![
                "--y",
                "ricochet_angle_deg",
                "--x",
                "velocity_m_s",
                "--degree",
                "2",
            ],
        ),
    ] {
        let mut a = vec![cmd, s(&csv)];
        a.extend(&rest);
        a.extend(["--format", "json"]);
        let mut b = vec![cmd, s(&dec)];
        b.extend(&rest);
        b.extend(["--format", "json"]);
        assert_eq!(json_without_notes(&a), json_without_notes(&b), "{cmd}");
    }
    let t7 = json_without_notes(&[
        "regress",
        s(&repo("datasets/paper_table7_angle_vs_velocity.csv")),
        "--y",
        "ricochet_angle_deg",
        "--x",
        "velocity_m_s",
        "--format",
        "json",
    ]);
    let t7d = json_without_notes(&[
        "regress",
        s(&pq("table7_decimal.parquet")),
        "--y",
        "ricochet_angle_deg",
        "--x",
        "velocity_m_s",
        "--format",
        "json",
    ]);
    assert_eq!(t7, t7d);
    let shots = |file: &Path| {
        run(&[
            "critical-angle",
            "--data",
            s(file),
            "--by",
            "nose",
            "--format",
            "json",
        ])
    };
    let (code, csv_out, _) = shots(&repo("tests/data/shots_binary.csv"));
    let (code_d, dec_out, err) = shots(&pq("shots_decimal.parquet"));
    assert_eq!((code, code_d), (0, 0), "{err}");
    assert_eq!(csv_out, dec_out);
}

#[test]
fn types_a_command_cannot_read_are_refused_by_column() {
    for (file, column, kind) in [
        ("log_list.parquet", "nose", "LIST"),
        ("log_struct.parquet", "material", "STRUCT"),
        ("log_dictionary.parquet", "outcome", "DICTIONARY"),
        ("log_binary.parquet", "shot_id", "BINARY"),
    ] {
        for cmd in ["velocity", "summary"] {
            let (code, out, err) = run(&[cmd, s(&pq(file))]);
            assert_eq!(code, 2, "{cmd} {file}: {err}");
            assert!(out.is_empty(), "{out}");
            assert!(
                err.contains(file)
                    && err.contains(&format!("column '{column}'"))
                    && err.contains(kind),
                "{cmd} {file}: {err}"
            );
        }
    }
    // A column the command does not read is never decoded.
    let (code, _, err) = run(&["velocity", s(&pq("log_unused_list.parquet"))]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(&[
        "anova",
        s(&pq("table6_struct.parquet")),
        "--response",
        "ricochet_angle_deg",
        "--factors",
        "nose,material",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("table6_struct.parquet")
            && err.contains("column 'nose'")
            && err.contains("STRUCT"),
        "{err}"
    );
    // A Parquet MAP is a list of key-value pairs to the reader: refused as a LIST.
    let (code, _, err) = run(&["critical-angle", "--data", s(&pq("shots_map.parquet"))]);
    assert_eq!(code, 2);
    assert!(
        err.contains("shots_map.parquet")
            && err.contains("column 'outcome'")
            && err.contains("LIST"),
        "{err}"
    );
}

#[test]
fn corrupt_files_exit_2_naming_the_file_in_every_command() {
    for file in [
        "corrupt_truncated.parquet",
        "corrupt_footer.parquet",
        "corrupt_pages.parquet",
        "not_parquet.parquet",
    ] {
        let path = pq(file);
        for args in commands_on(s(&path)) {
            let a: Vec<&str> = args.iter().map(String::as_str).collect();
            let (code, _, err) = run(&a);
            // A flipped byte may land where it changes no value the command reads; every
            // other outcome is a clear refusal naming the file.
            if code == 0 {
                assert_eq!(file, "corrupt_pages.parquet", "{a:?}");
                continue;
            }
            assert_eq!(code, 2, "{a:?}: {err}");
            assert!(err.contains(file), "{a:?}: {err}");
            assert!(!err.contains("panicked"), "{a:?}: {err}");
        }
    }
}

#[test]
fn a_study_runs_on_parquet_data_and_refuses_a_corrupt_file() {
    let dir = tempfile::tempdir().unwrap();
    let study = |data: &Path| {
        format!(
            "[study]\nname = \"pq\"\ntitle = \"Parquet data\"\n\n[design]\narray = \"L9\"\n\n\
             [[factor]]\nname = \"nose\"\nlevels = [\"conical\", \"hemispherical\", \"ogive\"]\n\n\
             [[factor]]\nname = \"material\"\nlevels = [\"aluminum alloy\", \"35CrMnSi\", \"tungsten alloy\"]\n\n\
             [[factor]]\nname = \"velocity_m_s\"\nlevels = [800, 900, 1000]\n\n\
             [response]\nsource = \"column\"\ndata = \"{}\"\ncolumn = \"ricochet_angle_deg\"\nname = \"ricochet_angle_deg\"\nunit = \"deg\"\n\n\
             [analysis]\ngoal = \"larger\"\n",
            data.display()
        )
    };
    let good = common::write(
        dir.path(),
        "good.toml",
        &study(&pq("table6_decimal.parquet")),
    );
    let out = dir.path().join("report");
    let (code, _, err) = run(&["run", s(&good), "--out", s(&out)]);
    assert_eq!(code, 0, "{err}");
    let csv = common::write(
        dir.path(),
        "csv.toml",
        &study(&repo("datasets/paper_table6_l9.csv")),
    );
    let out_csv = dir.path().join("report_csv");
    assert_eq!(run(&["run", s(&csv), "--out", s(&out_csv)]).0, 0);
    let anova = |d: &Path| -> Value {
        let v: Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("results.json")).unwrap())
                .unwrap();
        v["analysis"].clone()
    };
    assert_eq!(anova(&out), anova(&out_csv));
    for bad in ["corrupt_footer.parquet", "table6_struct.parquet"] {
        let toml = common::write(dir.path(), "bad.toml", &study(&pq(bad)));
        let (code, _, err) = run(&["run", s(&toml), "--out", s(&dir.path().join("bad"))]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains(bad) && !err.contains("panicked"), "{err}");
    }
}
