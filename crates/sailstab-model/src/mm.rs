//! The Moveable Mass (MM) sail (paper Sec. III, Fig. 2b).
//!
//! Two mirrors at x_{L,R} = x_c ∓ (L ± εξ) r̂ and a point mass at
//! x_m = x_c + (1 − ε) ξ r̂ on damped springs (Eq. `eq:positions_mm`), with
//! r̂ = (cos θ, sin θ), ε = m₂/M (Eq. `eq:epsilon_M`). State
//! z = (x, y, θ, ξ, ẋ, ẏ, θ̇, ξ̇), non-dimensional units of
//! Eq. `eq:MLT_scale_factors`.

use crate::error::{in_range, ParamError, StateError};
use crate::params::{Value, HALF_PI};
use crate::sail::{c, check_finite, Sail, Scalar};
use serde::Serialize;
use std::ops::{Add, Div, Mul, Sub};

/// Validated parameters of the MM sail (non-dimensional).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MmParams {
    /// Minimum beam intensity δ₀ ≥ 0 (Eq. `eq:beam_profile`).
    pub delta0: f64,
    /// Mass ratio ε = m₂/M ∈ (0, 1) (Eq. `eq:epsilon_M`).
    pub epsilon: f64,
    /// Mirror angle φ ∈ (0, π/2).
    pub phi: f64,
    /// Spring constant k ≥ 0.
    pub k: f64,
    /// Damping coefficient Γ ≥ 0.
    pub gamma: f64,
}

/// MM parameters as a user states them: φ and k absolutely or relative to
/// φ_min and k_min.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MmSpec {
    pub delta0: f64,
    pub epsilon: f64,
    pub phi: Value,
    pub k: Value,
    pub gamma: f64,
}

impl Default for MmSpec {
    /// The paper's Sec. VI default set: δ₀ = 0, ε = 0.1, φ/φ_min = 1.05,
    /// k/k_min = 1.1, Γ = 10⁻².
    fn default() -> Self {
        MmSpec {
            delta0: 0.0,
            epsilon: 0.1,
            phi: Value::Ratio(1.05),
            k: Value::Ratio(1.1),
            gamma: 1e-2,
        }
    }
}

impl MmSpec {
    /// Resolves relative values: φ = (φ/φ_min)·φ_min(δ₀, ε), then
    /// k = (k/k_min)·k_min(δ₀, ε, φ). Validates every value.
    ///
    /// ```
    /// use sailstab_model::mm::MmSpec;
    /// let p = MmSpec::default().resolve().unwrap();
    /// assert!((sailstab_model::mm::phi_min(p.delta0, p.epsilon) - 0.769).abs() < 5e-4);
    /// ```
    pub fn resolve(&self) -> Result<MmParams, ParamError> {
        let delta0 = in_range("delta0", self.delta0, "[0, inf)", |d| d >= 0.0)?;
        let epsilon = in_range("epsilon", self.epsilon, "(0, 1)", |e| e > 0.0 && e < 1.0)?;
        let phi = match self.phi {
            Value::Ratio(r) => {
                in_range("phi_ratio", r, "(0, inf)", |r| r > 0.0)?;
                r * phi_min(delta0, epsilon)
            }
            Value::Absolute(v) => v,
        };
        let phi = in_range("phi", phi, "(0, pi/2)", |p| p > 0.0 && p < HALF_PI)?;
        let k = match self.k {
            Value::Ratio(r) => {
                in_range("k_ratio", r, "[0, inf)", |r| r >= 0.0)? * k_min(delta0, epsilon, phi)
            }
            Value::Absolute(v) => v,
        };
        let k = in_range("k", k, "[0, inf)", |k| k >= 0.0)?;
        let gamma = in_range("gamma", self.gamma, "[0, inf)", |g| g >= 0.0)?;
        Ok(MmParams {
            delta0,
            epsilon,
            phi,
            k,
            gamma,
        })
    }
}

impl MmParams {
    /// Validates absolute parameters.
    pub fn new(
        delta0: f64,
        epsilon: f64,
        phi: f64,
        k: f64,
        gamma: f64,
    ) -> Result<Self, ParamError> {
        MmSpec {
            delta0,
            epsilon,
            phi: Value::Absolute(phi),
            k: Value::Absolute(k),
            gamma,
        }
        .resolve()
    }
}

/// The minimum spring constant (Eq. `eq:kphi_min`, verified: it is the root
/// of Λ₀, and the Routh–Hurwitz boundary in k):
///
/// $$ k_{\min} = (1 + \delta_0)\,\varepsilon^2 \cos^2\phi \sin\phi. $$
pub fn k_min(delta0: f64, epsilon: f64, phi: f64) -> f64 {
    (1.0 + delta0) * epsilon * epsilon * phi.cos().powi(2) * phi.sin()
}

