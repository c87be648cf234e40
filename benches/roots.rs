//! Root-finding benchmarks (criterion). `benches/README.md` records the
//! figures and how to rerun them; CI runs these in quick mode
//! (`cargo bench --bench roots -- --quick`-like settings via `--test`).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sailstab_model::mm::{descending, lambda, MmSpec};
use sailstab_model::params::Value;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::companion::companion_roots;
use sailstab_poly::roots::find_roots_batch;
use sailstab_poly::roots::RootParams;
use sailstab_poly::verdict::classify;
use std::hint::black_box;

/// Degree-6 MM polynomials (first-principles closed form) over a log Γ sweep
/// at the Fig. 3(a) parameters.
pub fn mm_gamma_sweep(n: usize) -> Vec<Poly> {
    (0..n)
        .map(|i| {
            let gamma = 10f64.powf(-4.0 + 4.0 * i as f64 / (n - 1) as f64);
            let spec = MmSpec {
                delta0: 0.1,
                epsilon: 0.1,
                phi: Value::Ratio(1.15),
                k: Value::Ratio(1.1),
                gamma,
            };
            Poly::new(&descending(&lambda(&spec.resolve().unwrap()))).unwrap()
        })
        .collect()
}

/// Random monic polynomials of degree `n` with coefficients in [−1, 1]
/// (a fixed xorshift stream, so every run sees the same inputs).
pub fn random_polys(n: usize, count: usize) -> Vec<Poly> {
    let mut s = sailstab_testkit::Stream::new(0x2545_F491_4F6C_DD1D);
    let mut next = move || s.signed();
    (0..count)
        .map(|_| {
            let c: Vec<f64> = std::iter::once(1.0).chain((0..n).map(|_| next())).collect();
            Poly::new(&c).unwrap()
        })
        .collect()
}

/// Roots with radii of all `polys` through the batched route
/// (`find_roots_batch`: sixteen polynomials of one degree at a time).
fn batched_root_count(polys: &[Poly]) -> usize {
    find_roots_batch(polys, &RootParams::default())
        .into_iter()
        .map(|r| r.unwrap().roots.len())
        .sum()
}

fn bench_mm_sweep(c: &mut Criterion) {
    let polys = mm_gamma_sweep(1000);
    let mut g = c.benchmark_group("mm_gamma_sweep_degree6");
    g.throughput(Throughput::Elements(polys.len() as u64));
    g.bench_function("aberth_with_radii", |b| {
        b.iter(|| {
            polys
                .iter()
                .map(|p| black_box(p).roots().unwrap().roots.len())
                .sum::<usize>()
        })
    });
    g.bench_function("companion_faer", |b| {
        b.iter(|| {
            polys
                .iter()
                .map(|p| companion_roots(black_box(p)).unwrap().len())
                .sum::<usize>()
        })
    });
    g.bench_function("aberth_with_radii_batched", |b| {
        b.iter(|| batched_root_count(black_box(&polys)))
    });
    g.bench_function("aberth_with_radii_and_verdict", |b| {
        b.iter(|| {
            polys
                .iter()
                .map(|p| {
                    let r = black_box(p).roots().unwrap();
                    classify(p, &r).stability as usize
                })
                .sum::<usize>()
        })
    });
    g.finish();
}

fn bench_random(c: &mut Criterion) {
    let mut g = c.benchmark_group("random");
    for n in [6, 10, 20] {
        let polys = random_polys(n, 200);
        g.throughput(Throughput::Elements(polys.len() as u64));
        g.bench_with_input(BenchmarkId::new("aberth_with_radii", n), &polys, |b, ps| {
            b.iter(|| {
                ps.iter()
                    .map(|p| black_box(p).roots().unwrap().roots.len())
                    .sum::<usize>()
            })
        });
        g.bench_with_input(
            BenchmarkId::new("aberth_with_radii_batched", n),
            &polys,
            |b, ps| b.iter(|| batched_root_count(black_box(ps))),
        );
        g.bench_with_input(BenchmarkId::new("companion_faer", n), &polys, |b, ps| {
            b.iter(|| {
                ps.iter()
                    .map(|p| companion_roots(black_box(p)).unwrap().len())
                    .sum::<usize>()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_mm_sweep, bench_random);
criterion_main!(benches);
