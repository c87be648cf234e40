//! `sailstab trace`: sweep one parameter and report the events along it
//! ([`sailstab_trace::events`]), each refined to full precision.
//!
//! JSON: `{"model", "params", "over", "from", "to", "points", "events":
//! [{"kind", "parameter", "value", "lambda": {"re", "im"}, "branches",
//! "residual", …}]}` with, by kind,
//! - `exceptional_point`: `"direction"` (`complex_to_real` or
//!   `real_to_complex` as the parameter grows), `"splitting_exponent":
//!   {"below", "above"}` (½ for a square-root branch point) and
//!   `"petermann": {"offsets", "below", "above", "exponent_below",
//!   "exponent_above"}`: the Petermann factor of the Jacobian's eigenvalue
//!   nearest the EP at relative offsets 1e-4 and 1e-6 on each side, and its
//!   scaling exponent (−1: K ∝ 1/|t − t_EP|, the eigenvectors merge);
//! - `coalescence`: `"distance"` and `"relative_distance"` at the closest
//!   approach;
//! - `stability_change`: `"direction"` (`destabilising` or `stabilising`)
//!   and `"marginal_side"` (one side has roots on the imaginary axis; see
//!   [`Detail::StabilityChange`] for the precision of such an end).
//!
//! Branch labels are those of `sailstab table` for the same sweep.

use crate::analysis::LambdaJson;
use crate::axis::{Axis, AxisRequest, Spacing};
use crate::document::{count, Document};
use crate::error::{field_is, numerical, usage, AppError};
use crate::sail::SailRequest;
use crate::sweep::{poly_at, sweep};
use crate::units::si_factor;
use crate::work::Work;
use num_complex::Complex64;
use sailstab_model::modes::petermann_factor;
use sailstab_poly::poly::Poly;
use sailstab_sails::any::{AnySail, CharPolyRoute, ParamValues, SailSpec};
use sailstab_trace::events::{find_events, Detail, Event, EventError, EventParams};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Relative offsets from t_EP at which the Petermann factor is measured.
const OFFSETS: [f64; 2] = [1e-4, 1e-6];

/// `sailstab trace`: the events along one swept parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceRequest {
    pub sail: SailRequest,
    pub x: Axis,
    /// The ends and number of points as given.
    pub from: f64,
    pub to: f64,
    pub points: usize,
    /// Two complex pairs coalesce where their distance, relative to their
    /// size, has a local minimum below this.
    pub coalescence_distance: f64,
    /// In SI units instead, from Appendix C's nominal sail.
    pub dimensional: bool,
}

impl TraceRequest {
    /// The default [`TraceRequest::coalescence_distance`].
    pub const COALESCENCE_DISTANCE: f64 = 0.05;

    /// The request, checked: the axis against the sail, the distance
    /// positive.
    pub fn new(
        sail: SailRequest,
        x: &AxisRequest,
        coalescence_distance: Option<f64>,
        dimensional: bool,
    ) -> Result<Self, AppError> {
        let d = coalescence_distance.unwrap_or(Self::COALESCENCE_DISTANCE);
        if !(d.is_finite() && d > 0.0) {
            return Err(usage(format!(
                "{} must be finite and positive",
                field_is("coalescence_distance", d)
            )));
        }
        let axis = x.resolve("x", &sail)?;
        Ok(TraceRequest {
            sail,
            x: axis,
            from: x.from,
            to: x.to,
            points: x.points,
            coalescence_distance: d,
            dimensional,
        })
    }
}

/// Petermann factors either side of an EP and their scaling exponents.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Petermann {
    pub above: [f64; 2],
    pub below: [f64; 2],
    pub exponent_above: f64,
    pub exponent_below: f64,
    pub offsets: [f64; 2],
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BelowAbove {
    pub above: f64,
    pub below: f64,
}

/// The fields of one kind of event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum EventDetail {
    ExceptionalPoint {
        direction: String,
        petermann: Petermann,
        splitting_exponent: BelowAbove,
    },
    Coalescence {
        distance: f64,
        relative_distance: f64,
    },
    StabilityChange {
        direction: String,
        marginal_side: bool,
    },
}