/// The minimum mirror angle (Eq. `eq:kphi_min`):
///
/// $$ \phi_{\min} = \cos^{-1}\Big[1 - \frac{9 + 6\delta_0 + \delta_0^2}{19 - 4\varepsilon + 14\delta_0 + 3\delta_0^2}\Big]^{1/2}. $$
///
/// The printed formula agrees with the boundary located numerically (the
/// Hurwitz determinant Δ₅ changes sign there; see the crate tests and
/// `docs/errata.md`).
pub fn phi_min(delta0: f64, epsilon: f64) -> f64 {
    let d = delta0;
    let frac = (9.0 + 6.0 * d + d * d) / (19.0 - 4.0 * epsilon + 14.0 * d + 3.0 * d * d);
    (1.0 - frac).sqrt().acos()
}

/// Λ₀…Λ₅ of P(λ) = λ²[λ⁶ + Λ₅λ⁵ + … + Λ₀] from first principles, indexed
/// `lambda[i] = Λ_i`. They equal the printed Eq. `eq:app:eom_coefficiences_mm`
/// except Λ₅ (see [`lambda_printed`] and `docs/errata.md`, E1):
///
/// $$ \Lambda_5 = \frac{2\Gamma}{\varepsilon(1-\varepsilon)} = -\operatorname{tr} J. $$
///
/// ```
/// use sailstab_model::mm::{lambda, MmParams};
/// let p = MmParams::new(0.1, 0.1, 0.9, 0.01, 0.04).unwrap();
/// let l = lambda(&p);
/// assert!((l[5] - 2.0 * 0.04 / (0.1 * 0.9)).abs() < 1e-15);
/// ```
pub fn lambda(p: &MmParams) -> [f64; 6] {
    lambda_at(p, p.k, p.gamma)
}

/// [`lambda`] as a generic function of k and Γ (the other parameters from
/// `p`): on dual numbers it gives the exact parameter derivatives ∂Λ_i/∂k and
/// ∂Λ_i/∂Γ that `locate coalescence` needs.
///
/// ```
/// use num_dual::Dual64;
/// use sailstab_model::mm::{lambda_at, MmParams};
/// let p = MmParams::new(0.1, 0.1, 0.9, 0.01, 0.04).unwrap();
/// let l = lambda_at(&p, Dual64::from(p.k), Dual64::new(p.gamma, 1.0));
/// assert!((l[5].eps - 2.0 / (0.1 * 0.9)).abs() < 1e-13); // ∂Λ₅/∂Γ
/// ```
pub fn lambda_at<D: Scalar>(p: &MmParams, k: D, gamma: D) -> [D; 6] {
    let mut l = lambda_printed_at(p, k, gamma);
    l[5] = gamma * (2.0 / (p.epsilon * (1.0 - p.epsilon)));
    l
}

/// Λ₀…Λ₅ verbatim as printed in Appendix D, Eq. `eq:app:eom_coefficiences_mm`
/// (Λ₅ = 2Γ/(1 − ε) is misprinted; kept for the checker).
pub fn lambda_printed(p: &MmParams) -> [f64; 6] {
    lambda_printed_at(p, p.k, p.gamma)
}

/// [`lambda_printed`] as a generic function of k and Γ.
pub fn lambda_printed_at<D: Scalar>(p: &MmParams, k: D, g: D) -> [D; 6] {
    lambda_printed_in(p.delta0, p.epsilon, p.phi, k, g)
}

/// Balls holding the first-principles Λ₀…Λ₅ ([`lambda`]) of the parameters
/// as the doubles they are: the closed form evaluated in ball arithmetic
/// `B` (every rounding, sin φ and cos φ included, in the radii; double
/// balls [`sailstab_poly::ball::Ball`] to about 1e-15 of the coefficients,
/// double-double balls [`sailstab_poly::ball::dd::DdBall`] to about
/// 1e-30). The closed form is the
/// exact polynomial of Eq. `eq:equations_of_motion_mm` (SymPy:
/// `tools/derivations/mm_char_poly.py`; the tests hold these balls to the
/// enclosure of the equations themselves through their Jacobian), so the
/// balls hold the exact coefficients: a bound for any route's floating
/// coefficients in a few µs, against 0.14 ms through the Jacobian.
pub fn lambda_enclosure<B: Scalar>(p: &MmParams) -> [B; 6] {
    let [d, e, phi, k, g] = [p.delta0, p.epsilon, p.phi, p.k, p.gamma].map(c::<B>);
    let mut l = lambda_printed_in(d, e, phi, k, g);
    l[5] = g * (c::<B>(2.0) / (e * (c::<B>(1.0) - e)));
    l
}

