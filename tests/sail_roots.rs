//! The sail polynomials through the root finder, checked against an
//! independent route: the eigenvalues of the Jacobian itself (faer's dense
//! eigensolver), which never form the characteristic polynomial.

use faer::Mat;
use num_complex::Complex64;
use proptest::prelude::*;
use sailstab_model::linearise::linearise;
use sailstab_model::ma::{MaParams, MaSail};
use sailstab_model::mm::{MmParams, MmSail};
use sailstab_model::modes::petermann_factor;
use sailstab_model::sail::Sail;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::Roots;

/// The Jacobian without the cyclic y, ẏ rows and columns.
fn reduced(j: &[Vec<f64>], y: usize, vy: usize) -> Vec<Vec<f64>> {
    let keep: Vec<usize> = (0..j.len()).filter(|&i| i != y && i != vy).collect();
    keep.iter()
        .map(|&r| keep.iter().map(|&c| j[r][c]).collect())
        .collect()
}

/// Eigenvalues of `j` (faer's dense eigensolver).
fn eigenvalues(j: &[Vec<f64>]) -> Vec<Complex64> {
    let m = Mat::<f64>::from_fn(j.len(), j.len(), |r, c| j[r][c]);
    m.eigenvalues()
        .unwrap()
        .into_iter()
        .map(|z| Complex64::new(z.re, z.im))
        .collect()
}

/// Every eigenvalue of the reduced Jacobian `j` lies in a reported disc, up
/// to the eigensolver's own error: a backward error of ‖E‖ ≤ 1e-13‖J‖_F
/// (n·u with room) moves a simple eigenvalue by at most √K‖E‖ to first
/// order, K its Petermann factor (the squared condition number,
/// [`petermann_factor`]).
fn check(roots: &Roots, j: &[Vec<f64>]) -> Result<(), String> {
    let norm = j.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    for z in eigenvalues(j) {
        let d = roots
            .roots
            .iter()
            .map(|r| (r.value() - z).norm() - r.radius)
            .fold(f64::INFINITY, f64::min);
        let k = petermann_factor(j, z).ok_or("no eigenvectors")?;
        let allowed = 1e-13 * norm.max(1.0) * k.sqrt();
        if d > allowed {
            return Err(format!(
                "eigenvalue {z} is {d:e} outside every disc (allowed {allowed:e}, K = {k:e}): {:?}",
                roots.roots
            ));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn mm_roots_are_the_jacobian_eigenvalues(
        d in 0.0..0.5f64, e in 0.05..0.5f64, phi in 0.3..1.4f64, k in 0.0..1.0f64, g in 0.0..1.0f64,
    ) {
        let sail = MmSail::new(MmParams::new(d, e, phi, k, g).unwrap());
        let lin = linearise(&sail).unwrap();
        let poly = Poly::new(&lin.char_poly).unwrap();
        let roots = poly.roots().unwrap();
        prop_assert_eq!(roots.roots.iter().map(|r| r.multiplicity).sum::<usize>(), 6);
        let j = reduced(&lin.jacobian, sail.cyclic(), 4 + sail.cyclic());
        if let Err(msg) = check(&roots, &j) {
            return Err(TestCaseError::fail(msg));
        }
    }

    #[test]
    fn ma_roots_are_the_jacobian_eigenvalues(
        d in 0.0..0.5f64, phi in 0.05..0.5f64, k in 0.2..3.0f64, g in 0.0..1.0f64, a0 in 0.7..1.5f64,
    ) {
        let sail = MaSail(MaParams::new(d, phi, k, g, a0).unwrap());
        let lin = linearise(&sail).unwrap();
        let roots = Poly::new(&lin.char_poly).unwrap().roots().unwrap();
        let j = reduced(&lin.jacobian, sail.cyclic(), 4 + sail.cyclic());
        if let Err(msg) = check(&roots, &j) {
            return Err(TestCaseError::fail(msg));
        }
    }
}
