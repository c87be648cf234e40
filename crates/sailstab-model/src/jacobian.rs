//! The exact Jacobian ∂f/∂z of a sail's equations of motion by forward-mode
//! automatic differentiation (num-dual): the same generic `rhs` that gives f
//! is evaluated on dual numbers, so the derivative is exact to rounding.

use crate::sail::Sail;
use nalgebra::SVector;
use num_dual::{jacobian as ad_jacobian, DualSVec64};

/// f(z) and J = ∂f/∂z at `z`, rows of J indexed by the component of f.
///
/// ```
/// use sailstab_model::{jacobian::jacobian, mm::{MmSail, MmSpec}};
/// let sail = MmSail::new(MmSpec::default().resolve().unwrap());
/// let (f, j) = jacobian(&sail, &[0.0; 8]);
/// assert_eq!(f[4], 0.0);          // no lateral force at the equilibrium
/// assert_eq!(j[0][4], 1.0);       // dx/dt = ẋ
/// assert_eq!(j[7][7], -2.0 * sail.params().gamma / (0.1 * 0.9)); // ∂ξ̈/∂ξ̇
/// ```
pub fn jacobian<S: Sail<N>, const N: usize>(sail: &S, z: &[f64; N]) -> ([f64; N], [[f64; N]; N]) {
    let g = |v: SVector<DualSVec64<N>, N>| {
        let zd: [DualSVec64<N>; N] = std::array::from_fn(|i| v[i]);
        SVector::from(sail.rhs(&zd))
    };
    let (f, j) = ad_jacobian(g, &SVector::from(*z));
    (
        std::array::from_fn(|i| f[i]),
        std::array::from_fn(|r| std::array::from_fn(|c| j[(r, c)])),
    )
}
