//! `--dimensional`: the same results in SI units, from Appendix C's nominal
//! scales (t_s ≈ 2.92 × 10⁻³ s, k_s ≈ 0.260 kg/s², Γ_s ≈ 7.6 × 10⁻⁴ kg/s).

use crate::util::sailstab;
use sailstab_testkit::rel_diff;

/// Equal to a few ulps (serde_json may read a float back an ulp off).
fn close(a: f64, b: f64) -> bool {
    rel_diff(a, b, f64::MIN_POSITIVE) < 1e-15
}

#[test]
fn eig_gives_each_eigenvalue_over_t_s_and_k_gamma_in_their_units() {
    let plain = sailstab(&["eig", "--preset", "fig4", "--json"]).json();
    let si = sailstab(&["eig", "--preset", "fig4", "--json", "--dimensional"]).json();
    let d = &si["dimensional"];
    let t_s = d["scales"]["t_s"].as_f64().unwrap();
    assert!((t_s - 2.92e-3).abs() < 5e-6, "{t_s}");
    let (k_s, g_s) = (
        d["scales"]["k_s"].as_f64().unwrap(),
        d["scales"]["gamma_s"].as_f64().unwrap(),
    );
    assert!((k_s - 0.260).abs() < 5e-4 && (g_s - 7.6e-4).abs() < 5e-6);
    assert_eq!(d["scales"]["k_unit"], "kg/s^2");
    let k = plain["params"]["k"].as_f64().unwrap();
    assert!(close(d["k"].as_f64().unwrap(), k * k_s));
    assert!(close(d["gamma"].as_f64().unwrap(), 0.04 * g_s));
    let (ev, ev_si) = (
        plain["eigenvalues"].as_array().unwrap(),
        d["eigenvalues"].as_array().unwrap(),
    );
    assert_eq!(ev.len(), ev_si.len());
    for (a, b) in ev.iter().zip(ev_si) {
        assert_eq!(
            b["re_per_s"].as_f64().unwrap(),
            a["re"].as_f64().unwrap() / t_s
        );
        assert_eq!(
            b["im_rad_per_s"].as_f64().unwrap(),
            a["im"].as_f64().unwrap() / t_s
        );
    }
    // The plain document has no SI block, and the text form names the units.
    assert!(plain.get("dimensional").is_none());
    let text = sailstab(&["eig", "--preset", "fig4", "--dimensional"]);
    assert!(
        text.stdout.contains("re [1/s]") && text.stdout.contains("kg/s^2"),
        "{}",
        text.stdout
    );
}

#[test]
fn table_and_trace_convert_their_values() {
    let args = [
        "table",
        "--preset",
        "fig3a",
        "--x",
        "gamma",
        "--x-from",
        "1e-3",
        "--x-to",
        "1",
        "--x-points",
        "5",
        "--x-log",
    ];
    let plain = sailstab(&args);
    let mut a = args.to_vec();
    a.push("--dimensional");
    let si = sailstab(&a);
    assert_eq!(si.status, 0, "{}", si.stderr);
    let header = si.stdout.lines().next().unwrap();
    assert!(
        header.starts_with("gamma_kg_per_s,re1_per_s,im1_rad_per_s,"),
        "{header}"
    );
    assert!(
        header.ends_with(",spectral_abscissa_per_s,status"),
        "{header}"
    );
    let eig = sailstab(&["eig", "--json", "--dimensional"]).json();
    let (t_s, g_s) = (
        eig["dimensional"]["scales"]["t_s"].as_f64().unwrap(),
        eig["dimensional"]["scales"]["gamma_s"].as_f64().unwrap(),
    );
    for (p, s) in plain.stdout.lines().zip(si.stdout.lines()).skip(1) {
        // The last column is the status (empty: computed).
        let number = |x: &str| x.parse::<f64>().unwrap();
        let p: Vec<f64> = p.trim_end_matches(',').split(',').map(number).collect();
        let s: Vec<f64> = s.trim_end_matches(',').split(',').map(number).collect();
        assert!(close(s[0], p[0] * g_s), "{} {}", s[0], p[0] * g_s);
        for (x, y) in p[1..].iter().zip(&s[1..]) {
            assert!(close(*y, x / t_s), "{y} {}", x / t_s);
        }
    }
    let trace = |extra: &[&str]| {
        let mut a = vec![
            "trace",
            "--preset",
            "fig3b",
            "--x",
            "gamma",
            "--x-from",
            "0.01",
            "--x-to",
            "0.1",
            "--x-points",
            "30",
            "--json",
        ];
        a.extend(extra);
        sailstab(&a).json()
    };
    let (p, s) = (trace(&[]), trace(&["--dimensional"]));
    let (pe, se) = (&p["events"][0], &s["events"][0]);
    assert_eq!(s["units"]["value"], "kg/s");
    assert_eq!(
        se["value"].as_f64().unwrap(),
        pe["value"].as_f64().unwrap() * g_s
    );
    assert!(close(
        se["lambda"]["re"].as_f64().unwrap(),
        pe["lambda"]["re"].as_f64().unwrap() / t_s
    ));
}

