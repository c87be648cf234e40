//! The documents that show commands: docs/cli.md, the command-line
//! reference, has a section for every command with every flag its `--help`
//! lists, and every command it shows runs; the README's commands print
//! what the README says they print.

use crate::util::{sailstab, scratch_dir};
use clap::CommandFactory;
use sailstab_cli::args::Cli;
use std::path::Path;

fn read(name: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(name))
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The text of each `## ` section of `doc`, by its heading.
fn sections(doc: &str) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for line in doc.lines() {
        if let Some(h) = line.strip_prefix("## ") {
            out.push((h.replace('`', ""), String::new()));
        } else if let Some(last) = out.last_mut() {
            last.1.push_str(line);
            last.1.push('\n');
        }
    }
    out
}

/// Every subcommand path (`["locate", "ep"]`) with its long flags.
fn commands() -> Vec<(Vec<String>, Vec<String>)> {
    fn walk(c: &clap::Command, path: Vec<String>, out: &mut Vec<(Vec<String>, Vec<String>)>) {
        if c.has_subcommands() {
            for s in c.get_subcommands() {
                let mut p = path.clone();
                p.push(s.get_name().to_string());
                walk(s, p, out);
            }
            return;
        }
        let flags = c
            .get_arguments()
            .filter_map(|a| a.get_long())
            .filter(|l| !["help", "version"].contains(l))
            .map(|l| format!("--{l}"))
            .collect();
        out.push((path, flags));
    }
    let mut out = Vec::new();
    walk(&Cli::command(), vec![], &mut out);
    out
}

fn mentions(text: &str, flag: &str) -> bool {
    text.match_indices(flag).any(|(i, _)| {
        let next = text[i + flag.len()..].chars().next();
        !next.is_some_and(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
    })
}

/// The commands a document shows: `$ sailstab …` lines of its console
/// blocks, each with the lines shown after it.
fn shown(doc: &str) -> Vec<(String, Vec<String>)> {
    let mut out: Vec<(String, Vec<String>)> = Vec::new();
    let mut inside = false;
    for line in doc.lines() {
        if line.starts_with("```") {
            inside = line == "```console";
            continue;
        }
        if !inside {
            continue;
        }
        if let Some(cmd) = line.strip_prefix("$ ") {
            out.push((cmd.to_string(), vec![]));
        } else if let Some(last) = out.last_mut() {
            last.1.push(line.to_string());
        }
    }
    out
}

/// The arguments of a shown command line (words; "…" quotes kept whole),
/// paths under data/ made absolute and those under /tmp/ put in `scratch`.
fn words(cmd: &str, scratch: &Path) -> Vec<String> {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    for c in cmd.chars() {
        match c {
            '"' => quoted = !quoted,
            ' ' if !quoted => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
            _ => cur.push(c),
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out.into_iter()
        .map(|w| {
            if let Some(rest) = w.strip_prefix("data/") {
                format!("{root}/data/{rest}")
            } else if let Some(rest) = w.strip_prefix("/tmp/") {
                scratch.join(rest).to_string_lossy().into_owned()
            } else {
                w
            }
        })
        .collect()
}

#[test]
fn the_cli_reference_has_every_command_and_flag() {
    let doc = read("docs/cli.md");
    let secs = sections(&doc);
    let common: String = secs
        .iter()
        .filter(|(h, _)| h.starts_with("Flags"))
        .map(|(_, t)| t.as_str())
        .collect();
    let mut missing = Vec::new();
    for (path, flags) in commands() {
        let name = format!("sailstab {}", path.join(" "));
        // The command's own section, or its parent's (`sailstab locate`).
        let own = secs.iter().find(|(h, _)| *h == name).or_else(|| {
            secs.iter()
                .find(|(h, _)| name.starts_with(&format!("{h} ")) && h.starts_with("sailstab "))
        });
        let Some((_, text)) = own else {
            missing.push(format!("no section for {name}"));
            continue;
        };
        for f in flags {
            if !mentions(text, &f) && !mentions(&common, &f) {
                missing.push(format!("{name}: {f}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "docs/cli.md lacks:\n{}",
        missing.join("\n")
    );
}

#[test]
fn every_command_the_cli_reference_shows_runs() {
    let doc = read("docs/cli.md");
    let dir = scratch_dir("docs", "cli");
    let cmds = shown(&doc);
    assert!(cmds.len() >= 10, "{} commands", cmds.len());
    for (cmd, _) in cmds {
        let w = words(&cmd, &dir);
        assert_eq!(w[0], "sailstab", "{cmd}");
        let args: Vec<&str> = w[1..].iter().map(String::as_str).collect();
        let r = sailstab(&args);
        assert_eq!(r.status, 0, "{cmd}: {}", r.stderr);
    }
}

#[test]
fn the_readme_s_commands_print_what_it_shows() {
    let doc = read("README.md");
    let cmds = shown(&doc);
    assert!(cmds.len() >= 6, "{} commands", cmds.len());
    let dir = scratch_dir("docs", "readme");
    for (cmd, lines) in cmds {
        let mut w = words(&cmd, &dir);
        assert_eq!(w[0], "sailstab", "{cmd}");
        // An output file goes to a scratch folder, not the checkout.
        if let Some(i) = w.iter().position(|a| a == "--output") {
            w[i + 1] = dir.join(&w[i + 1]).to_string_lossy().into_owned();
        }
        let args: Vec<&str> = w[1..].iter().map(String::as_str).collect();
        let r = sailstab(&args);
        assert_eq!(r.status, 0, "{cmd}: {}", r.stderr);
        let printed: Vec<&str> = r.stdout.lines().map(str::trim_end).collect();
        for l in lines
            .iter()
            .map(|l| l.trim_end())
            .filter(|l| !l.is_empty() && *l != "…")
        {
            assert!(
                printed.contains(&l),
                "README: `{cmd}` does not print\n{l}\nit prints\n{}",
                r.stdout
            );
        }
    }
}
