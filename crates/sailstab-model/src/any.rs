//! Any sail: the models behind one type, so that a caller never asks which
//! model it holds.
//!
//! - [`Model`] names a model and lists its parameters ([`ParamInfo`]).
//! - [`SailSpec`] holds a model's parameters as a user states them (named
//!   values, absolute or relative to the paper's minima, over the model's
//!   defaults or a preset), so that a sweep can vary one by name.
//! - [`AnySail`] is a validated sail: its resolved parameters, state names,
//!   equilibrium, exact (AD) Jacobian, characteristic polynomial by a route
//!   the caller chooses ([`CharPolyRoute`]), printed stability boundaries,
//!   the (k, Γ) family for Newton on double roots, and the equations of
//!   motion, on slices of any length ([`AnySail::rhs`]) or monomorphised
//!   for one model at a time ([`AnySail::visit`]).
//!
//! Every answer is sized at run time (vectors, not arrays), so a sail whose
//! number of coordinates is known only when it is read from a file joins as
//! one more variant without changing a caller.
//!
//! ```
//! use sailstab_model::any::{CharPolyRoute, SailSpec};
//! let mut spec = SailSpec::preset("fig3b")?;
//! spec.set("gamma", 0.02)?;
//! let sail = spec.resolve()?;
//! assert_eq!(sail.name(), "mm");
//! assert_eq!(sail.state_names()[3], "xi");
//! let p = sail.char_poly(CharPolyRoute::ClosedForm)?;
//! assert_eq!(p.len(), 7);
//! # Ok::<(), sailstab_model::error::ModelError>(())
//! ```

use crate::design::file::Design;
use crate::design::sail::{each_design, DesignSail};
use crate::enclosure::EnclosureBall;
use crate::equilibrium::{solve, Equilibrium, NewtonParams};
use crate::error::{ModelError, ParamError, StateError};
use crate::linearise::{linearise, Linearisation};
use crate::ma::{self, MaSail, MaSpec};
use crate::mm::{self, MmSail, MmSpec};
use crate::nominal::{ma_time_scale, NominalInputs, Scales, C};
use crate::parametric::{Bilinear, KGammaFamily};
use crate::params::Value;
use crate::presets::{preset, Preset};
use crate::sail::Sail;
use crate::simple::{self, SimpleSail, SimpleSpec};
use sailstab_poly::ball::dd::DdBall;
use sailstab_poly::ball::Ball;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::sync::Arc;

/// The sail models of the library; the default is the paper's main one,
/// the MM sail.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// Moveable Mass sail (Sec. III, Fig. 2b).
    #[default]
    Mm,
    /// Moving Arms sail (Appendix B, Fig. 2c).
    Ma,
    /// Simple rigid sail (Appendix A, Fig. 2a).
    Simple,
}

/// One parameter of a model, as a user names it (the built-in models'
/// names borrowed, a design's owned).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamInfo {
    /// The one spelling used in flags (`--phi-ratio` is `phi_ratio` with
    /// dashes), CSV headers and JSON keys.
    pub name: Cow<'static, str>,
    /// The paper's symbol.
    pub symbol: Cow<'static, str>,
    /// The allowed values (non-dimensional, Appendix C scales).
    pub range: Cow<'static, str>,
    /// For a parameter given relative to the paper's minimum, the absolute
    /// one it sets (`phi` for `phi_ratio`); the two exclude each other.
    pub ratio_of: Option<Cow<'static, str>>,
    /// What kind of quantity it is, which gives its SI unit
    /// ([`SiScales::factor`]).
    pub unit: UnitKind,
}

/// The kind of a parameter's quantity, in the paper's Appendix C scales
/// ([`SiScales`]): a pure number, an angle (radians in both systems), or a
/// dimensional quantity whose non-dimensional value times its scale is SI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UnitKind {
    /// A pure number (δ₀, ε, a ratio).
    #[default]
    None,
    /// An angle, rad.
    Angle,
    /// A length: × L (m).
    Length,
    /// A mass: × m_s (kg).
    Mass,
    /// A time: × t_s (s).
    Time,
    /// A rate: / t_s (1/s).
    Rate,
    /// A spring constant: × k_s (MM, simple kg/s²; MA N).
    Stiffness,
    /// A damping coefficient: × Γ_s (MM, simple kg/s; MA N s).
    Damping,
}

impl UnitKind {
    pub const ALL: [UnitKind; 8] = [
        UnitKind::None,
        UnitKind::Angle,
        UnitKind::Length,
        UnitKind::Mass,
        UnitKind::Time,
        UnitKind::Rate,
        UnitKind::Stiffness,
        UnitKind::Damping,
    ];

    /// The name a design file gives it (`none`, `angle`, `length`, `mass`,
    /// `time`, `rate`, `stiffness`, `damping`).
    pub fn name(self) -> &'static str {
        match self {
            UnitKind::None => "none",
            UnitKind::Angle => "angle",
            UnitKind::Length => "length",
            UnitKind::Mass => "mass",
            UnitKind::Time => "time",
            UnitKind::Rate => "rate",
            UnitKind::Stiffness => "stiffness",
            UnitKind::Damping => "damping",
        }
    }

    /// The kind called `name`.
    pub fn from_name(name: &str) -> Option<UnitKind> {
        UnitKind::ALL.into_iter().find(|u| u.name() == name)
    }
}

const fn param(
    name: &'static str,
    symbol: &'static str,
    range: &'static str,
    unit: UnitKind,
) -> ParamInfo {
    ParamInfo {
        name: Cow::Borrowed(name),
        symbol: Cow::Borrowed(symbol),
        range: Cow::Borrowed(range),
        ratio_of: None,
        unit,
    }
}

