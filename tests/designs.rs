//! Design files (`docs/designs.md`): the shipped designs give the built-in
//! models' answers through every command, the tutorial's design and
//! commands work as written, and bad files are refused with their place.

use crate::util::sailstab;
use sailstab_testkit::max_rel_diff;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn design(name: &str) -> String {
    root()
        .join("data/designs")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// A scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sailstab-designs-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    dir
}

/// `eig --design data/designs/mm.toml` is `eig`: the same parameters (with
/// the printed minima), equilibrium, polynomials and eigenvalues, to
/// rounding; likewise the MA design against `--model ma` (both on the AD
/// route).
#[test]
fn the_mm_and_ma_designs_are_the_built_in_models_in_eig() {
    for (args, file) in [
        (vec!["eig", "--json"], "mm.toml"),
        (vec!["eig", "--json", "--model", "ma"], "ma.toml"),
        (
            vec!["eig", "--json", "--k-ratio", "4.6869", "--gamma", "0.04"],
            "mm.toml",
        ),
    ] {
        let built_in = sailstab(&args).json();
        let mut d = vec!["eig", "--json", "--design"];
        let path = design(file);
        d.push(&path);
        let values = built_in["params"].as_object().unwrap();
        let sets: Vec<String> = ["k", "gamma"]
            .iter()
            .filter_map(|n| {
                values
                    .get(*n)
                    .and_then(Value::as_f64)
                    .map(|v| format!("{n}={v:?}"))
            })
            .collect();
        for s in &sets {
            d.extend(["--set", s]);
        }
        let from_file = sailstab(&d).json();
        for key in ["char_poly", "jacobian"] {
            let flat = |v: &Value| -> Vec<f64> {
                match &v[key] {
                    Value::Array(rows) if rows.first().is_some_and(Value::is_array) => {
                        rows.iter().flat_map(floats).collect()
                    }
                    x => floats(x),
                }
            };
            let (a, b) = (flat(&built_in), flat(&from_file));
            assert!(
                max_rel_diff(&a, &b, 1.0) < 1e-12,
                "{file} {key}: {a:?}\n{b:?}"
            );
        }
        let state = |v: &Value| floats(&v["equilibrium"]["state"]);
        assert!(max_rel_diff(&state(&built_in), &state(&from_file), 1.0) < 1e-12);
        let roots = |v: &Value| -> Vec<f64> {
            v["eigenvalues"]
                .as_array()
                .unwrap()
                .iter()
                .flat_map(|r| [r["re"].as_f64().unwrap(), r["im"].as_f64().unwrap()])
                .collect()
        };
        assert!(
            max_rel_diff(&roots(&built_in), &roots(&from_file), 1.0) < 1e-12,
            "{file}"
        );
        assert_eq!(built_in["stability"], from_file["stability"], "{file}");
        for (name, v) in values {
            let Some(v) = v.as_f64() else { continue };
            let w = from_file["params"][name]
                .as_f64()
                .unwrap_or_else(|| panic!("{file}: {name} missing"));
            assert!(
                (v - w).abs() <= 1e-15 * v.abs().max(1e-300),
                "{name}: {v} {w}"
            );
        }
    }
}

/// Every shipped design passes `design check`; the MM design's printed
/// polynomial agrees with the AD route and its printed minima are
/// boundaries of the verdict, as `docs/designs.md` says.
#[test]
fn every_shipped_design_passes_design_check() {
    for file in [
        "mm.toml",
        "simple.toml",
        "ma.toml",
        "ma-internal.toml",
        "cross-mass.toml",
        "pendulum.toml",
        "mm-table.toml",
        "grating-table.toml",
        "grating.toml",
    ] {
        let r = sailstab(&["design", "check", &design(file), "--json"]).json();
        assert!(
            r["start"]["mass_condition"].as_f64().unwrap() < 1e3,
            "{file}"
        );
        assert!(r["eig"]["stability"].is_string(), "{file}");
        let text = sailstab(&["design", "check", &design(file)]);
        assert_eq!(text.status, 0, "{file}: {}", text.stderr);
        assert!(text.stdout.contains("stability: "), "{}", text.stdout);
    }
    let mm = sailstab(&["design", "check", &design("mm.toml"), "--json"]).json();
    assert!(mm["eig"]["routes_max_rel_diff"].as_f64().unwrap() < 1e-14);
    let b = mm["boundaries"].as_array().unwrap();
    assert_eq!(b.len(), 2);
    assert!(b.iter().all(|b| b["confirmed"] == true), "{b:?}");
    // The simple sail is undamped: its odd coefficients are exact zeros and
    // the verdict that of the built-in model.
    let simple = sailstab(&["design", "check", &design("simple.toml"), "--json"]).json();
    assert_eq!(simple["eig"]["stability"], "marginally_stable");
    let built_in = sailstab(&["eig", "--model", "simple", "--json"]).json();
    assert_eq!(built_in["stability"], "marginally_stable");
}

