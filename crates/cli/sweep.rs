//! One swept parameter: its values, and the tracked roots along them
//! (`sailstab-trace`), shared by `table` and `trace`.

use crate::args::{SailArgs, SweepArgs};
use crate::error::CliError;
use crate::sail::{spec, Over, SailSpec};
use num_complex::Complex64;
use sailstab_poly::aberth::AberthParams;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::approximate_roots_from;
use sailstab_trace::track::{track_parallel, TrackParams, Tracked};

/// The swept values.
pub fn values(a: &SweepArgs) -> Result<Vec<f64>, CliError> {
    spaced("", a.from, a.to, a.points, a.log)
}

/// `n` values from `from` to `to`, ends included, linear or logarithmic;
/// `flag` prefixes the option names in messages (`x-` for `--x-from`).
pub fn spaced(flag: &str, from: f64, to: f64, n: usize, log: bool) -> Result<Vec<f64>, CliError> {
    if n == 0 {
        return Err(CliError::Usage(format!(
            "--{flag}points must be at least 1"
        )));
    }
    if !from.is_finite() || !to.is_finite() {
        return Err(CliError::Usage(format!(
            "--{flag}from {from} and --{flag}to {to} must be finite"
        )));
    }
    if log && (from <= 0.0 || to <= 0.0) {
        return Err(CliError::Usage(format!(
            "--{flag}log needs positive bounds, got --{flag}from {from} --{flag}to {to}"
        )));
    }
    if n > 1 && from == to {
        return Err(CliError::Usage(format!(
            "--{flag}from and --{flag}to are both {from}: nothing to sweep"
        )));
    }
    Ok((0..n)
        .map(|i| {
            let t = if n == 1 {
                0.0
            } else {
                i as f64 / (n - 1) as f64
            };
            if log {
                (from.ln() + t * (to.ln() - from.ln())).exp()
            } else {
                from + t * (to - from)
            }
        })
        .collect())
}

/// The characteristic polynomial with the swept parameter at `v`; a value
/// outside the model's valid region is bad input, named with the value.
pub fn poly_at(base: &SailSpec, a: &SweepArgs, v: f64) -> Result<Vec<f64>, CliError> {
    let at = |e: &CliError| format!("at {} = {v}: {}", a.over.name(), e.message());
    base.with(a.over, v)?
        .resolve()
        .map_err(|e| CliError::Usage(at(&e)))?
        .char_poly()
        .map_err(|e| match e {
            CliError::Usage(_) => CliError::Usage(at(&e)),
            _ => CliError::Numerical(at(&e)),
        })
}

/// Runs the sweep: every branch tracked, in one piece per thread stitched at
/// the shared end points; a progress bar on a terminal for long sweeps. The
/// tracked values are converged approximations
/// ([`approximate_roots_from`]: Newton from each label's prediction where
/// disjoint inclusion discs prove it found every root, else Aberth): a
/// table carries no radii, so none are reported (`eig`, `roots` and the
/// refined `trace` events use the guaranteed route).
pub fn sweep(
    sail: &SailArgs,
    a: &SweepArgs,
    values: &[f64],
) -> Result<(Tracked, &'static str), CliError> {
    let base = spec(sail)?;
    let model = base.resolve()?.name();
    let bar = crate::output::progress(values.len());
    let params = AberthParams::default();
    // Along Γ the polynomial is A + ΓB (checked): one axpy per point instead
    // of resolving the model.
    let pencil = match (a.over, &base) {
        (Over::Gamma, SailSpec::Mm(_) | SailSpec::Ma(_)) => Some(base.gamma_pencil()?),
        _ => None,
    };
    let poly_at_v = |v: f64| -> Result<Vec<f64>, CliError> {
        match &pencil {
            Some((p0, b)) if v >= 0.0 => Ok(p0.iter().zip(b).map(|(x, y)| x + v * y).collect()),
            _ => poly_at(&base, a, v),
        }
    };
    let roots_at = |v: f64, start: Option<&[Complex64]>| -> Result<Vec<Complex64>, CliError> {
        if let Some(b) = &bar {
            b.inc(1);
        }
        let poly = Poly::from_vec(poly_at_v(v)?).map_err(|e| CliError::Numerical(e.to_string()))?;
        approximate_roots_from(&poly, start, &params)
            .map_err(|e| CliError::Numerical(format!("at {} = {v}: {e}", a.over.name())))
    };
    // One piece per thread of the pool that runs them (RAYON_NUM_THREADS=1:
    // one piece, nothing to stitch).
    let pieces = rayon::current_num_threads();
    let tracked = track_parallel(values, roots_at, &TrackParams::default(), pieces)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok((tracked, model))
}
