//! Bad input never panics: one line on stderr naming the problem, exit 2.

use crate::util::sailstab;
use std::path::Path;

/// Each case: arguments and a word the message must contain.
const CASES: &[(&[&str], &str)] = &[
    (&[], "no command"),
    (&["frob"], "frob"),
    (&["eig", "--bogus"], "--bogus"),
    (&["eig", "--epsilon", "1.5"], "epsilon"),
    (&["eig", "--epsilon", "0"], "epsilon"),
    (&["eig", "--epsilon", "nan"], "epsilon"),
    (&["eig", "--epsilon", "abc"], "epsilon"),
    (&["eig", "--delta0", "-0.1"], "delta0"),
    (&["eig", "--delta0", "inf"], "delta0"),
    (&["eig", "--phi", "0"], "phi"),
    (&["eig", "--phi", "1.6"], "phi"),
    (&["eig", "--phi-ratio", "3"], "phi"),
    (&["eig", "--phi-ratio", "-1"], "phi_ratio"),
    (&["eig", "--k", "-1"], "k"),
    (&["eig", "--k-ratio", "-2"], "k_ratio"),
    (&["eig", "--gamma", "-0.01"], "gamma"),
    (&["eig", "--gamma", "NaN"], "gamma"),
    (&["eig", "--k", "1", "--k-ratio", "2"], "--k"),
    (&["eig", "--phi", "1", "--phi-ratio", "1"], "--phi"),
    (&["eig", "--model", "zz"], "zz"),
    (
        &["eig", "--model", "ma", "--alpha0", "1.5707963267948966"],
        "alpha0",
    ),
    (&["eig", "--model", "ma", "--alpha0", "0"], "alpha0"),
    (&["eig", "--model", "ma", "--alpha0", "3.2"], "alpha0"),
    (&["eig", "--model", "ma", "--phi-ratio", "1.1"], "phi-ratio"),
    (&["eig", "--model", "ma", "--k-ratio", "1.1"], "k-ratio"),
    (&["eig", "--model", "ma", "--epsilon", "0.1"], "epsilon"),
    (&["eig", "--model", "ma", "--phi", "1.2"], "sin(alpha"),
    (&["eig", "--model", "simple", "--gamma", "0.1"], "gamma"),
    (&["eig", "--model", "simple", "--k", "0.1"], "k"),
    (&["eig", "--model", "mm", "--alpha0", "1"], "alpha0"),
    (&["eig", "--preset", "nope"], "nope"),
    (
        &["simulate", "--init", "q=1"],
        "x, y, theta, xi, vx, vy, vtheta, vxi",
    ),
    (&["simulate", "--init", "x"], "NAME=VALUE"),
    (&["simulate", "--init", "x=abc"], "abc"),
    (&["simulate", "--init", "x=1", "--init", "x=2"], "twice"),
    (&["simulate", "--t-end", "-5"], "--t-end"),
    (&["simulate", "--rtol", "-1e-3"], "rtol"),
    (&["simulate", "--atol", "0"], "atol"),
    (&["simulate", "--samples", "1"], "samples"),
    (&["simulate", "--format", "markdown"], "markdown"),
    (&["ensemble", "--values", "0"], "--values"),
    (&["ensemble", "--shard", "3/2"], "--shard 3/2"),
    (&["ensemble", "--shard", "x"], "I/N"),
    (&["ensemble", "--vary", "foo"], "'foo' is not a parameter"),
    (
        &["ensemble", "--vary", "gamma", "--range", "gamma=0.1:0.01"],
        "inverted",
    ),
    (
        &["ensemble", "--vary", "gamma", "--range", "gamma=0.1:0.1"],
        "empty",
    ),
    (
        &["ensemble", "--vary", "gamma", "--range", "gamma=0:0.1:log"],
        "positive",
    ),
    (
        &["ensemble", "--vary", "gamma", "--range", "k=1:2"],
        "not among --vary",
    ),
    (&["ensemble", "--atol", "-1"], "atol"),
    (&["ensemble", "--resume"], "--trajectories"),
    (
        &["ensemble", "--trajectories", "Cargo.toml", "--resume"],
        "not a sailstab trajectories file",
    ),
    (&["merge", "Cargo.toml"], "not a sailstab shard file"),
    (&["merge"], "SHARD"),
    (&["eig", "--format", "csv"], "text, json"),
    (
        &[
            "table",
            "--x",
            "gamma",
            "--x-from",
            "1e-3",
            "--x-to",
            "1",
            "--x-points",
            "-5",
        ],
        "must be a positive whole number, got -5",
    ),
    (&["check", "--samples", "2.5"], "positive whole number"),
    (&["roots", "1", "2", "--json", "--format", "csv"], "--json"),
    (
        &[
            "table", "--over", "gamma", "--gamma", "0.3", "--from", "0.1", "--to", "1",
        ],
        "--gamma conflicts",
    ),
    (
        &[
            "table",
            "--over",
            "phi",
            "--phi-ratio",
            "1.1",
            "--from",
            "0.8",
            "--to",
            "1",
        ],
        "--phi-ratio conflicts",
    ),
    (
        &[
            "map",
            "--x",
            "phi-ratio",
            "--phi-ratio",
            "2",
            "--x-from",
            "0.9",
            "--x-to",
            "1.1",
            "--y",
            "k",
            "--y-from",
            "0",
            "--y-to",
            "1",
        ],
        "--phi-ratio conflicts",
    ),
    (
        &[
            "map",
            "--x",
            "phi",
            "--y",
            "phi-ratio",
            "--x-from",
            "0.9",
            "--x-to",
            "1.1",
            "--y-from",
            "0.9",
            "--y-to",
            "1.1",
        ],
        "same parameter",
    ),
    (
        &["table", "--over", "gammma", "--from", "0.1", "--to", "1"],
        "delta0, epsilon, phi, phi_ratio, k, k_ratio, gamma",
    ),
    (
        &["locate", "coalescence", "--preset", "ma-default"],
        "--near-k (the ma model",
    ),
    (&["locate", "coalescence"], "near-k"),
    (
        &["roots", "1", "2", "--timing", "--timing-runs", "0"],
        "timing-runs",
    ),
    (&["roots", "1", "2", "--timing-runs", "3"], "--timing"),
    (&["check", "--samples", "0"], "samples"),
    (
        &[
            "map", "--x", "gamma", "--x-from", "0", "--x-to", "1", "--y", "gamma", "--y-from", "0",
            "--y-to", "1",
        ],
        "gamma",
    ),
    (
        &[
            "map", "--x", "alpha0", "--x-from", "0.5", "--x-to", "1", "--y", "gamma", "--y-from",
            "0", "--y-to", "1",
        ],
        "alpha0",
    ),
    (
        &[
            "map",
            "--x",
            "k",
            "--x-from",
            "0",
            "--x-to",
            "1",
            "--x-points",
            "0",
            "--y",
            "gamma",
            "--y-from",
            "0",
            "--y-to",
            "1",
        ],
        "x-points",
    ),
    (
        &[
            "map", "--x", "k", "--x-from", "-1", "--x-to", "1", "--y", "gamma", "--y-from", "0",
            "--y-to", "1",
        ],
        "k",
    ),
    (&["check", "--seed", "x"], "seed"),
    (
        &[
            "trace", "--over", "gamma", "--from", "0", "--to", "1", "--points", "0",
        ],
        "points",
    ),
    (
        &[
            "trace", "--over", "gamma", "--from", "0", "--to", "1", "--log",
        ],
        "log",
    ),
    (
        &["trace", "--over", "alpha0", "--from", "0.5", "--to", "1"],
        "alpha0",
    ),
    (
        &["trace", "--over", "gamma", "--from", "-1", "--to", "1"],
        "gamma",
    ),
    (
        &[
            "trace",
            "--over",
            "gamma",
            "--from",
            "0",
            "--to",
            "1",
            "--coalescence-distance",
            "0",
        ],
        "coalescence-distance",
    ),
    (
        &["trace", "--over", "warp", "--from", "0", "--to", "1"],
        "warp",
    ),
    (&["locate", "coalescence", "--near-k-ratio", "-1"], "k"),
    (&["locate", "coalescence", "--near-k-ratio", "inf"], "k"),
    (
        &[
            "locate",
            "coalescence",
            "--near-k-ratio",
            "4.7",
            "--near-gamma",
            "0",
        ],
        "near-gamma",
    ),
    (
        &[
            "locate",
            "coalescence",
            "--model",
            "simple",
            "--near-k",
            "1",
        ],
        "simple",
    ),
    (
        &[
            "locate",
            "coalescence",
            "--model",
            "ma",
            "--near-k-ratio",
            "2",
        ],
        "near-k-ratio",
    ),
    (
        &[
            "locate",
            "coalescence",
            "--near-k-ratio",
            "4.7",
            "--epsilon",
            "2",
        ],
        "epsilon",
    ),
    (
        &["eig", "--preset", "ma-default", "--model", "mm"],
        "ma-default",
    ),
];

