//! The one output path of every command: the application layer's typed
//! document ([`Document`]), one `--format` flag and one `--output` flag
//! ([`OutputArgs`]), and one sink ([`Sink`]); and the progress bar on a
//! terminal ([`Bar`]).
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

use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sailstab_app::document::{Document, Format};
use sailstab_app::error::AppError;
use sailstab_app::work::Progress;
use std::io::{self, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// Readable text
    Text,
    /// JSON (`sailstab roots`: one object per polynomial and line)
    Json,
    /// CSV rows (the tables: `roots`, `table`, `map`)
    Csv,
    /// A markdown table (`check`)
    Markdown,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Format {
        match f {
            FormatArg::Text => Format::Text,
            FormatArg::Json => Format::Json,
            FormatArg::Csv => Format::Csv,
            FormatArg::Markdown => Format::Markdown,
        }
    }
}

/// Where and how a command's document is written.
#[derive(Debug, Clone, Args)]
pub struct OutputArgs {
    /// Output format [default: the --output file's extension (.json, .csv,
    /// .md, .txt), else text; csv for table and map]
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// Same as --format json
    #[arg(long, conflicts_with = "format")]
    pub json: bool,
    /// Write to FILE instead of stdout: a regular file completely or not at
    /// all, anything else (a pipe, a device) directly
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// `format` if `D` has it (the default where none is asked for).
pub fn format_of<D: Document>(asked: Option<Format>, command: &str) -> Result<Format, AppError> {
    let f = asked.unwrap_or(D::FORMATS[0]);
    if D::FORMATS.contains(&f) {
        Ok(f)
    } else {
        let names: Vec<&str> = D::FORMATS.iter().map(|f| f.name()).collect();
        Err(AppError::Usage(format!(
            "--format {} is not a format of {command} (it has {})",
            f.name(),
            names.join(", ")
        )))
    }
}

/// The one rule of every command's format: `asked` (`--format`, `--json`)
/// if given, else the one the `--output` file's extension names (`.json`,
/// `.csv`, `.md`, `.txt`), else none (the document's default). The two
/// disagreeing is refused.
pub fn chosen(asked: Option<Format>, output: Option<&Path>) -> Result<Option<Format>, AppError> {
    let named = output.and_then(Format::from_extension);
    match (asked, named, output) {
        (Some(a), Some(n), Some(path)) if a != n => Err(AppError::Usage(format!(
            "--format {} conflicts with --output {}, whose extension says {}: make them agree or give one",
            a.name(),
            path.display(),
            n.name()
        ))),
        (Some(a), _, _) => Ok(Some(a)),
        (None, n, _) => Ok(n),
    }
}

impl OutputArgs {
    /// The format asked for (`--json` is `--format json`).
    pub fn asked(&self) -> Option<Format> {
        if self.json {
            Some(Format::Json)
        } else {
            self.format.map(Format::from)
        }
    }

    /// The format by the one rule ([`chosen`]), checked against `D`'s.
    pub fn format<D: Document>(&self, command: &str) -> Result<Format, AppError> {
        self.format_with::<D>(self.asked(), command)
    }

    /// [`OutputArgs::format`] with `asked` in place of the flags' own.
    pub fn format_with<D: Document>(
        &self,
        asked: Option<Format>,
        command: &str,
    ) -> Result<Format, AppError> {
        let f = chosen(asked, self.output.as_deref())?;
        match (asked, f, &self.output) {
            (None, Some(f), Some(path)) if !D::FORMATS.contains(&f) => {
                let names: Vec<&str> = D::FORMATS.iter().map(|f| f.name()).collect();
                Err(AppError::Usage(format!(
                    "--output {}: {command} has no {} form (it has {}); name the file for one of them or give --format",
                    path.display(),
                    f.name(),
                    names.join(", ")
                )))
            }
            _ => format_of::<D>(f, command),
        }
    }

