//! The sail polynomials through the root finder, checked against an
//! independent route: the eigenvalues of the Jacobian itself (faer's dense
//! eigensolver), which never form the characteristic polynomial.

use faer::Mat;
use proptest::prelude::*;
use sailstab_model::linearise::linearise;
use sailstab_model::ma::{MaParams, MaSail};
use sailstab_model::mm::{MmParams, MmSail};
use sailstab_model::sail::Sail;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::Roots;

/// Eigenvalues of the Jacobian without the cyclic y, ẏ rows and columns.
fn jacobian_eigenvalues(j: &[Vec<f64>], y: usize, vy: usize) -> Vec<(f64, f64)> {
    let keep: Vec<usize> = (0..j.len()).filter(|&i| i != y && i != vy).collect();
    let m = Mat::<f64>::from_fn(keep.len(), keep.len(), |r, c| j[keep[r]][keep[c]]);
    m.eigenvalues()
        .unwrap()
        .into_iter()
        .map(|z| (z.re, z.im))
        .collect()
}

/// Every Jacobian eigenvalue lies in a reported disc, up to the eigensolver's
/// own backward error (‖J‖·1e-12 here; larger only near multiple roots,
/// where it is ~√(u)‖J‖).
fn check(roots: &Roots, ev: &[(f64, f64)], j: &[Vec<f64>]) -> Result<(), String> {
    let norm = j.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    for &(re, im) in ev {
        let d = roots
            .roots
            .iter()
            .map(|r| ((r.re - re).powi(2) + (r.im - im).powi(2)).sqrt() - r.radius)
            .fold(f64::INFINITY, f64::min);
        if d > 1e-7 * norm.max(1.0) {
            return Err(format!(
                "eigenvalue {re} + {im}i is {d:e} outside every disc: {:?}",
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
        let sail = MmSail(MmParams::new(d, e, phi, k, g).unwrap());
        let lin = linearise(&sail).unwrap();
        let poly = Poly::new(&lin.char_poly).unwrap();
        let roots = poly.roots().unwrap();
        prop_assert_eq!(roots.roots.iter().map(|r| r.multiplicity).sum::<usize>(), 6);
        let ev = jacobian_eigenvalues(&lin.jacobian, <MmSail as Sail<8>>::Y, <MmSail as Sail<8>>::VY);
        if let Err(msg) = check(&roots, &ev, &lin.jacobian) {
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
        let ev = jacobian_eigenvalues(&lin.jacobian, <MaSail as Sail<8>>::Y, <MaSail as Sail<8>>::VY);
        if let Err(msg) = check(&roots, &ev, &lin.jacobian) {
            return Err(TestCaseError::fail(msg));
        }
    }
}
