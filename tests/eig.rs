//! `sailstab eig`: the JSON contract and the paper's numbers.

use crate::util::sailstab;
use sailstab_model::presets::paper_value;
use sailstab_testkit::{max_rel_diff, rel_diff};

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

#[test]
fn issue_example_has_every_field() {
    let doc = sailstab(&[
        "eig",
        "--model",
        "mm",
        "--delta0",
        "0.1",
        "--epsilon",
        "0.1",
        "--phi-ratio",
        "1.15",
        "--k-ratio",
        "1.1",
        "--gamma",
        "0.04",
        "--json",
    ])
    .json();
    assert_eq!(doc["model"], "mm");
    let p = &doc["params"];
    let phi_min = p["phi_min"].as_f64().unwrap();
    assert!(rel_diff(p["phi"].as_f64().unwrap(), 1.15 * phi_min, 0.0) < 1e-15);
    assert!(
        rel_diff(
            p["k"].as_f64().unwrap(),
            1.1 * p["k_min"].as_f64().unwrap(),
            0.0
        ) < 1e-15
    );
    assert_eq!(doc["trivial_zero_roots"], 2);
    assert_eq!(floats(&doc["equilibrium"]["state"]), vec![0.0; 8]);
    assert_eq!(doc["equilibrium"]["residual"], 0.0);
    let jac = doc["jacobian"].as_array().unwrap();
    assert_eq!(jac.len(), 8);
    assert!(jac.iter().all(|r| r.as_array().unwrap().len() == 8));
    let cp = floats(&doc["char_poly"]);
    assert_eq!(cp.len(), 7);
    assert_eq!(cp[0], 1.0);
    // Λ5 = 2Γ/(ε(1 − ε)) = 0.08/0.09 from first principles.
    assert!(rel_diff(cp[1], 0.08 / 0.09, 0.0) < 1e-14, "{}", cp[1]);
    assert!(max_rel_diff(&cp, &floats(&doc["char_poly_closed_form"]), 0.0) < 1e-12);
    // Eigenvalues, verdict and Routh–Hurwitz of the non-trivial factor.
    let ev = doc["eigenvalues"].as_array().unwrap();
    assert_eq!(
        ev.iter()
            .map(|e| e["multiplicity"].as_u64().unwrap())
            .sum::<u64>(),
        6
    );
    assert_eq!(doc["stability"], "asymptotically_stable");
    assert_eq!(doc["routh_hurwitz"]["lhp"], 6);
    assert_eq!(doc["routh_hurwitz"]["lienard_chipart"], true);
    assert_eq!(doc["routh_hurwitz"]["hurwitz"].as_array().unwrap().len(), 6);
}

