//! Output of large results: to a file completely or not at all, or to
//! stdout, block by block (no concatenated copy of a large table).

use crate::error::CliError;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;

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

/// Writes the blocks of `text` to `path` completely or not at all.
pub fn write_atomically(path: &str, text: &[String]) -> Result<(), CliError> {
    use std::io::Write;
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
        let mut f = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        for block in text {
            f.write_all(block.as_bytes())?;
        }
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, target)
    };
    let result = write();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| CliError::Usage(format!("cannot write {path}: {e}")))
}

/// Writes `blocks` to `path` (atomically) or, without a path, to stdout.
pub fn emit(path: Option<&str>, blocks: &[String]) -> Result<(), CliError> {
    match path {
        Some(p) => write_atomically(p, blocks),
        None => {
            for block in blocks {
                crate::write_stdout(block)?;
            }
            Ok(())
        }
    }
}
