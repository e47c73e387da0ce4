//! End-to-end tests of studies whose `[design]` is not an orthogonal array (issue 18 item 7):
//! `ricochet run` on the shipped `designs/example-*.toml` studies and on data studies written
//! here, through the release binary, with the numbers checked against independent sources:
//! - Montgomery, *Design and Analysis of Experiments*, 5th ed. (2001), Example 11-1, fitted by
//!   statsmodels 0.15 OLS (`python3 scripts/statsmodels_design_study.py`, run on this machine;
//!   its printed values are pasted below) and the book's printed optimum;
//! - a CCD whose response is an exact quadratic in natural units (the fit must give back its
//!   coefficients; the stationary point derived by hand beside the test);
//! - a 2^(4-1) fraction with a known linear response plus one aliased interaction
//!   (statsmodels' F tests, printed by the same script);
//! - the shipped model studies: their fitted coefficients recomputed here from the design rows
//!   and responses in `results.json` by an independent least-squares solve (nalgebra SVD).

mod common;

use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `ricochet run STUDY --out OUT --quiet` and returns `results.json`.
fn run_study(study: &Path, out: &Path) -> Value {
    let o = common::run(&[
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}: {}", study.display(), stderr(&o));
    serde_json::from_str(&fs::read_to_string(out.join("results.json")).unwrap()).unwrap()
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs().max(1.0),
        "{what}: {got} against {want}"
    );
}

fn coefficient(r: &Value, term: &str) -> (f64, f64) {
    let c = r["design_model"]["coefficients"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["term"] == term)
        .unwrap_or_else(|| panic!("no coefficient {term}"));
    (num(&c["estimate"]), num(&c["std_error"]))
}

fn rank_f(r: &Value, factor: &str) -> f64 {
    num(&r["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["factor"] == factor)
        .unwrap()["f"])
}

#[test]
fn montgomery_example_11_1_as_a_data_study() {
    let tmp = tempfile::tempdir().unwrap();
    let r = run_study(
        &repo("designs/example-ccd-montgomery.toml"),
        &tmp.path().join("m"),
    );
    let m = &r["design_model"];
    assert_eq!(m["kind"], "ccd");
    // statsmodels OLS on the file's 13 runs coded x = (X - 85) / 5, (X - 175) / 5.
    let want = [
        ("(Intercept)", 79.9399546064002, 0.11908861952488153),
        ("time_min", 0.9950502525881344, 0.09415493095946749),
        ("temperature_f", 0.5152027956221398, 0.09415493095946743),
        ("time_min^2", -1.3764492825947503, 0.10098416879564495),
        ("temperature_f^2", -1.0013359983829129, 0.10098416879564495),
        (
            "time_min:temperature_f",
            0.2500000000000156,
            0.133145126731529,
        ),
    ];
    for (term, b, se) in want {
        let (gb, gse) = coefficient(&r, term);
        close(gb, b, 1e-9, term);
        close(gse, se, 1e-9, term);
    }
    // The book's coded fit: 79.94 + 0.995 x1 + 0.515 x2 - 1.376 x1^2 - 1.001 x2^2 + 0.250 x1 x2.
    close(coefficient(&r, "time_min^2").0, -1.376, 4e-4, "book");
    close(num(&m["r_squared"]), 0.9827306765050121, 1e-9, "R^2");
    assert_eq!(m["df_residual"], 7);
    let l = &m["lack_of_fit"];
    close(
        num(&l["ss_lack_of_fit"]),
        0.2843734936259406,
        1e-9,
        "SS lof",
    );
    close(num(&l["ss_pure_error"]), 0.212, 1e-9, "SS pe");
    assert_eq!(
        (l["df_lack_of_fit"].as_u64(), l["df_pure_error"].as_u64()),
        (Some(3), Some(4))
    );
    close(num(&l["f"]), 1.7885125385279546, 1e-9, "F lof");
    close(num(&l["p"]), 0.28856398823360424, 1e-7, "p lof");
    // Each factor's partial F (its linear, square and cross-product terms dropped together).
    close(rank_f(&r, "time_min"), 100.33308701292037, 1e-8, "F time");
    close(
        rank_f(&r, "temperature_f"),
        43.929793628364926,
        1e-8,
        "F temperature",
    );
    // Stationary point: statsmodels' coefficients solved by hand (x_s = -B^-1 b / 2), and the
    // book's printed maximum 80.21 at 86.95 min, 176.53 F.
    let s = &m["stationary"];
    assert_eq!(s["nature"], "maximum");
    assert_eq!(s["inside"], true);
    close(
        num(&s["natural"][0]["value"]),
        86.94615216481719,
        1e-9,
        "time",
    );
    close(
        num(&s["natural"][1]["value"]),
        176.5292329569,
        1e-9,
        "temperature",
    );
    close(num(&s["response"]), 80.21239303617307, 1e-9, "optimum");
    assert!((num(&s["natural"][0]["value"]) - 86.95).abs() < 0.005);
    assert!((num(&s["natural"][1]["value"]) - 176.53).abs() < 0.005);
    assert!((num(&s["response"]) - 80.21).abs() < 0.005);
    let h = r["headline"].as_str().unwrap();
    assert!(h.contains("maximum of yield_pct = 80.21 %"), "{h}");
    assert!(h.contains("lack of fit p = 0.2886"), "{h}");
    // The ANOVA splits the residual into lack of fit and pure error.
    let rows: Vec<&str> = r["anova"][0]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["source"].as_str().unwrap())
        .collect();
    assert!(
        rows.ends_with(&["Error", "Lack of fit", "Pure error", "Total"]),
        "{rows:?}"
    );
    // The centre runs are one run of the study with five rows.
    let design = r["design"]["rows"].as_array().unwrap();
    assert_eq!(design.len(), 9);
    assert_eq!(design[8]["responses"].as_array().unwrap().len(), 5);
    let md = fs::read_to_string(tmp.path().join("m/report.md")).unwrap();
    assert!(md.contains("Stationary point: a maximum"), "{md}");
}

