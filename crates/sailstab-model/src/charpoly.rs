//! Characteristic polynomials of small dense matrices.
//!
//! Method: balancing by a diagonal similarity with powers of two (Parlett &
//! Reinsch; exact in floating point, it evens out row and column norms of
//! graded matrices such as sail Jacobians at small ε), orthogonal
//! (Householder) reduction to upper Hessenberg form H, which preserves the
//! eigenvalues and is backward stable, followed by
//! La Budde's recursion on the leading principal submatrices of H
//! (Wilkinson, *The Algebraic Eigenvalue Problem*, §6.57; Rehman & Ipsen,
//! "La Budde's method for computing characteristic polynomials", 2011):
//!
//! $$p_0 = 1,\quad p_{i+1}(\lambda) = (\lambda - h_{ii})\,p_i(\lambda)
//!   - \sum_{m=1}^{i} h_{i-m,i}\Big(\prod_{j=i-m+1}^{i} h_{j,j-1}\Big)\, p_{i-m}(\lambda).$$
//!
//! Unlike Faddeev–LeVerrier or expansion by minors it needs no division and
//! no cancellation-prone traces; the tests below check its accuracy against
//! exact integer arithmetic.

use nalgebra::DMatrix;
use sailstab_poly::balance::balance;

/// Coefficients of det(λI − A), monic, in descending powers (leading 1 first).
///
/// ```
/// use nalgebra::DMatrix;
/// use sailstab_model::charpoly::char_poly;
/// // [[0, 1], [-2, -3]] has det(λI − A) = λ² + 3λ + 2.
/// let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0]);
/// let p = char_poly(&a);
/// assert!((p[1] - 3.0).abs() < 1e-15 && (p[2] - 2.0).abs() < 1e-15);
/// ```
pub fn char_poly(a: &DMatrix<f64>) -> Vec<f64> {
    assert!(a.is_square(), "char_poly needs a square matrix");
    let n = a.nrows();
    if n == 0 {
        return vec![1.0];
    }
    // Row-major copy, balanced by sailstab-poly's bounded Parlett–Reinsch.
    let mut rows: Vec<f64> = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| a[(i, j)])
        .collect();
    balance(&mut rows, n);
    let balanced = DMatrix::from_row_slice(n, n, &rows);
    let h = balanced.hessenberg().h();
    la_budde(&h)
}

/// The largest order [`char_poly_small`] takes on the stack.
pub const SMALL: usize = 12;

/// [`char_poly`] of the row-major `n × n` matrix `rows` (n ≤ [`SMALL`]),
/// the same method on stack arrays, no heap but the result: balancing, the
/// Householder reduction of [`hessenberg_in_place`], La Budde's recursion.
/// The orthogonal reduction's rounding differs from nalgebra's in order
/// only (tests hold the two together); None above [`SMALL`].
pub fn char_poly_small(rows: &[f64], n: usize) -> Option<Vec<f64>> {
    if n > SMALL || rows.len() != n * n {
        return None;
    }
    if n == 0 {
        return Some(vec![1.0]);
    }
    let mut a = [0.0; SMALL * SMALL];
    let a = &mut a[..n * n];
    a.copy_from_slice(rows);
    balance(a, n);
    hessenberg_in_place(a, n);
    // p[i] holds p_i in ascending powers (i + 1 of them).
    let mut p = [[0.0; SMALL + 1]; SMALL + 1];
    p[0][0] = 1.0;
    for i in 0..n {
        let h = |r: usize, c: usize| a[r * n + c];
        let mut next = [0.0; SMALL + 1];
        for d in 0..=i {
            let c = p[i][d];
            next[d + 1] += c;
            next[d] -= h(i, i) * c;
        }
        let mut beta = 1.0;
        for m in 1..=i {
            beta *= h(i - m + 1, i - m);
            let w = h(i - m, i) * beta;
            if w != 0.0 {
                for d in 0..=i - m {
                    next[d] -= w * p[i - m][d];
                }
            }
        }
        p[i + 1] = next;
    }
    Some(p[n][..=n].iter().rev().copied().collect())
}

