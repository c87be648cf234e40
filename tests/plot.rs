//! `sailstab plot`: every kind drawn live and from the file its command
//! writes, as SVG and PNG; the files checked (a PNG that decodes and is not
//! blank, an SVG with the expected series, legend entries and axis labels),
//! one SVG per kind held to a stored copy, bad input refused with no file
//! left, and the README's figures kept regenerable.

use crate::util::{file_in, run_ok, sailstab, scratch_dir};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    scratch_dir("plot", name)
}

fn p(dir: &Path, name: &str) -> String {
    file_in(dir, name)
}

fn run(args: &[&str]) {
    run_ok(args)
}

/// A PNG that decodes to the expected size and shows many colours.
fn check_png(path: &str, width: u32) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut pixels)
        .unwrap_or_else(|e| panic!("{path}: {e}"));
    assert_eq!(info.width, width, "{path}");
    assert_eq!(
        (info.color_type, info.bit_depth),
        (png::ColorType::Rgb, png::BitDepth::Eight),
        "{path}"
    );
    let mut colours: Vec<&[u8]> = pixels[..info.buffer_size()].chunks_exact(3).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        colours.len() > 50,
        "{path}: {} colours: blank?",
        colours.len()
    );
}

/// The texts of an SVG's `<text>` elements, trimmed.
fn svg_texts(s: &str) -> Vec<String> {
    s.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

/// An SVG with each of `texts` as (part of) a text element or of the text
/// elements read in order (a typeset label is one per run: "k/k" then
/// "min" for k/k_min, read "k/kmin"), and at least `lines` polylines or
/// paths.
fn check_svg(path: &str, texts: &[&str], lines: usize) -> String {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(
        s.starts_with("<svg") && s.trim_end().ends_with("</svg>"),
        "{path}"
    );
    let found = svg_texts(&s);
    let squeeze = |t: &str| t.split_whitespace().collect::<String>();
    let read = squeeze(&found.concat());
    for t in texts {
        assert!(
            found.iter().any(|f| f.contains(t)) || read.contains(&squeeze(t)),
            "{path}: no text '{t}'"
        );
    }
    let n = s.matches("<polyline").count() + s.matches("<path").count();
    assert!(n >= lines, "{path}: {n} lines, expected at least {lines}");
    s
}

const EIG: &[&str] = &[
    "--preset",
    "fig3b",
    "--x-from",
    "1e-3",
    "--x-to",
    "0.5",
    "--x-points",
    "120",
    "--x-log",
];
const MAP: &[&str] = &[
    "--x",
    "phi_ratio",
    "--x-from",
    "0.9",
    "--x-to",
    "1.3",
    "--x-points",
    "12",
    "--y",
    "k_ratio",
    "--y-from",
    "0.5",
    "--y-to",
    "5",
    "--y-points",
    "10",
];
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

fn with<'a>(kind: &'a str, args: &'a [&'a str], out: &'a str) -> Vec<&'a str> {
    let mut a = vec!["plot", kind];
    a.extend_from_slice(args);
    a.extend(["--output", out]);
    a
}

#[test]
fn every_kind_draws_svg_and_png_live() {
    let dir = scratch("live");
    for (kind, args, texts, lines) in [
        (
            "eig",
            EIG,
            &["Re λ", "Im λ", "Γ", "λ1, λ2", "λ3, λ4", "λ5, λ6", "EP"][..],
            12,
        ),
        (
            "map",
            MAP,
            &[
                "φ/φmin",
                "k/kmin",
                "max Re λ",
                "φₘᵢₙ (printed)",
                "kₘᵢₙ (printed)",
            ][..],
            2,
        ),
        ("time", SIM, &["θ", "dx/dt", "dξ/dt", "t"][..], 8),
        ("heat", SIM, &["rH = WΓ/EL", "WΓ"][..], 2),
        (
            "ensemble",
            ENS,
            &["Δtx", "rH(T)", "WΓ", "(a) Γ", "25th–75th percentile (box)"][..],
            8,
        ),
    ] {
        let svg = p(&dir, &format!("{kind}.svg"));
        run(&with(kind, args, &svg));
        check_svg(&svg, texts, lines);
        let png = p(&dir, &format!("{kind}.png"));
        let mut a = with(kind, args, &png);
        a.extend(["--width", "900"]);
        run(&a);
        check_png(&png, 900);
    }
}

