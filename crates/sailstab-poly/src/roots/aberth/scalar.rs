//! The Gauss–Seidel form of Aberth's iteration, one approximation at a time,
//! with overflow-safe moduli: for polynomials whose roots or values leave
//! the range of the lane form ([`super::lanes`]).

use super::{direction, AberthResult};
use crate::error::PolyError;
use crate::poly::Poly;
use crate::roots::RootParams;
use num_complex::Complex64;

/// Aberth's iteration from the distinct approximations `z`: each z_k moves
/// by w_k = p/(p′ − p s_k), s_k = Σ_{j≠k} 1/(z_k − z_j), with the newest
/// values of the others.
pub fn iterate(
    p: &Poly,
    mut z: Vec<Complex64>,
    params: &RootParams,
) -> Result<AberthResult, PolyError> {
    let n = z.len();
    let mut done: smallvec::SmallVec<[bool; crate::simd::MAX_DEGREE]> =
        smallvec::smallvec![false; n];
    for iteration in 1..=params.max_iterations {
        for k in 0..n {
            if done[k] {
                continue;
            }
            // Goertzel's recurrence loses accuracy near the real axis (the
            // quadratic has a near-double root there): complex Horner there.
            let (v, dp, e) = if z[k].im.abs() >= 0.25 * z[k].re.abs() {
                p.eval_real_quadratic(z[k])
            } else {
                p.eval_all(z[k])
            };
            // |p| ≤ e, without a square root where |p|² is representable.
            let v2 = v.norm_sqr();
            let below = if v2.is_finite() && v2 >= 1e-290 {
                v2 <= e * e
            } else {
                crate::poly::abs(v) <= e
            };
            if below {
                done[k] = true;
                continue;
            }
            let mut s = Complex64::new(0.0, 0.0);
            let mut nearest = f64::INFINITY;
            for (j, &zj) in z.iter().enumerate() {
                if j != k {
                    let d = z[k] - zj;
                    let d2 = d.norm_sqr();
                    nearest = nearest.min(d2);
                    s += d.conj() * d2.recip();
                }
            }
            // N/(1 − N s) with N = p/p′, as one division: p/(p′ − p s).
            let den = dp - v * s;
            let w = v * den.conj() * den.norm_sqr().recip();
            if !w.re.is_finite() || !w.im.is_finite() {
                // p′(z_k) = 0 or a collision: nudge and try again next sweep.
                let nudge = direction(k + 3) * (1e-8 * (1.0 + z[k].norm()));
                z[k] += nudge;
                continue;
            }
            z[k] -= w;
            // A correction at rounding level cannot be improved on either.
            // Nor, by cubic convergence, one below 1e-8 |z| at a root at least
            // 1e-2 |z| from every other approximation: the error left is of
            // order |w|³/min|z − z_j|² ≤ 1e-20 |z| (warm starts along a fine
            // sweep stop after one correction instead of two).
            let w2 = w.norm_sqr();
            let z2 = z[k].norm_sqr();
            if w2 <= (4.0 * f64::EPSILON) * (4.0 * f64::EPSILON) * z2
                || (w2 <= 1e-16 * z2 && nearest >= 1e-4 * z2)
            {
                done[k] = true;
            }
        }
        if done.iter().all(|&d| d) {
            return Ok(AberthResult {
                roots: z,
                iterations: iteration,
            });
        }
    }
    Err(PolyError::NoConvergence {
        method: "Aberth iteration",
        iterations: params.max_iterations,
    })
}