/// The tutorial's file is `data/designs/pendulum.toml`, byte for byte, and
/// its figures are what the page says.
#[test]
fn the_tutorial_design_is_the_shipped_one_and_its_numbers_hold() {
    let doc = std::fs::read_to_string(root().join("docs/designs.md")).unwrap();
    let start = doc.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let end = start + doc[start..].find("```").unwrap();
    let shipped = std::fs::read_to_string(design("pendulum.toml")).unwrap();
    assert_eq!(&doc[start..end], shipped);
    let check = sailstab(&["design", "check", &design("pendulum.toml"), "--json"]).json();
    assert_eq!(check["eig"]["stability"], "asymptotically_stable");
    let a = check["eig"]["spectral_abscissa"]["value"].as_f64().unwrap();
    assert!((a / -1.1e-4 - 1.0).abs() < 0.05, "{a}");
    let off = sailstab(&[
        "eig",
        "--json",
        "--design",
        &design("pendulum.toml"),
        "--set",
        "ell=0.5",
        "--set",
        "phi=0.8",
    ])
    .json();
    assert_eq!(off["stability"], "unstable");
    let a = off["spectral_abscissa"]["value"].as_f64().unwrap();
    assert!((a / 5e-5 - 1.0).abs() < 0.05, "{a}");
}

