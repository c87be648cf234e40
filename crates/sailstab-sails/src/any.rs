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
//! use sailstab_sails::any::{CharPolyRoute, SailSpec};
//! let mut spec = SailSpec::preset("fig3b")?;
//! spec.set("gamma", 0.02)?;
//! let sail = spec.resolve()?;
//! assert_eq!(sail.name(), "mm");
//! assert_eq!(sail.state_names()[3], "xi");
//! let p = sail.char_poly(CharPolyRoute::ClosedForm)?;
//! assert_eq!(p.len(), 7);
//! # Ok::<(), sailstab_model::error::ModelError>(())
//! ```

pub use sailstab_model::catalog::{
    canonical_name, given_values, Model, ParamInfo, SiScales, UnitKind, BUILT_IN_PARAMS,
};

use crate::design::{each_design, DesignSail};
use sailstab_design::file::Design;
use sailstab_model::enclosure::EnclosureBall;
use sailstab_model::equilibrium::{solve, Equilibrium, NewtonParams};
use sailstab_model::error::{ModelError, ParamError, StateError};
use sailstab_model::linearise::{linearise, Linearisation};
use sailstab_model::ma::{self, MaSail, MaSpec};
use sailstab_model::mm::{self, MmSail, MmSpec};
use sailstab_model::parametric::{Bilinear, KGammaFamily};
use sailstab_model::params::Value;
use sailstab_model::presets::{preset, Preset};
use sailstab_model::sail::Sail;
use sailstab_model::simple::{self, SimpleSail, SimpleSpec};
use sailstab_poly::ball::dd::DdBall;
use sailstab_poly::ball::Ball;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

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
    pub fn with_design_route(&self, route: sailstab_design::compiled::Route) -> Option<SailSpec> {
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

/// [`sailstab_model::enclosure::coefficient_errors`] where the enclosure has the
/// polynomial's degree.
fn errors_of<B: EnclosureBall>(coeffs: &[f64], enclosure: Vec<B>) -> Result<Vec<f64>, ModelError> {
    if enclosure.len() != coeffs.len() {
        return Err(ModelError::NotEnclosed(
            "its degree differs from the floating polynomial's",
        ));
    }
    Ok(sailstab_model::enclosure::coefficient_errors(
        coeffs, &enclosure,
    ))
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

/// [`sailstab_model::enclosure::char_poly_enclosure`] from a state given as a slice.
fn enclose<B: EnclosureBall, S: Sail<N>, const N: usize>(
    sail: &S,
    state: &[f64],
) -> Result<Vec<B>, ModelError> {
    let z: [f64; N] = std::array::from_fn(|i| state.get(i).copied().unwrap_or(0.0));
    sailstab_model::enclosure::char_poly_enclosure::<B, S, N>(sail, &z)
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
    /// enclosure about the Newton equilibrium ([`sailstab_model::enclosure`]; a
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

    /// [`sailstab_model::enclosure::char_poly_enclosure`] in the arithmetic `B` (a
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
