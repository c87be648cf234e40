//! Parameters given absolutely or relative to the paper's minima.

use serde::{Deserialize, Serialize};

/// A parameter given either as an absolute value or as a multiple of the
/// minimum the paper derives for it (φ/φ_min, k/k_min).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Value {
    /// The value itself, in non-dimensional units.
    Absolute(f64),
    /// A multiple of the parameter's minimum (φ_min or k_min).
    Ratio(f64),
}

impl Value {
    /// Resolves against `min`, returning the absolute value.
    pub fn resolve(self, min: f64) -> f64 {
        match self {
            Value::Absolute(v) => v,
            Value::Ratio(r) => r * min,
        }
    }
}

/// The interval (0, π/2) that angles such as φ must lie in.
pub const HALF_PI: f64 = std::f64::consts::FRAC_PI_2;

/// A number that may be non-finite in a document: JSON writes NaN and ±∞
/// as `null`, read back here as NaN (`#[serde(deserialize_with =
/// "sailstab_model::params::null_as_nan")]`).
pub fn null_as_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    use serde::Deserialize;
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}
