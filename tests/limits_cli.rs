//! Limits before work and no internal failure on user input (issue 16, items 3 and 5): every
//! case of the fault campaign, driven through the real binary, gives exit 2 and a
//! message naming the file, line and key (or the flag), quickly.

mod common;

use common::{run, write};
use std::path::{Path, PathBuf};
use std::process::Output;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit 2, no panic, and every `needle` in the message.
fn refused(args: &[&str], needles: &[&str]) {
    let o = run(args);
    let e = err(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    assert!(!e.contains("panicked"), "{args:?}: {e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: no '{n}' in: {e}");
    }
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn absurd_flags_are_refused_naming_the_flag() {
    refused(
        &["oa", "construct", "--family", "hadamard", "--runs", "0"],
        &["hadamard", "N = 0"],
    );
    refused(
        &[
            "oa",
            "construct",
            "--family",
            "plackett-burman",
            "--runs",
            "0",
        ],
        &["N = 0"],
    );
    refused(
        &[
            "oa",
            "construct",
            "--family",
            "hadamard",
            "--runs",
            "1099511627776",
        ],
        &["at most 1024"],
    );
    refused(
        &["model", "map", "--velocities", "18446744073709551615"],
        &["--velocities", "at most"],
    );
    let t7 = root().join("datasets/paper_table7_angle_vs_velocity.csv");
    refused(
        &[
            "regress",
            s(&t7),
            "--y",
            "ricochet_angle_deg",
            "--x",
            "velocity_m_s",
            "--degree",
            "18446744073709551615",
        ],
        &["--degree", "at most 20"],
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.csv");
    refused(
        &[
            "design",
            "plan",
            "--factor",
            "a=1,2,3",
            "--factor",
            "b=1,2",
            "--replicates",
            "1000000000",
            "--out",
            s(&out),
        ],
        &["replicates", "at most 1000"],
    );
    assert!(!out.exists(), "nothing written");
    let study = root().join("designs/xue2016-table6.toml");
    let rep = dir.path().join("rep");
    refused(
        &[
            "run",
            s(&study),
            "--jobs",
            "100000",
            "--out",
            s(&rep),
            "--quiet",
        ],
        &["--jobs", "256"],
    );
    refused(
        &[
            "simulate",
            "--nose",
            "ogive",
            "--material",
            "35CrMnSi",
            "--velocity-m-s",
            "1e-320",
            "--obliquity-deg",
            "60",
        ],
        &["velocity", "at least 1 m/s"],
    );
}

#[test]
fn absurd_design_plan_and_sweep_counts_are_refused_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let huge = "18446744073709551615";
    for args in [
        vec![
            "design",
            "fractional",
            "--factors",
            "7",
            "--runs",
            "16",
            "--center",
            huge,
        ],
        vec!["design", "ccd", "--factors", "3", "--center", huge],
        vec!["design", "bbd", "--factors", "3", "--center", huge],
    ] {
        refused(&args, &["--center", "at most 1000"]);
    }
    refused(
        &["design", "dsd", "--factors", huge],
        &["factors", "expected 2 to 255"],
    );
    refused(
        &[
            "design", "power", "--runs", huge, "--levels", "2", "--effect", "3", "--sd", "2",
        ],
        &["runs", "at most"],
    );
    refused(
        &["plan", "compare", "--series", huge],
        &["--series", "100000"],
    );
    let sweep = root().join("designs/sweeps/example.toml");
    let sl = dir.path().join("slurm");
    refused(
        &[
            "sweep",
            "slurm",
            s(&sweep),
            "--tasks",
            huge,
            "--out",
            s(&sl),
        ],
        &["--tasks", "at most"],
    );
}

#[test]
fn a_parameter_file_out_of_range_names_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let base = std::fs::read_to_string(root().join("params/default.toml")).unwrap();
    for (key, bad) in [
        ("scan_step_deg", "1e-9"),
        ("tol_deg", "1e-300"),
        ("rtol", "1e300"),
        ("inertial_coefficient", "1e300"),
        ("shank_static_factor", "1e300"),
    ] {
        let mut line_no = 0;
        let text: Vec<String> = base
            .lines()
            .enumerate()
            .map(|(i, l)| {
                if l.starts_with(&format!("{key} =")) {
                    line_no = i + 1;
                    format!("{key} = {bad}")
                } else {
                    l.to_string()
                }
            })
            .collect();
        assert!(line_no > 0, "{key} is in params/default.toml");
        let p = write(dir.path(), "p.toml", &text.join("\n"));
        refused(
            &[
                "critical-angle",
                "--params",
                s(&p),
                "--nose",
                "flat",
                "--material",
                "35CrMnSi",
                "--velocity-m-s",
                "900",
            ],
            &["p.toml", &format!("line {line_no}"), key],
        );
    }
}

#[test]
fn an_array_file_of_20000_columns_is_refused_before_the_pairwise_work() {
    let dir = tempfile::tempdir().unwrap();
    let header: Vec<String> = (1..=20_000).map(|i| format!("c{i}")).collect();
    let row: Vec<&str> = (0..20_000)
        .map(|i| if i % 3 == 0 { "1" } else { "2" })
        .collect();
    let mut text = header.join(",") + "\n";
    for _ in 0..4 {
        text += &(row.join(",") + "\n");
    }
    let p = write(dir.path(), "wide.csv", &text);
    refused(
        &["oa", "verify", s(&p)],
        &["wide.csv", "20000 columns", "at most 1000"],
    );
}