/// Each kind also draws the file its command wrote, and the live and
/// file-drawn eigenvalue curves are the same data.
#[test]
fn every_kind_draws_from_files() {
    let dir = scratch("files");
    let (t_csv, t_json) = (p(&dir, "t.csv"), p(&dir, "t.json"));
    let table = [
        "table",
        "--preset",
        "fig3b",
        "--x",
        "gamma",
        "--x-from",
        "1e-3",
        "--x-to",
        "0.5",
        "--x-points",
        "60",
        "--x-log",
    ];
    let mut a = table.to_vec();
    a.extend(["--output", &t_csv]);
    run(&a);
    let mut a = table.to_vec();
    a.extend(["--json", "--output", &t_json]);
    run(&a);
    let eig = p(&dir, "eig.svg");
    run(&[
        "plot", "eig", "--input", &t_csv, "--input", &t_json, "--output", &eig,
    ]);
    check_svg(&eig, &["Re λ", "Γ", "λ1, λ2"], 24);
    let m = p(&dir, "m.csv");
    let mut a = vec!["map"];
    a.extend_from_slice(MAP);
    a.extend(["--output", &m]);
    run(&a);
    let mj = p(&dir, "m.json");
    let mut a = vec!["map"];
    a.extend_from_slice(MAP);
    a.extend(["--json", "--output", &mj]);
    run(&a);
    run(&["plot", "map", "--input", &m, "--output", &p(&dir, "m1.png")]);
    run(&[
        "plot",
        "map",
        "--input",
        &mj,
        "--output",
        &p(&dir, "m2.png"),
    ]);
    check_png(&p(&dir, "m1.png"), 900);
    check_png(&p(&dir, "m2.png"), 900);
    let s = p(&dir, "s.csv");
    let mut a = vec!["simulate"];
    a.extend_from_slice(SIM);
    a.extend(["--output", &s]);
    run(&a);
    run(&[
        "plot",
        "time",
        "--input",
        &s,
        "--output",
        &p(&dir, "time.png"),
    ]);
    run(&[
        "plot",
        "heat",
        "--input",
        &s,
        "--output",
        &p(&dir, "heat.svg"),
    ]);
    check_svg(&p(&dir, "heat.svg"), &["WΓ"], 2);
    let e = p(&dir, "e.json");
    let mut a = vec!["ensemble"];
    a.extend_from_slice(ENS);
    a.extend(["--json", "--output", &e]);
    run(&a);
    run(&[
        "plot",
        "ensemble",
        "--input",
        &e,
        "--output",
        &p(&dir, "ens.png"),
    ]);
    check_png(&p(&dir, "ens.png"), 610);
}

/// One SVG per kind, as stored in tests/data/plots (rendering is
/// deterministic: the embedded font, the same data); rewrite them with
/// SAILSTAB_BLESS=1 after a deliberate change, and look at them.
#[test]
fn the_svgs_are_as_stored() {
    let dir = scratch("stored");
    let stored = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/plots");
    let bless = std::env::var_os("SAILSTAB_BLESS").is_some();
    for (kind, args) in [
        ("eig", EIG),
        ("map", MAP),
        ("time", SIM),
        ("heat", SIM),
        ("ensemble", ENS),
    ] {
        let out = p(&dir, &format!("{kind}.svg"));
        let mut a = with(kind, args, &out);
        a.extend(["--width", "800", "--height", "600"]);
        run(&a);
        let ours = std::fs::read_to_string(&out).unwrap();
        let path = stored.join(format!("{kind}.svg"));
        if bless {
            std::fs::create_dir_all(&stored).unwrap();
            std::fs::write(&path, &ours).unwrap();
            continue;
        }
        let theirs = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("{}: {e} (SAILSTAB_BLESS=1 writes it)", path.display()));
        assert!(
            ours == theirs,
            "{kind}: the SVG differs from {}",
            path.display()
        );
    }
}