/// A design's own parameters take the SI unit of the kind its file gives
/// them (`unit = "stiffness"`, …), whatever their names; a parameter
/// without a kind stays as it is; a kind the file names wrongly is refused
/// at its place.
#[test]
fn a_design_s_parameters_take_the_units_of_their_kinds() {
    let dir = std::env::temp_dir().join(format!("sailstab-units-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("data/designs/pendulum.toml")).unwrap();
    let own = text
        .replace("k*beta - gamma*vbeta", "kb*beta - gb*vbeta")
        .replace("gamma*vbeta^2", "gb*vbeta^2")
        .replace(
            "k = { default = 0.01, min = 0.0 }",
            "kb = { default = 0.01, min = 0.0, unit = \"stiffness\", symbol = \"k_b\" }",
        )
        .replace(
            "gamma = { default = 0.01, min = 0.0, symbol = \"Γ\" }",
            "gb = { default = 0.02, min = 0.0, unit = \"damping\" }",
        );
    assert!(own.contains("kb = ") && own.contains("gb = "), "{own}");
    let f = dir.join("own.toml");
    std::fs::write(&f, &own).unwrap();
    let p = f.to_str().unwrap();
    let si = sailstab(&["eig", "--design", p, "--dimensional", "--json"]).json();
    let d = &si["dimensional"];
    let (k_s, g_s, l_s) = (
        d["scales"]["k_s"].as_f64().unwrap(),
        d["scales"]["gamma_s"].as_f64().unwrap(),
        d["scales"]["l_s"].as_f64().unwrap(),
    );
    assert!(close(
        d["params"]["kb"]["value"].as_f64().unwrap(),
        0.01 * k_s
    ));
    assert_eq!(d["params"]["kb"]["unit"], "kg/s^2");
    assert!(close(
        d["params"]["gb"]["value"].as_f64().unwrap(),
        0.02 * g_s
    ));
    assert!(close(
        d["params"]["ell"]["value"].as_f64().unwrap(),
        0.2 * l_s
    ));
    assert!(d["params"].get("epsilon").is_none() && d["params"].get("phi").is_none());
    let table = sailstab(&[
        "table",
        "--design",
        p,
        "--x",
        "kb",
        "--x-from",
        "0.005",
        "--x-to",
        "0.02",
        "--x-points",
        "3",
        "--dimensional",
    ]);
    assert_eq!(table.status, 0, "{}", table.stderr);
    assert!(
        table.stdout.starts_with("kb_kg_per_s2,"),
        "{}",
        table.stdout
    );
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        own.replace("unit = \"damping\"", "unit = \"dampening\""),
    )
    .unwrap();
    let r = sailstab(&["eig", "--design", bad.to_str().unwrap()]);
    r.assert_refused(2, &["eig", "bad unit"]);
    assert!(
        r.stderr.contains("bad.toml:")
            && r.stderr.contains("'dampening'")
            && r.stderr.contains("stiffness, damping"),
        "{}",
        r.stderr
    );
}