const fn ratio(name: &'static str, symbol: &'static str, of: &'static str) -> ParamInfo {
    ParamInfo {
        name: Cow::Borrowed(name),
        symbol: Cow::Borrowed(symbol),
        range: Cow::Borrowed("(0, inf)"),
        ratio_of: Some(Cow::Borrowed(of)),
        unit: UnitKind::None,
    }
}

const DELTA0: ParamInfo = param("delta0", "δ₀", "[0, inf)", UnitKind::None);
const PHI: ParamInfo = param("phi", "φ", "(0, pi/2)", UnitKind::Angle);
const PHI_RATIO: ParamInfo = ratio("phi_ratio", "φ/φ_min", "phi");
const K: ParamInfo = param("k", "k", "[0, inf)", UnitKind::Stiffness);
const GAMMA: ParamInfo = param("gamma", "Γ", "[0, inf)", UnitKind::Damping);

static MM_PARAMS: [ParamInfo; 7] = [
    DELTA0,
    param("epsilon", "ε", "(0, 1)", UnitKind::None),
    PHI,
    PHI_RATIO,
    K,
    ratio("k_ratio", "k/k_min", "k"),
    GAMMA,
];
static MA_PARAMS: [ParamInfo; 5] = [
    DELTA0,
    PHI,
    K,
    GAMMA,
    param("alpha0", "α₀", "(0, pi/2) or (pi/2, pi)", UnitKind::Angle),
];
static SIMPLE_PARAMS: [ParamInfo; 3] = [DELTA0, PHI, PHI_RATIO];

impl Model {
    /// Every model, in the order the command line lists them.
    pub const ALL: [Model; 3] = [Model::Mm, Model::Ma, Model::Simple];

    /// The short name (`mm`, `ma`, `simple`).
    pub fn name(self) -> &'static str {
        match self {
            Model::Mm => MmSail::NAME,
            Model::Ma => MaSail::NAME,
            Model::Simple => SimpleSail::NAME,
        }
    }

    /// The model called `name`.
    pub fn from_name(name: &str) -> Result<Model, ParamError> {
        Model::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(name))
            .ok_or_else(|| {
                let known: Vec<&str> = Model::ALL.iter().map(|m| m.name()).collect();
                ParamError::UnknownModel(name.to_string(), known.join(", "))
            })
    }

    /// The parameters a [`SailSpec`] of this model takes.
    pub fn params(self) -> &'static [ParamInfo] {
        match self {
            Model::Mm => &MM_PARAMS,
            Model::Ma => &MA_PARAMS,
            Model::Simple => &SIMPLE_PARAMS,
        }
    }

    /// The SI scales of the nominal sail ([`SiScales`]) in the model's
    /// units.
    pub fn si_scales(self) -> SiScales {
        let inputs = NominalInputs::default();
        let mm = Scales::from_inputs(&inputs);
        let (l, area) = (inputs.l, inputs.area);
        let of_mass =
            |m: f64, t_s: f64, len: f64, k_unit: &str, gamma_unit: &str, halves: f64| SiScales {
                t_s,
                m_s: m,
                l_s: l,
                k_s: m * len / (t_s * t_s),
                k_unit: k_unit.into(),
                gamma_s: m * len / t_s,
                gamma_unit: gamma_unit.into(),
                laser_energy: C * t_s / (halves * l),
            };
        match self {
            Model::Mm => of_mass(mm.m_s, mm.t_s, 1.0, "kg/s^2", "kg/s", 2.0),
            Model::Simple => {
                let m = 2.0 * mm.m1;
                let t_s = (m * l * C / (2.0 * mm.i0 * area)).sqrt();
                of_mass(m, t_s, 1.0, "kg/s^2", "kg/s", 2.0)
            }
            Model::Ma => {
                let t_s = ma_time_scale(mm.m1, l, mm.i0, area);
                of_mass(mm.m1, t_s, l, "N", "N s", 1.0)
            }
        }
    }

    /// Why a relative parameter this model does not define is missing.
    fn no_relative_form(self, name: &str) -> Option<ParamError> {
        let (name, why) = match (self, name) {
            (Model::Ma, "phi_ratio") => ("phi_ratio", "the paper gives no phi_min for it; use phi"),
            (Model::Ma, "k_ratio") => ("k_ratio", "the paper gives no k_min for it; use k"),
            _ => return None,
        };
        Some(ParamError::NoRelativeForm {
            name,
            model: self.name().to_string(),
            why,
        })
    }
}

/// A parameter name in its one spelling: `phi-ratio` and `phi_ratio` are
/// both `phi_ratio`.
pub fn canonical_name(name: &str) -> String {
    name.replace('-', "_")
}

/// A sail's parameters as a user states them, before validation: a
/// built-in model's, or a design file's ([`SailSpec::design`]).
#[derive(Debug, Clone, PartialEq)]
pub struct SailSpec(Spec);

#[derive(Debug, Clone, PartialEq)]
enum Spec {
    Mm(MmSpec),
    Ma(MaSpec),
    Simple(SimpleSpec),
    /// The design and one value per parameter, in the file's order.
    Design(Arc<Design>, Vec<f64>),
}

impl SailSpec {
    /// The model's defaults (MM and simple: the paper's Sec. VI set; MA:
    /// [`ma::DEFAULT`]).
    pub fn new(model: Model) -> SailSpec {
        SailSpec(match model {
            Model::Mm => Spec::Mm(MmSpec::default()),
            Model::Ma => Spec::Ma(MaSpec::default()),
            Model::Simple => Spec::Simple(SimpleSpec::default()),
        })
    }

