//! The one output path: `--format` and `--output` on every command, and the
//! sink's handling of symlinks, pipes, devices, missing directories and
//! interruption.

use crate::util::sailstab;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// A fresh empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sailstab-output-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect()
}

const TABLE: &[&str] = &[
    "table",
    "--preset",
    "fig3a",
    "--x",
    "gamma",
    "--x-from",
    "1e-3",
    "--x-to",
    "1",
    "--x-points",
    "9",
    "--x-log",
];

/// Every command, quick.
const COMMANDS: &[&[&str]] = &[
    &["eig"],
    &[
        "ensemble",
        "--vary",
        "gamma",
        "--values",
        "2",
        "--ic-points",
        "2",
        "--t-end",
        "50",
    ],
    &["roots", "1", "3", "2"],
    TABLE,
    &[
        "trace",
        "--preset",
        "fig3b",
        "--x",
        "gamma",
        "--x-from",
        "0.01",
        "--x-to",
        "0.1",
        "--x-points",
        "20",
    ],
    &[
        "map",
        "--x",
        "phi_ratio",
        "--x-from",
        "0.9",
        "--x-to",
        "1.2",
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
    ],
    &["check", "--samples", "1"],
    &["locate", "ep", "--preset", "fig3b"],
    &[
        "locate",
        "ep-curve",
        "--x-from",
        "5",
        "--x-to",
        "10",
        "--x-points",
        "2",
    ],
    &[
        "locate",
        "coalescence",
        "--preset",
        "fig3b",
        "--near-k-ratio",
        "4.69",
    ],
];

#[test]
fn every_command_writes_json_and_the_same_bytes_to_a_file() {
    let dir = scratch("every");
    for args in COMMANDS {
        for format in ["json", "text"] {
            let mut a = args.to_vec();
            a.extend(["--format", format]);
            let stdout = sailstab(&a);
            assert_eq!(stdout.status, 0, "{a:?}: {}", stdout.stderr);
            if format == "json" {
                for line in stdout.stdout.lines() {
                    serde_json::from_str::<serde_json::Value>(line)
                        .unwrap_or_else(|e| panic!("{a:?}: {e}: {line}"));
                }
            }
            let path = dir.join("out");
            let p = path.to_str().unwrap();
            a.extend(["--output", p]);
            let file = sailstab(&a);
            assert_eq!(file.status, 0, "{a:?}: {}", file.stderr);
            assert!(file.stdout.is_empty());
            let written = std::fs::read_to_string(&path).unwrap();
            if args[0] != "check" {
                assert_eq!(written, stdout.stdout, "{a:?}");
            }
        }
        // --json is --format json.
        let mut a = args.to_vec();
        a.push("--json");
        let alias = sailstab(&a);
        assert_eq!(alias.status, 0, "{a:?}: {}", alias.stderr);
    }
}

#[test]
fn a_symlink_keeps_pointing_at_its_target_which_is_replaced() {
    let dir = scratch("symlink");
    let target = dir.join("real.csv");
    std::fs::write(&target, "old\n").unwrap();
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink("real.csv", &link).unwrap();
    let mut a = TABLE.to_vec();
    a.extend(["--output", link.to_str().unwrap()]);
    let run = sailstab(&a);
    assert_eq!(run.status, 0, "{}", run.stderr);
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let text = std::fs::read_to_string(&target).unwrap();
    assert!(text.starts_with("gamma,re1,im1"), "{text}");
    assert_eq!(text.lines().count(), 10);
    assert!(leftovers(&dir).is_empty());
}

