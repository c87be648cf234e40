//! Rigorous enclosures of the characteristic polynomial: balls that hold
//! the exact coefficients of det(λI − J*)/λ², J* the exact Jacobian at the
//! exact relative equilibrium, for the parameters as the doubles they are.
//!
//! Three steps, each in double-double ball arithmetic
//! ([`sailstab_poly::ball::dd`]: midpoints of about 106 bits, rigorous
//! radii):
//!
//! 1. **The equilibrium.** The Newton solution z̃ of the accelerations F of
//!    the non-cyclic coordinates at rest, refined by three Newton steps with
//!    F evaluated in double-double, then Krawczyk's test (Krawczyk 1969;
//!    Moore, Kearfott & Cloud, *Introduction to Interval Analysis*, §8.2):
//!    with Y ≈ F′(z̃)⁻¹ and Z = z̃ ± ρ, if |Y F(z̃)| + |I − Y F′(Z)| ρ ≤ ρ
//!    componentwise, then Z holds a zero of F.
//! 2. **The Jacobian.** The model's generic right-hand side
//!    ([`Sail::rhs_exact`]: every parameter-derived constant in the scalar)
//!    on num-dual's `DualSVec<DdBall, N>` over Z: every entry encloses
//!    ∂f/∂z at every point of Z, the exact equilibrium's among them.
//! 3. **The polynomial.** Berkowitz's division-free recursion
//!    ([`crate::charpoly::berkowitz`]) on the Jacobian without y and ẏ (or on
//!    K alone for an undamped [[0, I], [K, 0]], as the floating route does).
//!
//! A floating coefficient c̃_k then carries the bound |c̃_k − m_k| + r_k
//! ([`coefficient_errors`]), whatever route computed it (a recomputation in
//! double-double with a proven bound). The radii r_k are about 2⁻¹⁰⁶ times
//! the computation's amplification (1e-25 of the coefficients for the
//! shipped sails, cancellation included), so the bound is the floating
//! coefficient's actual error to many digits: for mm-pendulum.toml against
//! its 60-digit reference, bound − error ≤ 1.1e-24 while the errors are
//! 2.5e-16…2.8e-15. A bound in double-precision balls instead overestimates
//! by the amplification at 2⁻⁵³ (1e5–1e7 here: balls cancel nothing).
//!
//! What the bound does not cover: the parameters, a design's literal
//! numbers and its masses are taken as the doubles they are (a design's
//! masses evaluated once, in double precision, as the design route does),
//! and the functions [`sailstab_poly::ball::dd`] sends through double
//! balls are enclosed at double precision (rigorous, looser).

use crate::charpoly::berkowitz;
use crate::error::ModelError;
use crate::linearise::{check_cyclic, even_in_lambda, stiffness_block, without_cyclic};
use crate::sail::{Sail, Scalar};
use nalgebra::{DMatrix, SVector};
use num_dual::{jacobian, DualSVec};
use sailstab_poly::ball::dd::DdBall;
use sailstab_poly::ball::Ball;

/// The ball arithmetic an enclosure runs in: [`DdBall`] for bounds that
/// are the floating coefficients' errors to many digits, [`Ball`] for
/// quick ones (the equilibrium's ball then dominates: radii about 1e-11
/// of the coefficients for the MM sail, some 5× cheaper).
pub trait EnclosureBall: Scalar + PartialEq + std::fmt::Debug + 'static {
    /// The Newton steps that refine the floating equilibrium in this
    /// arithmetic before Krawczyk's test (none where the midpoint is a
    /// double: the floating Newton solution is as good as it gets).
    const NEWTON_STEPS: usize;
    /// x as a ball of radius 0.
    fn exact(x: f64) -> Self;
    /// The ball of `self`'s midpoint and radius `rho`.
    fn around(&self, rho: f64) -> Self;
    /// The ball's midpoint as a ball of radius 0.
    fn centre(&self) -> Self;
    /// An upper bound on every |x| in the ball.
    fn magnitude(&self) -> f64;
    /// An upper bound on |x − y| for every y in the ball.
    fn distance_to(&self, x: f64) -> f64;
}

impl EnclosureBall for DdBall {
    const NEWTON_STEPS: usize = 3;
    fn exact(x: f64) -> Self {
        DdBall::exact(x)
    }
    fn around(&self, rho: f64) -> Self {
        let (hi, lo) = self.mid_dd();
        DdBall::new(hi, lo, rho)
    }
    fn centre(&self) -> Self {
        self.center()
    }
    fn magnitude(&self) -> f64 {
        self.mag_upper()
    }
    fn distance_to(&self, x: f64) -> f64 {
        self.distance_bound(x)
    }
}

