//! The Liénard–Chipart criterion: the cheap yes/no test of stability from
//! the coefficients' signs and every other Hurwitz determinant.

use super::hurwitz::hurwitz_determinants;

/// Liénard–Chipart: for a₀ > 0, all roots lie in the open left half-plane iff
/// every aᵢ > 0 and Δ_{n−1}, Δ_{n−3}, … > 0 (Hurwitz determinants). The
/// cheap yes/no test.
///
/// ```
/// use sailstab_poly::verdict::lienard_chipart::lienard_chipart;
/// assert!(lienard_chipart(&[1.0, 6.0, 11.0, 6.0]));
/// assert!(!lienard_chipart(&[1.0, 4.0, 1.0, -6.0]));
/// ```
pub fn lienard_chipart(a: &[f64]) -> bool {
    let sign = if a[0] < 0.0 { -1.0 } else { 1.0 };
    let a: Vec<f64> = a.iter().map(|x| x * sign).collect();
    lienard_chipart_with(&a, &hurwitz_determinants(&a))
}

/// Liénard–Chipart with the Hurwitz determinants `d` at hand (those of `a`
/// scaled to a₀ > 0; `a` itself may have either sign of a₀).
#[inline]
pub fn lienard_chipart_with(a: &[f64], d: &[f64]) -> bool {
    let n = a.len() - 1;
    let sign = if a[0] < 0.0 { -1.0 } else { 1.0 };
    a.iter().all(|&x| x * sign > 0.0) && (1..n).rev().step_by(2).all(|m| d[m - 1] > 0.0)
}
