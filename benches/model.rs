//! Benchmarks of the penetration model: one trajectory (the shipped default parameter set, and the
//! same set with tunnel shank contact), one critical angle (the default set and issue 12's joint set) and, once, the full map (4 noses x 3 materials x 41 velocities,
//! 600-1000 m/s) on every core with rayon. `cargo bench --bench model`.
//!
//! If `RICOCHET_PY_REFERENCE` names a folder holding the Python prototype (`proto.py`, needs numpy
//! and scipy; not shipped), the same ogive shot is run once through it with `python3` for comparison.

use criterion::{criterion_group, criterion_main, Criterion};
use ricochet::model::{
    self, critical, map, validate, Material, ModelParams, Nose, Prepared, Projectile,
    ProjectileSpec, Target,
};
use std::hint::black_box;
use std::time::Instant;

fn prepared(nose: &str) -> Prepared {
    let p = Projectile::new(&ProjectileSpec::paper(Nose::from_name(nose).expect("nose")))
        .expect("projectile");
    Prepared::new(&p, &Target::c40(), &ModelParams::default_calibrated()).expect("prepared")
}

fn bench(c: &mut Criterion) {
    let ogive = prepared("ogive");
    c.bench_function("trajectory ogive steel 900 m/s 60 deg (full)", |b| {
        b.iter(|| {
            ogive
                .shot(black_box(900.0), black_box(60.0), model::Mode::Full, None)
                .expect("shot")
        })
    });
    c.bench_function("trajectory ogive steel 900 m/s 70 deg (ricochet)", |b| {
        b.iter(|| {
            ogive
                .shot(black_box(900.0), black_box(70.0), model::Mode::Full, None)
                .expect("shot")
        })
    });
    let tunnel = {
        let p =
            Projectile::new(&ProjectileSpec::paper(Nose::Ogive { crh: 3.0 })).expect("projectile");
        let prm = ModelParams {
            shank_contact: model::ShankContact::Tunnel,
            ..ModelParams::default_calibrated()
        };
        Prepared::new(&p, &Target::c40(), &prm).expect("prepared")
    };
    c.bench_function(
        "trajectory ogive steel 900 m/s 60 deg (full, tunnel contact)",
        |b| {
            b.iter(|| {
                tunnel
                    .shot(black_box(900.0), black_box(60.0), model::Mode::Full, None)
                    .expect("shot")
            })
        },
    );
    c.bench_function(
        "trajectory ogive steel 900 m/s 70 deg (decide, tunnel contact)",
        |b| {
            b.iter(|| {
                tunnel
                    .shot(black_box(900.0), black_box(70.0), model::Mode::Decide, None)
                    .expect("shot")
            })
        },
    );
    let mut g = c.benchmark_group("critical angle");
    g.sample_size(20);
    for nose in ["flat", "ogive"] {
        let prep = prepared(nose);
        g.bench_function(format!("{nose} steel 900 m/s"), |b| {
            b.iter(|| critical::search(&prep, black_box(900.0)).expect("critical"))
        });
    }
    // Issue 12's joint set (eroding nose, layer by tan(obliquity)): its flat nose has the
    // near-grazing penetration band, whose long shots are what a critical angle costs there.
    // The Tate set (issue 12, fourth session): the joint set with Tate's load and the rest rule.
    for (file, label) in [
        ("joint-eroding-tangent.toml", "joint set"),
        ("joint-eroding-tate.toml", "Tate set"),
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("params")
            .join(file);
        let set = ModelParams::load(&path).expect("shipped set");
        for nose in ["flat", "ogive"] {
            let p = Projectile::new(&ProjectileSpec::paper(Nose::from_name(nose).expect("nose")))
                .expect("projectile");
            let prep = Prepared::new(&p, &Target::c40(), &set).expect("prepared");
            g.bench_function(format!("{nose} steel 900 m/s ({label})"), |b| {
                b.iter(|| critical::search(&prep, black_box(900.0)).expect("critical"))
            });
        }
    }
    g.finish();
    // The predictive part of a critical angle: the discrepancy's posterior (161 scatter values)
    // and the predictive interval at the physics angle.
    let params = ModelParams::default_calibrated();
    let cone = Projectile::new(&ProjectileSpec::paper(
        Nose::from_name("conical").expect("nose"),
    ))
    .expect("projectile");
    c.bench_function(
        "prediction (discrepancy fit + interval) conical 900 m/s",
        |b| {
            b.iter(|| {
                validate::prediction(&params, &cone, black_box(900.0), Some(black_box(60.0)))
                    .expect("prediction")
            })
        },
    );
    let t0 = Instant::now();
    let v = validate::validate_files(&params, None, None).expect("validate");
    println!(
        "model validate: {} leave-one-out + {} hold-out rows in {:.2} s",
        v.loo.len(),
        v.holdout.len(),
        t0.elapsed().as_secs_f64()
    );
    let t0 = Instant::now();
    let cells = map::critical_map(
        &map::paper_noses(),
        &Material::all(),
        &map::velocities(600.0, 1000.0, 41),
        model::geometry::PAPER_DIAMETER_M,
        &Target::c40(),
        &ModelParams::default_calibrated(),
        &|| {},
    )
    .expect("map");
    println!(
        "full map: {} critical angles in {:.2} s on {} threads",
        cells.len(),
        t0.elapsed().as_secs_f64(),
        rayon::current_num_threads()
    );
    if let Ok(dir) = std::env::var("RICOCHET_PY_REFERENCE") {
        let t0 = Instant::now();
        let status = std::process::Command::new("python3")
            .current_dir(dir)
            .args(["-c", "import proto; b = proto.Body(shape='ogive', psi=3.0).build(); r = proto.run(b, proto.Target(), 900.0, 60.0); print('python reference ricochet' if r.ricochet else 'python reference penetrates', r.wall)"])
            .status();
        println!(
            "python reference: {status:?} in {:.2} s",
            t0.elapsed().as_secs_f64()
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