#[test]
fn every_bad_input_is_refused_cleanly() {
    for (args, word) in CASES {
        let run = sailstab(args);
        run.assert_refused(2, args);
        assert!(
            run.stderr.contains(word),
            "{args:?}: message does not name {word}: {}",
            run.stderr
        );
    }
}

#[test]
fn a_polynomial_out_of_range_is_a_numerical_failure_named_as_such() {
    let args = ["eig", "--k-ratio", "1e300"];
    let run = sailstab(&args);
    run.assert_refused(1, &args);
    assert!(
        run.stderr.contains("out of double precision's range"),
        "{}",
        run.stderr
    );
    assert!(!run.stderr.contains("rescale"), "{}", run.stderr);
}

#[test]
fn help_and_version_succeed() {
    for args in [&["--help"][..], &["--version"], &["eig", "--help"]] {
        let run = sailstab(args);
        assert_eq!(run.status, 0, "{args:?}");
        assert!(!run.stdout.is_empty());
    }
}

#[test]
fn a_set_value_is_quoted_as_typed() {
    for (args, says) in [
        (
            &["eig", "--set", "muu=0.1"][..],
            "--set muu=0.1: muu does not apply",
        ),
        (
            &["eig", "--set", "gamma=0.1", "--set", "gamma=0.2"],
            "--set gamma=0.2 is given twice (first as --set gamma=0.1)",
        ),
        (
            &["eig", "--phi", "0.8", "--set", "phi_ratio=1.1"],
            "--set phi_ratio=1.1 conflicts with --phi",
        ),
        // Once by --set and once by its flag: a conflict, not "twice".
        (
            &["eig", "--set", "gamma=0.02", "--gamma", "0.03"],
            "--set gamma=0.02 conflicts with --gamma 0.03: both set gamma",
        ),
        (
            &["eig", "--set", "k-ratio=2", "--k-ratio", "3"],
            "--set k_ratio=2 conflicts with --k-ratio 3",
        ),
        (
            &[
                "table",
                "--x",
                "gamma",
                "--x-from",
                "0.1",
                "--x-to",
                "1",
                "--set",
                "gamma=0.2",
            ],
            "--set gamma=0.2 conflicts with --x gamma",
        ),
    ] {
        let r = sailstab(args);
        r.assert_refused(2, args);
        assert!(r.stderr.contains(says), "{args:?}: {}", r.stderr);
    }
}

