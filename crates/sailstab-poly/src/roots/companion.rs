//! The independent route: eigenvalues of the balanced companion matrix,
//! computed by faer's dense eigensolver (Francis QR). Used to cross-check
//! Aberth's method in tests and as its fallback.

use crate::balance::balance;
use crate::error::PolyError;
use crate::poly::Poly;
use faer::Mat;
use num_complex::Complex64;

/// All roots of `p` as eigenvalues of its balanced companion matrix
/// C = [[−a₁/a₀, …, −aₙ/a₀], [1, 0, …], …, [0, …, 1, 0]].
///
/// ```
/// use sailstab_poly::{poly::Poly, roots::companion::companion_roots};
/// let r = companion_roots(&Poly::new(&[1.0, 0.0, -4.0]).unwrap()).unwrap();
/// let mut re: Vec<f64> = r.iter().map(|z| z.re).collect();
/// re.sort_by(f64::total_cmp);
/// assert!((re[0] + 2.0).abs() < 1e-14 && (re[1] - 2.0).abs() < 1e-14);
/// ```
pub fn companion_roots(p: &Poly) -> Result<Vec<Complex64>, PolyError> {
    let a = p.coeffs();
    let n = p.degree();
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut c = vec![0.0; n * n];
    for j in 0..n {
        c[j] = -a[j + 1] / a[0];
    }
    for i in 1..n {
        c[i * n + i - 1] = 1.0;
    }
    balance(&mut c, n);
    let m = Mat::<f64>::from_fn(n, n, |i, j| c[i * n + j]);
    let ev = m.eigenvalues().map_err(|_| PolyError::CompanionFailed)?;
    Ok(ev.into_iter().map(|z| Complex64::new(z.re, z.im)).collect())
}
