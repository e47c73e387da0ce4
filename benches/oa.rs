//! Benchmarks of the orthogonal-array engine and the design kinds of issue 18: building
//! OA(81, 40, 3, 2), OA(243, 121, 3, 2) and OA(1024, 341, 4, 2) (Rao-Hamming) with their
//! strength and GWLP; the exact GWLP and everything `oa verify` computes for OA(4096, 65, 64, 2)
//! (no QR there: D = 1 at strength 2; the 4096 x 4096 QR it used to run took minutes);
//! the minimum-aberration search for 15 factors in 64 runs; a 30-run D-optimal design over a
//! 500-point candidate set. `scripts/bench-oa` runs this and OApackage on the same arrays and
//! prints the ratios.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use ricochet::design::construct::{Construction, RaoHamming};
use ricochet::design::{fractional, gwlp, optimal, properties};

const CASES: [(&str, usize, usize); 3] = [("oa81", 3, 4), ("oa243", 3, 5), ("oa1024", 4, 5)];

fn arrays(c: &mut Criterion) {
    for (id, q, n) in CASES {
        let rh = RaoHamming { q, n };
        let a = rh.build().expect("Rao-Hamming arrays build");
        let mut g = c.benchmark_group(id);
        g.sample_size(20);
        g.bench_function("construct", |b| {
            b.iter(|| black_box(rh.generate().expect("builds")))
        });
        g.bench_function("strength", |b| {
            b.iter(|| black_box(gwlp::strength(black_box(&a))))
        });
        g.bench_function("gwlp", |b| b.iter(|| black_box(gwlp::gwlp(black_box(&a)))));
        g.finish();
    }
}

fn wide(c: &mut Criterion) {
    let a = RaoHamming { q: 64, n: 2 }
        .generate()
        .expect("OA(4096, 65, 64, 2) builds");
    let mut g = c.benchmark_group("oa4096_64");
    g.sample_size(10);
    g.bench_function("gwlp", |b| b.iter(|| black_box(gwlp::gwlp(black_box(&a)))));
    g.bench_function("properties", |b| {
        b.iter(|| black_box(properties::properties(black_box(&a))))
    });
    g.finish();
}

fn kinds(c: &mut Criterion) {
    let mut g = c.benchmark_group("design");
    g.sample_size(10);
    g.bench_function("ma_k15_n64", |b| {
        b.iter(|| black_box(fractional::minimum_aberration(15, 64).expect("searches")))
    });
    // 5 x 5 x 5 x 4 = 500 candidates, main effects and two-factor interactions (19 terms).
    let factors: Vec<optimal::OptFactor> = [
        "velocity_m_s=800,850,900,950,1000",
        "obliquity_deg=0,15,30,45,60",
        "charge_g=10,11,12,13,14",
        "nose=flat,hemispherical,ogive,conical",
    ]
    .iter()
    .map(|s| optimal::OptFactor::parse(s).expect("valid factor"))
    .collect();
    let req = optimal::Request {
        factors,
        exclusions: vec![],
        runs: 30,
        model: optimal::Model::Interactions,
        criterion: optimal::Criterion::D,
        seed: 1,
        starts: 20,
    };
    g.bench_function("d_optimal_30_of_500", |b| {
        b.iter(|| black_box(optimal::optimal(black_box(&req)).expect("finds a design")))
    });
    g.finish();
}

criterion_group!(benches, arrays, wide, kinds);
criterion_main!(benches);
