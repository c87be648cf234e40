//! `sailstab_sails::any`: any sail behind one type, against the models
//! and closed forms it dispatches to, and the rigorous bounds of a
//! design's polynomial (`sailstab_model::enclosure`).

#![allow(unused_imports)]
use sailstab_design::compiled::Route;
use sailstab_design::file::*;
use sailstab_model::sail::Sail;
use sailstab_poly::ball::dd::DdBall;
use sailstab_poly::ball::Ball;
use sailstab_sails::any::*;
use sailstab_sails::design::*;
use std::sync::Arc;
#[test]
fn every_listed_parameter_can_be_set_and_no_other() {
    for model in Model::ALL {
        let spec = SailSpec::new(model);
        for p in model.params() {
            assert!(
                spec.with(&p.name, 0.3).is_ok(),
                "{} {}",
                model.name(),
                p.name
            );
            let dashed = p.name.replace('_', "-");
            assert_eq!(spec.with(&dashed, 0.3), spec.with(&p.name, 0.3));
        }
        let e = spec.with("gammma", 1.0).unwrap_err().to_string();
        assert!(e.contains("gammma") && e.contains("delta0, "), "{e}");
    }
    let e = SailSpec::new(Model::Ma).with("k-ratio", 2.0).unwrap_err();
    assert!(e.to_string().contains("no k_min"), "{e}");
}

#[test]
fn presets_resolve_and_name_their_model() {
    for (name, p) in sailstab_model::presets::presets() {
        let sail = SailSpec::preset(&name).unwrap().resolve().unwrap();
        assert_eq!(sail.name(), p.model, "{name}");
    }
    let fig3b = SailSpec::preset("fig3b").unwrap().resolve().unwrap();
    let v = fig3b.values();
    let k_ratio = v.get("k").unwrap() / v.get("k_min").unwrap();
    assert!((k_ratio - 4.6869).abs() < 1e-12, "{k_ratio}");
}

#[test]
fn routes_agree_and_default_is_the_documented_one() {
    for model in Model::ALL {
        let sail = SailSpec::new(model).resolve().unwrap();
        let ad = sail.char_poly(CharPolyRoute::Ad).unwrap();
        let closed = sail.char_poly(CharPolyRoute::ClosedForm).unwrap();
        let default = sail.char_poly(CharPolyRoute::Default).unwrap();
        assert!(
            sailstab_testkit::max_rel_diff(&ad, &closed, 1.0) < 1e-12,
            "{model:?}: {ad:?} {closed:?}"
        );
        let expect = if model == Model::Ma { &ad } else { &closed };
        assert_eq!(&default, expect, "{model:?}");
    }
}

#[test]
fn the_visitor_sees_the_models_dimension_and_rhs() {
    struct Dim;
    impl SailVisitor for Dim {
        type Output = usize;
        fn visit<S: Sail<N>, const N: usize>(self, _: &S) -> usize {
            N
        }
    }
    for model in Model::ALL {
        let sail = SailSpec::new(model).resolve().unwrap();
        assert_eq!(sail.visit(Dim), sail.dim());
        let eq = sail.equilibrium().unwrap();
        let f = sail.rhs(&eq.state).unwrap();
        assert_eq!(f.len(), sail.dim());
    }
}

#[test]
fn si_scales_are_appendix_cs() {
    // Appendix C: t_s ≈ 2.92 × 10⁻³ s, k_s ≈ 0.260 kg/s², Γ_s ≈ 7.6 × 10⁻⁴ kg/s.
    let s = SailSpec::new(Model::Mm).resolve().unwrap().si_scales();
    assert!((s.t_s - 2.92e-3).abs() < 5e-6, "{s:?}");
    assert!((s.k_s - 0.260).abs() < 5e-4 && (s.gamma_s - 7.6e-4).abs() < 5e-6);
    // MA's t_s² = m₁Lc/(I₀A) against MM's MLc/(2I₀A): their ratio is
    // √(2m₁/M), M = 2m₁/(1 − ε), with m₁ = Aρ = 10⁻² · 10⁻³/10 kg.
    let ma = SailSpec::new(Model::Ma).resolve().unwrap().si_scales();
    let m1: f64 = 1e-2 * 1e-3 / 10.0;
    let m = 2.0 * m1 / 0.9;
    assert!(
        (ma.t_s / s.t_s - (2.0 * m1 / m).sqrt()).abs() < 1e-12,
        "{ma:?}"
    );
}

#[test]
fn power_flows_where_the_models_define_them() {
    let z8 = [0.1, 0.0, 0.02, 0.3, 0.0, 0.0, 0.1, 0.2];
    let mm = SailSpec::new(Model::Mm).resolve().unwrap();
    let g = mm.values().get("gamma").unwrap();
    assert_eq!(mm.dissipated_power(&z8), Some(2.0 * g * 0.04));
    assert!(mm.intercepted_power(&z8).unwrap() > 0.0);
    let simple = SailSpec::new(Model::Simple).resolve().unwrap();
    assert_eq!(
        simple.dissipated_power(&[0.1, 0.0, 0.02, 0.0, 0.0, 0.1]),
        Some(0.0)
    );
    let ma = SailSpec::new(Model::Ma).resolve().unwrap();
    let z = ma.equilibrium().unwrap().state;
    assert_eq!(ma.dissipated_power(&z), None);
    // c t_s/(2L) with t_s ≈ 2.92 ms: ≈ 4.38 × 10⁵.
    let f = mm.si_scales().laser_energy;
    assert!((f / 4.38e5 - 1.0).abs() < 2e-3, "{f}");
}