/// A file in /dev/shm (tmpfs) is a file: a shorter output replaces a
/// longer one whole, with no tail of the old left behind.
#[test]
fn a_file_in_dev_shm_is_replaced_whole() {
    let dir = std::path::Path::new("/dev/shm");
    if !dir.is_dir() {
        return;
    }
    let path = dir.join(format!("sailstab-test-{}.csv", std::process::id()));
    let p = path.to_str().unwrap();
    std::fs::write(&path, "old\n".repeat(1000)).unwrap();
    let mut a = TABLE.to_vec();
    a.extend(["--output", p]);
    let run = sailstab(&a);
    let text = std::fs::read_to_string(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    assert_eq!(run.status, 0, "{}", run.stderr);
    assert!(text.starts_with("gamma,re1,im1"), "{text}");
    assert_eq!(text.lines().count(), 10, "{text}");
}

#[test]
fn a_named_pipe_is_written_into_not_replaced() {
    let dir = scratch("fifo");
    let fifo = dir.join("pipe");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let run = sailstab(&["eig", "--json", "--output", fifo.to_str().unwrap()]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    let got = reader.join().unwrap();
    let doc: serde_json::Value = serde_json::from_str(&got).unwrap();
    assert_eq!(doc["model"], "mm");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
}

#[test]
fn a_full_device_fails_with_status_1_and_stays_a_device() {
    let full = Path::new("/dev/full");
    if !full.exists() {
        eprintln!("no /dev/full on this machine");
        return;
    }
    let run = sailstab(&["eig", "--output", "/dev/full"]);
    assert_eq!(run.status, 1, "{}", run.stderr);
    assert!(run.stderr.contains("No space left"), "{}", run.stderr);
    assert!(std::fs::metadata(full)
        .unwrap()
        .file_type()
        .is_char_device());
    // The same failure on stdout has the same status.
    let out = Command::new(env!("CARGO_BIN_EXE_sailstab"))
        .arg("eig")
        .stdout(std::fs::File::create(full).unwrap())
        .stderr(Stdio::piped())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn a_path_that_cannot_be_written_is_refused_before_the_work() {
    let dir = scratch("missing");
    let missing = dir.join("no-such-dir").join("t.csv");
    for path in [missing.to_str().unwrap(), dir.to_str().unwrap()] {
        let mut a = TABLE.to_vec();
        a.extend(["--output", path]);
        sailstab(&a).assert_refused(2, &a);
    }
}

#[test]
fn an_interrupted_write_leaves_no_file_behind() {
    let dir = scratch("interrupt");
    let path = dir.join("big.csv");
    for signal in ["-INT", "-TERM"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_sailstab"))
            .args([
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
                "1000000",
                "--x-log",
                "--output",
            ])
            .arg(&path)
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Wait until the temporary file is being written, then interrupt.
        let start = std::time::Instant::now();
        while leftovers(&dir).is_empty() {
            assert!(
                child.try_wait().unwrap().is_none(),
                "finished before it could be interrupted"
            );
            assert!(
                start.elapsed().as_secs() < 120,
                "no temporary file appeared"
            );
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        let killed = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "{signal}");
        assert!(
            leftovers(&dir).is_empty(),
            "{signal}: {:?}",
            leftovers(&dir)
        );
        assert!(!path.exists(), "{signal}: a partial file was left");
    }
}

#[test]
fn one_format_rule_the_flag_else_the_extension_and_no_contradiction() {
    let dir = scratch("rule");
    let file = |name: &str| dir.join(name).to_str().unwrap().to_string();
    // The extension chooses where no --format is given.
    let ens = file("e.json");
    let plan = [
        "ensemble",
        "--vary",
        "gamma",
        "--values",
        "2",
        "--ic-points",
        "2",
    ];
    let run = sailstab(&[&plan[..], &["--t-end", "50", "--output", &ens]].concat());
    assert_eq!(run.status, 0, "{}", run.stderr);
    let text = std::fs::read_to_string(&ens).unwrap();
    serde_json::from_str::<serde_json::Value>(&text).expect("ensemble --output e.json is JSON");
    let png = file("e.png");
    let plot = sailstab(&[
        "plot", "ensemble", "--input", &ens, "--scale", "none", "--output", &png,
    ]);
    assert_eq!(plot.status, 0, "{}", plot.stderr);
    for (args, first) in [
        (
            vec!["eig", "--output", &file("e.txt")][..].to_vec(),
            "model: mm",
        ),
        (
            vec![
                "table",
                "--x",
                "gamma",
                "--x-from",
                "0.01",
                "--x-to",
                "1",
                "--x-points",
                "3",
                "--output",
                &file("t.json"),
            ],
            "{",
        ),
        (
            vec!["roots", "1", "0", "-2", "--output", &file("r.csv")],
            "line,",
        ),
    ] {
        let r = sailstab(&args);
        assert_eq!(r.status, 0, "{args:?}: {}", r.stderr);
        let out = args.last().unwrap();
        let written = std::fs::read_to_string(out).unwrap();
        assert!(written.starts_with(first), "{args:?}: {written}");
    }
    // An explicit --format wins over a name without a format's extension.
    let r = sailstab(&["eig", "--format", "json", "--output", &file("e.out")]);
    assert_eq!(r.status, 0, "{}", r.stderr);
    assert!(std::fs::read_to_string(file("e.out"))
        .unwrap()
        .starts_with('{'));
    // A contradiction, or a form the command does not have, is refused
    // before any work, and no file is left.
    for (args, says) in [
        (
            vec![
                "table",
                "--x",
                "gamma",
                "--x-from",
                "0.01",
                "--x-to",
                "1",
                "--format",
                "json",
                "--output",
                &file("bad.csv"),
            ],
            "conflicts with --output",
        ),
        (
            vec![
                "simulate",
                "--init",
                "x=0.1",
                "--t-end",
                "5",
                "--format",
                "csv",
                "--output",
                &file("bad.json"),
            ],
            "conflicts with --output",
        ),
        (
            vec!["eig", "--output", &file("bad.csv")],
            "eig has no csv form",
        ),
        (
            vec![
                "ensemble",
                "--vary",
                "gamma",
                "--values",
                "1",
                "--ic-points",
                "2",
                "--json",
                "--output",
                &file("bad.md"),
            ],
            "conflicts with --output",
        ),
    ] {
        let r = sailstab(&args);
        r.assert_refused(2, &args);
        assert!(r.stderr.contains(says), "{args:?}: {}", r.stderr);
        assert!(
            !Path::new(args.last().unwrap()).exists(),
            "{args:?} left a file"
        );
    }
}
