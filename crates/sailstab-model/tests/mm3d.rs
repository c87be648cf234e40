//! The d'Alembert engine in space (points of three components): the 3-D
//! Moveable Mass sail of issue 42 written as a geometry, in coordinates of
//! its own (the attitude R = R_z(a) R_x(b) R_y(c), lab axes, c the spin
//! about the beam), held to the independent SymPy derivation
//! `tools/derivations/mm3d_reference.py` (other coordinates, another
//! rotation sequence; `data/mm3d_reference.json`): the characteristic
//! polynomial's degree-12 non-trivial factor at four parameter points.
//!
//! The sail: a massless rigid cross of half-length 1 along the body axes
//! e₁, e₃, centre p; mirrors of mass (1 − ε)/4 at p ± e₁, p ± e₃ with body
//! normals (±sin φ, −cos φ, 0), (0, −cos φ, ±sin φ), each pushed by
//! F = −½ Ī(X, Z)(n̂·ŷ)² n̂, Ī = δ₀ + X² + Z²; a mass ε at p + ξe₁ + ζe₃
//! pulled by −2(kξ + Γξ̇)e₁ − 2(kζ + Γζ̇)e₃, the reaction on the frame at p
//! (a point of no mass, so the reaction does virtual work and has no
//! inertia).

use sailstab_model::dalembert::{laser_force_3d, Geometry, Vec3};
use sailstab_model::error::StateError;
use sailstab_model::sail::{c, Scalar};
use sailstab_testkit::rel_diff;

#[derive(Debug, Clone, Copy)]
struct Mm3d {
    delta0: f64,
    epsilon: f64,
    phi: f64,
    k: f64,
    gamma: f64,
}

type Mat<S> = [[S; 3]; 3];

fn mul<S: Scalar>(a: &Mat<S>, b: &Mat<S>) -> Mat<S> {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j])
    })
}