/// y = 50 + 2 X1 + 0.4 X2 - 0.05 X1^2 - 0.001 X2^2 - 0.002 X1 X2.
fn known_quadratic(x1: f64, x2: f64) -> f64 {
    50.0 + 2.0 * x1 + 0.4 * x2 - 0.05 * x1 * x1 - 0.001 * x2 * x2 - 0.002 * x1 * x2
}

#[test]
fn a_ccd_gives_back_a_known_quadratic_and_its_maximum() {
    // Rotatable CCD, x1 on 10-20, x2 on 100-200: the axial runs at 15 -+ 5 sqrt(2) = 7.93 /
    // 22.07 and 150 -+ 50 sqrt(2) = 79.29 / 220.71 (two decimals more than the levels as
    // written), so the data file carries those values and y at them, exactly.
    let tmp = tempfile::tempdir().unwrap();
    let pts = [
        (10.0, 100.0),
        (20.0, 100.0),
        (10.0, 200.0),
        (20.0, 200.0),
        (7.93, 150.0),
        (22.07, 150.0),
        (15.0, 79.29),
        (15.0, 220.71),
        (15.0, 150.0),
    ];
    let mut csv = String::from("x1,x2,y\n");
    for (a, b) in pts {
        csv.push_str(&format!("{a},{b},{}\n", known_quadratic(a, b)));
    }
    common::write(tmp.path(), "quad.csv", &csv);
    let study = common::write(
        tmp.path(),
        "quad.toml",
        "[study]\ntitle = \"known quadratic\"\n[design]\nkind = \"ccd\"\ncenter = 1\n\
         [[factor]]\nname = \"x1\"\nlevels = [10, 20]\n[[factor]]\nname = \"x2\"\nlevels = [100, 200]\n\
         [response]\nsource = \"column\"\ndata = \"quad.csv\"\ncolumn = \"y\"\n",
    );
    let r = run_study(&study, &tmp.path().join("out"));
    let m = &r["design_model"];
    let nat: Vec<f64> = m["natural_coefficients"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| num(&c["value"]))
        .collect();
    // Order: intercept, x1, x2, x1^2, x2^2, x1 x2.
    for (got, want) in nat.iter().zip([50.0, 2.0, 0.4, -0.05, -0.001, -0.002]) {
        close(*got, want, 1e-7, "natural coefficient");
    }
    // By hand: dy/dX1 = 2 - 0.1 X1 - 0.002 X2 = 0 and dy/dX2 = 0.4 - 0.002 X2 - 0.002 X1 = 0
    // give X2 = 200 - X1 and 1.6 = 0.098 X1: X1 = 16.3265306..., X2 = 183.6734694...; the
    // Hessian [[-0.1, -0.002], [-0.002, -0.002]] has det 1.96e-4 > 0 and trace < 0: a maximum,
    // at coded (0.265, 0.673), inside the region.
    let x1 = 1.6 / 0.098;
    let x2 = 200.0 - x1;
    let s = &m["stationary"];
    assert_eq!(s["nature"], "maximum");
    assert_eq!(s["inside"], true);
    close(num(&s["natural"][0]["value"]), x1, 1e-7, "X1");
    close(num(&s["natural"][1]["value"]), x2, 1e-7, "X2");
    close(num(&s["response"]), known_quadratic(x1, x2), 1e-9, "y max");
    // An exact fit: nothing left over.
    close(num(&m["r_squared"]), 1.0, 1e-9, "R^2");
}

