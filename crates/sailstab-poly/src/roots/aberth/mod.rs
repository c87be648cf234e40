//! Aberth–Ehrlich simultaneous iteration for all roots of a polynomial.
//!
//! Each approximation z_k moves by the Aberth correction
//!
//! $$ w_k = \frac{N_k}{1 - N_k \sum_{j\ne k} (z_k - z_j)^{-1}}, \qquad N_k = p(z_k)/p'(z_k), $$
//!
//! (Bini, "Numerical computation of polynomial zeros by means of Aberth's
//! method", Numer. Algorithms 13, 1996), in two forms: `lanes`, eight
//! approximations corrected at once in SIMD lanes (Jacobi order within a
//! block of eight, Gauss–Seidel across blocks), used whenever the
//! approximations stay within 1e±60 in modulus; and `scalar`, one at a time
//! in Gauss–Seidel order with overflow-safe moduli, for the rest. Many
//! polynomials of one degree go through `batch` instead: sixteen at a
//! time, one per lane, in Gauss–Seidel order. Starting
//! points lie on circles whose radii come from the Newton polygon of the
//! coefficient moduli (the upper convex hull of (i, log|a_i|)), so that roots
//! of very different magnitudes start near their own scale. An approximation
//! stops moving once |p(z_k)| is below the guaranteed bound on its evaluation
//! error: nothing more can be learnt from p there.

use crate::error::PolyError;
use crate::poly::Poly;
use crate::roots::params::{Kernel, RootParams};
use num_complex::Complex64;

pub(crate) mod batch;
mod lanes;
mod scalar;

pub use crate::roots::starts::initial_points;
pub(crate) use crate::roots::starts::initial_points_batch;

pub(crate) use lanes::Outcome;

/// Sweeps of the lane form before the scalar form takes over: cold starts
/// need 5–10, warm starts 1–3.
pub(crate) const LANE_SWEEPS: usize = 50;

/// How the iteration ended, and with what.
#[derive(Debug, Clone, PartialEq)]
pub struct AberthResult {
    /// One approximation per root (multiple roots appear repeatedly).
    pub roots: Vec<Complex64>,
    /// Sweeps taken.
    pub iterations: usize,
}

/// A unit direction for separating coincident approximations, varying with
/// `k`, from a table (no trigonometric call in the iteration).
fn direction(k: usize) -> Complex64 {
    let (re, im) = DIRECTIONS[k % DIRECTIONS.len()];
    Complex64::new(re, im)
}

/// The unit directions of [`direction`], shared with the lane form.
const DIRECTIONS: [(f64, f64); 8] = [
    (0.6, 0.8),
    (-0.8, 0.6),
    (0.28, -0.96),
    (-0.96, -0.28),
    (0.8, 0.6),
    (-0.6, 0.8),
    (0.96, -0.28),
    (-0.28, -0.96),
];

/// Replaces each point equal to an earlier one by `moved(k, z_k)`. There
/// are rarely any: they are looked for first without a branch per pair.
pub(crate) fn separate_coincident(
    z: &mut [Complex64],
    moved: impl Fn(usize, Complex64) -> Complex64,
) {
    let n = z.len();
    let mut any = false;
    for k in 1..n {
        for j in 0..k {
            any |= z[j] == z[k];
        }
    }
    if !any {
        return;
    }
    for k in 1..n {
        for j in 0..k {
            if z[j] == z[k] {
                z[k] = moved(k, z[k]);
            }
        }
    }
}

/// All roots of `p` (which must have p(0) ≠ 0 and degree ≥ 1) by Aberth's
/// method. Non-convergence within `max_iterations` sweeps is an error.
pub fn aberth(p: &Poly, params: &RootParams) -> Result<AberthResult, PolyError> {
    aberth_from(p, initial_points(p), params)
}

/// Aberth's method from the starting points `start` (one per root, e.g. the
/// roots of a neighbouring polynomial along a sweep; coincident points are
/// separated first). Falls back to the Newton-polygon start if `start` has
/// the wrong length.
pub fn aberth_from(
    p: &Poly,
    start: Vec<Complex64>,
    params: &RootParams,
) -> Result<AberthResult, PolyError> {
    let n = p.degree();
    let mut z = if start.len() == n {
        start
    } else {
        initial_points(p)
    };
    separate_coincident(&mut z, |k, zk| {
        zk + direction(k) * (1e-7 * (1.0 + zk.norm()))
    });
    if params.kernel == Kernel::Auto && lanes::in_range(p.coeffs(), &z) {
        let sweeps = params.max_iterations.min(LANE_SWEEPS);
        match lanes::iterate(p.coeffs(), &mut z, sweeps) {
            lanes::Outcome::Converged(iterations) => {
                return Ok(AberthResult {
                    roots: z,
                    iterations,
                })
            }
            // An approximation left the lanes' safe range, or the Jacobi
            // order did not settle (it can cycle where Gauss–Seidel does
            // not, e.g. at a few warm starts next to exceptional points):
            // start again in the scalar form from the Newton polygon.
            lanes::Outcome::NoConvergence | lanes::Outcome::OutOfRange => {
                z = initial_points(p);
            }
        }
    }
    scalar::iterate(p, z, params)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converges_on_a_quadratic() {
        let p = Poly::new(&[1.0, 0.0, 1.0]).unwrap();
        let r = aberth(&p, &RootParams::default()).unwrap();
        for z in r.roots {
            assert!(((z * z) + 1.0).norm() < 1e-15);
        }
    }
}
