use sailstab_poly::aberth::{aberth, AberthParams};
use sailstab_poly::poly::Poly;
use std::time::Instant;
fn main() {
    if std::env::args().nth(1).as_deref() == Some("loop") {
        let polys = randp();
        let mut k = 0;
        for _ in 0..200 {
            for p in &polys {
                k += p.roots().unwrap().roots.len();
            }
        }
        println!("{k}");
        return;
    }
    if std::env::args().count() > 1 {
        dbg_case();
        return;
    }
    let mut polys = Vec::new();
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..2000 {
        let c: Vec<f64> = std::iter::once(1.0).chain((0..6).map(|_| next())).collect();
        polys.push(Poly::new(&c).unwrap());
    }
    let mut its = 0;
    for p in &polys {
        its += aberth(p, &AberthParams::default()).unwrap().iterations;
    }
    println!("mean sweeps {}", its as f64 / polys.len() as f64);
    for _ in 0..3 {
        let t = Instant::now();
        let mut k = 0usize;
        for p in &polys {
            k += aberth(p, &AberthParams::default()).unwrap().roots.len();
        }
        let a = t.elapsed().as_secs_f64() / polys.len() as f64 * 1e6;
        let t = Instant::now();
        for p in &polys {
            k += p.roots().unwrap().roots.len();
        }
        let b = t.elapsed().as_secs_f64() / polys.len() as f64 * 1e6;
        let t = Instant::now();
        for p in &polys {
            k += sailstab_poly::aberth::initial_points(p).len();
        }
        let c = t.elapsed().as_secs_f64() / polys.len() as f64 * 1e6;
        let t = Instant::now();
        for p in &polys {
            k += Poly::new(p.coeffs()).unwrap().degree();
        }
        let d = t.elapsed().as_secs_f64() / polys.len() as f64 * 1e6;
        println!(
            "aberth {a:.3} us, find_roots {b:.3} us, initial {c:.3} us, Poly::new {d:.3} us {k}"
        );
    }
}
#[allow(dead_code)]
pub fn dbg_case() {
    // roots (halved): -9,-5,-4,0,9±3i,-9,-9,5±5i,-5 (all /2)
    let rs: Vec<num_complex::Complex64> = vec![
        (-9., 0.),
        (-5., 0.),
        (-4., 0.),
        (0., 0.),
        (9., 3.),
        (9., -3.),
        (-9., 0.),
        (-9., 0.),
        (5., 5.),
        (5., -5.),
        (-5., 0.),
    ]
    .into_iter()
    .map(|(a, b)| num_complex::Complex64::new(a / 2.0, b / 2.0))
    .collect();
    let mut c = vec![num_complex::Complex64::new(1.0, 0.0)];
    for r in &rs {
        let mut o = vec![num_complex::Complex64::new(0.0, 0.0); c.len() + 1];
        for (i, x) in c.iter().enumerate() {
            o[i] += x;
            o[i + 1] -= x * r;
        }
        c = o;
    }
    let co: Vec<f64> = c.iter().map(|x| x.re).collect();
    let p = Poly::new(&co).unwrap();
    let r = p.roots().unwrap();
    println!("{:?} {} {:?}", r.method, r.iterations, r.roots);
    let q = Poly::new(&co[..co.len() - 1]).unwrap();
    match aberth(&q, &AberthParams::default()) {
        Ok(a) => println!("aberth ok {} {:?}", a.iterations, a.roots),
        Err(e) => println!("aberth err {e}"),
    }
}
fn randp() -> Vec<Poly> {
    let mut polys = Vec::new();
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..2000 {
        let c: Vec<f64> = std::iter::once(1.0).chain((0..6).map(|_| next())).collect();
        polys.push(Poly::new(&c).unwrap());
    }
    polys
}
