//! Real polynomials in descending coefficient order, evaluated with a
//! guaranteed bound on the rounding error.

use crate::error::PolyError;
use num_complex::Complex64;

/// Unit roundoff u = 2⁻⁵³ of IEEE double precision.
pub const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// γ_k = k u / (1 − k u) (Higham, *Accuracy and Stability*, §3.1).
pub fn gamma(k: usize) -> f64 {
    let ku = k as f64 * UNIT_ROUNDOFF;
    ku / (1.0 - ku)
}

/// |z| as √(x² + y²), within 2u of the true modulus, several times faster
/// than `hypot`; where x² + y² would overflow or lose accuracy to underflow,
/// `hypot` itself.
#[inline]
pub fn abs(z: Complex64) -> f64 {
    let s = z.norm_sqr();
    if s.is_finite() && s >= 1e-290 {
        s.sqrt()
    } else {
        z.re.hypot(z.im)
    }
}

/// A real polynomial p(z) = a₀zⁿ + a₁zⁿ⁻¹ + … + aₙ, a₀ ≠ 0, stored in
/// descending powers (`coeffs()[0]` = a₀).
///
/// A polynomial may carry bounds on its coefficients' errors
/// ([`Poly::with_errors`]): it then stands for every polynomial within
/// them, and its roots' radii and verdicts hold for all of those.
#[derive(Debug, Clone, PartialEq)]
pub struct Poly {
    coeffs: Vec<f64>,
    /// |ã_i − a_i| ≤ errors[i] for the exact coefficients a_i; `None`:
    /// the coefficients are exact.
    errors: Option<Vec<f64>>,
}

impl Poly {
    /// Builds a polynomial from descending coefficients. Leading zeros are
    /// trimmed (so `[0, 1, -2]` is z − 2); an empty list, an all-zero list or
    /// a non-finite coefficient is an error.
    ///
    /// ```
    /// use sailstab_poly::poly::Poly;
    /// let p = Poly::new(&[0.0, 1.0, 0.0, -2.0]).unwrap();
    /// assert_eq!(p.degree(), 2);
    /// assert_eq!(p.coeffs(), &[1.0, 0.0, -2.0]);
    /// assert!(Poly::new(&[0.0, 0.0]).is_err());
    /// ```
    pub fn new(coeffs: &[f64]) -> Result<Poly, PolyError> {
        Poly::from_vec(coeffs.to_vec())
    }

    /// [`Poly::new`] taking ownership of the coefficients (no copy).
    ///
    /// ```
    /// use sailstab_poly::poly::Poly;
    /// assert_eq!(Poly::from_vec(vec![0.0, 2.0, 1.0]).unwrap().coeffs(), &[2.0, 1.0]);
    /// ```
    pub fn from_vec(mut coeffs: Vec<f64>) -> Result<Poly, PolyError> {
        if coeffs.is_empty() {
            return Err(PolyError::Empty);
        }
        if let Some((index, &value)) = coeffs.iter().enumerate().find(|(_, c)| !c.is_finite()) {
            return Err(PolyError::NonFinite { index, value });
        }
        let first = coeffs
            .iter()
            .position(|&c| c != 0.0)
            .ok_or(PolyError::AllZero)?;
        coeffs.drain(..first);
        Ok(Poly {
            coeffs,
            errors: None,
        })
    }

    /// The polynomial within `errors` of `coeffs` (absolute bounds, one per
    /// coefficient, descending): every polynomial whose coefficients lie
    /// within them. The leading coefficient must be nonzero with an error
    /// below its modulus (the degree is then certain).
    ///
    /// ```
    /// use sailstab_poly::poly::Poly;
    /// let p = Poly::with_errors(&[1.0, 0.0, -2.0], &[0.0, 0.0, 1e-12]).unwrap();
    /// let r = p.roots().unwrap();
    /// // √2 ± (1e-12)/(2√2) at least: the radii cover the coefficient's error.
    /// assert!(r.roots.iter().all(|r| r.radius >= 3.5e-13));
    /// ```
    pub fn with_errors(coeffs: &[f64], errors: &[f64]) -> Result<Poly, PolyError> {
        if errors.len() != coeffs.len() {
            return Err(PolyError::ErrorsLength {
                coefficients: coeffs.len(),
                errors: errors.len(),
            });
        }
        if let Some((index, &value)) = errors
            .iter()
            .enumerate()
            .find(|(_, e)| !(e.is_finite() && **e >= 0.0))
        {
            return Err(PolyError::BadError { index, value });
        }
        if coeffs.is_empty() {
            return Err(PolyError::Empty);
        }
        if coeffs[0].abs() <= errors[0] || coeffs[0].is_nan() {
            return Err(PolyError::UncertainDegree);
        }
        let mut p = Poly::new(coeffs)?;
        if errors.iter().any(|&e| e > 0.0) {
            p.errors = Some(errors.to_vec());
        }
        Ok(p)
    }

    /// The coefficients' error bounds, where they are not exact.
    pub fn errors(&self) -> Option<&[f64]> {
        self.errors.as_deref()
    }

