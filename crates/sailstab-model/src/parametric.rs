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

/// A family whose polynomial is bilinear in (k, Γ),
/// P = A + kB + ΓC + kΓD: a design's, whose coefficients come from the AD
/// route at each point. [`Bilinear::fit`] takes A, B, C, D from the four
/// corners of a rectangle about the sail's own (k, Γ) and checks the form
/// at two more points; then ∂P/∂k = B + ΓD and ∂P/∂Γ = C + kD hold
/// exactly for the family the check admits (as the Γ pencil of
/// `locate ep` does for Γ alone).
#[derive(Debug, Clone, PartialEq)]
pub struct Bilinear {
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    k: f64,
    gamma: f64,
    /// The ranges [min, max] of k and Γ the family may be asked for.
    ranges: [(f64, f64); 2],
}

impl Bilinear {
    /// The family of `at(k, Γ)` (descending coefficients) about (k, Γ),
    /// for k and Γ in `ranges`; an error if `at` fails or the polynomial is
    /// not bilinear there (to 1e-10 relative to the terms' sizes).
    pub fn fit(
        at: impl Fn(f64, f64) -> Result<Vec<f64>, ModelError>,
        k: f64,
        gamma: f64,
        ranges: [(f64, f64); 2],
    ) -> Result<Bilinear, ModelError> {
        let (k0, g0) = (k, gamma);
        let (hk, hg) = (k0.abs().max(1e-3), gamma.abs().max(1e-3));
        let (p00, p10, p01, p11) = (
            at(k0, g0)?,
            at(k0 + hk, g0)?,
            at(k0, g0 + hg)?,
            at(k0 + hk, g0 + hg)?,
        );
        let n = p00.len();
        // On the unit square (s, t) = ((k − k0)/hk, (Γ − Γ0)/hg).
        let d_st: Vec<f64> = (0..n).map(|i| p11[i] - p10[i] - p01[i] + p00[i]).collect();
        let b_s: Vec<f64> = (0..n).map(|i| p10[i] - p00[i]).collect();
        let c_t: Vec<f64> = (0..n).map(|i| p01[i] - p00[i]).collect();
        // Back to (k, Γ): P = p00 + b_s s + c_t t + d_st s t.
        let d: Vec<f64> = d_st.iter().map(|v| v / (hk * hg)).collect();
        let b: Vec<f64> = (0..n).map(|i| b_s[i] / hk - d[i] * g0).collect();
        let c: Vec<f64> = (0..n).map(|i| c_t[i] / hg - d[i] * k0).collect();
        let a: Vec<f64> = (0..n)
            .map(|i| p00[i] - b[i] * k0 - c[i] * g0 - d[i] * k0 * g0)
            .collect();
        let family = Bilinear {
            a,
            b,
            c,
            d,
            k,
            gamma,
            ranges,
        };
        for (s, t) in [(0.3, 0.7), (0.8, 0.2)] {
            let (kk, gg) = (k0 + s * hk, g0 + t * hg);
            let want = at(kk, gg)?;
            let got = family.p(kk, gg);
            for i in 0..n {
                let scale = p00[i].abs() + p10[i].abs() + p01[i].abs() + p11[i].abs();
                if (got[i] - want[i]).abs() > 1e-10 * scale.max(1e-300) {
                    return Err(ModelError::NotAffine("k and gamma (not bilinear)"));
                }
            }
        }
        Ok(family)
    }

    fn p(&self, k: f64, g: f64) -> Vec<f64> {
        (0..self.a.len())
            .map(|i| self.a[i] + k * self.b[i] + g * self.c[i] + k * g * self.d[i])
            .collect()
    }
}

impl KGammaFamily for Bilinear {
    fn k_gamma(&self) -> (f64, f64) {
        (self.k, self.gamma)
    }

    fn jet(&self, k: f64, gamma: f64) -> Result<PolyJet, ModelError> {
        let [(k_lo, k_hi), (g_lo, g_hi)] = self.ranges;
        let inside = (k_lo..=k_hi).contains(&k) && (g_lo..=g_hi).contains(&gamma);
        if !(k.is_finite() && gamma.is_finite() && inside) {
            return Err(crate::error::ParamError::NotApplicable(format!(
                "k = {k}, gamma = {gamma} lie outside the design's ranges"
            ))
            .into());
        }
        let n = self.a.len();
        Ok(PolyJet {
            p: self.p(k, gamma),
            dp_ds: (0..n).map(|i| self.b[i] + gamma * self.d[i]).collect(),
            dp_dt: (0..n).map(|i| self.c[i] + k * self.d[i]).collect(),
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

    /// A bilinear family is fitted exactly and its jet is the polynomial's
    /// exact derivatives; a quadratic one is refused.
    #[test]
    fn a_bilinear_family_is_fitted_and_a_quadratic_one_refused() {
        let at = |k: f64, g: f64| Ok(vec![1.0, 2.0 + g, 3.0 * k - g + 0.5 * k * g, 7.0]);
        let all = (0.0, f64::INFINITY);
        let f = Bilinear::fit(at, 0.2, 0.05, [all, all]).unwrap();
        let j = f.jet(0.7, 0.3).unwrap();
        let want = at(0.7, 0.3).unwrap();
        assert!(max_rel_diff(&j.p, &want, 1.0) < 1e-14, "{:?}", j.p);
        assert!((j.dp_ds[2] - (3.0 + 0.5 * 0.3)).abs() < 1e-12);
        assert!((j.dp_dt[2] - (-1.0 + 0.5 * 0.7)).abs() < 1e-12);
        assert!((j.dp_dt[1] - 1.0).abs() < 1e-12 && j.dp_ds[1].abs() < 1e-12);
        assert!(f.jet(-1.0, 0.1).is_err());
        let quadratic = |k: f64, g: f64| Ok(vec![1.0, k * k, g]);
        let e = Bilinear::fit(quadratic, 0.2, 0.05, [all, all]).unwrap_err();
        assert!(e.to_string().contains("bilinear"), "{e}");
    }

    #[test]
    fn negative_k_is_a_parameter_error() {
        let p = MmSpec::default().resolve().unwrap();
        assert!(matches!(p.jet(-1.0, 0.1), Err(ModelError::Param(_))));
    }
}