impl EnclosureBall for Ball {
    const NEWTON_STEPS: usize = 0;
    fn exact(x: f64) -> Self {
        Ball::exact(x)
    }
    fn around(&self, rho: f64) -> Self {
        Ball::new(self.mid(), rho)
    }
    fn centre(&self) -> Self {
        Ball::exact(self.mid())
    }
    fn magnitude(&self) -> f64 {
        self.mag_upper()
    }
    fn distance_to(&self, x: f64) -> f64 {
        self.distance_bound(x)
    }
}

/// f(z) and J = ∂f/∂z over the ball state `z`, in balls.
pub fn jacobian_in_balls<B: EnclosureBall, S: Sail<N>, const N: usize>(
    sail: &S,
    z: &[B; N],
) -> ([B; N], [[B; N]; N]) {
    let g = |v: SVector<DualSVec<B, N>, N>| {
        let zd: [DualSVec<B, N>; N] = std::array::from_fn(|i| v[i]);
        SVector::from(sail.rhs_exact(&zd))
    };
    let (f, j) = jacobian(g, &SVector::from(*z));
    (
        std::array::from_fn(|i| f[i]),
        std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)])),
    )
}

/// Σ_c Y[r][c] v[c] in balls, Y exact doubles.
fn apply<B: EnclosureBall>(y: &DMatrix<f64>, v: &[B]) -> Vec<B> {
    (0..v.len())
        .map(|r| (0..v.len()).fold(B::exact(0.0), |s, c| s + B::exact(y[(r, c)]) * v[c]))
        .collect()
}

/// The Jacobian over a ball Z = z̃ ± ρ proven to hold the equilibrium near
/// `z` (step 1 of the module): z̃ is `z` refined by
/// [`EnclosureBall::NEWTON_STEPS`] Newton steps in the balls' arithmetic,
/// then Krawczyk's test; Err where it fails.
pub fn equilibrium_jacobian<B: EnclosureBall, S: Sail<N>, const N: usize>(
    sail: &S,
    z: &[f64; N],
) -> Result<[[B; N]; N], ModelError> {
    let y = sail.cyclic();
    let unknowns: Vec<usize> = (0..N / 2).filter(|&i| i != y).collect();
    let m = unknowns.len();
    let fails = || ModelError::NotEnclosed("Krawczyk's test fails at the equilibrium");
    let mut centre: [B; N] = std::array::from_fn(|i| B::exact(z[i]));
    let at = |centre: &[B; N], rho: f64| -> [B; N] {
        std::array::from_fn(|i| {
            if unknowns.contains(&i) {
                centre[i].around(rho)
            } else {
                centre[i]
            }
        })
    };
    let residual_at = |centre: &[B; N]| -> Vec<B> {
        let f = sail.rhs_exact(centre);
        unknowns.iter().map(|&u| f[N / 2 + u]).collect()
    };
    // Y from the floating Jacobian: any matrix serves Krawczyk's test.
    let (_, j) = sail.jacobian(z);
    let mid = DMatrix::from_fn(m, m, |r, c| j[N / 2 + unknowns[r]][unknowns[c]]);
    let y_inv = mid.try_inverse().ok_or_else(fails)?;
    // Newton in double-double: each step gains about the digits a double
    // step would (|I − Y F′| is of rounding size), three reach 2⁻¹⁰⁶.
    let mut residual = residual_at(&centre);
    for _ in 0..B::NEWTON_STEPS {
        if residual.iter().all(|b| *b == B::exact(0.0)) {
            // F(z̃) = 0 exactly: z̃ is the equilibrium.
            return Ok(jacobian_in_balls(sail, &centre).1);
        }
        let step = apply(&y_inv, &residual);
        for (k, &u) in unknowns.iter().enumerate() {
            centre[u] = (centre[u] - step[k]).centre();
        }
        residual = residual_at(&centre);
    }
    if residual.iter().all(|b| *b == B::exact(0.0)) {
        return Ok(jacobian_in_balls(sail, &centre).1);
    }
    let step = apply(&y_inv, &residual);
    let delta = step.iter().map(B::magnitude).fold(0.0, f64::max);
    let floor = f64::MIN_POSITIVE;
    for factor in [1.0 + 1e-6, 2.0, 16.0] {
        let rho = (delta * factor).max(floor).next_up();
        let (_, jz) = jacobian_in_balls(sail, &at(&centre, rho));
        let holds = (0..m).all(|r| {
            let spread = (0..m).fold(0.0f64, |s, c| {
                let yj = (0..m).fold(B::exact(0.0), |s, k| {
                    s + B::exact(y_inv[(r, k)]) * jz[N / 2 + unknowns[k]][unknowns[c]]
                });
                let entry = B::exact(if r == c { 1.0 } else { 0.0 }) - yj;
                (s + (entry.magnitude() * rho).next_up()).next_up()
            });
            (step[r].magnitude() + spread).next_up() <= rho
        });
        if holds {
            return Ok(jz);
        }
    }
    Err(fails())
}

