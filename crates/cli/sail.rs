//! From command-line parameters to a validated sail model.

use crate::args::{Model, SailArgs};
use crate::error::CliError;
use sailstab_model::ma::{self, MaParams, MaSail};
use sailstab_model::mm::{self, MmSail, MmSpec};
use sailstab_model::params::Value;
use sailstab_model::presets::{preset, Preset};
use sailstab_model::sail::Sail;
use sailstab_model::simple::{self, SimpleSail, SimpleSpec};
use serde_json::{json, Value as Json};

/// A validated sail of any model.
#[derive(Debug, Clone, Copy)]
pub enum AnySail {
    Mm(MmSail),
    Ma(MaSail),
    Simple(SimpleSail),
}

impl AnySail {
    /// The monic non-trivial factor of the characteristic polynomial,
    /// descending: the first-principles closed form for the MM and simple
    /// sails (checked against the AD route by the property tests), the AD
    /// route at the solved equilibrium for the MA sail.
    pub fn char_poly(&self) -> Result<Vec<f64>, CliError> {
        Ok(match self {
            AnySail::Mm(s) => s.closed_form_char_poly(),
            AnySail::Simple(s) => s.closed_form_char_poly(),
            AnySail::Ma(s) => sailstab_model::linearise::linearise(s)?.char_poly,
        })
    }

    /// The exact (AD) Jacobian at the solved equilibrium, rows as vectors.
    pub fn jacobian(&self) -> Result<Vec<Vec<f64>>, CliError> {
        use sailstab_model::linearise::linearise;
        Ok(match self {
            AnySail::Mm(s) => linearise(s)?.jacobian,
            AnySail::Simple(s) => linearise(s)?.jacobian,
            AnySail::Ma(s) => linearise(s)?.jacobian,
        })
    }

    pub fn name(&self) -> &'static str {
        match self {
            AnySail::Mm(_) => "mm",
            AnySail::Ma(_) => "ma",
            AnySail::Simple(_) => "simple",
        }
    }

    /// Resolved parameters with the minima the paper defines for the model.
    pub fn params_json(&self) -> Json {
        match self {
            AnySail::Mm(s) => {
                let p = s.0;
                json!({
                    "delta0": p.delta0, "epsilon": p.epsilon, "phi": p.phi, "k": p.k, "gamma": p.gamma,
                    "phi_min": mm::phi_min(p.delta0, p.epsilon),
                    "k_min": mm::k_min(p.delta0, p.epsilon, p.phi),
                })
            }
            AnySail::Ma(s) => {
                let p = s.0;
                json!({
                    "delta0": p.delta0, "phi": p.phi, "k": p.k, "gamma": p.gamma, "alpha0": p.alpha0,
                    "phi_min": null, "k_min": null,
                })
            }
            AnySail::Simple(s) => {
                let p = s.0;
                json!({
                    "delta0": p.delta0, "phi": p.phi,
                    "phi_min": simple::phi_min(p.delta0),
                    "phi_min_printed": simple::phi_min_printed(p.delta0),
                    "k_min": null,
                })
            }
        }
    }
}

/// Flags layered over a preset: a flag wins over the preset's value.
fn pick(flag: Option<f64>, preset: Option<f64>) -> Option<f64> {
    flag.or(preset)
}

/// Either an absolute or a relative value, from flags then preset, else `default`.
fn value(
    abs: Option<f64>,
    ratio: Option<f64>,
    p_abs: Option<f64>,
    p_ratio: Option<f64>,
    default: Value,
) -> Value {
    match (abs, ratio) {
        (Some(v), _) => Value::Absolute(v),
        (None, Some(r)) => Value::Ratio(r),
        (None, None) => match (p_abs, p_ratio) {
            (Some(v), _) => Value::Absolute(v),
            (None, Some(r)) => Value::Ratio(r),
            (None, None) => default,
        },
    }
}

/// A sail's parameters before resolution, so that a sweep can vary one.
#[derive(Debug, Clone, Copy)]
pub enum SailSpec {
    Mm(MmSpec),
    /// δ₀, φ, k, Γ, α₀ (validated on resolution).
    Ma([f64; 5]),
    Simple(SimpleSpec),
}