/// Every `sailstab …` command on the page runs as written (an image to a
/// scratch file), from the repository's root.
#[test]
fn the_tutorials_commands_run() {
    let doc = std::fs::read_to_string(root().join("docs/designs.md")).unwrap();
    let dir = scratch("tutorial");
    let joined = doc.replace("\\\n", " ");
    let commands: Vec<&str> = joined
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("sailstab ") && !l.contains("typo.toml"))
        .collect();
    assert!(commands.len() >= 7, "{commands:?}");
    for c in commands {
        let mut args: Vec<String> = c.split_whitespace().skip(1).map(String::from).collect();
        for a in args.iter_mut() {
            if a.ends_with(".png") {
                *a = dir.join("pendulum.png").to_string_lossy().into_owned();
            }
        }
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_sailstab"))
            .args(&args)
            .current_dir(root())
            .output()
            .expect("sailstab runs");
        assert!(
            out.status.success(),
            "{c}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    assert!(dir.join("pendulum.png").exists());
    // The typo of the page, and its message.
    let typo = dir.join("typo.toml");
    let text = std::fs::read_to_string(design("pendulum.toml")).unwrap();
    std::fs::write(&typo, text.replacen("ell*sin", "elll*sin", 1)).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sailstab"))
        .args(["eig", "--design", "typo.toml"])
        .current_dir(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    let line = doc
        .lines()
        .find(|l| l.starts_with("sailstab: typo.toml"))
        .expect("the page shows the message");
    assert_eq!(stderr.trim_end(), line);
    assert_eq!(out.status.code(), Some(2));
}

/// Each command takes `--design`, `--set` and the design's parameter names
/// on its axes.
#[test]
fn every_command_takes_a_design() {
    let dir = scratch("commands");
    let p = design("pendulum.toml");
    let svg = dir.join("e.svg").to_string_lossy().into_owned();
    let runs: Vec<Vec<&str>> = vec![
        vec![
            "table", "--over", "ell", "--from", "0.1", "--to", "0.3", "--points", "5",
        ],
        vec![
            "trace", "--over", "gamma", "--from", "0.001", "--to", "1", "--log", "--points", "50",
        ],
        vec![
            "map",
            "--x",
            "ell",
            "--x-from",
            "0.1",
            "--x-to",
            "0.3",
            "--x-points",
            "3",
            "--y",
            "phi",
            "--y-from",
            "0.9",
            "--y-to",
            "1.1",
            "--y-points",
            "3",
        ],
        vec!["locate", "ep"],
        vec!["simulate", "--init", "beta=0.1", "--t-end", "50"],
        vec![
            "ensemble",
            "--vary",
            "ell",
            "--range",
            "ell=0.1:0.3",
            "--values",
            "2",
            "--ic-points",
            "2",
            "--t-end",
            "20",
        ],
        vec!["plot", "eig", "--x-points", "50", "--output", &svg],
    ];
    for r in runs {
        let mut args = r.clone();
        args.extend(["--design", &p, "--set", "k=0.02", "--json"]);
        if r[0] == "plot" {
            args.pop();
        }
        let run = sailstab(&args);
        assert_eq!(run.status, 0, "{args:?}: {}", run.stderr);
    }
    let t = sailstab(&[
        "table", "--over", "ell", "--from", "0.1", "--to", "0.3", "--points", "3", "--design", &p,
        "--json",
    ])
    .json();
    assert_eq!(t["model"], "pendulum", "{t}");
}

/// `locate coalescence` on the MM design finds the built-in model's point
/// (its polynomial is bilinear in k and Γ, checked); the MA design, whose
/// equilibrium moves with k, is refused.
#[test]
fn a_designs_coalescence_is_the_built_in_models() {
    let mm = design("mm.toml");
    let flags = [
        "--k",
        "0.0161804",
        "--gamma",
        "0.04",
        "--near-k-ratio",
        "4.69",
        "--json",
    ];
    let built_in = sailstab(&[&["locate", "coalescence"][..], &flags].concat()).json();
    let from_file =
        sailstab(&[&["locate", "coalescence", "--design", &mm][..], &flags].concat()).json();
    for key in ["k", "gamma"] {
        let (a, b) = (
            built_in[key].as_f64().unwrap(),
            from_file[key].as_f64().unwrap(),
        );
        assert!((a - b).abs() <= 1e-10 * a.abs(), "{key}: {a} {b}");
    }
    assert_eq!(from_file["double_root_confirmed"], true);
    let ma = design("ma.toml");
    let args = ["locate", "coalescence", "--design", &ma, "--near-k", "1"];
    let refused = sailstab(&args);
    refused.assert_refused(1, &args);
    assert!(refused.stderr.contains("bilinear"), "{}", refused.stderr);
}

/// A coarse Γ sweep of the pendulum design finds the exceptional point a
/// fine one finds (its bracket's real end lies far from the midpoint's
/// Newton basin).
#[test]
fn a_coarse_sweep_refines_the_designs_exceptional_point() {
    let p = design("pendulum.toml");
    let ep = |points: &str| -> f64 {
        let r = sailstab(&[
            "trace", "--design", &p, "--set", "k=0.02", "--over", "gamma", "--from", "0.001",
            "--to", "1", "--log", "--points", points, "--json",
        ])
        .json();
        let events = r["events"].as_array().unwrap();
        let e = events
            .iter()
            .find(|e| e["kind"] == "exceptional_point")
            .unwrap_or_else(|| panic!("{r}"));
        e["value"].as_f64().unwrap()
    };
    let (coarse, fine) = (ep("50"), ep("4000"));
    assert!((coarse - fine).abs() <= 1e-12 * fine, "{coarse} {fine}");
}

/// An ensemble of a design is sharded and merged like the built-in
/// model's: the shards carry the design's text.
#[test]
fn a_designs_ensemble_shards_and_merges() {
    let dir = scratch("shards");
    let p = design("mm.toml");
    let plan = [
        "ensemble",
        "--design",
        &p,
        "--vary",
        "gamma",
        "--values",
        "2",
        "--ic-points",
        "2",
        "--t-end",
        "30",
    ];
    let whole = sailstab(&[&plan[..], &["--json"]].concat()).json();
    let mut shards = Vec::new();
    for i in 1..=2 {
        let out = dir
            .join(format!("s{i}.jsonl"))
            .to_string_lossy()
            .into_owned();
        let shard = format!("{i}/2");
        let r = sailstab(&[&plan[..], &["--shard", &shard, "--output", &out]].concat());
        assert_eq!(r.status, 0, "{}", r.stderr);
        shards.push(out);
    }
    let merged = sailstab(&["merge", &shards[0], &shards[1], "--json"]).json();
    assert_eq!(merged["groups"], whole["groups"]);
    assert!(merged["settings"]["design"]
        .as_str()
        .unwrap()
        .contains("Moveable Mass"));
}

/// Bad files: one line naming the file and place (or the condition),
/// exit 2; no equilibrium, exit 1; never a panic.
#[test]
fn bad_designs_are_refused_with_their_place() {
    let dir = scratch("bad");
    let base = std::fs::read_to_string(design("pendulum.toml")).unwrap();
    let cases: Vec<(&str, String, i32, &[&str])> = vec![
        ("syntax.toml", "name = \n".into(), 2, &["syntax.toml:1:"]),
        (
            "unknown.toml",
            base.replacen("ell*sin", "elll*sin", 1),
            2,
            &["unknown.toml:7:46:", "unknown name 'elll'"],
        ),
        (
            "zero.toml",
            base.replacen("q = \"-k*beta", "q = \"1/x - k*beta", 1),
            2,
            &["zero.toml:13:50:", "not finite at the start point"],
        ),
        (
            "singular.toml",
            base.replacen("mass = \"epsilon\"", "mass = \"0*epsilon\"", 1),
            2,
            &["singular", "beta = 0"],
        ),
        (
            "invalid.toml",
            base.replacen(
                "positive = \"cos(theta + phi)",
                "positive = \"-cos(theta + phi)",
                1,
            ),
            2,
            &["the mirrors face the beam"],
        ),
        (
            "noy.toml",
            base.replace("\"y\", ", "")
                .replace("y = \"y ", "y = \"")
                .replace("\"y - ell", "\"-ell"),
            2,
            &["noy.toml:", "no coordinate called 'y'"],
        ),
        (
            "velocity.toml",
            base.replacen("x = \"x - cos(theta)\"", "x = \"x - cos(theta) + vx\"", 1),
            2,
            &["velocity.toml:5:", "not on velocities"],
        ),
        (
            "outside.toml",
            base.replacen(
                "q = \"-k*beta - gamma*vbeta\"",
                "q = \"-k*beta - gamma*vbeta\" }, { coordinate = \"x\", q = \"0.5 - x\"",
                1,
            )
            .replacen(
                "valid = [",
                "valid = [{ name = \"x below 0.2\", positive = \"0.2 - x\" }, ",
                1,
            ),
            2,
            &["validity region", "x below 0.2"],
        ),
        (
            "unmoved.toml",
            base.replacen("\"beta\"]", "\"beta\", \"zeta\"]", 1),
            2,
            &["unmoved.toml:3:43:", "coordinate 'zeta'"],
        ),
        (
            "afterparams.toml",
            base.replacen("dissipated_power = \"gamma*vbeta^2\"\n", "", 1)
                + "dissipated_power = \"gamma*vbeta^2\"\n",
            2,
            &[
                "afterparams.toml:23:",
                "'dissipated_power' is a top-level key",
                "above the first [table]",
            ],
        ),
        (
            "default.toml",
            base.replacen(
                "ell = { default = 0.2,",
                "ell = { default = 0.5, min = 1.0,",
                1,
            ),
            2,
            &[
                "default.toml:21:19:",
                "default = 0.5 is outside its own range [1, inf]",
            ],
        ),
        (
            "massq.toml",
            base.replacen("mass = \"epsilon\"", "mass = \"epsilon*(1 + theta)\"", 1),
            2,
            &["massq.toml:7:", "not on the coordinate 'theta'"],
        ),
        (
            "paren.toml",
            base.replacen("ell*sin(theta + beta)", "ell*sin((theta + beta)", 1),
            2,
            &["paren.toml:7:53:", "the '(' of sin is not closed"],
        ),
        (
            "nowhere.toml",
            base.replacen(
                "q = \"-k*beta - gamma*vbeta\"",
                "q = \"-k*beta - gamma*vbeta\" }, { coordinate = \"x\", q = \"1 + x^2\"",
                1,
            ),
            1,
            &["equilibrium"],
        ),
    ];
    for (name, text, code, words) in cases {
        let path = dir.join(name);
        std::fs::write(&path, &text).unwrap();
        let p = path.to_string_lossy().into_owned();
        let args = ["eig", "--design", &p];
        let r = sailstab(&args);
        r.assert_refused(code, &args);
        for w in words {
            assert!(r.stderr.contains(w), "{name}: {}", r.stderr);
        }
        let check = sailstab(&["design", "check", &p]);
        check.assert_refused(code, &["design", "check", name]);
    }
    let args_cases: &[(&[&str], &str)] = &[
        (
            &["eig", "--design", "/nonexistent/x.toml"],
            "/nonexistent/x.toml",
        ),
        (&["eig", "--set", "gamma"], "NAME=VALUE"),
        (&["eig", "--set", "gamma=abc"], "abc"),
        (&["eig", "--set", "kappa=1"], "kappa"),
        (&["eig", "--model", "ma", "--design", "x.toml"], "--design"),
    ];
    for (args, word) in args_cases {
        let r = sailstab(args);
        r.assert_refused(2, args);
        assert!(r.stderr.contains(word), "{args:?}: {}", r.stderr);
    }
    let p = design("pendulum.toml");
    for (set, word) in [
        ("k=-1", "k = -1"),
        ("epsilon=2", "epsilon"),
        ("kappa=1", "kappa"),
    ] {
        let args = ["eig", "--design", &p, "--set", set];
        let r = sailstab(&args);
        r.assert_refused(2, &args);
        assert!(r.stderr.contains(word), "{set}: {}", r.stderr);
    }
}

/// The rows of a `table --json`: per branch, per point, (x, re, im).
fn branches(v: &Value) -> Vec<Vec<[f64; 3]>> {
    v["branches"]
        .as_array()
        .expect("branches")
        .iter()
        .map(|b| {
            b["points"]
                .as_array()
                .expect("points")
                .iter()
                .map(|p| {
                    let f = floats(p);
                    [f[0], f[1], f[2]]
                })
                .collect()
        })
        .collect()
}

/// grating-table.toml (its mirrors on tables/grating.csv) against its
/// formula twin grating.toml through the commands: a table over Γ to the
/// spline's accuracy (5e-6; the model's tests measure 6e-7), and a
/// trajectory whose damping times and heat agree to 1e-5.
#[test]
fn the_grating_table_is_its_formula_twin_in_table_and_simulate() {
    let (table, twin) = (design("grating-table.toml"), design("grating.toml"));
    let sweep = |file: &str| {
        branches(
            &sailstab(&[
                "table", "--design", file, "--over", "gamma", "--from", "0.001", "--to", "1",
                "--log", "--points", "25", "--json",
            ])
            .json(),
        )
    };
    let (a, b) = (sweep(&table), sweep(&twin));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        for (p, q) in x.iter().zip(y) {
            assert_eq!(p[0], q[0]);
            let d = ((p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
            assert!(d < 5e-6, "Γ = {}: {p:?} against {q:?}", p[0]);
        }
    }
    let run = |file: &str| {
        sailstab(&[
            "simulate",
            "--design",
            file,
            "--init",
            "x=0.05",
            "--init",
            "theta=0.05",
            "--t-end",
            "1000",
            "--json",
        ])
        .json()
    };
    let (a, b) = (run(&table), run(&twin));
    assert_eq!(a["outcome"], "completed");
    assert_eq!(b["outcome"], "completed");
    for name in ["x", "theta"] {
        let (p, q) = (&a["damping_time"][name], &b["damping_time"][name]);
        let (p, q) = (p["last_crossing"].as_f64(), q["last_crossing"].as_f64());
        let (p, q) = (p.expect("a crossing"), q.expect("a crossing"));
        assert!((p - q).abs() <= 1e-5 * q, "{name}: {p} against {q}");
    }
    let (p, q) = (
        a["heat"]["W_gamma"].as_f64().unwrap(),
        b["heat"]["W_gamma"].as_f64().unwrap(),
    );
    assert!((p - q).abs() <= 1e-5 * q, "W_Γ: {p} against {q}");
}

/// Every command that takes a design takes one whose mirrors read a
/// table.
#[test]
fn every_command_takes_a_design_with_tables() {
    let dir = scratch("tables-commands");
    let p = design("grating-table.toml");
    let svg = dir.join("e.svg").to_string_lossy().into_owned();
    let runs: Vec<Vec<&str>> = vec![
        vec!["eig"],
        vec![
            "table", "--over", "k", "--from", "0.004", "--to", "0.01", "--points", "5",
        ],
        vec![
            "trace", "--over", "gamma", "--from", "0.001", "--to", "1", "--log", "--points", "30",
        ],
        vec![
            "map",
            "--x",
            "k",
            "--x-from",
            "0.004",
            "--x-to",
            "0.01",
            "--x-points",
            "3",
            "--y",
            "phi",
            "--y-from",
            "0.8",
            "--y-to",
            "0.9",
            "--y-points",
            "3",
        ],
        vec!["simulate", "--init", "theta=0.05", "--t-end", "50"],
        vec![
            "ensemble",
            "--vary",
            "gamma",
            "--values",
            "2",
            "--ic-points",
            "2",
            "--t-end",
            "20",
        ],
        vec!["plot", "eig", "--x-points", "30", "--output", &svg],
        vec!["optimize", "--vary", "gamma=0.001:1:log", "--starts", "2"],
    ];
    for r in runs {
        let mut args = r.clone();
        args.extend(["--design", &p, "--json"]);
        if r[0] == "plot" {
            args.pop();
        }
        let run = sailstab(&args);
        assert_eq!(run.status, 0, "{args:?}: {}", run.stderr);
    }
}

/// A design whose table does not cover where the sail goes: `eig`
/// refuses (exit 2, naming the table), a run that reaches the table's
/// edge ends `left_valid_region` naming it; a malformed table is refused
/// with the table's line.
#[test]
fn a_table_too_small_or_malformed_is_named() {
    let dir = scratch("tables-edges");
    std::fs::create_dir_all(dir.join("tables")).unwrap();
    std::fs::copy(design("mm-table.toml"), dir.join("mm-table.toml")).unwrap();
    let full = std::fs::read_to_string(design("tables/mm-ideal.csv")).unwrap();
    let within = |limit: f64| -> String {
        full.lines()
            .filter(|l| {
                l.split(',')
                    .next()
                    .and_then(|a| a.parse::<f64>().ok())
                    .is_none_or(|a| a.abs() < limit)
            })
            .map(|l| format!("{l}\n"))
            .collect()
    };
    let file = dir.join("mm-table.toml").to_string_lossy().into_owned();
    let table = dir.join("tables/mm-ideal.csv");
    // ±30°: the equilibrium's ±46° are outside.
    std::fs::write(&table, within(0.53)).unwrap();
    let r = sailstab(&["eig", "--design", &file]);
    assert_eq!(r.status, 2, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("table tables/mm-ideal.csv (ϑ ≥ -0.523599)"),
        "{}",
        r.stderr
    );
    // ±50°: an unstable sail (k below k_min) swings out of it.
    std::fs::write(&table, within(0.88)).unwrap();
    let r = sailstab(&[
        "simulate",
        "--design",
        &file,
        "--k",
        "0.003",
        "--init",
        "theta=0.03",
        "--t-end",
        "3000",
        "--json",
    ])
    .json();
    assert_eq!(r["outcome"], "left_valid_region", "{}", r["outcome_detail"]);
    let detail = r["outcome_detail"]["condition"].as_str().unwrap();
    assert!(detail.contains("table tables/mm-ideal.csv"), "{detail}");
    let t = r["outcome_detail"]["t"].as_f64().unwrap();
    assert!(t > 100.0 && t < 3000.0, "{t}");
    // A malformed row: the design's line, then the table's.
    std::fs::write(&table, full.replacen("\n-1.553", "\n-1.553,0", 1)).unwrap();
    let r = sailstab(&["eig", "--design", &file]);
    assert_eq!(r.status, 2, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("table 'tables/mm-ideal.csv':5: 4 fields where the header has 3"),
        "{}",
        r.stderr
    );
    std::fs::remove_file(&table).unwrap();
    let r = sailstab(&["eig", "--design", &file]);
    assert_eq!(r.status, 2, "{}", r.stderr);
    assert!(r.stderr.contains("tables/mm-ideal.csv"), "{}", r.stderr);
}

/// One point that cannot be computed does not lose a sweep (the
/// pendulum's ℓ = 0 has a singular mass matrix; a design's response table
/// ends): its row or cell says why, with NaN values, stderr counts the
/// failures, the figures leave them blank, the files read back; a sweep
/// where no point can be computed is a numerical failure (exit 1); a value
/// outside its parameter's range is still bad input (exit 2).
#[test]
fn a_point_that_cannot_be_computed_does_not_lose_the_sweep() {
    let dir = scratch("point-status");
    let p = design("pendulum.toml");
    let csv = dir.join("m.csv").to_string_lossy().into_owned();
    let map = [
        "map",
        "--design",
        &p,
        "--x",
        "ell",
        "--x-from",
        "-1",
        "--x-to",
        "1",
        "--x-points",
        "5",
        "--y",
        "phi",
        "--y-from",
        "0.9",
        "--y-to",
        "1.1",
        "--y-points",
        "2",
    ];
    let mut args = map.to_vec();
    args.extend(["--output", &csv]);
    let r = sailstab(&args);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains("2 of 10 points could not be computed"),
        "{}",
        r.stderr
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let failed: Vec<&str> = text.lines().filter(|l| l.contains("singular")).collect();
    assert_eq!(failed.len(), 2, "{text}");
    assert!(
        failed
            .iter()
            .all(|l| l.starts_with("0.0,") && l.contains(",NaN,")),
        "{text}"
    );
    let mut args = map.to_vec();
    args.push("--json");
    let j = sailstab(&args).json();
    assert_eq!(j["failed"].as_array().unwrap().len(), 2, "{j}");
    assert_eq!(j["failed"][0]["x_index"], 2);
    assert!(j["spectral_abscissa"][0][2].is_null(), "{j}");
    // A failed cell has no counts (null), not zero unstable roots.
    assert!(j["unstable_roots"][0][2].is_null(), "{j}");
    assert!(j["axis_roots"][0][2].is_null(), "{j}");
    assert!(
        failed.iter().all(|l| l.contains(",NaN,,,")),
        "the CSV's counts are empty: {text}"
    );
    let png = dir.join("m.png").to_string_lossy().into_owned();
    let r = sailstab(&["plot", "map", "--input", &csv, "--output", &png]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    // A table over ℓ through 0.
    let t = [
        "table", "--design", &p, "--over", "ell", "--from", "-0.2", "--to", "0.2", "--points", "5",
    ];
    let tcsv = dir.join("t.csv").to_string_lossy().into_owned();
    let mut args = t.to_vec();
    args.extend(["--output", &tcsv]);
    let r = sailstab(&args);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(r.stderr.contains("1 of 5 points"), "{}", r.stderr);
    let text = std::fs::read_to_string(&tcsv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert!(
        rows[0].ends_with(",spectral_abscissa,status"),
        "{}",
        rows[0]
    );
    assert!(
        rows[3].starts_with("0.0,NaN,") && rows[3].contains("singular"),
        "{text}"
    );
    assert!(
        rows[2].ends_with(','),
        "a computed row's status is empty: {}",
        rows[2]
    );
    let mut args = t.to_vec();
    args.push("--json");
    let j = sailstab(&args).json();
    assert_eq!(j["failed"][0]["index"], 2, "{j}");
    assert!(j["branches"][0]["points"][2][1].is_null(), "{j}");
    assert!(j["branches"][0]["points"][3][1].is_f64(), "{j}");
    let tjson = dir.join("t.json").to_string_lossy().into_owned();
    std::fs::write(&tjson, j.to_string()).unwrap();
    for input in [&tcsv, &tjson] {
        let png = dir.join("e.png").to_string_lossy().into_owned();
        let r = sailstab(&["plot", "eig", "--input", input, "--output", &png]);
        assert_eq!(r.status, 0, "{input}: {}", r.stderr);
    }
    let png = dir.join("e2.png").to_string_lossy().into_owned();
    let mut args = vec![
        "plot", "eig", "--design", &p, "--x", "ell", "--from", "-0.2",
    ];
    args.extend(["--to", "0.2", "--points", "5", "--output", &png]);
    let r = sailstab(&args);
    assert_eq!(r.status, 0, "{}", r.stderr);
    // No point at all: exit 1.
    let r = sailstab(&[
        "table", "--design", &p, "--over", "ell", "--from", "0", "--to", "0", "--points", "1",
    ]);
    assert_eq!(r.status, 1, "{}", r.stderr);
    assert!(
        r.stderr.contains("no point could be computed"),
        "{}",
        r.stderr
    );
    // Out of the parameter's range: bad input, as before.
    let r = sailstab(&[
        "map", "--x", "k", "--x-from", "-1", "--x-to", "1", "--y", "gamma", "--y-from", "0",
        "--y-to", "1",
    ]);
    assert_eq!(r.status, 2, "{}", r.stderr);
}

/// `mm.toml` with the left mirror's spring force `fx` lengthened by
/// `pairs` terms `+xi-xi` (a left-deep sum of 2·pairs + 1 terms, the shape
/// that once overflowed the stack in the graph's passes).
fn long_design(dir: &Path, pairs: usize) -> PathBuf {
    let text = std::fs::read_to_string(design("mm.toml")).expect("mm.toml");
    let force = "fx = \"(k*xi + gamma*vxi)*cos(theta)";
    assert!(text.contains(force));
    let long = format!("{force}{}", "+xi-xi".repeat(pairs));
    let path = dir.join(format!("long-{pairs}.toml"));
    std::fs::write(&path, text.replacen(force, &long, 1)).expect("a scratch design");
    path
}

/// A 500 KB design file (a sum of 10⁵ terms) is refused before it is read
/// as TOML, and a formula of 10⁶ terms in a smaller file could not be: the
/// file's limit names both sizes (exit 2, one line). A formula just under
/// its own limit (some 21,800 terms in one left-deep sum) works in every
/// step, its graph walked without recursion.
#[test]
fn long_files_and_formulas_are_refused_or_work() {
    let dir = scratch("long");
    let big = dir.join("big.toml");
    let text = std::fs::read_to_string(design("mm.toml")).expect("mm.toml");
    let sum = format!("fx = \"xi{}\"", "+xi".repeat(170_000));
    std::fs::write(&big, text.replacen("fx = \"", &format!("{sum}\nq = \""), 1)).unwrap();
    assert!(std::fs::metadata(&big).unwrap().len() > 500_000);
    for path in [big, long_design(&dir, 1_000_000 / 2)] {
        let r = sailstab(&["design", "check", path.to_str().unwrap()]);
        assert_eq!(r.status, 2, "{}", r.stderr);
        assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
        assert!(r.stderr.contains("at most 262144 are read"), "{}", r.stderr);
    }
    // Within the file's limit, a formula over its own.
    let over = long_design(&dir, 11_000);
    let r = sailstab(&["design", "check", over.to_str().unwrap()]);
    assert_eq!(r.status, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("at most 65536 are allowed"),
        "{}",
        r.stderr
    );
    // Just under: parsed, compiled, checked, linearised and integrated.
    let under = long_design(&dir, 10_900);
    let r = sailstab(&["design", "check", under.to_str().unwrap()]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stdout.contains("stability: asymptotically_stable"),
        "{}",
        r.stdout
    );
    let r = sailstab(&[
        "simulate",
        "--design",
        under.to_str().unwrap(),
        "--init",
        "x=0.1",
        "--t-end",
        "20",
    ]);
    assert_eq!(r.status, 0, "{}", r.stderr);
}

/// The route a design runs is named, in `design check` (text and JSON)
/// and in `simulate --timing`; with `SAILSTAB_PERF_MAP=1` the process
/// names each body of machine code in perf's map, `/tmp/perf-PID.map`
/// (start, size, name), and without it writes none.
#[test]
fn the_route_is_named_and_the_perf_map_written_on_request() {
    let mm = design("mm.toml");
    let r = sailstab(&["design", "check", &mm]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let route = if cfg!(target_arch = "x86_64") {
        "compiled, as x86-64 machine code (6 programs)"
    } else {
        "compiled, by the interpreter for 6 of 6 programs"
    };
    assert!(
        r.stdout.contains(&format!("\nroute: {route}")),
        "{}",
        r.stdout
    );
    let r = sailstab(&["design", "check", &mm, "--format", "json"]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let json = r.json();
    assert!(
        json["route"].as_str().unwrap_or("?").starts_with(route),
        "{json}"
    );
    let args = [
        "simulate", "--design", &mm, "--init", "x=0.1", "--t-end", "5", "--timing",
    ];
    let r = sailstab(&args);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains("sailstab: design route: compiled"),
        "{}",
        r.stderr
    );
    if !cfg!(target_arch = "x86_64") {
        return;
    }
    for on in ["1", "0"] {
        let child = std::process::Command::new(env!("CARGO_BIN_EXE_sailstab"))
            .args(&args[..7])
            .env("SAILSTAB_PERF_MAP", on)
            .stdout(std::process::Stdio::null())
            .spawn()
            .expect("the sailstab binary runs");
        let map = PathBuf::from(format!("/tmp/perf-{}.map", child.id()));
        let out = child.wait_with_output().unwrap();
        assert!(out.status.success());
        let text = std::fs::read_to_string(&map).unwrap_or_default();
        let _ = std::fs::remove_file(&map);
        if on == "0" {
            assert_eq!(text, "", "a map written with SAILSTAB_PERF_MAP=0");
            continue;
        }
        let bodies: Vec<&str> = text.lines().collect();
        assert!(bodies.len() >= 6, "{text}");
        for line in bodies {
            let f: Vec<&str> = line.split(' ').collect();
            assert_eq!(f.len(), 3, "{line}");
            assert!(u64::from_str_radix(f[0], 16).is_ok_and(|a| a > 0), "{line}");
            assert!(u64::from_str_radix(f[1], 16).is_ok_and(|n| n > 0), "{line}");
            assert!(f[2].starts_with("sailstab-design-body-"), "{line}");
        }
    }
}
