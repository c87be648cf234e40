//! Errors of the polynomial crate.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PolyError {
    /// No coefficients at all.
    #[error("the polynomial has no coefficients")]
    Empty,
    /// Every coefficient is zero: the zero polynomial has no roots to find.
    #[error("every coefficient is zero")]
    AllZero,
    /// A coefficient is NaN or infinite.
    #[error("coefficient {index} (of the descending list) is {value}, not a finite number")]
    NonFinite { index: usize, value: f64 },
    /// An iteration did not converge.
    #[error("{method} did not converge within {iterations} iterations")]
    NoConvergence {
        method: &'static str,
        iterations: usize,
    },
}