fn apply<S: Scalar>(r: &Mat<S>, v: [f64; 3]) -> Vec3<S> {
    std::array::from_fn(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

/// R = R_z(a) R_x(b) R_y(c), each an active rotation about a lab axis.
fn attitude<S: Scalar>(a: S, b: S, cc: S) -> Mat<S> {
    let (o, z) = (c::<S>(1.0), c::<S>(0.0));
    let rz = [[a.cos(), -a.sin(), z], [a.sin(), a.cos(), z], [z, z, o]];
    let rx = [[o, z, z], [z, b.cos(), -b.sin()], [z, b.sin(), b.cos()]];
    let ry = [[cc.cos(), z, cc.sin()], [z, o, z], [-cc.sin(), z, cc.cos()]];
    mul(&mul(&rz, &rx), &ry)
}

/// The four mirrors' body positions and normals.
fn mirrors(phi: f64) -> [([f64; 3], [f64; 3]); 4] {
    let (s, co) = (phi.sin(), phi.cos());
    [
        ([1.0, 0.0, 0.0], [s, -co, 0.0]),
        ([-1.0, 0.0, 0.0], [-s, -co, 0.0]),
        ([0.0, 0.0, 1.0], [0.0, -co, s]),
        ([0.0, 0.0, -1.0], [0.0, -co, -s]),
    ]
}

impl Geometry<8, 3> for Mm3d {
    fn coordinate_names(&self) -> [&str; 8] {
        ["x", "y", "z", "a", "b", "c", "xi", "zeta"]
    }
    /// The mirrors, the sliding mass, the frame's centre (no mass).
    fn masses(&self) -> Vec<f64> {
        let m = (1.0 - self.epsilon) / 4.0;
        vec![m, m, m, m, self.epsilon, 0.0]
    }
    fn positions<S: Scalar>(&self, q: &[S; 8]) -> Vec<Vec3<S>> {
        let r = attitude(q[3], q[4], q[5]);
        let p = [q[0], q[1], q[2]];
        let at = |v: Vec3<S>| -> Vec3<S> { std::array::from_fn(|i| p[i] + v[i]) };
        let mut out: Vec<Vec3<S>> = mirrors(self.phi)
            .iter()
            .map(|(b, _)| at(apply(&r, *b)))
            .collect();
        let (e1, e3) = (apply(&r, [1.0, 0.0, 0.0]), apply(&r, [0.0, 0.0, 1.0]));
        out.push(at(std::array::from_fn(|i| e1[i] * q[6] + e3[i] * q[7])));
        out.push(p);
        out
    }
    fn forces<S: Scalar>(&self, q: &[S; 8], v: &[S; 8]) -> Vec<Vec3<S>> {
        let r = attitude(q[3], q[4], q[5]);
        let x = self.positions(q);
        let mut out: Vec<Vec3<S>> = mirrors(self.phi)
            .iter()
            .enumerate()
            .map(|(i, (_, n))| laser_force_3d(self.delta0, 0.5, &x[i], &apply(&r, *n)))
            .collect();
        let (e1, e3) = (apply(&r, [1.0, 0.0, 0.0]), apply(&r, [0.0, 0.0, 1.0]));
        let (s1, s3) = (
            (q[6] * self.k + v[6] * self.gamma) * (-2.0),
            (q[7] * self.k + v[7] * self.gamma) * (-2.0),
        );
        let spring: Vec3<S> = std::array::from_fn(|i| e1[i] * s1 + e3[i] * s3);
        out.push(spring);
        out.push(std::array::from_fn(|i| -spring[i]));
        out
    }
    fn check(&self, _q: &[f64; 8]) -> Result<(), StateError> {
        Ok(())
    }
}

struct Mm3dSail(Mm3d);

sailstab_model::engine_sail!(for Mm3dSail, 8, 16, "mm3d", |_this| [
    "x", "y", "z", "a", "b", "c", "xi", "zeta", "vx", "vy", "vz", "va", "vb", "vc", "vxi",
    "vzeta"
], {});

fn reference() -> serde_json::Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/mm3d_reference.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn num(v: &serde_json::Value) -> f64 {
    match v {
        serde_json::Value::String(s) => s.parse().unwrap(),
        v => v.as_f64().unwrap(),
    }
}

/// The non-trivial factor of det(λI − J) at the uniformly accelerating
/// state: degree 14 after the engine splits off y's λ², of which the
/// spin about the beam's λ² is the last two coefficients (zero to
/// rounding); the first 13 are the reference's degree-12 factor, to 1e-12
/// of their scale. The acceleration along the beam is 2(1 + δ₀)cos³φ.
#[test]
fn the_3d_moveable_mass_sail_is_the_independent_derivation() {
    let doc = reference();
    let points = doc["points"].as_array().unwrap();
    assert!(points.len() >= 3);
    for point in points {
        let p = &point["params"];
        let g = Mm3d {
            delta0: num(&p["delta0"]),
            epsilon: num(&p["epsilon"]),
            phi: num(&p["phi"]),
            k: num(&p["k"]),
            gamma: num(&p["gamma"]),
        };
        let name = point["name"].as_str().unwrap();
        let sail = Mm3dSail(g);
        let z = [0.0f64; 16];
        let a = <Mm3dSail as sailstab_model::sail::Sail<16>>::rhs(&sail, &z);
        let ay = num(&point["acceleration_y"]);
        assert!(
            rel_diff(a[9], ay, 0.0) < 1e-14,
            "{name}: ÿ {} against {ay}",
            a[9]
        );
        assert!(
            a.iter().enumerate().all(|(i, v)| i == 9 || v.abs() < 1e-15),
            "{name}: {a:?}"
        );
        let lin = sailstab_model::linearise::linearise(&sail).unwrap();
        let ours = &lin.char_poly;
        let theirs: Vec<f64> = point["char_poly"]
            .as_array()
            .unwrap()
            .iter()
            .map(num)
            .collect();
        assert_eq!((ours.len(), theirs.len()), (15, 13), "{name}");
        let scale = theirs.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (i, (x, y)) in ours.iter().zip(&theirs).enumerate() {
            assert!(
                (x - y).abs() <= 1e-12 * scale,
                "{name}: coefficient {i}: {x} against {y}"
            );
        }
        assert!(
            ours[13].abs() <= 1e-12 * scale && ours[14].abs() <= 1e-12 * scale,
            "{name}: {ours:?}"
        );
        let worst = ours
            .iter()
            .zip(&theirs)
            .map(|(x, y)| (x - y).abs() / scale)
            .fold(0.0, f64::max);
        eprintln!("{name}: worst coefficient difference {worst:.2e} of the scale; spin coefficients {:.1e}, {:.1e}", ours[13], ours[14]);
    }
}

/// What the third dimension changes: the cross's lateral motions split into
/// two identical blocks, (x, tilt, ξ) and (z, tilt, ζ), so the degree-12
/// factor is P₆², and P₆ is the planar MM polynomial (the corrected
/// Λ₀…Λ₅ of `mm::lambda`) less one term,
///
///   P₆ = P_planar − c λ²(λ² + 2Γλ/ε + 2k/ε),   c = 2 sin φ cos²φ/(1 − ε)
///
/// (the independent derivation's finding: the e₃ arm's mirrors add lateral
/// mass but no moment of inertia about ẑ, and their normals tilt with the
/// e₁ arm's angle). Held here at random points of the parameter box, by
/// the engine in its own coordinates.
#[test]
fn the_cross_is_the_planar_sail_less_one_term_twice() {
    let mut s = sailstab_testkit::Stream::new(42);
    for _ in 0..40 {
        let g = Mm3d {
            delta0: 0.5 * s.unit(),
            epsilon: 0.05 + 0.5 * s.unit(),
            phi: 0.3 + 1.1 * s.unit(),
            k: 10f64.powf(-3.0 + 3.0 * s.unit()),
            gamma: 10f64.powf(-3.0 + 3.0 * s.unit()),
        };
        let planar =
            sailstab_model::mm::MmParams::new(g.delta0, g.epsilon, g.phi, g.k, g.gamma).unwrap();
        let l = sailstab_model::mm::lambda(&planar);
        let cc = 2.0 * g.phi.sin() * g.phi.cos().powi(2) / (1.0 - g.epsilon);
        // Descending powers λ⁶ … λ⁰.
        let p6 = [
            1.0,
            l[5],
            l[4] - cc,
            l[3] - cc * 2.0 * g.gamma / g.epsilon,
            l[2] - cc * 2.0 * g.k / g.epsilon,
            l[1],
            l[0],
        ];
        let mut square = [0.0; 13];
        for (i, a) in p6.iter().enumerate() {
            for (j, b) in p6.iter().enumerate() {
                square[i + j] += a * b;
            }
        }
        let ours = sailstab_model::linearise::linearise(&Mm3dSail(g))
            .unwrap()
            .char_poly;
        let scale = square.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (i, (x, y)) in ours.iter().zip(&square).enumerate() {
            assert!(
                (x - y).abs() <= 1e-12 * scale,
                "{g:?}: coefficient {i}: {x} against {y}"
            );
        }
    }
}