/// The parameters a sweep can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Over {
    /// Damping coefficient Γ (MM, MA)
    Gamma,
    /// Spring constant k (MM, MA)
    K,
    /// k/k_min, with k_min at each point's φ (MM)
    KRatio,
    /// Mirror angle φ
    Phi,
    /// φ/φ_min (MM, simple)
    PhiRatio,
    /// Minimum beam intensity δ₀
    Delta0,
    /// Mass ratio ε (MM)
    Epsilon,
    /// Rest half-angle α₀ (MA)
    Alpha0,
}

impl Over {
    /// The name used in output headers.
    pub fn name(&self) -> &'static str {
        match self {
            Over::Gamma => "gamma",
            Over::K => "k",
            Over::KRatio => "k_ratio",
            Over::Phi => "phi",
            Over::PhiRatio => "phi_ratio",
            Over::Delta0 => "delta0",
            Over::Epsilon => "epsilon",
            Over::Alpha0 => "alpha0",
        }
    }
}

impl SailSpec {
    /// The validated sail.
    pub fn resolve(&self) -> Result<AnySail, CliError> {
        Ok(match *self {
            SailSpec::Mm(s) => AnySail::Mm(MmSail(s.resolve()?)),
            SailSpec::Ma([d, phi, k, g, a0]) => {
                AnySail::Ma(MaSail(MaParams::new(d, phi, k, g, a0)?))
            }
            SailSpec::Simple(s) => AnySail::Simple(SimpleSail(s.resolve()?)),
        })
    }

    /// P = A + ΓB: the characteristic polynomial's two parts in the damping,
    /// from P at Γ = 0 and 1, checked at Γ = 2 (to 1e-10 relative to the
    /// terms' sizes); an error if the model has no Γ or P is not affine.
    pub fn gamma_pencil(&self) -> Result<(Vec<f64>, Vec<f64>), CliError> {
        let at = |g: f64| self.with(Over::Gamma, g)?.resolve()?.char_poly();
        let (p0, p1, p2) = (at(0.0)?, at(1.0)?, at(2.0)?);
        let b: Vec<f64> = p1.iter().zip(&p0).map(|(x, y)| x - y).collect();
        for ((a, bb), c) in p0.iter().zip(&b).zip(&p2) {
            let scale = a.abs() + 2.0 * bb.abs() + c.abs();
            if (a + 2.0 * bb - c).abs() > 1e-10 * scale.max(1e-300) {
                return Err(CliError::Numerical(
                    "the characteristic polynomial is not affine in gamma here".into(),
                ));
            }
        }
        Ok((p0, b))
    }

    /// The same spec with parameter `over` set to `v`; an error if the model
    /// has no such parameter.
    pub fn with(&self, over: Over, v: f64) -> Result<SailSpec, CliError> {
        let missing = |model: &str| {
            CliError::Usage(format!(
                "--over {} does not apply to the {model} model",
                over.name().replace('_', "-")
            ))
        };
        let mut s = *self;
        match &mut s {
            SailSpec::Mm(m) => match over {
                Over::Gamma => m.gamma = v,
                Over::K => m.k = Value::Absolute(v),
                Over::KRatio => m.k = Value::Ratio(v),
                Over::Phi => m.phi = Value::Absolute(v),
                Over::PhiRatio => m.phi = Value::Ratio(v),
                Over::Delta0 => m.delta0 = v,
                Over::Epsilon => m.epsilon = v,
                Over::Alpha0 => return Err(missing("mm")),
            },
            SailSpec::Ma(p) => match over {
                Over::Delta0 => p[0] = v,
                Over::Phi => p[1] = v,
                Over::K => p[2] = v,
                Over::Gamma => p[3] = v,
                Over::Alpha0 => p[4] = v,
                _ => return Err(missing("ma")),
            },
            SailSpec::Simple(m) => match over {
                Over::Delta0 => m.delta0 = v,
                Over::Phi => m.phi = Value::Absolute(v),
                Over::PhiRatio => m.phi = Value::Ratio(v),
                _ => return Err(missing("simple")),
            },
        }
        Ok(s)
    }
}