    /// Whether the coefficients are exact (no error bounds).
    pub fn is_exact(&self) -> bool {
        self.errors.is_none()
    }

    /// The coefficients, descending, leading one nonzero.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// The degree n.
    pub fn degree(&self) -> usize {
        self.coeffs.len() - 1
    }

    /// p(x) at a real point by Horner's rule.
    pub fn eval(&self, x: f64) -> f64 {
        self.coeffs.iter().fold(0.0, |acc, &c| acc * x + c)
    }

    /// p(x), p′(x) at a real point and the bound γ_{2n+2} Σ |a_i||x|^{n−i}
    /// on the rounding error of p (real Horner; Higham, *Accuracy and
    /// Stability*, eq. 5.3), in one pass.
    pub(crate) fn eval_real_with_bound(&self, x: f64) -> (f64, f64, f64) {
        let c = &self.coeffs;
        let ax = x.abs();
        let (mut p, mut dp, mut s) = (c[0], 0.0, c[0].abs());
        for &a in &c[1..] {
            dp = dp * x + p;
            p = p * x + a;
            s = s * ax + a.abs();
        }
        (p, dp, gamma(2 * c.len()) * s)
    }

    /// p(z) and p′(z) at a complex point by Horner's rule.
    pub fn eval_with_derivative(&self, z: Complex64) -> (Complex64, Complex64) {
        let mut p = Complex64::new(self.coeffs[0], 0.0);
        let mut dp = Complex64::new(0.0, 0.0);
        for &c in &self.coeffs[1..] {
            dp = dp * z + p;
            p = p * z + c;
        }
        (p, dp)
    }

    /// p(z) and a guaranteed bound on |fl(p(z)) − p(z)| for Horner's rule in
    /// complex floating-point arithmetic: γ_{4n+4} Σ |a_i||z|^{n−i}
    /// (each complex multiply-add costs at most a relative 2√2·u + u ≤ 4u,
    /// Higham §3.6; |z| computed as √(x² + y²) adds at most 2u per power;
    /// the coefficients are taken as exact data).
    ///
    /// ```
    /// use num_complex::Complex64;
    /// use sailstab_poly::poly::Poly;
    /// let p = Poly::new(&[1.0, 0.0, 1.0]).unwrap(); // z² + 1
    /// let (v, e) = p.eval_with_bound(Complex64::new(0.0, 1.0));
    /// assert!(v.norm() <= e);
    /// ```
    pub fn eval_with_bound(&self, z: Complex64) -> (Complex64, f64) {
        let (p, _, e) = self.eval_all(z);
        (p, e)
    }

    /// p(z), p′(z) and the error bound of [`Poly::eval_with_bound`], in one
    /// Horner pass.
    #[inline]
    pub fn eval_all(&self, z: Complex64) -> (Complex64, Complex64, f64) {
        let (p, dp, s) = self.eval_all_scaled(z);
        (p, dp, self.complex_bound_factor() * s)
    }

    /// The factor γ_{4n+4}(1 + 4u) of the complex evaluation error bounds
    /// ([`Poly::eval_all`], [`Poly::eval_real_quadratic`]): they are this
    /// times Σ |a_i||z|^{n−i}.
    #[inline]
    pub(crate) fn complex_bound_factor(&self) -> f64 {
        gamma(4 * self.degree() + 4) * (1.0 + 4.0 * UNIT_ROUNDOFF)
    }

    /// [`Poly::eval_all`] with Σ |a_i||z|^{n−i} in place of the bound (for
    /// callers that evaluate often and hoist [`Poly::complex_bound_factor`]).
    #[inline]
    pub(crate) fn eval_all_scaled(&self, z: Complex64) -> (Complex64, Complex64, f64) {
        let r = abs(z);
        let mut p = Complex64::new(self.coeffs[0], 0.0);
        let mut dp = Complex64::new(0.0, 0.0);
        let mut s = self.coeffs[0].abs();
        for &c in &self.coeffs[1..] {
            dp = dp * z + p;
            p = p * z + c;
            s = s * r + c.abs();
        }
        (p, dp, s)
    }

    /// p(z), p′(z) and the error scale of [`Poly::eval_all`], from the real
    /// coefficients without complex multiplications: dividing p by the real
    /// quadratic z² − tz + s (t = 2 Re z, s = |z|²), which vanishes at z,
    /// leaves p(z) = r₁z + r₀ (Goertzel's recurrence; Knuth, TAOCP 2, §4.6.4),
    /// and a second division gives p′(z). About half the work of complex
    /// Horner. The error scale is that of complex Horner and serves only as
    /// Aberth's stopping test; the guaranteed radii use [`Poly::eval_with_bound`].
    /// Near the real axis the recurrence is ill-conditioned (its quadratic
    /// has a near-double root), so callers use it away from the axis only.
    ///
    /// ```
    /// use num_complex::Complex64;
    /// use sailstab_poly::poly::Poly;
    /// let p = Poly::new(&[2.0, -3.0, 0.0, 5.0, 1.0]).unwrap();
    /// let z = Complex64::new(0.3, -1.7);
    /// let (v, d, _) = p.eval_real_quadratic(z);
    /// let (w, e) = p.eval_with_derivative(z);
    /// assert!((v - w).norm() < 1e-13 && (d - e).norm() < 1e-13);
    /// ```
    #[inline]
    pub fn eval_real_quadratic(&self, z: Complex64) -> (Complex64, Complex64, f64) {
        let (p, dp, s) = self.eval_real_quadratic_scaled(z);
        (p, dp, self.complex_bound_factor() * s)
    }