    /// The preset called `name` (`data/presets.json`) over its model's
    /// defaults.
    pub fn preset(name: &str) -> Result<SailSpec, ParamError> {
        SailSpec::from_preset(&preset(name)?)
    }

    /// `p`'s values over its model's defaults.
    pub fn from_preset(p: &Preset) -> Result<SailSpec, ParamError> {
        let mut spec = SailSpec::new(Model::from_name(&p.model)?);
        for (name, v) in p.values() {
            spec.set(name, v)?;
        }
        Ok(spec)
    }

    /// A design's defaults.
    pub fn design(design: Arc<Design>) -> SailSpec {
        let values = design.defaults();
        SailSpec(Spec::Design(design, values))
    }

    /// The same design with its equations evaluated by `route` (the
    /// compiled programs or the reference interpreter); `None` for a
    /// built-in model.
    pub fn with_design_route(&self, route: crate::design::compiled::Route) -> Option<SailSpec> {
        match &self.0 {
            Spec::Design(d, values) => {
                let design = Arc::new(Design::clone(d).with_route(route));
                Some(SailSpec(Spec::Design(design, values.clone())))
            }
            _ => None,
        }
    }

    /// The built-in model, if it is one (not a design).
    pub fn model(&self) -> Option<Model> {
        match self.0 {
            Spec::Mm(_) => Some(Model::Mm),
            Spec::Ma(_) => Some(Model::Ma),
            Spec::Simple(_) => Some(Model::Simple),
            Spec::Design(..) => None,
        }
    }

    /// The model's or the design's name.
    pub fn name(&self) -> &str {
        match (&self.0, self.model()) {
            (Spec::Design(d, _), _) => &d.name,
            (_, Some(m)) => m.name(),
            (_, None) => "design",
        }
    }

    /// The parameters [`SailSpec::set`] takes.
    pub fn params(&self) -> &[ParamInfo] {
        match (&self.0, self.model()) {
            (Spec::Design(d, _), _) => &d.param_info,
            (_, Some(m)) => m.params(),
            (_, None) => &[],
        }
    }

    /// The parameter called `name` (either spelling), if the sail has it.
    pub fn param(&self, name: &str) -> Option<&ParamInfo> {
        let name = canonical_name(name);
        self.params().iter().find(|p| p.name == name)
    }

    /// Sets parameter `name` (either spelling) to `v`; a relative value
    /// replaces its absolute one and the other way round. Values are
    /// validated by [`SailSpec::resolve`]; a name the model does not have is
    /// an error that lists the names it has.
    pub fn set(&mut self, name: &str, v: f64) -> Result<(), ParamError> {
        let name = canonical_name(name);
        let unknown = |s: &SailSpec, name: String| {
            let relative = s.model().and_then(|m| m.no_relative_form(&name));
            relative.unwrap_or_else(|| {
                let known: Vec<&str> = s.params().iter().map(|p| p.name.as_ref()).collect();
                ParamError::NotAParameter {
                    name,
                    model: s.name().to_string(),
                    known: known.join(", "),
                }
            })
        };
        if let Spec::Design(d, values) = &mut self.0 {
            let i = d.param_info.iter().position(|p| p.name == name);
            return match i {
                Some(i) => {
                    values[i] = v;
                    Ok(())
                }
                None => Err(unknown(self, name)),
            };
        }
        match (&mut self.0, name.as_str()) {
            (Spec::Mm(s), "delta0") => s.delta0 = v,
            (Spec::Mm(s), "epsilon") => s.epsilon = v,
            (Spec::Mm(s), "phi") => s.phi = Value::Absolute(v),
            (Spec::Mm(s), "phi_ratio") => s.phi = Value::Ratio(v),
            (Spec::Mm(s), "k") => s.k = Value::Absolute(v),
            (Spec::Mm(s), "k_ratio") => s.k = Value::Ratio(v),
            (Spec::Mm(s), "gamma") => s.gamma = v,
            (Spec::Ma(s), "delta0") => s.delta0 = v,
            (Spec::Ma(s), "phi") => s.phi = v,
            (Spec::Ma(s), "k") => s.k = v,
            (Spec::Ma(s), "gamma") => s.gamma = v,
            (Spec::Ma(s), "alpha0") => s.alpha0 = v,
            (Spec::Simple(s), "delta0") => s.delta0 = v,
            (Spec::Simple(s), "phi") => s.phi = Value::Absolute(v),
            (Spec::Simple(s), "phi_ratio") => s.phi = Value::Ratio(v),
            _ => return Err(unknown(self, name)),
        }
        Ok(())
    }

    /// The same spec with parameter `name` set to `v`.
    pub fn with(&self, name: &str, v: f64) -> Result<SailSpec, ParamError> {
        let mut s = self.clone();
        s.set(name, v)?;
        Ok(s)
    }

    /// The validated sail (relative values resolved against the minima).
    pub fn resolve(&self) -> Result<AnySail, ParamError> {
        Ok(match &self.0 {
            Spec::Mm(s) => AnySail::Mm(MmSail::new(s.resolve()?)),
            Spec::Ma(s) => AnySail::Ma(MaSail(s.resolve()?)),
            Spec::Simple(s) => AnySail::Simple(SimpleSail(s.resolve()?)),
            Spec::Design(d, v) => AnySail::Design(DesignSail::new(d.clone(), v.clone())?),
        })
    }

