//! Every kind of figure drawn live equals the figure drawn from the file
//! its command wrote (JSON and CSV), compared as figure structs: the file
//! carries what the figure needs, and both paths read the same document
//! type.

use crate::util::{file_in, run_ok, sailstab, scratch_dir};
use clap::Parser;
use sailstab_cli::args::{Cli, Command};
use sailstab_cli::plot::{figure, Drawn};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    scratch_dir("fig", name)
}

fn p(dir: &Path, name: &str) -> String {
    file_in(dir, name)
}

fn run(args: &[&str]) {
    run_ok(args)
}

/// The figure `plot KIND ARGS` draws (the output name is not written).
/// A map's figure without its stability boundary, which only the live
/// route refines (a file's is interpolated between its grid points).
fn without_contour(d: Drawn) -> Drawn {
    match d {
        Drawn::Map(mut m) => {
            m.contour.clear();
            Drawn::Map(m)
        }
        other => other,
    }
}

/// A time figure's samples alone: the live route also draws each curve
/// from the run's ranges between samples, which a file does not hold. The
/// live figure must have them.
fn without_bins(d: Drawn) -> Drawn {
    match d {
        Drawn::Panels(mut f) => {
            for c in f.panels.iter_mut().flat_map(|p| p.curves.iter_mut()) {
                c.bins = None;
            }
            Drawn::Panels(f)
        }
        other => other,
    }
}

fn live_bins(d: &Drawn) -> bool {
    match d {
        Drawn::Panels(f) => f
            .panels
            .iter()
            .flat_map(|p| &p.curves)
            .all(|c| c.bins.is_some()),
        _ => false,
    }
}

fn drawn(kind: &str, args: &[&str]) -> Drawn {
    let mut all = vec!["sailstab", "plot", kind];
    all.extend_from_slice(args);
    all.extend(["--output", "unused.svg"]);
    let cli = Cli::try_parse_from(&all).unwrap_or_else(|e| panic!("{all:?}: {e}"));
    let Command::Plot(c) = cli.command else {
        panic!("not a plot")
    };
    figure(&c).unwrap_or_else(|e| panic!("{all:?}: {e}")).0
}

/// `cmd ARGS --output FILE` (with `--json` for a .json name).
fn write(cmd: &[&str], args: &[&str], file: &str) {
    let mut a = cmd.to_vec();
    a.extend_from_slice(args);
    if file.ends_with(".json") {
        a.push("--json");
    }
    a.extend(["--output", file]);
    run(&a);
}

const SWEEP: &[&str] = &[
    "--preset",
    "fig3a",
    "--k-ratio",
    "4.6869",
    "--x",
    "gamma",
    "--x-from",
    "1e-3",
    "--x-to",
    "1",
    "--x-points",
    "80",
    "--x-log",
];

