//! `sailstab locate ep` and `locate ep-curve`: exceptional points in Γ.
//!
//! The characteristic polynomial is affine in Γ (checked at Γ = 0, 1, 2):
//! P = A + ΓB, so every real double root, for every Γ, is a real root of
//! W = A′B − AB′ ([`sailstab_poly::pencil`]), found with a guaranteed radius.
//!
//! `ep` JSON: `{"model", "params", "points": [{"gamma", "lambda": {"re", "im"},
//! "radius", "kind", "residual"}]}`; `kind` is `complex_to_real` (a pair
//! turns real as Γ grows), `real_to_complex`, or `double_real_root`.
//! `ep-curve` JSON: `{"model", "points": [{"k_ratio", "k", "gamma",
//! "gamma_over_sqrt_k_ratio", "lambda": {…}, "kind"}]}`.

use crate::args::{EpArgs, EpCurveArgs, LocateCommand};
use crate::error::CliError;
use crate::sail::{spec, Over, SailSpec};
use sailstab_poly::pencil::real_double_roots;
use sailstab_poly::poly::Poly;
use serde_json::{json, Value as Json};
use std::fmt::Write as _;

/// A located exceptional point.
struct Ep {
    gamma: f64,
    lambda: f64,
    radius: f64,
    kind: &'static str,
    residual: f64,
}

/// The characteristic polynomial at damping Γ.
fn poly_at(s: &SailSpec, gamma: f64) -> Result<Vec<f64>, CliError> {
    s.with(Over::Gamma, gamma)?.resolve()?.char_poly()
}

/// Whether λ's two nearest roots at Γ are real.
fn near_pair_is_real(s: &SailSpec, gamma: f64, lambda: f64) -> Result<bool, CliError> {
    let p = Poly::new(&poly_at(s, gamma)?).map_err(|e| CliError::Numerical(e.to_string()))?;
    let r = p.roots().map_err(|e| CliError::Numerical(e.to_string()))?;
    let mut near: Vec<(f64, f64)> = r
        .roots
        .iter()
        .flat_map(|x| std::iter::repeat_n((x.re, x.im), x.multiplicity))
        .collect();
    near.sort_by(|a, b| ((a.0 - lambda).hypot(a.1)).total_cmp(&(b.0 - lambda).hypot(b.1)));
    Ok(near.iter().take(2).all(|z| z.1 == 0.0))
}

/// All exceptional points in Γ > 0 for the sail `s`.
fn exceptional_points(s: &SailSpec) -> Result<Vec<Ep>, CliError> {
    if matches!(s, SailSpec::Simple(_)) {
        return Err(CliError::Usage(
            "the simple sail has no damping, so no exceptional points in gamma".into(),
        ));
    }
    let (p0, b) = s.gamma_pencil()?;
    let roots = real_double_roots(&p0, &b).map_err(|e| CliError::Numerical(e.to_string()))?;
    let mut out = Vec::new();
    for d in roots.into_iter().filter(|d| d.t > 0.0) {
        let (g, l) = (d.t, d.lambda.re);
        let p = Poly::new(&poly_at(s, g)?).map_err(|e| CliError::Numerical(e.to_string()))?;
        let (v, dv) = p.eval_with_derivative(num_complex::Complex64::new(l, 0.0));
        let scale: f64 = p
            .coeffs()
            .iter()
            .rev()
            .enumerate()
            .map(|(i, c)| c.abs() * l.abs().powi(i as i32))
            .sum();
        let residual = v.norm().max(dv.norm() * l.abs().max(1.0)) / scale.max(f64::MIN_POSITIVE);
        let (before, after) = (
            near_pair_is_real(s, g * (1.0 - 1e-6), l)?,
            near_pair_is_real(s, g * (1.0 + 1e-6), l)?,
        );
        let kind = match (before, after) {
            (false, true) => "complex_to_real",
            (true, false) => "real_to_complex",
            _ => "double_real_root",
        };
        out.push(Ep {
            gamma: g,
            lambda: l,
            radius: d.lambda.radius,
            kind,
            residual,
        });
    }
    out.sort_by(|a, b| a.gamma.total_cmp(&b.gamma));
    Ok(out)
}

