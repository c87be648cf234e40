//! `sailstab map`: stability maps against the printed conditions.

use crate::util::sailstab;

#[test]
fn mm_map_is_stable_exactly_where_the_printed_conditions_hold() {
    // Grid points avoid the boundaries (ratios 1 exactly), where a root sits
    // on the axis.
    let doc = sailstab(&[
        "map",
        "--preset",
        "fig3a",
        "--x",
        "phi-ratio",
        "--x-from",
        "0.85",
        "--x-to",
        "1.45",
        "--x-points",
        "7",
        "--y",
        "k-ratio",
        "--y-from",
        "0.55",
        "--y-to",
        "3.05",
        "--y-points",
        "6",
        "--json",
    ])
    .json();
    let xs: Vec<f64> = doc["x_values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let ys: Vec<f64> = doc["y_values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (j, y) in ys.iter().enumerate() {
        for (i, x) in xs.iter().enumerate() {
            let unstable = doc["unstable_roots"][j][i].as_u64().unwrap();
            let abscissa = doc["spectral_abscissa"][j][i].as_f64().unwrap();
            let printed_stable = *x > 1.0 && *y > 1.0;
            assert_eq!(
                unstable == 0,
                printed_stable,
                "phi/phi_min = {x}, k/k_min = {y}"
            );
            assert_eq!(
                abscissa < 0.0,
                printed_stable,
                "phi/phi_min = {x}, k/k_min = {y}"
            );
        }
    }
    // The printed φ_min column is constant along k (it depends on δ0, ε only).
    let phi_min = doc["phi_min_printed"][0][0].as_f64().unwrap();
    assert!((phi_min - doc["phi_min_printed"][5][0].as_f64().unwrap()).abs() == 0.0);
}

#[test]
fn csv_has_a_row_per_grid_point_and_ma_has_no_printed_boundaries() {
    let run = sailstab(&[
        "map",
        "--model",
        "ma",
        "--x",
        "gamma",
        "--x-from",
        "0.05",
        "--x-to",
        "0.5",
        "--x-points",
        "3",
        "--y",
        "k",
        "--y-from",
        "0.5",
        "--y-to",
        "2",
        "--y-points",
        "2",
    ]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    let lines: Vec<&str> = run.stdout.lines().collect();
    assert_eq!(
        lines[0],
        "gamma,k,spectral_abscissa,unstable_roots,axis_roots,phi_min_printed,k_min_printed,phi_min,k_min,status"
    );
    assert_eq!(lines.len(), 1 + 6);
    for l in &lines[1..] {
        assert!(l.ends_with(",,"), "{l}");
    }
}

#[test]
fn counts_come_from_the_discs_of_every_polynomial_within_the_coefficient_bounds() {
    // cross-mass.toml's undamped x–θ modes lie on the imaginary axis; the
    // rounded polynomial puts them up to a few 1e-16 to its right, inside
    // discs that cover the coefficients' errors. The map counts them on the
    // axis, as eig's undecided verdict does, never as unstable.
    let path = format!(
        "{}/data/designs/cross-mass.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let doc = sailstab(&[
        "map",
        "--design",
        &path,
        "--x",
        "gamma",
        "--x-from",
        "0.005",
        "--x-to",
        "0.02",
        "--x-points",
        "2",
        "--y",
        "k",
        "--y-from",
        "0.003",
        "--y-to",
        "0.005",
        "--y-points",
        "2",
        "--json",
    ])
    .json();
    let eig = sailstab(&["eig", "--design", &path, "--json"]).json();
    assert_eq!(eig["stability"], "undecided");
    let mut right_of_axis = 0;
    for j in 0..2 {
        for i in 0..2 {
            assert_eq!(doc["unstable_roots"][j][i], 0, "{doc}");
            assert_eq!(doc["axis_roots"][j][i], 4, "{doc}");
            if doc["spectral_abscissa"][j][i].as_f64().unwrap() > 0.0 {
                right_of_axis += 1;
            }
        }
    }
    assert!(
        right_of_axis > 0,
        "a rounded root right of the axis makes the check bite: {doc}"
    );
}

#[test]
fn a_disc_that_meets_the_axis_is_tightened_before_it_is_counted() {
    // At Γ = 2e-15 the MM sail's damped modes sit about 6e-16 left of the
    // axis (the paper's conditions hold: φ > φ_min, k = 2 k_min, Γ > 0, so
    // it is asymptotically stable). The quick discs of every cell meet the
    // axis; the tight ones (double-double coefficient bounds, Rouché
    // radii) lie left of it, as eig's verdict says.
    let doc = sailstab(&[
        "map",
        "--x",
        "gamma",
        "--x-from",
        "2e-15",
        "--x-to",
        "4e-15",
        "--x-points",
        "2",
        "--y",
        "k_ratio",
        "--y-from",
        "2",
        "--y-to",
        "2.2",
        "--y-points",
        "2",
        "--json",
    ])
    .json();
    for j in 0..2 {
        for i in 0..2 {
            assert_eq!(doc["unstable_roots"][j][i], 0, "{doc}");
            assert_eq!(doc["axis_roots"][j][i], 0, "{doc}");
            assert!(doc["spectral_abscissa"][j][i].as_f64().unwrap() < 0.0);
        }
    }
    let eig = sailstab(&["eig", "--gamma", "2e-15", "--k-ratio", "2", "--json"]).json();
    assert_eq!(eig["stability"], "asymptotically_stable");
}

#[test]
fn no_counts_leaves_the_count_columns_empty_and_the_abscissa_as_it_was() {
    let args = [
        "map",
        "--x",
        "gamma",
        "--x-from",
        "0.01",
        "--x-to",
        "0.1",
        "--x-points",
        "3",
        "--y",
        "k_ratio",
        "--y-from",
        "0.5",
        "--y-to",
        "2",
        "--y-points",
        "2",
    ];
    let counted = sailstab(&args);
    let mut quick = args.to_vec();
    quick.push("--no-counts");
    let quick = sailstab(&quick);
    assert_eq!(quick.status, 0, "{}", quick.stderr);
    for (a, b) in counted.stdout.lines().zip(quick.stdout.lines()).skip(1) {
        let (a, b): (Vec<&str>, Vec<&str>) = (a.split(',').collect(), b.split(',').collect());
        assert_eq!(a[..3], b[..3], "the abscissa is the same");
        assert!(!a[3].is_empty() && !a[4].is_empty());
        assert!(b[3].is_empty() && b[4].is_empty(), "{b:?}");
        assert_eq!(a[5..], b[5..]);
    }
}
