//! The Moving Arms (MA) sail (paper Appendix B, Fig. 2c): two mirrors on arms
//! of length L joined by a damped torsion spring at a massless hinge, opening
//! half-angle α. State z = (x, y, θ, α, ẋ, ẏ, θ̇, α̇).
//!
//! Units: mass m_s = m₁, length L and time t_s = √(m₁Lc/(I₀A)); with these
//! the printed Eq. `eq:app:equations_of_motion_ma` is what d'Alembert's
//! principle gives. The printed Eq. `eq:MLT_scale_factors_ma` has M = 2m₁ in
//! place of m₁ (see [`crate::nominal`] and `docs/errata.md`, E3).

use crate::error::{in_range, ParamError, StateError};
use crate::params::HALF_PI;
use crate::sail::{check_finite, Sail, Scalar};
use num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::PI;

/// Validated parameters of the MA sail (non-dimensional).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MaParams {
    /// Minimum beam intensity δ₀ ≥ 0.
    pub delta0: f64,
    /// Mirror angle φ ∈ (0, π/2).
    pub phi: f64,
    /// Torsion spring constant k ≥ 0.
    pub k: f64,
    /// Damping coefficient Γ ≥ 0.
    pub gamma: f64,
    /// Rest half-angle α₀ ∈ (0, π), α₀ ≠ π/2 (the equations are singular there).
    pub alpha0: f64,
}

/// Default MA parameters. The paper gives no numbers for the MA sail; these
/// are ours: δ₀ = 0.1, φ = 0.2, k = 1, Γ = 0.1, α₀ = 1.
pub const DEFAULT: MaParams = MaParams {
    delta0: 0.1,
    phi: 0.2,
    k: 1.0,
    gamma: 0.1,
    alpha0: 1.0,
};

/// MA parameters as a user states them (validated by [`MaSpec::resolve`]).
/// The paper derives no φ_min or k_min for the MA sail, so every value is
/// absolute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaSpec {
    pub delta0: f64,
    pub phi: f64,
    pub k: f64,
    pub gamma: f64,
    pub alpha0: f64,
}

impl Default for MaSpec {
    /// [`DEFAULT`].
    fn default() -> Self {
        let MaParams {
            delta0,
            phi,
            k,
            gamma,
            alpha0,
        } = DEFAULT;
        MaSpec {
            delta0,
            phi,
            k,
            gamma,
            alpha0,
        }
    }
}

impl MaSpec {
    /// Validates every value ([`MaParams::new`]).
    pub fn resolve(&self) -> Result<MaParams, ParamError> {
        MaParams::new(self.delta0, self.phi, self.k, self.gamma, self.alpha0)
    }
}

/// How close to π/2 the rest angle α₀ may come.
const SINGULAR_MARGIN: f64 = 1e-9;

impl MaParams {
    /// Validates the parameters.
    pub fn new(delta0: f64, phi: f64, k: f64, gamma: f64, alpha0: f64) -> Result<Self, ParamError> {
        Ok(MaParams {
            delta0: in_range("delta0", delta0, "[0, inf)", |d| d >= 0.0)?,
            phi: in_range("phi", phi, "(0, pi/2)", |p| p > 0.0 && p < HALF_PI)?,
            k: in_range("k", k, "[0, inf)", |k| k >= 0.0)?,
            gamma: in_range("gamma", gamma, "[0, inf)", |g| g >= 0.0)?,
            alpha0: in_range("alpha0", alpha0, "(0, pi/2) or (pi/2, pi)", |a| {
                a > 0.0 && a < PI && (a - HALF_PI).abs() > SINGULAR_MARGIN
            })?,
        })
    }
}

/// Δ₁ of Eq. `eq:app:stab_conds_ma_Deltas`, evaluated at the half-angle `a`
/// (the paper evaluates it at α₀):
///
/// $$\Delta_1 = (\tfrac32 + 2\delta_0)\sin(2a-3\phi) - \sin(4a-3\phi) + \tfrac12\sin(2a-\phi)
///   + 2(1+\delta_0)\frac{\cos^2\phi}{\cos^2 a}\sin\phi.$$
///
/// Verified: k + Δ₁(a) is the constant term of the quadratic factor of the
/// characteristic polynomial of the Jacobian at α = a, whatever a is.
pub fn delta1<D: Scalar>(p: &MaParams, a: D) -> D {
    let (d, phi) = (p.delta0, p.phi);
    (a * 2.0 - 3.0 * phi).sin() * (1.5 + 2.0 * d) - (a * 4.0 - 3.0 * phi).sin()
        + (a * 2.0 - phi).sin() * 0.5
        + a.cos().powi(2).recip() * (2.0 * (1.0 + d) * phi.cos().powi(2) * phi.sin())
}