#[test]
fn fig3a_imaginary_parts_in_the_printed_ranges() {
    // Sec. III: 0.5 ≲ |Im λ1,2| ≲ 0.52 and 1.6 ≲ |Im λ3,4| ≲ 1.7 (Fig. 3).
    let doc = sailstab(&["eig", "--preset", "fig4", "--json"]).json();
    let mut im: Vec<f64> = doc["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["im"].as_f64().unwrap())
        .filter(|&x| x > 0.0)
        .collect();
    im.sort_by(f64::total_cmp);
    let lo = |n: &str| paper_value(n).unwrap().value;
    assert!(
        im[0] >= lo("fig3.im_lambda12_low") && im[0] <= lo("fig3.im_lambda12_high") + 5e-3,
        "{im:?}"
    );
    assert!(
        im[1] >= lo("fig3.im_lambda34_low") && im[1] <= lo("fig3.im_lambda34_high"),
        "{im:?}"
    );
}

#[test]
fn every_model_gets_a_verdict() {
    for (model, verdict) in [
        ("mm", "asymptotically_stable"),
        ("simple", "marginally_stable"),
        ("ma", "unstable"),
    ] {
        let doc = sailstab(&["eig", "--model", model, "--json"]).json();
        assert_eq!(doc["stability"], verdict, "{model}");
    }
}

#[test]
fn defaults_are_the_sec6_set_and_match_published_minima() {
    let doc = sailstab(&["eig", "--json"]).json();
    let preset = sailstab(&["eig", "--preset", "sec6-default", "--json"]).json();
    assert_eq!(doc, preset);
    for (field, name) in [("phi_min", "sec6.phi_min"), ("k_min", "sec6.k_min")] {
        let published = paper_value(name).expect("in data/paper_values.json");
        let ours = doc["params"][field].as_f64().unwrap();
        assert!(
            (ours - published.value).abs() <= published.half_width,
            "{field} = {ours} vs published {} ± {} ({})",
            published.value,
            published.half_width,
            published.source
        );
    }
}

#[test]
fn ma_reports_the_paper_point_is_no_equilibrium() {
    let doc = sailstab(&["eig", "--model", "ma", "--json"]).json();
    let eq = &doc["equilibrium"];
    assert_eq!(eq["paper_point_is_equilibrium"], false);
    assert!(eq["paper_point_residual"].as_f64().unwrap() > 0.5);
    assert!(eq["residual"].as_f64().unwrap() < 1e-14);
    let alpha = floats(&eq["state"])[3];
    assert!(alpha > 0.2 && alpha < 1.0, "alpha* = {alpha}");
    assert_eq!(floats(&doc["char_poly"]).len(), 7);
    // Under the printed (non-internal) spring forces the beam pushes the
    // sail backwards at its equilibrium; with the internal spring it does
    // not (docs/errata.md E6); eig warns only for the first.
    let y = doc["equilibrium"]["acceleration_y"].as_f64().unwrap();
    assert!(y < 0.0, "{y}");
    let text = sailstab(&["eig", "--model", "ma"]);
    assert!(
        text.stdout.contains("warning: d2y/dt2 < 0"),
        "{}",
        text.stdout
    );
    let internal = format!(
        "{}/data/designs/ma-internal.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let doc = sailstab(&["eig", "--design", &internal, "--json"]).json();
    assert!(doc["equilibrium"]["acceleration_y"].as_f64().unwrap() > 0.0);
    let text = sailstab(&["eig", "--design", &internal]);
    assert!(!text.stdout.contains("warning"), "{}", text.stdout);
}

#[test]
fn simple_sail_has_degree_four_and_corrected_phi_min() {
    let doc = sailstab(&["eig", "--model", "simple", "--json"]).json();
    assert_eq!(floats(&doc["char_poly"]).len(), 5);
    let pm = doc["params"]["phi_min"].as_f64().unwrap();
    assert!(rel_diff(pm, (0.5f64).sqrt().atan(), 0.0) < 1e-15);
    let readable = sailstab(&["eig", "--model", "simple"]);
    assert_eq!(readable.status, 0);
    assert!(readable.stdout.contains("closed form"));
}

/// The radii and the verdict hold for the exact polynomial: each analysed
/// coefficient carries a rigorous bound on its rounding
/// (`coefficient_errors`), the pendulum sail's true roots (60-digit
/// reference, data/mm_pendulum_reference.json) lie in the discs, a root
/// exactly on the axis of a damped design is `undecided` with a note, and
/// the undamped simple sail stays `marginally_stable` by its structure.
#[test]
fn radii_and_verdicts_cover_the_coefficients_rounding() {
    let doc = sailstab(&["eig", "--json"]).json();
    let c = floats(&doc["char_poly_closed_form"]);
    let e = floats(&doc["coefficient_errors"]);
    assert_eq!(e.len(), c.len());
    assert_eq!(e[0], 0.0, "the leading 1 is exact");
    assert!(e[1..].iter().all(|&x| x > 0.0));
    for (x, b) in c.iter().zip(&e) {
        assert!(*b <= 1e-14 * x.abs().max(1.0), "{x} ± {b}");
    }
    assert_eq!(doc["stability"], "asymptotically_stable");
    assert!(doc.get("verdict_note").is_none());

    let path = format!(
        "{}/data/designs/mm-pendulum.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let doc = sailstab(&["eig", "--design", &path, "--json"]).json();
    let reference: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!(
            "{}/data/mm_pendulum_reference.json",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    )
    .unwrap();
    let point = &reference["points"][0];
    assert_eq!(
        point["params"]["ell"], 0.5,
        "the first point is the defaults"
    );
    let eigenvalues = doc["eigenvalues"].as_array().unwrap();
    for z in point["roots"].as_array().unwrap() {
        let number = |v: &serde_json::Value| v.as_str().unwrap().parse::<f64>().unwrap();
        let (re, im) = (number(&z[0]), number(&z[1]));
        // The reference read as doubles: half an ulp of slack each.
        let slack = f64::EPSILON * re.hypot(im);
        let inside = eigenvalues.iter().any(|ev| {
            let (r, i) = (ev["re"].as_f64().unwrap(), ev["im"].as_f64().unwrap());
            (r - re).hypot(i - im) <= ev["radius"].as_f64().unwrap() + slack
        });
        assert!(inside, "{re} + {im}i in no disc: {eigenvalues:?}");
    }

    let path = format!(
        "{}/data/designs/cross-mass.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let run = sailstab(&["eig", "--design", &path]);
    assert!(
        run.stdout.contains("stability: undecided"),
        "{}",
        run.stdout
    );
    let doc = sailstab(&["eig", "--design", &path, "--json"]).json();
    assert_eq!(doc["stability"], "undecided");
    assert!(doc["verdict_note"]
        .as_str()
        .unwrap()
        .contains("meets the imaginary axis"));

    let doc = sailstab(&["eig", "--model", "simple", "--json"]).json();
    assert_eq!(doc["stability"], "marginally_stable");
    assert_eq!(doc["verdict_basis"], "structure");
    // The odd coefficients are exact zeros, and so are their bounds.
    let e = floats(&doc["coefficient_errors"]);
    assert!(e.iter().skip(1).step_by(2).all(|&x| x == 0.0), "{e:?}");
}
