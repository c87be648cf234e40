//! `sailstab eig`: linearisation of one sail about its equilibrium.
//!
//! JSON document (one object):
//! `{"model", "params": {…, "phi_min", "k_min"}, "equilibrium": {"state",
//! "state_names", "residual", "acceleration_y", "iterations",
//! "paper_point_residual", "paper_point_is_equilibrium"}, "jacobian": [rows],
//! "char_poly": [1, …] (monic non-trivial factor, descending powers),
//! "char_poly_closed_form": [1, …], "coefficient_errors": [bounds] | null,
//! "routes_max_rel_diff", "trivial_zero_roots": 2, "eigenvalues",
//! "eigenvalues_of", "stability", "verdict_basis", "verdict_note" (where
//! there is one), "routh_hurwitz", "spectral_abscissa"}` (as specified in `analysis.rs`, for
//! the non-trivial factor named by `eigenvalues_of`: the closed form where it
//! is explicit in the parameters, MM and simple, the AD route's for MA; the
//! trivial zero roots are the separate count).

use crate::analysis::{
    analyse_bounded, basis_words, root_rows, RootJson, RouthHurwitzJson, SpectralAbscissaJson,
};
use crate::document::Document;
use crate::error::AppError;
use crate::sail::SailRequest;
use crate::units::si_factor;
use sailstab_model::equilibrium::Equilibrium;
use sailstab_model::linearise::{routes_max_rel_diff, Linearisation};
use sailstab_poly::verdict::{Basis, Stability};
use sailstab_sails::any::{AnySail, CharPolyRoute, ParamValues, SiScales};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;

/// `sailstab eig`: a sail to linearise, with or without SI units.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EigRequest {
    pub sail: SailRequest,
    /// Also in SI units, from Appendix C's nominal sail.
    pub dimensional: bool,
}

/// The equilibrium with the names of its state components.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EquilibriumJson {
    #[serde(flatten)]
    pub equilibrium: Equilibrium,
    pub state_names: Vec<String>,
}

/// A root in SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SiRoot {
    pub im_rad_per_s: f64,
    pub multiplicity: usize,
    pub radius_per_s: f64,
    pub re_per_s: f64,
}

/// A parameter in SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SiValue {
    pub unit: String,
    pub value: f64,
}

/// `eig --dimensional`: the eigenvalues and every parameter with a unit
/// (its kind, [`sailstab_sails::any::UnitKind`]) in SI units; k and Γ also
/// on their own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dimensional {
    pub eigenvalues: Vec<SiRoot>,
    pub gamma: Option<f64>,
    pub k: Option<f64>,
    #[serde(default)]
    pub params: BTreeMap<String, SiValue>,
    pub scales: SiScales,
    pub spectral_abscissa_per_s: f64,
}

impl Dimensional {
    fn new(sail: &AnySail, roots: &[RootJson]) -> Dimensional {
        let s = sail.si_scales();
        let v = sail.values();
        let si = |name: &str| Some(v.get(name)? * si_factor(sail, name)?.0);
        let params = sail
            .params()
            .iter()
            .filter_map(|p| {
                let (f, unit) = si_factor(sail, &p.name)?;
                let value = v.get(&p.name)? * f;
                Some((p.name.to_string(), SiValue { unit, value }))
            })
            .collect();
        let abscissa = roots.iter().map(|r| r.re).fold(f64::NEG_INFINITY, f64::max);
        Dimensional {
            eigenvalues: roots
                .iter()
                .map(|r| SiRoot {
                    im_rad_per_s: r.im / s.t_s,
                    multiplicity: r.multiplicity,
                    radius_per_s: r.radius / s.t_s,
                    re_per_s: r.re / s.t_s,
                })
                .collect(),
            gamma: si("gamma"),
            k: si("k"),
            params,
            spectral_abscissa_per_s: abscissa / s.t_s,
            scales: s,
        }
    }
}

/// Which polynomial a document's eigenvalues and verdict are of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EigenvaluesOf {
    /// The AD route's (`char_poly`).
    CharPoly,
    /// The closed form (`char_poly_closed_form`).
    CharPolyClosedForm,
}

