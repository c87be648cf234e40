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
use crate::output::{emit_checked, Report};
use crate::report::RootJson;
use crate::sail::spec;
use crate::trace::LambdaJson;
use sailstab_model::any::ParamValues;
use sailstab_model::error::ModelError;
use sailstab_model::parametric::KGammaFamily;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::Root;
use sailstab_trace::coalescence::{
    closest_upper_pair, locate, scan_start, Coalescence, CoalescenceError, CoalescenceParams, Start,
};
use serde::Serialize;
use std::fmt;

/// Γ grid of the automatic start: 241 points, logarithmic on [1e-4, 10].
fn gamma_grid() -> Vec<f64> {
    (0..=240)
        .map(|i| 10f64.powf(-4.0 + i as f64 / 48.0))
        .collect()
}

/// The starting k from --near-k or --near-k-ratio (which needs a k_min).
fn start_k(a: &CoalescenceArgs, model: &str, k_min: Option<f64>) -> Result<f64, CliError> {
    let k = match (a.near_k, a.near_k_ratio, k_min) {
        (Some(k), _, _) => k,
        (None, Some(r), Some(k_min)) => r * k_min,
        (None, Some(_), None) => {
            return Err(CliError::Usage(format!(
                "--near-k-ratio needs k_min, which the {model} model does not define; use --near-k"
            )))
        }
        (None, None, Some(_)) => {
            return Err(CliError::Usage(
                "give a start: --near-k-ratio or --near-k".into(),
            ))
        }
        (None, None, None) => {
            return Err(CliError::Usage(format!(
                "give a start: --near-k (the {model} model has no k_min for --near-k-ratio)"
            )))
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

/// The cluster the root finder reports nearest the located λ.
fn cluster_at(f: &dyn KGammaFamily, c: &Coalescence) -> Result<Root, CliError> {
    let roots = Poly::new(&f.jet(c.k, c.gamma)?.p)?.roots()?;
    roots
        .nearest(c.lambda)
        .copied()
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

/// Where Newton started.
#[derive(Debug, Clone, Serialize)]
pub struct StartJson {
    pub gamma: f64,
    pub k: f64,
    pub lambda: LambdaJson,
}

/// The report of `locate coalescence`.
#[derive(Debug, Clone, Serialize)]
pub struct CoalescenceReport {
    pub cluster: RootJson,
    pub double_root_confirmed: bool,
    pub gamma: f64,
    pub iterations: usize,
    pub k: f64,
    pub k_ratio: Option<f64>,
    pub lambda: LambdaJson,
    pub model: &'static str,
    pub params: ParamValues,
    pub residual: f64,
    pub start: StartJson,
}

impl fmt::Display for CoalescenceReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let ratio = self.k_ratio.map_or("-".to_string(), |r| format!("{r:.15}"));
        let c = &self.cluster;
        write!(
            f,
            "coalescence ({} model), {} Newton steps from k = {:.6e}, gamma = {:.6e}\n  k_ratio  {ratio}\n  k        {:.16e}\n  gamma    {:.16e}\n  lambda   {:.16e} {:+.16e}i (and its conjugate), each a double root\n  residual {:.2e}\n  root finder at this point: multiplicity {}, radius {:.2e} ({})\n",
            self.model,
            self.iterations,
            self.start.k,
            self.start.gamma,
            self.k,
            self.gamma,
            self.lambda.re,
            self.lambda.im,
            self.residual,
            c.multiplicity,
            c.radius,
            if self.double_root_confirmed { "confirmed" } else { "NOT confirmed" }
        )
    }
}

impl Report for CoalescenceReport {}

/// Runs `sailstab locate coalescence`.
pub fn run(a: &CoalescenceArgs) -> Result<(), CliError> {
    emit_checked("locate coalescence", &a.out, || report(a))
}

/// The coalescence point the flags ask for.
pub fn report(a: &CoalescenceArgs) -> Result<CoalescenceReport, CliError> {
    {
        let sail = spec(&a.sail)?.resolve()?;
        let family = sail.k_gamma_family()?;
        let f = family.as_ref();
        let k_min = sail.k_min();
        let s = start(f, a, start_k(a, sail.name(), k_min)?)?;
        let c =
            locate(|k, g| f.jet(k, g), s, &CoalescenceParams::default()).map_err(newton_error)?;
        let cluster = cluster_at(f, &c)?;
        let confirmed =
            cluster.multiplicity == 2 && (cluster.value() - c.lambda).norm() <= cluster.radius;
        Ok(CoalescenceReport {
            cluster: RootJson::from(&cluster),
            double_root_confirmed: confirmed,
            gamma: c.gamma,
            iterations: c.iterations,
            k: c.k,
            k_ratio: k_min.map(|m| c.k / m),
            lambda: c.lambda.into(),
            model: sail.name(),
            params: sail.values(),
            residual: c.residual,
            start: StartJson {
                gamma: s.gamma,
                k: s.k,
                lambda: s.lambda.into(),
            },
        })
    }
}