#[test]
fn a_box_behnken_design_gives_back_a_known_quadratic() {
    // BBD for three factors: the 12 edge midpoints (each pair at -+1, the third at 0) and 3
    // centre runs (Box & Behnken 1960); a on 0-10, b on 20-40, c on 1-3, so every run sits at
    // a written level or its midpoint. y is an exact quadratic in natural units, the centre
    // rows one run with three equal replicates (no pure error, so no lack-of-fit test).
    let want = [
        2.0, 0.3, 0.1, -0.5, -0.02, -0.001, 0.25, 0.004, -0.01, 0.002,
    ];
    let y = |a: f64, b: f64, c: f64| {
        want[0]
            + want[1] * a
            + want[2] * b
            + want[3] * c
            + want[4] * a * a
            + want[5] * b * b
            + want[6] * c * c
            + want[7] * a * b
            + want[8] * a * c
            + want[9] * b * c
    };
    let nat = |i: usize, v: i32| {
        [[0.0, 5.0, 10.0], [20.0, 30.0, 40.0], [1.0, 2.0, 3.0]][i][(v + 1) as usize]
    };
    let mut csv = String::from("a,b,c,y\n");
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        for (u, v) in [(-1, -1), (1, -1), (-1, 1), (1, 1)] {
            let mut x = [0; 3];
            x[i] = u;
            x[j] = v;
            let (a, b, c) = (nat(0, x[0]), nat(1, x[1]), nat(2, x[2]));
            csv.push_str(&format!("{a},{b},{c},{}\n", y(a, b, c)));
        }
    }
    for _ in 0..3 {
        csv.push_str(&format!("5,30,2,{}\n", y(5.0, 30.0, 2.0)));
    }
    let tmp = tempfile::tempdir().unwrap();
    common::write(tmp.path(), "bbd.csv", &csv);
    let study = common::write(
        tmp.path(),
        "bbd.toml",
        "[study]\ntitle = \"bbd\"\n[design]\nkind = \"bbd\"\n\
         [[factor]]\nname = \"a\"\nlevels = [0, 10]\n[[factor]]\nname = \"b\"\nlevels = [20, 40]\n\
         [[factor]]\nname = \"c\"\nlevels = [1, 3]\n\
         [response]\nsource = \"column\"\ndata = \"bbd.csv\"\ncolumn = \"y\"\n",
    );
    let r = run_study(&study, &tmp.path().join("out"));
    assert_eq!(r["design"]["rows"].as_array().unwrap().len(), 13);
    let m = &r["design_model"];
    assert!(m["lack_of_fit"].is_null());
    let got: Vec<f64> = m["natural_coefficients"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| num(&c["value"]))
        .collect();
    assert_eq!(got.len(), 10);
    for (g, w) in got.iter().zip(want) {
        close(*g, w, 1e-8, "natural coefficient");
    }
}

