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

/// `ricochet design fractional ARGS` (arguments split at spaces).
fn fractional(args: &str) -> Output {
    let mut all = vec!["design", "fractional"];
    all.extend(args.split_whitespace());
    ricochet(&all)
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

/// The candidate named `name` in a `design plan` JSON answer.
fn candidate<'a>(v: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    let list = v["candidates"].as_array().expect("candidates is a list");
    let found = list.iter().find(|c| c["name"] == name);
    found.unwrap_or_else(|| panic!("no candidate {name}: {v}"))
}

#[test]
fn plan_weighs_fractions_and_optimal_designs() {
    let two = |n: usize| -> Vec<String> { (1..=n).map(|i| format!("f{i}=lo,hi")).collect() };
    let refs = |v: &[String]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();

    // Nose 4 x velocity 3 with their interaction: 3 + 2 + 6 = 11 degrees of freedom, so at
    // least 12 runs; the 4 x 3 full factorial has exactly 12, balanced and orthogonal, where
    // L16(4^5) puts velocity on a dummy level (16 runs, 32 shots twice replicated, against 24).
    let f = [
        "nose=flat,hemispherical,ogive,conical",
        "velocity_m_s=800,900,1000",
    ];
    let v = json(
        &plan_json(
            &f,
            &["--interaction", "nose:velocity_m_s", "--replicates", "2"],
        )
        .0,
    );
    assert_eq!(v["chosen"]["name"], "full factorial 4x3", "{v}");
    assert_eq!(
        (v["chosen"]["runs"].as_u64(), v["sheet_runs"].as_u64()),
        (Some(12), Some(24))
    );
    assert_eq!(
        candidate(&v, "full factorial 4x3")["kind"],
        "full_factorial"
    );
    assert_eq!(candidate(&v, "L16(4^5)")["balanced"], false);

    // Main effects only: 3 + 2 = 5 degrees of freedom, so a D-optimal design of 6 runs; 6 is
    // not a multiple of 4, so nose cannot be balanced and the rule takes the 12-run full
    // factorial (the smallest multiple of lcm(4, 3) = 12) and says what it passed over.
    let v = json(&plan_json(&f, &[]).0);
    assert_eq!(v["chosen"]["runs"], 12, "{v}");
    let opt = candidate(&v, "D-optimal(6)");
    assert_eq!(
        (opt["kind"].as_str(), opt["runs"].as_u64()),
        (Some("d_optimal"), Some(6))
    );
    assert_eq!(
        (opt["balanced"].as_bool(), opt["effects_clear"].as_bool()),
        (Some(false), Some(false))
    );
    let d = opt["d_efficiency"].as_f64().unwrap();
    assert!(d > 0.0 && d < 1.0, "{d}");
    assert_eq!(v["excluded_cheaper"][0]["name"], "D-optimal(6)");
    let reason = v["reason"].as_str().unwrap();
    assert!(
        reason.contains("excluded the cheaper D-optimal(6) (6 runs"),
        "{reason}"
    );
    assert!(v["d_efficiency_basis"]
        .as_str()
        .unwrap()
        .contains("relative to an orthogonal design"));

    // Seven two-level factors, main effects: 7 degrees of freedom, at least 8 runs; L8(2^7)
    // and the saturated fraction 2^(7-4) (resolution III: main effects clear of each other)
    // both have 8, balanced; the catalogue array is listed first at equal runs.
    let seven = two(7);
    let v = json(
        &plan_json(
            &refs(&seven).iter().map(|s| s.as_str()).collect::<Vec<_>>(),
            &[],
        )
        .0,
    );
    assert_eq!(v["chosen"]["runs"], 8, "{v}");
    let fr = candidate(&v, "2^(7-4)");
    assert_eq!(
        (fr["kind"].as_str(), fr["balanced"].as_bool()),
        (Some("fraction"), Some(true))
    );
    assert!(v["excluded_cheaper"].as_array().unwrap().is_empty());

    // Five two-level factors with all ten two-factor interactions: 5 + 10 = 15 degrees of
    // freedom, at least 16 runs; 2^(5-1) with I = ABCDE (resolution V) aliases each two-factor
    // interaction with a three-factor one only, so every requested effect is clear.
    let five = two(5);
    let mut extra = Vec::new();
    for i in 1..=5 {
        for j in (i + 1)..=5 {
            extra.push("--interaction".to_string());
            extra.push(format!("f{i}:f{j}"));
        }
    }
    let five_refs: Vec<&str> = five.iter().map(|s| s.as_str()).collect();
    let extra_refs: Vec<&str> = extra.iter().map(|s| s.as_str()).collect();
    let v = json(&plan_json(&five_refs, &extra_refs).0);
    assert_eq!(v["chosen"]["runs"], 16, "{v}");
    let fr = candidate(&v, "2^(5-1)");
    assert_eq!(
        (fr["effects_clear"].as_bool(), fr["balanced"].as_bool()),
        (Some(true), Some(true))
    );
    assert!((fr["d_efficiency"].as_f64().unwrap() - 1.0).abs() < 1e-9);

    // The override takes an optimal design or a fraction by name.
    let v = json(&plan_json(&f, &["--array", "D-optimal(6)"]).0);
    assert_eq!(
        (v["chosen"]["name"].as_str(), v["sheet_runs"].as_u64()),
        (Some("D-optimal(6)"), Some(6))
    );
    let seven_refs: Vec<&str> = seven.iter().map(|s| s.as_str()).collect();
    let v = json(&plan_json(&seven_refs, &["--array", "2^(7-4)"]).0);
    assert_eq!(v["chosen"]["name"], "2^(7-4)");

    // Four three-level factors with a:b: 8 + 4 = 12 degrees of freedom; L9 is too small and
    // L27 holds a:b on two columns. Whatever cheaper designs are weighed (D-optimal at 13 and
    // at 15 = the smallest multiple of 3 runs), each one passed over is unbalanced or has
    // correlated effects.
    let three: Vec<String> = ["a", "b", "c", "d"]
        .iter()
        .map(|n| format!("{n}=1,2,3"))
        .collect();
    let three_refs: Vec<&str> = three.iter().map(|s| s.as_str()).collect();
    let v = json(&plan_json(&three_refs, &["--interaction", "a:b"]).0);
    let runs = v["chosen"]["runs"].as_u64().unwrap();
    assert!(runs <= 27, "{v}");
    for x in v["excluded_cheaper"].as_array().unwrap() {
        assert!(x["runs"].as_u64().unwrap() < runs);
        assert!(x["balanced"] == false || x["effects_clear"] == false, "{x}");
    }
}