fn ep_json(e: &Ep) -> Json {
    json!({"gamma": e.gamma, "lambda": {"re": e.lambda, "im": 0.0}, "radius": e.radius, "kind": e.kind, "residual": e.residual})
}

fn run_ep(a: &EpArgs) -> Result<String, CliError> {
    let s = spec(&a.sail)?;
    let sail = s.resolve()?;
    let eps = exceptional_points(&s)?;
    if a.json {
        let doc = json!({"model": sail.name(), "params": sail.params_json(), "points": eps.iter().map(ep_json).collect::<Vec<_>>()});
        return Ok(format!("{doc}\n"));
    }
    let mut out = format!(
        "exceptional points in gamma > 0 ({} model): {}\n",
        sail.name(),
        eps.len()
    );
    let _ = writeln!(
        out,
        "  {:>24} {:>24} {:>10} {:>10}  kind",
        "gamma", "lambda", "radius", "residual"
    );
    for e in &eps {
        let _ = writeln!(
            out,
            "  {:>24.16e} {:>24.16e} {:>10.2e} {:>10.2e}  {}",
            e.gamma, e.lambda, e.radius, e.residual, e.kind
        );
    }
    Ok(out)
}

fn run_curve(a: &EpCurveArgs) -> Result<String, CliError> {
    if a.points == 0 {
        return Err(CliError::Usage("--points must be at least 1".into()));
    }
    if !(a.k_ratio_from.is_finite() && a.k_ratio_to.is_finite())
        || a.k_ratio_from < 0.0
        || a.k_ratio_to < 0.0
    {
        return Err(CliError::Usage(format!(
            "--k-ratio-from {} and --k-ratio-to {} must be finite and non-negative",
            a.k_ratio_from, a.k_ratio_to
        )));
    }
    let base = spec(&a.sail)?;
    if !matches!(base, SailSpec::Mm(_)) {
        return Err(CliError::Usage(
            "ep-curve sweeps k/k_min, which only the mm model defines".into(),
        ));
    }
    let mut rows = Vec::new();
    for i in 0..a.points {
        let t = if a.points == 1 {
            0.0
        } else {
            i as f64 / (a.points - 1) as f64
        };
        let kr = a.k_ratio_from + t * (a.k_ratio_to - a.k_ratio_from);
        let s = base.with(Over::KRatio, kr)?;
        let k = s.resolve()?.params_json()["k"].as_f64().unwrap_or(f64::NAN);
        for e in exceptional_points(&s)? {
            rows.push((kr, k, e));
        }
    }
    if a.json {
        let pts: Vec<Json> = rows
            .iter()
            .map(|(kr, k, e)| json!({"k_ratio": kr, "k": k, "gamma": e.gamma, "gamma_over_sqrt_k_ratio": e.gamma / kr.sqrt(), "lambda": {"re": e.lambda, "im": 0.0}, "kind": e.kind}))
            .collect();
        return Ok(format!("{}\n", json!({"model": "mm", "points": pts})));
    }
    let mut out = format!(
        "  {:>10} {:>22} {:>22} {:>12}  kind\n",
        "k_ratio", "gamma", "lambda", "g/sqrt(kr)"
    );
    for (kr, _, e) in &rows {
        let _ = writeln!(
            out,
            "  {:>10.4} {:>22.15e} {:>22.15e} {:>12.6}  {}",
            kr,
            e.gamma,
            e.lambda,
            e.gamma / kr.sqrt(),
            e.kind
        );
    }
    Ok(out)
}

/// Runs `sailstab locate …`.
pub fn run(c: &LocateCommand) -> Result<String, CliError> {
    match c {
        LocateCommand::Ep(a) => run_ep(a),
        LocateCommand::EpCurve(a) => run_curve(a),
        LocateCommand::Coalescence(a) => crate::coalescence::run(a),
    }
}
