//! Tests of the catalogue, the constructions and the properties against the reference files in
//! `tests/reference/oa/` (row-for-row tables, GWLP and D-efficiency from `properties.json`) and
//! against the brute-force counting definition of strength; plus regressions for the defects
//! listed in `tests/reference/oa/README.md`.

use super::construct::*;
use super::properties::{self, has_strength_by_counting, strength_by_counting};
use super::{catalogue, gwlp, OrthogonalArray};
use proptest::prelude::*;
use std::path::PathBuf;

fn reference(name: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/reference/oa")
        .join(name);
    std::fs::read_to_string(&p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .replace("\r\n", "\n")
}

fn props_json() -> serde_json::Value {
    serde_json::from_str(&reference("properties.json")).unwrap()
}

/// The catalogue name and the reference file of each printed table.
const PRINTED: [(&str, &str); 7] = [
    ("L9", "L9_3^4"),
    ("L12", "L12_2^11_taguchi_nist"),
    ("L12", "L12_2^11_taguchi_minitab"),
    ("L16(4^5)", "L16_4^5"),
    ("L18", "L18_2^1_3^7"),
    ("L25", "L25_5^6"),
    ("L27", "L27_3^13"),
];

#[test]
fn printed_tables_come_out_row_for_row() {
    for (name, file) in PRINTED {
        let a = catalogue::get(name).unwrap();
        assert_eq!(
            a.to_csv(),
            reference(&format!("{file}.csv")),
            "{name} vs {file}.csv"
        );
    }
}

#[test]
fn plackett_burman_12_matches_the_cyclic_reference() {
    let a = PlackettBurman { runs: 12 }.build().unwrap();
    assert_eq!(a.to_csv(), reference("L12_2^11_PB_cyclic.csv"));
}

#[test]
fn gwlp_d_efficiency_and_counts_match_properties_json() {
    let json = props_json();
    for (_, file) in PRINTED.iter().chain([("", "L12_2^11_PB_cyclic")].iter()) {
        let want = &json[*file];
        let text = reference(&format!("{file}.csv"));
        let a = super::csv::parse(&text, file, None).unwrap().array;
        let p = properties::properties(&a);
        let g: Vec<f64> = want["GWLP"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(p.gwlp.len(), g.len(), "{file}");
        for (j, (x, y)) in p.gwlp.iter().zip(&g).enumerate() {
            assert!((x - y).abs() < 1e-5, "{file} A{j}: {x} vs {y}");
        }
        assert_eq!(
            p.strength as u64,
            want["strength_oapackage"].as_u64().unwrap(),
            "{file}"
        );
        assert_eq!(
            p.distinct_rows as u64,
            want["distinct_rows"].as_u64().unwrap(),
            "{file}"
        );
        assert_eq!(
            p.unbalanced_columns.len() as u64,
            want["unbalanced_columns"].as_u64().unwrap()
        );
        assert_eq!(
            p.non_orthogonal_pairs.len() as u64,
            want["non_orthogonal_pairs"].as_u64().unwrap()
        );
        let d = want["D_eff_main_effects"].as_f64().unwrap();
        assert!(
            (p.d_efficiency - d).abs() < 1e-9,
            "{file}: D = {}",
            p.d_efficiency
        );
        let lv: Vec<u64> = want["levels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap())
            .collect();
        assert_eq!(
            p.levels.iter().map(|&s| s as u64).collect::<Vec<_>>(),
            lv,
            "{file}"
        );
    }
}

#[test]
fn every_catalogue_array_passes_the_brute_force_strength_check() {
    for a in catalogue::all() {
        assert!(
            has_strength_by_counting(&a, 2),
            "{} is not strength 2",
            a.name()
        );
        assert_eq!(gwlp::strength(&a), strength_by_counting(&a), "{}", a.name());
        assert!(
            properties::unbalanced_columns(&a).is_empty(),
            "{}",
            a.name()
        );
        assert_eq!(properties::distinct_rows(&a), a.runs(), "{}", a.name());
    }
}

#[test]
fn listed_defects_elsewhere_are_absent_here() {
    // An "L64(2^31)" with 33 distinct rows and unbalanced columns: ours has 64 distinct runs.
    let l64 = catalogue::get("L64").unwrap();
    assert_eq!(
        (l64.runs(), l64.columns(), properties::distinct_rows(&l64)),
        (64, 63, 64)
    );
    // L27 mislabelled "2^1 3^12": all 13 columns of ours are 3-level.
    assert_eq!(catalogue::get("L27").unwrap().levels(), &[3; 13]);
    // L36(2^11 3^12) mislabelled "3^23": ours has 11 two-level and 12 three-level columns.
    let l36 = catalogue::get("L36(2^11 3^12)").unwrap();
    assert_eq!(l36.levels().iter().filter(|&&s| s == 2).count(), 11);
    assert_eq!(l36.levels().iter().filter(|&&s| s == 3).count(), 12);
    // GWLP N times too large (A3 = 72 for L9, 2808 for L27): ours gives 8 and 104.
    assert_eq!(gwlp::gwlp(&catalogue::get("L9").unwrap())[3], 8.0);
    assert_eq!(gwlp::gwlp(&catalogue::get("L27").unwrap())[3], 104.0);
    // "L18" without its 2-level column: ours keeps it first.
    assert_eq!(
        catalogue::get("L18").unwrap().levels(),
        &[2, 3, 3, 3, 3, 3, 3, 3]
    );
}

#[test]
fn mixed_constructions_have_the_promised_levels_and_strength() {
    let cases = [
        (MixedSpec::L18, 18, vec![(2, 1), (3, 7)]),
        (MixedSpec::L36a, 36, vec![(2, 11), (3, 12)]),
        (MixedSpec::L36b, 36, vec![(2, 3), (3, 13)]),
        (MixedSpec::L50, 50, vec![(2, 1), (5, 11)]),
        (MixedSpec::L54, 54, vec![(2, 1), (3, 25)]),
    ];
    for (spec, runs, lv) in cases {
        let a = DifferenceScheme { spec }.build().unwrap();
        assert_eq!(a.runs(), runs);
        for (s, n) in lv {
            assert_eq!(
                a.levels().iter().filter(|&&x| x == s).count(),
                n,
                "{spec:?} {s}-level"
            );
        }
        assert!(has_strength_by_counting(&a, 2), "{spec:?}");
    }
    for (n, four, two) in [(4, 5, 0), (5, 9, 4), (6, 21, 0), (3, 1, 4)] {
        let a = FourLevelGrouping {
            n,
            four_level: four,
        }
        .build()
        .unwrap();
        assert_eq!(a.levels().iter().filter(|&&x| x == 2).count(), two);
        assert!(
            has_strength_by_counting(&a, 2),
            "2^{n} with {four} 4-level columns"
        );
    }
    // Expanding a 4-level column of L16(4^5) by L4(2^3) gives OA(16, 2^3 4^4, 2).
    let l16 = catalogue::get("L16(4^5)").unwrap();
    let l4 = catalogue::get("L4").unwrap();
    let e = ExpansiveReplacement {
        base: l16,
        column: 0,
        with: l4,
    }
    .build()
    .unwrap();
    assert_eq!(e.levels(), &[2, 2, 2, 4, 4, 4, 4]);
    assert!(has_strength_by_counting(&e, 2));
}

#[test]
fn addelman_kempthorne_for_odd_q() {
    for q in [3, 5, 7, 9, 11] {
        let a = AddelmanKempthorne { q }.build().unwrap();
        assert_eq!((a.runs(), a.columns()), (2 * q * q, 2 * q + 1));
        assert!(has_strength_by_counting(&a, 2), "q={q}");
    }
    assert!(AddelmanKempthorne { q: 4 }.build().is_err());
}

fn prime_powers() -> impl Strategy<Value = usize> {
    prop::sample::select(vec![2usize, 3, 4, 5, 7, 8, 9, 11, 13, 16])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn rao_hamming_has_strength_two(q in prime_powers(), n in 2usize..=4) {
        prop_assume!(q.pow(n as u32) <= 512);
        let a = RaoHamming { q, n }.build().unwrap();
        prop_assert_eq!(a.columns(), (q.pow(n as u32) - 1) / (q - 1));
        prop_assert!(has_strength_by_counting(&a, 2));
        // Columns 1, 2 and 3 = 1 + 2 are dependent, so strength is exactly 2.
        prop_assert!(!has_strength_by_counting(&a, 3));
    }

    #[test]
    fn bush_has_strength_t(q in prime_powers(), t in 2usize..=4) {
        prop_assume!(t <= q && q.pow(t as u32) <= 4096);
        let a = Bush { q, t }.build().unwrap();
        prop_assert_eq!((a.runs(), a.columns()), (q.pow(t as u32), q + 1));
        prop_assert!(has_strength_by_counting(&a, t));
        prop_assert_eq!(gwlp::strength(&a), strength_by_counting(&a));
    }

    #[test]
    fn bose_has_strength_two(q in prop::sample::select(vec![2usize, 3, 4, 5, 7, 8, 9, 11, 13, 16, 17, 19, 23, 25, 27, 29, 31, 32])) {
        let a = Bose { q }.build().unwrap();
        prop_assert_eq!((a.runs(), a.columns()), (q * q, q + 1));
        prop_assert!(has_strength_by_counting(&a, 2));
    }

    #[test]
    fn gwlp_strength_agrees_with_counting_on_random_arrays(
        rows in prop::collection::vec(prop::collection::vec(0u8..3, 4), 9..=18)
    ) {
        let data: Vec<u8> = rows.iter().flatten().copied().collect();
        let a = OrthogonalArray::new("random", vec![3; 4], data).unwrap();
        prop_assert_eq!(gwlp::strength(&a), strength_by_counting(&a));
        let g = gwlp::gwlp(&a);
        prop_assert!(g.iter().all(|&v| v > -1e-9));
    }
}

/// The weight distribution of the binary Hamming code of length n = 2^m - 1 (MacWilliams &
/// Sloane, The Theory of Error-Correcting Codes, ch. 6 problem / eq.: W(x, y) =
/// ((x + y)^n + n (x + y)^((n-1)/2) (x - y)^((n+1)/2)) / (n + 1)), as exact integers A_0..A_n.
/// The defining words of the saturated 2^m-run two-level array are the Hamming codewords, so its
/// GWLP is this distribution.
fn hamming_weights(m: u32) -> Vec<num_bigint::BigInt> {
    use num_bigint::BigInt;
    let n = (1usize << m) - 1;
    let binom = |a: usize, b: usize| -> BigInt {
        if b > a {
            return BigInt::from(0);
        }
        (0..b).fold(BigInt::from(1), |acc, i| acc * (a - i) / (i + 1))
    };
    let (h, h1) = ((n - 1) / 2, n.div_ceil(2));
    (0..=n)
        .map(|w| {
            // Coefficient of y^w in (x+y)^n is C(n, w); in (x+y)^h (x-y)^h1 it is
            // sum_i C(h, w-i) C(h1, i) (-1)^i.
            let mut second = BigInt::from(0);
            for i in 0..=w.min(h1) {
                if w - i <= h {
                    let t = binom(h, w - i) * binom(h1, i);
                    second += if i % 2 == 0 { t } else { -t };
                }
            }
            (binom(n, w) + second * n) / (n + 1)
        })
        .collect()
}

#[test]
fn gwlp_is_exact_for_wide_two_level_arrays() {
    // 128 runs, 127 columns and 1024 runs, 1023 columns: every A_j equals the Hamming weight
    // distribution exactly (previously A_127 came out as -7.97e17 and orders past ~1000 as
    // null); resolution 3; and the sum of all A_j is 2^k / N for an array of distinct runs.
    for m in [7u32, 10] {
        let a = RaoHamming {
            q: 2,
            n: m as usize,
        }
        .build()
        .unwrap();
        let g = gwlp::Gwlp::of(&a);
        let want: Vec<String> = hamming_weights(m).iter().map(|w| w.to_string()).collect();
        assert_eq!(g.exact_strings(), want, "2^{m} runs");
        assert_eq!(g.resolution(), Some(3));
        assert!(g.values().iter().all(|v| v.is_finite() && *v >= 0.0));
        let total: num_rational::BigRational = g.exact().iter().sum();
        let k = a.columns();
        let expect = num_rational::BigRational::from_integer(
            num_bigint::BigInt::from(2u8).pow(k as u32 - m),
        );
        assert_eq!(total, expect);
    }
}

#[test]
fn resolution_is_exact_on_l64_and_l81() {
    // L64(2^63): A_3 = 63 * 62 / 6 = 651, resolution 3 (was reported as 8). L81(3^40): the
    // ternary Hamming code [40, 36] has (3-1) * 130 * 4 = 1040 words of weight 3 counted as
    // A_3 (each line of PG(3, 3) with 4 points gives C(4, 3) = 4 weight-3 supports, each with
    // two non-zero codewords), resolution 3 (was 7).
    let p = properties::properties(&catalogue::get("L64(2^63)").unwrap());
    assert_eq!((p.resolution, p.gwlp_exact[3].as_str()), (Some(3), "651"));
    let p = properties::properties(&catalogue::get("L81").unwrap());
    assert_eq!((p.resolution, p.gwlp_exact[3].as_str()), (Some(3), "1040"));
}

#[test]
fn strength_two_shortcut_agrees_with_the_qr_d_efficiency() {
    // properties() reports D = 1 without a QR at strength >= 2; the QR agrees on every
    // catalogue array.
    for a in catalogue::all() {
        let p = properties::properties(&a);
        assert!(p.strength >= 2);
        assert_eq!(p.d_efficiency, 1.0);
        assert!(
            (properties::d_efficiency(&a) - 1.0).abs() < 1e-9,
            "{}",
            a.name()
        );
    }
}
