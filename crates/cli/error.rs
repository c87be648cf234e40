//! The CLI's error type and its exit statuses: 2 for bad input, 1 for a
//! numerical failure.

use sailstab_model::error::{ModelError, ParamError};
use std::process::ExitCode;

#[derive(Debug)]
pub enum CliError {
    /// The input is wrong: exit status 2.
    Usage(String),
    /// A computation failed on valid input: exit status 1.
    Numerical(String),
    /// Writing the output failed (other than a closed pipe): exit status 1.
    Io(std::io::Error),
}

impl CliError {
    pub fn exit_code(&self) -> ExitCode {
        match self {
            CliError::Usage(_) => ExitCode::from(2),
            CliError::Numerical(_) | CliError::Io(_) => ExitCode::from(1),
        }
    }

    /// The one-line message printed on stderr.
    pub fn message(&self) -> String {
        let m = match self {
            CliError::Usage(m) | CliError::Numerical(m) => m.clone(),
            CliError::Io(e) => format!("cannot write output: {e}"),
        };
        m.lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join("; ")
    }
}

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message())
    }
}

impl From<ParamError> for CliError {
    fn from(e: ParamError) -> Self {
        CliError::Usage(e.to_string())
    }
}

impl From<ModelError> for CliError {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::Param(_) | ModelError::State(_) => CliError::Usage(e.to_string()),
            _ => CliError::Numerical(e.to_string()),
        }
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        CliError::Io(e)
    }
}
