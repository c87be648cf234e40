//! A design's trajectory against the engine geometry it describes
//! (criterion): `data/designs/ma-internal.toml` on its compiled route and on
//! its reference route, beside `Engine<MaInternalGeometry>`, the same MA
//! sail with an internal torsion spring typed in Rust. One trajectory
//! each, x = θ = ẋ = θ̇ = 0.05 off the equilibrium to t = 1000, rtol 1e-10,
//! atol 1e-12, 2001 samples. `benches/README.md` records the figures; CI
//! runs it once (`--test`) so that it keeps running.

use criterion::{criterion_group, criterion_main, Criterion};
use sailstab_design::compiled::Route;
use sailstab_design::file::Design;
use sailstab_model::dalembert::Engine;
use sailstab_model::geometry::MaInternalGeometry;
use sailstab_model::ma::MaSpec;
use sailstab_model::sail::Sail;
use sailstab_sails::design::DesignSail;
use sailstab_sim::dop853::Dop853Params;
use sailstab_sim::sail::simulate_sail;
use std::hint::black_box;
use std::sync::Arc;

const OFFSETS: [f64; 8] = [0.05, 0.0, 0.05, 0.0, 0.05, 0.0, 0.05, 0.0];

fn trajectory<S: Sail<8>>(sail: &S) -> usize {
    let params = Dop853Params::default();
    let run = simulate_sail(sail, 1.0, &OFFSETS, 1000.0, &params, 2001)
        .expect("the benchmark's trajectory runs");
    run.stats.rhs_evaluations
}

fn design(route: Route) -> sailstab_sails::design::DesignEngine<4> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/designs/ma-internal.toml"
    );
    let design = Design::read(std::path::Path::new(path)).expect("the shipped design reads");
    let values = design.defaults();
    match DesignSail::new(Arc::new(design.with_route(route)), values) {
        Ok(DesignSail::Q4(s)) => s,
        other => panic!("ma-internal.toml has 4 coordinates: {other:?}"),
    }
}

fn bench(c: &mut Criterion) {
    let engine = Engine(MaInternalGeometry(
        MaSpec::default()
            .resolve()
            .expect("the MA defaults resolve"),
    ));
    let (compiled, reference) = (design(Route::Compiled), design(Route::Reference));
    // The same equations: the same number of right-hand sides.
    let n = trajectory(&engine);
    assert_eq!(
        trajectory(&compiled),
        n,
        "the compiled design's steps differ"
    );
    let mut g = c.benchmark_group("ma-internal trajectory");
    g.sample_size(10);
    g.bench_function("engine geometry", |b| {
        b.iter(|| trajectory(black_box(&engine)))
    });
    g.bench_function("design, compiled", |b| {
        b.iter(|| trajectory(black_box(&compiled)))
    });
    g.bench_function("design, reference", |b| {
        b.iter(|| trajectory(black_box(&reference)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