    /// P = A + ΓB: the characteristic polynomial's ([`CharPolyRoute::Default`])
    /// two parts in the damping Γ, from P at Γ = 0 and 1, checked at Γ = 2
    /// (to 1e-10 relative to the terms' sizes). An error if the model has no
    /// Γ, or P is not affine in it.
    pub fn gamma_pencil(&self) -> Result<(Vec<f64>, Vec<f64>), ModelError> {
        if self.param("gamma").is_none() {
            return Err(ParamError::NotApplicable(format!(
                "the {} sail has no damping gamma",
                self.name()
            ))
            .into());
        }
        let at = |g: f64| {
            self.with("gamma", g)?
                .resolve()?
                .char_poly(CharPolyRoute::Default)
        };
        let (p0, p1, p2) = (at(0.0)?, at(1.0)?, at(2.0)?);
        let b: Vec<f64> = p1.iter().zip(&p0).map(|(x, y)| x - y).collect();
        for ((a, bb), c) in p0.iter().zip(&b).zip(&p2) {
            let scale = a.abs() + 2.0 * bb.abs() + c.abs();
            if (a + 2.0 * bb - c).abs() > 1e-10 * scale.max(1e-300) {
                return Err(ModelError::NotAffine("gamma"));
            }
        }
        Ok((p0, b))
    }
}

/// The parameters of the built-in models, in the order presets and flags
/// list them.
pub const BUILT_IN_PARAMS: [&str; 8] = [
    "delta0",
    "epsilon",
    "phi",
    "phi_ratio",
    "k",
    "k_ratio",
    "gamma",
    "alpha0",
];

/// The values given among `values` (in the order of [`BUILT_IN_PARAMS`]),
/// by name.
pub fn given_values(values: [Option<f64>; 8]) -> impl Iterator<Item = (&'static str, f64)> {
    BUILT_IN_PARAMS
        .into_iter()
        .zip(values)
        .filter_map(|(name, v)| v.map(|v| (name, v)))
}

impl Preset {
    /// The values the preset sets, by parameter name.
    pub fn values(&self) -> impl Iterator<Item = (&'static str, f64)> {
        given_values([
            self.delta0,
            self.epsilon,
            self.phi,
            self.phi_ratio,
            self.k,
            self.k_ratio,
            self.gamma,
            self.alpha0,
        ])
    }
}

/// How [`AnySail::char_poly`] computes the monic non-trivial factor of the
/// characteristic polynomial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CharPolyRoute {
    /// Hessenberg reduction and La Budde's recursion on the exact (AD)
    /// Jacobian at the solved equilibrium ([`linearise`]).
    Ad,
    /// The first-principles closed form: Λ₀…Λ₅ (MM, Eq.
    /// `eq:app:eom_coefficiences_mm` with Λ₅ corrected), Λ₄ and Λ₂ (simple,
    /// Appendix A), the two factors of Eq. `eq:app:characteristic_ma` at the
    /// solved equilibrium α* (MA).
    ClosedForm,
    /// What the commands use: the closed form where it is explicit in the
    /// parameters (MM, simple), the AD route where it needs the solved
    /// equilibrium (MA).
    #[default]
    Default,
}

/// [`crate::enclosure::coefficient_errors`] where the enclosure has the
/// polynomial's degree.
fn errors_of<B: EnclosureBall>(coeffs: &[f64], enclosure: Vec<B>) -> Result<Vec<f64>, ModelError> {
    if enclosure.len() != coeffs.len() {
        return Err(ModelError::NotEnclosed(
            "its degree differs from the floating polynomial's",
        ));
    }
    Ok(crate::enclosure::coefficient_errors(coeffs, &enclosure))
}

/// The MM closed form in balls, monic and descending.
fn closed_mm<B: EnclosureBall>(p: &mm::MmParams) -> Vec<B> {
    let l = mm::lambda_enclosure::<B>(p);
    std::iter::once(B::exact(1.0))
        .chain(l.into_iter().rev())
        .collect()
}

/// How tight a bound on a polynomial's coefficient errors
/// ([`AnySail::char_poly_errors_with`]) needs to be; both are rigorous.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bounds {
    /// The floating coefficients' errors to many digits: double-double
    /// balls.
    Tight,
    /// Within some roundings of the computation's amplification, in double
    /// balls: some 5× cheaper (the MM closed form 1 µs).
    Quick,
}

/// Resolved parameters by name, with the minima the paper defines for the
/// model (`null` where it defines none): MM `delta0, epsilon, phi, k, gamma,
/// phi_min, k_min`; MA `delta0, phi, k, gamma, alpha0, phi_min, k_min`;
/// simple `delta0, phi, phi_min, phi_min_printed, k_min`. Serialised as a
/// JSON object with the keys in alphabetical order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ParamValues(pub BTreeMap<String, Option<f64>>);

impl ParamValues {
    /// The value called `name`, if the sail has one.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.0.get(name).copied().flatten()
    }
}

/// The stability boundaries as the paper prints them, where it prints one
/// for the model: MM φ_min and k_min (Eq. `eq:kphi_min`), simple φ_min
/// (Appendix A, misprinted: see `docs/errata.md`), none for MA.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PrintedBoundaries {
    pub phi_min: Option<f64>,
    pub k_min: Option<f64>,
}

