//! The one output path of every command: a typed report ([`Report`]:
//! `Serialize` for JSON, `Display` for the readable form, CSV rows where it
//! is a table), one `--format` flag and one `--output` flag ([`OutputArgs`]),
//! and one sink ([`Sink`]).
//!
//! The sink writes
//! - to stdout without `--output` (a closed pipe, as in `| head`, is success);
//! - to a regular file (or a symlink to one) completely or not at all: a
//!   temporary file beside the symlink's resolved target, renamed over it
//!   once complete, and removed on failure or on SIGINT, SIGTERM or SIGHUP
//!   (exit status 130);
//! - straight into anything else (a named pipe, a device, `/dev/stdout`),
//!   which cannot be replaced.
//!
//! A path that cannot be written (no such directory, a directory) is bad
//! input, found before any work is done (exit status 2); a write that fails
//! once begun, to stdout or to a file, is exit status 1.

use crate::error::CliError;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::fmt::Display;
use std::io::{self, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Readable text
    Text,
    /// JSON (`sailstab roots`: one object per polynomial and line)
    Json,
    /// CSV rows (the tables: `roots`, `table`, `map`)
    Csv,
    /// A markdown table (`check`)
    Markdown,
}

impl Format {
    fn name(self) -> &'static str {
        match self {
            Format::Text => "text",
            Format::Json => "json",
            Format::Csv => "csv",
            Format::Markdown => "markdown",
        }
    }
}

/// Where and how a command's report is written.
#[derive(Debug, Clone, Args)]
pub struct OutputArgs {
    /// Output format [default: text; csv for table and map]
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Same as --format json
    #[arg(long, conflicts_with = "format")]
    pub json: bool,
    /// Write to FILE instead of stdout: a regular file completely or not at
    /// all, anything else (a pipe, a device) directly
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// A command's result: JSON through `Serialize`, text through `Display`,
/// and the other formats where the report has them.
pub trait Report: Serialize + Display {
    /// The formats the report can be written in, the default first.
    const FORMATS: &'static [Format] = &[Format::Text, Format::Json];

    /// Writes the JSON form (one document and a newline).
    fn write_json(&self, w: &mut dyn Write) -> io::Result<()> {
        serde_json::to_writer(&mut *w, self)?;
        w.write_all(b"\n")
    }

    /// Writes the readable form.
    fn write_text(&self, w: &mut dyn Write) -> io::Result<()> {
        write!(w, "{self}")
    }

    /// Writes the CSV form, for a report that lists [`Format::Csv`].
    fn write_csv(&self, _w: &mut dyn Write) -> io::Result<()> {
        Err(io::Error::other("no CSV form"))
    }

    /// Writes the markdown form, for a report that lists
    /// [`Format::Markdown`].
    fn write_markdown(&self, _w: &mut dyn Write) -> io::Result<()> {
        Err(io::Error::other("no markdown form"))
    }
}

impl OutputArgs {
    /// The format asked for (`--json` is `--format json`), if `R` has it.
    pub fn format<R: Report>(&self, command: &str) -> Result<Format, CliError> {
        let f = if self.json {
            Format::Json
        } else {
            self.format.unwrap_or(R::FORMATS[0])
        };
        if R::FORMATS.contains(&f) {
            Ok(f)
        } else {
            let names: Vec<&str> = R::FORMATS.iter().map(|f| f.name()).collect();
            Err(CliError::Usage(format!(
                "--format {} is not a format of {command} (it has {})",
                f.name(),
                names.join(", ")
            )))
        }
    }

