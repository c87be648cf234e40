//! Errors of the model crate: one enum per concern, each naming the offending
//! quantity, its value and what was allowed.

use std::borrow::Cow;
use thiserror::Error;

/// A parameter outside its allowed range.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ParamError {
    /// A parameter is NaN or infinite.
    #[error("parameter {name} = {value} is not a finite number")]
    NotFinite { name: Cow<'static, str>, value: f64 },
    /// A parameter lies outside its allowed range.
    #[error("parameter {name} = {value} is outside the allowed range {range}")]
    OutOfRange {
        name: Cow<'static, str>,
        value: f64,
        range: Cow<'static, str>,
    },
    /// A relative parameter (φ/φ_min, k/k_min) was given for a model that has
    /// no such minimum.
    #[error("{name} is not defined for the {model} model ({why})")]
    NoRelativeForm {
        name: &'static str,
        model: String,
        why: &'static str,
    },
    /// A parameter name the model does not have.
    #[error("{name} does not apply to the {model} sail (its parameters: {known})")]
    NotAParameter {
        name: String,
        model: String,
        known: String,
    },
    /// A model name the library does not have.
    #[error("unknown model '{0}' (known: {1})")]
    UnknownModel(String, String),
    /// A question the model cannot answer (no damping, no spring constant).
    #[error("{0}")]
    NotApplicable(String),
    /// Values that do not fit the design (a number of coordinates or of
    /// parameter values it does not have).
    #[error("{0}")]
    Arity(String),
    /// A design's start point where a formula is not finite or a validity
    /// condition fails.
    #[error("{0}")]
    InvalidStart(String),
    /// A design's mass matrix singular at its start point.
    #[error(
        "the mass matrix is singular at the start point {at} (condition number {condition:e}): \
         some combination of coordinates moves no mass"
    )]
    SingularMass { at: String, condition: f64 },
    /// A preset name that `data/presets.json` does not hold.
    #[error("unknown preset '{0}' (known: {1})")]
    UnknownPreset(String, String),
    /// A preset that sets parameters of another model.
    #[error("preset '{preset}' is for the {model} model")]
    PresetModel { preset: String, model: String },
}

/// A state outside the region where a model's equations of motion hold.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum StateError {
    /// A state component is NaN or infinite.
    #[error("state component {name} = {value} is not a finite number")]
    NotFinite { name: String, value: f64 },
    /// The state violates the model's validity condition.
    #[error(
        "state outside the model's validity region: {condition} ({label}) fails, value {value}"
    )]
    Invalid {
        condition: &'static str,
        label: &'static str,
        value: f64,
    },
    /// The state violates a design file's validity condition.
    #[error("state outside the design's validity region: {condition} fails, value {value}")]
    Design { condition: String, value: f64 },
}

/// Failure of a numerical procedure of the model crate.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ModelError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(transparent)]
    State(#[from] StateError),
    /// Newton's method for the equilibrium did not converge.
    #[error("equilibrium Newton solve did not converge after {iterations} iterations (residual {residual:e})")]
    EquilibriumNoConvergence { iterations: usize, residual: f64 },
    /// Newton's method for the equilibrium stalled where its full step
    /// leaves the validity region: the equilibrium lies outside it, or
    /// beyond a part of it that the search cannot cross.
    #[error("the equilibrium search stalls at the edge of the validity region (its Newton step leaves it: {0})")]
    EquilibriumOutside(StateError),
    /// The Newton Jacobian of the equilibrium equations is singular.
    #[error("equilibrium Newton solve met a singular Jacobian at iteration {iteration}")]
    EquilibriumSingular { iteration: usize },
    /// The cyclic coordinate y is not decoupled in the Jacobian, so the trivial
    /// factor λ² cannot be split off exactly.
    #[error(
        "the Jacobian does not decouple the cyclic coordinate y (entry ({row}, {col}) = {value:e})"
    )]
    NotCyclic { row: usize, col: usize, value: f64 },
    /// The characteristic polynomial is not affine in a parameter where
    /// the method relies on it.
    #[error("the characteristic polynomial is not affine in {0} here")]
    NotAffine(&'static str),
    /// Something evaluated to NaN or infinity.
    #[error("{what} is not finite")]
    NonFinite { what: &'static str },
    /// No rigorous enclosure of the characteristic polynomial (module
    /// `enclosure`): why.
    #[error("the characteristic polynomial cannot be enclosed: {0}")]
    NotEnclosed(&'static str),
}

/// Checks that `value` is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::NotFinite {
            name: name.into(),
            value,
        })
    }
}

/// Checks that `value` is finite and satisfies `ok`, else names `range`.
pub(crate) fn in_range(
    name: &'static str,
    value: f64,
    range: &'static str,
    ok: impl Fn(f64) -> bool,
) -> Result<f64, ParamError> {
    let value = finite(name, value)?;
    if ok(value) {
        Ok(value)
    } else {
        Err(ParamError::OutOfRange {
            name: name.into(),
            value,
            range: range.into(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_parameter_value_and_range() {
        let e = in_range("epsilon", 1.5, "(0, 1)", |e| e > 0.0 && e < 1.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "parameter epsilon = 1.5 is outside the allowed range (0, 1)"
        );
        let e = finite("k", f64::NAN).unwrap_err();
        assert_eq!(e.to_string(), "parameter k = NaN is not a finite number");
    }
}