/// Δ₂ of Eq. `eq:app:stab_conds_ma_Deltas` at the half-angle `a`:
/// $$\Delta_2 = 4\Big(1 + \frac{\delta_0}{2\sin^2 a}\Big)\sin a\,\sin^2(a-\phi)\cos(a-\phi) = \Lambda_{21}/2.$$
pub fn delta2<D: Scalar>(p: &MaParams, a: D) -> D {
    let s = (a - p.phi).sin();
    (a.sin().powi(2).recip() * (p.delta0 / 2.0) + 1.0) * a.sin() * s * s * (a - p.phi).cos() * 4.0
}

/// Δ₃ verbatim as printed in Eq. `eq:app:stab_conds_ma_Deltas`, at α₀:
/// $$\Delta_3 = 1 - \frac{\tan^2(\alpha_0-\phi)[1 + \delta_0\csc^2\alpha_0]}{2(1+\delta_0\csc^2\alpha_0/2)^2}.$$
pub fn delta3_printed(p: &MaParams) -> f64 {
    let a = p.alpha0;
    let csc2 = 1.0 / a.sin().powi(2);
    1.0 - (a - p.phi).tan().powi(2) * (1.0 + p.delta0 * csc2)
        / (2.0 * (1.0 + p.delta0 * csc2 / 2.0).powi(2))
}

/// Coefficients of P(λ) = λ²[λ² + Λ₁₁λ + Λ₁₀][λ⁴ + Λ₂₁λ² + Λ₂₂]
/// (Eq. `eq:app:characteristic_ma`) of the Jacobian at α = a, x = θ = 0,
/// velocities zero, from first principles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MaFactors {
    pub lambda11: f64,
    pub lambda10: f64,
    pub lambda21: f64,
    pub lambda22: f64,
}

/// The factor coefficients at the half-angle `a`:
///
/// $$\Lambda_{11} = \Gamma,\quad \Lambda_{10} = k + \Delta_1(a),\quad \Lambda_{21} = 2\Delta_2(a),$$
/// $$\Lambda_{22} = 8(\delta_0 + \sin^2 a)\sin^6(a-\phi) + 4k(a-\alpha_0)\sin a\,\sin^3(a-\phi).$$
///
/// At the paper's point a = α₀ the last term vanishes and these reproduce the
/// printed Δ's. At the true equilibrium a = α* (see [`equilibrium_residual`])
/// Λ₂₂ = −8(δ₀ + sin²α*) sin⁵(α* − φ) sin φ / cos α* ([`lambda22_at_equilibrium`]).
pub fn factors(p: &MaParams, a: f64) -> MaFactors {
    let [lambda11, lambda10, lambda21, lambda22] = factors_at(p, p.k, p.gamma, a);
    MaFactors {
        lambda11,
        lambda10,
        lambda21,
        lambda22,
    }
}

/// [`factors`] as a generic function of k, Γ and the half-angle a (the other
/// parameters from `p`), as [Λ₁₁, Λ₁₀, Λ₂₁, Λ₂₂]: on dual numbers it gives
/// exact parameter derivatives.
pub fn factors_at<D: Scalar>(p: &MaParams, k: D, gamma: D, a: D) -> [D; 4] {
    let s = (a - p.phi).sin();
    [
        gamma,
        k + delta1(p, a),
        delta2(p, a) * 2.0,
        (a.sin().powi(2) + p.delta0) * s.powi(6) * 8.0
            + k * (a - p.alpha0) * a.sin() * s.powi(3) * 4.0,
    ]
}

/// [`equilibrium_residual`] as a generic function of k and a.
pub fn equilibrium_residual_at<D: Scalar>(p: &MaParams, k: D, a: D) -> D {
    let s = (a - p.phi).sin();
    k * (-a + p.alpha0) - (a.sin().powi(2) + p.delta0) * s * s * (a - p.phi).cos() * 2.0 / a.cos()
}

/// Λ₂₂ at a true equilibrium α*, where k(α₀ − α*) balances the laser torque:
/// $$\Lambda_{22} = -\frac{8(\delta_0+\sin^2\alpha^*)\sin^5(\alpha^*-\phi)\sin\phi}{\cos\alpha^*}.$$
/// Negative for φ < α* < π/2: a real positive eigenvalue, so the MA sail is
/// unstable about its true equilibrium there.
pub fn lambda22_at_equilibrium(p: &MaParams, alpha_star: f64) -> f64 {
    -8.0 * (p.delta0 + alpha_star.sin().powi(2)) * (alpha_star - p.phi).sin().powi(5) * p.phi.sin()
        / alpha_star.cos()
}

