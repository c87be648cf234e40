//! Where the time of one polynomial goes: the batched route, the
//! one-at-a-time route, the Newton-polygon start, the verdict, the Routh
//! array, the Hurwitz determinants (LU route) and the batched verdict, each timed over the same
//! random polynomials, best of 15 rounds (a shared machine's speed varies
//! between rounds; the best round is the least disturbed one).
//!
//!     cargo run --release -p sailstab-poly --example parts -- 6
//!
//! The argument is the degree (default 6); the polynomials are monic with
//! coefficients in [−1, 1] from a fixed stream, as in `benches/roots.rs`.

use sailstab_poly::poly::Poly;
use sailstab_poly::roots::aberth::initial_points;
use sailstab_poly::roots::find_roots_batch;
use sailstab_poly::roots::RootParams;
use sailstab_poly::verdict::hurwitz::hurwitz_determinants;
use sailstab_poly::verdict::routh::routh;
use sailstab_poly::verdict::{classify, classify_all};
use std::hint::black_box;
use std::time::Instant;

fn main() {
    let n: usize = match std::env::args().nth(1).map(|a| a.parse()) {
        None => 6,
        Some(Ok(n)) if n >= 1 => n,
        Some(_) => {
            eprintln!("parts: the degree must be a positive integer");
            std::process::exit(2);
        }
    };
    let mut s = sailstab_testkit::Stream::new(0x2545_F491_4F6C_DD1D);
    let polys: Vec<Poly> = (0..400)
        .map(|_| {
            let c: Vec<f64> = std::iter::once(1.0)
                .chain((0..n).map(|_| s.signed()))
                .collect();
            Poly::new(&c).expect("finite coefficients, leading 1")
        })
        .collect();
    let roots: Vec<_> = polys
        .iter()
        .map(|p| p.roots().expect("random polynomials converge"))
        .collect();
    let reps = 50;
    let per_poly = |t: Instant| t.elapsed().as_secs_f64() / (reps * polys.len()) as f64 * 1e6;
    let mut best = [f64::INFINITY; 7];
    for _ in 0..15 {
        let t = Instant::now();
        for _ in 0..reps {
            black_box(find_roots_batch(black_box(&polys), &RootParams::default()));
        }
        best[0] = best[0].min(per_poly(t));
        let t = Instant::now();
        for _ in 0..reps {
            for p in &polys {
                let _ = black_box(black_box(p).roots());
            }
        }
        best[1] = best[1].min(per_poly(t));
        let t = Instant::now();
        for _ in 0..reps {
            for p in &polys {
                black_box(initial_points(black_box(p)));
            }
        }
        best[2] = best[2].min(per_poly(t));
        let t = Instant::now();
        for _ in 0..reps {
            for (p, r) in polys.iter().zip(&roots) {
                black_box(classify(black_box(p), black_box(r)));
            }
        }
        best[3] = best[3].min(per_poly(t));
        let t = Instant::now();
        for _ in 0..reps {
            for p in &polys {
                black_box(routh(black_box(p.coeffs())));
            }
        }
        best[4] = best[4].min(per_poly(t));
        let t = Instant::now();
        for _ in 0..reps {
            for p in &polys {
                black_box(hurwitz_determinants(black_box(p.coeffs())));
            }
        }
        best[5] = best[5].min(per_poly(t));
        let t = Instant::now();
        for _ in 0..reps {
            black_box(classify_all(black_box(&polys), black_box(&roots)));
        }
        best[6] = best[6].min(per_poly(t));
    }
    println!(
        "degree {n}, µs per polynomial, best of 15 rounds over {} polynomials:",
        polys.len()
    );
    for (name, t) in [
        "batched roots + radii",
        "one at a time",
        "Newton-polygon start",
        "classify (verdict)",
        "Routh array",
        "Hurwitz determinants (LU)",
        "classify_all (batched)",
    ]
    .iter()
    .zip(best)
    {
        println!("  {name:<26} {t:.3}");
    }
}
