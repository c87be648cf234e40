//! The built-in models' catalogue: which models there are ([`Model`]),
//! the parameters each takes ([`ParamInfo`], with its kind of quantity,
//! [`UnitKind`]), the SI values of their units ([`SiScales`], Appendix C)
//! and the one spelling of a parameter's name ([`canonical_name`]).
//! `sailstab_sails::any` builds sails of any kind on it, designs read
//! from files among them.

use crate::error::ParamError;
use crate::ma::MaSail;
use crate::mm::MmSail;
use crate::nominal::{ma_time_scale, NominalInputs, Scales, C};
use crate::presets::Preset;
use crate::sail::Sail;
use crate::simple::SimpleSail;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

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

    /// The parameters a sail of this model takes.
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
    pub fn no_relative_form(self, name: &str) -> Option<ParamError> {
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