impl MaFactors {
    /// The product of the two factors, monic degree 6, descending powers.
    pub fn descending(&self) -> Vec<f64> {
        let (a1, a0, b2, b0) = (self.lambda11, self.lambda10, self.lambda21, self.lambda22);
        // (λ² + a1 λ + a0)(λ⁴ + b2 λ² + b0)
        vec![1.0, a1, a0 + b2, a1 * b2, a0 * b2 + b0, a1 * b0, a0 * b0]
    }
}

/// The α̈ residual of Eq. `eq:app:eom_ma_alpha` at x = θ = 0, velocities zero:
/// k(α₀ − α) − 2(δ₀ + sin²α) sin²(α − φ) cos(α − φ)/cos α. Zero at a true
/// equilibrium; at the paper's point α = α₀ it is −2(δ₀ + sin²α₀) sin²(α₀ − φ)
/// cos(α₀ − φ)/cos α₀ ≠ 0 unless α₀ = φ.
pub fn equilibrium_residual(p: &MaParams, a: f64) -> f64 {
    equilibrium_residual_at(p, p.k, a)
}

/// The eigenvalues verbatim as printed in Eq. `eq:app:eigenvalues_ma` with
/// the printed Δ's at α₀: λ₁,₂ = −½Γ{1 ± √(1 − 4(k + Δ₁)/Γ²)} and
/// λ₃…₆ = ±iΔ₂{1 ± √Δ₃}^{1/2}. The second line should read ±i√Δ₂{…}^{1/2}.
pub fn eigenvalues_printed(p: &MaParams) -> [Complex64; 6] {
    let a = p.alpha0;
    let (d1, d2, d3) = (delta1(p, a), delta2(p, a), delta3_printed(p));
    let g = Complex64::new(p.gamma, 0.0);
    let root = (Complex64::new(1.0, 0.0) - 4.0 * (p.k + d1) / (g * g)).sqrt();
    let l1 = -0.5 * g * (1.0 + root);
    let l2 = -0.5 * g * (1.0 - root);
    let sd3 = Complex64::new(d3, 0.0).sqrt();
    let i = Complex64::i();
    let p1 = i * d2 * (1.0 + sd3).sqrt();
    let p2 = i * d2 * (1.0 - sd3).sqrt();
    [l1, l2, p1, -p1, p2, -p2]
}

/// The MA sail with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaSail(pub MaParams);

impl Sail<8> for MaSail {
    const NAME: &'static str = "ma";

    fn state_names(&self) -> [&'static str; 8] {
        ["x", "y", "theta", "alpha", "vx", "vy", "vtheta", "valpha"]
    }

    /// Eq. `eq:app:equations_of_motion_ma` (a)–(d), with
    /// Ī_{L,R} = δ₀ + (x ∓ sin α cos θ)², s_{L,R} = sin(α ± θ − φ) and the
    /// spring force f = k(α₀ − α) − Γα̇:
    ///
    /// $$\begin{aligned}
    /// \ddot x &= \bar I_L s_L^2\cos(\alpha+\theta-\phi) - \bar I_R s_R^2\cos(\alpha-\theta-\phi) + f\sin\alpha\sin\theta,\\
    /// \ddot y &= \bar I_L s_L^3 + \bar I_R s_R^3 - f\sin\alpha\cos\theta,\\
    /// \ddot\theta &= -2\cot\alpha\,\dot\alpha\dot\theta - \frac{\sin(\alpha-\phi)}{\sin\alpha}[\bar I_L s_L^2 - \bar I_R s_R^2],\\
    /// \ddot\alpha &= \tan\alpha\,(\dot\alpha^2+\dot\theta^2) + f - \frac{\cos(\alpha-\phi)}{\cos\alpha}[\bar I_L s_L^2 + \bar I_R s_R^2].
    /// \end{aligned}$$
    fn rhs<D: Scalar>(&self, z: &[D; 8]) -> [D; 8] {
        let p = &self.0;
        let [x, _y, th, al, vx, vy, vth, val] = *z;
        let (sin_t, cos_t) = th.sin_cos();
        let (sin_a, cos_a) = al.sin_cos();
        let reach = sin_a * cos_t;
        let (xl, xr) = (x - reach, x + reach);
        let (il, ir) = (xl * xl + p.delta0, xr * xr + p.delta0);
        let (sl, cl) = (al + th - p.phi).sin_cos();
        let (sr, cr) = (al - th - p.phi).sin_cos();
        let (fl, fr) = (il * sl * sl, ir * sr * sr);
        let f = (-al + p.alpha0) * p.k - val * p.gamma;
        let ax = fl * cl - fr * cr + f * sin_a * sin_t;
        let ay = fl * sl + fr * sr - f * sin_a * cos_t;
        let ath = -(val * vth * 2.0 * cos_a) / sin_a - (fl - fr) * (al - p.phi).sin() / sin_a;
        let aal =
            (val * val + vth * vth) * sin_a / cos_a + f - (fl + fr) * (al - p.phi).cos() / cos_a;
        [vx, vy, vth, val, ax, ay, ath, aal]
    }