/// The SI values of the non-dimensional units, from Appendix C's nominal
/// sail (δ₀ = 0.1, ε = 0.1, φ/φ_min = 1.15, mirrors of A = 10⁻² m² at
/// L = 1 m, accelerated as the 1 g, 10 m² reference sail to 0.2c in
/// 15 min), as the paper gives its dimensional results ("Henceforth, our
/// dimensional results are obtained in terms of these nominal values").
/// MM: t_s = √(MLc/2I₀A), k_s = M/t_s², Γ_s = M/t_s (Eq.
/// `eq:MLT_scale_factors`); simple: the same with M = 2m₁; MA:
/// t_s = √(m₁Lc/I₀A) (the first-principles scale, `docs/errata.md` E3),
/// k_s = m₁L/t_s², Γ_s = m₁L/t_s (Appendix B).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SiScales {
    /// The time unit, s (a rate λ is λ/t_s in 1/s, rad/s).
    pub t_s: f64,
    /// The mass unit, kg.
    pub m_s: f64,
    /// The length unit L, m.
    pub l_s: f64,
    /// The unit of k, in `k_unit`.
    pub k_s: f64,
    pub k_unit: String,
    /// The unit of Γ, in `gamma_unit`.
    pub gamma_s: f64,
    pub gamma_unit: String,
    /// The factor of Eq. `eq:energy_absorbed` that turns the integral of
    /// the intercepted power ([`AnySail::intercepted_power`]) into the
    /// incident laser energy E_L in the model's energy unit: c t_s/(2L) in
    /// the MM and simple units (energy unit 2I₀AL/c), c t_s/L in the MA
    /// units (I₀AL/c).
    pub laser_energy: f64,
}

impl SiScales {
    /// The factor that turns a non-dimensional quantity of kind `unit`
    /// into SI, and the unit's name; None for a pure number or an angle
    /// (radians either way).
    pub fn factor(&self, unit: UnitKind) -> Option<(f64, String)> {
        match unit {
            UnitKind::None | UnitKind::Angle => None,
            UnitKind::Length => Some((self.l_s, "m".into())),
            UnitKind::Mass => Some((self.m_s, "kg".into())),
            UnitKind::Time => Some((self.t_s, "s".into())),
            UnitKind::Rate => Some((1.0 / self.t_s, "1/s".into())),
            UnitKind::Stiffness => Some((self.k_s, self.k_unit.clone())),
            UnitKind::Damping => Some((self.gamma_s, self.gamma_unit.clone())),
        }
    }
}

/// Code generic over one model's state dimension, run by [`AnySail::visit`]
/// monomorphised for the model it holds (the time integrator's route to
/// states on the stack).
pub trait SailVisitor {
    type Output;
    fn visit<S: Sail<N>, const N: usize>(self, sail: &S) -> Self::Output;
}

/// A validated sail of any model, or a design at a parameter point.
#[derive(Debug, Clone, PartialEq)]
pub enum AnySail {
    Mm(MmSail),
    Ma(MaSail),
    Simple(SimpleSail),
    Design(DesignSail),
}

/// [`crate::enclosure::char_poly_enclosure`] from a state given as a slice.
fn enclose<B: EnclosureBall, S: Sail<N>, const N: usize>(
    sail: &S,
    state: &[f64],
) -> Result<Vec<B>, ModelError> {
    let z: [f64; N] = std::array::from_fn(|i| state.get(i).copied().unwrap_or(0.0));
    crate::enclosure::char_poly_enclosure::<B, S, N>(sail, &z)
}

/// Runs `$body` with `$s` bound to the sail's [`Sail`] implementation.
macro_rules! each {
    ($sail:expr, $s:ident => $body:expr) => {
        match $sail {
            AnySail::Mm($s) => $body,
            AnySail::Ma($s) => $body,
            AnySail::Simple($s) => $body,
            AnySail::Design(d) => each_design!(d, $s => $body),
        }
    };
}

impl AnySail {
    /// The built-in model, if it is one (not a design).
    pub fn model(&self) -> Option<Model> {
        match self {
            AnySail::Mm(_) => Some(Model::Mm),
            AnySail::Ma(_) => Some(Model::Ma),
            AnySail::Simple(_) => Some(Model::Simple),
            AnySail::Design(_) => None,
        }
    }

    /// The model's short name, or the design's name.
    pub fn name(&self) -> &str {
        match self {
            AnySail::Design(d) => &d.design().name,
            AnySail::Mm(_) => MmSail::NAME,
            AnySail::Ma(_) => MaSail::NAME,
            AnySail::Simple(_) => SimpleSail::NAME,
        }
    }

    /// Runs `v` on the model's own [`Sail`] implementation.
    pub fn visit<V: SailVisitor>(&self, v: V) -> V::Output {
        each!(self, s => v.visit(s))
    }

    /// The state dimension (coordinates and their velocities).
    pub fn dim(&self) -> usize {
        self.state_names().len()
    }

    /// Names of the state components (coordinates, then velocities `vx`, …).
    pub fn state_names(&self) -> Vec<&str> {
        each!(self, s => s.state_names().to_vec())
    }

    /// The right-hand side f(z) of the equations of motion dz/dt = f(z) at a
    /// state in the model's validity region.
    ///
    /// # Panics
    /// If `z` is not [`AnySail::dim`] long (a caller's contract).
    #[track_caller]
    pub fn rhs(&self, z: &[f64]) -> Result<Vec<f64>, StateError> {
        each!(self, s => {
            let z = z.try_into().expect("a state of the sail's dimension");
            s.check_state(z)?;
            Ok(s.rhs(z).to_vec())
        })
    }

