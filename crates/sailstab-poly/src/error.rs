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
    /// The roots cannot be bounded in double precision: evaluating p near
    /// them overflows (coefficients or roots beyond about 1e150 in range).
    #[error("the roots cannot be bounded in double precision (evaluation overflows); rescale the polynomial")]
    OutOfRange,
    /// The companion matrix's eigenvalue solver failed.
    #[error("the companion-matrix eigenvalue solver failed")]
    CompanionFailed,
    /// Error bounds given for a different number of coefficients.
    #[error("{errors} error bounds for {coefficients} coefficients")]
    ErrorsLength { coefficients: usize, errors: usize },
    /// An error bound is negative or not finite.
    #[error("error bound {index} is {value}, not a finite non-negative number")]
    BadError { index: usize, value: f64 },
    /// The leading coefficient's error reaches its modulus: the degree is
    /// not certain.
    #[error("the leading coefficient's error bound reaches its modulus (the degree is uncertain)")]
    UncertainDegree,
    /// An iteration did not converge.
    #[error("{method} did not converge within {iterations} iterations")]
    NoConvergence {
        method: &'static str,
        iterations: usize,
    },
}