    /// Checks the format and the output path before any work is done.
    pub fn prepare<D: Document>(&self, command: &str) -> Result<(Format, Sink), AppError> {
        Ok((
            self.format::<D>(command)?,
            Sink::open(self.output.as_deref())?,
        ))
    }
}

/// Writes `doc` in `format` to `sink`.
pub fn emit<D: Document>(doc: &D, format: Format, sink: Sink) -> Result<(), AppError> {
    sink.write(|w| doc.write(format, w))
}

/// Whether a file can be created in `dir` (where the complete output is
/// written before it is renamed into place), tried before any work.
fn writable(dir: &Path) -> Result<(), String> {
    let probe = dir.join(format!(".sailstab-probe-{}", std::process::id()));
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(format!("no file can be created in {}: {e}", dir.display())),
    }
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
    pub fn open(path: Option<&Path>) -> Result<Sink, AppError> {
        let Some(path) = path else {
            return Ok(Sink::Stdout);
        };
        let bad = |why: &str| AppError::Usage(format!("cannot write {}: {why}", path.display()));
        if path.as_os_str().to_string_lossy().ends_with('/') {
            return Err(bad("the name ends in '/', as a directory's does"));
        }
        match std::fs::metadata(path) {
            Ok(m) if m.is_dir() => Err(bad("it is a directory")),
            Ok(m) if m.is_file() && !is_special(path) => {
                let real = std::fs::canonicalize(path).map_err(|e| bad(&e.to_string()))?;
                if let Some(dir) = real.parent() {
                    writable(dir).map_err(|e| bad(&e))?;
                }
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
                writable(&dir).map_err(|e| bad(&e))?;
                Ok(Sink::Atomic(dir.join(name)))
            }
            Err(e) => Err(bad(&e.to_string())),
        }
    }

