//! Parlett–Reinsch balancing of a square matrix (as LAPACK's `gebal`
//! without permutation): a diagonal similarity by powers of two, exact in
//! floating point, that evens out the norms of each row and column pair.
//! Eigenvalues and the characteristic polynomial are unchanged; their
//! computed values become far less sensitive for graded matrices.

/// Largest number of sweeps. (nalgebra's `balance_parlett_reinsch` has no
/// cap and does not terminate on entries near the overflow threshold.)
const MAX_SWEEPS: usize = 64;

/// Balances the row-major `n × n` matrix `a` in place.
///
/// ```
/// use sailstab_poly::balance::balance;
/// let mut a = vec![1.0, 1e6, 1e-6, 1.0];
/// balance(&mut a, 2);
/// assert!((a[1] / a[2]).abs() < 4.0); // off-diagonal entries now of one size
/// assert_eq!(a[0] + a[3], 2.0);       // the trace is unchanged
/// ```
pub fn balance(a: &mut [f64], n: usize) {
    assert_eq!(a.len(), n * n, "balance needs an n × n matrix");
    for _ in 0..MAX_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            let col: f64 = (0..n).filter(|&r| r != i).map(|r| a[r * n + i].abs()).sum();
            let row: f64 = (0..n).filter(|&c| c != i).map(|c| a[i * n + c].abs()).sum();
            if col == 0.0 || row == 0.0 || !(col + row).is_finite() {
                continue;
            }
            // f = 2^e with e the nearest integer to log2 √(row/col).
            let e = (0.5 * (row / col).log2()).round();
            if e.abs() < 1.0 || !e.is_finite() {
                continue;
            }
            let f = 2f64.powi(e.clamp(-1000.0, 1000.0) as i32);
            if col * f + row / f < 0.95 * (col + row) {
                changed = true;
                for r in 0..n {
                    a[r * n + i] *= f;
                }
                for c in 0..n {
                    a[i * n + c] /= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terminates_near_overflow() {
        let mut a = vec![0.0, 1e300, 1e-300, 0.0];
        balance(&mut a, 2);
        assert!(a.iter().all(|v| v.is_finite()));
    }
}
