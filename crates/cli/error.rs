//! The CLI's error type and its exit statuses: 2 for bad input, 1 for a
//! numerical failure or a failed write, with `From` conversions for the
//! libraries' errors.

use sailstab_model::error::{ModelError, ParamError};
use sailstab_poly::error::PolyError;
use std::process::ExitCode;

#[derive(Debug)]
pub enum CliError {
    /// The input is wrong: exit status 2.
    Usage(String),
    /// A computation failed on valid input: exit status 1.
    Numerical(String),
    /// Writing the output failed once begun (other than a closed pipe), to
    /// stdout or to `--output`: exit status 1.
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
            CliError::Io(e) => e.to_string(),
        };
        m.lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join("; ")
    }

    /// The same error with `context` (where it happened) before its message.
    pub fn at(self, context: &str) -> CliError {
        match self {
            CliError::Usage(m) => CliError::Usage(format!("{context}: {m}")),
            CliError::Numerical(m) => CliError::Numerical(format!("{context}: {m}")),
            io => io,
        }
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
            ModelError::Param(_) | ModelError::State(_) | ModelError::EquilibriumOutside(_) => {
                CliError::Usage(e.to_string())
            }
            _ => CliError::Numerical(e.to_string()),
        }
    }
}

impl From<PolyError> for CliError {
    /// A polynomial the root finder cannot handle is a numerical failure:
    /// the polynomials come from the model (`roots` maps its own input's
    /// errors to bad input).
    fn from(e: PolyError) -> Self {
        match e {
            PolyError::OutOfRange => CliError::Numerical(
                "the characteristic polynomial's coefficients or roots are out of double \
                 precision's range here (evaluation overflows)"
                    .into(),
            ),
            e => CliError::Numerical(e.to_string()),
        }
    }
}

impl From<std::io::Error> for CliError {
    fn from(e: std::io::Error) -> Self {
        CliError::Io(std::io::Error::new(
            e.kind(),
            format!("cannot write to standard output: {e}"),
        ))
    }
}