#[test]
fn eig_from_a_table_file_is_the_live_figure() {
    let dir = scratch("eig");
    let mut live = drawn("eig", SWEEP);
    let (t_json, t_csv) = (p(&dir, "t.json"), p(&dir, "t.csv"));
    write(&["table"], SWEEP, &t_json);
    write(&["table"], SWEEP, &t_csv);
    // The marks are the events of `trace` along the same sweep.
    let trace = sailstab(&[&["trace"], SWEEP, &["--json"]].concat()).json();
    let Drawn::Eig(f) = &mut live else {
        panic!("not Fig. 3")
    };
    let marks: Vec<(f64, String)> = f.columns[0]
        .events
        .iter()
        .map(|e| (e.x, e.kind.clone()))
        .collect();
    let events: Vec<(f64, String)> = trace["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["value"].as_f64().unwrap(),
                e["kind"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert!(!marks.is_empty());
    assert_eq!(marks, events);
    // A table holds no events: the rest of the figure is the same.
    f.columns[0].events.clear();
    let title = f.columns[0].title.clone();
    assert_eq!(drawn("eig", &["--input", &t_json]), live);
    // The CSV form says neither the spacing (given by --x-log) nor the sail
    // (the column is titled by the file's name).
    let Drawn::Eig(mut from_csv) = drawn("eig", &["--input", &t_csv, "--x-log"]) else {
        panic!("not Fig. 3")
    };
    assert_eq!(from_csv.columns[0].title, "t");
    from_csv.columns[0].title = title;
    assert_eq!(Drawn::Eig(from_csv), live);
}

#[test]
fn fig3_s_three_columns_from_three_files() {
    let dir = scratch("fig3");
    let base = [
        "--preset",
        "fig3a",
        "--x",
        "gamma",
        "--x-from",
        "1e-4",
        "--x-to",
        "1",
        "--x-points",
        "60",
        "--x-log",
    ];
    let Drawn::Eig(mut live) = drawn("eig", &base) else {
        panic!("not Fig. 3")
    };
    assert_eq!(live.columns.len(), 3);
    let mut inputs = Vec::new();
    for r in ["1.1", "4.6869", "33.717"] {
        let f = p(&dir, &format!("k{r}.json"));
        write(&["table"], &[&base[..], &["--k-ratio", r]].concat(), &f);
        inputs.extend(["--input".to_string(), f]);
    }
    let args: Vec<&str> = inputs.iter().map(String::as_str).collect();
    for c in &mut live.columns {
        c.events.clear();
    }
    assert_eq!(
        live.columns
            .iter()
            .map(|c| c.title.as_str())
            .collect::<Vec<_>>(),
        ["k/k_min = 1.1", "k/k_min = 4.6869", "k/k_min = 33.717"]
    );
    assert_eq!(drawn("eig", &args), Drawn::Eig(live));
}

const MAP: &[&str] = &[
    "--x",
    "phi-ratio",
    "--x-from",
    "0.9",
    "--x-to",
    "1.3",
    "--x-points",
    "9",
    "--y",
    "k-ratio",
    "--y-from",
    "0.5",
    "--y-to",
    "5",
    "--y-points",
    "7",
    "--y-log",
];

#[test]
fn a_map_from_its_file_is_the_live_map() {
    let dir = scratch("map");
    let live = drawn("map", MAP);
    let Drawn::Map(m) = &live else {
        panic!("not a map")
    };
    // The ratio axes' boundaries, from the minima the document carries.
    assert_eq!(m.boundaries.len(), 2, "{:?}", m.boundaries);
    let (json, csv) = (p(&dir, "m.json"), p(&dir, "m.csv"));
    write(&["map"], MAP, &json);
    write(&["map"], MAP, &csv);
    // The stability boundary: live, each crossing of k = k_min bisected on
    // its cell edge (to 1e-4 of the edge, on the log axis 0.7 … 1.08); from
    // the file the same segments, interpolated (log-linearly) between
    // the grid values.
    let from_file = drawn("map", &["--input", &json]);
    let (Drawn::Map(a), Drawn::Map(b)) = (&live, &from_file) else {
        panic!("not maps")
    };
    assert_eq!(a.contour.len(), b.contour.len());
    let on_k_min = |c: &Vec<[(f64, f64); 2]>| {
        c.iter()
            .flatten()
            .filter(|p| p.0 > 1.01)
            .map(|p| (p.1 - 1.0).abs())
            .fold(0.0, f64::max)
    };
    assert!(on_k_min(&a.contour) < 1e-4 * 0.4, "{:?}", a.contour);
    assert!(on_k_min(&b.contour) > 1e-3, "{:?}", b.contour);
    let live = without_contour(live);
    assert_eq!(without_contour(from_file), live);
    assert_eq!(
        without_contour(drawn("map", &["--input", &csv, "--y-log"])),
        live
    );
    let other = [
        "--model",
        "simple",
        "--x",
        "phi",
        "--x-from",
        "0.7",
        "--x-to",
        "1.2",
        "--x-points",
        "6",
        "--y",
        "delta0",
        "--y-from",
        "0",
        "--y-to",
        "0.3",
        "--y-points",
        "4",
    ];
    write(&["map"], &other, &json);
    assert_eq!(drawn("map", &["--input", &json]), drawn("map", &other));
}

const SIM: &[&str] = &[
    "--preset",
    "fig4",
    "--init",
    "x=0.5",
    "--init",
    "theta=0.35",
    "--t-end",
    "60",
    "--samples",
    "301",
];

#[test]
fn time_and_heat_from_the_series_file_are_the_live_figures() {
    let dir = scratch("time");
    for name in ["s.csv", "s.json"] {
        let f = p(&dir, name);
        write(&["simulate"], SIM, &f);
        for kind in ["time", "heat"] {
            let live = drawn(kind, SIM);
            assert!(live_bins(&live), "{kind}: the live curves have their bins");
            assert_eq!(
                drawn(kind, &["--input", &f]),
                without_bins(live),
                "{kind} {name}"
            );
        }
    }
    let pendulum = [
        "--design",
        "data/designs/pendulum.toml",
        "--init",
        "x=0.1",
        "--t-end",
        "40",
        "--samples",
        "101",
    ];
    let f = p(&dir, "pendulum.csv");
    write(&["simulate"], &pendulum, &f);
    assert_eq!(
        drawn("time", &["--input", &f]),
        without_bins(drawn("time", &pendulum))
    );
}

const ENS: &[&str] = &[
    "--vary",
    "gamma,k_ratio",
    "--values",
    "2",
    "--ic-points",
    "2",
    "--t-end",
    "600",
];

#[test]
fn an_ensemble_from_its_file_is_the_live_figure() {
    let dir = scratch("ens");
    let f = p(&dir, "e.json");
    write(&["ensemble"], ENS, &f);
    assert_eq!(drawn("ensemble", &["--input", &f]), drawn("ensemble", ENS));
    // A design's ensemble in SI units: the file names the design, whose
    // units the figure takes (the design's own quantities among the rows).
    let design = [
        "--design",
        "data/designs/pendulum.toml",
        "--vary",
        "gamma",
        "--values",
        "2",
        "--ic",
        "x",
        "--ic-points",
        "3",
        "--t-end",
        "200",
    ];
    let f = p(&dir, "pendulum.json");
    write(&["ensemble"], &design, &f);
    let rows = [
        "--scale",
        "none",
        "--dimensional",
        "--rows",
        "dt_x,dt_beta,peak_beta",
    ];
    let from_file = drawn("ensemble", &[&["--input", &f][..], &rows].concat());
    let live = drawn("ensemble", &[&design[..], &rows].concat());
    assert_eq!(from_file, live);
    let Drawn::Boxes(b) = live else {
        panic!("not boxes")
    };
    assert!(b.rows[0].ends_with("(s)"), "{:?}", b.rows);
}

/// Figs. 6–7's axes: each box at its parameter's value (Γ on a log axis,
/// spaced so in the settings), each scaled row named by its divisor to 3
/// figures, and a base point with nothing to scale by drawn unscaled with
/// a warning instead of failing after the run.
#[test]
fn ensemble_columns_carry_the_parameter_values_and_rows_their_divisors() {
    let dir = scratch("ens-axes");
    let f = p(&dir, "e.json");
    write(&["ensemble"], ENS, &f);
    let Drawn::Boxes(b) = drawn("ensemble", &["--input", &f]) else {
        panic!("not boxes")
    };
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
    let groups = doc["groups"].as_array().unwrap();
    for (c, name) in ["gamma", "k_ratio"].iter().enumerate() {
        let values: Vec<f64> = groups
            .iter()
            .filter(|g| g["vary"] == *name)
            .map(|g| g["value"].as_f64().unwrap())
            .collect();
        let drawn: Vec<f64> = b.cells[0][c].iter().map(|s| s.x).collect();
        assert_eq!(drawn, values, "{name}");
        assert_eq!(b.columns[c].log, *name == "gamma", "{name}");
    }
    assert_eq!(b.columns[1].symbol, "k/k_min");
    // The divisor: the base point's median dt_x, to 3 figures.
    let base = groups
        .iter()
        .find(|g| g["params"] == doc["settings"]["base"])
        .unwrap();
    let m = base["stats"]["dt_x"]["p50"].as_f64().unwrap();
    let m3 = format!("{:.0}", m);
    assert!(m > 100.0 && m < 1000.0, "{m}");
    assert_eq!(b.rows[0], format!("Δt_x / {m3}"));
    assert!(
        b.rows.iter().any(|r| r.starts_with("r_H(T) / ")),
        "{:?}",
        b.rows
    );
    // A base point whose every trajectory is flagged: no median to scale
    // by. Drawn unscaled, with a warning naming --scale none.
    let mut broken = doc.clone();
    for g in broken["groups"].as_array_mut().unwrap() {
        if g["params"] == doc["settings"]["base"] {
            g["stats"]["dt_x"]["p50"] = serde_json::Value::Null;
        }
    }
    let bf = p(&dir, "broken.json");
    std::fs::write(&bf, broken.to_string()).unwrap();
    let png = p(&dir, "broken.png");
    let r = crate::util::sailstab(&["plot", "ensemble", "--input", &bf, "--output", &png]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(r.stderr.contains("--scale none"), "{}", r.stderr);
    assert!(Path::new(&png).exists());
}

/// `plot ensemble`'s own options are checked before the run: the paper's
/// 84,035 trajectories would take minutes, the refusal is immediate.
#[test]
fn plot_ensemble_refuses_bad_rows_before_the_run() {
    let dir = scratch("ens-before");
    let png = p(&dir, "e.png");
    for (args, says) in [
        (vec!["--rows", "dt_x,nope"], "'nope' is not a quantity"),
        (vec!["--dimensional"], "--dimensional needs --scale none"),
    ] {
        let all = [&["plot", "ensemble"][..], &args, &["--output", &png]].concat();
        let r = crate::util::sailstab(&all);
        r.assert_refused(2, &all);
        assert!(r.stderr.contains(says), "{all:?}: {}", r.stderr);
    }
}

#[test]
fn an_optimum_is_marked_where_optimize_put_it_live_and_from_a_file() {
    let dir = scratch("mark");
    let opt = p(&dir, "o.json");
    run(&[
        "optimize",
        "--preset",
        "fig3a",
        "--vary",
        "phi_ratio=0.95:1.25",
        "--vary",
        "k_ratio=1.5:4:log",
        "--starts",
        "4",
        "--json",
        "--output",
        &opt,
    ]);
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&opt).unwrap()).unwrap();
    let want = (
        doc["optimum"]["params"]["phi_ratio"].as_f64().unwrap(),
        doc["optimum"]["params"]["k_ratio"].as_f64().unwrap(),
    );
    let marked: Vec<&str> = MAP
        .iter()
        .copied()
        .chain(["--mark", opt.as_str()])
        .collect();
    let live = drawn("map", &marked);
    let Drawn::Map(m) = &live else {
        panic!("not a map")
    };
    assert_eq!(m.marks.len(), 1);
    assert_eq!((m.marks[0].x, m.marks[0].y), want);
    assert!(
        m.marks[0].label.starts_with("fastest decay"),
        "{}",
        m.marks[0].label
    );
    let json = p(&dir, "m.json");
    write(&["map"], MAP, &json);
    assert_eq!(
        without_contour(drawn("map", &["--input", &json, "--mark", &opt])),
        without_contour(live)
    );
    // A map in other axes, or a point outside it, is refused.
    for (extra, says) in [
        (vec!["--mark-at", "2,0.7"], "outside the map"),
        (
            vec!["--mark", json.as_str()],
            "not an optimize --json output",
        ),
    ] {
        let mut args = vec!["plot", "map", "--input", json.as_str()];
        args.extend(extra);
        args.extend(["--output", "unused.png"]);
        let r = sailstab(&args);
        r.assert_refused(2, &args);
        assert!(r.stderr.contains(says), "{}", r.stderr);
    }
    let simple = p(&dir, "s.json");
    run(&[
        "optimize",
        "--model",
        "simple",
        "--vary",
        "phi=0.8:1.2",
        "--starts",
        "2",
        "--json",
        "--output",
        &simple,
    ]);
    let args = [
        "plot",
        "map",
        "--input",
        &json,
        "--mark",
        &simple,
        "--output",
        "unused.png",
    ];
    let r = sailstab(&args);
    r.assert_refused(2, &args);
    assert!(r.stderr.contains("has no value of"), "{}", r.stderr);
}

#[test]
fn a_live_time_figure_draws_the_run_between_its_samples() {
    // 200 samples over 1000 time units alias the oscillations (periods of
    // 4–10): the sampled |ẋ| peak falls short of the run's, which the
    // summary locates on the dense output. The live figure's bins hold the
    // run's own peak, and nothing beyond it.
    let args = [
        "--preset",
        "fig4",
        "--init",
        "x=0.5",
        "--init",
        "theta=0.35",
        "--init",
        "vx=0.15",
        "--init",
        "vtheta=0.15",
        "--samples",
        "200",
    ];
    let Drawn::Panels(f) = drawn("time", &args) else {
        panic!("not a time figure")
    };
    let mut sim = vec!["simulate", "--json"];
    sim.extend_from_slice(&args);
    let doc = sailstab(&sim).json();
    let peak = doc["peaks"]["vx"]["value"].as_f64().unwrap();
    let curve = f
        .panels
        .iter()
        .flat_map(|p| &p.curves)
        .find(|c| c.label == "vx")
        .unwrap();
    let bins = curve.bins.as_ref().unwrap();
    let drawn_peak = bins
        .lo
        .iter()
        .chain(&bins.hi)
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    let sampled_peak = curve.y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(
        (drawn_peak - peak).abs() <= 1e-9 * peak,
        "bins {drawn_peak}, the run's peak {peak}"
    );
    assert!(
        sampled_peak < 0.99 * peak,
        "the samples alias ({sampled_peak} against {peak}), so the check bites"
    );
}

/// A data file with fewer than 10 samples per period of the fastest mode
/// (2π/max|Im λ| from `eig`) says so on stderr; the default does not.
#[test]
fn a_data_file_that_aliases_its_fastest_mode_says_so() {
    let dir = scratch("alias");
    let csv = p(&dir, "s.csv");
    let eig = crate::util::sailstab(&["eig", "--preset", "fig4", "--json"]);
    assert_eq!(eig.status, 0, "{}", eig.stderr);
    let v: serde_json::Value = serde_json::from_str(&eig.stdout).unwrap();
    let omega = v["eigenvalues"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["im"].as_f64().unwrap().abs())
        .fold(0.0, f64::max);
    let period = std::f64::consts::TAU / omega;
    let base = [
        "simulate", "--preset", "fig4", "--init", "x=0.5", "--t-end", "100",
    ];
    let few = [&base[..], &["--samples", "200", "--output", &csv, "--json"]].concat();
    let r = crate::util::sailstab(&few);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let per = period / (100.0 / 199.0);
    assert!(per < 10.0, "{per}");
    assert!(r.stderr.contains("samples per period"), "{}", r.stderr);
    let need = (10.0 * 100.0 / period).ceil() as u64 + 1;
    assert!(
        r.stderr.contains(&format!("--samples {need}")),
        "{}",
        r.stderr
    );
    let doc: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let got = doc["sampling"]["per_period"].as_f64().unwrap();
    assert!((got - per).abs() < 1e-9 * per, "{got} {per}");
    let enough = [&base[..], &["--output", &csv]].concat();
    let r = crate::util::sailstab(&enough);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(!r.stderr.contains("samples per period"), "{}", r.stderr);
}

/// `plot eig` takes `table`'s sweep aliases (--over/--from/--to/--points/
/// --log) and draws what the --x flags draw.
#[test]
fn plot_eig_takes_the_sweep_aliases_of_table() {
    let aliases = [
        "--preset", "fig3a", "--over", "gamma", "--from", "1e-3", "--to", "1", "--points", "40",
        "--log",
    ];
    let x = [
        "--preset",
        "fig3a",
        "--x",
        "gamma",
        "--x-from",
        "1e-3",
        "--x-to",
        "1",
        "--x-points",
        "40",
        "--x-log",
    ];
    assert_eq!(drawn("eig", &aliases), drawn("eig", &x));
}

/// `plot time` with no offset draws the equilibrium's motion and says how
/// the paper's Fig. 4 starts; with one it says nothing.
#[test]
fn plot_time_without_an_offset_says_how_fig4_starts() {
    let dir = scratch("no-offset");
    let png = p(&dir, "t.png");
    let r = crate::util::sailstab(&["plot", "time", "--t-end", "10", "--output", &png]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains("--init x=0.5 --init theta=0.35"),
        "{}",
        r.stderr
    );
    let r = crate::util::sailstab(&[
        "plot", "time", "--init", "x=0.1", "--t-end", "10", "--output", &png,
    ]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(!r.stderr.contains("no --init offset"), "{}", r.stderr);
}

/// A live map with points that cannot be computed (the pendulum at ℓ = 0:
/// a singular mass matrix) says how many on stderr, draws them grey and
/// names grey in its legend.
#[test]
fn a_map_names_its_cells_that_could_not_be_computed() {
    let dir = scratch("missing");
    let svg = p(&dir, "m.svg");
    let args = [
        "plot",
        "map",
        "--design",
        "data/designs/pendulum.toml",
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
        "0.6",
        "--y-to",
        "1.2",
        "--y-points",
        "3",
        "--output",
        &svg,
    ];
    let r = crate::util::sailstab(&args);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("3 of 15 points could not be computed (their cells grey)"),
        "{}",
        r.stderr
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("not computed"), "no legend entry");
    let Drawn::Map(m) = drawn("map", &args[2..args.len() - 2]) else {
        panic!("not a map")
    };
    let nan: usize = m.values.iter().flatten().filter(|v| v.is_nan()).count();
    assert_eq!(nan, 3);
}
