//! `sailstab trace`: events along a sweep, checked against `locate` and the
//! stability conditions.

use crate::util::sailstab;
use sailstab_testkit::rel_diff;
use serde_json::Value;

fn trace(args: &[&str]) -> Vec<Value> {
    let mut all = vec!["trace", "--json"];
    all.extend_from_slice(args);
    let doc = sailstab(&all).json();
    doc["events"].as_array().unwrap().clone()
}

fn of_kind<'a>(events: &'a [Value], kind: &str) -> Vec<&'a Value> {
    events.iter().filter(|e| e["kind"] == kind).collect()
}

/// The Fig. 3(b) column: Γ from 1e-4 to 1, logarithmic.
const FIG3B_GAMMA_SWEEP: &[&str] = &[
    "--preset", "fig3b", "--over", "gamma", "--from", "1e-4", "--to", "1", "--points", "300",
    "--log",
];

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

#[test]
fn fig3b_exceptional_point_agrees_with_locate_and_is_defective() {
    let events = trace(FIG3B_GAMMA_SWEEP);
    let ep = of_kind(&events, "exceptional_point");
    assert_eq!(ep.len(), 1, "{events:?}");
    let e = ep[0];
    // Two independent routes to the same point: Brent on P at the real
    // critical point (trace) and the real roots of W = A'B - AB' (locate).
    let loc = sailstab(&["locate", "ep", "--preset", "fig3b", "--json"]).json();
    let g = num(&loc["points"][0]["gamma"]);
    assert!(rel_diff(num(&e["value"]), g, 0.0) < 1e-12, "{e} vs {loc}");
    let l = num(&loc["points"][0]["lambda"]["re"]);
    assert!(
        rel_diff(num(&e["lambda"]["re"]), l, 0.0) < 1e-7,
        "{e} vs {loc}"
    );
    assert_eq!(e["direction"], "complex_to_real");
    assert!(num(&e["residual"]) < 1e-14, "{e}");
    for side in ["below", "above"] {
        let s = num(&e["splitting_exponent"][side]);
        assert!((s - 0.5).abs() < 1e-3, "splitting exponent {side}: {s}");
        // K ∝ 1/|Γ − Γ_EP|: the eigenvectors merge, the double root is defective.
        let p = num(&e["petermann"][&format!("exponent_{side}")]);
        assert!((p + 1.0).abs() < 0.01, "Petermann exponent {side}: {p}");
    }
}

#[test]
fn fig3b_coalescence_event_is_near_the_located_double_root() {
    let events = trace(FIG3B_GAMMA_SWEEP);
    let c = of_kind(&events, "coalescence");
    assert_eq!(c.len(), 1, "{events:?}");
    let loc = sailstab(&[
        "locate",
        "coalescence",
        "--preset",
        "fig3b",
        "--near-k-ratio",
        "4.69",
        "--json",
    ])
    .json();
    // The preset's k/k_min = 4.6869 is the paper's rounding of the located
    // 4.68689240…, so the pairs pass within a small distance, not through
    // each other, at nearly the located Γ.
    assert!(
        rel_diff(num(&c[0]["value"]), num(&loc["gamma"]), 0.0) < 1e-5,
        "{c:?} {loc}"
    );
    assert!(num(&c[0]["distance"]) < 1e-3, "{c:?}");
    let l = (num(&loc["lambda"]["re"]), num(&loc["lambda"]["im"]));
    let d = (num(&c[0]["lambda"]["re"]) - l.0).hypot(num(&c[0]["lambda"]["im"]) - l.1);
    assert!(d < 1e-3, "{c:?} {loc}");
}

#[test]
fn stability_changes_sit_on_k_min_and_phi_min() {
    // Eq. eq:kphi_min: the MM sail loses stability at k = k_min and at
    // φ = φ_min; the simple sail at the corrected φ_min (errata E2).
    for (args, label) in [
        (
            &[
                "--preset", "fig3a", "--over", "k-ratio", "--from", "0.5", "--to", "2", "--points",
                "40",
            ][..],
            "k_min",
        ),
        (
            &[
                "--preset",
                "fig3a",
                "--over",
                "phi-ratio",
                "--from",
                "0.9",
                "--to",
                "1.3",
                "--points",
                "40",
            ],
            "mm phi_min",
        ),
        (
            &[
                "--model",
                "simple",
                "--over",
                "phi-ratio",
                "--from",
                "0.9",
                "--to",
                "1.3",
                "--points",
                "40",
            ],
            "simple phi_min",
        ),
    ] {
        let events = trace(args);
        let s = of_kind(&events, "stability_change");
        assert_eq!(s.len(), 1, "{label}: {events:?}");
        assert!(
            (num(&s[0]["value"]) - 1.0).abs() < 1e-13,
            "{label}: {}",
            s[0]
        );
        assert_eq!(s[0]["direction"], "stabilising", "{label}");
    }
}

/// A coarse sweep (60 points, an EP near a coalescence at k/k_min = 33.717)
/// finds the exceptional point a fine one (600 points) finds, to rounding:
/// the bracket is walked from the step's real end, so Newton keeps to the
/// pair's critical point.
#[test]
fn a_coarse_sweep_refines_the_same_exceptional_point() {
    let ep = |points: &str| {
        let events = trace(&[
            "--preset",
            "fig3b",
            "--k-ratio",
            "33.717",
            "--x",
            "gamma",
            "--x-from",
            "1e-3",
            "--x-to",
            "0.5",
            "--x-points",
            points,
            "--x-log",
        ]);
        let e = of_kind(&events, "exceptional_point");
        assert_eq!(e.len(), 1, "{points} points: {events:?}");
        num(&e[0]["value"])
    };
    let (coarse, fine) = (ep("60"), ep("600"));
    assert!(
        (coarse - fine).abs() < 1e-13 * fine,
        "{coarse} against {fine}"
    );
}
