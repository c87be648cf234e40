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

use crate::args::TraceArgs;
use crate::error::CliError;
use crate::output::{count, emit, Report};
use crate::sail::spec;
use crate::sweep::{poly_at, sweep, AxisFlags};
use num_complex::Complex64;
use sailstab_model::any::{AnySail, CharPolyRoute, ParamValues, SailSpec};
use sailstab_model::modes::petermann_factor;
use sailstab_poly::poly::Poly;
use sailstab_trace::events::{find_events, Detail, Event, EventError, EventParams};
use serde::Serialize;
use std::fmt;

/// Relative offsets from t_EP at which the Petermann factor is measured.
const OFFSETS: [f64; 2] = [1e-4, 1e-6];

/// λ as JSON.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct LambdaJson {
    pub im: f64,
    pub re: f64,
}

impl From<Complex64> for LambdaJson {
    fn from(z: Complex64) -> Self {
        LambdaJson { im: z.im, re: z.re }
    }
}

/// Petermann factors either side of an EP and their scaling exponents.
#[derive(Debug, Clone, Serialize)]
pub struct Petermann {
    pub above: [f64; 2],
    pub below: [f64; 2],
    pub exponent_above: f64,
    pub exponent_below: f64,
    pub offsets: [f64; 2],
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct BelowAbove {
    pub above: f64,
    pub below: f64,
}

/// The fields of one kind of event.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum EventDetail {
    ExceptionalPoint {
        direction: &'static str,
        petermann: Petermann,
        splitting_exponent: BelowAbove,
    },
    Coalescence {
        distance: f64,
        relative_distance: f64,
    },
    StabilityChange {
        direction: &'static str,
        marginal_side: bool,
    },
}

/// One event as reported.
#[derive(Debug, Clone, Serialize)]
pub struct EventJson {
    pub branches: Vec<String>,
    pub kind: &'static str,
    pub lambda: LambdaJson,
    pub parameter: String,
    pub residual: f64,
    pub value: f64,
    #[serde(flatten)]
    pub detail: EventDetail,
}

/// The report of `sailstab trace`.
#[derive(Debug, Clone, Serialize)]
pub struct TraceReport {
    pub events: Vec<EventJson>,
    /// With `--dimensional`: `value`, `lambda` and `distance` are in SI
    /// units.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub units: Option<Units>,
    pub from: f64,
    pub model: &'static str,
    pub over: String,
    pub params: ParamValues,
    pub points: usize,
    pub to: f64,
}

/// The SI units of a `--dimensional` trace.
#[derive(Debug, Clone, Serialize)]
pub struct Units {
    /// `lambda` and `distance`: real parts in 1/s, imaginary in rad/s.
    pub lambda: &'static str,
    /// The time unit t_s, s, that divides them.
    pub t_s: f64,
    /// The unit of `value` (k or Γ), none for a dimensionless parameter.
    pub value: Option<&'static str>,
}

impl Units {
    /// Converts the events into SI units.
    fn new(sail: &AnySail, over: &str, events: &mut [EventJson]) -> Units {
        let s = sail.si_scales();
        let (value, factor) = match over {
            "k" => (Some(s.k_unit), s.k_s),
            "gamma" => (Some(s.gamma_unit), s.gamma_s),
            _ => (None, 1.0),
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
            lambda: "1/s (real part), rad/s (imaginary part)",
            t_s: s.t_s,
            value,
        }
    }
}

/// The Petermann factor at `over` = `v` of the eigenvalue nearest `lambda`.
fn petermann_at(base: &SailSpec, over: &str, v: f64, lambda: Complex64) -> Result<f64, CliError> {
    let sail = base.with(over, v)?.resolve()?;
    let roots = Poly::new(&sail.char_poly(CharPolyRoute::Default)?)?.roots()?;
    let nearest = roots
        .nearest(lambda)
        .ok_or_else(|| CliError::Numerical("no eigenvalues".into()))?;
    petermann_factor(&sail.jacobian()?, nearest.value())
        .ok_or_else(|| CliError::Numerical(format!("no eigenvectors at {over} = {v}")))
}

/// Petermann factors either side of an EP, and their scaling exponents.
fn petermann(base: &SailSpec, over: &str, e: &Event) -> Result<Petermann, CliError> {
    let at = |dir: f64, h: f64| {
        let v = e.value + dir * h * e.value.abs().max(f64::MIN_POSITIVE);
        petermann_at(base, over, v, e.lambda)
    };
    let side = |dir: f64| -> Result<[f64; 2], CliError> {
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

fn event_json(base: &SailSpec, over: &str, e: &Event) -> Result<EventJson, CliError> {
    let detail = match e.detail {
        Detail::ExceptionalPoint {
            to_real,
            splitting_exponent: [below, above],
        } => EventDetail::ExceptionalPoint {
            direction: if to_real {
                "complex_to_real"
            } else {
                "real_to_complex"
            },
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
            },
            marginal_side: marginal,
        },
    };
    Ok(EventJson {
        branches: e
            .branches
            .iter()
            .map(|b| format!("lambda{}", b + 1))
            .collect(),
        kind: e.kind(),
        lambda: e.lambda.into(),
        parameter: over.to_string(),
        residual: e.residual,
        value: e.value,
        detail,
    })
}

impl fmt::Display for TraceReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let over = &self.over;
        let units = match &self.units {
            None => "non-dimensional, Appendix C scales".to_string(),
            Some(u) => format!(
                "SI: lambda in {}{}",
                u.lambda,
                u.value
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

impl Report for TraceReport {}

/// Runs `sailstab trace`.
pub fn run(a: &TraceArgs) -> Result<(), CliError> {
    let (format, sink) = a.out.prepare::<TraceReport>("trace")?;
    emit(&compute(a)?, format, sink)
}

/// The events the flags ask for.
pub fn compute(a: &TraceArgs) -> Result<TraceReport, CliError> {
    let d = a.coalescence_distance;
    if !(d.is_finite() && d > 0.0) {
        return Err(CliError::Usage(format!(
            "--coalescence-distance {d} must be finite and positive"
        )));
    }
    let base = spec(&a.sail)?;
    let sail = base.resolve()?;
    let axis = AxisFlags::from(&a.x).resolve(&base, &a.sail)?;
    let tracked = sweep(&base, &axis)?;
    let params = EventParams {
        coalescence_distance: d,
    };
    let over = axis.name.as_str();
    let events =
        find_events(&tracked, |v| poly_at(&base, over, v), &params).map_err(|e| match e {
            EventError::Family(c) => c,
            other => CliError::Numerical(other.to_string()),
        })?;
    let mut events = events
        .iter()
        .map(|e| event_json(&base, over, e))
        .collect::<Result<Vec<_>, _>>()?;
    let units = a.dimensional.then(|| Units::new(&sail, over, &mut events));
    Ok(TraceReport {
        events,
        units,
        from: a.x.from,
        model: sail.name(),
        over: axis.name.clone(),
        params: sail.values(),
        points: a.x.points,
        to: a.x.to,
    })
}