/// Reduces the row-major `n × n` matrix `a` in place to upper Hessenberg
/// form by Householder reflections (Golub & Van Loan, *Matrix
/// Computations*, Algorithm 7.4.2): for each column k, the reflection
/// I − βvvᵀ that maps a[k+1.., k] to (α, 0, …, 0), α = −sign(a₍ₖ₊₁,ₖ₎)‖·‖,
/// applied from the left to rows k+1.. and from the right to columns
/// k+1... The entries below the subdiagonal are set to exact zeros.
pub fn hessenberg_in_place(a: &mut [f64], n: usize) {
    let mut v = [0.0; SMALL];
    let mut big = Vec::new();
    let v: &mut [f64] = if n <= SMALL {
        &mut v[..n]
    } else {
        big.resize(n, 0.0);
        &mut big
    };
    for k in 0..n.saturating_sub(2) {
        let m = n - k - 1;
        let norm = (0..m)
            .map(|i| a[(k + 1 + i) * n + k].powi(2))
            .sum::<f64>()
            .sqrt();
        if norm == 0.0 {
            continue;
        }
        let x0 = a[(k + 1) * n + k];
        let alpha = if x0 > 0.0 { -norm } else { norm };
        for i in 0..m {
            v[i] = a[(k + 1 + i) * n + k];
        }
        v[0] -= alpha;
        let vv: f64 = v[..m].iter().map(|x| x * x).sum();
        if vv == 0.0 {
            continue;
        }
        let beta = 2.0 / vv;
        // From the left: rows k+1.., columns k+1.. (column k is set below).
        for j in k + 1..n {
            let s: f64 = (0..m).map(|i| v[i] * a[(k + 1 + i) * n + j]).sum();
            let s = beta * s;
            for i in 0..m {
                a[(k + 1 + i) * n + j] -= s * v[i];
            }
        }
        a[(k + 1) * n + k] = alpha;
        for i in 1..m {
            a[(k + 1 + i) * n + k] = 0.0;
        }
        // From the right: every row, columns k+1...
        for r in 0..n {
            let row = &mut a[r * n + k + 1..r * n + n];
            let s: f64 = row.iter().zip(&v[..m]).map(|(x, y)| x * y).sum();
            let s = beta * s;
            for (x, y) in row.iter_mut().zip(&v[..m]) {
                *x -= s * y;
            }
        }
    }
}

/// La Budde's recursion on an upper Hessenberg matrix `h` (entries below the
/// subdiagonal are ignored). Descending coefficients.
pub fn la_budde(h: &DMatrix<f64>) -> Vec<f64> {
    let n = h.nrows();
    // p[i] holds p_i in ascending powers, length i + 1.
    let mut p: Vec<Vec<f64>> = Vec::with_capacity(n + 1);
    p.push(vec![1.0]);
    for i in 0..n {
        let mut next = vec![0.0; i + 2];
        for (d, &c) in p[i].iter().enumerate() {
            next[d + 1] += c;
            next[d] -= h[(i, i)] * c;
        }
        let mut beta = 1.0;
        for m in 1..=i {
            beta *= h[(i - m + 1, i - m)];
            let w = h[(i - m, i)] * beta;
            if w != 0.0 {
                for (d, &c) in p[i - m].iter().enumerate() {
                    next[d] -= w * c;
                }
            }
        }
        p.push(next);
    }
    p.pop().unwrap_or_default().into_iter().rev().collect()
}

