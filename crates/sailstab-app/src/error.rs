//! The application layer's one error type, [`AppError`]: what went wrong in
//! words a user can act on, and of which kind, so that each front end
//! answers in its own way (the command line: exit status 2 for bad input, 1
//! for a numerical failure or a failed write, 130 when interrupted; Python:
//! `TypeError`, `ValueError`, `sailstab.NumericalError`, `OSError`,
//! `KeyboardInterrupt`).
//!
//! A message names the request's fields by their names ([`field`],
//! [`field_is`]), never by a front end's spelling of them: each front end
//! spells them its own way ([`AppError::message_as`]: `--ic-points 1` on
//! the command line, `ic_points=1` in Python), and the plain spelling
//! (`Display`, [`AppError::message`]) is the field's name.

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
    #[error("{}", plain(.0))]
    Usage(String),
    /// A name the sail or the command does not have (a parameter, a state
    /// component): Python's `TypeError` for a keyword argument.
    #[error("{}", plain(message))]
    UnknownName { name: String, message: String },
    /// A computation failed on valid input.
    #[error("{}", plain(.0))]
    Numerical(String),
    /// Reading or writing a file failed once begun.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The caller asked the work to stop ([`crate::work::Work::cancel`]).
    #[error("interrupted")]
    Cancelled,
}

/// Where a message names a request's field `name`: spelled by each front
/// end its own way ([`AppError::message_as`]).
pub fn field(name: &str) -> String {
    format!("{OPEN}{name}{CLOSE}")
}

/// Where a message names a request's field `name` with the value given
/// for it (`--ic-points 1`, `ic_points=1`).
pub fn field_is(name: &str, value: impl std::fmt::Display) -> String {
    format!("{OPEN}{name}{IS}{value}{CLOSE}")
}

/// A front end's spelling of a field and, where the message gives one, its
/// value.
pub type Spelling<'a> = &'a dyn Fn(&str, Option<&str>) -> String;

const OPEN: char = '\u{1}';
const IS: char = '\u{3}';
const CLOSE: char = '\u{2}';

/// `message` with each field named in it spelled by `spelling`.
pub fn spell(message: &str, spelling: Spelling) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(i) = rest.find(OPEN) {
        out.push_str(&rest[..i]);
        let after = &rest[i + OPEN.len_utf8()..];
        let Some(j) = after.find(CLOSE) else {
            out.push_str(after);
            return out;
        };
        let marked = &after[..j];
        out.push_str(&match marked.split_once(IS) {
            Some((name, value)) => spelling(name, Some(value)),
            None => spelling(marked, None),
        });
        rest = &after[j + CLOSE.len_utf8()..];
    }
    out.push_str(rest);
    out
}

/// The plain spelling: a field's name, `name = value` with its value.
pub fn plain_spelling(name: &str, value: Option<&str>) -> String {
    match value {
        Some(v) => format!("{name} = {v}"),
        None => name.to_string(),
    }
}

fn plain(message: &str) -> String {
    spell(message, &plain_spelling)
}

impl AppError {
    /// The one-line message, its fields plainly named: the lines of the
    /// error joined by `; `.
    pub fn message(&self) -> String {
        self.message_as(&plain_spelling)
    }

    /// The same error with its fields spelled by `spelling` (for a front
    /// end that rewrites the message further).
    pub fn spelled(self, spelling: Spelling) -> AppError {
        match self {
            AppError::Usage(m) => AppError::Usage(spell(&m, spelling)),
            AppError::Numerical(m) => AppError::Numerical(spell(&m, spelling)),
            AppError::UnknownName { name, message } => AppError::UnknownName {
                name,
                message: spell(&message, spelling),
            },
            other => other,
        }
    }

    /// The one-line message with its fields spelled by `spelling`.
    pub fn message_as(&self, spelling: Spelling) -> String {
        let raw = match self {
            AppError::Usage(m) | AppError::Numerical(m) => m.clone(),
            AppError::UnknownName { message, .. } => message.clone(),
            other => other.to_string(),
        };
        spell(&raw, spelling)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_spelled_by_each_front_end() {
        let e = usage(format!(
            "{}: at least 2, with {}",
            field_is("ic_points", 1),
            field("t_end")
        ));
        let cli = |n: &str, v: Option<&str>| {
            let f = format!("--{}", n.replace('_', "-"));
            v.map_or(f.clone(), |v| format!("{f} {v}"))
        };
        assert_eq!(
            e.message_as(&cli),
            "--ic-points 1: at least 2, with --t-end"
        );
        assert_eq!(e.message(), "ic_points = 1: at least 2, with t_end");
        assert_eq!(e.to_string(), e.message());
        // Text without fields, and an unclosed marker, pass through.
        assert_eq!(spell("no fields", &cli), "no fields");
        assert_eq!(spell("a \u{1}b", &cli), "a b");
    }
}
