//! Rigorous enclosures of the characteristic polynomial: balls that hold
//! the exact coefficients of det(λI − J*)/λ², J* the exact Jacobian at the
//! exact relative equilibrium, for the parameters as the doubles they are.
//!
//! Three steps, each in ball arithmetic ([`sailstab_poly::ball`]):
//!
//! 1. **The equilibrium.** Krawczyk's test (Krawczyk 1969; Moore, Kearfott
//!    & Cloud, *Introduction to Interval Analysis*, §8.2): with F the
//!    accelerations of the non-cyclic coordinates at rest, z̃ the Newton
//!    solution, Y ≈ F′(z̃)⁻¹ and Z = z̃ ± ρ, if
//!    |Y F(z̃)| + |I − Y F′(Z)| ρ ≤ ρ componentwise, then Z holds a zero of F.
//! 2. **The Jacobian.** The model's generic right-hand side on num-dual's
//!    `DualSVec<Ball, N>` over Z: every entry encloses ∂f/∂z at every point
//!    of Z, the exact equilibrium's among them.
//! 3. **The polynomial.** Berkowitz's division-free recursion
//!    ([`crate::charpoly::berkowitz`]) on the Jacobian without y and ẏ (or on
//!    K alone for an undamped [[0, I], [K, 0]], as the floating route does).
//!
//! A floating coefficient c̃_k then carries the bound |c̃_k − m_k| + r_k
//! ([`coefficient_errors`]), whatever route computed it. What the bound
//! does not cover: the parameters, a design's literal numbers and its
//! masses are taken as the doubles they are (the masses evaluated once, in
//! double precision), and libm's elementary functions as within 4 ulp.
//! The built-in MM sail computes sin φ, cos φ and ε(1 − ε) once in double
//! precision, outside the scalar: their rounding is not covered either
//! (its design twin, `data/designs/mm.toml`, is enclosed without this gap).
//!
//! How tight: the ball around the equilibrium dominates. Its residual
//! F(z̃) is exactly 0 for a symmetric sail, but its balls cannot cancel
//! (the mirrors' two equal terms each carry their radius), so ρ ≈ |F′⁻¹|
//! times a few roundings: for the MM sail at the defaults ρ ≈ 1e-13 and
//! the bounds are about 1e-11 of the coefficients, while the floating
//! coefficients are within 1e-14. The commands do not use these bounds
//! yet; a residual evaluated in higher precision would bring ρ to the
//! rounding of z̃ itself.

use crate::charpoly::berkowitz;
use crate::error::ModelError;
use crate::linearise::{check_cyclic, even_in_lambda, stiffness_block, without_cyclic};
use crate::sail::Sail;
use nalgebra::{DMatrix, SVector};
use num_dual::{jacobian, DualSVec};
use sailstab_poly::ball::Ball;

/// f(z) and J = ∂f/∂z over the ball state `z`, in balls.
pub fn jacobian_in_balls<S: Sail<N>, const N: usize>(
    sail: &S,
    z: &[Ball; N],
) -> ([Ball; N], [[Ball; N]; N]) {
    let g = |v: SVector<DualSVec<Ball, N>, N>| {
        let zd: [DualSVec<Ball, N>; N] = std::array::from_fn(|i| v[i]);
        SVector::from(sail.rhs(&zd))
    };
    let (f, j) = jacobian(g, &SVector::from(*z));
    (
        std::array::from_fn(|i| f[i]),
        std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)])),
    )
}

