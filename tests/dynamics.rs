//! `simulate`, `ensemble` and `merge`: the paper's Sec. IV–V numbers against
//! an independent SciPy integration and the printed digits, the time series
//! file, and ensembles that give the same bytes sharded, merged, killed and
//! resumed.

use crate::util::{sailstab, sailstab_env};
use sailstab_testkit::rel_diff;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sailstab-dyn-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn read_json(path: &str) -> serde_json::Value {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// The printed value called `name` and half a unit of its last digit.
fn paper(name: &str) -> (f64, f64) {
    let doc = read_json("data/paper_values.json");
    let v = doc["values"]
        .as_array()
        .unwrap()
        .iter()
        .find(|v| v["name"] == name)
        .unwrap_or_else(|| panic!("{name} not in data/paper_values.json"));
    (
        v["value"].as_f64().unwrap(),
        v["half_width"].as_f64().unwrap(),
    )
}

const SEC4: &[&str] = &[
    "simulate",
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
];

/// The Sec. VI sail from offsets x = θ = ẋ = θ̇ = −0.15 against SciPy's
/// solve_ivp(DOP853) (data/sec6_offsets_scipy_reference.json, written by
/// benches/scipy_simulate.py from a scan of its dense output at Δt = 1e-3):
/// every peak and last crossing. Here |ẋ| rises above peak/e once more
/// between two samples of the summary's grid (a local maximum at
/// t ≈ 355.42 exceeds the threshold by 0.027 %), so the last crossing is
/// 350.05 after the peak; a scan of grid values alone gives 345.17.
#[test]
fn the_last_crossing_misses_no_excursion_between_samples() {
    let s = sailstab(&[
        "simulate",
        "--init",
        "x=-0.15",
        "--init",
        "theta=-0.15",
        "--init",
        "vx=-0.15",
        "--init",
        "vtheta=-0.15",
        "--t-end",
        "1000",
        "--json",
    ])
    .json();
    assert_eq!(s["outcome"], "completed");
    let reference = read_json("data/sec6_offsets_scipy_reference.json");
    for (name, r) in reference["quantities"].as_object().unwrap() {
        let (peak, dt) = (&s["peaks"][name], &s["damping_time"][name]);
        let t_peak = peak["t"].as_f64().unwrap();
        assert!(
            (t_peak - r["peak_t"].as_f64().unwrap()).abs() < 1e-6,
            "{name}"
        );
        let ours = dt["last_crossing"].as_f64().unwrap();
        let theirs = r["last_crossing"].as_f64().unwrap();
        assert!(
            (ours - theirs).abs() < 1e-6,
            "{name}: {ours} against {theirs}"
        );
    }
    let vx = s["damping_time"]["vx"]["last_crossing"].as_f64().unwrap();
    assert!((vx - 350.05).abs() < 0.01, "{vx}");
}

/// The Sec. IV case against SciPy's solve_ivp(DOP853) on an independent
/// transcription of the equations (data/sec4_scipy_reference.json, written
/// by benches/scipy_simulate.py): every peak and last-crossing damping time
/// and the energies; and against the paper's printed digits where those
/// agree (the rest are in docs/errata.md, E7).
#[test]
fn the_sec4_case_agrees_with_scipy_and_the_printed_numbers() {
    let mut args = SEC4.to_vec();
    args.push("--json");
    let s = sailstab(&args).json();
    assert_eq!(s["outcome"], "completed");
    let reference = read_json("data/sec4_scipy_reference.json");
    for (name, r) in reference["quantities"].as_object().unwrap() {
        let peak = &s["peaks"][name];
        let dt = &s["damping_time"][name];
        assert!(
            (peak["t"].as_f64().unwrap() - r["peak_t"].as_f64().unwrap()).abs() < 1e-6,
            "{name}: peak at {} against SciPy's {}",
            peak["t"],
            r["peak_t"]
        );
        assert!(
            rel_diff(
                peak["value"].as_f64().unwrap(),
                r["peak"].as_f64().unwrap(),
                0.0
            ) < 1e-8
        );
        let ours = dt["last_crossing"].as_f64().unwrap();
        let theirs = r["last_crossing"].as_f64().unwrap();
        assert!(
            (ours - theirs).abs() < 1e-6,
            "{name}: {ours} against {theirs}"
        );
        assert!(dt["flag"].is_null(), "{name}: {}", dt["flag"]);
    }
    let w = s["heat"]["W_gamma"].as_f64().unwrap();
    let e = s["heat"]["E_L"].as_f64().unwrap();
    assert!(rel_diff(w, reference["W_gamma"].as_f64().unwrap(), 0.0) < 1e-8);
    assert!(rel_diff(e, reference["E_L"].as_f64().unwrap(), 0.0) < 1e-8);
    let within = |name: &str, ours: f64| {
        let (v, hw) = paper(name);
        assert!((ours - v).abs() <= hw, "{name}: {ours} against printed {v}");
    };
    within("sec5.total_heat", w);
    within("sec5.laser_to_heat_ratio", e / w);
    within(
        "sec5.peak_absorption_equivalent",
        s["heat"]["r_H_max"].as_f64().unwrap(),
    );
    within(
        "sec4.t_max_theta",
        s["peaks"]["theta"]["t"].as_f64().unwrap(),
    );
    within("sec4.t_max_vx", s["peaks"]["vx"]["t"].as_f64().unwrap());
    within(
        "sec4.t_max_vtheta",
        s["peaks"]["vtheta"]["t"].as_f64().unwrap(),
    );
    within(
        "sec4.damping_time_theta",
        s["damping_time"]["theta"]["last_crossing"]
            .as_f64()
            .unwrap(),
    );
    within(
        "sec4.damping_time_x",
        s["damping_time"]["x"]["envelope_crossing"]
            .as_f64()
            .unwrap(),
    );
    within(
        "sec4.damping_time_vx",
        s["damping_time"]["vx"]["envelope_crossing"]
            .as_f64()
            .unwrap(),
    );
}

/// The time series file: its header, the start at the equilibrium plus the
/// offsets, evenly spaced samples, and y's constant acceleration
/// 2(1 + δ₀)cos³φ (Sec. IV: y ≈ (1 + δ₀)cos³φ t²) once the lateral motion
/// has decayed.
#[test]
fn the_time_series_starts_at_the_offsets_and_accelerates_as_printed() {
    let dir = scratch("series");
    let csv = dir.join("fig4.csv");
    let mut args = SEC4.to_vec();
    args.extend([
        "--samples",
        "1001",
        "--json",
        "--output",
        csv.to_str().unwrap(),
    ]);
    let s = sailstab(&args).json();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t,x,y,theta,xi,vx,vy,vtheta,vxi,W_gamma,E_L,r_H")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 1001);
    assert_eq!(
        &rows[0][..9],
        &[0.0, 0.5, 0.0, 0.35, 0.0, 0.15, 0.0, 0.15, 0.0]
    );
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r[0], k as f64);
    }
    let (d0, phi) = (
        s["params"]["delta0"].as_f64().unwrap(),
        s["params"]["phi"].as_f64().unwrap(),
    );
    let printed = 2.0 * (1.0 + d0) * phi.cos().powi(3);
    let late = (rows[1000][6] - rows[500][6]) / 500.0;
    assert!(
        rel_diff(late, printed, 0.0) < 1e-4,
        "{late} against {printed}"
    );
    let half = s["acceleration_y"]["half_equilibrium_acceleration"]
        .as_f64()
        .unwrap();
    assert!(rel_diff(2.0 * half, printed, 0.0) < 1e-12);
    // The summary's late ÿ is the samples' (v_y(T) − v_y(T/2))/(T/2), and
    // the text prints it beside the equilibrium's.
    let a = &s["acceleration_y"];
    assert!(rel_diff(a["late"].as_f64().unwrap(), late, 0.0) < 1e-12);
    assert!(rel_diff(a["equilibrium"].as_f64().unwrap(), printed, 0.0) < 1e-12);
    let mut text_args: Vec<&str> = SEC4.to_vec();
    text_args.extend(["--samples", "1001"]);
    let text = sailstab(&text_args);
    assert!(
        text.stdout.contains(&format!(
            "late d2y/dt2 {late:.6} (v_y over the run's second half)"
        )),
        "{}",
        text.stdout
    );
    // The last row is the summary's final state; r_H = W_Γ / E_L.
    let last = &rows[1000];
    assert!(rel_diff(last[11], last[9] / last[10], 0.0) < 1e-15);
    assert_eq!(last[9], s["heat"]["W_gamma"].as_f64().unwrap());
}

