//! The tracked roots along a swept parameter (`sailstab-trace`), shared by
//! `table`, `trace` and the figures.

use crate::axis::Axis;
use crate::error::AppError;
use crate::work::Work;
use num_complex::Complex64;
use sailstab_model::error::ParamError;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::{approximate_roots_from, RootParams};
use sailstab_sails::any::{CharPolyRoute, SailSpec};
use sailstab_trace::track::{track_parallel, TrackParams, Tracked};

/// Values per piece of a sweep: each piece is tracked on its own, from a
/// cold start at its first value, and the pieces are stitched at shared end
/// points.
const PIECE: usize = 1 << 17;

/// The characteristic polynomial with parameter `name` at `v`; a value
/// outside the model's valid region is bad input, named with the value.
pub fn poly_at(base: &SailSpec, name: &str, v: f64) -> Result<Vec<f64>, AppError> {
    point_poly(base, name, v)?
}

/// Whether a parameter error at one point of a sweep is that point's
/// failure (the sail cannot be built there: its start outside the valid
/// region, a singular mass matrix) rather than bad input (a value outside
/// the parameter's range, which the whole request answers for).
pub(crate) fn is_point_failure(e: &ParamError) -> bool {
    matches!(
        e,
        ParamError::InvalidStart(_) | ParamError::SingularMass { .. }
    )
}

/// [`poly_at`] with the point's own failures (no sail there, no
/// equilibrium, a numerical failure) inside: Err(bad input) outside,
/// Ok(Err(why this point failed)) inside.
pub(crate) fn point_poly(
    base: &SailSpec,
    name: &str,
    v: f64,
) -> Result<Result<Vec<f64>, AppError>, AppError> {
    // Formatted only for a failure.
    let at = || format!("at {name} = {v}");
    let sail = match base.with(name, v).and_then(|s| s.resolve()) {
        Ok(s) => s,
        Err(e) if is_point_failure(&e) => return Ok(Err(AppError::from(e).at(&at()))),
        Err(e) => return Err(AppError::from(e).at(&at())),
    };
    Ok(sail
        .char_poly(CharPolyRoute::Default)
        .map_err(|e| AppError::from(e).at(&at())))
}

/// A point of a sweep that could not be computed: its index, its value
/// and why (the message the command would have stopped with).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Failure {
    pub index: usize,
    pub value: f64,
    pub reason: String,
}

/// Runs the sweep and refuses it at its first point that cannot be
/// computed ([`sweep_points`] keeps the others; `trace`, which looks for
/// events between neighbours, needs every point).
pub fn sweep(base: &SailSpec, axis: &Axis, work: &Work) -> Result<Tracked, AppError> {
    let (tracked, failures) = sweep_points(base, axis, work)?;
    match failures.into_iter().next() {
        None => Ok(tracked),
        Some(f) => Err(poly_at(base, &axis.name, f.value)
            .err()
            .unwrap_or(AppError::Numerical(f.reason))),
    }
}

