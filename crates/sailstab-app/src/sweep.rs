//! The tracked roots along a swept parameter (`sailstab-trace`), shared by
//! `table`, `trace` and the figures.

use crate::axis::Axis;
use crate::error::AppError;
use crate::work::Work;
use num_complex::Complex64;
use sailstab_model::any::{CharPolyRoute, SailSpec};
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::{approximate_roots_from, RootParams};
use sailstab_trace::track::{track_parallel, TrackParams, Tracked};

/// Values per piece of a sweep: each piece is tracked on its own, from a
/// cold start at its first value, and the pieces are stitched at shared end
/// points.
const PIECE: usize = 1 << 17;

/// The characteristic polynomial with parameter `name` at `v`; a value
/// outside the model's valid region is bad input, named with the value.
pub fn poly_at(base: &SailSpec, name: &str, v: f64) -> Result<Vec<f64>, AppError> {
    let at = format!("at {name} = {v}");
    let sail = base
        .with(name, v)
        .and_then(|s| s.resolve())
        .map_err(|e| AppError::from(e).at(&at))?;
    sail.char_poly(CharPolyRoute::Default)
        .map_err(|e| AppError::from(e).at(&at))
}

/// Runs the sweep: every branch tracked, in pieces of [`PIECE`] values run
/// in parallel and stitched at the shared end points, so that the output is
/// the same whatever the number of threads. The tracked values are
/// converged approximations ([`approximate_roots_from`]: Newton from each
/// label's prediction where disjoint inclusion discs prove it found every
/// root, else Aberth): a table carries no radii (`eig`, `roots` and the
/// refined `trace` events use the guaranteed route).
pub fn sweep(base: &SailSpec, axis: &Axis, work: &Work) -> Result<Tracked, AppError> {
    let steps = work.steps(axis.values.len(), "points");
    let params = RootParams::default();
    let name = axis.name.as_str();
    // Along Γ the polynomial is A + ΓB (checked): one axpy per point instead
    // of resolving the model.
    let pencil = match name {
        "gamma" => Some(base.gamma_pencil()?),
        _ => None,
    };
    let poly_at_v = |v: f64| -> Result<Vec<f64>, AppError> {
        match &pencil {
            Some((p0, b)) if v >= 0.0 => Ok(p0.iter().zip(b).map(|(x, y)| x + v * y).collect()),
            _ => poly_at(base, name, v),
        }
    };
    let roots_at = |v: f64, start: Option<&[Complex64]>| -> Result<Vec<Complex64>, AppError> {
        work.check()?;
        steps.advance(1);
        let poly = Poly::from_vec(poly_at_v(v)?)?;
        approximate_roots_from(&poly, start, &params)
            .map_err(|e| AppError::from(e).at(&format!("at {name} = {v}")))
    };
    let pieces = axis.values.len().div_ceil(PIECE);
    track_parallel(&axis.values, roots_at, &TrackParams::default(), pieces)
}
