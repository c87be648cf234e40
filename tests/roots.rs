//! `sailstab roots`: JSON per line, CSV, line-numbered errors.

use crate::util::{sailstab, sailstab_stdin};

#[test]
fn json_per_line_reads_back() {
    let run = sailstab_stdin(
        &["roots", "--file", "-", "--json"],
        "1 0 -2\n# comment\n\n1, 2, 5\n1 0 5 0 4\n",
    );
    assert_eq!(run.status, 0, "{}", run.stderr);
    let docs: Vec<serde_json::Value> = run
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(docs.len(), 3);
    assert_eq!(docs[0]["line"], 1);
    assert_eq!(docs[0]["stability"], "unstable");
    assert_eq!(docs[1]["line"], 4);
    assert_eq!(docs[1]["stability"], "asymptotically_stable");
    assert_eq!(docs[2]["stability"], "marginally_stable");
    assert_eq!(docs[2]["routh_hurwitz"]["imag_axis"], 4);
    let r = &docs[1]["roots"][0];
    // −1 ± 2i within the radius.
    let (re, im, rad) = (
        r["re"].as_f64().unwrap(),
        r["im"].as_f64().unwrap(),
        r["radius"].as_f64().unwrap(),
    );
    assert!(((re + 1.0).powi(2) + (im.abs() - 2.0).powi(2)).sqrt() <= rad.max(1e-16));
    assert_eq!(r["multiplicity"], 1);
}

#[test]
fn json_lines_keep_the_sorted_key_order() {
    // The lines are written through typed views, with their keys in the
    // sorted order that serde_json's maps wrote before. (Reading a line
    // back and writing it again is no check: serde_json's default float
    // parser can be one unit in the last place off.)
    let run = sailstab_stdin(
        &["roots", "--file", "-", "--json"],
        "1 0 -2\n1, 2, 5\n1 0 5 0 4\n1 -2 1\n",
    );
    assert_eq!(run.status, 0, "{}", run.stderr);
    // Each object, after the key that holds it ("" for the line itself).
    let objects: [(&str, &[&str]); 4] = [
        (
            "",
            &[
                "degree",
                "line",
                "roots",
                "routh_hurwitz",
                "spectral_abscissa",
                "stability",
            ],
        ),
        ("\"roots\":", &["im", "multiplicity", "radius", "re"]),
        (
            "\"routh_hurwitz\":",
            &[
                "consistent_with_discs",
                "hurwitz",
                "imag_axis",
                "lhp",
                "lienard_chipart",
                "rhp",
            ],
        ),
        ("\"spectral_abscissa\":", &["radius", "value"]),
    ];
    for line in run.stdout.lines() {
        for (holder, keys) in objects {
            assert!(keys.windows(2).all(|w| w[0] < w[1]));
            // Each key's first place, after the previous key's.
            let mut at = line.find(holder).unwrap_or(0);
            for k in keys {
                let found = line[at..].find(&format!("\"{k}\":"));
                assert!(found.is_some(), "{k} after byte {at} in {line}");
                at += found.unwrap_or(0);
            }
        }
    }
}

#[test]
fn csv_has_a_row_per_root() {
    let run = sailstab(&["roots", "1", "-3", "2", "--format", "csv"]);
    assert_eq!(run.status, 0);
    let lines: Vec<&str> = run.stdout.lines().collect();
    assert_eq!(lines[0], "line,degree,re,im,radius,multiplicity,stability");
    assert_eq!(lines.len(), 3);
}

#[test]
fn a_double_root_is_one_cluster() {
    let doc: serde_json::Value =
        serde_json::from_str(&sailstab(&["roots", "1", "-2", "1", "--json"]).stdout).unwrap();
    assert_eq!(doc["roots"].as_array().unwrap().len(), 1);
    assert_eq!(doc["roots"][0]["multiplicity"], 2);
}

