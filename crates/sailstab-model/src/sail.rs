//! The interface every sail model implements.

use crate::error::StateError;
use num_dual::DualNum;

/// The scalar type the equations of motion are written over: `f64` for plain
/// evaluation, num-dual's dual numbers for exact derivatives. One generic
/// function serves both, so a derivative can never drift from the model.
pub trait Scalar: DualNum<Primitive = f64> + Copy {}
impl<D: DualNum<Primitive = f64> + Copy> Scalar for D {}

/// A sail model: a first-order system dz/dt = f(z; p) of dimension `N`.
///
/// The state holds the `N/2` generalised coordinates followed by their
/// velocities. The coordinate y along the beam is cyclic (no right-hand side
/// depends on y or ẏ), which produces the trivial factor λ² of every
/// characteristic polynomial.
pub trait Sail<const N: usize> {
    /// Short model name as used on the command line (`mm`, `ma`, `simple`).
    const NAME: &'static str;
    /// Index in the state of the cyclic coordinate y, the position along
    /// the beam (ẏ is at `N/2 + cyclic()`).
    fn cyclic(&self) -> usize {
        1
    }

    /// Names of the state components, in order.
    fn state_names(&self) -> [&str; N];

    /// The right-hand side f(z; p) of the non-dimensional equations of motion.
    fn rhs<D: Scalar>(&self, z: &[D; N]) -> [D; N];

    /// [`Sail::rhs`] with every constant the parameters determine computed
    /// in `D` too (sin φ, say), for the rigorous enclosure
    /// ([`crate::enclosure`]): where `rhs` rounds such a constant once in
    /// double precision, its rounding would escape the balls. The same as
    /// `rhs` for a sail that computes nothing outside the scalar.
    fn rhs_exact<D: Scalar>(&self, z: &[D; N]) -> [D; N] {
        self.rhs(z)
    }

    /// f(z) and J = ∂f/∂z at `z`, exact: by default the AD Jacobian of
    /// [`Sail::rhs`] ([`crate::jacobian::jacobian`], the reference route). A
    /// sail may answer faster where it can (a design at rest:
    /// [`crate::dalembert::rest_derivatives`]); tests hold the two
    /// together.
    fn jacobian(&self, z: &[f64; N]) -> ([f64; N], [[f64; N]; N])
    where
        Self: Sized,
    {
        crate::jacobian::jacobian(self, z)
    }

    /// Checks that `z` lies where the equations of motion hold.
    fn check_state(&self, z: &[f64; N]) -> Result<(), StateError>;

    /// The point the paper linearises about (velocities zero, y = 0).
    fn paper_point(&self) -> [f64; N];

    /// The monic non-trivial factor of the characteristic polynomial from the
    /// first-principles closed form, in descending powers (leading 1 first).
    fn closed_form_char_poly(&self) -> Vec<f64>;

    /// The power the damper dissipates at `z` (non-dimensional), where the
    /// model defines it: the integrand of the heat W_Γ of
    /// Eq. `eq:heat_generated`. `None` where it is not defined yet.
    fn dissipated_power(&self, _z: &[f64; N]) -> Option<f64> {
        None
    }

    /// The laser power the mirrors intercept at `z` per I₀A,
    /// Σ_i Ī(x_i)(−n̂_i·ŷ) (the integrand of Eq. `eq:energy_absorbed`
    /// without its factor c t_s/2L), where the model defines it.
    fn intercepted_power(&self, _z: &[f64; N]) -> Option<f64> {
        None
    }

    /// The right-hand side, [`Sail::dissipated_power`] and
    /// [`Sail::intercepted_power`] at `z` together: the integrator's call,
    /// which a model may answer from shared terms (the three methods by
    /// default; tests hold the two routes together).
    fn rhs_and_powers(&self, z: &[f64; N]) -> ([f64; N], Option<f64>, Option<f64>) {
        (
            self.rhs(z),
            self.dissipated_power(z),
            self.intercepted_power(z),
        )
    }
}

/// Checks every component of `z` for finiteness.
pub fn check_finite<const N: usize>(names: &[&str; N], z: &[f64; N]) -> Result<(), StateError> {
    for (name, &value) in names.iter().zip(z) {
        if !value.is_finite() {
            return Err(StateError::NotFinite {
                name: name.to_string(),
                value,
            });
        }
    }
    Ok(())
}

/// Builds a constant of the scalar type.
#[inline]
pub fn c<D: Scalar>(x: f64) -> D {
    D::from(x)
}