/// Builds the sail from the flags (and a preset, if named).
pub fn build(a: &SailArgs) -> Result<AnySail, CliError> {
    spec(a)?.resolve()
}

/// The unresolved parameters from the flags (and a preset, if named).
pub fn spec(a: &SailArgs) -> Result<SailSpec, CliError> {
    let pre: Option<Preset> = match &a.preset {
        Some(name) => Some(preset(name)?),
        None => None,
    };
    let preset_model =
        match &pre {
            Some(p) => Some(Model::parse_name(&p.model).ok_or_else(|| {
                CliError::Usage(format!("preset names unknown model '{}'", p.model))
            })?),
            None => None,
        };
    let model = match (a.model, preset_model) {
        (Some(m), Some(pm)) if m != pm => {
            return Err(CliError::Usage(format!(
                "preset '{}' is for the {} model, not the one given by --model",
                a.preset.as_deref().unwrap_or_default(),
                pre.as_ref().map(|p| p.model.as_str()).unwrap_or_default()
            )))
        }
        (Some(m), _) => m,
        (None, Some(pm)) => pm,
        (None, None) => Model::Mm,
    };
    let p = pre.unwrap_or(Preset {
        model: String::new(),
        delta0: None,
        epsilon: None,
        phi: None,
        phi_ratio: None,
        k: None,
        k_ratio: None,
        gamma: None,
        alpha0: None,
        source: String::new(),
    });
    let unused = |name: &str, given: bool| -> Result<(), CliError> {
        if given {
            Err(CliError::Usage(format!(
                "--{name} does not apply to the {} model",
                model_name(model)
            )))
        } else {
            Ok(())
        }
    };
    match model {
        Model::Mm => {
            unused("alpha0", a.alpha0.is_some())?;
            let d = MmSpec::default();
            let spec = MmSpec {
                delta0: pick(a.delta0, p.delta0).unwrap_or(d.delta0),
                epsilon: pick(a.epsilon, p.epsilon).unwrap_or(d.epsilon),
                phi: value(a.phi, a.phi_ratio, p.phi, p.phi_ratio, d.phi),
                k: value(a.k, a.k_ratio, p.k, p.k_ratio, d.k),
                gamma: pick(a.gamma, p.gamma).unwrap_or(d.gamma),
            };
            Ok(SailSpec::Mm(spec))
        }
        Model::Ma => {
            unused("epsilon", a.epsilon.is_some())?;
            if a.phi_ratio.is_some() {
                return Err(CliError::Usage("--phi-ratio is not defined for the ma model (the paper gives no phi_min for it); use --phi".into()));
            }
            if a.k_ratio.is_some() {
                return Err(CliError::Usage("--k-ratio is not defined for the ma model (the paper gives no k_min for it); use --k".into()));
            }
            let d = ma::DEFAULT;
            Ok(SailSpec::Ma([
                pick(a.delta0, p.delta0).unwrap_or(d.delta0),
                pick(a.phi, p.phi).unwrap_or(d.phi),
                pick(a.k, p.k).unwrap_or(d.k),
                pick(a.gamma, p.gamma).unwrap_or(d.gamma),
                pick(a.alpha0, p.alpha0).unwrap_or(d.alpha0),
            ]))
        }
        Model::Simple => {
            for (name, given) in [
                ("epsilon", a.epsilon.is_some()),
                ("k", a.k.is_some()),
                ("k-ratio", a.k_ratio.is_some()),
                ("gamma", a.gamma.is_some()),
                ("alpha0", a.alpha0.is_some()),
            ] {
                unused(name, given)?;
            }
            let d = SimpleSpec::default();
            let spec = SimpleSpec {
                delta0: pick(a.delta0, p.delta0).unwrap_or(d.delta0),
                phi: value(a.phi, a.phi_ratio, p.phi, p.phi_ratio, d.phi),
            };
            Ok(SailSpec::Simple(spec))
        }
    }
}

fn model_name(m: Model) -> &'static str {
    match m {
        Model::Mm => "mm",
        Model::Ma => "ma",
        Model::Simple => "simple",
    }
}