/// The Jacobian over a ball Z = z̃ ± ρ proven to hold the equilibrium near
/// `z` (Krawczyk's test, step 1 of the module); Err where the test fails.
pub fn equilibrium_jacobian<S: Sail<N>, const N: usize>(
    sail: &S,
    z: &[f64; N],
) -> Result<[[Ball; N]; N], ModelError> {
    let y = sail.cyclic();
    let unknowns: Vec<usize> = (0..N / 2).filter(|&i| i != y).collect();
    let m = unknowns.len();
    let at = |rho: f64| -> [Ball; N] {
        std::array::from_fn(|i| {
            if unknowns.contains(&i) {
                Ball::new(z[i], rho)
            } else {
                Ball::exact(z[i])
            }
        })
    };
    let (f, j) = jacobian_in_balls(sail, &at(0.0));
    let residual: Vec<Ball> = unknowns.iter().map(|&u| f[N / 2 + u]).collect();
    if residual.iter().all(|b| b.mid() == 0.0 && b.rad() == 0.0) {
        // F(z̃) = 0 exactly: z̃ is the equilibrium.
        return Ok(j);
    }
    let fails = || ModelError::NotEnclosed("Krawczyk's test fails at the equilibrium");
    let mid = DMatrix::from_fn(m, m, |r, c| j[N / 2 + unknowns[r]][unknowns[c]].mid());
    let y_inv = mid.try_inverse().ok_or_else(fails)?;
    let yb = |r: usize, c: usize| Ball::exact(y_inv[(r, c)]);
    let step: Vec<Ball> = (0..m)
        .map(|r| (0..m).fold(Ball::exact(0.0), |s, c| s + yb(r, c) * residual[c]))
        .collect();
    let delta = step.iter().map(Ball::mag_upper).fold(0.0, f64::max);
    for factor in [1.0 + 1e-6, 2.0, 16.0] {
        let rho = (delta * factor).next_up();
        let (_, jz) = jacobian_in_balls(sail, &at(rho));
        let holds = (0..m).all(|r| {
            let spread = (0..m).fold(0.0f64, |s, c| {
                let yj = (0..m).fold(Ball::exact(0.0), |s, k| {
                    s + yb(r, k) * jz[N / 2 + unknowns[k]][unknowns[c]]
                });
                let entry = Ball::exact(if r == c { 1.0 } else { 0.0 }) - yj;
                (s + (entry.mag_upper() * rho).next_up()).next_up()
            });
            (step[r].mag_upper() + spread).next_up() <= rho
        });
        if holds {
            return Ok(jz);
        }
    }
    Err(fails())
}

/// Balls holding the exact coefficients of the monic non-trivial factor of
/// det(λI − J*) (descending, as [`crate::linearise::Linearisation::char_poly`]),
/// from the Newton equilibrium `z` (steps 1–3 of the module).
pub fn char_poly_enclosure<S: Sail<N>, const N: usize>(
    sail: &S,
    z: &[f64; N],
) -> Result<Vec<Ball>, ModelError> {
    let j = equilibrium_jacobian(sail, z)?;
    let (y, vy) = (sail.cyclic(), N / 2 + sail.cyclic());
    check_cyclic(&j, y, vy)?;
    let reduced = without_cyclic(&j, y, vy);
    Ok(match stiffness_block(&reduced) {
        // det(λ²I − K): the odd coefficients exact zeros.
        Some(k) => even_in_lambda(&berkowitz(&k)),
        None => berkowitz(&reduced),
    })
}

