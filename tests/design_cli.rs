//! End-to-end tests of the design kinds of issue 18 through the binary: `design plan` choosing
//! the cheapest balanced design, `design fractional`, `ccd`, `bbd`, `optimal`, `dsd`, `power`,
//! and the array-engine fixes of `oa construct` and `oa verify`.

use std::process::{Command, Output};

fn ricochet(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args(args)
        .output()
        .expect("the ricochet binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    let s = String::from_utf8_lossy(&o.stdout);
    serde_json::from_str(&s).unwrap_or_else(|e| panic!("{e}: {s}"))
}

fn plan_json(factors: &[&str], extra: &[&str]) -> (Output, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("runs.csv");
    let mut args = vec!["design", "plan"];
    for f in factors {
        args.push("--factor");
        args.push(f);
    }
    args.extend(extra);
    let out_s = out.to_str().unwrap().to_string();
    args.extend(["--out", &out_s, "--format", "json"]);
    (ricochet(&args), dir)
}

#[test]
fn plan_picks_the_fewest_balanced_runs_and_lists_the_runners_up() {
    let (o, _d) = plan_json(
        &[
            "nose=flat,hemispherical,ogive,conical",
            "velocity_m_s=800,900,1000",
        ],
        &["--interaction", "nose:velocity_m_s"],
    );
    let v = json(&o);
    let runs = v["chosen"]["runs"].as_u64().unwrap();
    assert!(runs <= 24, "{v}");
    let cands = v["candidates"].as_array().unwrap();
    let chosen = cands
        .iter()
        .find(|c| c["name"] == v["chosen"]["name"])
        .unwrap();
    assert_eq!(chosen["balanced"], true);
    assert_eq!(chosen["runs"], runs);
    for c in cands {
        assert!(c["name"].is_string() && c["runs"].is_u64() && c["balanced"].is_boolean());
        assert!(c["d_efficiency"].as_f64().unwrap() <= 1.0 + 1e-9);
    }
    // No balanced candidate has fewer runs than the chosen one.
    assert!(cands
        .iter()
        .filter(|c| c["balanced"] == true)
        .all(|c| c["runs"].as_u64().unwrap() >= runs));
}

#[test]
fn plan_finds_each_smaller_design_of_the_independent_check() {
    let six = "a=1,2,3,4,5,6";
    let two = |n: &str| format!("{n}=lo,hi");
    let (b, c, d, e) = (two("b"), two("c"), two("d"), two("e"));
    let cases: Vec<(Vec<String>, u64)> = vec![
        (vec![six.into()], 6),
        (vec![six.into(), "b=1,2,3".into()], 18),
        (vec!["a=1,2,3,4,5,6,7,8".into(), b.clone()], 16),
        (
            vec![
                "a=1,2,3,4".into(),
                b.clone(),
                c.clone(),
                d.clone(),
                e.clone(),
            ],
            8,
        ),
        (vec!["a=1,2,3".into(), b, c, d, e], 12),
    ];
    for (fs, want) in cases {
        let refs: Vec<&str> = fs.iter().map(|s| s.as_str()).collect();
        let (o, _d) = plan_json(&refs, &[]);
        let v = json(&o);
        assert_eq!(v["chosen"]["runs"], want, "{fs:?}: {}", v["chosen"]);
        let name = v["chosen"]["name"].clone();
        let c = v["candidates"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap()
            .clone();
        assert_eq!(c["balanced"], true, "{fs:?}");
        assert_eq!(v["sheet_runs"], want);
    }
}

#[test]
fn plan_array_override() {
    let f = [
        "nose=flat,hemispherical,ogive,conical",
        "velocity_m_s=800,900,1000",
    ];
    let v = json(&plan_json(&f, &["--array", "L16(4^5)"]).0);
    assert_eq!(v["chosen"]["name"], "L16(4^5)");
    assert_eq!(v["factors"][1]["dummy_levels"], true);
    let v = json(&plan_json(&f, &["--array", "full"]).0);
    assert_eq!(v["chosen"]["runs"], 12);
    let (o, _d) = plan_json(&f, &["--array", "L9"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("L9(3^4)"), "{}", stderr(&o));
    let (o, _d) = plan_json(&f, &["--array", "L17"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn fractional_seven_factors_in_sixteen_runs() {
    // The minimum-aberration 2^(7-3) is resolution IV with seven words of length four
    // (Montgomery's table of 2^(k-p) designs; FrF2 catalogue 7-3.1).
    let v = json(&ricochet(&[
        "design",
        "fractional",
        "--factors",
        "7",
        "--runs",
        "16",
        "--format",
        "json",
    ]));
    assert_eq!(v["runs"], 16);
    assert_eq!(v["resolution"], 4);
    assert_eq!(v["generators"].as_array().unwrap().len(), 3);
    assert_eq!(
        v["wordlength_pattern"],
        serde_json::json!([0, 0, 0, 7, 0, 0, 0])
    );
    let m = v["matrix"].as_array().unwrap();
    assert_eq!(m.len(), 16);
    let col = |j: usize| -> Vec<i64> { m.iter().map(|r| r[j].as_i64().unwrap()).collect() };
    for i in 0..7 {
        assert!(col(i).iter().all(|&x| x == 1 || x == -1));
        assert_eq!(col(i).iter().sum::<i64>(), 0);
        for j in (i + 1)..7 {
            let dot: i64 = col(i).iter().zip(col(j)).map(|(a, b)| a * b).sum();
            assert_eq!(dot, 0, "columns {i} and {j}");
        }
    }
    // Resolution IV: every main effect is clear of two-factor interactions.
    for a in v["aliases"].as_array().unwrap() {
        if a["effect"].as_str().unwrap().len() == 1 {
            assert!(a["aliases"]
                .as_array()
                .unwrap()
                .iter()
                .all(|x| x.as_str().unwrap().len() == 3));
        }
    }
    // Asking for resolution V in 16 runs is refused with the run count that reaches it.
    let o = ricochet(&[
        "design",
        "fractional",
        "--factors",
        "7",
        "--runs",
        "16",
        "--resolution",
        "5",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("resolution 5") && stderr(&o).contains("64 runs"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn fractional_blocks_fold_over_and_centre_points() {
    let v = json(&ricochet(&[
        "design",
        "fractional",
        "--factors",
        "5",
        "--runs",
        "8",
        "--fold-over",
        "--center",
        "2",
        "--blocks",
        "2",
        "--format",
        "json",
    ]));
    // 2^(5-2) is resolution III; folded over, 16 runs of resolution IV, plus 2 centre runs.
    assert_eq!(v["runs"], 18);
    assert_eq!(v["resolution"], 4);
    assert_eq!(v["block"].as_array().unwrap().len(), 18);
    let m = v["matrix"].as_array().unwrap();
    assert!(m[17].as_array().unwrap().iter().all(|x| x == 0));
    let o = ricochet(&[
        "design",
        "fractional",
        "--factors",
        "5",
        "--runs",
        "8",
        "--format",
        "csv",
    ]);
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(text.lines().next(), Some("A,B,C,D,E"));
    assert_eq!(text.lines().count(), 9);
}

#[test]
fn ccd_and_bbd_textbook_sizes() {
    let v = json(&ricochet(&[
        "design",
        "ccd",
        "--factors",
        "3",
        "--format",
        "json",
    ]));
    assert_eq!(
        (v["runs"].as_u64(), v["center"].as_u64()),
        (Some(20), Some(6))
    );
    assert!((v["alpha"].as_f64().unwrap() - 1.682).abs() < 5e-4);
    let v = json(&ricochet(&[
        "design",
        "bbd",
        "--factors",
        "3",
        "--center",
        "3",
        "--format",
        "json",
    ]));
    assert_eq!(v["runs"], 15);
    let o = ricochet(&[
        "design",
        "ccd",
        "--factors",
        "2",
        "--alpha",
        "face",
        "--center",
        "3",
        "--format",
        "csv",
    ]);
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(text.lines().next(), Some("x1,x2"));
    assert_eq!(text.lines().count(), 1 + 4 + 4 + 3);
    assert_eq!(
        ricochet(&["design", "bbd", "--factors", "2"]).status.code(),
        Some(2)
    );
}

#[test]
fn optimal_respects_the_exclusion() {
    let v = json(&ricochet(&[
        "design",
        "optimal",
        "--factor",
        "nose=steel,aluminium",
        "--factor",
        "velocity_m_s=800,850,900,950,1000",
        "--runs",
        "8",
        "--criterion",
        "d",
        "--exclude",
        "nose=aluminium & velocity_m_s>900",
        "--seed",
        "3",
        "--format",
        "json",
    ]));
    assert_eq!(v["runs"], 8);
    let d = v["d_efficiency"].as_f64().unwrap();
    assert!(d > 0.5 && d <= 1.0, "{d}");
    for r in v["matrix"].as_array().unwrap() {
        assert!(
            !(r[0] == "aluminium" && r[1].as_f64().unwrap() > 900.0),
            "{r}"
        );
    }
    let o = ricochet(&[
        "design",
        "optimal",
        "--factor",
        "nose=steel,aluminium",
        "--runs",
        "4",
        "--criterion",
        "i",
        "--exclude",
        "colour=red",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("colour"), "{}", stderr(&o));
}

#[test]
fn dsd_and_power() {
    let o = ricochet(&["design", "dsd", "--factors", "6", "--format", "csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(text.lines().count(), 1 + 13);
    assert_eq!(text.lines().last(), Some("0,0,0,0,0,0"));
    // scipy 1.17.1: stats.ncf.sf(stats.f.isf(0.05, 1, 16), 1, 16, 18 * 9 / (2 * 2 * 4)).
    let v = json(&ricochet(&[
        "design", "power", "--runs", "18", "--levels", "2", "--effect", "3", "--sd", "2",
        "--format", "json",
    ]));
    assert!(
        (v["power"].as_f64().unwrap() - 0.8476101041560898).abs() < 1e-6,
        "{v}"
    );
}

#[test]
fn array_engine_fixes() {
    for args in [
        vec!["--family", "hadamard", "--runs", "2"],
        vec!["--family", "replacement", "--runs", "4"],
        vec!["--family", "replacement", "--runs", "8"],
        vec!["--family", "replacement", "--runs", "128"],
    ] {
        let mut a = vec!["oa", "construct"];
        a.extend(&args);
        a.extend(["--format", "json"]);
        let v = json(&ricochet(&a));
        assert!(v["runs"].is_u64(), "{args:?}");
    }
    let o = ricochet(&["oa", "construct", "--family", "hadamard", "--runs", "92"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("except 92, 116"), "{}", stderr(&o));
    // L64(2^63): A_3 = 651 (the weight-3 words of the [63, 57] Hamming code, 63 * 62 / 6),
    // so the resolution is 3.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("l64.csv");
    let o = ricochet(&["oa", "show", "L64(2^63)", "--format", "csv"]);
    std::fs::write(&p, &o.stdout).unwrap();
    let v = json(&ricochet(&[
        "oa",
        "verify",
        p.to_str().unwrap(),
        "--format",
        "json",
    ]));
    assert_eq!(v["resolution"], 3);
    assert_eq!(v["gwlp_exact"][3], "651");
    assert_eq!(v["gwlp_exact"][63], "1");
}

#[test]
fn properties_of_a_printed_design_with_map_and_power() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("frac.csv");
    let o = ricochet(&[
        "design",
        "fractional",
        "--factors",
        "4",
        "--runs",
        "8",
        "--format",
        "csv",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(&csv, &o.stdout).unwrap();
    let svg = dir.path().join("map.svg");
    let v = json(&ricochet(&[
        "design",
        "properties",
        csv.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
        "--effect",
        "3",
        "--sd",
        "2",
        "--format",
        "json",
    ]));
    // 2^(4-1), D = ABC: resolution IV, one word of length 4; AB and CD share a column.
    assert_eq!(v["resolution"], 4);
    assert_eq!(
        v["gwlp_exact"],
        serde_json::json!(["1", "0", "0", "0", "1"])
    );
    assert_eq!(v["max_abs_correlation"], 1.0);
    assert_eq!(v["error_df"], 3);
    // Power of each factor: 8 runs, 2 levels, effect 3, sd 2, 3 error df (scipy 1.17.1:
    // stats.ncf.sf(stats.f.isf(0.05, 1, 3), 1, 3, 8 * 9 / (2 * 2 * 4)) = 0.31645055569705627).
    let p0 = v["power"][0]["power"].as_f64().unwrap();
    assert!((p0 - 0.31645055569705627).abs() < 1e-6, "{p0}");
    let doc = std::fs::read_to_string(&svg).unwrap();
    assert!(doc.contains("<svg") && doc.contains("A:B"));
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "A,B\n1,2\n1,x\n").unwrap();
    let o = ricochet(&["design", "properties", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.csv:3"), "{}", stderr(&o));
}
