//! Swept parameters: their values, checked against the sail's parameters
//! and flags, and the tracked roots along one (`sailstab-trace`), shared by
//! `table`, `trace`, `map` and `locate ep-curve`.

use crate::args::{SailArgs, XAxis, YAxis};
use crate::error::CliError;
use crate::sail::flag;
use num_complex::Complex64;
use sailstab_model::any::{canonical_name, CharPolyRoute, SailSpec};
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::approximate_roots_from;
use sailstab_poly::roots::RootParams;
use sailstab_trace::track::{track_parallel, TrackParams, Tracked};

/// Values per piece of a sweep: each piece is tracked on its own, from a
/// cold start at its first value, and the pieces are stitched at shared end
/// points.
const PIECE: usize = 1 << 17;

/// A swept parameter (its one spelling) and its values.
#[derive(Debug, Clone)]
pub struct Axis {
    pub name: String,
    pub values: Vec<f64>,
}

/// The raw flags of one axis: its flag prefix (`x-`), name and spacing.
pub struct AxisFlags<'a> {
    pub prefix: &'a str,
    pub name: &'a str,
    pub from: f64,
    pub to: f64,
    pub points: usize,
    pub log: bool,
}

impl<'a> From<&'a XAxis> for AxisFlags<'a> {
    fn from(a: &'a XAxis) -> Self {
        AxisFlags {
            prefix: "x",
            name: &a.name,
            from: a.from,
            to: a.to,
            points: a.points,
            log: a.log,
        }
    }
}

impl<'a> From<&'a YAxis> for AxisFlags<'a> {
    fn from(a: &'a YAxis) -> Self {
        AxisFlags {
            prefix: "y",
            name: &a.name,
            from: a.from,
            to: a.to,
            points: a.points,
            log: a.log,
        }
    }
}

impl AxisFlags<'_> {
    /// The axis, checked: the sail must have the parameter, no flag may set
    /// it (or its other form: `phi` and `phi_ratio`), and the spacing must
    /// make sense.
    pub fn resolve(&self, spec: &SailSpec, sail: &SailArgs) -> Result<Axis, CliError> {
        let p = self.prefix;
        let name = canonical_name(self.name);
        let info = spec.param(&name).ok_or_else(|| {
            let known: Vec<&str> = spec.params().iter().map(|q| q.name).collect();
            CliError::Usage(format!(
                "--{p} {}: the {} sail has no such parameter (its parameters: {})",
                self.name,
                spec.name(),
                known.join(", ")
            ))
        })?;
        for (given, _) in sail.given() {
            let related = given == info.name
                || info.ratio_of == Some(given.as_str())
                || spec.param(&given).and_then(|g| g.ratio_of) == Some(info.name);
            if related {
                return Err(CliError::Usage(format!(
                    "--{} conflicts with --{p} {name}: the swept parameter takes the sweep's values",
                    flag(&given)
                )));
            }
        }
        let values = spaced(p, self.from, self.to, self.points, self.log)?;
        Ok(Axis { name, values })
    }
}

