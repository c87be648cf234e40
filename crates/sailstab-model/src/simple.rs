//! The simple rigid sail (paper Fig. 2a, Appendix A): two mirrors on a rigid
//! massless rod, no internal degree of freedom. State z = (x, y, θ, ẋ, ẏ, θ̇).
//!
//! Its equations are those of the MM sail without Eq. `eq:eom_mm_xi` and with
//! ε → 0 (Sec. III): the sail is marginally stable at best.

use crate::error::{in_range, ParamError, StateError};
use crate::params::{Value, HALF_PI};
use crate::sail::{c, check_finite, Sail, Scalar};
use serde::Serialize;

/// Validated parameters of the simple sail.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimpleParams {
    /// Minimum beam intensity δ₀ ≥ 0.
    pub delta0: f64,
    /// Mirror angle φ ∈ (0, π/2).
    pub phi: f64,
}

/// Simple-sail parameters as a user states them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimpleSpec {
    pub delta0: f64,
    pub phi: Value,
}

impl Default for SimpleSpec {
    /// δ₀ = 0 and φ/φ_min = 1.05, as in the paper's Sec. VI default set.
    fn default() -> Self {
        SimpleSpec {
            delta0: 0.0,
            phi: Value::Ratio(1.05),
        }
    }
}

impl SimpleSpec {
    /// Resolves φ/φ_min against the first-principles [`phi_min`].
    pub fn resolve(&self) -> Result<SimpleParams, ParamError> {
        let delta0 = in_range("delta0", self.delta0, "[0, inf)", |d| d >= 0.0)?;
        let phi = match self.phi {
            Value::Ratio(r) => in_range("phi_ratio", r, "(0, inf)", |r| r > 0.0)? * phi_min(delta0),
            Value::Absolute(v) => v,
        };
        let phi = in_range("phi", phi, "(0, pi/2)", |p| p > 0.0 && p < HALF_PI)?;
        Ok(SimpleParams { delta0, phi })
    }
}

/// Λ₄ of P(λ) = λ²[λ⁴ + Λ₄λ² + Λ₂] (Appendix A, verified):
/// $$\Lambda_4 = 4(2+\delta_0)\cos^2\phi\sin\phi.$$
pub fn lambda4(p: &SimpleParams) -> f64 {
    4.0 * (2.0 + p.delta0) * p.phi.cos().powi(2) * p.phi.sin()
}

/// Λ₂ of Appendix A (verified): $$\Lambda_2 = 8(1+\delta_0)\cos^6\phi.$$
pub fn lambda2(p: &SimpleParams) -> f64 {
    8.0 * (1.0 + p.delta0) * p.phi.cos().powi(6)
}

/// The minimum mirror angle from first principles. Marginal stability needs
/// real μ = λ² roots, i.e. Λ₄² ≥ 4Λ₂, which is
/// (2 + δ₀)² sin²φ ≥ 2(1 + δ₀) cos²φ:
///
/// $$\phi_{\min} = \tan^{-1}\frac{\sqrt{2(1+\delta_0)}}{2+\delta_0}.$$
///
/// Appendix A prints the argument without the square root
/// ([`phi_min_printed`]); see `docs/errata.md`, E2.
///
/// ```
/// let pm = sailstab_model::simple::phi_min(0.0);
/// assert!((pm - (0.5f64).sqrt().atan()).abs() < 1e-15);
/// ```
pub fn phi_min(delta0: f64) -> f64 {
    ((2.0 * (1.0 + delta0)).sqrt() / (2.0 + delta0)).atan()
}

/// φ_min verbatim as printed in Appendix A: tan⁻¹[2(1 + δ₀)/(2 + δ₀)²].
pub fn phi_min_printed(delta0: f64) -> f64 {
    (2.0 * (1.0 + delta0) / ((2.0 + delta0) * (2.0 + delta0))).atan()
}

/// The simple sail with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimpleSail(pub SimpleParams);

/// The right-hand side with cos φ given (a double, or a scalar for
/// [`Sail::rhs_exact`]).
fn equations<D, K>(p: &SimpleParams, z: &[D; 6], cos_p: K) -> [D; 6]
where
    D: Scalar + std::ops::Mul<K, Output = D>,
{
    let [x, _y, th, vx, vy, vth] = *z;
    let cos_t = th.cos();
    let (xl, xr) = (x - cos_t, x + cos_t);
    let (il, ir) = (xl * xl + p.delta0, xr * xr + p.delta0);
    let (sl, cl) = (th - p.phi).sin_cos();
    let (sr, cr) = (th + p.phi).sin_cos();
    let (fl, fr) = (il * cl * cl, ir * cr * cr);
    let ax = -(fl * sl) - fr * sr;
    let ay = fl * cl + fr * cr;
    let ath = -(fl - fr) * cos_p;
    [vx, vy, vth, ax, ay, ath]
}