    /// 0 < α < π with α ≠ π/2 (the equations are singular at sin α = 0 and
    /// cos α = 0), and sin(α ± θ − φ) > 0 so that the beam meets the reflecting
    /// side of each mirror (n̂·ŷ < 0 with the normals of Eq. `eq:app:normals_mirrors`).
    fn check_state(&self, z: &[f64; 8]) -> Result<(), StateError> {
        check_finite(&self.state_names(), z)?;
        let (th, al) = (z[2], z[3]);
        let label = "eq:app:normals_mirrors";
        let checks = [
            ("0 < alpha < pi", al, al > 0.0 && al < PI),
            ("alpha != pi/2", al, (al - HALF_PI).abs() > SINGULAR_MARGIN),
            (
                "sin(alpha + theta - phi) > 0",
                (al + th - self.0.phi).sin(),
                (al + th - self.0.phi).sin() > 0.0,
            ),
            (
                "sin(alpha - theta - phi) > 0",
                (al - th - self.0.phi).sin(),
                (al - th - self.0.phi).sin() > 0.0,
            ),
        ];
        for (condition, value, ok) in checks {
            if !ok {
                return Err(StateError::Invalid {
                    condition,
                    label,
                    value,
                });
            }
        }
        Ok(())
    }

    /// (x, θ, α, ẋ, θ̇, α̇) = (0, 0, α₀, 0, 0, 0), Appendix B.
    fn paper_point(&self) -> [f64; 8] {
        let mut z = [0.0; 8];
        z[3] = self.0.alpha0;
        z
    }

    /// Needs the linearisation angle; at the paper's point α₀. Use
    /// [`factors`] with the solved equilibrium for the first-principles value.
    fn closed_form_char_poly(&self) -> Vec<f64> {
        factors(&self.0, self.0.alpha0).descending()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha0_at_half_pi_is_refused() {
        let e = MaParams::new(0.1, 0.2, 1.0, 0.1, HALF_PI)
            .unwrap_err()
            .to_string();
        assert!(e.contains("alpha0") && e.contains("(pi/2, pi)"), "{e}");
        assert!(MaParams::new(0.1, 0.2, 1.0, 0.1, 0.0).is_err());
        assert!(MaParams::new(0.1, 0.2, -1.0, 0.1, 1.0).is_err());
    }

    #[test]
    fn paper_point_is_not_an_equilibrium() {
        let p = DEFAULT;
        let r = equilibrium_residual(&p, p.alpha0);
        // −2(0.1 + sin²1) sin²0.8 cos0.8 / cos1 at the defaults.
        let expect =
            -2.0 * (0.1 + 1f64.sin().powi(2)) * 0.8f64.sin().powi(2) * 0.8f64.cos() / 1f64.cos();
        assert!((r - expect).abs() < 1e-15 && r.abs() > 0.5, "{r}");
    }

    #[test]
    fn printed_eigenvalues_square_delta2_where_the_root_belongs() {
        let p = DEFAULT;
        let f = factors(&p, p.alpha0);
        let printed = eigenvalues_printed(&p);
        // Roots of λ⁴ + Λ₂₁λ² + Λ₂₂: μ = λ² = −Δ₂(1 ∓ √Δ₃).
        let d2 = delta2(&p, p.alpha0);
        for l in &printed[2..] {
            let mu = l * l / d2; // printed λ² is −Δ₂²(1 ∓ √Δ₃); divided by Δ₂ it is a true root
            let res = mu * mu + f.lambda21 * mu + f.lambda22;
            assert!(res.norm() < 1e-12 * f.lambda21.powi(2), "{res}");
        }
    }
}
