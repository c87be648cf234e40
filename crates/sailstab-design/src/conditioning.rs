//! How well a design's mass matrix is conditioned: its condition number
//! ([`condition_number`]), a cheap test against a limit
//! ([`condition_at_most`]), and the limit a design's start must meet
//! ([`MAX_MASS_CONDITION`]).

use nalgebra::{DMatrix, SymmetricEigen};

/// The largest condition number of the mass matrix at the start that a
/// design may have: beyond it, q̈ loses all digits (a coordinate that
/// moves no mass there, or two that move the same).
pub const MAX_MASS_CONDITION: f64 = 1e12;

/// The condition number of a symmetric matrix (largest over smallest
/// eigenvalue; infinite if it is not positive definite, NaN if an entry is
/// NaN).
pub fn condition_number<const Q: usize>(m: &[[f64; Q]; Q]) -> f64 {
    if m.iter().flatten().any(|v| v.is_nan()) {
        return f64::NAN;
    }
    let eig = SymmetricEigen::new(DMatrix::from_fn(Q, Q, |r, c| m[r][c]));
    let (lo, hi) = eig
        .eigenvalues
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| {
            (lo.min(l), hi.max(l.abs()))
        });
    if lo > 0.0 {
        hi / lo
    } else {
        f64::INFINITY
    }
}

/// Whether [`condition_number`]`(m) <= max`, cheaply where it is clearly
/// so: a Cholesky factor proves M positive definite, and
/// ‖M‖∞‖M⁻¹‖∞ bounds its condition number from above (for a symmetric
/// matrix the 2-norm is at most the ∞-norm); a bound within half of `max`
/// answers, anything else goes to the eigenvalues. The same answer as
/// `condition_number(m) <= max`, without the eigen decomposition's heap
/// at every parameter point of a sweep.
#[allow(clippy::needless_range_loop)] // textbook Cholesky, by index
pub fn condition_at_most<const Q: usize>(m: &[[f64; Q]; Q], max: f64) -> bool {
    let exact = || condition_number(m) <= max;
    if m.iter().flatten().any(|v| !v.is_finite()) {
        return exact();
    }
    // M = L Lᵀ.
    let mut l = [[0.0; Q]; Q];
    for j in 0..Q {
        let d = m[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        if d.is_nan() || d <= 0.0 {
            return exact();
        }
        l[j][j] = d.sqrt();
        for i in j + 1..Q {
            l[i][j] = (m[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / l[j][j];
        }
    }
    // M⁻¹'s columns, by forward and back substitution.
    let mut inv_norm = 0.0f64;
    let mut row_sums = [0.0; Q];
    for c in 0..Q {
        let mut y = [0.0; Q];
        for i in 0..Q {
            let e = if i == c { 1.0 } else { 0.0 };
            y[i] = (e - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
        }
        let mut x = [0.0; Q];
        for i in (0..Q).rev() {
            x[i] = (y[i] - (i + 1..Q).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
        }
        for i in 0..Q {
            row_sums[i] += x[i].abs();
        }
    }
    for v in row_sums {
        inv_norm = inv_norm.max(v);
    }
    let norm = m
        .iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let bound = norm * inv_norm;
    if bound.is_finite() && bound <= 0.5 * max {
        true
    } else {
        exact()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sailstab_testkit::Stream;

    /// The cheap test answers as the eigenvalues do: random symmetric
    /// matrices well and badly conditioned, indefinite, singular and NaN,
    /// against limits around their condition numbers.
    #[test]
    fn the_cheap_condition_test_answers_as_the_eigenvalues_do() {
        let mut s = Stream::new(5);
        let mut cheap = 0usize;
        for k in 0..2000 {
            // A Aᵀ + shift I: positive definite for shift > 0, the shift
            // setting the condition; some indefinite (shift < 0).
            let a: [[f64; 4]; 4] = std::array::from_fn(|_| std::array::from_fn(|_| s.signed()));
            let shift =
                10f64.powf(-8.0 * (k % 9) as f64 / 8.0) * if k % 7 == 0 { -1.0 } else { 1.0 };
            let mut m: [[f64; 4]; 4] = std::array::from_fn(|i| {
                std::array::from_fn(|j| (0..4).map(|t| a[i][t] * a[j][t]).sum::<f64>())
            });
            for (i, row) in m.iter_mut().enumerate() {
                row[i] += shift;
            }
            let c = condition_number(&m);
            for max in [1e2, 1e4, 1e6, 1e9, 1e12] {
                let fast = condition_at_most(&m, max);
                assert_eq!(fast, c <= max, "{m:?}: condition {c}, limit {max}");
                cheap += usize::from(fast);
            }
        }
        assert!(
            cheap > 1000,
            "too few within their limits to test the bound: {cheap}"
        );
        let singular = [[1.0, 1.0], [1.0, 1.0]];
        assert!(!condition_at_most(&singular, 1e12));
        assert!(!condition_at_most(&[[f64::NAN, 0.0], [0.0, 1.0]], 1e12));
    }
}