#[test]
fn counts_are_checked_against_memory_before_anything_is_allocated() {
    for (args, says) in [
        (
            &[
                "ensemble",
                "--vary",
                "gamma",
                "--values",
                "100000",
                "--ic-points",
                "100",
            ][..],
            "--values 100000 and --ic-points 100",
        ),
        (
            &[
                "ensemble",
                "--vary",
                "gamma",
                "--values",
                "1",
                "--ic-points",
                "100000",
            ],
            "GB",
        ),
        (
            &[
                "table",
                "--x",
                "gamma",
                "--x-from",
                "1e-4",
                "--x-to",
                "1",
                "--x-points",
                "1000000000000",
            ],
            "--x-points 1000000000000",
        ),
        (
            &[
                "map",
                "--x",
                "gamma",
                "--x-from",
                "0.01",
                "--x-to",
                "1",
                "--x-points",
                "100000",
                "--y",
                "k_ratio",
                "--y-from",
                "1.1",
                "--y-to",
                "3",
                "--y-points",
                "100000",
            ],
            "--x-points 100000 × --y-points 100000",
        ),
        (
            &["simulate", "--samples", "1000000000000"],
            "--samples 1000000000000",
        ),
    ] {
        let r = sailstab(args);
        r.assert_refused(2, args);
        assert!(
            r.stderr.contains(says) && r.stderr.contains("GB"),
            "{args:?}: {}",
            r.stderr
        );
    }
}

