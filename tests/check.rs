//! `sailstab check`: the required items, honest statuses, and the errata
//! document generated from it.

use crate::util::sailstab;

/// The items the dynamics issue requires, in order.
const REQUIRED: &[&str] = &[
    "mm.eom",
    "mm.Lambda0",
    "mm.Lambda1",
    "mm.Lambda2",
    "mm.Lambda3",
    "mm.Lambda4",
    "mm.Lambda5",
    "mm.k_min",
    "mm.phi_min",
    "simple.Lambda2",
    "simple.Lambda4",
    "simple.phi_min",
    "ma.eom",
    "ma.time_scale",
    "ma.equilibrium",
    "ma.Delta1",
    "ma.Delta2",
    "ma.Delta3",
    "ma.eigenvalues",
    "ma.damped_modes",
    "nominal.scales",
    "nominal.frequencies",
];

#[test]
fn every_required_item_is_checked_with_a_status() {
    let doc = sailstab(&["check", "--json", "--samples", "4"]).json();
    let checks = doc["checks"].as_array().unwrap();
    let names: Vec<&str> = checks.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, REQUIRED);
    for c in checks {
        assert!(
            matches!(c["status"].as_str(), Some("agrees" | "disagrees")),
            "{c}"
        );
        assert!(c["source"].as_str().is_some_and(|s| !s.is_empty()), "{c}");
        assert!(c["max_rel_diff"].is_number(), "{c}");
    }
    let s = &doc["summary"];
    assert_eq!(
        s["agrees"].as_u64().unwrap() + s["disagrees"].as_u64().unwrap(),
        REQUIRED.len() as u64
    );
}

#[test]
fn the_known_errata_are_found_and_the_verified_formulas_pass() {
    let doc = sailstab(&["check", "--json", "--samples", "4", "--seed", "7"]).json();
    let status = |name: &str| {
        doc["checks"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .map(|c| c["status"].as_str().unwrap().to_string())
            .unwrap()
    };
    for name in [
        "mm.Lambda5",
        "simple.phi_min",
        "ma.time_scale",
        "ma.equilibrium",
        "ma.eigenvalues",
    ] {
        assert_eq!(status(name), "disagrees", "{name}");
    }
    for name in [
        "mm.eom",
        "mm.Lambda0",
        "mm.k_min",
        "mm.phi_min",
        "ma.eom",
        "ma.Delta1",
        "nominal.scales",
    ] {
        assert_eq!(status(name), "agrees", "{name}");
    }
}

#[test]
fn strict_mode_fails_on_a_disagreement_after_printing_the_table() {
    let run = sailstab(&["check", "--strict", "--samples", "2"]);
    assert_eq!(run.status, 1, "{}", run.stderr);
    assert!(run.stdout.contains("mm.Lambda5"));
    assert!(run.stderr.contains("disagree"));
}

#[test]
fn errata_document_matches_the_checker() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/errata.md");
    let text = std::fs::read_to_string(path).unwrap();
    let begin = text.find("<!-- check:begin -->\n").unwrap() + "<!-- check:begin -->\n".len();
    let end = text.find("<!-- check:end -->").unwrap();
    let run = sailstab(&["check", "--markdown"]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    assert_eq!(
        &text[begin..end],
        run.stdout,
        "docs/errata.md is out of date: regenerate the block with `sailstab check --markdown`"
    );
}

/// The verdicts do not depend on how many points are sampled: at 1000
/// points every item has the status it has at the default 12 (the located
/// boundaries are held to their own conditioning, not to a fixed 1e-10 a
/// badly conditioned point cannot reach).
#[test]
fn statuses_do_not_change_with_the_number_of_samples() {
    let statuses = |samples: &str| -> Vec<(String, String)> {
        let doc = sailstab(&["check", "--json", "--samples", samples]).json();
        doc["checks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| {
                (
                    c["name"].as_str().unwrap().into(),
                    c["status"].as_str().unwrap().into(),
                )
            })
            .collect()
    };
    assert_eq!(statuses("1000"), statuses("12"));
}