#[test]
fn a_fraction_fits_main_effects_and_reports_its_aliases() {
    // 2^(4-1) with D = ABC in Yates order; y = 10 + 3 A - 2 B + 0.5 C + D + 0.25 A B in coded
    // units. AB is aliased with CD, so it falls into the 3-df residual (SS = 8 x 0.25^2 = 0.5);
    // statsmodels: F(A) = 432, F(B) = 192, F(C) = 12, F(D) = 48 on 1 and 3 df.
    let tmp = tempfile::tempdir().unwrap();
    let mut csv = String::from("charge_g,nose,yaw_deg,cure_days,y\n");
    for c in [-1.0, 1.0] {
        for b in [-1.0, 1.0] {
            for a in [-1.0, 1.0] {
                let d: f64 = a * b * c;
                let y = 10.0 + 3.0 * a - 2.0 * b + 0.5 * c + d + 0.25 * a * b;
                let charge = if a < 0.0 { 60 } else { 90 };
                let nose = if b < 0.0 { "flat" } else { "ogive" };
                let yaw = if c < 0.0 { 0 } else { 4 };
                let cure = if d < 0.0 { 28 } else { 56 };
                csv.push_str(&format!("{charge},{nose},{yaw},{cure},{y}\n"));
            }
        }
    }
    common::write(tmp.path(), "frac.csv", &csv);
    let study = common::write(
        tmp.path(),
        "frac.toml",
        "[study]\ntitle = \"fraction\"\n[design]\nkind = \"fractional\"\ngenerators = [\"D = ABC\"]\nresolution = 4\n\
         [[factor]]\nname = \"charge_g\"\nlevels = [60, 90]\n[[factor]]\nname = \"nose\"\nlevels = [\"flat\", \"ogive\"]\n\
         [[factor]]\nname = \"yaw_deg\"\nlevels = [0, 4]\n[[factor]]\nname = \"cure_days\"\nlevels = [28, 56]\n\
         [response]\nsource = \"column\"\ndata = \"frac.csv\"\ncolumn = \"y\"\n",
    );
    let r = run_study(&study, &tmp.path().join("out"));
    for (f, want) in [
        ("charge_g", 432.0),
        ("nose", 192.0),
        ("yaw_deg", 12.0),
        ("cure_days", 48.0),
    ] {
        close(rank_f(&r, f), want, 1e-9, f);
    }
    let m = &r["design_model"];
    assert_eq!(m["df_residual"], 3);
    close(coefficient(&r, "charge_g").0, 3.0, 1e-12, "A");
    close(coefficient(&r, "yaw_deg").0, 0.5, 1e-12, "C");
    // A two-level text factor is coded -1/+1 too (flat, ogive): its coefficient is B's.
    close(coefficient(&r, "nose").0, -2.0, 1e-12, "B");
    let props = m["properties"].as_array().unwrap();
    assert!(
        props
            .iter()
            .any(|p| p[0] == "defining relation" && p[1] == "I = ABCD"),
        "{props:?}"
    );
    let ab = m["aliases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a["effect"] == "charge_g:nose")
        .unwrap();
    assert_eq!(ab["aliases"][0], "yaw_deg:cure_days");
    assert!(m["model"]
        .as_str()
        .unwrap()
        .starts_with("main effects only"));
    // The ranking's order and the headline from it: A, B, D significant at 5 %, C (p = 0.0405)
    // as well.
    let h = r["headline"].as_str().unwrap();
    assert!(h.starts_with("charge_g (F = 432"), "{h}");
    // A requested interaction that is not clear is refused, naming it and its alias.
    let bad = common::write(
        tmp.path(),
        "bad.toml",
        &fs::read_to_string(&study).unwrap().replace(
            "resolution = 4\n",
            "resolution = 4\ninteractions = [[\"charge_g\", \"nose\"]]\n",
        ),
    );
    let o = common::run(&[
        "run",
        bad.to_str().unwrap(),
        "--out",
        tmp.path().join("bad").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("design.interactions") && e.contains("yaw_deg:cure_days"),
        "{e}"
    );
}

/// Least squares by SVD on the model matrix built here from the design rows of `results.json`
/// (`levels` 1-based) and the factors' level labels, numeric factors coded by `coding`.
fn refit(r: &Value, columns: &dyn Fn(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let factors = r["factors"].as_array().unwrap();
    let mut rows = Vec::new();
    let mut y = Vec::new();
    for d in r["design"]["rows"].as_array().unwrap() {
        let x: Vec<f64> = d["levels"]
            .as_array()
            .unwrap()
            .iter()
            .zip(factors)
            .map(|(l, f)| {
                let label = f["levels"][l.as_u64().unwrap() as usize - 1]
                    .as_str()
                    .unwrap();
                label.parse::<f64>().unwrap()
            })
            .collect();
        for v in d["responses"].as_array().unwrap() {
            rows.push(columns(&x));
            y.push(num(v));
        }
    }
    let p = rows[0].len();
    let a = nalgebra::DMatrix::from_fn(rows.len(), p, |i, j| rows[i][j]);
    let b = nalgebra::DVector::from_vec(y);
    let sol = a.svd(true, true).solve(&b, 1e-12).unwrap();
    sol.iter().copied().collect()
}

#[test]
fn the_shipped_ccd_study_fits_the_quadratic_of_its_responses() {
    let tmp = tempfile::tempdir().unwrap();
    let r = run_study(
        &repo("designs/example-ccd-velocity.toml"),
        &tmp.path().join("c"),
    );
    // 13 runs with 5 centre runs: 9 distinct points, each computed once by the model.
    assert_eq!(r["design"]["rows"].as_array().unwrap().len(), 9);
    assert!(r["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("one value per point")));
    let labels: Vec<String> = r["factors"][0]["levels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    assert_eq!(labels, ["758.58", "800", "900", "1000", "1041.42"]);
    let b = refit(&r, &|x| {
        let (u, v) = ((x[0] - 900.0) / 100.0, (x[1] - 10.0) / 2.0);
        vec![1.0, u, v, u * u, v * v, u * v]
    });
    for (term, want) in [
        "(Intercept)",
        "velocity_m_s",
        "diameter_mm",
        "velocity_m_s^2",
        "diameter_mm^2",
        "velocity_m_s:diameter_mm",
    ]
    .iter()
    .zip(b)
    {
        close(coefficient(&r, term).0, want, 1e-8, term);
    }
    assert!(r["design_model"]["stationary"]["nature"].is_string());
}

#[test]
fn the_shipped_screening_studies_run_and_fit_main_effects() {
    let tmp = tempfile::tempdir().unwrap();
    let fr = run_study(
        &repo("designs/example-fraction.toml"),
        &tmp.path().join("f"),
    );
    assert_eq!(fr["design"]["rows"].as_array().unwrap().len(), 8);
    assert_eq!(fr["design_model"]["df_residual"], 3);
    let dsd = run_study(&repo("designs/example-dsd.toml"), &tmp.path().join("d"));
    assert_eq!(dsd["design"]["rows"].as_array().unwrap().len(), 9);
    let b = refit(&dsd, &|x| {
        vec![1.0, (x[0] - 900.0) / 100.0, (x[1] - 10.0) / 2.0]
    });
    close(coefficient(&dsd, "velocity_m_s").0, b[1], 1e-8, "velocity");
    close(coefficient(&dsd, "diameter_mm").0, b[2], 1e-8, "diameter");
    let opt = run_study(&repo("designs/example-optimal.toml"), &tmp.path().join("o"));
    let rows = opt["design"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 12);
    // The exclusion holds: no aluminium run above 900 m/s.
    let f = opt["factors"].as_array().unwrap();
    for d in rows {
        let lv = d["levels"].as_array().unwrap();
        let mat = f[1]["levels"][lv[1].as_u64().unwrap() as usize - 1]
            .as_str()
            .unwrap();
        let v: f64 = f[2]["levels"][lv[2].as_u64().unwrap() as usize - 1]
            .as_str()
            .unwrap()
            .parse()
            .unwrap();
        assert!(!(mat == "aluminium" && v > 900.0), "{d}");
    }
    assert_eq!(opt["design_model"]["kind"], "optimal");
    assert!(opt["anova"][0]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .any(|r| r["source"] == "material:velocity_m_s"));
}

fn study_with_design(dir: &Path, design: &str) -> PathBuf {
    common::write(
        dir,
        "s.toml",
        &format!(
            "[study]\ntitle = \"t\"\n[design]\n{design}\n[[factor]]\nname = \"velocity_m_s\"\nlevels = [800, 1000]\nmodel = \"velocity_m_s\"\n\
             [[factor]]\nname = \"nose\"\nlevels = [\"flat\", \"ogive\"]\nmodel = \"nose\"\n[response]\nsource = \"model-critical-angle\"\n"
        ),
    )
}

#[test]
fn bad_design_keys_exit_2_naming_file_line_and_key() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let cases = [
        ("kind = \"ccd\"\nalhpa = 1.5", "line 5", "alhpa"),
        ("kind = \"ccd\"\nruns = 8", "line 5", "design.runs"),
        ("kind = \"ccd\"\nalpha = \"sideways\"", "line 5", "sideways"),
        ("kind = \"ccd\"", "", "factor 'nose'"),
        (
            "kind = \"fractional\"\nruns = 4\ncenter = 2",
            "line 6",
            "centre runs need every factor numeric",
        ),
        ("kind = \"fractional\"\nruns = 6", "line 5", "power of 2"),
        ("kind = \"hexagonal\"", "line 4", "hexagonal"),
        ("interactions = []", "", "needs `array"),
        (
            "kind = \"optimal\"\nruns = 4\nexclude = [\"nose >> 3\"]",
            "line 6",
            "design.exclude",
        ),
    ];
    for (design, line, needle) in cases {
        let s = study_with_design(tmp.path(), design);
        let o = common::run(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap()]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{design}: {e}");
        assert!(
            e.contains("s.toml") && e.contains(line) && e.contains(needle),
            "{design}: {e}"
        );
        assert!(!out.exists(), "{design}: no report folder");
    }
}

#[test]
fn plan_sheet_lists_every_run_of_a_ccd_at_its_natural_values() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sheet");
    let o = common::run(&[
        "plan",
        "sheet",
        "--study",
        repo("designs/example-ccd-velocity.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = fs::read_to_string(out.join("run_sheet.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().filter(|l| !l.starts_with('#')).collect();
    // Header + 13 runs: 4 cube, 4 axial, 5 centre.
    assert_eq!(lines.len(), 14, "{csv}");
    assert!(csv.contains("1041.42") && csv.contains("12.83"), "{csv}");
    assert_eq!(
        lines
            .iter()
            .filter(|l| l.contains(",900,") || l.ends_with(",900"))
            .count(),
        7,
        "{csv}"
    );
}
