//! Double roots of an affine family p_t(λ) = A(λ) + t·B(λ) of real
//! polynomials (the sail polynomials are affine in the damping Γ).
//!
//! λ is a double root of p_t iff A(λ) + tB(λ) = 0 and A′(λ) + tB′(λ) = 0.
//! Eliminating t = −A(λ)/B(λ) leaves one polynomial equation
//!
//! $$ W(\lambda) = A'(\lambda)B(\lambda) - A(\lambda)B'(\lambda) = 0, $$
//!
//! so every double root, for every t, is a root of W: the exceptional points
//! along the family are found all at once, with the root finder's guarantee,
//! not by scanning t.

use crate::error::PolyError;
use crate::poly::Poly;
use crate::roots::Root;

/// Product of two descending coefficient lists.
fn mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// Difference a − b of descending lists, aligned at the constant term.
fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    (0..n)
        .map(|i| {
            let ai = (i + a.len()).checked_sub(n).map_or(0.0, |k| a[k]);
            let bi = (i + b.len()).checked_sub(n).map_or(0.0, |k| b[k]);
            ai - bi
        })
        .collect()
}

/// Descending coefficients of the derivative.
fn derivative(a: &[f64]) -> Vec<f64> {
    let n = a.len() - 1;
    if n == 0 {
        return vec![0.0];
    }
    a[..n]
        .iter()
        .enumerate()
        .map(|(i, &c)| c * (n - i) as f64)
        .collect()
}

/// How the two roots meeting at a double root part as t moves from t₀.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Meeting {
    /// B(λ₀) ≠ 0: p ≈ ½p″(λ₀)(λ − λ₀)² + (t − t₀)B(λ₀), so the roots part
    /// like √|t − t₀| (splitting exponent ½): the generic double root, an
    /// exceptional point of the family.
    Branch,
    /// B(λ₀) = 0 = A(λ₀): λ₀ is a root for every t (a common factor of A
    /// and B), met at t₀ by a root that moves with t; they part linearly
    /// (exponent 1). Not an exceptional point: two branches crossing.
    Crossing,
}

/// A double root of the family: p_t has a root of multiplicity ≥ 2 at λ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoubleRoot {
    /// The double root (with its guaranteed radius as a root of W, or, at
    /// a crossing, as the common root of A and B).
    pub lambda: Root,
    /// The parameter value t = −A(λ)/B(λ) (at a crossing, the same with the
    /// common factor divided out).
    pub t: f64,
    pub meeting: Meeting,
}

/// Whether |p(x)| is within what evaluation rounding and the uncertainty
/// `radius` of x can explain.
fn vanishes(p: &Poly, x: f64, radius: f64) -> bool {
    let z = num_complex::Complex64::new(x, 0.0);
    let (v, bound) = p.eval_with_bound(z);
    let (_, dv) = p.eval_with_derivative(z);
    v.norm() <= 4.0 * bound + 2.0 * radius * dv.norm()
}

/// a / (λ − x) by synthetic division (the remainder dropped).
fn deflate(a: &[f64], x: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(a.len().saturating_sub(1));
    let mut acc = 0.0;
    for &c in &a[..a.len() - 1] {
        acc = acc * x + c;
        out.push(acc);
    }
    out
}

/// x refined by Newton's method on p (a simple root of p near x): to
/// rounding, or `x` itself where Newton does not settle nearby.
fn refine(p: &Poly, x: f64, radius: f64) -> f64 {
    let mut y = x;
    for _ in 0..30 {
        let (v, dv) = p.eval_with_derivative(num_complex::Complex64::new(y, 0.0));
        if dv.re == 0.0 {
            break;
        }
        let step = v.re / dv.re;
        y -= step;
        if (y - x).abs() > 4.0 * radius.max(f64::EPSILON * x.abs()) {
            return x;
        }
        if step.abs() <= 2.0 * f64::EPSILON * y.abs() {
            return y;
        }
    }
    y
}

