//! The characteristic polynomial as a function of the spring constant k and
//! the damping Γ, with its exact parameter derivatives ∂P/∂k and ∂P/∂Γ by
//! forward-mode automatic differentiation (num-dual). This is what Newton's
//! method on P = P′ = 0 in (k, Γ, λ) needs (`locate coalescence`).
//!
//! The coefficients are the first-principles closed forms, which the
//! property tests hold against the AD route through the equations of motion:
//! [`crate::mm::lambda_at`] for the MM sail, and for the MA sail
//! [`crate::ma::factors_at`] at the solved equilibrium α*(k), whose
//! k-derivative comes from one Newton step on the equilibrium residual taken
//! in dual numbers from the converged α* (the implicit function theorem:
//! dα*/dk = −(∂r/∂k)/(∂r/∂α)).

use crate::equilibrium::{solve, NewtonParams};
use crate::error::ModelError;
use crate::ma::{self, MaParams, MaSail};
use crate::mm::{self, MmParams};
use crate::sail::Scalar;
use num_dual::Dual64;
pub use sailstab_poly::jet::PolyJet;

/// A sail whose characteristic polynomial can be evaluated, with exact
/// derivatives, at any spring constant k and damping Γ.
pub trait KGammaFamily {
    /// The sail's own k and Γ.
    fn k_gamma(&self) -> (f64, f64);

    /// P, ∂P/∂k and ∂P/∂Γ at (k, Γ), the other parameters held fixed.
    fn jet(&self, k: f64, gamma: f64) -> Result<PolyJet, ModelError>;
}

/// Splits the coefficients evaluated at (k + dk, Γ) and at (k, Γ + dΓ) into
/// a jet; `f` gives descending coefficients for dual k and Γ.
fn jet_of<F>(k: f64, gamma: f64, f: F) -> Result<PolyJet, ModelError>
where
    F: Fn(Dual64, Dual64) -> Result<Vec<Dual64>, ModelError>,
{
    let by_k = f(Dual64::new(k, 1.0), Dual64::from(gamma))?;
    let by_gamma = f(Dual64::from(k), Dual64::new(gamma, 1.0))?;
    let jet = PolyJet {
        p: by_k.iter().map(|c| c.re).collect(),
        dp_ds: by_k.iter().map(|c| c.eps).collect(),
        dp_dt: by_gamma.iter().map(|c| c.eps).collect(),
    };
    let all = jet.p.iter().chain(&jet.dp_ds).chain(&jet.dp_dt);
    if all.into_iter().any(|c| !c.is_finite()) {
        return Err(ModelError::NonFinite {
            what: "the characteristic polynomial or its parameter derivatives",
        });
    }
    Ok(jet)
}

impl KGammaFamily for MmParams {
    fn k_gamma(&self) -> (f64, f64) {
        (self.k, self.gamma)
    }

    /// P(λ) = λ⁶ + Λ₅λ⁵ + … + Λ₀ with Λ from [`mm::lambda_at`].
    ///
    /// ```
    /// use sailstab_model::{mm::{MmSpec, lambda}, parametric::KGammaFamily};
    /// let p = MmSpec::default().resolve().unwrap();
    /// let jet = p.jet(p.k, p.gamma).unwrap();
    /// assert_eq!(jet.p[6], lambda(&p)[0]);
    /// assert!(jet.dp_dt[0] == 0.0 && jet.dp_dt[2] == 0.0); // Λ₄ has no Γ
    /// ```
    fn jet(&self, k: f64, gamma: f64) -> Result<PolyJet, ModelError> {
        MmParams::new(self.delta0, self.epsilon, self.phi, k, gamma)?;
        jet_of(k, gamma, |k, g| Ok(monic(&mm::lambda_at(self, k, g))))
    }
}

impl KGammaFamily for MaParams {
    fn k_gamma(&self) -> (f64, f64) {
        (self.k, self.gamma)
    }

