//! Eigenvectors of a Jacobian and their non-orthogonality. At an exceptional
//! point the right and left eigenvectors r, l of the merging eigenvalue become
//! orthogonal (l^H r → 0): the Petermann factor
//!
//! $$ K = \frac{\lVert l\rVert^2 \lVert r\rVert^2}{\lvert l^H r\rvert^2} \ge 1 $$
//!
//! (the squared eigenvalue condition number) diverges, like 1/|t − t_EP| for
//! a square-root branch point, while at a diabolic (non-defective) double
//! root it stays bounded. That is the test that a double root is defective.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// The unit vector spanning the numerical null space of `m` (its right
/// singular vector of the smallest singular value).
fn null_vector(m: DMatrix<Complex64>) -> Option<DVector<Complex64>> {
    let svd = m.svd(false, true);
    let v_t = svd.v_t?;
    let (k, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    Some(v_t.row(k).adjoint())
}

/// K for the eigenvalue `lambda` of the real square matrix `j` (rows of j
/// are its rows). `lambda` must be an eigenvalue to working accuracy; `None`
/// if the decomposition fails.
///
/// ```
/// use num_complex::Complex64;
/// use sailstab_model::modes::petermann_factor;
/// // A symmetric matrix: orthogonal eigenvectors, K = 1.
/// let k = petermann_factor(&[vec![2.0, 1.0], vec![1.0, 2.0]], Complex64::new(3.0, 0.0)).unwrap();
/// assert!((k - 1.0).abs() < 1e-12);
/// // [[1, a], [0, 1 + h]]: K = 1 + (a/h)², growing as the eigenvalues merge.
/// let k = petermann_factor(&[vec![1.0, 1.0], vec![0.0, 1.001]], Complex64::new(1.0, 0.0)).unwrap();
/// assert!((k - (1.0 + 1e6)).abs() < 1e-3 * 1e6);
/// ```
pub fn petermann_factor(j: &[Vec<f64>], lambda: Complex64) -> Option<f64> {
    let n = j.len();
    let shifted = |transpose: bool| {
        DMatrix::from_fn(n, n, |r, c| {
            let v = if transpose { j[c][r] } else { j[r][c] };
            Complex64::new(v, 0.0)
                - if r == c {
                    lambda
                } else {
                    Complex64::new(0.0, 0.0)
                }
        })
    };
    let right = null_vector(shifted(false))?;
    // l^H J = λ l^H  ⇔  J^T w = λ w with w = conj(l).
    let w = null_vector(shifted(true))?;
    let overlap = w
        .iter()
        .zip(right.iter())
        .map(|(a, b)| a * b)
        .sum::<Complex64>();
    let k = w.norm_squared() * right.norm_squared() / overlap.norm_sqr();
    k.is_finite().then_some(k)
}