#[test]
fn settings_and_outputs_are_checked_before_the_work() {
    let dir = crate::util::scratch_dir("bad", "before");
    let slash = format!("{}/new.png/", dir.display());
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["eig", "--output", &slash], "ends in '/'"),
        (
            vec!["plot", "time", "--init", "x=0.1", "--output", &slash],
            "ends in '/'",
        ),
        // A directory no file can be created in (even for root): found
        // before the first trajectory, not after the run.
        (
            vec!["ensemble", "--output", "/proc/sailstab-e.json"],
            "no file can be created",
        ),
        (vec!["simulate", "--rtol", "2"], "below 1"),
        (
            vec!["ensemble", "--vary", "gamma", "--ic-points", "1"],
            "at least 2",
        ),
        (
            vec!["ensemble", "--vary", "gamma", "--gamma", "0.05"],
            "--gamma conflicts with --vary gamma",
        ),
    ];
    for (args, says) in cases {
        let start = std::time::Instant::now();
        let r = sailstab(&args);
        r.assert_refused(2, &args);
        assert!(r.stderr.contains(says), "{args:?}: {}", r.stderr);
        assert!(start.elapsed().as_secs_f64() < 5.0, "{args:?} ran first");
    }
    assert!(!Path::new(slash.trim_end_matches('/')).exists());
}

#[test]
fn a_start_outside_the_valid_region_a_missing_shard_and_sample_counts() {
    let r = sailstab(&["simulate", "--preset", "fig4", "--init", "theta=0.8"]);
    r.assert_refused(2, &["simulate --init theta=0.8"]);
    assert!(r.stderr.contains("eq:angle_restriction_mm"), "{}", r.stderr);
    let r = sailstab(&["merge", "/nonexistent/shard-3.jsonl"]);
    r.assert_refused(2, &["merge"]);
    assert!(
        r.stderr
            .contains("/nonexistent/shard-3.jsonl: no such shard file"),
        "{}",
        r.stderr
    );
    for n in ["0", "1"] {
        let r = sailstab(&["simulate", "--samples", n]);
        r.assert_refused(2, &["simulate --samples", n]);
        assert!(r.stderr.contains("must be at least 2"), "{n}: {}", r.stderr);
    }
}

/// A command that needs one of its own says which (`sailstab plot`: its
/// kinds), as the top level does.
#[test]
fn a_missing_command_lists_the_choices() {
    for (args, says) in [
        (&[][..], "no command given; try 'sailstab --help'"),
        (
            &["plot"],
            "plot needs one of: eig, map, time, heat, ensemble; try 'sailstab plot --help'",
        ),
        (
            &["locate"],
            "locate needs one of: ep, ep-curve, coalescence",
        ),
        (&["design"], "design needs one of: check"),
    ] {
        let r = sailstab(args);
        r.assert_refused(2, args);
        assert!(r.stderr.contains(says), "{args:?}: {}", r.stderr);
    }
}

/// One point of a range would drop its other end: refused, naming the
/// flags; one point at a single value still works.
#[test]
fn one_point_of_a_range_is_refused() {
    let args = [
        "table",
        "--x",
        "gamma",
        "--x-from",
        "0",
        "--x-to",
        "1",
        "--x-points",
        "1",
    ];
    let r = sailstab(&args);
    r.assert_refused(2, &args);
    assert!(
        r.stderr
            .contains("--x-points 1 is one point, but --x-from 0 --x-to 1 is a range"),
        "{}",
        r.stderr
    );
    let one = [
        "table",
        "--x",
        "gamma",
        "--x-from",
        "0.5",
        "--x-to",
        "0.5",
        "--x-points",
        "1",
    ];
    let r = sailstab(&one);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert_eq!(r.stdout.lines().count(), 2, "{}", r.stdout);
}