    /// (λ² + Λ₁₁λ + Λ₁₀)(λ⁴ + Λ₂₁λ² + Λ₂₂) from [`ma::factors_at`] at the
    /// equilibrium α*(k) solved anew at each k.
    fn jet(&self, k: f64, gamma: f64) -> Result<PolyJet, ModelError> {
        let p = MaParams::new(self.delta0, self.phi, k, gamma, self.alpha0)?;
        let eq = solve(&MaSail(p), &NewtonParams::default())?;
        let alpha = eq.state[3];
        jet_of(k, gamma, |k, g| {
            let a = implicit_alpha(&p, k, alpha);
            Ok(ma_descending(ma::factors_at(&p, k, g, a)))
        })
    }
}

/// α* as a dual number in k: one Newton step on r(α; k) = 0 from the
/// converged α*, taken in dual arithmetic, carries dα*/dk exactly.
fn implicit_alpha(p: &MaParams, k: Dual64, alpha: f64) -> Dual64 {
    let r = ma::equilibrium_residual_at(p, k, Dual64::from(alpha));
    let dr_da = ma::equilibrium_residual_at(p, Dual64::from(k.re), Dual64::new(alpha, 1.0)).eps;
    Dual64::from(alpha) - r / dr_da
}

/// [1, Λ₅, …, Λ₀] from Λ₀…Λ₅.
fn monic<D: Scalar>(lambda: &[D; 6]) -> Vec<D> {
    std::iter::once(D::one())
        .chain(lambda.iter().rev().copied())
        .collect()
}

/// The product of the MA factors [Λ₁₁, Λ₁₀, Λ₂₁, Λ₂₂], descending.
fn ma_descending<D: Scalar>([a1, a0, b2, b0]: [D; 4]) -> Vec<D> {
    vec![
        D::one(),
        a1,
        a0 + b2,
        a1 * b2,
        a0 * b2 + b0,
        a1 * b0,
        a0 * b0,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linearise::linearise;
    use crate::ma::DEFAULT;
    use crate::mm::MmSpec;
    use sailstab_testkit::max_rel_diff;

    /// The MA jet's P equals the AD route's polynomial at the solved
    /// equilibrium, and its k-derivative the slope of that route between
    /// nearby k (a loose check on the implicit derivative: the AD route
    /// gives values, not parameter derivatives).
    #[test]
    fn ma_jet_matches_the_ad_route() {
        let p = DEFAULT;
        let jet = p.jet(p.k, p.gamma).unwrap();
        let ad = linearise(&MaSail(p)).unwrap().char_poly;
        assert!(
            max_rel_diff(&jet.p, &ad, 1e-14) < 1e-10,
            "{:?} {:?}",
            jet.p,
            ad
        );
        let h = 1e-5;
        let at = |k: f64| {
            let q = MaParams::new(p.delta0, p.phi, k, p.gamma, p.alpha0).unwrap();
            linearise(&MaSail(q)).unwrap().char_poly
        };
        let (lo, hi) = (at(p.k - h), at(p.k + h));
        for i in 1..7 {
            let slope = (hi[i] - lo[i]) / (2.0 * h);
            assert!(
                (slope - jet.dp_ds[i]).abs() < 1e-6 * (1.0 + slope.abs()),
                "coefficient {i}: {slope} vs {}",
                jet.dp_ds[i]
            );
        }
    }

    /// Every MM coefficient is affine in k and in Γ, so the jet's derivative
    /// is the exact difference quotient over a unit step.
    #[test]
    fn mm_jet_is_the_exact_difference_quotient() {
        let p = MmSpec::default().resolve().unwrap();
        let jet = p.jet(p.k, p.gamma).unwrap();
        let step_k = p.jet(p.k + 1.0, p.gamma).unwrap();
        let step_g = p.jet(p.k, p.gamma + 1.0).unwrap();
        for i in 0..7 {
            let dk = step_k.p[i] - jet.p[i];
            let dg = step_g.p[i] - jet.p[i];
            assert!((dk - jet.dp_ds[i]).abs() <= 1e-12 * (1.0 + dk.abs()), "{i}");
            assert!((dg - jet.dp_dt[i]).abs() <= 1e-12 * (1.0 + dg.abs()), "{i}");
        }
    }

    #[test]
    fn negative_k_is_a_parameter_error() {
        let p = MmSpec::default().resolve().unwrap();
        assert!(matches!(p.jet(-1.0, 0.1), Err(ModelError::Param(_))));
    }
}