/// Upper bounds on |c̃_k − c_k| for floating coefficients `c` of the
/// polynomial the balls `enclosure` hold (same length).
pub fn coefficient_errors(c: &[f64], enclosure: &[Ball]) -> Vec<f64> {
    c.iter()
        .zip(enclosure)
        .map(|(&x, b)| b.distance_bound(x))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linearise::linearise;
    use crate::ma::{MaSail, DEFAULT};
    use crate::mm::{MmSail, MmSpec};

    /// The enclosure holds the floating coefficients of both routes, MM's
    /// (equilibrium exact in floating point, Krawczyk's ball around it) and
    /// MA's (equilibrium from Newton), with radii far below the
    /// coefficients (1e-8 of them: see the comment on MM's).
    #[test]
    fn the_enclosure_holds_both_routes_coefficients() {
        let mm = MmSail(MmSpec::default().resolve().unwrap());
        let lin = linearise(&mm).unwrap();
        let z: [f64; 8] = std::array::from_fn(|i| lin.equilibrium.state[i]);
        let balls = char_poly_enclosure(&mm, &z).unwrap();
        let closed = mm.closed_form_char_poly();
        for ((b, &ad), &cf) in balls.iter().zip(&lin.char_poly).zip(&closed) {
            // The closed form is a few roundings from the exact value; the
            // AD route's cancellation costs more (its bound says how much).
            assert!(
                (b.mid() - cf).abs() <= b.rad() + 8.0 * f64::EPSILON * cf.abs(),
                "{b}: {cf}"
            );
            // Loose: the ball around the equilibrium (its residual's balls
            // cancel nothing, ρ ≈ 1e-13) dominates the radii, not rounding.
            assert!(b.distance_bound(ad) <= 1e-8 * b.mid().abs(), "{b}: {ad}");
            assert!(b.rad() <= 1e-8 * b.mid().abs(), "{b}");
        }
        let ma = MaSail(DEFAULT);
        let lin = linearise(&ma).unwrap();
        let z: [f64; 8] = std::array::from_fn(|i| lin.equilibrium.state[i]);
        let balls = char_poly_enclosure(&ma, &z).unwrap();
        for (b, &ad) in balls.iter().zip(&lin.char_poly) {
            assert!(
                b.distance_bound(ad) <= 1e-10 * b.mid().abs().max(1.0),
                "{b}: {ad}"
            );
            assert!(b.rad() <= 1e-10 * b.mid().abs().max(1.0), "{b}");
        }
        let errors = coefficient_errors(&lin.char_poly, &balls);
        assert!(errors.iter().zip(&balls).all(|(e, b)| *e >= b.rad()));
    }

    /// A design's enclosure (unfolded reference route) holds the compiled
    /// route's coefficients of the same sail, and the hand-typed MM
    /// sail's closed form within its radius and their rounding.
    #[test]
    fn a_design_is_enclosed_through_its_reference_route() {
        use crate::any::{AnySail, Model, SailSpec};
        use crate::design::file::Design;
        use std::sync::Arc;
        let path = format!("{}/../../data/designs/mm.toml", env!("CARGO_MANIFEST_DIR"));
        let design = Design::parse(&std::fs::read_to_string(path).unwrap()).unwrap();
        let sail = SailSpec::design(Arc::new(design)).resolve().unwrap();
        let p = sail.linearise().unwrap().char_poly;
        let errors = sail.char_poly_errors(&p).unwrap();
        let mm = SailSpec::new(Model::Mm).resolve().unwrap();
        let closed = mm.char_poly(crate::any::CharPolyRoute::ClosedForm).unwrap();
        assert!(matches!(sail, AnySail::Design(_)));
        for ((&c, &e), &cf) in p.iter().zip(&errors).zip(&closed) {
            assert!(e <= 1e-8 * c.abs().max(1.0), "{c} ± {e}");
            assert!(
                (c - cf).abs() <= e + 8.0 * f64::EPSILON * cf.abs(),
                "{c} ± {e} vs {cf}"
            );
        }
    }

    /// data/designs/mm-pendulum.toml against an independent derivation
    /// (tools/derivations/mm_pendulum_reference.py: SymPy, mpmath at 60
    /// digits, data/mm_pendulum_reference.json): at each point the bounds
    /// hold the true coefficients, and every true root lies in a disc of
    /// the polynomial within those bounds.
    #[test]
    fn the_bounds_hold_the_pendulum_sails_true_coefficients_and_roots() {
        use crate::any::SailSpec;
        use crate::design::file::Design;
        use sailstab_poly::poly::Poly;
        use std::sync::Arc;
        let root = format!("{}/../..", env!("CARGO_MANIFEST_DIR"));
        let design = Design::parse(
            &std::fs::read_to_string(format!("{root}/data/designs/mm-pendulum.toml")).unwrap(),
        )
        .unwrap();
        let design = Arc::new(design);
        let reference: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(format!("{root}/data/mm_pendulum_reference.json")).unwrap(),
        )
        .unwrap();
        let number = |v: &serde_json::Value| v.as_str().unwrap().parse::<f64>().unwrap();
        let points = reference["points"].as_array().unwrap();
        assert_eq!(points.len(), 4);
        for point in points {
            let mut spec = SailSpec::design(design.clone());
            for (name, value) in point["params"].as_object().unwrap() {
                spec = spec.with(name, value.as_f64().unwrap()).unwrap();
            }
            let sail = spec.resolve().unwrap();
            let p = sail.linearise().unwrap().char_poly;
            let errors = sail.char_poly_errors(&p).unwrap();
            let truth: Vec<f64> = point["char_poly"]
                .as_array()
                .unwrap()
                .iter()
                .map(number)
                .collect();
            assert_eq!(truth.len(), p.len());
            for ((&c, &e), &t) in p.iter().zip(&errors).zip(&truth) {
                // The 30-digit reference itself is within 1e-29 of the truth.
                assert!((c - t).abs() <= e, "{c} ± {e:e} misses the true {t}");
            }
            let roots = Poly::with_errors(&p, &errors).unwrap().roots().unwrap();
            for z in point["roots"].as_array().unwrap() {
                let z = num_complex::Complex64::new(number(&z[0]), number(&z[1]));
                let inside = roots
                    .roots
                    .iter()
                    .any(|r| (r.value() - z).norm() <= r.radius);
                assert!(
                    inside,
                    "the true root {z} lies in no disc: {:?}",
                    roots.roots
                );
            }
        }
    }
}