/// Bad input: one line, exit 2, and no file.
#[test]
fn bad_input_is_refused_and_leaves_no_file() {
    let dir = scratch("bad");
    let s = p(&dir, "s.csv");
    std::fs::write(&s, "t,x\n").unwrap();
    let not_ours = p(&dir, "n.csv");
    std::fs::write(&not_ours, "a,b\n1,2\n").unwrap();
    let cases: Vec<Vec<String>> = vec![
        vec!["plot", "eig", "--output", &p(&dir, "x.pdf")],
        vec!["plot", "map", "--output", &p(&dir, "x.png")],
        vec![
            "plot",
            "map",
            "--input",
            &not_ours,
            "--output",
            &p(&dir, "x.png"),
        ],
        vec!["plot", "time", "--input", &s, "--output", &p(&dir, "x.png")],
        vec![
            "plot",
            "time",
            "--input",
            &not_ours,
            "--output",
            &p(&dir, "x.png"),
        ],
        vec![
            "plot",
            "heat",
            "--model",
            "ma",
            "--init",
            "alpha=0.01",
            "--t-end",
            "5",
            "--output",
            &p(&dir, "x.png"),
        ],
        vec![
            "plot",
            "ensemble",
            "--input",
            &not_ours,
            "--output",
            &p(&dir, "x.png"),
        ],
        vec![
            "plot",
            "eig",
            "--input",
            &not_ours,
            "--output",
            &p(&dir, "x.png"),
        ],
        vec!["plot", "eig", "--x", "k", "--output", &p(&dir, "x.png")],
    ]
    .into_iter()
    .map(|v| v.into_iter().map(String::from).collect())
    .collect();
    for c in &cases {
        let a: Vec<&str> = c.iter().map(String::as_str).collect();
        sailstab(&a).assert_refused(2, &a);
    }
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('x') || n.contains(".tmp-"))
        .collect();
    assert!(left.is_empty(), "files left: {left:?}");
}

#[test]
fn flags_a_file_input_makes_meaningless_are_refused() {
    let dir = scratch("input");
    let f = |n: &str| p(&dir, n);
    let (ts, map, ens) = (f("ts.csv"), f("m.json"), f("e.json"));
    for args in [
        vec![
            "simulate", "--preset", "fig4", "--init", "x=0.5", "--t-end", "20", "--output", &ts,
        ],
        vec![
            "map",
            "--x",
            "gamma",
            "--x-from",
            "0.01",
            "--x-to",
            "1",
            "--x-points",
            "3",
            "--y",
            "k_ratio",
            "--y-from",
            "1.1",
            "--y-to",
            "3",
            "--y-points",
            "3",
            "--json",
            "--output",
            &map,
        ],
        vec![
            "ensemble",
            "--vary",
            "gamma",
            "--values",
            "1",
            "--ic-points",
            "2",
            "--t-end",
            "20",
            "--json",
            "--output",
            &ens,
        ],
    ] {
        let r = sailstab(&args);
        assert_eq!(r.status, 0, "{args:?}: {}", r.stderr);
    }
    let png = f("x.png");
    for (args, flag) in [
        (
            vec!["plot", "heat", "--input", &ts, "--preset", "fig4"],
            "--preset",
        ),
        (
            vec!["plot", "time", "--input", &ts, "--init", "x=0.5"],
            "--init x=0.5",
        ),
        (
            vec!["plot", "time", "--input", &ts, "--rtol", "1e-8"],
            "--rtol",
        ),
        (
            vec!["plot", "map", "--input", &map, "--gamma", "0.1"],
            "--gamma",
        ),
        (
            vec!["plot", "ensemble", "--input", &ens, "--values", "3"],
            "--values",
        ),
        (
            vec!["plot", "ensemble", "--input", &ens, "--set", "gamma=0.1"],
            "--set gamma=0.1",
        ),
    ] {
        let all = [&args[..], &["--output", &png]].concat();
        let r = sailstab(&all);
        r.assert_refused(2, &all);
        assert!(
            r.stderr.contains(&format!("{flag} does not apply")),
            "{all:?}: {}",
            r.stderr
        );
    }
    let ok = sailstab(&["plot", "heat", "--input", &ts, "--output", &png]);
    assert_eq!(ok.status, 0, "{}", ok.stderr);
}

