//! End-to-end tests of `anova`, `range`, `regress`, `audit` and `selftest` on real files.
//! Expected numbers: exact rationals from issue 3 (Table 6 and Table 7 of Xue, Shen & Wang
//! 2016), with the hand derivation beside each.

mod common;

use common::{refused, run, run_on, run_split, write};
use serde_json::Value;
use std::path::Path;
use std::process::Output;

/// Table 6 of the paper (L9, nose/material/velocity in columns 1-3, results as printed).
const TABLE6: &str = "# Xue, Shen & Wang (2016), Table 6\n\
run,nose,material,velocity_m_s,eta_deg\n\
1,conical,aluminium,800,51\n\
2,conical,35CrMnSi,900,57\n\
3,conical,tungsten,1000,63\n\
4,hemispherical,aluminium,900,53\n\
5,hemispherical,35CrMnSi,1000,59\n\
6,hemispherical,tungsten,800,67\n\
7,ogive,aluminium,1000,65\n\
8,ogive,35CrMnSi,800,68\n\
9,ogive,tungsten,900,69\n";

fn json(out: &Output) -> Value {
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn row<'a>(v: &'a Value, source: &str) -> &'a Value {
    v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["source"] == source)
        .unwrap_or_else(|| panic!("no row {source}"))
}

