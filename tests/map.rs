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