/// `n` values from `from` to `to`, linear or logarithmic, the ends exactly
/// as given and, on a logarithmic grid between powers of ten, the points
/// that fall on a decade exactly 10^k; `p` is the flags' prefix in
/// messages (`x` for `--x-from`).
pub fn spaced(p: &str, from: f64, to: f64, n: usize, log: bool) -> Result<Vec<f64>, CliError> {
    if n == 0 {
        return Err(CliError::Usage(format!("--{p}-points must be at least 1")));
    }
    if !from.is_finite() || !to.is_finite() {
        return Err(CliError::Usage(format!(
            "--{p}-from {from} and --{p}-to {to} must be finite"
        )));
    }
    if log && (from <= 0.0 || to <= 0.0) {
        return Err(CliError::Usage(format!(
            "--{p}-log needs positive bounds, got --{p}-from {from} --{p}-to {to}"
        )));
    }
    if n > 1 && from == to {
        return Err(CliError::Usage(format!(
            "--{p}-from and --{p}-to are both {from}: nothing to sweep"
        )));
    }
    // Between two powers of ten, the points the grid puts on a decade in
    // exact arithmetic: index i is on one when (q − p)·i/(n − 1) is whole.
    let decades = match (log, power_of_ten(from), power_of_ten(to)) {
        (true, Some(p), Some(q)) => Some((p, q)),
        _ => None,
    };
    Ok((0..n)
        .map(|i| {
            if i == 0 {
                return from;
            }
            if i == n - 1 {
                return to;
            }
            let t = i as f64 / (n - 1) as f64;
            if let Some((p, q)) = decades {
                let (num, den) = ((q - p) as i64 * i as i64, (n - 1) as i64);
                if num % den == 0 {
                    return exact_power_of_ten(p + (num / den) as i32);
                }
            }
            if log {
                (from.ln() + t * (to.ln() - from.ln())).exp()
            } else {
                from + t * (to - from)
            }
        })
        .collect())
}

/// 10^k correctly rounded (the value of the literal `1e{k}`).
fn exact_power_of_ten(k: i32) -> f64 {
    format!("1e{k}").parse().unwrap_or(f64::NAN)
}

/// k where `x` is 10^k as the literal `1e{k}` reads, if it is one.
fn power_of_ten(x: f64) -> Option<i32> {
    let k = x.log10().round();
    (k.is_finite() && k.abs() < 400.0 && exact_power_of_ten(k as i32) == x).then_some(k as i32)
}

/// The characteristic polynomial with parameter `name` at `v`; a value
/// outside the model's valid region is bad input, named with the value.
pub fn poly_at(base: &SailSpec, name: &str, v: f64) -> Result<Vec<f64>, CliError> {
    let at = format!("at {name} = {v}");
    let sail = base
        .with(name, v)
        .and_then(|s| s.resolve())
        .map_err(|e| CliError::from(e).at(&at))?;
    sail.char_poly(CharPolyRoute::Default)
        .map_err(|e| CliError::from(e).at(&at))
}

/// Runs the sweep: every branch tracked, in pieces of [`PIECE`] values run
/// in parallel and stitched at the shared end points; a progress bar on a terminal for long sweeps. The
/// tracked values are converged approximations
/// ([`approximate_roots_from`]: Newton from each label's prediction where
/// disjoint inclusion discs prove it found every root, else Aberth): a
/// table carries no radii, so none are reported (`eig`, `roots` and the
/// refined `trace` events use the guaranteed route).
pub fn sweep(base: &SailSpec, axis: &Axis) -> Result<Tracked, CliError> {
    let bar = crate::output::progress(axis.values.len());
    let params = RootParams::default();
    let name = axis.name.as_str();
    // Along Γ the polynomial is A + ΓB (checked): one axpy per point instead
    // of resolving the model.
    let pencil = match name {
        "gamma" => Some(base.gamma_pencil()?),
        _ => None,
    };
    let poly_at_v = |v: f64| -> Result<Vec<f64>, CliError> {
        match &pencil {
            Some((p0, b)) if v >= 0.0 => Ok(p0.iter().zip(b).map(|(x, y)| x + v * y).collect()),
            _ => poly_at(base, name, v),
        }
    };
    let roots_at = |v: f64, start: Option<&[Complex64]>| -> Result<Vec<Complex64>, CliError> {
        if let Some(b) = &bar {
            b.inc(1);
        }
        let poly = Poly::from_vec(poly_at_v(v)?)?;
        approximate_roots_from(&poly, start, &params)
            .map_err(|e| CliError::from(e).at(&format!("at {name} = {v}")))
    };
    // Pieces of a fixed size, whatever the number of threads that runs them,
    // so that the output is the same for any RAYON_NUM_THREADS.
    let pieces = axis.values.len().div_ceil(PIECE);
    let tracked = track_parallel(&axis.values, roots_at, &TrackParams::default(), pieces)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(tracked)
}