#[test]
fn a_results_json_with_a_standard_error_of_minus_1e308_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let rep = dir.path().join("rep");
    let study = root().join("designs/xue2016-table6.toml");
    let o = run(&["run", s(&study), "--out", s(&rep), "--quiet"]);
    assert!(o.status.success(), "{}", err(&o));
    let path = rep.join("results.json");
    let json = std::fs::read_to_string(&path).unwrap();
    let at = json
        .find("\"std_error\": 1")
        .expect("a numeric standard error");
    let end = at + json[at..].find([',', '\n']).unwrap();
    let bad = format!("{}\"std_error\": -1e308{}", &json[..at], &json[end..]);
    let line = bad[..at].lines().count();
    std::fs::write(&path, &bad).unwrap();
    refused(
        &["report", s(&rep), "--quiet"],
        &["results.json", &format!("line {line}"), "std_error"],
    );
}

/// A copy of the Table 6 study with `edit` applied, in `dir` next to a copy of its data.
fn study_variant(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(root().join("designs/xue2016-table6.toml")).unwrap();
    let text = text.replace("../datasets/", &format!("{}/datasets/", root().display()));
    write(dir, name, &edit(text))
}

#[test]
fn study_numbers_out_of_range_name_the_study_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let rep = dir.path().join("rep");
    let nan = study_variant(dir.path(), "nan.toml", |t| {
        t.replace(
            "[check]",
            "[analysis.regression]\nx = \"velocity_m_s\"\npredict = [nan]\n\n[check]",
        )
    });
    refused(
        &["run", s(&nan), "--out", s(&rep), "--quiet"],
        &["nan.toml", "line ", "analysis.regression.predict"],
    );
    let empty = study_variant(dir.path(), "empty.toml", |t| {
        t.replace(
            "[check]",
            "[outputs.trajectories]\nnose = \"ogive\"\nmaterial = \"35CrMnSi\"\nvelocity_m_s = 900\nobliquity_deg = []\n\n[check]",
        )
    });
    refused(
        &["run", s(&empty), "--out", s(&rep), "--quiet"],
        &["empty.toml", "line ", "outputs.trajectories.obliquity_deg"],
    );
    let levels: Vec<String> = (0..20_000).map(|i| i.to_string()).collect();
    let wide = write(
        dir.path(),
        "wide.toml",
        &format!(
            "[study]\ntitle = \"t\"\n[design]\narray = \"full\"\n[[factor]]\nname = \"a\"\nlevels = [{}]\n[[factor]]\nname = \"b\"\nlevels = [1, 2]\n[response]\nsource = \"model-critical-angle\"\n",
            levels.join(", ")
        ),
    );
    refused(
        &["run", s(&wide), "--out", s(&rep), "--quiet"],
        &["wide.toml", "line 6", "factor.levels", "20000"],
    );
    assert!(!rep.exists(), "no report folder written");
}

#[test]
fn a_stage_error_names_the_study_file_and_key() {
    // A constant response: the statistics stage refuses it; the message names the study and key.
    let dir = tempfile::tempdir().unwrap();
    let data = std::fs::read_to_string(root().join("datasets/paper_table6_l9.csv")).unwrap();
    let constant: Vec<String> = data
        .lines()
        .map(|l| {
            if l.starts_with('#') || l.starts_with("run") {
                l.to_string()
            } else {
                let mut f: Vec<&str> = l.split(',').collect();
                *f.last_mut().unwrap() = "60";
                f.join(",")
            }
        })
        .collect();
    let csv = write(dir.path(), "constant.csv", &(constant.join("\n") + "\n"));
    let study = study_variant(dir.path(), "constant.toml", |t| {
        t.replace(
            &format!("{}/datasets/paper_table6_l9.csv", root().display()),
            s(&csv),
        )
    });
    let rep = dir.path().join("rep");
    refused(
        &["run", s(&study), "--out", s(&rep), "--quiet"],
        &["constant.toml", "key `analysis`", "constant"],
    );
}

#[test]
fn factorial_numbers_near_1e300_and_1e400_are_refused_naming_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let data = std::fs::read_to_string(root().join("datasets/paper_table6_l9.csv")).unwrap();
    for (bad, what) in [("1e300", "magnitude above"), ("1e400", "outside the range")] {
        let text = data.replacen(",51\n", &format!(",{bad}\n"), 1);
        let line = text[..text.find(bad).unwrap()].lines().count();
        let p = write(dir.path(), "t.csv", &text);
        let tail = [
            "--response",
            "ricochet_angle_deg",
            "--factors",
            "nose,material,velocity_m_s",
        ];
        for cmd in ["anova", "range"] {
            let mut args = vec![cmd, s(&p)];
            args.extend(tail);
            refused(
                &args,
                &["t.csv", &format!("line {line}"), "ricochet_angle_deg", what],
            );
        }
        let args = [
            "regress",
            s(&p),
            "--y",
            "ricochet_angle_deg",
            "--x",
            "velocity_m_s",
        ];
        refused(
            &args,
            &["t.csv", &format!("line {line}"), "ricochet_angle_deg", what],
        );
    }
}

#[test]
fn an_output_path_that_is_a_folder_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("a-folder");
    std::fs::create_dir(&folder).unwrap();
    refused(
        &[
            "design",
            "plan",
            "--factor",
            "a=1,2,3",
            "--factor",
            "b=1,2",
            "--out",
            s(&folder),
        ],
        &["a-folder"],
    );
    refused(
        &[
            "simulate",
            "--nose",
            "ogive",
            "--material",
            "35CrMnSi",
            "--velocity-m-s",
            "900",
            "--obliquity-deg",
            "60",
            "--trajectory",
            s(&folder),
        ],
        &["a-folder"],
    );
}