/// One event as reported.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventJson {
    pub branches: Vec<String>,
    pub kind: String,
    pub lambda: LambdaJson,
    pub parameter: String,
    pub residual: f64,
    pub value: f64,
    #[serde(flatten)]
    pub detail: EventDetail,
}

/// The document of `sailstab trace`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceDocument {
    pub events: Vec<EventJson>,
    /// With `--dimensional`: `value`, `lambda` and `distance` are in SI
    /// units.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<Units>,
    pub from: f64,
    pub model: String,
    pub over: String,
    pub params: ParamValues,
    pub points: usize,
    #[serde(default)]
    pub spacing: Spacing,
    pub to: f64,
}

/// The SI units of a `--dimensional` trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Units {
    /// `lambda` and `distance`: real parts in 1/s, imaginary in rad/s.
    pub lambda: String,
    /// The time unit t_s, s, that divides them.
    pub t_s: f64,
    /// The unit of `value` (k or Γ), none for a dimensionless parameter.
    pub value: Option<String>,
}

impl Units {
    /// Converts the events into SI units.
    fn new(sail: &AnySail, over: &str, events: &mut [EventJson]) -> Units {
        let s = sail.si_scales();
        let (factor, value) = match si_factor(sail, over) {
            Some((f, u)) => (f, Some(u)),
            None => (1.0, None),
        };
        for e in events {
            e.value *= factor;
            e.lambda = LambdaJson {
                im: e.lambda.im / s.t_s,
                re: e.lambda.re / s.t_s,
            };
            if let EventDetail::Coalescence { distance, .. } = &mut e.detail {
                *distance /= s.t_s;
            }
        }
        Units {
            lambda: "1/s (real part), rad/s (imaginary part)".into(),
            t_s: s.t_s,
            value,
        }
    }
}

/// The Petermann factor at `over` = `v` of the eigenvalue nearest `lambda`.
fn petermann_at(base: &SailSpec, over: &str, v: f64, lambda: Complex64) -> Result<f64, AppError> {
    let sail = base.with(over, v)?.resolve()?;
    let roots = Poly::new(&sail.char_poly(CharPolyRoute::Default)?)?.roots()?;
    let nearest = roots
        .nearest(lambda)
        .ok_or_else(|| numerical("no eigenvalues"))?;
    petermann_factor(&sail.jacobian()?, nearest.value())
        .ok_or_else(|| numerical(format!("no eigenvectors at {over} = {v}")))
}

/// Petermann factors either side of an EP, and their scaling exponents.
fn petermann(base: &SailSpec, over: &str, e: &Event) -> Result<Petermann, AppError> {
    let at = |dir: f64, h: f64| {
        let v = e.value + dir * h * e.value.abs().max(f64::MIN_POSITIVE);
        petermann_at(base, over, v, e.lambda)
    };
    let side = |dir: f64| -> Result<[f64; 2], AppError> {
        Ok([at(dir, OFFSETS[0])?, at(dir, OFFSETS[1])?])
    };
    let (below, above) = (side(-1.0)?, side(1.0)?);
    let exponent = |k: [f64; 2]| (k[0] / k[1]).ln() / (OFFSETS[0] / OFFSETS[1]).ln();
    Ok(Petermann {
        above,
        below,
        exponent_above: exponent(above),
        exponent_below: exponent(below),
        offsets: OFFSETS,
    })
}