/// The real double roots λ of A + tB (λ real, t real and finite), from the
/// real roots of W = A′B − AB′, each with how its two roots part
/// ([`Meeting`]). `a`, `b` are descending coefficient lists.
///
/// ```
/// use sailstab_poly::pencil::{real_double_roots, Meeting};
/// // λ² + tλ + 1: double root λ = −1 at t = 2 and λ = 1 at t = −2.
/// let d = real_double_roots(&[1.0, 0.0, 1.0], &[1.0, 0.0]).unwrap();
/// assert_eq!(d.len(), 2);
/// let t2 = d.iter().find(|x| x.t > 0.0).unwrap();
/// assert!((t2.t - 2.0).abs() < 1e-12 && (t2.lambda.re + 1.0).abs() < 1e-12);
/// assert_eq!(t2.meeting, Meeting::Branch);
/// ```
pub fn real_double_roots(a: &[f64], b: &[f64]) -> Result<Vec<DoubleRoot>, PolyError> {
    let w = sub(&mul(&derivative(a), b), &mul(a, &derivative(b)));
    let w = Poly::new(&w)?;
    let (pa, pb) = (Poly::new(a)?, Poly::new(b)?);
    let roots = w.roots()?;
    let mut out = Vec::new();
    for r in roots.roots.into_iter().filter(|r| r.im == 0.0) {
        let common = vanishes(&pb, r.re, r.radius) && vanishes(&pa, r.re, r.radius);
        if !common {
            let bl = pb.eval(r.re);
            let t = -pa.eval(r.re) / bl;
            if bl != 0.0 && t.is_finite() {
                out.push(DoubleRoot {
                    lambda: r,
                    t,
                    meeting: Meeting::Branch,
                });
            }
            continue;
        }
        // A root of both A and B: refined as a simple root of B, then the
        // moving root meets it where A/(λ − λ₀) + t B/(λ − λ₀) vanishes.
        let x = refine(&pb, r.re, r.radius);
        let (a1, b1) = (deflate(a, x), deflate(b, x));
        let (pa1, pb1) = (Poly::new(&a1)?, Poly::new(&b1)?);
        let bl = pb1.eval(x);
        let t = -pa1.eval(x) / bl;
        if bl != 0.0 && t.is_finite() {
            let radius = 4.0 * f64::EPSILON * x.abs().max(f64::MIN_POSITIVE);
            out.push(DoubleRoot {
                lambda: Root {
                    re: x,
                    im: 0.0,
                    radius: radius.max((x - r.re).abs()),
                    multiplicity: r.multiplicity,
                },
                t,
                meeting: Meeting::Crossing,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn list_algebra() {
        assert_eq!(mul(&[1.0, 1.0], &[1.0, -1.0]), vec![1.0, 0.0, -1.0]);
        assert_eq!(sub(&[1.0, 0.0, 0.0], &[2.0, 3.0]), vec![1.0, -2.0, -3.0]);
        assert_eq!(derivative(&[3.0, 2.0, 1.0]), vec![6.0, 2.0]);
    }

    /// (λ + 1)(λ² + tλ + 9): λ = −1 for every t, met by λ² + tλ + 9 at
    /// t = 10 (1 − 10 + 9 = 0): a crossing; the branch point at t = 6
    /// (λ = −3) is an exceptional point.
    #[test]
    fn a_crossing_is_told_from_a_branch_point() {
        let a = mul(&[1.0, 1.0], &[1.0, 0.0, 9.0]);
        let b = mul(&[1.0, 1.0], &[1.0, 0.0]);
        let d = real_double_roots(&a, &b).unwrap();
        let branch = d
            .iter()
            .find(|x| x.meeting == Meeting::Branch && x.t > 0.0)
            .unwrap();
        assert!((branch.t - 6.0).abs() < 1e-12 && (branch.lambda.re + 3.0).abs() < 1e-12);
        let crossing = d.iter().find(|x| x.meeting == Meeting::Crossing).unwrap();
        assert!((crossing.t - 10.0).abs() < 1e-12, "{crossing:?}");
        assert!((crossing.lambda.re + 1.0).abs() < 1e-15, "{crossing:?}");
    }

    #[test]
    fn damped_oscillator_critical_damping() {
        // λ² + Γλ + ω² with ω = 3: critical damping at Γ = 6, λ = −3.
        let d = real_double_roots(&[1.0, 0.0, 9.0], &[1.0, 0.0]).unwrap();
        let c = d.iter().find(|x| x.t > 0.0).unwrap();
        assert!((c.t - 6.0).abs() < 1e-12 && (c.lambda.re + 3.0).abs() < 1e-12);
    }
}