    /// The power the damper dissipates at the state `z`, where the model
    /// defines it (MM: 2Γξ̇², Eq. `eq:heat_generated`; simple: 0; not yet
    /// the MA sail, whose printed spring forces do not sum to zero,
    /// `docs/errata.md` E6; a design: its `dissipated_power`).
    ///
    /// # Panics
    /// If `z` is not [`AnySail::dim`] long (a caller's contract).
    #[track_caller]
    pub fn dissipated_power(&self, z: &[f64]) -> Option<f64> {
        each!(self, s => s.dissipated_power(z.try_into().expect("a state of the sail's dimension")))
    }

    /// The laser power the mirrors intercept at `z` per I₀A (Eq.
    /// `eq:energy_absorbed`'s integrand), where the model defines it (MM,
    /// simple).
    ///
    /// # Panics
    /// If `z` is not [`AnySail::dim`] long (a caller's contract).
    #[track_caller]
    pub fn intercepted_power(&self, z: &[f64]) -> Option<f64> {
        each!(self, s => s.intercepted_power(z.try_into().expect("a state of the sail's dimension")))
    }

    /// The resolved parameters with the paper's minima ([`ParamValues`]).
    pub fn values(&self) -> ParamValues {
        let entries: Vec<(&str, Option<f64>)> = match self {
            AnySail::Mm(s) => {
                let p = *s.params();
                vec![
                    ("delta0", Some(p.delta0)),
                    ("epsilon", Some(p.epsilon)),
                    ("phi", Some(p.phi)),
                    ("k", Some(p.k)),
                    ("gamma", Some(p.gamma)),
                    ("phi_min", Some(mm::phi_min(p.delta0, p.epsilon))),
                    ("k_min", Some(mm::k_min(p.delta0, p.epsilon, p.phi))),
                ]
            }
            AnySail::Ma(s) => {
                let p = s.0;
                vec![
                    ("delta0", Some(p.delta0)),
                    ("phi", Some(p.phi)),
                    ("k", Some(p.k)),
                    ("gamma", Some(p.gamma)),
                    ("alpha0", Some(p.alpha0)),
                    ("phi_min", None),
                    ("k_min", None),
                ]
            }
            AnySail::Simple(s) => {
                let p = s.0;
                vec![
                    ("delta0", Some(p.delta0)),
                    ("phi", Some(p.phi)),
                    ("phi_min", Some(simple::phi_min(p.delta0))),
                    ("phi_min_printed", Some(simple::phi_min_printed(p.delta0))),
                    ("k_min", None),
                ]
            }
            AnySail::Design(d) => {
                let (k_min, phi_min) = d.printed_minima();
                let minima = [("k_min", k_min), ("phi_min", phi_min)];
                let given = d.design().param_info.iter().zip(d.values());
                given
                    .map(|(p, v)| (p.name.as_ref(), Some(*v)))
                    .chain(minima.into_iter().filter(|(_, v)| v.is_some()))
                    .collect()
            }
        };
        ParamValues(
            entries
                .into_iter()
                .map(|(n, v)| (n.to_string(), v))
                .collect(),
        )
    }

    /// The minimum spring constant, where the model defines one (MM,
    /// Eq. `eq:kphi_min`; it is the root of Λ₀).
    pub fn k_min(&self) -> Option<f64> {
        self.values().get("k_min")
    }

    /// The boundaries as printed ([`PrintedBoundaries`]).
    pub fn printed_boundaries(&self) -> PrintedBoundaries {
        match self {
            AnySail::Mm(s) => {
                let p = *s.params();
                PrintedBoundaries {
                    phi_min: Some(mm::phi_min(p.delta0, p.epsilon)),
                    k_min: Some(mm::k_min(p.delta0, p.epsilon, p.phi)),
                }
            }
            AnySail::Simple(s) => PrintedBoundaries {
                phi_min: Some(simple::phi_min_printed(s.0.delta0)),
                k_min: None,
            },
            AnySail::Design(d) => {
                let (k_min, phi_min) = d.printed_minima();
                PrintedBoundaries { phi_min, k_min }
            }
            AnySail::Ma(_) => PrintedBoundaries::default(),
        }
    }

    /// The relative equilibrium, by Newton from the paper's point
    /// ([`solve`]).
    pub fn equilibrium(&self) -> Result<Equilibrium, ModelError> {
        each!(self, s => solve(s, &NewtonParams::default()))
    }

    /// The linearisation about the equilibrium: exact Jacobian and the AD
    /// route's characteristic polynomial ([`linearise`]).
    pub fn linearise(&self) -> Result<Linearisation, ModelError> {
        each!(self, s => linearise(s))
    }

    /// Upper bounds on the errors of floating coefficients `coeffs` of the
    /// sail's characteristic polynomial (from any route), from the rigorous
    /// enclosure about the Newton equilibrium ([`crate::enclosure`]; a
    /// design through its unfolded reference route), or for the MM sail
    /// from its closed form in double-double balls
    /// ([`mm::lambda_enclosure`], which the tests hold to the enclosure
    /// through the Jacobian): [`Bounds::Tight`].
    pub fn char_poly_errors(&self, coeffs: &[f64]) -> Result<Vec<f64>, ModelError> {
        self.char_poly_errors_with(coeffs, Bounds::Tight)
    }

    /// [`AnySail::char_poly_errors`] as tight as `bounds` asks.
    pub fn char_poly_errors_with(
        &self,
        coeffs: &[f64],
        bounds: Bounds,
    ) -> Result<Vec<f64>, ModelError> {
        match (self, bounds) {
            (AnySail::Mm(s), Bounds::Tight) => errors_of(coeffs, closed_mm::<DdBall>(s.params())),
            (AnySail::Mm(s), Bounds::Quick) => errors_of(coeffs, closed_mm::<Ball>(s.params())),
            (_, Bounds::Tight) => errors_of(coeffs, self.enclosure::<DdBall>()?),
            (_, Bounds::Quick) => errors_of(coeffs, self.enclosure::<Ball>()?),
        }
    }