fn event_json(base: &SailSpec, over: &str, e: &Event) -> Result<EventJson, AppError> {
    let detail = match e.detail {
        Detail::ExceptionalPoint {
            to_real,
            splitting_exponent: [below, above],
        } => EventDetail::ExceptionalPoint {
            direction: if to_real {
                "complex_to_real"
            } else {
                "real_to_complex"
            }
            .into(),
            petermann: petermann(base, over, e)?,
            splitting_exponent: BelowAbove { above, below },
        },
        Detail::Coalescence { distance, relative } => EventDetail::Coalescence {
            distance,
            relative_distance: relative,
        },
        Detail::StabilityChange {
            destabilising,
            marginal,
        } => EventDetail::StabilityChange {
            direction: if destabilising {
                "destabilising"
            } else {
                "stabilising"
            }
            .into(),
            marginal_side: marginal,
        },
    };
    Ok(EventJson {
        branches: e
            .branches
            .iter()
            .map(|b| format!("lambda{}", b + 1))
            .collect(),
        kind: e.kind().into(),
        lambda: e.lambda.into(),
        parameter: over.to_string(),
        residual: e.residual,
        value: e.value,
        detail,
    })
}

impl fmt::Display for TraceDocument {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let over = &self.over;
        let units = match &self.units {
            None => "non-dimensional, Appendix C scales".to_string(),
            Some(u) => format!(
                "SI: lambda in {}{}",
                u.lambda,
                u.value
                    .as_deref()
                    .map_or(String::new(), |x| format!(", {over} in {x}"))
            ),
        };
        writeln!(
            f,
            "{} along {over} ({units})",
            count(self.events.len(), "event")
        )?;
        for e in &self.events {
            write!(
                f,
                "  {:<18} {over} = {:.16e}  lambda = {:.12e} {:+.12e}i  {}  residual {:.1e}",
                e.kind,
                e.value,
                e.lambda.re,
                e.lambda.im,
                e.branches.join(","),
                e.residual,
            )?;
            match &e.detail {
                EventDetail::ExceptionalPoint {
                    direction,
                    petermann,
                    splitting_exponent,
                } => write!(
                    f,
                    "  {direction}  splitting exponent {:.4}/{:.4}, Petermann exponent {:.3}/{:.3}",
                    splitting_exponent.below,
                    splitting_exponent.above,
                    petermann.exponent_below,
                    petermann.exponent_above,
                )?,
                EventDetail::Coalescence { distance, .. } => {
                    write!(f, "  distance {distance:.3e}")?
                }
                EventDetail::StabilityChange { direction, .. } => write!(f, "  {direction}")?,
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

impl Document for TraceDocument {}

/// The events the request asks for.
pub fn trace(r: &TraceRequest, work: &Work) -> Result<TraceDocument, AppError> {
    let base = r.sail.spec();
    let sail = r.sail.sail()?;
    let tracked = sweep(base, &r.x, work)?;
    let params = EventParams {
        coalescence_distance: r.coalescence_distance,
    };
    let over = r.x.name.as_str();
    let events =
        find_events(&tracked, |v| poly_at(base, over, v), &params).map_err(|e| match e {
            EventError::Family(c) => c,
            other => numerical(other.to_string()),
        })?;
    let mut events = events
        .iter()
        .map(|e| event_json(base, over, e))
        .collect::<Result<Vec<_>, _>>()?;
    let units = r.dimensional.then(|| Units::new(&sail, over, &mut events));
    Ok(TraceDocument {
        events,
        units,
        from: r.from,
        model: sail.name().to_string(),
        over: over.to_string(),
        params: sail.values(),
        points: r.points,
        spacing: r.x.spacing,
        to: r.to,
    })
}

/// An event as a figure marks it: where, and of which kind.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    pub value: f64,
    pub kind: String,
}

/// The events along a table's sweep ([`find_events`] on its tracked
/// branches, without the Petermann factors), for a figure to mark; `base`
/// and `over` give the polynomial at a value of the swept parameter.
pub fn marks(
    base: &SailSpec,
    over: &str,
    tracked: &sailstab_trace::track::Tracked,
) -> Result<Vec<Mark>, AppError> {
    let params = EventParams {
        coalescence_distance: TraceRequest::COALESCENCE_DISTANCE,
    };
    let events =
        find_events(tracked, |v| poly_at(base, over, v), &params).map_err(|e| match e {
            EventError::Family(c) => c,
            other => numerical(other.to_string()),
        })?;
    Ok(events
        .iter()
        .map(|e| Mark {
            value: e.value,
            kind: e.kind().into(),
        })
        .collect())
}