/// The document of `sailstab eig`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EigDocument {
    pub char_poly: Vec<f64>,
    /// `null` for a design that prints no closed form.
    pub char_poly_closed_form: Option<Vec<f64>>,
    /// Rigorous bounds on the errors of the analysed polynomial's
    /// coefficients (`eigenvalues_of`), which the eigenvalues' radii and the
    /// verdict cover; `null` where the enclosure failed (the verdict is then
    /// `undecided`).
    #[serde(default)]
    pub coefficient_errors: Option<Vec<f64>>,
    pub eigenvalues: Vec<RootJson>,
    /// Which polynomial the eigenvalues and the verdict are of.
    pub eigenvalues_of: EigenvaluesOf,
    pub equilibrium: EquilibriumJson,
    pub jacobian: Vec<Vec<f64>>,
    pub model: String,
    pub params: ParamValues,
    pub routes_max_rel_diff: Option<f64>,
    pub routh_hurwitz: RouthHurwitzJson,
    pub spectral_abscissa: SpectralAbscissaJson,
    pub stability: Stability,
    pub trivial_zero_roots: usize,
    pub verdict_basis: Basis,
    /// Why the verdict is what it is, where the words alone do not say it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verdict_note: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dimensional: Option<Dimensional>,
}

/// Linearises the sail and analyses its non-trivial factor.
pub fn eig(r: &EigRequest) -> Result<EigDocument, AppError> {
    linearised(&r.sail.sail()?, r.dimensional)
}

/// [`eig`] for a validated sail.
pub fn linearised(sail: &AnySail, dimensional: bool) -> Result<EigDocument, AppError> {
    let Linearisation {
        equilibrium,
        jacobian,
        char_poly,
        trivial_zero_roots,
    } = sail.linearise()?;
    let closed = if sail.has_closed_form() {
        Some(sail.char_poly(CharPolyRoute::ClosedForm)?)
    } else {
        None
    };
    // The eigenvalues and the verdict are those of the polynomial every
    // command uses: the closed form where it is explicit in the parameters
    // (its structural zeros exact: the simple sail's odd coefficients), the
    // AD route's where it needs the solved equilibrium (MA).
    let (analysed, eigenvalues_of) = match (sail.default_route(), &closed) {
        (CharPolyRoute::ClosedForm, Some(c)) => (c, EigenvaluesOf::CharPolyClosedForm),
        _ => (&char_poly, EigenvaluesOf::CharPoly),
    };
    let (analysis, coefficient_errors) = analyse_bounded(sail, analysed)?;
    let eigenvalues = analysis.roots_json();
    Ok(EigDocument {
        routes_max_rel_diff: closed
            .as_ref()
            .map(|c| routes_max_rel_diff(&char_poly, c, &jacobian)),
        char_poly,
        char_poly_closed_form: closed,
        coefficient_errors,
        dimensional: dimensional.then(|| Dimensional::new(sail, &eigenvalues)),
        eigenvalues,
        eigenvalues_of,
        equilibrium: EquilibriumJson {
            equilibrium,
            state_names: sail.state_names().iter().map(|n| n.to_string()).collect(),
        },
        jacobian,
        model: sail.name().to_string(),
        params: sail.values(),
        routh_hurwitz: analysis.routh_hurwitz_json(),
        spectral_abscissa: analysis.spectral_abscissa_json(),
        stability: analysis.stability(),
        trivial_zero_roots,
        verdict_basis: analysis.verdict_basis(),
        verdict_note: analysis.verdict_note(),
    })
}

impl Document for EigDocument {}

/// `x` in scientific notation, `-` for none.
fn num(x: Option<f64>) -> String {
    x.map_or_else(|| "-".into(), |x| format!("{x:.10e}"))
}

