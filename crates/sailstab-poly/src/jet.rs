//! A polynomial family P(λ; s, t) at one parameter point: the coefficients
//! and their first derivatives in two parameters s and t, as automatic
//! differentiation delivers them. Evaluation gives everything Newton's method
//! on P = P′ = 0 in (s, t, λ) needs.

use num_complex::Complex64;

/// P, ∂P/∂s and ∂P/∂t at one parameter point; each is a coefficient vector
/// in descending powers, all of the same length (leading zeros allowed in the
/// derivatives).
#[derive(Debug, Clone, PartialEq)]
pub struct PolyJet {
    pub p: Vec<f64>,
    pub dp_ds: Vec<f64>,
    pub dp_dt: Vec<f64>,
}

/// Values at a complex λ: P, P′, P″, ∂P/∂s, ∂P′/∂s, ∂P/∂t, ∂P′/∂t, and the
/// scales Σ|c_j||λ|^j of P and Σ j|c_j||λ|^(j−1) of P′ (for relative
/// residuals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JetValues {
    pub p: Complex64,
    pub dp: Complex64,
    pub d2p: Complex64,
    pub p_s: Complex64,
    pub dp_s: Complex64,
    pub p_t: Complex64,
    pub dp_t: Complex64,
    pub scale_p: f64,
    pub scale_dp: f64,
}

/// (q(z), q′(z), q″(z)) by Horner's rule, `c` descending.
///
/// ```
/// use num_complex::Complex64;
/// use sailstab_poly::jet::horner2;
/// let (v, d, d2) = horner2(&[1.0, 0.0, -2.0], Complex64::new(3.0, 0.0));
/// assert_eq!((v.re, d.re, d2.re), (7.0, 6.0, 2.0));
/// ```
pub fn horner2(c: &[f64], z: Complex64) -> (Complex64, Complex64, Complex64) {
    let zero = Complex64::new(0.0, 0.0);
    c.iter().fold((zero, zero, zero), |(v, d, d2), &a| {
        (v * z + a, d * z + v, d2 * z + d * 2.0)
    })
}

impl PolyJet {
    /// Everything at λ = `z`.
    pub fn at(&self, z: Complex64) -> JetValues {
        let (p, dp, d2p) = horner2(&self.p, z);
        let (p_s, dp_s, _) = horner2(&self.dp_ds, z);
        let (p_t, dp_t, _) = horner2(&self.dp_dt, z);
        let r = z.norm();
        let n = self.p.len();
        let abs: Vec<f64> = self.p.iter().map(|c| c.abs()).collect();
        let (scale_p, scale_dp) = (0..n).fold((0.0, 0.0), |(s, sd), i| {
            let j = (n - 1 - i) as i32;
            let term = abs[i] * r.powi(j);
            let dterm = if j > 0 {
                abs[i] * j as f64 * r.powi(j - 1)
            } else {
                0.0
            };
            (s + term, sd + dterm)
        });
        JetValues {
            p,
            dp,
            d2p,
            p_s,
            dp_s,
            p_t,
            dp_t,
            scale_p,
            scale_dp,
        }
    }
}