    /// Writes what `produce` writes; see the module documentation.
    pub fn write(
        self,
        produce: impl FnOnce(&mut dyn Write) -> io::Result<()>,
    ) -> Result<(), AppError> {
        match self {
            Sink::Stdout => {
                // Block-buffered: stdout's own buffer flushes at every line.
                let mut out = io::BufWriter::with_capacity(1 << 16, io::stdout().lock());
                match produce(&mut out).and_then(|_| out.flush()) {
                    Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
                    r => r.map_err(|e| {
                        AppError::Io(io::Error::new(
                            e.kind(),
                            format!("cannot write to standard output: {e}"),
                        ))
                    }),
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
/// whatever fd 1 is, which may be a regular file the shell opened). Files
/// in /dev/shm (a tmpfs of ordinary files) are files: replaced whole.
fn is_special(path: &Path) -> bool {
    (path.starts_with("/dev") && !path.starts_with("/dev/shm")) || path.starts_with("/proc")
}

fn written(path: &Path, e: io::Error) -> AppError {
    AppError::Io(io::Error::new(
        e.kind(),
        format!("cannot write {}: {e}", path.display()),
    ))
}

/// The progress of long work on stderr ([`Progress`]: the application
/// layer says what is long): a bar where stderr is a terminal; elsewhere
/// (a batch job's log) a plain line at every tenth of the work and at
/// least every [`LINE_EVERY`]. Nothing shows before the work has run
/// [`SHOW_AFTER`] (`SAILSTAB_PROGRESS_AFTER` seconds, where set), so a
/// quick run prints nothing; nothing at all with `--quiet` ([`quiet`]) or
/// `SAILSTAB_QUIET` set to anything but 0. Rates and ETAs count this run's
/// steps only (a resumed run's earlier ones are where it starts).
#[derive(Default)]
pub struct Bar(Mutex<Option<Shown>>);

/// How often a plain progress line is printed at the least.
pub const LINE_EVERY: std::time::Duration = std::time::Duration::from_secs(30);

/// How long work runs before its progress shows.
pub const SHOW_AFTER: std::time::Duration = std::time::Duration::from_secs(1);

static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// No progress from here on (`--quiet`).
pub fn quiet() {
    QUIET.store(true, std::sync::atomic::Ordering::Relaxed);
}

/// Whether progress is silenced: `--quiet`, or `SAILSTAB_QUIET` set to
/// anything but 0.
fn is_quiet() -> bool {
    QUIET.load(std::sync::atomic::Ordering::Relaxed)
        || std::env::var_os("SAILSTAB_QUIET").is_some_and(|v| v != "0")
}

/// How long work runs before its progress shows: [`SHOW_AFTER`], or
/// `SAILSTAB_PROGRESS_AFTER` seconds where that is a number ≥ 0.
fn show_after() -> std::time::Duration {
    std::env::var("SAILSTAB_PROGRESS_AFTER")
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .and_then(|s| std::time::Duration::try_from_secs_f64(s).ok())
        .unwrap_or(SHOW_AFTER)
}

enum Shown {
    /// A bar, drawn once the work has run long enough.
    Bar {
        bar: ProgressBar,
        started: std::time::Instant,
        after: std::time::Duration,
        drawn: bool,
    },
    Lines(Lines),
}

/// The state of plain progress lines.
struct Lines {
    len: u64,
    unit: &'static str,
    /// Where this run started (a resumed run's earlier steps).
    from: u64,
    done: u64,
    started: std::time::Instant,
    printed: std::time::Instant,
    /// The last tenth printed.
    tenth: u64,
    /// How long the work runs before a line is printed.
    after: std::time::Duration,
}

impl Lines {
    /// "done/len unit (p %), rate/s, ETA s" for this run's pace.
    fn line(&self) -> String {
        let elapsed = self.started.elapsed().as_secs_f64();
        let ran = self.done.saturating_sub(self.from) as f64;
        let rate = if elapsed > 0.0 { ran / elapsed } else { 0.0 };
        let left = self.len.saturating_sub(self.done) as f64;
        let eta = if rate > 0.0 {
            format!("ETA {:.0} s", left / rate)
        } else {
            "ETA unknown".into()
        };
        format!(
            "sailstab: {}/{} {} ({:.0} %), {:.1}/s, {eta}",
            self.done,
            self.len,
            self.unit,
            100.0 * self.done as f64 / self.len.max(1) as f64,
            rate
        )
    }
}

impl Progress for Bar {
    fn start(&self, len: u64, done: u64, unit: &'static str) {
        if is_quiet() {
            return;
        }
        let after = show_after();
        let shown = if io::stderr().is_terminal() {
            let b = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden());
            let template = match unit {
                "trajectories" => "{bar:40} {pos}/{len} trajectories, {per_sec}, ETA {eta}",
                _ => "{bar:40} {pos}/{len} {eta}",
            };
            if let Ok(style) = ProgressStyle::with_template(template) {
                b.set_style(style);
            }
            b.set_position(done);
            // The rate from this run's steps, not the resumed ones.
            b.reset_eta();
            Shown::Bar {
                bar: b,
                started: std::time::Instant::now(),
                after,
                drawn: false,
            }
        } else {
            let now = std::time::Instant::now();
            Shown::Lines(Lines {
                len,
                unit,
                from: done,
                done,
                started: now,
                printed: now,
                tenth: done * 10 / len.max(1),
                after,
            })
        };
        *self.0.lock().unwrap_or_else(|e| e.into_inner()) = Some(shown);
    }

    fn advance(&self, n: u64) {
        match self.0.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
            Some(Shown::Bar {
                bar,
                started,
                after,
                drawn,
            }) => {
                bar.inc(n);
                if !*drawn && started.elapsed() >= *after {
                    *drawn = true;
                    bar.set_draw_target(ProgressDrawTarget::stderr());
                }
            }
            Some(Shown::Lines(l)) => {
                l.done = (l.done + n).min(l.len);
                let tenth = l.done * 10 / l.len.max(1);
                let due = tenth > l.tenth || l.printed.elapsed() >= LINE_EVERY;
                if due {
                    l.tenth = tenth;
                    if l.started.elapsed() >= l.after {
                        l.printed = std::time::Instant::now();
                        eprintln!("{}", l.line());
                    }
                }
            }
            None => {}
        }
    }

    fn finish(&self) {
        if let Some(Shown::Bar { bar, .. }) =
            self.0.lock().unwrap_or_else(|e| e.into_inner()).take()
        {
            bar.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};

    /// A resumed run's line: 1010 of 2000 done, 1000 of them by an earlier
    /// run, 10 in this run's 2 s: 5/s and 198 s to go, not 505/s.
    #[test]
    fn a_resumed_runs_rate_counts_its_own_steps() {
        let Some(started) = Instant::now().checked_sub(Duration::from_secs(2)) else {
            return;
        };
        let l = Lines {
            len: 2000,
            unit: "trajectories",
            from: 1000,
            done: 1010,
            started,
            printed: started,
            tenth: 5,
            after: SHOW_AFTER,
        };
        let line = l.line();
        assert!(
            line.starts_with("sailstab: 1010/2000 trajectories (50 %), 5.0/s, ETA 19"),
            "{line}"
        );
    }
}
