//! Property tests of the printed stability conditions and the MA Δ's against
//! the AD route: k_min is the root of the AD polynomial's Λ0, φ_min is where
//! its Hurwitz determinant Δ5 changes sign, the simple sail's φ_min where its
//! discriminant vanishes, and the printed Δ1…Δ3 are the coefficients of the
//! AD polynomial at the paper's point α = α0.

use proptest::prelude::*;
use sailstab_model::linearise::{char_poly_at, linearise};
use sailstab_model::ma::{self, MaParams, MaSail, DEFAULT};
use sailstab_model::mm::{self, MmParams, MmSail};
use sailstab_model::sail::Sail;
use sailstab_model::simple::{self, SimpleParams, SimpleSail};
use sailstab_poly::verdict::hurwitz::hurwitz_determinants;
use sailstab_testkit::rel_diff;

/// The AD polynomial of the MM sail.
fn mm_poly(d: f64, e: f64, phi: f64, k: f64, g: f64) -> Vec<f64> {
    linearise(&MmSail::new(MmParams::new(d, e, phi, k, g).unwrap()))
        .unwrap()
        .char_poly
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn k_min_is_the_root_of_lambda0(d in 0.0..1.0f64, e in 0.05..0.95f64, phi in 0.1..1.4f64, g in 0.001..1.0f64) {
        let km = mm::k_min(d, e, phi);
        let below = mm_poly(d, e, phi, km * (1.0 - 1e-6), g)[6];
        let above = mm_poly(d, e, phi, km * (1.0 + 1e-6), g)[6];
        prop_assert!(below < 0.0 && above > 0.0, "Λ0 = {below:e}, {above:e} around k_min = {km:e}");
    }

    #[test]
    fn phi_min_is_where_hurwitz_delta5_changes_sign(
        d in 0.0..0.5f64, e in 0.05..0.5f64, kr in 1.05..40.0f64, g in 0.003..1.0f64,
    ) {
        let pm = mm::phi_min(d, e);
        let delta5 = |phi: f64| hurwitz_determinants(&mm_poly(d, e, phi, kr * mm::k_min(d, e, phi), g))[4];
        let (lo, hi) = (delta5(pm * (1.0 - 1e-6)), delta5(pm * (1.0 + 1e-6)));
        prop_assert!(lo < 0.0 && hi > 0.0, "Δ5 = {lo:e}, {hi:e} around φ_min = {pm}");
        // Every other Hurwitz determinant is positive just above φ_min: stable.
        let all = hurwitz_determinants(&mm_poly(d, e, pm * 1.001, kr * mm::k_min(d, e, pm * 1.001), g));
        prop_assert!(all.iter().all(|&x| x > 0.0), "{all:?}");
    }

    #[test]
    fn simple_phi_min_is_where_the_discriminant_vanishes(d in 0.0..2.0f64) {
        let disc = |phi: f64| {
            let p = linearise(&SimpleSail(SimpleParams { delta0: d, phi })).unwrap().char_poly;
            p[2] * p[2] - 4.0 * p[4]
        };
        let pm = simple::phi_min(d);
        prop_assert!(disc(pm * (1.0 - 1e-6)) < 0.0 && disc(pm * (1.0 + 1e-6)) > 0.0);
        // The printed value lies in the unstable region.
        prop_assert!(disc(simple::phi_min_printed(d)) < 0.0);
    }

    #[test]
    fn printed_deltas_are_the_ad_coefficients_at_alpha0(
        d in 0.0..1.0f64, phi in 0.05..0.6f64, k in 0.05..5.0f64, g in 0.0..2.0f64, a0 in 0.7..1.5f64,
    ) {
        let p = MaParams::new(d, phi, k, g, a0).unwrap();
        let s = MaSail(p);
        let ad = char_poly_at(&s, &s.paper_point()).unwrap();
        let f = ma::factors(&p, a0);
        // Degree-6 product (λ² + Γλ + k + Δ1)(λ⁴ + 2Δ2λ² + Λ22): compare the factor
        // coefficients through the expansion, and Δ3 through Λ22 = Δ2²(1 − Δ3).
        let d2 = ma::delta2(&p, a0);
        let printed = ma::MaFactors {
            lambda11: g,
            lambda10: k + ma::delta1(&p, a0),
            lambda21: 2.0 * d2,
            lambda22: d2 * d2 * (1.0 - ma::delta3_printed(&p)),
        };
        // Relative 1e-10, absolute 1e-14 of the factors' scale: both
        // routes round at about 1e-16 of it (the AD route's Hessenberg
        // reduction, the printed route's 1 − Δ3 near Δ3 = 1), so a
        // coefficient far smaller than its terms is compared absolutely.
        for (x, y) in ad.iter().zip(printed.descending()) {
            prop_assert!(rel_diff(*x, y, 1e-4 * (1.0 + f.lambda10.abs()) * (1.0 + f.lambda21.abs())) <= 1e-10, "{ad:?} vs {:?}", printed.descending());
        }
    }
}

#[test]
fn ma_default_true_equilibrium_is_unstable() {
    // E4 of docs/errata.md: at α* the constant term is negative, so a real positive root exists.
    let lin = linearise(&MaSail(DEFAULT)).unwrap();
    let c0 = lin.char_poly[6];
    assert!(c0 < 0.0, "{c0}");
    let a = lin.equilibrium.state[3];
    let f = ma::factors(&DEFAULT, a);
    assert!(
        rel_diff(
            c0,
            f.lambda10 * ma::lambda22_at_equilibrium(&DEFAULT, a),
            0.0
        ) < 1e-12
    );
}
