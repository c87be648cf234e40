//! `sailstab locate`: exceptional points in Γ, and the paper's
//! Γ_EP ≈ √(k/k_min)/40 scaling (Sec. III).

use crate::util::sailstab;
use sailstab_model::presets::paper_value;
use sailstab_testkit::rel_diff;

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

/// `locate coalescence --preset P --near-k-ratio X [extra]` as JSON.
fn coalescence(preset: &str, near: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "locate",
        "coalescence",
        "--preset",
        preset,
        "--near-k-ratio",
        near,
        "--json",
    ];
    args.extend_from_slice(extra);
    sailstab(&args).json()
}

#[test]
fn the_papers_two_coalescences_come_out_to_its_printed_digits() {
    // Fig. 3 caption: k/k_min = 4.6869 (λ1,2 meets λ5,6) and 33.717 (λ3,4
    // meets λ5,6); Newton starts from the text's rounded 4.69 and 33.7.
    for (preset, near, name, im) in [
        ("fig3b", "4.69", "fig3.k_ratio_b", (0.5, 0.52)),
        ("fig3c", "33.7", "fig3.k_ratio_c", (1.5, 1.7)),
    ] {
        let doc = coalescence(preset, near, &[]);
        let printed = paper_value(name).unwrap();
        let kr = doc["k_ratio"].as_f64().unwrap();
        assert!(
            (kr - printed.value).abs() <= printed.half_width,
            "{name}: {kr} vs {}",
            printed.value
        );
        assert!(doc["residual"].as_f64().unwrap() < 1e-14, "{doc}");
        assert_eq!(doc["double_root_confirmed"], true, "{doc}");
        assert_eq!(doc["cluster"]["multiplicity"], 2, "{doc}");
        // The meeting pairs' frequency is that of λ1,2 (resp. near λ3,4), Sec. III.
        let w = doc["lambda"]["im"].as_f64().unwrap();
        assert!(w > im.0 && w < im.1, "{name}: Im λ = {w}");
    }
}

#[test]
fn coalescence_is_the_same_point_from_different_starts() {
    let a = coalescence("fig3b", "4.69", &[]);
    let b = coalescence("fig3b", "4.5", &["--near-gamma", "0.02"]);
    for key in ["k", "gamma"] {
        let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
        assert!(rel_diff(x, y, 0.0) < 1e-12, "{key}: {x} vs {y}");
    }
    let (x, y) = (
        a["lambda"]["re"].as_f64().unwrap(),
        b["lambda"]["re"].as_f64().unwrap(),
    );
    assert!(rel_diff(x, y, 0.0) < 1e-12, "Re λ: {x} vs {y}");
}

/// The document's parameters are the located point's (k and Γ the located
/// values, the rest the preset's), which `eig` at those parameters holds:
/// the start is reported apart, under `start`.
#[test]
fn coalescence_params_are_the_located_points() {
    for (preset, near) in [("fig3b", "4.69"), ("fig3c", "33.7")] {
        let doc = coalescence(preset, near, &[]);
        let p = &doc["params"];
        assert_eq!(p["k"], doc["k"], "{doc}");
        assert_eq!(p["gamma"], doc["gamma"], "{doc}");
        assert_ne!(p["gamma"], doc["start"]["gamma"], "{doc}");
        let eig = sailstab(&["eig", "--preset", preset, "--json"]).json();
        for key in ["delta0", "epsilon", "phi", "k_min", "phi_min"] {
            assert_eq!(p[key], eig["params"][key], "{key}: {doc}");
        }
    }
}

#[test]
fn coalescence_is_a_double_root_for_eig_too() {
    // Independent of the Newton code: `eig` at the located (k, Γ) reports two
    // eigenvalues (or a cluster) at the located λ.
    let doc = coalescence("fig3b", "4.69", &[]);
    let (k, g) = (doc["k"].as_f64().unwrap(), doc["gamma"].as_f64().unwrap());
    let l = (
        doc["lambda"]["re"].as_f64().unwrap(),
        doc["lambda"]["im"].as_f64().unwrap(),
    );
    let eig = sailstab(&[
        "eig",
        "--preset",
        "fig3b",
        "--k",
        &k.to_string(),
        "--gamma",
        &g.to_string(),
        "--json",
    ])
    .json();
    let count: u64 = eig["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| {
            let d = (e["re"].as_f64().unwrap() - l.0).hypot(e["im"].as_f64().unwrap() - l.1);
            d < 1e-5
        })
        .map(|e| e["multiplicity"].as_u64().unwrap_or(1))
        .sum();
    assert_eq!(count, 2, "{eig}");
}

#[test]
fn a_coalescence_that_newton_cannot_reach_is_a_numerical_failure() {
    // At the MA defaults P = (λ² + Γλ + Λ₁₀)(λ⁴ + Λ₂₁λ² + Λ₂₂) with Λ₂₂ < 0:
    // its complex roots lie on Re λ = −Γ/2 and on the imaginary axis, so
    // they never meet for Γ > 0 and Newton must say so.
    let run = sailstab(&["locate", "coalescence", "--model", "ma", "--near-k", "1"]);
    run.assert_refused(1, &["ma"]);
}

/// Every requested value gets a row, with a note where it has no
/// exceptional point (k below k_min: the pair never turns real).
#[test]
fn ep_curve_reports_every_requested_value() {
    let doc = sailstab(&[
        "locate",
        "ep-curve",
        "--x-from",
        "0.5",
        "--x-to",
        "2",
        "--x-points",
        "3",
        "--json",
    ])
    .json();
    let curve = doc["curve"].as_array().unwrap();
    assert_eq!(curve.len(), 3);
    let ratios: Vec<f64> = curve
        .iter()
        .map(|r| r["k_ratio"].as_f64().unwrap())
        .collect();
    assert_eq!(ratios, [0.5, 1.25, 2.0]);
    assert_eq!(curve[0]["points"].as_array().unwrap().len(), 0);
    assert_eq!(curve[0]["note"], "no exceptional point in gamma > 0");
    for row in &curve[1..] {
        assert_eq!(row["points"].as_array().unwrap().len(), 1, "{row}");
        assert!(row["note"].is_null());
    }
    // The flat list holds the same points.
    assert_eq!(doc["points"].as_array().unwrap().len(), 2);
    let text = sailstab(&[
        "locate",
        "ep-curve",
        "--x-from",
        "0.5",
        "--x-to",
        "2",
        "--x-points",
        "3",
    ]);
    assert_eq!(text.stdout.lines().count(), 5, "{}", text.stdout);
    assert!(text.stdout.contains("no exceptional point"));
}

/// The MA sail's quartic factor does not depend on Γ: where the quadratic
/// factor's real root passes one of its roots the two branches cross (no
/// exceptional point), and the crossing is refined to rounding.
#[test]
fn a_crossing_is_reported_as_a_crossing_not_as_an_ep() {
    let doc = sailstab(&["locate", "ep", "--preset", "ma-default", "--json"]).json();
    let points = doc["points"].as_array().unwrap();
    assert!(
        points
            .iter()
            .all(|p| p["kind"] != "crossing" && p["kind"] != "double_real_root"),
        "{points:?}"
    );
    let crossings = doc["crossings"].as_array().unwrap();
    assert_eq!(crossings.len(), 1, "{crossings:?}");
    let c = &crossings[0];
    assert_eq!(c["kind"], "crossing");
    assert!((c["gamma"].as_f64().unwrap() - 17.066).abs() < 1e-3, "{c}");
    assert!(c["residual"].as_f64().unwrap() < 1e-13, "{c}");
}