/// Balls holding the exact coefficients of the monic non-trivial factor of
/// det(λI − J*) (descending, as [`crate::linearise::Linearisation::char_poly`]),
/// from the Newton equilibrium `z` (steps 1–3 of the module), in the
/// arithmetic `B`.
pub fn char_poly_enclosure<B: EnclosureBall, S: Sail<N>, const N: usize>(
    sail: &S,
    z: &[f64; N],
) -> Result<Vec<B>, ModelError> {
    let j = equilibrium_jacobian::<B, S, N>(sail, z)?;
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
pub fn coefficient_errors<B: EnclosureBall>(c: &[f64], enclosure: &[B]) -> Vec<f64> {
    c.iter()
        .zip(enclosure)
        .map(|(&x, b)| b.distance_to(x))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linearise::linearise;
    use crate::ma::{MaSail, DEFAULT};
    use crate::mm::{MmSail, MmSpec};

    /// The enclosure holds MM's closed form within its rounding and bounds
    /// the AD route's error of both MM (equilibrium exact in floating
    /// point) and MA (equilibrium from Newton), with radii at double-double
    /// level: the bounds are the floating coefficients' errors.
    #[test]
    fn the_enclosure_holds_both_routes_coefficients() {
        let mm = MmSail::new(MmSpec::default().resolve().unwrap());
        let lin = linearise(&mm).unwrap();
        let z: [f64; 8] = std::array::from_fn(|i| lin.equilibrium.state[i]);
        let balls: Vec<DdBall> = char_poly_enclosure(&mm, &z).unwrap();
        let closed = mm.closed_form_char_poly();
        for ((b, &ad), &cf) in balls.iter().zip(&lin.char_poly).zip(&closed) {
            // The closed form is a few roundings from the exact value; the
            // AD route's cancellation costs more (its bound says how much).
            assert!(
                (b.mid() - cf).abs() <= b.rad() + 8.0 * f64::EPSILON * cf.abs(),
                "{b}: {cf}"
            );
            assert!(b.distance_bound(ad) <= 1e-13 * b.mid().abs(), "{b}: {ad}");
            assert!(b.rad() <= 1e-22 * b.mid().abs(), "{b}");
        }
        let ma = MaSail(DEFAULT);
        let lin = linearise(&ma).unwrap();
        let z: [f64; 8] = std::array::from_fn(|i| lin.equilibrium.state[i]);
        let balls: Vec<DdBall> = char_poly_enclosure(&ma, &z).unwrap();
        for (b, &ad) in balls.iter().zip(&lin.char_poly) {
            assert!(
                b.distance_bound(ad) <= 1e-13 * b.mid().abs().max(1.0),
                "{b}: {ad}"
            );
            assert!(b.rad() <= 1e-22 * b.mid().abs().max(1.0), "{b}");
        }
        let errors = coefficient_errors(&lin.char_poly, &balls);
        assert!(errors.iter().zip(&balls).all(|(e, b)| *e >= b.rad()));
    }

    /// MM's closed form in balls ([`crate::mm::lambda_enclosure`]) and the
    /// enclosure through the Jacobian of the equations both hold the exact
    /// coefficients, so they meet, at random parameters, to about 1e-24 of
    /// the coefficients: the closed form is the equations' polynomial to
    /// that many digits (a wrong term, even one of 1e-16, would part them).
    #[test]
    fn mms_closed_form_in_balls_meets_the_enclosure_of_its_equations() {
        use crate::mm::{lambda_enclosure, phi_min, MmParams};
        let mut s = sailstab_testkit::Stream::new(41);
        let mut widest = 0.0f64;
        for _ in 0..40 {
            let (d, e) = (0.5 * s.unit(), 0.05 + 0.9 * s.unit());
            let phi = phi_min(d, e) * (0.8 + 0.5 * s.unit()).min(1.9);
            let phi = phi.min(1.5);
            let p = MmParams::new(d, e, phi, 0.02 * s.unit(), 0.1 * s.unit()).unwrap();
            let mm = MmSail::new(p);
            let lin = linearise(&mm).unwrap();
            let z: [f64; 8] = std::array::from_fn(|i| lin.equilibrium.state[i]);
            let through_jacobian: Vec<DdBall> = char_poly_enclosure(&mm, &z).unwrap();
            let closed = lambda_enclosure::<DdBall>(&p);
            for (i, b) in through_jacobian[1..].iter().rev().enumerate() {
                let apart = (*b - closed[i]).mag_lower();
                assert_eq!(apart, 0.0, "Λ{i}: {b} and {} are disjoint", closed[i]);
                let scale = b.mid().abs().max(1e-300);
                widest = widest.max(b.rad().max(closed[i].rad()) / scale);
            }
        }
        assert!(widest <= 1e-24, "radius {widest:e} of the coefficient");
    }
}