/// Runs the sweep: every branch tracked, in pieces of [`PIECE`] values run
/// in parallel and stitched at the shared end points, so that the output is
/// the same whatever the number of threads. The tracked values are
/// converged approximations ([`approximate_roots_from`]: Newton from each
/// label's prediction where disjoint inclusion discs prove it found every
/// root, else Aberth): a table carries no radii (`eig`, `roots` and the
/// refined `trace` events use the guaranteed route).
///
/// A point where the sail cannot be built or analysed (no equilibrium, a
/// start outside the valid region, a response table left) is a
/// [`Failure`] with NaN roots; the runs of computed points between the
/// failures are tracked on their own, each run's labels matched to the
/// previous run's at its first point by assignment. Err only for an
/// interrupt, or when no point at all can be computed (a numerical
/// failure naming the first point's reason).
pub fn sweep_points(
    base: &SailSpec,
    axis: &Axis,
    work: &Work,
) -> Result<(Tracked, Vec<Failure>), AppError> {
    let params = RootParams::default();
    let name = axis.name.as_str();
    // Along Γ the polynomial is A + ΓB (checked): one axpy per point instead
    // of resolving the model.
    let pencil = match name {
        "gamma" => Some(base.gamma_pencil()?),
        _ => None,
    };
    let point_at_v = |v: f64| -> Result<Result<Vec<f64>, AppError>, AppError> {
        match &pencil {
            Some((p0, b)) if v >= 0.0 => Ok(Ok(p0.iter().zip(b).map(|(x, y)| x + v * y).collect())),
            _ => point_poly(base, name, v),
        }
    };
    // Which points fail: on the Γ pencil none can; elsewhere every point's
    // polynomial is made first, in parallel (the tracking then reuses it).
    let values = &axis.values;
    let made: Option<Vec<Result<Vec<f64>, String>>> = match &pencil {
        Some(_) => None,
        None => {
            use rayon::prelude::*;
            let made = work.steps(values.len(), "points");
            let polys = values
                .par_iter()
                .map(|&v| {
                    work.check()?;
                    made.advance(1);
                    Ok(point_at_v(v)?.map_err(|e| e.message()))
                })
                .collect::<Result<Vec<_>, AppError>>()?;
            Some(polys)
        }
    };
    let mut failures: Vec<Failure> = Vec::new();
    if let Some(polys) = &made {
        for (index, p) in polys.iter().enumerate() {
            if let Err(reason) = p {
                failures.push(Failure {
                    index,
                    value: values[index],
                    reason: reason.clone(),
                });
            }
        }
    }
    // A grid value's index, to reuse its polynomial (a refinement's
    // midpoint has none).
    let index: std::collections::HashMap<u64, usize> = match &made {
        Some(_) => values
            .iter()
            .enumerate()
            .map(|(i, v)| (v.to_bits(), i))
            .collect(),
        None => Default::default(),
    };
    let known = |v: f64| -> Option<&Vec<f64>> {
        let polys = made.as_ref()?;
        polys[*index.get(&v.to_bits())?].as_ref().ok()
    };
    // One bar: the polynomials' where they were made first, else the
    // tracking's.
    let steps = work.steps(if made.is_some() { 0 } else { values.len() }, "points");
    let roots_at = |v: f64, start: Option<&[Complex64]>| -> Result<Vec<Complex64>, AppError> {
        work.check()?;
        // A refinement's midpoint: bad input stays bad input, the point's
        // own failure is numerical (it loses the run, not the sweep).
        let poly = match known(v) {
            Some(p) => Poly::from_vec(p.clone())?,
            None => Poly::from_vec(point_at_v(v)?.map_err(|e| AppError::Numerical(e.message()))?)?,
        };
        steps.advance(1);
        let mut roots = approximate_roots_from(&poly, start, &params)
            .map_err(|e| AppError::from(e).at(&format!("at {name} = {v}")))?;
        crate::analysis::on_the_axis(&poly, roots.iter_mut().map(|z| &mut z.re));
        Ok(roots)
    };
    // The runs of computed points.
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut from = 0;
    for f in failures.iter().map(|f| f.index).chain([values.len()]) {
        if f > from {
            runs.push((from, f));
        }
        from = f + 1;
    }
    let mut out = Tracked {
        values: values.clone(),
        branches: Vec::new(),
        refined_steps: 0,
        unresolved_steps: 0,
    };
    let mut last: Option<Vec<Complex64>> = None;
    let mut lost: Vec<Failure> = Vec::new();
    for (a, b) in runs {
        let run = &values[a..b];
        let pieces = run.len().div_ceil(PIECE);
        let t = match track_parallel(run, roots_at, &TrackParams::default(), pieces) {
            Ok(t) => t,
            Err(e) if e.is_bad_input() || matches!(e, AppError::Cancelled) => return Err(e),
            Err(e) => {
                // A root finder or a refinement's midpoint failed: the
                // run's points are failures, the sweep goes on.
                let reason = e.to_string();
                lost.extend((a..b).map(|index| Failure {
                    index,
                    value: values[index],
                    reason: format!(
                        "tracking {name} from {} to {}: {reason}",
                        run[0],
                        run[run.len() - 1]
                    ),
                }));
                continue;
            }
        };
        let m = t.branches.len();
        if out.branches.is_empty() {
            out.branches = vec![vec![Complex64::new(f64::NAN, f64::NAN); values.len()]; m];
        }
        // Labels continue across the gap: this run's first roots matched
        // to the previous run's last by assignment.
        let perm: Vec<usize> = match &last {
            Some(ends) if ends.len() == m => {
                let cost: Vec<f64> = (0..m * m)
                    .map(|ij| (ends[ij / m] - t.branches[ij % m][0]).norm_sqr())
                    .collect();
                sailstab_trace::hungarian::assign(&cost, m)
            }
            _ => (0..m).collect(),
        };
        for (branch, &j) in out.branches.iter_mut().zip(&perm) {
            branch[a..b].copy_from_slice(&t.branches[j]);
        }
        last = Some(out.branches.iter().map(|br| br[b - 1]).collect());
        out.refined_steps += t.refined_steps;
        out.unresolved_steps += t.unresolved_steps;
    }
    failures.extend(lost);
    failures.sort_by_key(|f| f.index);
    if out.branches.is_empty() && !values.is_empty() {
        let first = failures
            .first()
            .map_or("no point could be computed".into(), |f| {
                format!("no point could be computed; the first {}", f.reason)
            });
        return Err(AppError::Numerical(first));
    }
    Ok((out, failures))
}
