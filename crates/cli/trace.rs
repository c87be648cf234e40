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
use crate::sail::{spec, SailSpec};
use crate::sweep::{poly_at, sweep, values};
use num_complex::Complex64;
use sailstab_model::modes::petermann_factor;
use sailstab_poly::poly::Poly;
use sailstab_trace::events::{find_events, Detail, Event, EventError, EventParams};
use serde_json::{json, Value as Json};
use std::fmt::Write as _;

/// Relative offsets from t_EP at which the Petermann factor is measured.
const OFFSETS: [f64; 2] = [1e-4, 1e-6];

/// The Petermann factor at parameter `v` of the eigenvalue nearest `lambda`.
fn petermann_at(
    base: &SailSpec,
    a: &TraceArgs,
    v: f64,
    lambda: Complex64,
) -> Result<f64, CliError> {
    let sail = base.with(a.sweep.over, v)?.resolve()?;
    let p = Poly::new(&sail.char_poly()?).map_err(|e| CliError::Numerical(e.to_string()))?;
    let roots = p.roots().map_err(|e| CliError::Numerical(e.to_string()))?;
    let nearest = roots
        .roots
        .iter()
        .map(|r| r.value())
        .min_by(|x, y| (x - lambda).norm().total_cmp(&(y - lambda).norm()))
        .ok_or_else(|| CliError::Numerical("no eigenvalues".into()))?;
    petermann_factor(&sail.jacobian()?, nearest).ok_or_else(|| {
        CliError::Numerical(format!("no eigenvectors at {} = {v}", a.sweep.over.name()))
    })
}

/// Petermann factors either side of an EP, and their scaling exponents.
fn petermann(base: &SailSpec, a: &TraceArgs, e: &Event) -> Result<Json, CliError> {
    let at = |dir: f64, h: f64| {
        petermann_at(
            base,
            a,
            e.value + dir * h * e.value.abs().max(f64::MIN_POSITIVE),
            e.lambda,
        )
    };
    let side = |dir: f64| -> Result<[f64; 2], CliError> {
        Ok([at(dir, OFFSETS[0])?, at(dir, OFFSETS[1])?])
    };
    let (below, above) = (side(-1.0)?, side(1.0)?);
    let exponent = |k: [f64; 2]| (k[0] / k[1]).ln() / (OFFSETS[0] / OFFSETS[1]).ln();
    Ok(json!({
        "offsets": OFFSETS, "below": below, "above": above,
        "exponent_below": exponent(below), "exponent_above": exponent(above),
    }))
}

fn event_json(base: &SailSpec, a: &TraceArgs, e: &Event) -> Result<Json, CliError> {
    let mut doc = json!({
        "kind": e.kind(),
        "parameter": a.sweep.over.name(),
        "value": e.value,
        "lambda": {"re": e.lambda.re, "im": e.lambda.im},
        "branches": e.branches.iter().map(|b| format!("lambda{}", b + 1)).collect::<Vec<_>>(),
        "residual": e.residual,
    });
    let extra = match e.detail {
        Detail::ExceptionalPoint {
            to_real,
            splitting_exponent: [below, above],
        } => json!({
            "direction": if to_real { "complex_to_real" } else { "real_to_complex" },
            "splitting_exponent": {"below": below, "above": above},
            "petermann": petermann(base, a, e)?,
        }),
        Detail::Coalescence { distance, relative } => {
            json!({"distance": distance, "relative_distance": relative})
        }
        Detail::StabilityChange {
            destabilising,
            marginal,
        } => json!({
            "direction": if destabilising { "destabilising" } else { "stabilising" },
            "marginal_side": marginal,
        }),
    };
    if let (Some(d), Some(x)) = (doc.as_object_mut(), extra.as_object()) {
        d.extend(x.clone());
    }
    Ok(doc)
}

fn readable(events: &[Json], over: &str) -> String {
    let mut out = format!("{} events along {over}\n", events.len());
    for e in events {
        let num = |k: &str| e[k].as_f64().unwrap_or(f64::NAN);
        let _ = write!(
            out,
            "  {:<18} {over} = {:.16e}  lambda = {:.12e} {:+.12e}i  {}  residual {:.1e}",
            e["kind"].as_str().unwrap_or(""),
            num("value"),
            e["lambda"]["re"].as_f64().unwrap_or(f64::NAN),
            e["lambda"]["im"].as_f64().unwrap_or(f64::NAN),
            e["branches"]
                .as_array()
                .map(|b| b
                    .iter()
                    .filter_map(|x| x.as_str())
                    .collect::<Vec<_>>()
                    .join(","))
                .unwrap_or_default(),
            num("residual"),
        );
        if let Some(d) = e["direction"].as_str() {
            let _ = write!(out, "  {d}");
        }
        if e["splitting_exponent"].is_object() {
            let _ = write!(
                out,
                "  splitting exponent {:.4}/{:.4}, Petermann exponent {:.3}/{:.3}",
                e["splitting_exponent"]["below"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                e["splitting_exponent"]["above"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                e["petermann"]["exponent_below"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                e["petermann"]["exponent_above"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
            );
        }
        if e["distance"].is_number() {
            let _ = write!(out, "  distance {:.3e}", num("distance"));
        }
        out.push('\n');
    }
    out
}

/// Runs `sailstab trace`.
pub fn run(a: &TraceArgs) -> Result<String, CliError> {
    let d = a.coalescence_distance;
    if !(d.is_finite() && d > 0.0) {
        return Err(CliError::Usage(format!(
            "--coalescence-distance {d} must be finite and positive"
        )));
    }
    let values = values(&a.sweep)?;
    let base = spec(&a.sail)?;
    let sail = base.resolve()?;
    let (tracked, model) = sweep(&a.sail, &a.sweep, &values)?;
    let params = EventParams {
        coalescence_distance: d,
    };
    let events =
        find_events(&tracked, |v| poly_at(&base, &a.sweep, v), &params).map_err(|e| match e {
            EventError::Family(c) => c,
            other => CliError::Numerical(other.to_string()),
        })?;
    let docs = events
        .iter()
        .map(|e| event_json(&base, a, e))
        .collect::<Result<Vec<_>, _>>()?;
    if a.json {
        let doc = json!({
            "model": model, "params": sail.params_json(), "over": a.sweep.over.name(),
            "from": a.sweep.from, "to": a.sweep.to, "points": a.sweep.points, "events": docs,
        });
        return Ok(format!("{doc}\n"));
    }
    Ok(readable(&docs, a.sweep.over.name()))
}