/// A spin hard enough to turn a mirror away from the beam: the run stops
/// there, the outcome says so (status 0, one line on stderr), never a
/// silent number.
#[test]
fn leaving_the_valid_region_is_reported() {
    let r = sailstab(&["simulate", "--init", "vtheta=3", "--t-end", "100", "--json"]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(
        r.stderr.contains("left the model's valid region"),
        "{}",
        r.stderr
    );
    let s: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(s["outcome"], "left_valid_region");
    let t = s["outcome_detail"]["t"].as_f64().unwrap();
    assert!(t > 0.0 && t < 1.0);
    assert!(s["outcome_detail"]["condition"]
        .as_str()
        .unwrap()
        .contains("eq:angle_restriction_mm"));
    for q in ["x", "theta", "vx", "vtheta"] {
        assert_eq!(s["damping_time"][q]["flag"], "run_ended_early");
    }
}

/// Any model runs through the same command: the MA sail and the simple
/// sail (which dissipates nothing).
#[test]
fn every_model_simulates() {
    let ma = sailstab(&[
        "simulate",
        "--model",
        "ma",
        "--init",
        "alpha=0.01",
        "--t-end",
        "50",
        "--json",
    ])
    .json();
    assert_eq!(ma["outcome"], "completed");
    assert!(ma["heat"].is_null(), "MA defines no heat yet");
    assert!(ma["peaks"]["alpha"]["value"].as_f64().unwrap() > 0.0);
    let simple = sailstab(&[
        "simulate", "--model", "simple", "--init", "x=0.01", "--t-end", "50", "--json",
    ])
    .json();
    assert_eq!(simple["outcome"], "completed");
    assert_eq!(simple["heat"]["W_gamma"].as_f64().unwrap(), 0.0);
}

const SMALL: &[&str] = &[
    "ensemble",
    "--vary",
    "gamma,k_ratio",
    "--values",
    "2",
    "--ic-points",
    "3",
    "--t-end",
    "200",
];

fn small(extra: &[&str]) -> Vec<String> {
    SMALL.iter().chain(extra).map(|s| s.to_string()).collect()
}

fn run(args: &[String]) -> crate::util::Run {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    sailstab(&a)
}

/// Three shards, merged in any order, give the unsharded result byte for
/// byte; a missing or repeated shard is refused.
#[test]
fn shards_merge_into_the_unsharded_result() {
    let dir = scratch("shards");
    let whole = run(&small(&["--json"]));
    assert_eq!(whole.status, 0, "{}", whole.stderr);
    let doc: serde_json::Value = serde_json::from_str(&whole.stdout).unwrap();
    assert_eq!(doc["groups"].as_array().unwrap().len(), 4);
    assert_eq!(doc["settings"]["trajectories"], 324);
    let mut shards = Vec::new();
    for i in 1..=3 {
        let p = dir
            .join(format!("s{i}.jsonl"))
            .to_str()
            .unwrap()
            .to_string();
        let r = run(&small(&["--shard", &format!("{i}/3"), "--output", &p]));
        assert_eq!(r.status, 0, "{}", r.stderr);
        shards.push(p);
    }
    let merged = sailstab(&["merge", &shards[2], &shards[0], &shards[1], "--json"]);
    assert_eq!(merged.status, 0, "{}", merged.stderr);
    assert_eq!(merged.stdout, whole.stdout);
    sailstab(&["merge", &shards[0], &shards[1]]).assert_refused(2, &["merge", "two of three"]);
    sailstab(&["merge", &shards[0], &shards[0], &shards[1], &shards[2]])
        .assert_refused(2, &["merge", "a duplicate"]);
    let other = dir.join("other.jsonl").to_str().unwrap().to_string();
    let mut a = small(&["--shard", "3/3", "--output", &other]);
    a[8] = "150".into(); // another horizon
    assert_eq!(run(&a).status, 0);
    let r = sailstab(&["merge", &shards[0], &shards[1], &other]);
    r.assert_refused(2, &["merge", "other settings"]);
    assert!(r.stderr.contains("other settings"), "{}", r.stderr);
}

/// Killed (SIGKILL) at several moments and resumed, the ensemble gives the
/// uninterrupted result byte for byte, and the journal ends up with every
/// trajectory exactly once.
#[test]
fn a_killed_ensemble_resumes_with_nothing_lost() {
    let dir = scratch("resume");
    let whole = run(&small(&["--json"]));
    assert_eq!(whole.status, 0);
    for (k, delay_ms) in [5u64, 40, 120].into_iter().enumerate() {
        let journal = dir.join(format!("j{k}.jsonl"));
        let j = journal.to_str().unwrap().to_string();
        let mut child = Command::new(env!("CARGO_BIN_EXE_sailstab"))
            .args(small(&["--json", "--trajectories", &j]))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
        let before = std::fs::read_to_string(&journal).unwrap_or_default();
        let resumed = run(&small(&["--json", "--trajectories", &j, "--resume"]));
        assert_eq!(resumed.status, 0, "{}", resumed.stderr);
        assert_eq!(resumed.stdout, whole.stdout, "killed after {delay_ms} ms");
        let after = std::fs::read_to_string(&journal).unwrap();
        assert_eq!(
            after.lines().count(),
            1 + 324,
            "header and one line per trajectory"
        );
        let mut jobs: Vec<u64> = after
            .lines()
            .skip(1)
            .map(|l| {
                serde_json::from_str::<serde_json::Value>(l).unwrap()["job"]
                    .as_u64()
                    .unwrap()
            })
            .collect();
        jobs.sort_unstable();
        assert_eq!(jobs, (0..324).collect::<Vec<u64>>());
        assert!(after.starts_with(before.lines().next().unwrap_or("")));
    }
    // Other settings on that journal: refused, the file untouched.
    let j = dir.join("j0.jsonl");
    let before = std::fs::read(&j).unwrap();
    let mut a = small(&["--trajectories", j.to_str().unwrap(), "--resume"]);
    a[8] = "150".into();
    run(&a).assert_refused(2, &["ensemble", "--resume", "other settings"]);
    assert_eq!(std::fs::read(&j).unwrap(), before);
    // Without --resume an existing journal is not overwritten.
    run(&small(&["--trajectories", j.to_str().unwrap()]))
        .assert_refused(2, &["ensemble", "exists"]);
}

/// The statistics are numpy's percentiles of the records in the journal.
#[test]
fn group_percentiles_are_those_of_the_trajectories() {
    let dir = scratch("percentiles");
    let j = dir.join("j.jsonl");
    let r = run(&small(&["--json", "--trajectories", j.to_str().unwrap()]));
    let doc: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let text = std::fs::read_to_string(&j).unwrap();
    let records: Vec<serde_json::Value> = text
        .lines()
        .skip(1)
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // dt_x is quantity 0: group 0's unflagged values, sorted.
    let mut v: Vec<f64> = records
        .iter()
        .filter(|r| r["group"] == 0 && r["flags"][0].is_null())
        .filter_map(|r| r["values"][0].as_f64())
        .collect();
    v.sort_by(f64::total_cmp);
    let pct = |p: f64| {
        let pos = p / 100.0 * (v.len() - 1) as f64;
        let lo = pos.floor() as usize;
        let hi = (lo + 1).min(v.len() - 1);
        v[lo] + (pos - lo as f64) * (v[hi] - v[lo])
    };
    let stats = &doc["groups"][0]["stats"]["dt_x"];
    assert_eq!(stats["count"].as_u64().unwrap() as usize, v.len());
    for p in [5.0, 25.0, 50.0, 75.0, 95.0] {
        let ours = stats[format!("p{p}")].as_f64().unwrap();
        assert_eq!(ours, pct(p), "p{p}");
    }
    // The centre of the grid has no perturbation: flagged.
    let centre = records
        .iter()
        .find(|r| r["group"] == 0 && r["ic"] == 40)
        .unwrap();
    assert_eq!(centre["flags"][0], "no_perturbation");
    // The group's flag counts: per trajectory (any of its quantities)
    // against per quantity value, as the journal has them.
    for (gi, g) in doc["groups"].as_array().unwrap().iter().enumerate() {
        let mine: Vec<&serde_json::Value> = records.iter().filter(|r| r["group"] == gi).collect();
        for (flag, n) in g["flagged_trajectories"].as_object().unwrap() {
            let trajectories = mine
                .iter()
                .filter(|r| r["flags"].as_array().unwrap().iter().any(|f| f == flag))
                .count();
            let values: usize = mine
                .iter()
                .map(|r| {
                    r["flags"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .filter(|f| *f == flag)
                        .count()
                })
                .sum();
            assert_eq!(
                n.as_u64().unwrap() as usize,
                trajectories,
                "group {gi} {flag}"
            );
            assert_eq!(
                g["flags"][flag].as_u64().unwrap() as usize,
                values,
                "group {gi} {flag}"
            );
        }
    }
    // The text says trajectories out of the group's.
    let text = run(&small(&[]));
    let n = doc["groups"][0]["trajectories"].as_u64().unwrap();
    let np = doc["groups"][0]["flagged_trajectories"]["no_perturbation"]
        .as_u64()
        .unwrap();
    assert!(
        text.stdout.contains(&format!("no_perturbation {np}/{n}")),
        "{}",
        text.stdout
    );
}

#[test]
fn an_envelope_fit_past_the_horizon_is_flagged() {
    // At t_end = 600 the slowest θ decays are fitted beyond the run: such
    // a time is flagged horizon_too_short (and left out of the
    // percentiles), as the last crossing is, so no unflagged envelope time
    // reaches into the run's last 20 %.
    let doc = sailstab(&[
        "ensemble",
        "--vary",
        "gamma",
        "--values",
        "4",
        "--ic-points",
        "2",
        "--t-end",
        "600",
        "--json",
    ])
    .json();
    let mut flagged = 0;
    for g in doc["groups"].as_array().unwrap() {
        for (name, s) in g["stats"].as_object().unwrap() {
            if !name.ends_with("_envelope") {
                continue;
            }
            flagged += s["flagged"].as_u64().unwrap();
            if let Some(p95) = s["p95"].as_f64() {
                assert!(
                    p95 <= 0.8 * 600.0,
                    "{name} at gamma = {}: p95 {p95}",
                    g["value"]
                );
            }
        }
    }
    assert!(flagged > 0, "the case has fits past the horizon");
}

/// The numbers of one progress line, "sailstab: D/N UNIT (P %), R/s, ETA …".
fn progress(line: &str) -> Option<(u64, u64, f64)> {
    let rest = line.strip_prefix("sailstab: ")?;
    let (counts, tail) = rest.split_once(' ')?;
    let (d, n) = counts.split_once('/')?;
    let rate = tail.split(", ").nth(1)?.strip_suffix("/s")?;
    Some((d.parse().ok()?, n.parse().ok()?, rate.parse().ok()?))
}

/// Where stderr is not a terminal (a batch job's log), long work prints a
/// plain line at every tenth: done/total, the rate, the ETA, once it has
/// run a second (`SAILSTAB_PROGRESS_AFTER=0` shows a quick run's). A
/// resumed ensemble counts on from the journal's trajectories (its rate
/// from this run's alone: the unit test of `Lines` in
/// crates/cli/output.rs). `--quiet` (`-q`) and `SAILSTAB_QUIET=1` silence
/// it.
#[test]
fn progress_is_plain_lines_where_stderr_is_not_a_terminal() {
    let dir = scratch("progress");
    let out = dir.join("t.csv");
    let args = [
        "table",
        "--preset",
        "fig3a",
        "--over",
        "gamma",
        "--from",
        "1e-4",
        "--to",
        "1",
        "--log",
        "--points",
        "20000",
        "--output",
        out.to_str().unwrap(),
    ];
    let now = [("SAILSTAB_PROGRESS_AFTER", "0")];
    // A quick run (some 20 ms) shows nothing.
    let r = sailstab(&args);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert_eq!(r.stderr, "", "a quick run's progress");
    let r = sailstab_env(&args, &now);
    assert_eq!(r.status, 0, "{}", r.stderr);
    let lines: Vec<(u64, u64, f64)> = r.stderr.lines().filter_map(progress).collect();
    assert!((5..=12).contains(&lines.len()), "{}", r.stderr);
    assert!(lines.iter().all(|l| l.1 == 20000), "{}", r.stderr);
    assert_eq!(lines.last().map(|l| l.0), Some(20000), "{}", r.stderr);
    assert!(
        r.stderr.contains("20000/20000 points (100 %)"),
        "{}",
        r.stderr
    );
    // Silenced by the flag (before or after the command) or the variable.
    let mut quiet = args.to_vec();
    quiet.push("--quiet");
    let mut short = vec!["-q"];
    short.extend_from_slice(&args);
    for (a, env) in [
        (&quiet[..], &now[..]),
        (&short[..], &now[..]),
        (
            &args[..],
            &[("SAILSTAB_PROGRESS_AFTER", "0"), ("SAILSTAB_QUIET", "1")][..],
        ),
    ] {
        let r = sailstab_env(a, env);
        assert_eq!(r.status, 0, "{}", r.stderr);
        assert_eq!(r.stderr, "", "{a:?} {env:?}");
    }
    // An ensemble killed and resumed: its first line's rate is this run's.
    let journal = dir.join("j.jsonl");
    let j = journal.to_str().unwrap().to_string();
    let mut child = Command::new(env!("CARGO_BIN_EXE_sailstab"))
        .args(small(&["--json", "--trajectories", &j]))
        .env("SAILSTAB_PROGRESS_AFTER", "0")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(150));
    let _ = child.kill();
    let _ = child.wait();
    let before = std::fs::read_to_string(&journal).unwrap_or_default();
    let done = before.lines().count().saturating_sub(1) as u64;
    let resumed_args = small(&["--json", "--trajectories", &j, "--resume"]);
    let a: Vec<&str> = resumed_args.iter().map(String::as_str).collect();
    let resumed = sailstab_env(&a, &now);
    assert_eq!(resumed.status, 0, "{}", resumed.stderr);
    let lines: Vec<(u64, u64, f64)> = resumed.stderr.lines().filter_map(progress).collect();
    assert!(!lines.is_empty(), "{}", resumed.stderr);
    assert!(
        lines.iter().all(|l| l.1 == 324 && l.0 >= done),
        "{}",
        resumed.stderr
    );
    assert!(lines.iter().all(|l| l.2.is_finite()), "{}", resumed.stderr);
}

/// A varied parameter's given value is the base of the other groups
/// (`--vary k_ratio,gamma --gamma 0.05`: the k_ratio groups run at
/// Γ = 0.05, the Γ groups over their range as without it), and is in the
/// settings' base; varied alone it would be used by no group, and is
/// refused.
#[test]
fn a_varied_parameters_value_is_the_other_groups_base() {
    let plan = [
        "ensemble",
        "--vary",
        "k_ratio,gamma",
        "--values",
        "2",
        "--ic-points",
        "2",
        "--t-end",
        "50",
        "--json",
        "--quiet",
    ];
    let mut with = plan.to_vec();
    with.extend(["--gamma", "0.05"]);
    let (a, b) = (sailstab(&with).json(), sailstab(&plan).json());
    let groups = |d: &serde_json::Value| d["groups"].as_array().unwrap().clone();
    let (ga, gb) = (groups(&a), groups(&b));
    assert_eq!(ga.len(), 4);
    for (x, y) in ga.iter().zip(&gb) {
        assert_eq!(x["vary"], y["vary"]);
        assert_eq!(x["value"], y["value"]);
        if x["vary"] == "gamma" {
            assert_eq!(x["stats"], y["stats"], "{x}");
        } else {
            assert_ne!(x["stats"], y["stats"], "{x}");
        }
    }
    let base = a["settings"]["base_given"].to_string();
    assert!(base.contains("gamma") && base.contains("0.05"), "{base}");
    let alone = ["ensemble", "--vary", "gamma", "--gamma", "0.05"];
    let r = sailstab(&alone);
    r.assert_refused(2, &alone);
    assert!(
        r.stderr.contains("no other group is varied"),
        "{}",
        r.stderr
    );
}

/// A run of a design whose equilibrium is solved numerically (the grating's
/// tilted rod) drifts from it by the integrator's error alone (about
/// 1e-10 by t = 1000). With no offset that drift is no perturbation: every
/// damping time is flagged `no_perturbation`, in a run and in an ensemble,
/// where the centre of the grid is left out of the statistics. A start
/// far below the integrator's error gives components that never rise
/// clear of it: `below_noise_floor`.
#[test]
fn integration_noise_is_not_a_damping_time() {
    let design = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/designs/grating.toml");
    let design = design.to_str().unwrap();
    let run = sailstab(&["simulate", "--design", design, "--json"]).json();
    let times = run["damping_time"].as_object().unwrap();
    for (name, t) in times {
        assert_eq!(t["flag"], "no_perturbation", "{name}");
        assert_eq!(t["envelope_flag"], "no_perturbation", "{name}");
        assert!(t["last_crossing"].is_null() && t["envelope_fit"].is_null());
    }
    // The drift itself is there, above zero: the flag is not a zero peak.
    assert!(
        run["peaks"]["vxi"]["value"].as_f64().unwrap() > 0.0,
        "{run}"
    );
    let tiny = sailstab(&[
        "simulate", "--design", design, "--init", "x=1e-13", "--json",
    ])
    .json();
    for name in ["x", "theta", "xi", "vx", "vtheta", "vxi"] {
        let t = &tiny["damping_time"][name];
        assert_eq!(t["flag"], "below_noise_floor", "{name}: {tiny}");
        assert!(t["last_crossing"].is_null());
    }
    // An ensemble over x = −0.15, 0, 0.15: the centre's times and peaks
    // are flagged, so every statistic counts at most the two others.
    let dir = scratch("noise");
    let journal = dir.join("trajectories.jsonl");
    let doc = sailstab(&[
        "ensemble",
        "--design",
        design,
        "--vary",
        "gamma",
        "--values",
        "1",
        "--ic",
        "x",
        "--ic-points",
        "3",
        "--t-end",
        "200",
        "--trajectories",
        journal.to_str().unwrap(),
        "--json",
    ])
    .json();
    let text = std::fs::read_to_string(&journal).unwrap();
    let centre: serde_json::Value = text
        .lines()
        .skip(1)
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .find(|r| r["ic"] == 1)
        .unwrap();
    let quantities = doc["quantities"].as_array().unwrap();
    for (q, flag) in quantities.iter().zip(centre["flags"].as_array().unwrap()) {
        let q = q.as_str().unwrap();
        if q.starts_with("dt_") || q.starts_with("peak_") {
            assert_eq!(flag, "no_perturbation", "{q}");
            assert!(doc["groups"][0]["stats"][q]["count"].as_u64().unwrap() <= 2);
        }
    }
    // The two others were perturbed (their r_H is zero: this design has no
    // laser energy, E_L = 0, so r_H is no_perturbation in each).
    let others = text.lines().skip(1).filter(|l| !l.contains("\"ic\":1,"));
    for r in others {
        let r: serde_json::Value = serde_json::from_str(r).unwrap();
        assert_ne!(r["flags"][0], "no_perturbation", "{r}");
    }
}
