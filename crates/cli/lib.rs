//! The command line as a library: the flags ([`args`]), each command's
//! request, call and output ([`commands`], [`plot`]), and the one output
//! path ([`output`]). The computations are the application layer's
//! (`sailstab-app`), which the Python module calls too.

pub mod args;
pub mod commands;
pub mod output;
pub mod plot;

use sailstab_app::error::AppError;
use std::process::ExitCode;

/// The exit status of an error: 2 bad input, 1 a numerical failure or a
/// failed write, 130 interrupted.
pub fn exit_code(e: &AppError) -> ExitCode {
    match e {
        AppError::Cancelled => ExitCode::from(130),
        e if e.is_bad_input() => ExitCode::from(2),
        _ => ExitCode::from(1),
    }
}
