//! Property tests: every closed form against the first-principles route
//! (equations of motion → AD Jacobian at the solved equilibrium → La Budde).

use proptest::prelude::*;
use sailstab_model::linearise::linearise;
use sailstab_model::ma::{self, MaParams, MaSail};
use sailstab_model::mm::{self, MmParams, MmSail};
use sailstab_model::simple::{self, SimpleParams, SimpleSail};
use sailstab_testkit::{max_rel_diff, rel_diff};

/// Relative agreement required between a closed form and the AD route.
const TOL: f64 = 1e-12;

/// Largest relative difference of two descending monic polynomials of the
/// Jacobian `j`, coefficient by coefficient.
///
/// The k-th coefficient is a sum of C(n, k) principal minors of order k, each
/// bounded by ‖J‖^k: s_k = C(n, k)‖J‖_F^k is its natural scale, and no
/// floating-point route can fix it better than about ε_mach·s_k. A coefficient
/// is compared relatively whenever it exceeds 10⁻³ s_k; below that (exact
/// zeros at Γ = 0, cancellation at k ≈ k_min) the floor 10⁻³ s_k applies, i.e.
/// the absolute difference must stay below 10⁻¹⁵ s_k, a few roundings.
fn poly_diff(ad: &[f64], closed: &[f64], j: &[Vec<f64>]) -> f64 {
    let norm = j.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    let n = ad.len() - 1;
    let binom = |k: usize| (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64);
    ad.iter()
        .zip(closed)
        .enumerate()
        .map(|(k, (&a, &c))| rel_diff(a, c, 1e-3 * binom(k) * norm.powi(k as i32)))
        .fold(0.0, f64::max)
}

fn mm_params() -> impl Strategy<Value = MmParams> {
    (
        0.0..1.0f64,
        0.02..0.98f64,
        0.05..1.5f64,
        0.0..3.0f64,
        0.0..2.0f64,
    )
        .prop_map(|(d, e, phi, k, g)| MmParams::new(d, e, phi, k, g).unwrap())
}

fn ma_params() -> impl Strategy<Value = MaParams> {
    // φ < α₀ < π/2: the residual k(α₀ − α) − 2(δ₀ + sin²α)sin²(α − φ)cos(α − φ)/cos α
    // is positive at α = φ and negative at α = α₀, so an equilibrium exists
    // between them. (Above π/2 one may exist only next to the pole at π/2,
    // out of Newton's reach from α₀; the solver then reports non-convergence.)
    (
        0.0..1.0f64,
        0.05..0.6f64,
        0.05..5.0f64,
        0.0..2.0f64,
        0.7..1.5f64,
    )
        .prop_map(|(d, phi, k, g, a0)| MaParams::new(d, phi, k, g, a0).unwrap())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn mm_lambda_matches_ad(p in mm_params()) {
        let lin = linearise(&MmSail::new(p)).unwrap();
        let closed = mm::descending(&mm::lambda(&p));
        let d = poly_diff(&lin.char_poly, &closed, &lin.jacobian);
        prop_assert!(d <= TOL, "max relative difference {d:e} at {p:?}\nAD {:?}\nclosed {:?}", lin.char_poly, closed);
    }

    #[test]
    fn simple_lambda_matches_ad(d in 0.0..2.0f64, phi in 0.05..1.5f64) {
        let p = SimpleParams { delta0: d, phi };
        let lin = linearise(&SimpleSail(p)).unwrap();
        let closed = vec![1.0, 0.0, simple::lambda4(&p), 0.0, simple::lambda2(&p)];
        let d = poly_diff(&lin.char_poly, &closed, &lin.jacobian);
        prop_assert!(d <= TOL, "{d:e}: {:?} vs {closed:?}", lin.char_poly);
    }

    #[test]
    fn ma_factors_match_ad_at_the_solved_equilibrium(p in ma_params()) {
        let lin = linearise(&MaSail(p)).unwrap();
        let a = lin.equilibrium.state[3];
        let f = ma::factors(&p, a);
        let closed = f.descending();
        let d = poly_diff(&lin.char_poly, &closed, &lin.jacobian);
        prop_assert!(d <= TOL, "max relative difference {d:e} at {p:?}, alpha* = {a}\nAD {:?}\nclosed {:?}", lin.char_poly, closed);
        let l22 = ma::lambda22_at_equilibrium(&p, a);
        prop_assert!(max_rel_diff(&[f.lambda22], &[l22], 0.0) <= 1e-10, "{} vs {l22}", f.lambda22);
    }
}