/// An ensemble whose base point is in no group (Γ varied over a range
/// without the base's 0.01): the caption names the group its scale comes
/// from, never "the base point"; with the base point among the groups it
/// names the base point.
#[test]
fn the_ensemble_caption_names_the_group_it_scales_by() {
    let dir = scratch("base-point");
    let caption = |extra: &[&str]| {
        let json = p(&dir, "e.json");
        let svg = p(&dir, "e.svg");
        let mut args = vec![
            "ensemble",
            "--ic-points",
            "2",
            "--t-end",
            "200",
            "--json",
            "--quiet",
            "--output",
            &json,
        ];
        args.extend_from_slice(extra);
        run(&args);
        run(&["plot", "ensemble", "--input", &json, "--output", &svg]);
        let texts = svg_texts(&std::fs::read_to_string(&svg).unwrap()).join(" ");
        texts.split_whitespace().collect::<Vec<_>>().join(" ")
    };
    let off = caption(&[
        "--vary",
        "gamma",
        "--values",
        "2",
        "--range",
        "gamma=0.02:0.05",
    ]);
    assert!(off.contains("no group is at the base point"), "{off}");
    assert!(off.contains("in the group gamma = 0.0200"), "{off}");
    assert!(!off.contains("at the base point ="), "{off}");
    let on = caption(&["--vary", "gamma,k_ratio", "--values", "3"]);
    assert!(on.contains("at the base point ="), "{on}");
    assert!(!on.contains("no group"), "{on}");
}

/// The figures' rough edges (issue 45's list): a band is one outline, not
/// a rectangle per pixel column; negative numbers carry the minus sign; a
/// printed boundary on the frame's edge is drawn inside it and named; a
/// one-column `plot eig` does not repeat its title in its caption; a time
/// series from a coarsely sampled file warns that it aliases.
#[test]
fn figures_read_as_printed_and_say_what_they_cannot_show() {
    let dir = scratch("edges");
    // Bands: a handful of outlines (one per curve and run), no pixel rects.
    let time = p(&dir, "time.svg");
    run(&with("time", SIM, &time));
    let s = std::fs::read_to_string(&time).unwrap();
    assert!(
        s.matches("<rect").count() < 20,
        "{} rects",
        s.matches("<rect").count()
    );
    let outlines = s.matches("<polygon").count();
    assert!((8..=40).contains(&outlines), "{outlines} outlines");
    // The minus sign, never a hyphen before a digit.
    let texts = svg_texts(&s);
    assert!(texts.iter().any(|t| t.starts_with('−')), "{texts:?}");
    assert!(!texts.iter().any(|t| t.starts_with('-')), "{texts:?}");
    // k_min at k/k_min = 1, the axis' first value: on the lower edge.
    let map = p(&dir, "map.svg");
    let mut a = with("map", MAP, &map);
    let from = a.iter().position(|w| *w == "--y-from").unwrap();
    a[from + 1] = "1";
    // Fine rows: the first row's lower half, below the line, under 3 px.
    let points = a.iter().position(|w| *w == "--y-points").unwrap();
    a[points + 1] = "400";
    run(&a);
    let read: String = svg_texts(&std::fs::read_to_string(&map).unwrap()).concat();
    assert!(read.contains("on the lower edge"), "{read}");
    // One column: the sail and its parameters once, in the title.
    let design = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/designs/pendulum.toml");
    let eig = p(&dir, "eig.svg");
    run(&[
        "plot",
        "eig",
        "--design",
        design.to_str().unwrap(),
        "--x-points",
        "40",
        "--output",
        &eig,
    ]);
    let texts = svg_texts(&std::fs::read_to_string(&eig).unwrap());
    let mentions = texts.iter().filter(|t| t.contains("PENDULUM sail")).count();
    assert_eq!(mentions, 1, "{texts:?}");
    // A coarse file warns when drawn; a fine one does not.
    for (samples, warns) in [("101", true), ("3001", false)] {
        let csv = p(&dir, &format!("s{samples}.csv"));
        let png = p(&dir, &format!("s{samples}.png"));
        run(&[
            "simulate",
            "--preset",
            "fig4",
            "--init",
            "x=0.5",
            "--t-end",
            "300",
            "--samples",
            samples,
            "--output",
            &csv,
        ]);
        let r = sailstab(&["plot", "time", "--input", &csv, "--output", &png]);
        assert_eq!(r.status, 0, "{}", r.stderr);
        assert_eq!(
            r.stderr.contains("aliases"),
            warns,
            "{samples}: {}",
            r.stderr
        );
    }
}
