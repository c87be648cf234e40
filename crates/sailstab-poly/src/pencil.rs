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

/// A double root of the family: p_t has a root of multiplicity ≥ 2 at λ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoubleRoot {
    /// The root of W (with its guaranteed radius as a root of W).
    pub lambda: Root,
    /// The parameter value t = −A(λ)/B(λ).
    pub t: f64,
}

/// The real double roots λ of A + tB (λ real, t real and finite), from the
/// real roots of W = A′B − AB′. `a`, `b` are descending coefficient lists.
///
/// ```
/// use sailstab_poly::pencil::real_double_roots;
/// // λ² + tλ + 1: double root λ = −1 at t = 2 and λ = 1 at t = −2.
/// let d = real_double_roots(&[1.0, 0.0, 1.0], &[1.0, 0.0]).unwrap();
/// assert_eq!(d.len(), 2);
/// let t2 = d.iter().find(|x| x.t > 0.0).unwrap();
/// assert!((t2.t - 2.0).abs() < 1e-12 && (t2.lambda.re + 1.0).abs() < 1e-12);
/// ```
pub fn real_double_roots(a: &[f64], b: &[f64]) -> Result<Vec<DoubleRoot>, PolyError> {
    let w = sub(&mul(&derivative(a), b), &mul(a, &derivative(b)));
    let w = Poly::new(&w)?;
    let (pa, pb) = (Poly::new(a)?, Poly::new(b)?);
    let roots = w.roots()?;
    Ok(roots
        .roots
        .into_iter()
        .filter(|r| r.im == 0.0)
        .filter_map(|r| {
            let bl = pb.eval(r.re);
            let t = -pa.eval(r.re) / bl;
            (bl != 0.0 && t.is_finite()).then_some(DoubleRoot { lambda: r, t })
        })
        .collect())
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

    #[test]
    fn damped_oscillator_critical_damping() {
        // λ² + Γλ + ω² with ω = 3: critical damping at Γ = 6, λ = −3.
        let d = real_double_roots(&[1.0, 0.0, 9.0], &[1.0, 0.0]).unwrap();
        let c = d.iter().find(|x| x.t > 0.0).unwrap();
        assert!((c.t - 6.0).abs() < 1e-12 && (c.lambda.re + 3.0).abs() < 1e-12);
    }
}