impl fmt::Display for EigDocument {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let eq = &self.equilibrium.equilibrium;
        writeln!(f, "model: {}", self.model)?;
        writeln!(f, "parameters (non-dimensional, Appendix C scales):")?;
        for (k, v) in &self.params.0 {
            writeln!(f, "  {k:<16} {}", num(*v))?;
        }
        writeln!(
            f,
            "equilibrium (residual {}, {} Newton steps; paper's point is {}an equilibrium, residual {}):",
            num(Some(eq.residual)),
            eq.iterations,
            if eq.paper_point_is_equilibrium { "" } else { "NOT " },
            num(Some(eq.paper_point_residual))
        )?;
        for (n, v) in self.equilibrium.state_names.iter().zip(&eq.state) {
            writeln!(f, "  {n:<16} {}", num(Some(*v)))?;
        }
        writeln!(f, "  {:<16} {}", "d2y/dt2", num(Some(eq.acceleration_y)))?;
        if eq.acceleration_y < 0.0 {
            writeln!(
                f,
                "  warning: d2y/dt2 < 0: at its equilibrium the sail accelerates against the \
                 beam (for the MA sail's printed forces, docs/errata.md E6)"
            )?;
        }
        writeln!(f, "jacobian:")?;
        for row in &self.jacobian {
            // + 0.0 prints an exact −0 as 0.
            let cells: Vec<String> = row.iter().map(|v| format!("{:>11.4e}", v + 0.0)).collect();
            writeln!(f, "  {}", cells.join(" "))?;
        }
        writeln!(
            f,
            "characteristic polynomial: lambda^{} x [monic factor below], descending powers",
            self.trivial_zero_roots
        )?;
        writeln!(
            f,
            "  {:<6} {:>22} {:>22} {:>12}",
            "power", "AD route", "closed form", "error bound"
        )?;
        let deg = self.char_poly.len().saturating_sub(1);
        for (i, a) in self.char_poly.iter().enumerate() {
            let c = self.char_poly_closed_form.as_ref().map(|c| c[i]);
            let e = self.coefficient_errors.as_ref().map_or_else(
                || "-".to_string(),
                |e| format!("{:.2e}", e.get(i).copied().unwrap_or(f64::NAN)),
            );
            writeln!(
                f,
                "  {:<6} {:>22} {:>22} {:>12}",
                deg - i,
                num(Some(*a)),
                num(c),
                e
            )?;
        }
        let of_words = match self.eigenvalues_of {
            EigenvaluesOf::CharPoly => "the AD route's",
            EigenvaluesOf::CharPolyClosedForm => "the closed form's",
        };
        writeln!(
            f,
            "  (error bound: rigorous, of {of_words} coefficients against the exact polynomial; \
             the radii below cover it)"
        )?;
        let of = match self.eigenvalues_of {
            EigenvaluesOf::CharPoly => "AD route",
            EigenvaluesOf::CharPolyClosedForm => "closed form",
        };
        writeln!(
            f,
            "eigenvalues of the non-trivial factor ({of}; plus {} trivial zeros):",
            self.trivial_zero_roots
        )?;
        root_rows(f, &self.eigenvalues)?;
        let rh = &self.routh_hurwitz;
        let decided = if self.stability == Stability::Undecided {
            "nothing decides it, see below".to_string()
        } else {
            format!("decided by the {}", basis_words(self.verdict_basis))
        };
        writeln!(
            f,
            "stability: {} (Routh-Hurwitz: {} right, {} on the axis, {} left; Lienard-Chipart {}; {decided})",
            self.stability.as_str(),
            rh.rhp,
            rh.imag_axis,
            rh.lhp,
            rh.lienard_chipart,
        )?;
        if let Some(note) = &self.verdict_note {
            writeln!(f, "  ({note})")?;
        }
        let cells: Vec<String> = rh.hurwitz.iter().map(|v| format!("{v:.4e}")).collect();
        writeln!(f, "Hurwitz determinants: {}", cells.join(" "))?;
        if let Some(d) = &self.dimensional {
            let s = &d.scales;
            writeln!(
                f,
                "in SI units (Appendix C's nominal sail, t_s = {:.4e} s):",
                s.t_s
            )?;
            for (name, p) in &d.params {
                writeln!(f, "  {name:<16} {:.6e} {}", p.value, p.unit)?;
            }
            writeln!(
                f,
                "  {:>24} {:>24} {:>10} {:>4}",
                "re [1/s]", "im [rad/s]", "radius", "mult"
            )?;
            for r in &d.eigenvalues {
                writeln!(
                    f,
                    "  {:>24.16e} {:>24.16e} {:>10.2e} {:>4}",
                    r.re_per_s, r.im_rad_per_s, r.radius_per_s, r.multiplicity
                )?;
            }
        }
        Ok(())
    }
}
