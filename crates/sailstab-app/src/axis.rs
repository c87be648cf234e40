//! A swept parameter as a request states it ([`AxisRequest`]: a name, two
//! ends, a number of points and their spacing) and as a sweep runs it
//! ([`Axis`]: checked against the sail, its values on the one grid of
//! [`sailstab_model::grid`]).

use crate::error::{field, field_is, usage, AppError};
use crate::sail::SailRequest;
use crate::work::{too_many, MAX_POINTS};
pub use sailstab_model::grid::Spacing;
use sailstab_model::grid::{spaced, GridError};
use sailstab_sails::any::canonical_name;
use serde::{Deserialize, Serialize};

/// A swept parameter: `points` values of `name` from `from` to `to`, ends
/// included.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisRequest {
    pub name: String,
    pub from: f64,
    pub to: f64,
    pub points: usize,
    pub spacing: Spacing,
}

impl AxisRequest {
    /// The number of points of `table`, `trace` and `map` axes when none is
    /// given.
    pub const POINTS: usize = 101;
}

/// The range of a varied parameter (an ensemble's, an optimisation's):
/// `name` from `from` to `to`, spaced evenly in the value or its logarithm.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeRequest {
    pub name: String,
    pub from: f64,
    pub to: f64,
    pub spacing: Spacing,
}

/// A checked axis: the parameter's one spelling, its values and spacing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub name: String,
    pub values: Vec<f64>,
    pub spacing: Spacing,
}

impl AxisRequest {
    /// The axis, checked: the sail must have the parameter, the request
    /// must not set it (or its other form: `phi` and `phi_ratio`), and the
    /// spacing must make sense. `p` is the axis' field prefix in messages
    /// (`x` for `x_from`).
    pub fn resolve(&self, p: &str, sail: &SailRequest) -> Result<Axis, AppError> {
        let spec = sail.spec();
        let name = canonical_name(self.name.trim());
        let info = spec.param(&name).ok_or_else(|| {
            let known: Vec<&str> = spec.params().iter().map(|q| q.name.as_ref()).collect();
            usage(format!(
                "{}: the {} sail has no such parameter (its parameters: {})",
                field_is(p, &self.name),
                spec.name(),
                known.join(", ")
            ))
        })?;
        if let Some(given) = sail.sets(&info.name) {
            return Err(usage(format!(
                "{} conflicts with {}: the swept parameter takes the sweep's values",
                sail.quoted(given),
                field_is(p, &name)
            )));
        }
        let values = grid(p, self.from, self.to, self.points, self.spacing)?;
        Ok(Axis {
            name,
            values,
            spacing: self.spacing,
        })
    }
}

/// [`spaced`] with its errors in the fields' words (`p` their prefix); at
/// most [`MAX_POINTS`] points, checked before anything is allocated; one
/// point only where both ends are the same (one point of a range would
/// drop its other end).
pub fn grid(p: &str, from: f64, to: f64, n: usize, spacing: Spacing) -> Result<Vec<f64>, AppError> {
    if n > MAX_POINTS {
        return Err(too_many(
            &field_is(&format!("{p}_points"), n),
            n as u128,
            MAX_POINTS,
            200,
        ));
    }
    // One point of a range would silently drop its other end.
    let f = |suffix: &str| field(&format!("{p}_{suffix}"));
    let (from_is, to_is) = (
        field_is(&format!("{p}_from"), from),
        field_is(&format!("{p}_to"), to),
    );
    if n == 1 && from != to && from.is_finite() && to.is_finite() {
        return Err(usage(format!(
            "{} is one point, but {from_is} {to_is} is a range: \
             give 2 points or more, or the same value to both",
            field_is(&format!("{p}_points"), 1)
        )));
    }
    spaced(from, to, n, spacing).map_err(|e| {
        usage(match e {
            GridError::NoPoints => format!("{} must be at least 1", f("points")),
            GridError::NotFinite { .. } => format!("{from_is} and {to_is} must be finite"),
            GridError::NotPositive { .. } => {
                format!("{} needs positive bounds, got {from_is} {to_is}", f("log"))
            }
            GridError::Empty(_) => {
                format!(
                    "{} and {} are both {from}: nothing to sweep",
                    f("from"),
                    f("to")
                )
            }
            other => format!("{}: {other}", field(p)),
        })
    })
}