    /// Checks the format and the output path before any work is done.
    pub fn prepare<R: Report>(&self, command: &str) -> Result<(Format, Sink), CliError> {
        Ok((
            self.format::<R>(command)?,
            Sink::open(self.output.as_deref())?,
        ))
    }
}

/// Writes `report` in `format` to `sink`.
pub fn emit<R: Report>(report: &R, format: Format, sink: Sink) -> Result<(), CliError> {
    sink.write(|w| match format {
        Format::Text => report.write_text(w),
        Format::Json => report.write_json(w),
        Format::Csv => report.write_csv(w),
        Format::Markdown => report.write_markdown(w),
    })
}

/// [`OutputArgs::prepare`] then [`emit`]: for reports that are quick to make
/// (the checks come first all the same, so nothing is computed in vain).
pub fn emit_checked<R: Report>(
    command: &str,
    out: &OutputArgs,
    make: impl FnOnce() -> Result<R, CliError>,
) -> Result<(), CliError> {
    let (format, sink) = out.prepare::<R>(command)?;
    emit(&make()?, format, sink)
}

/// Where the output goes.
#[derive(Debug)]
pub enum Sink {
    Stdout,
    /// A regular file (the resolved target of a symlink), replaced whole.
    Atomic(PathBuf),
    /// Something that cannot be replaced (a pipe, a device), written into.
    Direct(PathBuf),
}

/// The temporary file being written, removed if a signal ends the run.
static PENDING: Mutex<Option<PathBuf>> = Mutex::new(None);

fn remove_pending() {
    if let Some(p) = PENDING.lock().unwrap_or_else(|e| e.into_inner()).take() {
        let _ = std::fs::remove_file(p);
    }
}

impl Sink {
    /// The sink for `--output` (stdout without one), checked now: a path in
    /// a directory that does not exist, or a directory, is bad input.
    pub fn open(path: Option<&Path>) -> Result<Sink, CliError> {
        let Some(path) = path else {
            return Ok(Sink::Stdout);
        };
        let bad = |why: &str| CliError::Usage(format!("cannot write {}: {why}", path.display()));
        match std::fs::metadata(path) {
            Ok(m) if m.is_dir() => Err(bad("it is a directory")),
            Ok(m) if m.is_file() && !is_special(path) => {
                let real = std::fs::canonicalize(path).map_err(|e| bad(&e.to_string()))?;
                Ok(Sink::Atomic(real))
            }
            Ok(_) => Ok(Sink::Direct(path.to_path_buf())),
            Err(e) if e.kind() == io::ErrorKind::NotFound => {
                // A new file, or a dangling symlink: created at the path
                // the link names.
                let target = match std::fs::read_link(path) {
                    Ok(t) => path.parent().unwrap_or(Path::new("")).join(t),
                    Err(_) => path.to_path_buf(),
                };
                let name = target.file_name().ok_or_else(|| bad("no file name"))?;
                let dir = match target.parent() {
                    Some(d) if !d.as_os_str().is_empty() => d,
                    _ => Path::new("."),
                };
                let dir = std::fs::canonicalize(dir)
                    .map_err(|e| bad(&format!("directory {}: {e}", dir.display())))?;
                if !dir.is_dir() {
                    return Err(bad(&format!("{} is not a directory", dir.display())));
                }
                Ok(Sink::Atomic(dir.join(name)))
            }
            Err(e) => Err(bad(&e.to_string())),
        }
    }

    /// Writes what `produce` writes; see the module documentation.
    pub fn write(
        self,
        produce: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    ) -> Result<(), CliError> {
        match self {
            Sink::Stdout => {
                // Block-buffered: stdout's own buffer flushes at every line.
                let mut out = io::BufWriter::with_capacity(1 << 16, io::stdout().lock());
                match produce(&mut out).and_then(|_| out.flush()) {
                    Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
                    r => r.map_err(CliError::from),
                }
            }
            Sink::Direct(path) => {
                let f = std::fs::OpenOptions::new()
                    .write(true)
                    .open(&path)
                    .map_err(|e| written(&path, e))?;
                let mut w = io::BufWriter::with_capacity(1 << 20, f);
                match produce(&mut w).and_then(|_| w.flush()) {
                    Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
                    r => r.map_err(|e| written(&path, e)),
                }
            }
            Sink::Atomic(target) => {
                let name = target
                    .file_name()
                    .and_then(|n| n.to_str())
                    .unwrap_or("output");
                let tmp = target.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
                *PENDING.lock().unwrap_or_else(|e| e.into_inner()) = Some(tmp.clone());
                // Only one handler per process; a second sink keeps the first.
                let _ = ctrlc::set_handler(|| {
                    remove_pending();
                    std::process::exit(130);
                });
                let result = (|| {
                    let f = std::fs::File::create(&tmp)?;
                    let mut w = io::BufWriter::with_capacity(1 << 20, f);
                    produce(&mut w)?;
                    w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
                    std::fs::rename(&tmp, &target)
                })();
                let mut pending = PENDING.lock().unwrap_or_else(|e| e.into_inner());
                if result.is_err() {
                    let _ = std::fs::remove_file(&tmp);
                }
                *pending = None;
                result.map_err(|e| written(&target, e))
            }
        }
    }
}

/// Paths that name a stream rather than a file (`/dev/stdout` resolves to
/// whatever fd 1 is, which may be a regular file the shell opened).
fn is_special(path: &Path) -> bool {
    path.starts_with("/dev") || path.starts_with("/proc")
}

fn written(path: &Path, e: io::Error) -> CliError {
    CliError::Io(io::Error::new(
        e.kind(),
        format!("cannot write {}: {e}", path.display()),
    ))
}

/// A progress bar on stderr for `len` steps of long work (10⁴ or more),
/// only when stderr is a terminal.
pub fn progress(len: usize) -> Option<ProgressBar> {
    (io::stderr().is_terminal() && len >= 10_000).then(|| {
        let b = ProgressBar::new(len as u64);
        if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} {eta}") {
            b.set_style(style);
        }
        b
    })
}

/// "1 event", "2 events".
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}
