//! `sailstab`: the command-line tool. Thin: parse, call the libraries, print.
//!
//! Exit status: 0 success, 1 numerical failure or a failed write, 2 bad
//! input, 130 interrupted. Diagnostics go to stderr as one line prefixed
//! `sailstab: `; a closed stdout pipe is success.

use clap::error::ErrorKind;
use clap::{CommandFactory, Parser};
use sailstab_app::error::AppError;
use sailstab_cli::args::{Cli, Command, DesignCommand};
use sailstab_cli::commands::{
    check_cmd, design_cmd, eig_cmd, ensemble_cmd, locate_cmd, map_cmd, merge_cmd, optimize_cmd,
    roots_cmd, simulate_cmd, table_cmd, trace_cmd,
};
use sailstab_cli::{exit_code, plot};
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = match Cli::try_parse_from(plain_negative_numbers(std::env::args_os())) {
        Ok(cli) => cli,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            return fail(&AppError::Usage(missing_command(std::env::args())));
        }
        Err(e) => return fail(&AppError::Usage(first_line(&e.to_string()))),
    };
    if cli.quiet {
        sailstab_cli::output::quiet();
    }
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(&e),
    }
}

fn run(cli: &Cli) -> Result<(), AppError> {
    match &cli.command {
        Command::Eig(a) => eig_cmd(a),
        Command::Roots(a) => roots_cmd(a),
        Command::Table(a) => table_cmd(a),
        Command::Trace(a) => trace_cmd(a),
        Command::Check(a) => check_cmd(a),
        Command::Map(a) => map_cmd(a),
        Command::Optimize(a) => optimize_cmd(a),
        Command::Locate(c) => locate_cmd(c),
        Command::Simulate(a) => simulate_cmd(a),
        Command::Ensemble(a) => ensemble_cmd(a),
        Command::Merge(a) => merge_cmd(a),
        Command::Plot(c) => plot::run(c),
        Command::Design(DesignCommand::Check(a)) => design_cmd(a),
    }
}

fn fail(e: &AppError) -> ExitCode {
    eprintln!(
        "sailstab: {}",
        e.message_as(&sailstab_cli::args::cli_spelling)
    );
    exit_code(e)
}

/// Negative numbers in spellings clap would take for a flag (`-1e-3`,
/// `-.5`: clap takes a leading `-` for a flag unless an integer or a plain
/// decimal follows) rewritten as their plain decimal digits, which Rust
/// prints exactly (the same f64); names (after `--output`, `--file`,
/// `--preset`, `--model`, `--x`, `--y`) and every other argument as they
/// are.
fn plain_negative_numbers(
    args: impl Iterator<Item = std::ffi::OsString>,
) -> Vec<std::ffi::OsString> {
    const NAMES: [&str; 9] = [
        "--design",
        "--output",
        "--file",
        "--preset",
        "--model",
        "--x",
        "--y",
        "--over",
        "--trajectories",
    ];
    let mut out: Vec<std::ffi::OsString> = Vec::new();
    for arg in args {
        let after_name = out
            .last()
            .and_then(|a| a.to_str())
            .is_some_and(|a| NAMES.contains(&a));
        let number = match arg.to_str() {
            Some(s) if !after_name && s.starts_with('-') && !s.starts_with("--") => {
                s.parse::<f64>().ok().filter(|v| v.is_finite())
            }
            _ => None,
        };
        out.push(number.map_or(arg, |v| format!("{v}").into()));
    }
    out
}

/// clap's message on one line, without its `error: ` prefix: the first line,
/// and when it ends in a colon (a list follows, e.g. of missing arguments)
/// the listed items up to the usage line.
/// What to say when a command is missing: the top level's, or a
/// command's own (`sailstab plot`: its kinds), by the words given.
fn missing_command(args: impl Iterator<Item = String>) -> String {
    let mut command = Cli::command();
    let mut path = vec!["sailstab".to_string()];
    for word in args.skip(1).filter(|a| !a.starts_with('-')) {
        match command.find_subcommand(&word) {
            Some(sub) => {
                let sub = sub.clone();
                path.push(word);
                command = sub;
            }
            None => break,
        }
    }
    if path.len() == 1 {
        return "no command given; try 'sailstab --help'".into();
    }
    let kinds: Vec<&str> = command
        .get_subcommands()
        .map(|c| c.get_name())
        .filter(|n| *n != "help")
        .collect();
    format!(
        "{} needs one of: {}; try '{} --help'",
        path[1..].join(" "),
        kinds.join(", "),
        path.join(" ")
    )
}

fn first_line(s: &str) -> String {
    let mut lines = s.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines
        .next()
        .unwrap_or("invalid arguments")
        .trim_start_matches("error: ")
        .to_string();
    if !first.ends_with(':') {
        return first;
    }
    let items: Vec<&str> = lines.take_while(|l| !l.starts_with("Usage")).collect();
    format!("{first} {}", items.join(", "))
}
