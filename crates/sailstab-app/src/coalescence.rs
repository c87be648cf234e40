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

use crate::analysis::{LambdaJson, RootJson};
use crate::document::Document;
use crate::error::{field, field_is, numerical, usage, AppError};
use crate::sail::SailRequest;
use sailstab_model::error::ModelError;
use sailstab_model::parametric::KGammaFamily;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::Root;
use sailstab_sails::any::ParamValues;
use sailstab_trace::coalescence::{
    closest_upper_pair, locate, scan_start, Coalescence, CoalescenceError, CoalescenceParams, Start,
};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Where Newton starts in k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NearK {
    /// At this spring constant (any model with k).
    K(f64),
    /// At this k/k_min (models with a k_min: MM).
    Ratio(f64),
}

/// `sailstab locate coalescence`: a complex double root in the (k, Γ)
/// plane, by Newton from a start (the sail's own k and Γ are solved for).
#[derive(Debug, Clone, PartialEq)]
pub struct CoalescenceRequest {
    pub sail: SailRequest,
    pub near_k: NearK,
    /// The starting Γ [default: where two complex roots come closest on a
    /// log grid Γ ∈ [1e-4, 10] at the starting k].
    pub near_gamma: Option<f64>,
}

impl CoalescenceRequest {
    /// The request from its starts (one of `near_k`, `near_k_ratio`),
    /// checked: finite and positive.
    pub fn new(
        sail: SailRequest,
        near_k: Option<f64>,
        near_k_ratio: Option<f64>,
        near_gamma: Option<f64>,
    ) -> Result<Self, AppError> {
        let model = sail.spec().name();
        let has_k_min = sail.sail()?.k_min().is_some();
        let near = match (near_k, near_k_ratio) {
            (Some(_), Some(_)) => {
                return Err(usage(format!(
                    "{} conflicts with {}: give one start",
                    field("near_k"),
                    field("near_k_ratio")
                )))
            }
            (Some(k), None) => NearK::K(k),
            (None, Some(r)) => NearK::Ratio(r),
            (None, None) if has_k_min => {
                return Err(usage(format!(
                    "give a start: {} or {}",
                    field("near_k_ratio"),
                    field("near_k")
                )))
            }
            (None, None) => {
                return Err(usage(format!(
                    "give a start: {} (the {model} model has no k_min for {})",
                    field("near_k"),
                    field("near_k_ratio")
                )))
            }
        };
        let (NearK::K(v) | NearK::Ratio(v)) = near;
        if !(v.is_finite() && v > 0.0) {
            let what = match near {
                NearK::K(_) => "near_k",
                NearK::Ratio(_) => "near_k_ratio",
            };
            return Err(usage(format!(
                "{} must be finite and positive",
                field_is(what, v)
            )));
        }
        if let Some(g) = near_gamma.filter(|g| !(g.is_finite() && *g > 0.0)) {
            return Err(usage(format!(
                "{} must be finite and positive",
                field_is("near_gamma", g)
            )));
        }
        Ok(CoalescenceRequest {
            sail,
            near_k: near,
            near_gamma,
        })
    }
}

/// Γ grid of the automatic start: 241 points, logarithmic on [1e-4, 10].
fn gamma_grid() -> Vec<f64> {
    (0..=240)
        .map(|i| 10f64.powf(-4.0 + i as f64 / 48.0))
        .collect()
}

/// The starting k (a ratio needs the model's k_min).
fn start_k(near: NearK, model: &str, k_min: Option<f64>) -> Result<f64, AppError> {
    let k = match (near, k_min) {
        (NearK::K(k), _) => k,
        (NearK::Ratio(r), Some(k_min)) => r * k_min,
        (NearK::Ratio(_), None) => {
            return Err(usage(format!(
                "{} needs k_min, which the {model} model does not define; use {}",
                field("near_k_ratio"),
                field("near_k")
            )))
        }
    };
    if !(k.is_finite() && k > 0.0) {
        return Err(usage(format!(
            "the starting spring constant k = {k} must be finite and positive"
        )));
    }
    Ok(k)
}

/// Start point: at --near-gamma if given, else where complex roots come
/// closest on [`gamma_grid`]; λ the midpoint of the closest complex pair.
fn start(f: &dyn KGammaFamily, near_gamma: Option<f64>, k: f64) -> Result<Start, AppError> {
    let jet = |k, g| f.jet(k, g);
    match near_gamma {
        Some(g) => {
            let j = jet(k, g)?;
            let (_, lambda) = closest_upper_pair(&j.p).ok_or_else(|| {
                numerical(format!(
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
                numerical(format!(
                    "no gamma in [1e-4, 10] has two complex roots at k = {k}"
                ))
            })
        }
    }
}

/// The cluster the root finder reports nearest the located λ.
fn cluster_at(f: &dyn KGammaFamily, c: &Coalescence) -> Result<Root, AppError> {
    let roots = Poly::new(&f.jet(c.k, c.gamma)?.p)?.roots()?;
    roots
        .nearest(c.lambda)
        .copied()
        .ok_or_else(|| numerical("the polynomial has no roots"))
}

fn newton_error(e: CoalescenceError<ModelError>) -> AppError {
    match e {
        CoalescenceError::Family(m) => numerical(format!(
            "Newton left the valid region of the parameters: {m}"
        )),
        other => numerical(other.to_string()),
    }
}

/// Where Newton started.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartJson {
    pub gamma: f64,
    pub k: f64,
    pub lambda: LambdaJson,
}

/// The document of `locate coalescence`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoalescenceDocument {
    pub cluster: RootJson,
    pub double_root_confirmed: bool,
    pub gamma: f64,
    pub iterations: usize,
    pub k: f64,
    pub k_ratio: Option<f64>,
    pub lambda: LambdaJson,
    pub model: String,
    /// The sail's parameters at the located point (`k` and `gamma` the
    /// located values; the start's are in `start`).
    pub params: ParamValues,
    pub residual: f64,
    pub start: StartJson,
}

impl fmt::Display for CoalescenceDocument {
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

impl Document for CoalescenceDocument {}

/// The coalescence point the request asks for.
pub fn coalescence(r: &CoalescenceRequest) -> Result<CoalescenceDocument, AppError> {
    let sail = r.sail.sail()?;
    let family = sail.k_gamma_family()?;
    let f = family.as_ref();
    let k_min = sail.k_min();
    let s = start(f, r.near_gamma, start_k(r.near_k, sail.name(), k_min)?)?;
    let c = locate(|k, g| f.jet(k, g), s, &CoalescenceParams::default()).map_err(newton_error)?;
    let cluster = cluster_at(f, &c)?;
    // The parameters at the located point, not at the start.
    let mut params = sail.values();
    for (name, value) in [("k", c.k), ("gamma", c.gamma)] {
        if let Some(v) = params.0.get_mut(name) {
            *v = Some(value);
        }
    }
    let confirmed =
        cluster.multiplicity == 2 && (cluster.value() - c.lambda).norm() <= cluster.radius;
    Ok(CoalescenceDocument {
        cluster: RootJson::from(&cluster),
        double_root_confirmed: confirmed,
        gamma: c.gamma,
        iterations: c.iterations,
        k: c.k,
        k_ratio: k_min.map(|m| c.k / m),
        lambda: c.lambda.into(),
        model: sail.name().to_string(),
        params,
        residual: c.residual,
        start: StartJson {
            gamma: s.gamma,
            k: s.k,
            lambda: s.lambda.into(),
        },
    })
}
