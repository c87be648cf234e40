//! Polynomials built from their roots, or drawn at random, for the
//! crate's tests.

use num_complex::Complex64;

/// Monic real polynomial with the real roots `x` and the conjugate
/// pairs `w ± conj w` (descending coefficients).
pub(crate) fn from_roots(x: &[f64], w: &[Complex64]) -> Vec<f64> {
    let mut c = vec![1.0];
    let mut times = |f: &[f64]| {
        let mut next = vec![0.0; c.len() + f.len() - 1];
        for (i, a) in c.iter().enumerate() {
            for (j, b) in f.iter().enumerate() {
                next[i + j] += a * b;
            }
        }
        c = next;
    };
    x.iter().for_each(|x| times(&[1.0, -x]));
    w.iter()
        .for_each(|w| times(&[1.0, -2.0 * w.re, w.norm_sqr()]));
    c
}

/// [`from_roots`] from a list of all the roots, each non-real one with its
/// conjugate listed too (the lower members are not used).
pub(crate) fn from_listed_roots(roots: &[Complex64]) -> Vec<f64> {
    let x: Vec<f64> = roots.iter().filter(|r| r.im == 0.0).map(|r| r.re).collect();
    let w: Vec<Complex64> = roots.iter().filter(|r| r.im > 0.0).copied().collect();
    debug_assert_eq!(x.len() + 2 * w.len(), roots.len());
    from_roots(&x, &w)
}

/// A monic polynomial of degree `n`, its other coefficients uniform in
/// [−1, 1) from `s` (descending).
pub(crate) fn random_monic(s: &mut sailstab_testkit::Stream, n: usize) -> Vec<f64> {
    std::iter::once(1.0)
        .chain((0..n).map(|_| s.signed()))
        .collect()
}