/// det(λI − A) of a square matrix (rows) over any commutative ring, by the
/// Samuelson–Berkowitz recursion (Berkowitz, "On computing the determinant
/// in small parallel time using a small number of processors", IPL 18,
/// 1984): division-free, so in ball arithmetic
/// ([`sailstab_poly::ball::Ball`]) it encloses the exact coefficients of
/// every matrix inside the balls. Descending coefficients, leading 1.
///
/// With A_{k+1} = [[A_k, c], [rᵀ, a]], det(λI − A_{k+1}) = T·det(λI − A_k)
/// for the lower-triangular Toeplitz T with first column
/// (1, −a, −rᵀc, −rᵀA_k c, …, −rᵀA_k^{k−1}c).
///
/// ```
/// use sailstab_model::charpoly::berkowitz;
/// // [[0, 1], [-2, -3]]: λ² + 3λ + 2.
/// let p = berkowitz(&[vec![0.0, 1.0], vec![-2.0, -3.0]]);
/// assert_eq!(p, vec![1.0, 3.0, 2.0]);
/// ```
pub fn berkowitz<T>(a: &[Vec<T>]) -> Vec<T>
where
    T: Copy
        + num_traits::Zero
        + num_traits::One
        + std::ops::Neg<Output = T>
        + std::ops::Sub<Output = T>,
{
    let mut p = vec![T::one()];
    for k in 0..a.len() {
        // t = (1, −a_kk, −r·c, −r·A_k c, …): A_k^j c by repeated products.
        let mut t = vec![T::one(), -a[k][k]];
        let mut v: Vec<T> = (0..k).map(|i| a[i][k]).collect();
        for _ in 0..k {
            let rv = (0..k).fold(T::zero(), |s, i| s + a[k][i] * v[i]);
            t.push(-rv);
            v = (0..k)
                .map(|i| (0..k).fold(T::zero(), |s, j| s + a[i][j] * v[j]))
                .collect();
        }
        p = (0..=k + 1)
            .map(|i| {
                (0..=i.min(k))
                    .filter(|&j| i - j < t.len())
                    .fold(T::zero(), |s, j| s + t[i - j] * p[j])
            })
            .collect();
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use sailstab_testkit::Stream;

    /// Exact det(λI − A) for an integer matrix by the Faddeev–LeVerrier
    /// recursion in i128 (every division is exact for integer A).
    fn exact_char_poly(a: &[Vec<i128>]) -> Vec<i128> {
        let n = a.len();
        let mul = |x: &Vec<Vec<i128>>, y: &Vec<Vec<i128>>| -> Vec<Vec<i128>> {
            (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| (0..n).map(|k| x[i][k] * y[k][j]).sum())
                        .collect()
                })
                .collect()
        };
        let mut c = vec![1i128];
        let mut m: Vec<Vec<i128>> = vec![vec![0; n]; n];
        let a = a.to_vec();
        for k in 1..=n {
            // M_k = A M_{k-1} + c_{k-1} I ; c_k = -tr(A M_k)/k
            let mut mk = mul(&a, &m);
            for (i, row) in mk.iter_mut().enumerate() {
                row[i] += c[k - 1];
            }
            let am = mul(&a, &mk);
            let tr: i128 = (0..n).map(|i| am[i][i]).sum();
            assert_eq!(tr % k as i128, 0);
            c.push(-tr / k as i128);
            m = mk;
        }
        c
    }

    /// An n × n matrix of integers in −9..=9 from the stream.
    fn integer_matrix(seed: &mut Stream, n: usize) -> Vec<Vec<i128>> {
        (0..n)
            .map(|_| (0..n).map(|_| (seed.next_u64() % 19) as i128 - 9).collect())
            .collect()
    }

    #[test]
    fn la_budde_matches_exact_integer_polynomials() {
        let mut seed = Stream::new(0x9E37_79B9_7F4A_7C15);
        for n in 1..=10 {
            for _ in 0..20 {
                let ai = integer_matrix(&mut seed, n);
                let exact = exact_char_poly(&ai);
                let a = DMatrix::from_fn(n, n, |i, j| ai[i][j] as f64);
                let got = char_poly(&a);
                let norm = a.norm(); // Frobenius
                for (k, (&g, &e)) in got.iter().zip(&exact).enumerate() {
                    // The k-th coefficient is a sum of C(n,k) principal minors of
                    // order k, each bounded by ‖A‖^k: the natural scale.
                    let scale = binomial(n, k) * norm.powi(k as i32);
                    let err = (g - e as f64).abs();
                    assert!(
                        err <= 64.0 * f64::EPSILON * scale * n as f64,
                        "n={n} k={k}: {g} vs {e}"
                    );
                }
            }
        }
    }

    #[test]
    fn keeps_relative_accuracy_on_graded_matrices() {
        // Companion-like matrix of (λ − 10⁻³)(λ − 1)(λ − 10³)…: coefficients over
        // many decades, the kind of grading sail Jacobians show for small ε and k.
        let roots = [1e-3, 2e-2, 1.0, 7.0, 3e2, 1e3];
        let mut exact = vec![1.0f64];
        for r in roots {
            let mut next = vec![0.0; exact.len() + 1];
            for (i, &c) in exact.iter().enumerate() {
                next[i] += c;
                next[i + 1] -= r * c;
            }
            exact = next;
        }
        // A = diag(roots) similar-transformed by a unit upper bidiagonal matrix
        // keeps the eigenvalues exactly representable.
        let n = roots.len();
        let d = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&roots));
        let t = DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                1.0
            } else if j == i + 1 {
                0.5
            } else {
                0.0
            }
        });
        let tinv = t.clone().try_inverse().unwrap();
        let a = &t * d * tinv;
        let rows: Vec<f64> = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| a[(i, j)])
            .collect();
        for got in [char_poly(&a), char_poly_small(&rows, n).unwrap()] {
            for (g, e) in got.iter().zip(&exact) {
                assert!(((g - e) / e).abs() < 1e-10, "{g} vs {e}");
            }
        }
    }

    /// The stack route is the nalgebra route to rounding (1e-14 of the
    /// coefficients' scale C(n,k)‖A‖^k) on random and integer matrices,
    /// and exact integer polynomials to the same bound as [`char_poly`].
    #[test]
    fn the_stack_route_is_the_nalgebra_route() {
        let mut seed = Stream::new(0x1234_5678_9ABC_DEF1);
        for n in 0..=SMALL {
            for trial in 0..20 {
                let ai = integer_matrix(&mut seed, n);
                // Half integer matrices, half graded ones.
                let a = DMatrix::from_fn(n, n, |i, j| {
                    let v = ai[i][j] as f64;
                    if trial % 2 == 0 {
                        v
                    } else {
                        v * 10f64.powi(i as i32 - j as i32)
                    }
                });
                let rows: Vec<f64> = (0..n)
                    .flat_map(|i| (0..n).map(move |j| (i, j)))
                    .map(|(i, j)| a[(i, j)])
                    .collect();
                let fast = char_poly_small(&rows, n).unwrap();
                let slow = char_poly(&a);
                assert_eq!(fast.len(), n + 1);
                let exact = exact_char_poly(&ai);
                let mut b = rows.clone();
                balance(&mut b, n);
                let norm = b.iter().map(|x| x * x).sum::<f64>().sqrt();
                for (k, (f, s)) in fast.iter().zip(&slow).enumerate() {
                    let scale = binomial(n, k) * norm.powi(k as i32);
                    assert!(
                        (f - s).abs() <= 1e-14 * scale.max(1.0),
                        "n={n} k={k}: {f} vs {s}"
                    );
                    if trial % 2 == 0 {
                        let err = (f - exact[k] as f64).abs();
                        assert!(
                            err <= 64.0 * f64::EPSILON * scale * n as f64,
                            "n={n} k={k}: {f} vs {}",
                            exact[k]
                        );
                    }
                }
            }
        }
        assert!(char_poly_small(&[0.0; (SMALL + 1) * (SMALL + 1)], SMALL + 1).is_none());
    }

    /// The reduction is an orthogonal similarity to Hessenberg form: zeros
    /// below the subdiagonal, the trace and the Frobenius norm kept.
    #[test]
    fn householder_reduction_is_hessenberg_and_orthogonal() {
        let mut seed = Stream::new(0x0BAD_F00D_DEAD_BEEF);
        for n in 1..=12 {
            let ai = integer_matrix(&mut seed, n);
            let mut a: Vec<f64> = ai.iter().flatten().map(|&v| v as f64).collect();
            let (trace, frob) = (
                (0..n).map(|i| a[i * n + i]).sum::<f64>(),
                a.iter().map(|x| x * x).sum::<f64>(),
            );
            hessenberg_in_place(&mut a, n);
            for i in 0..n {
                for j in 0..i.saturating_sub(1) {
                    assert_eq!(a[i * n + j], 0.0);
                }
            }
            assert!(
                ((0..n).map(|i| a[i * n + i]).sum::<f64>() - trace).abs()
                    <= 1e-12 * frob.sqrt().max(1.0)
            );
            assert!((a.iter().map(|x| x * x).sum::<f64>() - frob).abs() <= 1e-13 * frob.max(1.0));
        }
    }

    #[test]
    fn berkowitz_matches_exact_integer_polynomials() {
        let mut seed = Stream::new(0x2545_F491_4F6C_DD1D);
        for n in 1..=9 {
            for _ in 0..10 {
                let ai = integer_matrix(&mut seed, n);
                assert_eq!(berkowitz(&ai), exact_char_poly(&ai));
            }
        }
    }

    fn binomial(n: usize, k: usize) -> f64 {
        (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
    }
}