    /// [`crate::enclosure::char_poly_enclosure`] in the arithmetic `B` (a
    /// design through its unfolded reference route).
    fn enclosure<B: EnclosureBall>(&self) -> Result<Vec<B>, ModelError> {
        let state = self.equilibrium()?.state;
        match self {
            AnySail::Design(d) => {
                let design = (**d.design()).clone().unfolded();
                let twin = DesignSail::new(Arc::new(design), d.values().to_vec())?;
                each_design!(&twin, s => enclose::<B, _, _>(s, &state))
            }
            _ => each!(self, s => enclose::<B, _, _>(s, &state)),
        }
    }

    /// The exact (AD) Jacobian at the equilibrium, rows as vectors.
    pub fn jacobian(&self) -> Result<Vec<Vec<f64>>, ModelError> {
        Ok(self.linearise()?.jacobian)
    }

    /// The route [`CharPolyRoute::Default`] takes for this model.
    pub fn default_route(&self) -> CharPolyRoute {
        match self {
            AnySail::Ma(_) | AnySail::Design(_) => CharPolyRoute::Ad,
            AnySail::Mm(_) | AnySail::Simple(_) => CharPolyRoute::ClosedForm,
        }
    }

    /// Whether the sail has a closed form of its polynomial (a design: if
    /// it prints one).
    pub fn has_closed_form(&self) -> bool {
        match self {
            AnySail::Design(d) => d.printed_char_poly().is_some(),
            _ => true,
        }
    }

    /// The monic non-trivial factor of the characteristic polynomial,
    /// descending powers, by `route` (a design: the closed form is the one
    /// it prints, or the AD route where it prints none; the default is
    /// the AD route).
    pub fn char_poly(&self, route: CharPolyRoute) -> Result<Vec<f64>, ModelError> {
        match (route, self) {
            (CharPolyRoute::ClosedForm, AnySail::Design(d)) => match d.printed_char_poly() {
                Some(p) => Ok(p),
                None => Ok(self.linearise()?.char_poly),
            },
            (CharPolyRoute::Ad, _)
            | (CharPolyRoute::Default, AnySail::Ma(_))
            | (_, AnySail::Design(_)) => Ok(self.linearise()?.char_poly),
            (_, AnySail::Mm(s)) => Ok(s.closed_form_char_poly()),
            (_, AnySail::Simple(s)) => Ok(s.closed_form_char_poly()),
            (CharPolyRoute::ClosedForm, AnySail::Ma(s)) => {
                let alpha = self.equilibrium()?.state[3];
                Ok(ma::factors(&s.0, alpha).descending())
            }
        }
    }

    /// The parameters the sail takes: its model's, or its design's.
    pub fn params(&self) -> &[ParamInfo] {
        match self {
            AnySail::Design(d) => &d.design().param_info,
            _ => self.model().unwrap_or_default().params(),
        }
    }

    /// The SI scales of the nominal sail ([`SiScales`]) in the sail's
    /// units (a design's: its `units`).
    pub fn si_scales(&self) -> SiScales {
        match self {
            AnySail::Design(d) => d.design().units.si_scales(),
            _ => self.model().unwrap_or_default().si_scales(),
        }
    }