impl Sail<6> for SimpleSail {
    const NAME: &'static str = "simple";

    fn state_names(&self) -> [&'static str; 6] {
        ["x", "y", "theta", "vx", "vy", "vtheta"]
    }

    /// Eq. `eq:equations_of_motion_mm` (a)–(c) at ε = 0 without ξ:
    ///
    /// $$\begin{aligned}
    /// \ddot x &= -\bar I_L\cos^2(\theta-\phi)\sin(\theta-\phi) - \bar I_R\cos^2(\theta+\phi)\sin(\theta+\phi),\\
    /// \ddot y &= \bar I_L\cos^3(\theta-\phi) + \bar I_R\cos^3(\theta+\phi),\\
    /// \ddot\theta &= -\cos\phi\,[\bar I_L\cos^2(\theta-\phi) - \bar I_R\cos^2(\theta+\phi)],
    /// \end{aligned}$$
    ///
    /// with Ī_{L,R} = δ₀ + (x ∓ cos θ)².
    fn rhs<D: Scalar>(&self, z: &[D; 6]) -> [D; 6] {
        equations(&self.0, z, self.0.phi.cos())
    }

    /// cos φ computed in `D`.
    fn rhs_exact<D: Scalar>(&self, z: &[D; 6]) -> [D; 6] {
        equations(&self.0, z, c::<D>(self.0.phi).cos())
    }

    /// 0 < φ ± θ < π/2, as for the MM sail (Eq. `eq:angle_restriction_mm`).
    fn check_state(&self, z: &[f64; 6]) -> Result<(), StateError> {
        check_finite(&self.state_names(), z)?;
        for (condition, value) in [
            ("0 < phi + theta < pi/2", self.0.phi + z[2]),
            ("0 < phi - theta < pi/2", self.0.phi - z[2]),
        ] {
            if !(value > 0.0 && value < HALF_PI) {
                return Err(StateError::Invalid {
                    condition,
                    label: "eq:angle_restriction_mm",
                    value,
                });
            }
        }
        Ok(())
    }

    fn paper_point(&self) -> [f64; 6] {
        [0.0; 6]
    }

    fn closed_form_char_poly(&self) -> Vec<f64> {
        vec![1.0, 0.0, lambda4(&self.0), 0.0, lambda2(&self.0)]
    }

    /// No damper: nothing is dissipated.
    fn dissipated_power(&self, _z: &[f64; 6]) -> Option<f64> {
        Some(0.0)
    }

    /// Ī_L cos(θ − φ) + Ī_R cos(θ + φ), as for the MM sail at ε = 0.
    fn intercepted_power(&self, z: &[f64; 6]) -> Option<f64> {
        let p = &self.0;
        let cos_t = z[2].cos();
        let (xl, xr) = (z[0] - cos_t, z[0] + cos_t);
        let (il, ir) = (xl * xl + p.delta0, xr * xr + p.delta0);
        Some(il * (z[2] - p.phi).cos() + ir * (z[2] + p.phi).cos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_phi_min_lacks_the_square_root() {
        for d in [0.0, 0.1, 0.3, 2.0] {
            let t = phi_min(d).tan();
            assert!((t * t - phi_min_printed(d).tan()).abs() < 1e-15);
        }
        // δ₀ = 0: tan⁻¹(1/√2) = 0.6155 against the printed tan⁻¹(1/2) = 0.4636.
        assert!((phi_min(0.0) - 0.615_479_708_670_387_3).abs() < 1e-15);
        assert!((phi_min_printed(0.0) - 0.463_647_609_000_806_1).abs() < 1e-15);
    }

    #[test]
    fn discriminant_vanishes_at_phi_min() {
        for d in [0.0, 0.2, 1.0] {
            let p = SimpleParams {
                delta0: d,
                phi: phi_min(d),
            };
            let disc = lambda4(&p).powi(2) - 4.0 * lambda2(&p);
            assert!(disc.abs() < 1e-13 * lambda4(&p).powi(2), "disc = {disc}");
        }
    }
}