/// Eq. `eq:app:eom_coefficiences_mm`, k and Γ in the scalar `D`, the other
/// parameters in `K` (doubles: the operations of [`lambda_printed`] one for
/// one; balls: every rounding covered), the common factors computed once.
fn lambda_printed_in<D, K>(d: K, e: K, phi: K, k: D, g: D) -> [D; 6]
where
    K: Scalar,
    D: Scalar + Add<K, Output = D> + Sub<K, Output = D> + Mul<K, Output = D> + Div<K, Output = D>,
{
    let one = c::<K>(1.0);
    let (s, co) = phi.sin_cos();
    let c2 = co * co;
    let c4 = c2 * c2;
    let c6 = c4 * c2;
    let rest = one - e;
    let den = e * rest * rest;
    let d1 = one + d;
    let even = d1 * 16.0 * c6 / den;
    let odd = (c::<K>(2.0) + d - e) * 8.0 * c2 * s / den;
    [
        (k - d1 * e * e * c2 * s) * even,
        g * even,
        k * odd + d1 * 8.0 * c4 * ((one + d * e) * c2 - d1 * e) / (rest * rest),
        g * odd,
        (k * 2.0 + (c::<K>(2.0) + d) * 4.0 * e * c2 * s) / (e * rest),
        g * (c::<K>(2.0) / rest),
    ]
}

/// Descending monic coefficients [1, Λ₅, …, Λ₀] from Λ₀…Λ₅.
pub fn descending(lambda: &[f64; 6]) -> Vec<f64> {
    std::iter::once(1.0)
        .chain(lambda.iter().rev().copied())
        .collect()
}

/// The MM sail with its parameters, and the constants of its equations of
/// motion that they determine (computed once, not at every evaluation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MmSail {
    params: MmParams,
    constants: Constants<f64>,
}

impl MmSail {
    pub fn new(params: MmParams) -> MmSail {
        MmSail {
            params,
            constants: Constants::new(&params),
        }
    }

    pub fn params(&self) -> &MmParams {
        &self.params
    }
}

/// Intensities Ī(x_L), Ī(x_R) of Eq. `eq:beam_profile` at the mirrors.
fn intensities<D: Scalar>(delta0: f64, x: D, reach_l: D, reach_r: D, cos_t: D) -> (D, D) {
    let xl = x - reach_l * cos_t;
    let xr = x + reach_r * cos_t;
    (xl * xl + delta0, xr * xr + delta0)
}

/// The laser's terms at a state: the intensities Ī_{L,R} at the mirrors and
/// the sines and cosines of θ ∓ φ.
struct Mirrors<D> {
    il: D,
    ir: D,
    sl: D,
    cl: D,
    sr: D,
    cr: D,
}

/// The constants of Eq. `eq:equations_of_motion_mm` that φ and ε
/// determine: doubles (`K = f64`, the ordinary route) or scalars
/// (`K = D`, [`Sail::rhs_exact`]: nothing rounded outside the scalar).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Constants<K> {
    sin_p: K,
    cos_p: K,
    /// 1 − ε.
    rest: K,
    /// ε(1 − ε).
    product: K,
    /// sin φ/(1 − ε).
    lever: K,
}

impl Constants<f64> {
    fn new(p: &MmParams) -> Constants<f64> {
        let (sin_p, cos_p) = p.phi.sin_cos();
        Constants {
            sin_p,
            cos_p,
            rest: 1.0 - p.epsilon,
            product: p.epsilon * (1.0 - p.epsilon),
            lever: sin_p / (1.0 - p.epsilon),
        }
    }
}

impl<D: Scalar> Constants<D> {
    fn exact(p: &MmParams) -> Constants<D> {
        let (sin_p, cos_p) = c::<D>(p.phi).sin_cos();
        let e = c::<D>(p.epsilon);
        let rest = c::<D>(1.0) - e;
        Constants {
            sin_p,
            cos_p,
            rest,
            product: e * rest,
            lever: sin_p / rest,
        }
    }
}

