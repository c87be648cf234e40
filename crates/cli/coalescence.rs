//! `sailstab locate coalescence`: a complex double root of the characteristic
//! polynomial in the (k, Γ) plane, where two complex-conjugate pairs meet
//! (paper Sec. IV: k/k_min ≈ 4.69 and ≈ 33.7 at δ₀ = ε = 0.1, φ/φ_min = 1.15).
//!
//! Newton on P = P′ = 0 ([`sailstab_trace::coalescence`]) with ∂P/∂k and ∂P/∂Γ
//! by automatic differentiation ([`sailstab_model::parametric`]). The result
//! is confirmed independently: the root finder, run on P at the located
//! (k, Γ), must report a cluster of multiplicity 2 whose guaranteed disc holds
//! the located λ.
//!
//! JSON: `{"model", "params", "k_ratio", "k", "gamma", "lambda": {"re", "im"},
//! "residual", "iterations", "start": {"k", "gamma", "lambda"}, "cluster":
//! {"re", "im", "radius", "multiplicity"}, "double_root_confirmed"}`.

use crate::args::CoalescenceArgs;
use crate::error::CliError;
use crate::sail::{spec, AnySail};
use num_complex::Complex64;
use sailstab_model::error::ModelError;
use sailstab_model::mm;
use sailstab_model::parametric::KGammaFamily;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::Root;
use sailstab_trace::coalescence::{
    closest_upper_pair, locate, scan_start, Coalescence, CoalescenceError, CoalescenceParams, Start,
};
use serde_json::{json, Value as Json};

/// Γ grid of the automatic start: 241 points, logarithmic on [1e-4, 10].
fn gamma_grid() -> Vec<f64> {
    (0..=240)
        .map(|i| 10f64.powf(-4.0 + i as f64 / 48.0))
        .collect()
}

/// The sail as a (k, Γ) family, and its k_min where the model defines one.
fn family(sail: &AnySail) -> Result<(&dyn KGammaFamily, Option<f64>), CliError> {
    match sail {
        AnySail::Mm(s) => {
            let p = &s.0;
            Ok((p, Some(mm::k_min(p.delta0, p.epsilon, p.phi))))
        }
        AnySail::Ma(s) => Ok((&s.0, None)),
        AnySail::Simple(_) => Err(CliError::Usage(
            "the simple sail has no spring constant or damping to solve for".into(),
        )),
    }
}

/// The starting k from --near-k or --near-k-ratio.
fn start_k(a: &CoalescenceArgs, k_min: Option<f64>) -> Result<f64, CliError> {
    let k = match (a.near_k, a.near_k_ratio, k_min) {
        (Some(k), _, _) => k,
        (None, Some(r), Some(k_min)) => r * k_min,
        (None, Some(_), None) => {
            return Err(CliError::Usage(
                "--near-k-ratio needs k_min, which only the mm model defines; use --near-k".into(),
            ))
        }
        (None, None, _) => {
            return Err(CliError::Usage(
                "give a start: --near-k-ratio or --near-k".into(),
            ))
        }
    };
    if !(k.is_finite() && k > 0.0) {
        return Err(CliError::Usage(format!(
            "the starting spring constant k = {k} must be finite and positive"
        )));
    }
    Ok(k)
}

/// Start point: at --near-gamma if given, else where complex roots come
/// closest on [`gamma_grid`]; λ the midpoint of the closest complex pair.
fn start(f: &dyn KGammaFamily, a: &CoalescenceArgs, k: f64) -> Result<Start, CliError> {
    let jet = |k, g| f.jet(k, g);
    match a.near_gamma {
        Some(g) => {
            if !(g.is_finite() && g > 0.0) {
                return Err(CliError::Usage(format!(
                    "--near-gamma {g} must be finite and positive"
                )));
            }
            let j = jet(k, g)?;
            let (_, lambda) = closest_upper_pair(&j.p).ok_or_else(|| {
                CliError::Numerical(format!(
                    "at k = {k}, gamma = {g} there are fewer than two complex roots to coalesce"
                ))
            })?;
            Ok(Start {
                k,
                gamma: g,
                lambda,
            })
        }
        None => {
            jet(k, 1e-2)?; // a bad sail is bad input, not a failed scan
            scan_start(jet, k, &gamma_grid()).ok_or_else(|| {
                CliError::Numerical(format!(
                    "no gamma in [1e-4, 10] has two complex roots at k = {k}"
                ))
            })
        }
    }
}

/// The cluster the root finder reports nearest `lambda` at the point.
fn cluster_at(f: &dyn KGammaFamily, c: &Coalescence) -> Result<Root, CliError> {
    let j = f.jet(c.k, c.gamma)?;
    let roots = Poly::new(&j.p)
        .and_then(|p| p.roots())
        .map_err(|e| CliError::Numerical(e.to_string()))?;
    roots
        .roots
        .into_iter()
        .min_by(|x, y| {
            (x.value() - c.lambda)
                .norm()
                .total_cmp(&(y.value() - c.lambda).norm())
        })
        .ok_or_else(|| CliError::Numerical("the polynomial has no roots".into()))
}

fn newton_error(e: CoalescenceError<ModelError>) -> CliError {
    match e {
        CoalescenceError::Family(m) => CliError::Numerical(format!(
            "Newton left the valid region of the parameters: {m}"
        )),
        other => CliError::Numerical(other.to_string()),
    }
}

fn lambda_json(z: Complex64) -> Json {
    json!({"re": z.re, "im": z.im})
}

/// Runs `sailstab locate coalescence`.
pub fn run(a: &CoalescenceArgs) -> Result<String, CliError> {
    let sail = spec(&a.sail)?.resolve()?;
    let (f, k_min) = family(&sail)?;
    let s = start(f, a, start_k(a, k_min)?)?;
    let c = locate(|k, g| f.jet(k, g), s, &CoalescenceParams::default()).map_err(newton_error)?;
    let cluster = cluster_at(f, &c)?;
    let confirmed =
        cluster.multiplicity == 2 && (cluster.value() - c.lambda).norm() <= cluster.radius;
    let k_ratio = k_min.map(|m| c.k / m);
    if a.json {
        let doc = json!({
            "model": sail.name(), "params": sail.params_json(),
            "k_ratio": k_ratio, "k": c.k, "gamma": c.gamma, "lambda": lambda_json(c.lambda),
            "residual": c.residual, "iterations": c.iterations,
            "start": {"k": s.k, "gamma": s.gamma, "lambda": lambda_json(s.lambda)},
            "cluster": {"re": cluster.re, "im": cluster.im, "radius": cluster.radius, "multiplicity": cluster.multiplicity},
            "double_root_confirmed": confirmed,
        });
        return Ok(format!("{doc}\n"));
    }
    let ratio = k_ratio.map_or("-".to_string(), |r| format!("{r:.15}"));
    Ok(format!(
        "coalescence ({} model), {} Newton steps from k = {:.6e}, gamma = {:.6e}\n  k_ratio  {ratio}\n  k        {:.16e}\n  gamma    {:.16e}\n  lambda   {:.16e} {:+.16e}i (and its conjugate), each a double root\n  residual {:.2e}\n  root finder at this point: multiplicity {}, radius {:.2e} ({})\n",
        sail.name(),
        c.iterations,
        s.k,
        s.gamma,
        c.k,
        c.gamma,
        c.lambda.re,
        c.lambda.im,
        c.residual,
        cluster.multiplicity,
        cluster.radius,
        if confirmed { "confirmed" } else { "NOT confirmed" }
    ))
}