#[test]
fn gamma_pencil_reproduces_the_polynomial() {
    let spec = SailSpec::preset("fig3a").unwrap();
    let (a, b) = spec.gamma_pencil().unwrap();
    let g = 0.37;
    let direct = spec.with("gamma", g).unwrap().resolve().unwrap();
    let p = direct.char_poly(CharPolyRoute::Default).unwrap();
    let affine: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x + g * y).collect();
    assert!(sailstab_testkit::max_rel_diff(&p, &affine, 1e-15) < 1e-13);
    let e = SailSpec::new(Model::Simple).gamma_pencil().unwrap_err();
    assert!(e.to_string().contains("no damping"), "{e}");
}

// The enclosure of a design's polynomial (sailstab_model::enclosure).

/// A design's enclosure (unfolded reference route) holds the compiled
/// route's coefficients of the same sail, and the hand-typed MM
/// sail's closed form within its radius and their rounding.
#[test]
fn a_design_is_enclosed_through_its_reference_route() {
    use sailstab_design::file::Design;
    use sailstab_sails::any::{AnySail, Model, SailSpec};
    use std::sync::Arc;
    let path = format!("{}/../../data/designs/mm.toml", env!("CARGO_MANIFEST_DIR"));
    let design = Design::parse(&std::fs::read_to_string(path).unwrap()).unwrap();
    let sail = SailSpec::design(Arc::new(design)).resolve().unwrap();
    let p = sail.linearise().unwrap().char_poly;
    let errors = sail.char_poly_errors(&p).unwrap();
    let mm = SailSpec::new(Model::Mm).resolve().unwrap();
    let closed = mm
        .char_poly(sailstab_sails::any::CharPolyRoute::ClosedForm)
        .unwrap();
    assert!(matches!(sail, AnySail::Design(_)));
    for ((&c, &e), &cf) in p.iter().zip(&errors).zip(&closed) {
        assert!(e <= 1e-13 * c.abs().max(1.0), "{c} ± {e}");
        assert!(
            (c - cf).abs() <= e + 8.0 * f64::EPSILON * cf.abs(),
            "{c} ± {e} vs {cf}"
        );
    }
}

/// data/designs/mm-pendulum.toml against an independent derivation
/// (tools/derivations/mm_pendulum_reference.py: SymPy, mpmath at 60
/// digits, data/mm_pendulum_reference.json): at each point the bounds
/// hold the true coefficients and are nearly their errors, every true
/// root lies in a disc of the polynomial within those bounds, and each
/// disc's radius is no more than 100× the root's actual error.
#[test]
fn the_bounds_hold_the_pendulum_sails_true_coefficients_and_roots() {
    use sailstab_design::file::Design;
    use sailstab_poly::poly::Poly;
    use sailstab_sails::any::SailSpec;
    use std::sync::Arc;
    let root = format!("{}/../..", env!("CARGO_MANIFEST_DIR"));
    let design = Design::parse(
        &std::fs::read_to_string(format!("{root}/data/designs/mm-pendulum.toml")).unwrap(),
    )
    .unwrap();
    let design = Arc::new(design);
    let reference: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{root}/data/mm_pendulum_reference.json")).unwrap(),
    )
    .unwrap();
    // The 30-digit reference as balls; it is within 1e-29 (relative) of
    // the truth, the `slack` below.
    let truth = |v: &serde_json::Value| DdBall::from_decimal(v.as_str().unwrap()).unwrap();
    let slack = |t: &DdBall| 1e-29 * t.mid().abs();
    let points = reference["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    let (mut worst, mut excess) = (0.0f64, 0.0f64);
    for point in points {
        let mut spec = SailSpec::design(design.clone());
        for (name, value) in point["params"].as_object().unwrap() {
            spec = spec.with(name, value.as_f64().unwrap()).unwrap();
        }
        let sail = spec.resolve().unwrap();
        let p = sail.linearise().unwrap().char_poly;
        let errors = sail.char_poly_errors(&p).unwrap();
        let coefficients = point["char_poly"].as_array().unwrap();
        assert_eq!(coefficients.len(), p.len());
        for ((&c, &e), t) in p.iter().zip(&errors).zip(coefficients) {
            let t = truth(t);
            let error = t.distance_bound(c);
            assert!(error <= e + slack(&t), "{c} ± {e:e} misses the true {t}");
            // The bound is the error itself but for the enclosure's
            // radius (below 1e-23 here; the coefficients are 1e-3…10).
            assert!(e <= error + 1e-22, "{c} ± {e:e}, error {error:e}");
            excess = excess.max(e - error);
        }
        let roots = Poly::with_errors(&p, &errors).unwrap().roots().unwrap();
        for z in point["roots"].as_array().unwrap() {
            let (re, im) = (truth(&z[0]), truth(&z[1]));
            let near = |r: &sailstab_poly::roots::Root| {
                let v = r.value();
                let d = re.distance_bound(v.re).hypot(im.distance_bound(v.im));
                d * (1.0 + 1e-15) + slack(&re) + slack(&im)
            };
            let (distance, root) = roots
                .roots
                .iter()
                .map(|r| (near(r), r))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap();
            assert!(
                distance <= root.radius,
                "the true root {re} + {im}i lies in no disc: {:?}",
                roots.roots
            );
            // No more than about 100× the actual error, or than one
            // rounding of the root where the error is below it.
            let floor = f64::EPSILON * root.value().norm();
            let ratio = root.radius / distance.max(floor);
            worst = worst.max(ratio);
            assert!(ratio <= 100.0, "{root:?}: error {distance:e}");
        }
    }
    eprintln!("largest bound − error: {excess:e}; largest radius / error: {worst:.1}");
}