    /// [`Poly::eval_real_quadratic`] with Σ |a_i||z|^{n−i} in place of the
    /// error scale (see [`Poly::eval_all_scaled`]).
    #[inline]
    pub(crate) fn eval_real_quadratic_scaled(&self, z: Complex64) -> (Complex64, Complex64, f64) {
        let a = &self.coeffs;
        let n = a.len() - 1;
        let (t, s) = (2.0 * z.re, z.norm_sqr());
        let r = abs(z);
        // p = q·(z² − tz + s) + (b1 z + b0'), with the quotient q = Σ c_i z^i.
        // b: the recurrence for p; c: the same recurrence on b for q = p′ part.
        let (mut b1, mut b2) = (0.0, 0.0); // b_{k-1}, b_{k-2}
        let (mut c1, mut c2) = (0.0, 0.0);
        let mut bound = 0.0;
        for (k, &ak) in a.iter().enumerate() {
            bound = bound * r + ak.abs();
            let b = ak + t * b1 - s * b2;
            if k + 2 <= n {
                let c = b + t * c1 - s * c2;
                c2 = c1;
                c1 = c;
            }
            b2 = b1;
            b1 = b;
        }
        // After the loop b1 = b_n, b2 = b_{n−1}: p(z) = b_{n−1} z + (b_n − t b_{n−1}).
        let p = Complex64::new(b1 - z.re * b2, z.im * b2);
        let dp = if n == 1 {
            Complex64::new(a[0], 0.0)
        } else {
            // q(z) = c_{n−3} z + (c_{n−2} − t c_{n−3}) with c1 = c_{n−2}, c2 = c_{n−3};
            // p′(z) = q(z)(2z − t) + b_{n−1}, and 2z − t = 2iy.
            let q = Complex64::new(c1 - z.re * c2, z.im * c2);
            q * Complex64::new(0.0, 2.0 * z.im) + b2
        };
        (p, dp, bound)
    }

    /// The derivative p′.
    pub fn derivative(&self) -> Option<Poly> {
        let n = self.degree();
        let d: Vec<f64> = self.coeffs[..n]
            .iter()
            .enumerate()
            .map(|(i, &c)| c * (n - i) as f64)
            .collect();
        Poly::new(&d).ok()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_name_the_problem() {
        assert_eq!(Poly::new(&[]).unwrap_err(), PolyError::Empty);
        assert_eq!(Poly::new(&[0.0]).unwrap_err(), PolyError::AllZero);
        let e = Poly::new(&[1.0, f64::NAN]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "coefficient 1 (of the descending list) is NaN, not a finite number"
        );
    }

    #[test]
    fn bound_covers_the_true_error() {
        // (z − 1)^6 expanded: catastrophic cancellation near z = 1.
        let p = Poly::new(&[1.0, -6.0, 15.0, -20.0, 15.0, -6.0, 1.0]).unwrap();
        for k in 0..200 {
            let z = Complex64::new(0.99 + 1e-4 * k as f64, 1e-3);
            let (v, e) = p.eval_with_bound(z);
            let exact = (z - 1.0).powi(6);
            assert!((v - exact).norm() <= e, "{z}: {} > {e}", (v - exact).norm());
        }
    }

    #[test]
    fn real_quadratic_evaluation_matches_complex_horner() {
        let mut s = sailstab_testkit::Stream::new(7);
        let mut next = move || s.signed();
        for n in 1..=12 {
            let c: Vec<f64> = (0..=n).map(|_| next()).collect();
            let p = Poly::new(&c).unwrap();
            for _ in 0..20 {
                let z = Complex64::new(2.0 * next(), 2.0 * next());
                let (v, d, e) = p.eval_real_quadratic(z);
                let (w, dw, ew) = p.eval_all(z);
                let scale: f64 = c.iter().map(|a| a.abs()).sum::<f64>() * (1.0 + z.norm()).powi(n);
                assert!((v - w).norm() <= 1e-13 * scale, "n = {n}: {v} vs {w}");
                assert!(
                    (d - dw).norm() <= 1e-12 * scale * n as f64,
                    "n = {n}: {d} vs {dw}"
                );
                assert_eq!(e, ew);
            }
        }
    }

    #[test]
    fn derivative_and_evaluation() {
        let p = Poly::new(&[2.0, -3.0, 0.0, 5.0]).unwrap();
        assert_eq!(p.derivative().unwrap().coeffs(), &[6.0, -6.0, 0.0]);
        assert_eq!(p.eval(2.0), 9.0);
        let (v, d) = p.eval_with_derivative(Complex64::new(2.0, 0.0));
        assert_eq!((v.re, d.re), (9.0, 12.0));
        assert!(Poly::new(&[3.0]).unwrap().derivative().is_none());
    }
}