#[test]
fn fractional_seven_factors_in_sixteen_runs() {
    // The minimum-aberration 2^(7-3) is resolution IV with seven words of length four
    // (Montgomery's table of 2^(k-p) designs; FrF2 catalogue 7-3.1).
    let v = json(&fractional("--factors 7 --runs 16 --format json"));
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
    let o = fractional("--factors 7 --runs 16 --resolution 5");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("resolution 5") && stderr(&o).contains("64 runs"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn fractional_blocks_fold_over_and_centre_points() {
    let v = json(&fractional(
        "--factors 5 --runs 8 --fold-over --center 2 --blocks 2 --format json",
    ));
    // 2^(5-2) is resolution III; folded over, 16 runs of resolution IV, plus 2 centre runs.
    assert_eq!(v["runs"], 18);
    assert_eq!(v["resolution"], 4);
    // The minimum-aberration 2^(5-2) is D = AB, E = AC: I = ABD = ACE = BCDE. The full
    // fold-over removes the odd words, so the 16 runs have I = BCDE, and A is clear of every
    // two-factor interaction while BC = DE (by hand).
    assert_eq!(
        v["before_fold_over"]["defining_relation"],
        "I = ABD = ACE = BCDE"
    );
    assert_eq!(v["defining_relation"], "I = BCDE");
    let alias = |e: &str| {
        v["aliases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|a| a["effect"] == e)
            .unwrap()["aliases"]
            .clone()
    };
    assert_eq!(alias("A"), serde_json::json!([]));
    assert_eq!(alias("BC"), serde_json::json!(["DE"]));
    assert_eq!(v["block"].as_array().unwrap().len(), 18);
    let m = v["matrix"].as_array().unwrap();
    assert!(m[17].as_array().unwrap().iter().all(|x| x == 0));
    let o = fractional("--factors 5 --runs 8 --format csv");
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
    let o = fractional("--factors 4 --runs 8 --format csv");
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
