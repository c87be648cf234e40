//! `sailstab locate`: exceptional points in Γ, and the paper's
//! Γ_EP ≈ √(k/k_min)/40 scaling (Sec. III).

use crate::util::sailstab;
use sailstab_model::presets::paper_value;

#[test]
fn fig3_exceptional_point_is_a_double_root_at_rounding_level() {
    let doc = sailstab(&["locate", "ep", "--preset", "fig3b", "--json"]).json();
    let pts = doc["points"].as_array().unwrap();
    assert_eq!(pts.len(), 1, "{pts:?}");
    let p = &pts[0];
    assert_eq!(p["kind"], "complex_to_real");
    assert!(p["residual"].as_f64().unwrap() < 1e-13, "{p}");
    let gamma = p["gamma"].as_f64().unwrap();
    // Independent check with `eig`: the pair nearest λ is complex just below
    // Γ_EP and real just above.
    let lambda = p["lambda"]["re"].as_f64().unwrap();
    let nearest_im = |g: f64| {
        let d = sailstab(&[
            "eig",
            "--preset",
            "fig3b",
            "--gamma",
            &g.to_string(),
            "--json",
        ])
        .json();
        let mut ev: Vec<(f64, f64)> = d["eigenvalues"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| (e["re"].as_f64().unwrap(), e["im"].as_f64().unwrap()))
            .collect();
        ev.sort_by(|a, b| ((a.0 - lambda).hypot(a.1)).total_cmp(&(b.0 - lambda).hypot(b.1)));
        ev[0].1.abs()
    };
    assert!(nearest_im(gamma * 0.999) > 0.0);
    assert_eq!(nearest_im(gamma * 1.001), 0.0);
}

#[test]
fn ep_curve_follows_the_printed_square_root_scaling() {
    // Sec. III: "For k/k_min ≳ 4.7, the bifurcation occurs at Γ ≈ √(k/k_min)/40".
    let doc = sailstab(&[
        "locate",
        "ep-curve",
        "--preset",
        "fig3a",
        "--k-ratio-from",
        "5",
        "--k-ratio-to",
        "40",
        "--points",
        "8",
        "--json",
    ])
    .json();
    let printed = paper_value("sec3.bifurcation_gamma_over_sqrt_k_ratio")
        .unwrap()
        .value;
    let pts = doc["points"].as_array().unwrap();
    assert_eq!(pts.len(), 8);
    for p in pts {
        let c = p["gamma_over_sqrt_k_ratio"].as_f64().unwrap();
        // The paper states an approximate law ("≈"); measured 0.0233…0.0251.
        assert!((c - printed).abs() < 0.1 * printed, "{p}");
    }
}