#[test]
fn malformed_line_is_named_and_nothing_is_written() {
    let run = sailstab_stdin(&["roots", "--file", "-", "--json"], "1 0 -2\n1 x 2\n");
    run.assert_refused(2, &["roots", "--file", "-"]);
    assert!(run.stderr.contains("line 2"), "{}", run.stderr);
}

#[test]
fn timing_reports_both_stages_and_the_same_output() {
    let input = "1 0 -2\n1 3 3 1\n";
    let plain = sailstab_stdin(&["roots", "--file", "-", "--json"], input);
    let timed = sailstab_stdin(
        &[
            "roots",
            "--file",
            "-",
            "--json",
            "--timing",
            "--timing-runs",
            "3",
        ],
        input,
    );
    assert_eq!(timed.status, 0, "{}", timed.stderr);
    assert_eq!(timed.stdout, plain.stdout);
    let each = |tag: &str| -> f64 {
        let at = timed.stderr.find(tag).expect("both figures");
        let rest = &timed.stderr[..at];
        let start = rest.trim_end().rfind(['(', ' ']).unwrap_or(0);
        rest[start + 1..].trim().parse().expect("a number")
    };
    let (all, roots) = (each("us each: roots, radii, verdict"), each("us each)"));
    assert!((0.0..=all).contains(&roots), "{}", timed.stderr);
}

/// Numbers as people write them, a leading minus included, wherever a
/// number is expected.
#[test]
fn negative_numbers_in_every_spelling_are_numbers() {
    for c in ["-1e-3", "-1E-3", "-0.001", "-.001", "-1e-3"] {
        let doc = sailstab(&["roots", "1", c, "1", "--json"]).json();
        // λ² − 0.001λ + 1: a pair with Re λ = 0.0005 to the right.
        assert_eq!(doc["stability"], "unstable", "{c}");
        let re = doc["roots"][0]["re"].as_f64().unwrap();
        assert!((re - 0.0005).abs() < 1e-15, "{c}: {re}");
    }
    let run = sailstab(&[
        "table",
        "--x",
        "delta0",
        "--x-from",
        "-0.0",
        "--x-to",
        "0.1",
        "--x-points",
        "2",
    ]);
    assert_eq!(run.status, 0, "{}", run.stderr);
}

/// Verdicts that agree with their own counts, decided exactly where the
/// discs meet the axis or the floating table cannot be trusted.
#[test]
fn verdicts_near_the_axis_are_exact_and_say_so() {
    for (coeffs, stability, counts, basis) in [
        (
            &["1", "1e-12", "1"][..],
            "asymptotically_stable",
            [0, 0, 2],
            None,
        ),
        (
            &["1e20", "1", "1"],
            "asymptotically_stable",
            [0, 0, 2],
            None,
        ),
        (
            &["1", "1e-17", "1"],
            "asymptotically_stable",
            [0, 0, 2],
            Some("exact"),
        ),
        (
            &["1", "1", "1e300"],
            "asymptotically_stable",
            [0, 0, 2],
            Some("exact"),
        ),
        (
            &["1", "0", "1"],
            "marginally_stable",
            [0, 2, 0],
            Some("exact"),
        ),
        (
            &["1", "0", "2", "0", "1"],
            "unstable",
            [0, 4, 0],
            Some("exact"),
        ),
        (
            &["1", "3", "2"],
            "asymptotically_stable",
            [0, 0, 2],
            Some("discs"),
        ),
    ] {
        let mut args = vec!["roots"];
        args.extend(coeffs);
        args.push("--json");
        let doc = sailstab(&args).json();
        assert_eq!(doc["stability"], stability, "{coeffs:?}");
        let rh = &doc["routh_hurwitz"];
        let got = [&rh["rhp"], &rh["imag_axis"], &rh["lhp"]].map(|v| v.as_u64().unwrap() as usize);
        assert_eq!(got, counts, "{coeffs:?}");
        assert_eq!(rh["consistent_with_discs"], true, "{coeffs:?}");
        if let Some(b) = basis {
            assert_eq!(doc["verdict_basis"], b, "{coeffs:?}");
        }
    }
}
