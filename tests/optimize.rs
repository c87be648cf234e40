//! `sailstab optimize` against an independent route: tools/optimize_reference.py
//! (numpy.roots of the closed-form polynomial, SciPy's golden-section search
//! and brentq), whose results tests/data/optimize_reference.json holds.

use crate::util::sailstab;
use sailstab_testkit::rel_diff;
use serde_json::Value;

fn reference() -> Value {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/optimize_reference.json"
    ))
    .expect("tests/data/optimize_reference.json");
    serde_json::from_str(&text).expect("the reference is JSON")
}

fn num(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

/// The optimum of `sailstab optimize` at the reference's base point
/// (δ₀ = 0, ε = 0.1 and φ = 0.8 unless `args` set them).
fn optimize(args: &[&str]) -> Value {
    let mut all = vec!["optimize", "--json"];
    if !args.contains(&"--phi") && !args.iter().any(|a| a.starts_with("phi=")) {
        all.extend(["--phi", "0.8"]);
    }
    all.extend(args);
    sailstab(&all).json()
}

/// The parameters at a smooth optimum are fixed only to about √ε relative
/// (docs/optimize.md); 1e-6 leaves room for both routes' share of it.
const PARAMS: f64 = 1e-6;
/// α agrees to its slope times the parameters' tolerance (1e-10 relative):
/// at a kink the slope is of order one.
const VALUE: f64 = 1e-9;

#[test]
fn the_fastest_decay_in_gamma_at_fixed_k() {
    let r = reference();
    for case in r["min_gamma"].as_array().unwrap() {
        let k = num(&case["k"]).to_string();
        let doc = optimize(&["--k", &k, "--vary", "gamma=1e-4:1:log"]);
        let opt = &doc["optimum"];
        let (g, want) = (num(&opt["params"]["gamma"]), num(&case["gamma"]));
        assert!(
            rel_diff(g, want, 0.0) < PARAMS,
            "k = {k}: gamma {g} against {want}"
        );
        let (a, want) = (num(&opt["value"]), num(&case["alpha"]));
        assert!(
            rel_diff(a, want, 0.0) < VALUE,
            "k = {k}: alpha {a} against {want}"
        );
        assert_eq!(doc["termination"], "converged");
        assert_eq!(doc["verdict"], "asymptotically_stable");
    }
}

#[test]
fn a_two_parameter_optimum_where_two_modes_tie() {
    let want = &reference()["min_tie"];
    let doc = optimize(&["--vary", "k=0.004:0.1:log", "--vary", "gamma=1e-3:1:log"]);
    let opt = &doc["optimum"];
    for name in ["k", "gamma"] {
        let (got, w) = (num(&opt["params"][name]), num(&want[name]));
        assert!(rel_diff(got, w, 0.0) < PARAMS, "{name}: {got} against {w}");
    }
    assert!(rel_diff(num(&opt["value"]), num(&want["alpha"]), 0.0) < VALUE);
    // Both modes named, each at the abscissa.
    let active = doc["active_modes"].as_array().unwrap();
    assert_eq!(active.len(), 2, "{active:?}");
    let mut ims: Vec<f64> = active.iter().map(|m| num(&m["im"])).collect();
    ims.sort_by(f64::total_cmp);
    assert!(ims[0] > 0.3 && ims[0] < 1.2 && ims[1] > 1.2, "{ims:?}");
    for m in active {
        assert!(rel_diff(num(&m["re"]), num(&opt["value"]), 0.0) < 1e-9);
        let listed = doc["eigenvalues"].as_array().unwrap();
        assert!(listed
            .iter()
            .any(|e| e["re"] == m["re"] && e["im"] == m["im"]));
    }
    assert_eq!(doc["event"], Value::Null);
}

#[test]
fn the_worst_case_at_a_corner_and_inside() {
    let r = reference();
    let corner = &r["max_corner"];
    assert_eq!(corner["corner"], true);
    let doc = optimize(&[
        "--maximize",
        "--vary",
        "k=0.0038:0.0042",
        "--vary",
        "gamma=0.009:0.011",
    ]);
    let opt = &doc["optimum"];
    for name in ["k", "gamma"] {
        // A corner is reached exactly.
        assert_eq!(
            num(&opt["params"][name]),
            num(&corner["params"][name]),
            "{name}"
        );
    }
    assert!(rel_diff(num(&opt["value"]), num(&corner["alpha"]), 0.0) < VALUE);
    assert_eq!(doc["sense"], "maximize");

    let inside = &r["max_interior"];
    assert_eq!(inside["corner"], false);
    let doc = optimize(&[
        "--maximize",
        "--k",
        "0.01",
        "--gamma",
        "0.01",
        "--vary",
        "phi=0.95:1.04",
    ]);
    let opt = &doc["optimum"];
    let (got, w) = (num(&opt["params"]["phi"]), num(&inside["params"]["phi"]));
    assert!(rel_diff(got, w, 0.0) < PARAMS, "phi {got} against {w}");
    assert!(got > 0.951 && got < 1.039);
    assert!(rel_diff(num(&opt["value"]), num(&inside["alpha"]), 0.0) < VALUE);
}

#[test]
fn a_design_optimum_is_what_eig_reports_there() {
    let design = concat!(env!("CARGO_MANIFEST_DIR"), "/data/designs/pendulum.toml");
    let doc = sailstab(&[
        "optimize",
        "--design",
        design,
        "--vary",
        "ell=0.2:2",
        "--vary",
        "gamma=1e-3:1:log",
        "--json",
    ])
    .json();
    let opt = &doc["optimum"];
    let (ell, gamma) = (num(&opt["params"]["ell"]), num(&opt["params"]["gamma"]));
    assert!(ell > 0.2 && ell < 2.0 && gamma > 1e-3 && gamma < 1.0);
    let eig = sailstab(&[
        "eig",
        "--design",
        design,
        "--set",
        &format!("ell={ell:e}"),
        "--set",
        &format!("gamma={gamma:e}"),
        "--json",
    ])
    .json();
    assert_eq!(
        num(&eig["spectral_abscissa"]["value"]),
        num(&opt["value"]),
        "optimize's α is eig's at the reported point"
    );
    assert_eq!(doc["model"], "pendulum");
    // No better point on a 41 × 41 map of the same box.
    let map = sailstab(&[
        "map",
        "--design",
        design,
        "--x",
        "ell",
        "--x-from",
        "0.2",
        "--x-to",
        "2",
        "--x-points",
        "41",
        "--y",
        "gamma",
        "--y-from",
        "1e-3",
        "--y-to",
        "1",
        "--y-log",
        "--y-points",
        "41",
        "--json",
    ])
    .json();
    let least = map["spectral_abscissa"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|row| row.as_array().unwrap().iter().map(num))
        .fold(f64::INFINITY, f64::min);
    assert!(
        num(&opt["value"]) <= least,
        "{} > {least}",
        num(&opt["value"])
    );
}

#[test]
fn text_and_json_agree_and_the_json_has_its_keys() {
    let args = ["optimize", "--vary", "gamma=1e-3:1:log", "--starts", "4"];
    let text = sailstab(&args);
    assert_eq!(text.status, 0, "{}", text.stderr);
    let doc = sailstab(&[&args[..], &["--json"]].concat()).json();
    for key in [
        "optimum",
        "eigenvalues",
        "active_modes",
        "event",
        "verdict",
        "termination",
        "evaluations",
        "starts",
    ] {
        assert!(doc.get(key).is_some(), "no {key}");
    }
    assert_eq!(
        doc["starts"].as_array().unwrap().len(),
        5,
        "4 Halton starts and the scan's"
    );
    let value = format!("{:.16e}", num(&doc["optimum"]["value"]));
    assert!(
        text.stdout.contains(&value),
        "{value} not in\n{}",
        text.stdout
    );
    // The document reads back into its type.
    let typed: sailstab_app::optimize::OptimizeDocument =
        serde_json::from_value(doc.clone()).expect("the optimize document");
    assert_eq!(serde_json::to_value(&typed).unwrap(), doc);
}

#[test]
fn bad_boxes_are_refused_before_any_work() {
    for (args, says) in [
        (&["--vary", "gamma=1:0.1"][..], "LO must be below HI"),
        (&["--vary", "gamma=0:1:log"], "needs LO > 0"),
        (&["--vary", "muu=0:1"], "no parameter 'muu'"),
        (
            &["--vary", "gamma=0.1:1", "--vary", "gamma=0.2:1"],
            "varied twice",
        ),
        (
            &["--vary", "k=0.01:0.1", "--vary", "k_ratio=2:3"],
            "same parameter",
        ),
        (
            &["--gamma", "0.1", "--vary", "gamma=0.01:1"],
            "--gamma conflicts with --vary gamma",
        ),
        (&["--vary", "gamma=0.01:1", "--starts", "0"], "--starts"),
        (&["--vary", "epsilon=0.5:1.5"], "allowed values"),
        (&["--vary", "phi=0.1:2"], "allowed values"),
        (&["--vary", "gamma=0.01:1", "--tol", "0"], "--tol"),
        (&["--vary", "gamma=0.01:1:lg"], "'lg' is not 'log'"),
        (&[], "name at least one"),
        (
            &["--vary", "gamma=0.01:1", "--minimize", "--maximize"],
            "cannot be used",
        ),
    ] {
        let all = [&["optimize"][..], args].concat();
        let run = sailstab(&all);
        run.assert_refused(2, &all);
        assert!(run.stderr.contains(says), "{all:?}: {}", run.stderr);
    }
}