fn close(a: &Value, b: f64) -> bool {
    let a = a.as_f64().unwrap();
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn anova_table6_column4_as_error() {
    let d = tempfile::tempdir().unwrap();
    let f = write(d.path(), "t6.csv", TABLE6);
    let v = json(&run_split(
        &["anova", f.to_str().unwrap()],
        "--response eta_deg --factors nose,material,velocity_m_s --format json",
    ));
    // SS(nose) = 518/3, SS(material) = 150, SS(velocity) = 38/3, SS(error) = 50/3 on 2 df.
    assert!(close(&row(&v, "nose")["ss"], 518.0 / 3.0));
    assert!(close(&row(&v, "material")["ss"], 150.0));
    assert!(close(&row(&v, "velocity_m_s")["ss"], 38.0 / 3.0));
    assert!(close(&row(&v, "Error")["ss"], 50.0 / 3.0));
    assert_eq!(row(&v, "Error")["df"], 2);
    // F(nose) = (518/3/2)/(50/3/2) = 10.36; p from issue 3.
    assert!(close(&row(&v, "nose")["f"], 10.36));
    assert!((row(&v, "nose")["p"].as_f64().unwrap() - 0.0880281690140845).abs() < 1e-12);
    assert!(row(&v, "Error")["f"].is_null() && row(&v, "Total")["p"].is_null());
    // SST = 518/3 + 150 + 38/3 + 50/3 = 352; R^2 = 1 - (50/3)/352.
    assert!(close(&row(&v, "Total")["ss"], 352.0));
    assert!(close(&v["r_squared"], 1.0 - 50.0 / 3.0 / 352.0));
    assert_eq!(v["pooled"].as_array().unwrap().len(), 0);
}

#[test]
fn anova_table6_velocity_pooled() {
    let d = tempfile::tempdir().unwrap();
    let f = write(d.path(), "t6.csv", TABLE6);
    let v = json(&run_split(
        &["anova", f.to_str().unwrap()],
        "--response eta_deg --factors nose,material,velocity_m_s --pool velocity_m_s --format json",
    ));
    // Error = (50 + 38)/3 on 4 df: MSe = 22/3; F(nose) = (259/3)/(22/3) = 259/22.
    assert!(close(&row(&v, "nose")["f"], 259.0 / 22.0));
    assert!((row(&v, "nose")["p"].as_f64().unwrap() - 0.0210872572405755).abs() < 1e-12);
    assert_eq!(v["pooled"][0], "velocity_m_s");
    assert_eq!(row(&v, "Error")["df"], 4);
    // Residual SD = sqrt(22/3).
    assert!(close(&v["residual_sd"], (22.0f64 / 3.0).sqrt()));
}

#[test]
fn anova_pool_auto_reports_its_reason_in_the_table() {
    let out = run_on(
        "t6.csv",
        TABLE6,
        "anova",
        "--response eta_deg --factors nose,material,velocity_m_s --pool-auto",
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("pooled velocity_m_s"), "{text}");
    assert!(text.contains("below the error mean square"), "{text}");
}

#[test]
fn range_table6_sums_follow_from_the_results() {
    let v = json(&run_on(
        "t6.csv",
        TABLE6,
        "range",
        "--response eta_deg --factors nose,material,velocity_m_s --format json",
    ));
    let fs = v["factors"].as_array().unwrap();
    // Level sums from the nine results: nose 51+57+63, 53+59+67, 65+68+69; material
    // 51+53+65, 57+59+68, 63+67+69; velocity (800: runs 1,6,8) 186, (900: 2,4,9) 179, (1000) 187.
    let sums = |i: usize| -> Vec<f64> {
        fs[i]["sums"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    assert_eq!(sums(0), vec![171.0, 179.0, 202.0]);
    assert_eq!(sums(1), vec![169.0, 184.0, 199.0]);
    assert_eq!(sums(2), vec![186.0, 179.0, 187.0]);
    assert_eq!(fs[2]["levels"][0], "800");
    assert_eq!(fs[0]["rank"], 1);
    assert_eq!(fs[0]["best_level"], "ogive");
    assert!(close(&fs[1]["range_means"], 10.0));
}

#[test]
fn regress_table7_quadratic_and_prediction_interval() {
    let v = json(&run_on(
        "t7.csv",
        "v_m_s,eta_deg\n652,40\n743,45\n858,50\n922,55\n1022,66\n",
        "regress",
        "--y eta_deg --x v_m_s --degree 2 --predict 800 --inverse 60 --format json",
    ));
    // Exact rational values from issue 3.
    let c = v["coefficients"].as_array().unwrap();
    let rel = |x: &Value, e: f64| ((x.as_f64().unwrap() - e) / e).abs() < 1e-13;
    assert!(rel(&c[0]["estimate"], 76.20457826898486));
    assert!(rel(&c[1]["estimate"], -0.13257775269800512));
    assert!(rel(&c[2]["estimate"], 1.195730841555657e-4));
    assert!(rel(&v["r_squared"], 0.9930179165835569));
    assert_eq!(v["df_residual"], 2);
    let pi = &v["predictions"][0]["pi"];
    // Issue 3 quotes [40.531582135034526, 52.80671780527544]. Recomputed here by hand with exact
    // rationals (sympy: fit and its variance at 800 m/s) and the 2-df t quantile in closed form
    // (2p - 1)/sqrt(2p(1 - p)) at 30 digits (mpmath): [40.53158213501398621,
    // 52.80671780527165187]. The figures differ from that in the 13th digit, so they are
    // checked to 1e-11 and the 30-digit values to 1e-14.
    let near = |x: &Value, e: f64, tol: f64| ((x.as_f64().unwrap() - e) / e).abs() < tol;
    assert!(near(&pi[0], 40.531582135034526, 1e-11) && near(&pi[1], 52.80671780527544, 1e-11));
    assert!(near(&pi[0], 40.531_582_135_013_986, 1e-14), "{pi}");
    assert!(near(&pi[1], 52.806_717_805_271_65, 1e-14), "{pi}");
    // The inverse x puts the fit back at 60 deg: check against the printed coefficients.
    let x = v["inverse"][0]["x"].as_f64().unwrap();
    let fit = 76.20457826898486 - 0.13257775269800512 * x + 1.195730841555657e-4 * x * x;
    assert!((fit - 60.0).abs() < 1e-8, "{x} gives {fit}");
}

#[test]
fn non_numeric_response_names_file_line_and_column() {
    let e = refused(&run_on(
        "bad.csv",
        &TABLE6.replace(
            "4,hemispherical,aluminium,900,53",
            "4,hemispherical,aluminium,900,5x3",
        ),
        "anova",
        "--response eta_deg --factors nose,material",
    ));
    // Line 6: comment line 1, header line 2, run 4 on line 6.
    assert!(
        e.contains("bad.csv")
            && e.contains("line 6")
            && e.contains("'eta_deg'")
            && e.contains("5x3"),
        "{e}"
    );
}

#[test]
fn missing_response_column_is_named() {
    let e = refused(&run_on(
        "t6.csv",
        TABLE6,
        "range",
        "--response angle --factors nose",
    ));
    assert!(
        e.contains("t6.csv") && e.contains("no column 'angle'"),
        "{e}"
    );
}

#[test]
fn level_outside_the_design_names_line_and_column() {
    let e = refused(&run_on(
        "t6.csv",
        TABLE6,
        "anova",
        "--response eta_deg --factors nose,material --levels nose=conical,ogive,flat",
    ));
    // The first hemispherical run is run 4, on line 6.
    assert!(
        e.contains("line 6") && e.contains("column 'nose'") && e.contains("hemispherical"),
        "{e}"
    );
}

#[test]
fn empty_group_is_named() {
    let e = refused(&run_on(
        "t6.csv",
        TABLE6,
        "range",
        "--response eta_deg --factors nose --levels nose=conical,hemispherical,ogive,flat",
    ));
    assert!(
        e.contains("column 'nose'") && e.contains("'flat'") && e.contains("empty group"),
        "{e}"
    );
}

#[test]
fn empty_factor_cell_names_its_line() {
    let e = refused(&run_on(
        "t6.csv",
        &TABLE6.replace("7,ogive,", "7,,"),
        "anova",
        "--response eta_deg --factors nose,material",
    ));
    assert!(
        e.contains("line 9") && e.contains("column 'nose' is empty"),
        "{e}"
    );
}

#[test]
fn nominal_sn_without_replicates_is_a_clear_error() {
    let out = run_on(
        "t6.csv",
        TABLE6,
        "range",
        "--response eta_deg --factors nose,material --sn nominal1",
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("replicates"), "{}", stderr(&out));
}

#[test]
fn collinear_predictors_are_rank_deficient_not_fitted() {
    let d = tempfile::tempdir().unwrap();
    let f = write(d.path(), "c.csv", "a,b,y\n1,2,1\n2,4,3\n3,6,2\n4,8,5\n");
    let out = run(&["regress", f.to_str().unwrap(), "--y", "y", "--x", "a,b"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("rank deficient: term 'b'"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn audit_lists_the_papers_wrong_sums() {
    let d = tempfile::tempdir().unwrap();
    let f = write(d.path(), "t6.csv", TABLE6);
    // Figures as printed in the paper's Table 6 (Sum I..III, Average II, Range R).
    let p = write(
        d.path(),
        "published.csv",
        "factor,level,statistic,value\n\
         nose,I,sum,171\nnose,II,sum,179\nnose,III,sum,202\n\
         material,I,sum,172\nmaterial,II,sum,181\nmaterial,III,sum,199\n\
         velocity_m_s,I,sum,179\nvelocity_m_s,II,sum,183\nvelocity_m_s,III,sum,190\n\
         nose,II,mean,59.6\nnose,,range,10.3\n",
    );
    let out = run_split(
        &[
            "audit",
            f.to_str().unwrap(),
            "--response",
            "eta_deg",
            "--factors",
            "nose,material,velocity_m_s",
            "--published",
            p.to_str().unwrap(),
        ],
        "--format json",
    );
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    // Wrong: material 172, 181 (169, 184); velocity 179, 183, 190 (186, 179, 187); nose mean
    // 59.6 (179/3 = 59.67). Right: nose sums, material III = 199, range 10.3 (31/3).
    assert_eq!(v["not_following"], 6);
    let bad: Vec<String> = v["findings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|x| x["follows"] == false)
        .map(|x| x["published"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(bad, vec!["172", "181", "179", "183", "190", "59.6"]);
}

#[test]
fn selftest_strd_passes_on_the_reference_sets_and_fails_on_a_bad_certificate() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/strd");
    let out = run(&["selftest", "strd", dir.to_str().unwrap(), "--summary"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("SmLs09") && text.contains("Filip") && !text.contains("FAIL"));
    // A copy of Norris with a certified slope changed in its 5th digit must fail (exit 3).
    let d = tempfile::tempdir().unwrap();
    let norris = std::fs::read_to_string(dir.join("Norris.dat")).unwrap();
    assert!(norris.contains("1.00211681802045"));
    write(
        d.path(),
        "Norris.dat",
        &norris.replace("1.00211681802045", "1.00221681802045"),
    );
    let out = run(&["selftest", "strd", d.path().to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(3));
}

// ---------------------------------------------------------------------------------------------
// Issue 13: references from statsmodels 0.15 / scipy 1.17 (scripts/statsmodels_anova.py, run on
// this machine), on the files in tests/data named in each test.

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
        .to_str()
        .unwrap()
        .to_string()
}

/// Relative agreement to `digits` significant digits.
fn agree(a: &Value, b: f64, digits: i32) -> bool {
    let a = a.as_f64().unwrap_or(f64::NAN);
    (a - b).abs() <= 10f64.powi(-digits) * b.abs().max(1e-300)
}

fn anova_json(file: &str, extra: &[&str]) -> Value {
    let f = data(file);
    let mut args = vec!["anova", f.as_str(), "--format", "json"];
    args.extend_from_slice(extra);
    json(&run(&args))
}

#[test]
fn type_i_ii_iii_match_statsmodels_on_unbalanced_data() {
    // anova_lm(ols("y ~ C(a, Sum) * C(b, Sum)"), typ=1/2/3).
    let base = [
        "--response",
        "y",
        "--factors",
        "a,b",
        "--interaction",
        "a:b",
    ];
    let cases: [(&str, [f64; 3]); 3] = [
        (
            "I",
            [8.375177566195458, 6.108862356210517, 0.5002366794799464],
        ),
        (
            "II",
            [10.679840722353255, 6.108862356210371, 0.5002366794799551],
        ),
        (
            "III",
            [10.409545820231715, 6.367219434678322, 0.5002366794799551],
        ),
    ];
    for (t, ss) in cases {
        let mut args = base.to_vec();
        args.extend(["--ss-type", t]);
        let v = anova_json("anova_unbalanced.csv", &args);
        for (src, want) in ["a", "b", "a:b"].iter().zip(ss) {
            assert!(
                agree(&row(&v, src)["ss"], want, 10),
                "type {t} {src}: {}",
                row(&v, src)["ss"]
            );
        }
        assert!(agree(&row(&v, "Error")["ss"], 9.147193459166662, 11));
        let notes = v["notes"].to_string();
        assert!(
            notes.contains("'a' and 'b'") && notes.contains("depend on the order"),
            "{notes}"
        );
    }
    // The old spellings stay.
    let mut args = base.to_vec();
    args.extend(["--ss-type", "partial"]);
    let v = anova_json("anova_unbalanced.csv", &args);
    assert!(agree(&row(&v, "a")["ss"], 10.409545820231715, 10));
}

#[test]
fn least_squares_means_match_statsmodels() {
    // Equal-weight averages of the OLS predictions over the other factor's levels, standard
    // errors from the parameter covariance (the reference grid of emmeans).
    let v = anova_json(
        "anova_unbalanced.csv",
        &[
            "--response",
            "y",
            "--factors",
            "a,b",
            "--interaction",
            "a:b",
        ],
    );
    let ls = v["lsmeans"].as_array().unwrap();
    let want = [
        (
            "a",
            "a1",
            12.628849999999998,
            0.3828702636255477,
            11.801709082971719,
        ),
        (
            "a",
            "a3",
            12.203725000000004,
            0.35090639288235415,
            11.445637827464548,
        ),
        (
            "a",
            "a2",
            13.945220833333327,
            0.3203322449240593,
            13.253185091745028,
        ),
        (
            "b",
            "b1",
            12.314075000000006,
            0.2910261770580521,
            11.6853511688736,
        ),
        (
            "b",
            "b2",
            13.53778888888888,
            0.2842308545868878,
            12.923745459439735,
        ),
    ];
    for (i, (f, l, m, se, low)) in want.iter().enumerate() {
        assert_eq!(ls[i]["factor"], *f);
        assert_eq!(ls[i]["level"], *l);
        assert!(agree(&ls[i]["mean"], *m, 12), "{}", ls[i]);
        assert!(agree(&ls[i]["std_error"], *se, 11), "{}", ls[i]);
        assert!(agree(&ls[i]["low"], *low, 11), "{}", ls[i]);
    }
    // Interaction cells follow the factor levels; effect sizes on every effect row.
    assert!(ls
        .iter()
        .any(|m| m["factor"] == "a:b" && m["level"] == "a3:b2"));
    assert!(row(&v, "a")["partial_eta_sq"].is_number() && row(&v, "a")["omega_sq"].is_number());
}

#[test]
fn missing_run_optimum_is_the_least_squares_prediction() {
    // Table 6 without run 9: type I SS of nose listed first 110.708..., last 142.916...;
    // statsmodels' get_prediction at nose=3, material=3, velocity=3 (the best combination of
    // the additive fit): 76.6667, CI 43.18-110.15, PI 34.31-119.02.
    let f = [
        "--response",
        "y",
        "--factors",
        "nose,material,velocity",
        "--optimum",
    ];
    let v = anova_json("l9_missing_run.csv", &f);
    assert!(agree(&row(&v, "nose")["ss"], 110.70833333333391, 11));
    let o = &v["optimum"];
    assert_eq!(
        o["levels"],
        serde_json::json!([["nose", "3"], ["material", "3"], ["velocity", "3"]])
    );
    assert!(agree(&o["predicted"], 76.66666666666669, 12));
    assert!(
        agree(&o["ci"][0], 43.182877181057606, 11) && agree(&o["ci"][1], 110.15045615227577, 11)
    );
    assert!(
        agree(&o["pi"][0], 34.312650879417696, 11) && agree(&o["pi"][1], 119.02068245391567, 11)
    );
    let notes = v["notes"].to_string();
    assert!(
        notes.contains("no observation at nose=3, material=3"),
        "{notes}"
    );
    let last = anova_json(
        "l9_missing_run.csv",
        &["--response", "y", "--factors", "material,velocity,nose"],
    );
    assert!(agree(&row(&last, "nose")["ss"], 142.91666666666723, 11));
}

#[test]
fn tukey_and_bonferroni_match_scipy() {
    // Tukey-Kramer with scipy.stats.studentized_range (pairwise_tukeyhsd gives the same
    // intervals); Bonferroni with scipy.stats.t. Levels in file order: ogive, cone, hemi, flat.
    let base = [
        "--response",
        "angle_deg",
        "--factors",
        "nose",
        "--compare",
        "nose",
    ];
    let v = anova_json("oneway_tukey.csv", &base);
    let c = v["comparisons"].as_array().unwrap();
    let want = [
        (
            "ogive",
            "cone",
            2.707000000000015,
            0.0807364414437366,
            5.333263558556293,
            0.04241884431206444,
        ),
        (
            "ogive",
            "hemi",
            -1.2158333333333289,
            -3.3934160394120148,
            0.961749372745357,
            0.3980710560407277,
        ),
        (
            "ogive",
            "flat",
            -4.0844999999999985,
            -6.496877118198318,
            -1.6721228818016787,
            0.0011408006741414622,
        ),
        (
            "cone",
            "hemi",
            -3.922833333333344,
            -6.465702089593317,
            -1.3799645770733706,
            0.0025611717314873994,
        ),
        (
            "cone",
            "flat",
            -6.791500000000013,
            -9.538112173233976,
            -4.0448878267660495,
            2.4754743806587598e-05,
        ),
        (
            "hemi",
            "flat",
            -2.8686666666666696,
            -5.189977630964492,
            -0.5473557023688471,
            0.013837387376584243,
        ),
    ];
    assert_eq!(c.len(), 6);
    for (i, (a, b, d, lo, hi, p)) in want.iter().enumerate() {
        assert_eq!(
            (c[i]["level_a"].as_str(), c[i]["level_b"].as_str()),
            (Some(*a), Some(*b))
        );
        assert!(agree(&c[i]["difference"], *d, 12), "{}", c[i]);
        assert!(
            agree(&c[i]["low"], *lo, 9) && agree(&c[i]["high"], *hi, 9),
            "{}",
            c[i]
        );
        assert!(agree(&c[i]["p_adjusted"], *p, 8), "{}", c[i]);
    }
    let mut args = base.to_vec();
    args.extend(["--method", "bonferroni"]);
    let v = anova_json("oneway_tukey.csv", &args);
    let c0 = &v["comparisons"][0];
    assert!(
        agree(&c0["low"], -0.06583245993146924, 10) && agree(&c0["high"], 5.479832459931499, 10)
    );
    assert!(agree(&c0["p_adjusted"], 0.057774333209189635, 10));
}

#[test]
fn diagnostics_match_statsmodels() {
    // OLSInfluence of ols("y ~ C(a) + C(b)") (first three observations in file order),
    // normal_ad of its residuals, scipy.stats.levene over the six cells.
    let v = anova_json(
        "anova_unbalanced.csv",
        &[
            "--response",
            "y",
            "--factors",
            "a,b",
            "--ss-type",
            "II",
            "--diagnostics",
        ],
    );
    assert!(agree(&row(&v, "a")["ss"], 10.67984072235332, 11));
    let g = &v["diagnostics"];
    let obs = g["observations"].as_array().unwrap();
    let want = [
        (
            -2.660495777467159,
            -3.5368422562806545,
            0.2368421052631579,
            0.5491736210110799,
        ),
        (
            0.0703602690893384,
            0.06798569767438105,
            0.2603383458646618,
            0.0004356121944637164,
        ),
        (
            0.7186382494046801,
            0.7065399108156367,
            0.2828947368421052,
            0.050933394818392645,
        ),
    ];
    for (o, (r, t, h, d)) in obs.iter().zip(want) {
        assert!(
            agree(&o["standardized"], r, 10) && agree(&o["studentized"], t, 10),
            "{o}"
        );
        assert!(
            agree(&o["leverage"], h, 12) && agree(&o["cooks_d"], d, 10),
            "{o}"
        );
    }
    assert_eq!(obs[0]["line"], 4);
    assert!(agree(&g["normality"]["statistic"], 0.3602736801830986, 9));
    assert!(agree(&g["normality"]["p"], 0.4105569585286624, 9));
    assert!(agree(&g["levene"]["statistic"], 2.661731510041891, 11));
    assert!(agree(&g["levene"]["p"], 0.07197308617277921, 10));
    assert!(agree(
        &g["brown_forsythe"]["statistic"],
        0.6066567857592647,
        11
    ));
    assert!(agree(&g["brown_forsythe"]["p"], 0.6964831653846573, 10));
}

#[test]
fn regression_weights_vif_and_lack_of_fit_match_statsmodels() {
    let f = data("regress_lof.csv");
    let v = json(&run_split(
        &["regress", &f],
        "--y y --x x --weights w --format json",
    ));
    // wls("y ~ x", weights=w).
    assert!(agree(
        &v["coefficients"][0]["estimate"],
        2.4890704626334523,
        12
    ));
    assert!(agree(
        &v["coefficients"][1]["estimate"],
        0.4209359430604982,
        12
    ));
    assert!(agree(
        &v["coefficients"][0]["std_error"],
        0.16565870097439336,
        12
    ));
    assert!(agree(
        &v["coefficients"][1]["std_error"],
        0.042619584316256086,
        12
    ));
    assert!(agree(&v["r_squared"], 0.9070173359715261, 12));
    // anova_lm(ols("y ~ x"), ols("y ~ C(x)")): the lack-of-fit F.
    let v = json(&run(&[
        "regress", &f, "--y", "y", "--x", "x", "--format", "json",
    ]));
    assert!(agree(&v["lack_of_fit"]["f"], 2.0680278660891886, 11));
    assert!(agree(&v["lack_of_fit"]["p"], 0.2220844656198154, 11));
    // variance_inflation_factor on [const, x, z].
    let v = json(&run(&[
        "regress", &f, "--y", "y", "--x", "x,z", "--format", "json",
    ]));
    assert!(agree(&v["vif"][0]["vif"], 17.494740064297673, 11));
}

#[test]
fn velocity_covariate_binary_fit_matches_statsmodels() {
    // sm.Logit and sm.GLM(Binomial(CLogLog)) by Newton on [const, obliquity_deg, velocity_m_s]
    // (scripts/statsmodels_anova.py, "binary_velocity"); Hosmer-Lemeshow with 10 array_split
    // groups. The intervals are profile-likelihood ones (scripts/statsmodels_profile.py, "mle":
    // statsmodels GLM refits with the coefficient, or the curve through (x, 1/2) at 900 m/s, held
    // by an offset, and brentq on the likelihood-ratio bound); the Wald interval of x50 at 900 m/s
    // was [64.3903, 69.1892] (logit), the profile one is [64.3548, 69.5829].
    let f = data("shots_velocity.csv");
    let cases = [
        (
            "logit",
            [
                -27.687371749926005,
                0.3965685608979256,
                0.0013340591516108433,
            ],
            [11.846485593725173, 0.1305406414909348, 0.006887857506109525],
            27.94588377559597,
            [66.7897587582435, 64.35480205950165, 69.58291502652433],
            4.099677474190237,
            [
                [-57.00272282062888, -8.532368065287955],
                [0.19609562722546395, 0.7312624358262662],
                [-0.012126618901714546, 0.015824871690362008],
            ],
        ),
        (
            "cloglog",
            [
                -17.251576259122654,
                0.25967258992002923,
                -0.0007019827938809495,
            ],
            [6.937063173401734, 0.08097913889232214, 0.004629548479399218],
            28.117337431191842,
            [67.4574388403045, 64.83372234231449, 70.29446499796175],
            6.526992624677339,
            [
                [-32.5231783450108, -5.255864845635074],
                [0.1306645805119408, 0.44688196018263315],
                [-0.009940084487526504, 0.00861714270540598],
            ],
        ),
    ];
    for (link, est, se, dev, at, hl, term_ci) in cases {
        let v = json(&run_split(
            &[
                "critical-angle",
                "--data",
                &f,
                "--covariate",
                "velocity_m_s",
                "--at",
                "velocity_m_s=900",
                "--link",
                link,
            ],
            "--format json",
        ));
        let g = &v[0];
        assert_eq!(g["ci_method"], "profile likelihood");
        for j in 0..3 {
            let t = &g["terms"][j];
            assert!(agree(&t["estimate"], est[j], 9), "{link}: {t}");
            assert!(agree(&t["std_error"], se[j], 9), "{link}: {t}");
            assert!(agree(&t["ci_low"], term_ci[j][0], 8), "{link}: {t}");
            assert!(agree(&t["ci_high"], term_ci[j][1], 8), "{link}: {t}");
        }
        assert!(agree(&g["deviance"], dev, 11));
        assert!(agree(&g["hosmer_lemeshow"]["statistic"], hl, 9));
        let a = &g["at"][0];
        assert_eq!(a["velocity_m_s"], 900.0);
        assert!(agree(&a["critical_obliquity_deg"], at[0], 10), "{a}");
        assert!(
            agree(&a["ci_low"], at[1], 9) && agree(&a["ci_high"], at[2], 9),
            "{a}"
        );
    }
}

/// A Firth fit's reference: link, estimates, standard errors, each term's profile interval and
/// x50 at 900 m/s with its interval.
type FirthCase = (
    &'static str,
    [f64; 3],
    [f64; 3],
    [[Option<f64>; 2]; 3],
    [f64; 3],
);

// Expected values of the two tests below: the estimates and standard errors from
// `python3 scripts/statsmodels_profile.py --check F.csv LINK` (ricochet's JSON on stdin; its own
// penalised likelihood, l + 1/2 log det X'WX written out with numpy, maximised by scipy's
// trust-region Newton from several starts and polished by Nelder-Mead, BFGS and Powell), the
// ends its own profile's root found by one Newton step from ricochet's end (LR there within
// 8e-11 of chi2_1(0.95); the step moves no end by more than 4e-13 relative).
const SEPARATED: &[FirthCase] = &[
    (
        "logit",
        [-112.28448920895752, 1.1840147476007554, 0.04714179900049559],
        [57.02126904940912, 0.5942036641872975, 0.025877054610504508],
        [
            [Some(-417.17255595824497), Some(-32.38110733146054)],
            [Some(0.34664683972692856), Some(4.11619128751237)],
            [Some(0.010246901212367753), Some(0.1942172788326125)],
        ],
        [59.00000000005652, 57.25872230397465, 60.74127769602535],
    ),
    // cloglog: the higher of the penalised likelihood's two maxima (slope 1.19331; the lower,
    // at slope 0.655, is where Newton from zero used to stop). The same script, its own ends
    // within 3.5e-14 relative of ricochet's, LR there within 2.5e-13 of chi2_1(0.95).
    (
        "cloglog",
        [-113.6363370166005, 1.19331243566652, 0.047696443471798876],
        [59.378884519904474, 0.6185306546516498, 0.02593052408628957],
        [
            [Some(-342.40067023989377), Some(-22.783682951273132)],
            [Some(0.2442261314990097), Some(3.5756414534439944)],
            [Some(0.006943174084240974), Some(0.1435715349049032)],
        ],
        [58.9477012632572, 57.21977364631957, 60.691946824141134],
    ),
    // probit: the same script (its Firth check took 279 s; the probit terms through
    // scipy.special.log_ndtr), its own ends within 1.2e-10 relative of ricochet's, LR there
    // within 4.5e-10 of chi2_1(0.95).
    (
        "probit",
        [-63.54687185254378, 0.6704317806912617, 0.026657107546420436],
        [
            29.418871758237913,
            0.30541559161869836,
            0.013540021001256747,
        ],
        [
            [Some(-239.68814262233454), Some(-20.41338593104227)],
            [Some(0.21927914710311358), Some(2.386707129490958)],
            [Some(0.006168639932416636), Some(0.11035358167525988)],
        ],
        [58.99999999997158, 57.22808976516, 60.77191023483999],
    ),
];

const QUASI_SEPARATED: &[FirthCase] = &[
    (
        "logit",
        [
            -121.08899835852208,
            1.2763019463783807,
            0.050874648357963285,
        ],
        [62.854802254630066, 0.6551317152883196, 0.028343072334100244],
        [
            [Some(-463.09022603887604), Some(-33.536287075317425)],
            [Some(0.3590994000171963), Some(4.578921412053678)],
            [Some(0.010764993704060432), Some(0.21509427688431085)],
        ],
        [59.00000000002402, 57.45306576501979, 60.546934234980206],
    ),
    // probit and cloglog: the same script (385 s and 824 s), its own ends within 6.3e-11
    // relative of ricochet's (probit) and 3.6e-13 (cloglog), LR there within 2.5e-10 (probit)
    // and 7.8e-11 (cloglog) of chi2_1(0.95).
    (
        "probit",
        [-66.78769120118604, 0.7041496549163222, 0.02804762395682219],
        [31.548037155582904, 0.3276099482972036, 0.014434951912148506],
        [
            [Some(-261.81685337297097), Some(-20.888392969556964)],
            [Some(0.2244644399295565), Some(2.607382335149582)],
            [Some(0.006383431132419746), Some(0.120589660617903)],
        ],
        [58.99999999997593, 57.40734143363308, 60.592658566366914],
    ),
    (
        "cloglog",
        [-121.75056686429231, 1.2781191811633734, 0.05110157324176709],
        [62.34131587749, 0.6499102554708136, 0.02721323598937513],
        [
            [Some(-313.7347832241745), Some(-23.869521709594302)],
            [Some(0.2560472060023798), Some(3.2789239215891697)],
            [Some(0.007438515592330464), Some(0.14060480306927212)],
        ],
        [58.987173604183106, 57.4508875502507, 60.49232361909373],
    ),
];

/// Runs the covariate Firth fit of `file` with each link and checks it against `cases`, every
/// end of every interval asserted to 1e-5 relative.
fn check_firth(file: &str, cases: &[FirthCase]) {
    let f = data(file);
    for (link, est, se, term_ci, at) in cases {
        let v = json(&run_split(
            &["critical-angle", "--data", &f],
            &format!("--covariate velocity_m_s --at velocity_m_s=900 --link {link} --format json"),
        ));
        let g = &v[0];
        assert_eq!(g["method"], "firth", "{link}");
        assert_eq!(g["ci_method"], "profile penalised likelihood", "{link}");
        for j in 0..3 {
            let t = &g["terms"][j];
            assert!(agree(&t["estimate"], est[j], 6), "{link}: {t}");
            assert!(agree(&t["std_error"], se[j], 6), "{link}: {t}");
            for (k, end) in ["ci_low", "ci_high"].iter().enumerate() {
                let want = term_ci[j][k].expect("every end is finite here");
                assert!(agree(&t[end], want, 5), "{link} {end}: {t}");
            }
            assert!(t.get("ci_notes").is_none(), "{link}: {t}");
        }
        let a = &g["at"][0];
        assert!(agree(&a["critical_obliquity_deg"], at[0], 7), "{link}: {a}");
        assert!(
            agree(&a["ci_low"], at[1], 7) && agree(&a["ci_high"], at[2], 7),
            "{link}: {a}"
        );
    }
}

#[test]
fn firth_fit_of_separated_shots_has_profile_penalised_intervals() {
    // tests/data/shots_separated.csv: ricochet exactly when obliquity > 63 - 0.04 (v - 800), no
    // maximum-likelihood estimate. By the data's symmetry (x, v) -> (118 - x, 1800 - v) with the
    // outcomes flipped, x50 at 900 m/s is 59 exactly for the two symmetric links, and its
    // interval is symmetric about 59. The cloglog penalised likelihood has two maxima along the
    // separating direction (4.5375 at slope 0.655, 4.7343 at 1.193, scanned by the script's
    // optimiser): the estimate is the higher.
    check_firth("shots_separated.csv", SEPARATED);
}

#[test]
fn firth_fit_of_quasi_separated_shots_has_profile_penalised_intervals() {
    // tests/data/shots_quasi_separated.csv: the same with a ricochet and a penetration on the
    // separating line at 900 m/s (quasi-complete separation); still symmetric, x50 = 59.
    check_firth("shots_quasi_separated.csv", QUASI_SEPARATED);
}