/// [`Mirrors`] at `z`, with θ ∓ φ by the angle-addition formulas (one sine
/// and cosine of θ; those of φ given).
fn mirrors<D, K>(p: &MmParams, z: &[D; 8], k: &Constants<K>) -> Mirrors<D>
where
    D: Scalar + Mul<K, Output = D>,
    K: Copy,
{
    let (x, th, xi) = (z[0], z[2], z[3]);
    let (sin_t, cos_t) = th.sin_cos();
    let one = c::<D>(1.0);
    let exi = xi * p.epsilon;
    let (il, ir) = intensities(p.delta0, x, one + exi, one - exi, cos_t);
    Mirrors {
        il,
        ir,
        sl: sin_t * k.cos_p - cos_t * k.sin_p,
        cl: cos_t * k.cos_p + sin_t * k.sin_p,
        sr: sin_t * k.cos_p + cos_t * k.sin_p,
        cr: cos_t * k.cos_p - sin_t * k.sin_p,
    }
}

/// Eq. `eq:equations_of_motion_mm` from the mirrors' terms.
fn accelerations<D, K>(p: &MmParams, z: &[D; 8], m: &Mirrors<D>, k: &Constants<K>) -> [D; 8]
where
    D: Scalar + Mul<K, Output = D> + Div<K, Output = D>,
    K: Copy,
{
    let e = p.epsilon;
    let [_x, _y, _th, xi, vx, vy, vth, vxi] = *z;
    let one = c::<D>(1.0);
    let exi = xi * e;
    let fl = m.il * m.cl * m.cl;
    let fr = m.ir * m.cr * m.cr;
    let ax = -(fl * m.sl) - fr * m.sr;
    let ay = fl * m.cl + fr * m.cr;
    let inertia = one + exi * xi;
    let ath = -(exi * vxi * vth * 2.0) / inertia
        - ((one + exi) * fl - (one - exi) * fr) * k.cos_p / (inertia * k.rest);
    let axi = xi * vth * vth
        - (xi * (2.0 * p.k) + vxi * (2.0 * p.gamma)) / k.product
        - (fl - fr) * k.lever;
    [vx, vy, vth, vxi, ax, ay, ath, axi]
}

impl Sail<8> for MmSail {
    const NAME: &'static str = "mm";

    fn state_names(&self) -> [&'static str; 8] {
        ["x", "y", "theta", "xi", "vx", "vy", "vtheta", "vxi"]
    }

    /// Eq. `eq:equations_of_motion_mm` (a)–(d):
    ///
    /// $$\begin{aligned}
    /// \ddot x &= -\bar I_L \cos^2(\theta-\phi)\sin(\theta-\phi) - \bar I_R\cos^2(\theta+\phi)\sin(\theta+\phi),\\
    /// \ddot y &= \bar I_L\cos^3(\theta-\phi) + \bar I_R\cos^3(\theta+\phi),\\
    /// \ddot\theta &= -\frac{2\varepsilon\xi\dot\xi\dot\theta}{1+\varepsilon\xi^2} -
    ///   \frac{\cos\phi\,[(1+\varepsilon\xi)\bar I_L\cos^2(\theta-\phi) - (1-\varepsilon\xi)\bar I_R\cos^2(\theta+\phi)]}{(1-\varepsilon)(1+\varepsilon\xi^2)},\\
    /// \ddot\xi &= \xi\dot\theta^2 - \frac{2k\xi + 2\Gamma\dot\xi}{\varepsilon(1-\varepsilon)} -
    ///   \frac{\sin\phi\,[\bar I_L\cos^2(\theta-\phi) - \bar I_R\cos^2(\theta+\phi)]}{1-\varepsilon},
    /// \end{aligned}$$
    ///
    /// with Ī_{L,R} = δ₀ + (x ∓ (1 ± εξ) cos θ)².
    fn rhs<D: Scalar>(&self, z: &[D; 8]) -> [D; 8] {
        let k = &self.constants;
        let m = mirrors(&self.params, z, k);
        accelerations(&self.params, z, &m, k)
    }

    /// sin φ, cos φ, 1 − ε and ε(1 − ε) computed in `D`.
    fn rhs_exact<D: Scalar>(&self, z: &[D; 8]) -> [D; 8] {
        let k = Constants::<D>::exact(&self.params);
        let m = mirrors(&self.params, z, &k);
        accelerations(&self.params, z, &m, &k)
    }

    /// The right-hand side and both powers from one evaluation of the
    /// mirrors' terms.
    fn rhs_and_powers(&self, z: &[f64; 8]) -> ([f64; 8], Option<f64>, Option<f64>) {
        let k = &self.constants;
        let m = mirrors(&self.params, z, k);
        (
            accelerations(&self.params, z, &m, k),
            Some(2.0 * self.params.gamma * z[7] * z[7]),
            Some(m.il * m.cl + m.ir * m.cr),
        )
    }

