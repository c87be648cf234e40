//! Output of large results: to a file completely or not at all, or to
//! stdout, block by block (no concatenated copy of a large table).

use crate::error::CliError;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::{IsTerminal, Write};

/// A progress bar on stderr for `len` steps of long work (10⁴ or more),
/// only when stderr is a terminal.
pub fn progress(len: usize) -> Option<ProgressBar> {
    (std::io::stderr().is_terminal() && len >= 10_000).then(|| {
        let b = ProgressBar::new(len as u64);
        if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} {eta}") {
            b.set_style(style);
        }
        b
    })
}

/// Streams what `produce` writes to `path`, completely or not at all (a
/// temporary file beside it, renamed into place once complete), or, without
/// a path, to stdout (a closed pipe is not an error).
pub fn emit_with(
    path: Option<&str>,
    produce: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), CliError> {
    let Some(path) = path else {
        let mut out = std::io::stdout().lock();
        return match produce(&mut out).and_then(|_| out.flush()) {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
            r => r.map_err(CliError::from),
        };
    };
    let target = std::path::Path::new(path);
    let tmp = target.with_file_name(format!(
        ".{}.tmp-{}",
        target
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("table"),
        std::process::id()
    ));
    let write = || -> std::io::Result<()> {
        let mut f = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&tmp)?);
        produce(&mut f)?;
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, target)
    };
    let result = write();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| CliError::Usage(format!("cannot write {path}: {e}")))
}

/// Writes `blocks` in order to `path` (atomically) or to stdout.
pub fn emit(path: Option<&str>, blocks: &[String]) -> Result<(), CliError> {
    emit_with(path, |w| {
        for block in blocks {
            w.write_all(block.as_bytes())?;
        }
        Ok(())
    })
}