    /// The characteristic polynomial as a function of k and Γ with exact
    /// parameter derivatives (Newton on double roots): the closed forms of
    /// the MM and MA sails, a design's [`Bilinear`] family where its
    /// polynomial is bilinear in (k, Γ); an error for a sail without both,
    /// or a design whose polynomial is not bilinear in them.
    pub fn k_gamma_family(&self) -> Result<Box<dyn KGammaFamily + '_>, ModelError> {
        match self {
            AnySail::Mm(s) => Ok(Box::new(*s.params())),
            AnySail::Ma(s) => Ok(Box::new(s.0)),
            AnySail::Simple(_) => Err(ParamError::NotApplicable(
                "the simple sail has no spring constant or damping to solve for".into(),
            )
            .into()),
            AnySail::Design(d) => {
                let design = d.design();
                let spec = SailSpec(Spec::Design(design.clone(), d.values().to_vec()));
                // The value and [min, max] of the parameter called `name`.
                let range = |name: &str| {
                    let i = design.params.iter().position(|p| p.name == name)?;
                    let p = &design.params[i];
                    let (lo, hi) = (
                        p.min.unwrap_or(f64::NEG_INFINITY),
                        p.max.unwrap_or(f64::INFINITY),
                    );
                    Some((d.values()[i], (lo, hi)))
                };
                let (Some((k, k_range)), Some((gamma, g_range))) = (range("k"), range("gamma"))
                else {
                    return Err(ParamError::NotApplicable(format!(
                        "the design '{}' has no parameters k and gamma to solve for",
                        design.name
                    ))
                    .into());
                };
                let at = |k: f64, g: f64| {
                    spec.with("k", k)?
                        .with("gamma", g)?
                        .resolve()?
                        .char_poly(CharPolyRoute::Default)
                };
                Ok(Box::new(Bilinear::fit(at, k, gamma, [k_range, g_range])?))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_listed_parameter_can_be_set_and_no_other() {
        for model in Model::ALL {
            let spec = SailSpec::new(model);
            for p in model.params() {
                assert!(
                    spec.with(&p.name, 0.3).is_ok(),
                    "{} {}",
                    model.name(),
                    p.name
                );
                let dashed = p.name.replace('_', "-");
                assert_eq!(spec.with(&dashed, 0.3), spec.with(&p.name, 0.3));
            }
            let e = spec.with("gammma", 1.0).unwrap_err().to_string();
            assert!(e.contains("gammma") && e.contains("delta0, "), "{e}");
        }
        let e = SailSpec::new(Model::Ma).with("k-ratio", 2.0).unwrap_err();
        assert!(e.to_string().contains("no k_min"), "{e}");
    }

    #[test]
    fn presets_resolve_and_name_their_model() {
        for (name, p) in crate::presets::presets() {
            let sail = SailSpec::preset(&name).unwrap().resolve().unwrap();
            assert_eq!(sail.name(), p.model, "{name}");
        }
        let fig3b = SailSpec::preset("fig3b").unwrap().resolve().unwrap();
        let v = fig3b.values();
        let k_ratio = v.get("k").unwrap() / v.get("k_min").unwrap();
        assert!((k_ratio - 4.6869).abs() < 1e-12, "{k_ratio}");
    }

    #[test]
    fn routes_agree_and_default_is_the_documented_one() {
        for model in Model::ALL {
            let sail = SailSpec::new(model).resolve().unwrap();
            let ad = sail.char_poly(CharPolyRoute::Ad).unwrap();
            let closed = sail.char_poly(CharPolyRoute::ClosedForm).unwrap();
            let default = sail.char_poly(CharPolyRoute::Default).unwrap();
            assert!(
                sailstab_testkit::max_rel_diff(&ad, &closed, 1.0) < 1e-12,
                "{model:?}: {ad:?} {closed:?}"
            );
            let expect = if model == Model::Ma { &ad } else { &closed };
            assert_eq!(&default, expect, "{model:?}");
        }
    }

    #[test]
    fn the_visitor_sees_the_models_dimension_and_rhs() {
        struct Dim;
        impl SailVisitor for Dim {
            type Output = usize;
            fn visit<S: Sail<N>, const N: usize>(self, _: &S) -> usize {
                N
            }
        }
        for model in Model::ALL {
            let sail = SailSpec::new(model).resolve().unwrap();
            assert_eq!(sail.visit(Dim), sail.dim());
            let eq = sail.equilibrium().unwrap();
            let f = sail.rhs(&eq.state).unwrap();
            assert_eq!(f.len(), sail.dim());
        }
    }

    #[test]
    fn si_scales_are_appendix_cs() {
        // Appendix C: t_s ≈ 2.92 × 10⁻³ s, k_s ≈ 0.260 kg/s², Γ_s ≈ 7.6 × 10⁻⁴ kg/s.
        let s = SailSpec::new(Model::Mm).resolve().unwrap().si_scales();
        assert!((s.t_s - 2.92e-3).abs() < 5e-6, "{s:?}");
        assert!((s.k_s - 0.260).abs() < 5e-4 && (s.gamma_s - 7.6e-4).abs() < 5e-6);
        // MA's t_s² = m₁Lc/(I₀A) against MM's MLc/(2I₀A): their ratio is
        // √(2m₁/M), M = 2m₁/(1 − ε), with m₁ = Aρ = 10⁻² · 10⁻³/10 kg.
        let ma = SailSpec::new(Model::Ma).resolve().unwrap().si_scales();
        let m1: f64 = 1e-2 * 1e-3 / 10.0;
        let m = 2.0 * m1 / 0.9;
        assert!(
            (ma.t_s / s.t_s - (2.0 * m1 / m).sqrt()).abs() < 1e-12,
            "{ma:?}"
        );
    }

    #[test]
    fn power_flows_where_the_models_define_them() {
        let z8 = [0.1, 0.0, 0.02, 0.3, 0.0, 0.0, 0.1, 0.2];
        let mm = SailSpec::new(Model::Mm).resolve().unwrap();
        let g = mm.values().get("gamma").unwrap();
        assert_eq!(mm.dissipated_power(&z8), Some(2.0 * g * 0.04));
        assert!(mm.intercepted_power(&z8).unwrap() > 0.0);
        let simple = SailSpec::new(Model::Simple).resolve().unwrap();
        assert_eq!(
            simple.dissipated_power(&[0.1, 0.0, 0.02, 0.0, 0.0, 0.1]),
            Some(0.0)
        );
        let ma = SailSpec::new(Model::Ma).resolve().unwrap();
        let z = ma.equilibrium().unwrap().state;
        assert_eq!(ma.dissipated_power(&z), None);
        // c t_s/(2L) with t_s ≈ 2.92 ms: ≈ 4.38 × 10⁵.
        let f = mm.si_scales().laser_energy;
        assert!((f / 4.38e5 - 1.0).abs() < 2e-3, "{f}");
    }

    #[test]
    fn gamma_pencil_reproduces_the_polynomial() {
        let spec = SailSpec::preset("fig3a").unwrap();
        let (a, b) = spec.gamma_pencil().unwrap();
        let g = 0.37;
        let direct = spec.with("gamma", g).unwrap().resolve().unwrap();
        let p = direct.char_poly(CharPolyRoute::Default).unwrap();
        let affine: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x + g * y).collect();
        assert!(sailstab_testkit::max_rel_diff(&p, &affine, 1e-15) < 1e-13);
        let e = SailSpec::new(Model::Simple).gamma_pencil().unwrap_err();
        assert!(e.to_string().contains("no damping"), "{e}");
    }
}