    /// Eq. `eq:angle_restriction_mm`: 0 < φ ± θ < π/2.
    fn check_state(&self, z: &[f64; 8]) -> Result<(), StateError> {
        check_finite(&self.state_names(), z)?;
        for (condition, value) in [
            ("0 < phi + theta < pi/2", self.params.phi + z[2]),
            ("0 < phi - theta < pi/2", self.params.phi - z[2]),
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

    fn paper_point(&self) -> [f64; 8] {
        [0.0; 8]
    }

    fn closed_form_char_poly(&self) -> Vec<f64> {
        descending(&lambda(&self.params))
    }

    /// Eq. `eq:heat_generated`: the damped springs dissipate 2Γξ̇² (the
    /// generalised force on ξ is −2(kξ + Γξ̇)).
    fn dissipated_power(&self, z: &[f64; 8]) -> Option<f64> {
        Some(2.0 * self.params.gamma * z[7] * z[7])
    }

    /// Ī_L cos(θ − φ) + Ī_R cos(θ + φ): −n̂·ŷ = cos(θ ∓ φ) for the normals of
    /// Eq. `eq:normals_mirrors`.
    fn intercepted_power(&self, z: &[f64; 8]) -> Option<f64> {
        let m = mirrors(&self.params, z, &self.constants);
        Some(m.il * m.cl + m.ir * m.cr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The integrator's shared route gives what the three methods give, to
    /// the bit, at random states.
    #[test]
    fn the_shared_route_equals_the_three_methods() {
        let sail = MmSail::new(MmSpec::default().resolve().unwrap());
        let mut s = sailstab_testkit::Stream::new(29);
        for _ in 0..200 {
            let z: [f64; 8] = std::array::from_fn(|_| 0.5 * s.signed());
            let (f, w, e) = sail.rhs_and_powers(&z);
            assert_eq!(f, sail.rhs(&z));
            assert_eq!(w, sail.dissipated_power(&z));
            assert_eq!(e, sail.intercepted_power(&z));
        }
    }

    #[test]
    fn sec6_defaults_reproduce_printed_minima() {
        // Sec. VI: "φ_min ≈ 0.769 and k_min ≈ 3.45 × 10⁻³" for δ₀ = 0, ε = 0.1, φ/φ_min = 1.05.
        let p = MmSpec::default().resolve().unwrap();
        let pm = phi_min(0.0, 0.1);
        assert!((pm - 0.769).abs() < 5e-4, "phi_min = {pm}");
        assert!((p.phi - 1.05 * pm).abs() < 1e-15);
        let km = k_min(0.0, 0.1, p.phi);
        assert!((km - 3.45e-3).abs() < 5e-6, "k_min = {km}");
        assert!((p.k - 1.1 * km).abs() < 1e-18);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let bad = |s: MmSpec| s.resolve().unwrap_err().to_string();
        let d = MmSpec::default();
        assert!(bad(MmSpec { epsilon: 1.0, ..d }).contains("epsilon = 1"));
        assert!(bad(MmSpec { epsilon: 0.0, ..d }).contains("(0, 1)"));
        assert!(bad(MmSpec { delta0: -0.1, ..d }).contains("delta0 = -0.1"));
        assert!(bad(MmSpec {
            gamma: f64::NAN,
            ..d
        })
        .contains("gamma = NaN"));
        assert!(bad(MmSpec {
            k: Value::Absolute(-1.0),
            ..d
        })
        .contains("k = -1"));
        assert!(bad(MmSpec {
            phi: Value::Ratio(3.0),
            ..d
        })
        .contains("phi = "));
        assert!(bad(MmSpec {
            phi: Value::Absolute(f64::INFINITY),
            ..d
        })
        .contains("not a finite"));
    }

    #[test]
    fn validity_region() {
        let s = MmSail::new(MmSpec::default().resolve().unwrap());
        let mut z = [0.0; 8];
        assert!(s.check_state(&z).is_ok());
        z[2] = 0.9;
        let e = s.check_state(&z).unwrap_err().to_string();
        assert!(e.contains("eq:angle_restriction_mm"), "{e}");
    }

    #[test]
    fn lambda5_differs_from_print_only_by_one_over_epsilon() {
        let p = MmParams::new(0.1, 0.25, 0.9, 0.02, 0.3).unwrap();
        let (a, b) = (lambda(&p), lambda_printed(&p));
        assert_eq!(&a[..5], &b[..5]);
        assert!((a[5] * p.epsilon - b[5]).abs() < 1e-15);
    }
}
