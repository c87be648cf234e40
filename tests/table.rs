//! `sailstab table`: columns, atomic output, and labels that a fine
//! reference sweep confirms.

use crate::util::sailstab;

/// Parses the CSV into (values, branches[b][i] = (re, im)).
fn parse(csv: &str) -> (Vec<f64>, Vec<Vec<(f64, f64)>>) {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.last(), Some(&"status"));
    let nb = (header.len() - 3) / 2;
    let mut values = Vec::new();
    let mut branches = vec![Vec::new(); nb];
    for l in lines {
        let fields: Vec<&str> = l.split(',').collect();
        assert_eq!(fields.last(), Some(&""), "a computed point: {l}");
        let f: Vec<f64> = fields[..fields.len() - 1]
            .iter()
            .map(|x| x.parse().unwrap())
            .collect();
        values.push(f[0]);
        for (b, branch) in branches.iter_mut().enumerate() {
            branch.push((f[1 + 2 * b], f[2 + 2 * b]));
        }
    }
    (values, branches)
}

#[test]
fn header_and_rows() {
    let run = sailstab(&[
        "table", "--preset", "fig3a", "--over", "gamma", "--from", "1e-3", "--to", "1", "--points",
        "7", "--log",
    ]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    let first = run.stdout.lines().next().unwrap();
    assert_eq!(
        first,
        "gamma,re1,im1,re2,im2,re3,im3,re4,im4,re5,im5,re6,im6,spectral_abscissa,status"
    );
    assert_eq!(run.stdout.lines().count(), 8);
}

#[test]
fn every_value_lies_in_a_disc_that_eig_reports_at_its_point() {
    // The table's converged approximations against the guaranteed route of
    // `eig`, run at the swept value as printed (shortest round-trip digits).
    let run = sailstab(&[
        "table",
        "--preset",
        "fig3b",
        "--x",
        "gamma",
        "--x-from",
        "1e-3",
        "--x-to",
        "1",
        "--x-points",
        "7",
        "--x-log",
    ]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    let (values, branches) = parse(&run.stdout);
    let cells: Vec<&str> = run
        .stdout
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    for (i, gamma) in cells.iter().enumerate() {
        assert_eq!(gamma.parse::<f64>().unwrap(), values[i]);
        let eig = sailstab(&["eig", "--preset", "fig3b", "--gamma", gamma, "--json"]).json();
        let discs = eig["eigenvalues"].as_array().unwrap();
        for b in &branches {
            let (re, im) = b[i];
            let inside = discs.iter().any(|d| {
                let (dr, di, r) = (
                    d["re"].as_f64().unwrap(),
                    d["im"].as_f64().unwrap(),
                    d["radius"].as_f64().unwrap(),
                );
                (dr - re).hypot(di - im) <= r + 1e-13 * re.hypot(im).max(1.0)
            });
            assert!(
                inside,
                "gamma = {gamma}: {re} + {im}i in no disc of {discs:?}"
            );
        }
        let abscissa: f64 = run
            .stdout
            .lines()
            .nth(i + 1)
            .unwrap()
            .rsplit(',')
            .nth(1)
            .unwrap()
            .parse()
            .unwrap();
        let top = branches
            .iter()
            .map(|b| b[i].0)
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(abscissa, top);
    }
}

#[test]
fn labels_agree_with_a_fine_reference_sweep_through_the_bifurcation() {
    // Fig. 3(b): λ5,6 turns real near Γ ≈ 0.05 (an exceptional point) and
    // λ1,2 meets λ5,6 (a near-coalescence). A coarse sweep must label every
    // branch as a 100 times finer one does at the shared values.
    let args = |points: &str| {
        sailstab(&[
            "table", "--preset", "fig3b", "--over", "gamma", "--from", "0.001", "--to", "0.5",
            "--points", points,
        ])
    };
    let (vc, bc) = parse(&args("51").stdout);
    let (vf, bf) = parse(&args("5001").stdout);
    for (i, v) in vc.iter().enumerate() {
        let j = i * 100;
        assert!((vf[j] - v).abs() <= 1e-12 * v.abs());
        for b in 0..bc.len() {
            let (c, f) = (bc[b][i], bf[b][j]);
            assert!(
                ((c.0 - f.0).powi(2) + (c.1 - f.1).powi(2)).sqrt() < 1e-9,
                "branch {b} at gamma = {v}: {c:?} vs {f:?}"
            );
        }
    }
}

#[test]
fn output_file_is_complete_or_absent() {
    let dir = std::env::temp_dir().join(format!("sailstab-table-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("t.json");
    let p = path.to_str().unwrap();
    let run = sailstab(&[
        "table", "--over", "k-ratio", "--from", "1.1", "--to", "5", "--points", "11", "--format",
        "json", "--output", p,
    ]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(doc["over"], "k_ratio");
    assert_eq!(doc["branches"].as_array().unwrap().len(), 6);
    assert_eq!(doc["branches"][0]["label"], "lambda1");
    assert_eq!(doc["branches"][0]["points"].as_array().unwrap().len(), 11);
    // A sweep that fails half-way (φ leaves (0, π/2)) writes nothing.
    let bad = dir.join("bad.csv");
    let run = sailstab(&[
        "table",
        "--over",
        "phi-ratio",
        "--from",
        "1.05",
        "--to",
        "3",
        "--points",
        "11",
        "--output",
        bad.to_str().unwrap(),
    ]);
    run.assert_refused(2, &["table", "--over", "phi-ratio"]);
    assert!(!bad.exists());
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        1,
        "no temporary file left behind"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn log_sweeps_keep_their_ends_and_decades_exact() {
    let run = sailstab(&[
        "table",
        "--preset",
        "fig3a",
        "--x",
        "gamma",
        "--x-from",
        "1e-4",
        "--x-to",
        "1",
        "--x-points",
        "401",
        "--x-log",
    ]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    let first: Vec<&str> = run
        .stdout
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(first.len(), 401);
    for (i, decade) in [
        (0, "0.0001"),
        (100, "0.001"),
        (200, "0.01"),
        (300, "0.1"),
        (400, "1.0"),
    ] {
        assert_eq!(first[i], decade, "row {i}");
    }
    // Linear sweeps end exactly at --x-to too.
    let run = sailstab(&[
        "table",
        "--preset",
        "fig3a",
        "--x",
        "k_ratio",
        "--x-from",
        "0.1",
        "--x-to",
        "0.7",
        "--x-points",
        "7",
    ]);
    let last = run
        .stdout
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .to_string();
    assert_eq!(last, "0.7");
}

/// The same bytes whatever the number of threads: the sweep runs in pieces
/// of a fixed size (three of them here), not one per thread, and every map
/// cell on its own.
#[test]
fn the_output_does_not_depend_on_the_thread_count() {
    let run = |threads: &str, args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_sailstab"))
            .args(args)
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        out.stdout
    };
    let table = [
        "table",
        "--preset",
        "fig3a",
        "--x",
        "gamma",
        "--x-from",
        "1e-4",
        "--x-to",
        "1",
        "--x-points",
        "300000",
        "--x-log",
    ];
    let trace = [
        "trace",
        "--preset",
        "fig3b",
        "--x",
        "gamma",
        "--x-from",
        "1e-4",
        "--x-to",
        "1",
        "--x-points",
        "300000",
        "--x-log",
        "--json",
    ];
    let map = [
        "map",
        "--x",
        "phi_ratio",
        "--x-from",
        "0.9",
        "--x-to",
        "1.3",
        "--x-points",
        "40",
        "--y",
        "k_ratio",
        "--y-from",
        "0.5",
        "--y-to",
        "5",
        "--y-points",
        "30",
    ];
    for args in [&table[..], &trace[..], &map[..]] {
        let one = run("1", args);
        assert!(one.len() > 1000);
        for threads in ["2", "3"] {
            assert!(run(threads, args) == one, "{threads} threads: {args:?}");
        }
    }
}

/// At Γ = 0 the sail is undamped: p(λ) = q(λ²), and the structure proves
/// every eigenvalue simple and on the axis. The table then says Re λ = 0
/// exactly (not the ±1e-30 the rounding leaves, which read as a growing
/// mode), the spectral abscissa is 0, and each conjugate pair keeps its
/// two labels together; `eig` says the same.
#[test]
fn an_undamped_sail_has_its_eigenvalues_on_the_axis() {
    let out = sailstab(&[
        "table",
        "--x",
        "gamma",
        "--x-from",
        "0",
        "--x-to",
        "0.01",
        "--x-points",
        "3",
    ]);
    assert_eq!(out.status, 0, "{}", out.stderr);
    let row: Vec<f64> = out
        .stdout
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .take(14)
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(row[0], 0.0);
    for b in 0..6 {
        assert_eq!(
            row[1 + 2 * b].to_bits(),
            0f64.to_bits(),
            "re{}: {row:?}",
            b + 1
        );
    }
    for pair in 0..3 {
        let (a, b) = (row[2 + 4 * pair], row[4 + 4 * pair]);
        assert!(a > 0.0 && b == -a, "pair {pair}: {row:?}");
    }
    assert_eq!(row[13], 0.0);
    let eig = sailstab(&["eig", "--gamma", "0", "--json"]).json();
    for r in eig["eigenvalues"].as_array().unwrap() {
        assert_eq!(r["re"].as_f64(), Some(0.0), "{r}");
    }
    assert_eq!(eig["stability"], "marginally_stable");
}
