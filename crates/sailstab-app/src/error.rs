//! The application layer's one error type, [`AppError`]: what went wrong in
//! words a user can act on, and of which kind, so that each front end
//! answers in its own way (the command line: exit status 2 for bad input, 1
//! for a numerical failure or a failed write, 130 when interrupted; Python:
//! `TypeError`, `ValueError`, `sailstab.NumericalError`, `OSError`,
//! `KeyboardInterrupt`).

use sailstab_design::file::DesignFileError;
use sailstab_model::error::{ModelError, ParamError};
use sailstab_poly::error::PolyError;
use sailstab_sim::journal::JournalError;
use sailstab_sim::sail::SimError;
use thiserror::Error;

#[derive(Debug, Error)]
#[non_exhaustive]
pub enum AppError {
    /// The input is wrong (a value out of range, a conflict, a file that
    /// does not parse).
    #[error("{0}")]
    Usage(String),
    /// A name the sail or the command does not have (a parameter, a state
    /// component): Python's `TypeError` for a keyword argument.
    #[error("{message}")]
    UnknownName { name: String, message: String },
    /// A computation failed on valid input.
    #[error("{0}")]
    Numerical(String),
    /// Reading or writing a file failed once begun.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The caller asked the work to stop ([`crate::work::Work::cancel`]).
    #[error("interrupted")]
    Cancelled,
}

impl AppError {
    /// The one-line message: the lines of the error joined by `; `.
    pub fn message(&self) -> String {
        self.to_string()
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .collect::<Vec<_>>()
            .join("; ")
    }

    /// Whether the input is to blame (the command line's exit status 2).
    pub fn is_bad_input(&self) -> bool {
        matches!(self, AppError::Usage(_) | AppError::UnknownName { .. })
    }

    /// The same error with `context` (where it happened) before its message.
    pub fn at(self, context: &str) -> AppError {
        match self {
            AppError::Usage(m) => AppError::Usage(format!("{context}: {m}")),
            AppError::Numerical(m) => AppError::Numerical(format!("{context}: {m}")),
            AppError::UnknownName { name, message } => AppError::UnknownName {
                name,
                message: format!("{context}: {message}"),
            },
            other => other,
        }
    }
}

/// Bad input.
pub(crate) fn usage(m: impl Into<String>) -> AppError {
    AppError::Usage(m.into())
}

/// A numerical failure.
pub(crate) fn numerical(m: impl Into<String>) -> AppError {
    AppError::Numerical(m.into())
}

impl From<ParamError> for AppError {
    fn from(e: ParamError) -> Self {
        match &e {
            ParamError::NotAParameter { name, .. } => AppError::UnknownName {
                name: name.clone(),
                message: e.to_string(),
            },
            _ => AppError::Usage(e.to_string()),
        }
    }
}

impl From<ModelError> for AppError {
    fn from(e: ModelError) -> Self {
        match e {
            ModelError::Param(p) => p.into(),
            ModelError::State(_) | ModelError::EquilibriumOutside(_) => {
                AppError::Usage(e.to_string())
            }
            _ => AppError::Numerical(e.to_string()),
        }
    }
}

impl From<PolyError> for AppError {
    /// A polynomial the root finder cannot handle is a numerical failure:
    /// the polynomials come from the model (`roots` maps its own input's
    /// errors to bad input).
    fn from(e: PolyError) -> Self {
        match e {
            PolyError::OutOfRange => AppError::Numerical(
                "the characteristic polynomial's coefficients or roots are out of double \
                 precision's range here (evaluation overflows)"
                    .into(),
            ),
            e => AppError::Numerical(e.to_string()),
        }
    }
}

impl From<SimError> for AppError {
    fn from(e: SimError) -> Self {
        match e {
            SimError::Model(m) => m.into(),
            SimError::Cancelled => AppError::Cancelled,
            SimError::Io(m) => AppError::Io(std::io::Error::other(m)),
            e => AppError::Usage(e.to_string()),
        }
    }
}

impl From<JournalError> for AppError {
    fn from(e: JournalError) -> Self {
        match e {
            JournalError::Invalid { .. } => AppError::Usage(e.to_string()),
            e => AppError::Numerical(e.to_string()),
        }
    }
}

impl From<DesignFileError> for AppError {
    fn from(e: DesignFileError) -> Self {
        AppError::Usage(e.to_string())
    }
}
