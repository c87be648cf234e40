//! Hurwitz determinants Δ₁…Δₙ of a real polynomial.
//!
//! For p(λ) = a₀λⁿ + a₁λⁿ⁻¹ + … + aₙ with a₀ > 0, the Hurwitz matrix has
//! entries H_{ij} = a_{2j−i} (1-based, a_k = 0 outside 0…n), and Δ_m is its
//! m-th leading principal minor. All roots lie in the open left half-plane
//! iff Δ₁, …, Δₙ > 0 (Routh–Hurwitz; Gradshteyn & Ryzhik §15.715). Their
//! values show the margin to the stability boundary.

use crate::verdict::routh::{Routh, Values};

/// Δ₁…Δₙ of the polynomial with descending coefficients `a` (`a[0]` leading,
/// assumed nonzero). One LU factorisation without pivoting gives every
/// leading minor at once (Δ_m = u₁₁⋯u_mm; this is Routh's recursion in matrix
/// form); where a pivot vanishes, the remaining minors are computed by
/// Gaussian elimination with partial pivoting on each leading block.
///
/// ```
/// use sailstab_poly::verdict::hurwitz::hurwitz_determinants;
/// // (λ + 1)(λ + 2)(λ + 3) = λ³ + 6λ² + 11λ + 6: Δ = 6, 6·11 − 6 = 60, 6·60 = 360.
/// let d = hurwitz_determinants(&[1.0, 6.0, 11.0, 6.0]);
/// assert!((d[0] - 6.0).abs() < 1e-12 && (d[1] - 60.0).abs() < 1e-12 && (d[2] - 360.0).abs() < 1e-9);
/// ```
pub fn hurwitz_determinants(a: &[f64]) -> Vec<f64> {
    let n = a.len().saturating_sub(1);
    let coef = |k: isize| {
        if k >= 0 && (k as usize) <= n {
            a[k as usize]
        } else {
            0.0
        }
    };
    // Row-major n × n Hurwitz matrix, H_{ij} = a_{2j−i+1} (0-based).
    let h: Vec<f64> = (0..n * n)
        .map(|ij| coef(2 * (ij % n) as isize - (ij / n) as isize + 1))
        .collect();
    let mut out = Vec::with_capacity(n);
    let mut lu = h.clone();
    let mut product = 1.0;
    for c in 0..n {
        let pivot = lu[c * n + c];
        if pivot == 0.0 || !pivot.is_finite() {
            break;
        }
        product *= pivot;
        out.push(product);
        for r in c + 1..n {
            let f = lu[r * n + c] / pivot;
            if f != 0.0 {
                for k in c..n {
                    lu[r * n + k] -= f * lu[c * n + k];
                }
            }
        }
    }
    for m in out.len() + 1..=n {
        out.push(determinant(
            (0..m).map(|i| h[i * n..i * n + m].to_vec()).collect(),
        ));
    }
    out
}

/// Determinant by LU with partial pivoting.
fn determinant(mut m: Vec<Vec<f64>>) -> f64 {
    let n = m.len();
    let mut det = 1.0;
    for c in 0..n {
        let Some(p) = (c..n).max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs())) else {
            return 0.0;
        };
        if m[p][c] == 0.0 {
            return 0.0;
        }
        if p != c {
            m.swap(p, c);
            det = -det;
        }
        det *= m[c][c];
        let (top, rest) = m.split_at_mut(c + 1);
        let pivot = &top[c];
        for row in rest.iter_mut() {
            let f = row[c] / pivot[c];
            for (x, &p) in row[c..].iter_mut().zip(&pivot[c..]) {
                *x -= f * p;
            }
        }
    }
    det
}

/// Δ₁…Δₙ from a regular Routh array (`Routh::regular`): Δ_k = c₁c₂⋯c_k,
/// the product of the first-column entries below the leading coefficient.
/// (The Routh recursion is Gaussian elimination on the Hurwitz matrix
/// without pivoting, whose k-th pivot is Δ_k/Δ_{k−1}; Gantmacher,
/// *Theory of Matrices* II, ch. XV §6.) `None` for any other array, where
/// [`hurwitz_determinants`] must compute them.
///
/// ```
/// use sailstab_poly::verdict::{hurwitz::from_routh, routh::routh};
/// // (λ + 1)(λ + 2)(λ + 3) = λ³ + 6λ² + 11λ + 6: Δ = 6, 60, 360.
/// let d = from_routh(&routh(&[1.0, 6.0, 11.0, 6.0])).unwrap();
/// assert!((d[0] - 6.0).abs() < 1e-12 && (d[1] - 60.0).abs() < 1e-12 && (d[2] - 360.0).abs() < 1e-9);
/// ```
pub fn from_routh(table: &Routh) -> Option<Values> {
    if !table.regular {
        return None;
    }
    let mut product = 1.0;
    Some(
        table.first_column[1..]
            .iter()
            .map(|&c| {
                product *= c;
                product
            })
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn routh_products_are_the_determinants() {
        let mut s = sailstab_testkit::Stream::new(21);
        let mut regular = 0;
        for n in 1..=14 {
            for _ in 0..20 {
                let a: Vec<f64> = std::iter::once(1.0)
                    .chain((0..n).map(|_| s.signed()))
                    .collect();
                let Some(fast) = from_routh(&crate::verdict::routh::routh(&a)) else {
                    continue;
                };
                regular += 1;
                let lu = hurwitz_determinants(&a);
                for (k, (x, y)) in fast.iter().zip(&lu).enumerate() {
                    // Both are products of k pivots of the same elimination,
                    // rounded differently; the scale is their size.
                    let tol = 1e-9 * x.abs().max(y.abs()).max(1e-300);
                    assert!((x - y).abs() <= tol, "n = {n}, Δ{}: {x} vs {y}", k + 1);
                }
            }
        }
        assert!(regular > 200, "only {regular} regular arrays");
    }

    #[test]
    fn quartic_closed_form() {
        // a0 λ⁴ + a1 λ³ + a2 λ² + a3 λ + a4: Δ2 = a1a2 − a0a3, Δ3 = a3Δ2 − a1²a4, Δ4 = a4Δ3.
        let a = [1.0, 2.0, 5.0, 3.0, 0.5];
        let d = hurwitz_determinants(&a);
        let d2 = a[1] * a[2] - a[0] * a[3];
        let d3 = a[3] * d2 - a[1] * a[1] * a[4];
        for (got, want) in d.iter().zip([a[1], d2, d3, a[4] * d3]) {
            assert!(
                (got - want).abs() < 1e-12 * want.abs().max(1.0),
                "{got} vs {want}"
            );
        }
    }

    #[test]
    fn sign_pattern_of_an_unstable_polynomial() {
        // (λ − 1)(λ + 2)(λ + 3) = λ³ + 4λ² + λ − 6: not all Δ positive.
        let d = hurwitz_determinants(&[1.0, 4.0, 1.0, -6.0]);
        assert!(d.iter().any(|&x| x <= 0.0));
    }
}
