//! The gallery: `tools/figures.sh` regenerates every figure of
//! docs/figures.md, each figure's layout is checked (every text's box
//! inside the image, every pixel drawn inside it, every data pixel inside
//! a panel) at the script's size and at narrower and wider widths, and
//! docs/figures.md shows each figure with the command that makes it.

use crate::util::scratch_dir;
use clap::Parser;
use sailstab_cli::args::{Cli, Command};
use sailstab_cli::plot::figure;
use sailstab_plot::{Frame, ImageFormat};
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The script's `plot` commands, each as its words (the script's
/// continuation lines joined, "$sailstab" and "$dir" replaced).
fn script_commands(dir: &str) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(root().join("tools/figures.sh")).unwrap();
    let joined = text.replace("\\\n", " ");
    joined
        .lines()
        .filter(|l| l.starts_with("\"$sailstab\" plot"))
        .map(|l| {
            l.split_whitespace()
                .map(|w| {
                    w.replace('"', "")
                        .replace("$sailstab", "sailstab")
                        .replace("$dir", dir)
                })
                .collect()
        })
        .collect()
}

#[test]
fn the_gallery_regenerates_and_docs_show_every_figure() {
    let dir = scratch_dir("gallery", "run");
    let status = std::process::Command::new("bash")
        .arg(root().join("tools/figures.sh"))
        .arg(&dir)
        .arg(env!("CARGO_BIN_EXE_sailstab"))
        .current_dir(root())
        .status()
        .unwrap();
    assert!(status.success());
    let doc = std::fs::read_to_string(root().join("docs/figures.md")).unwrap();
    let commands = script_commands("docs/figures");
    assert!(commands.len() >= 7, "{commands:?}");
    for words in &commands {
        let out = &words[words.iter().position(|w| w == "--output").unwrap() + 1];
        let name = Path::new(out).file_name().unwrap().to_str().unwrap();
        let made = dir.join(name);
        let bytes = std::fs::read(&made).unwrap_or_else(|e| panic!("{}: {e}", made.display()));
        assert!(bytes.starts_with(b"\x89PNG"), "{name}");
        assert!(
            doc.contains(&format!("(figures/{name})")),
            "docs/figures.md does not show {name}"
        );
        // The command as the docs print it (one line, `sailstab …`).
        let line = words.join(" ");
        assert!(
            doc.contains(&line),
            "docs/figures.md does not give the command: {line}"
        );
    }
    for fig in ["Fig. 3", "Fig. 4", "Fig. 5", "Figs. 6–7"] {
        assert!(doc.contains(fig), "docs/figures.md has no {fig}");
    }
}

/// Figures beyond the gallery's whose layout is checked too: a design's
/// eigenvalues (its title the design's), SI units, a design's time series.
const MORE: &[&str] = &[
    "sailstab plot eig --design data/designs/pendulum.toml --output x.png",
    "sailstab plot eig --design data/designs/mm-pendulum.toml --output x.png",
    "sailstab plot time --preset fig4 --init x=0.5 --init vtheta=0.15 --dimensional --output x.png",
    "sailstab plot heat --preset fig4 --init x=0.5 --init vtheta=0.15 --dimensional --output x.png",
    "sailstab plot time --design data/designs/pendulum.toml --init x=0.1 --t-end 200 --output x.png",
    "sailstab plot map --design data/designs/pendulum.toml --x ell --x-from -1 --x-to 1 --x-points 5 --y phi --y-from 0.5 --y-to 1.5 --y-points 5 --output x.png",
];

/// Every figure of the gallery and of [`MORE`], at its own size and at
/// widths 400 and 2000: no text outside the image, no pixel drawn outside
/// it, and every pixel of a data colour inside a panel (3 pixels' slack
/// for strokes).
#[test]
fn no_figure_clips_its_text_or_lets_a_line_out_of_its_panel() {
    let dir = scratch_dir("gallery", "layout");
    let dir = dir.to_str().unwrap();
    let more = MORE
        .iter()
        .map(|c| c.split_whitespace().map(String::from).collect());
    for words in script_commands(dir).into_iter().chain(more) {
        let cli = Cli::try_parse_from(&words).unwrap_or_else(|e| panic!("{words:?}: {e}"));
        let Command::Plot(c) = cli.command else {
            panic!("not a plot")
        };
        let (drawn, caption) = figure(&c).unwrap_or_else(|e| panic!("{words:?}: {e}"));
        let (w, h) = drawn.size();
        for (width, height) in [(w, h), (400, h.min(900)), (2000, h)] {
            let frame = Frame {
                width,
                height,
                format: ImageFormat::Png,
                caption: caption.clone(),
            };
            let layout = drawn.inspect(&frame).unwrap();
            let at = format!("{} at {width}×{height}", words[2..].join(" "));
            assert!(
                layout.clipped_texts().is_empty(),
                "{at}: texts clipped {:?}",
                layout.clipped_texts()
            );
            assert_eq!(
                layout.outside_image, 0,
                "{at}: pixels outside the image, e.g. {:?}",
                layout.outside_examples
            );
            assert!(layout.data_pixels() > 0, "{at}: no data drawn");
            let strays = layout.strays(3);
            assert!(
                strays.is_empty(),
                "{at}: {} data pixels outside every panel, e.g. {:?}",
                strays.len(),
                &strays[..strays.len().min(5)]
            );
        }
    }
}
