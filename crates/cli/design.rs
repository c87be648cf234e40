//! `sailstab design check FILE`: a design file parsed, validated and
//! summarised (coordinates, parameters, masses, the start point, the
//! equilibrium, the verdict), with its printed closed forms held against
//! the first-principles route: a printed polynomial against the AD route
//! (as `eig` does), a printed k_min or φ_min by the verdict on either side
//! of it.

use crate::args::DesignCheckArgs;
use crate::eig::{self, EigReport};
use crate::error::CliError;
use crate::output::{emit_checked, Report};
use crate::report::analyse;
use sailstab_model::any::{AnySail, CharPolyRoute, SailSpec};
use sailstab_model::design::sail::PointReport;
use sailstab_poly::poly::Poly;
use serde::Serialize;
use std::fmt;

/// A parameter at the point checked.
#[derive(Serialize)]
pub struct ParamJson {
    pub name: &'static str,
    pub value: f64,
    pub range: &'static str,
}

/// A point mass.
#[derive(Serialize)]
pub struct MassJson {
    pub name: String,
    pub mass: f64,
}

/// A printed boundary (k_min, φ_min) and the verdicts just below and just
/// above it (relative step [`BOUNDARY_STEP`]).
#[derive(Serialize)]
pub struct BoundaryCheck {
    /// `k_min` or `phi_min`.
    pub name: &'static str,
    /// The parameter it bounds (`k`, `phi`).
    pub parameter: &'static str,
    pub value: f64,
    pub below: &'static str,
    pub above: &'static str,
    /// The verdict changes across it.
    pub confirmed: bool,
}

/// The relative distance from a printed boundary at which the verdicts on
/// its two sides are taken.
pub const BOUNDARY_STEP: f64 = 1e-4;

/// The report of `sailstab design check`.
#[derive(Serialize)]
pub struct DesignReport {
    pub file: String,
    pub name: &'static str,
    pub description: String,
    pub units: &'static str,
    pub coordinates: Vec<String>,
    pub parameters: Vec<ParamJson>,
    pub masses: Vec<MassJson>,
    pub mirrors: usize,
    pub forces: usize,
    pub generalised_forces: usize,
    pub dissipated_power: bool,
    pub conditions: Vec<String>,
    /// The start of the equilibrium search.
    pub start: PointReport,
    /// The same at the equilibrium.
    pub at_equilibrium: PointReport,
    pub boundaries: Vec<BoundaryCheck>,
    /// The linearisation, as `eig` reports it.
    pub eig: EigReport,
}

impl Report for DesignReport {}

/// Runs `sailstab design check`.
pub fn run(a: &DesignCheckArgs) -> Result<(), CliError> {
    emit_checked("design check", &a.out, || report(a))
}

/// The report for the file and values the flags give.
pub fn report(a: &DesignCheckArgs) -> Result<DesignReport, CliError> {
    let design = crate::sail::design(&a.file)?;
    let mut spec = SailSpec::design(design.clone());
    for (name, v) in &a.set {
        spec.set(name, *v)
            .map_err(|e| CliError::Usage(format!("--set {name}: {e}")))?;
    }
    let sail = spec.resolve()?;
    let AnySail::Design(d) = &sail else {
        return Err(CliError::Usage("not a design".into()));
    };
    let eig = eig::report(&sail, false)?;
    let at_equilibrium = d.point_report(&eig.equilibrium.equilibrium.state);
    let (mirrors, forces, generalised_forces) = design.counts();
    let mut boundaries = Vec::new();
    for (name, parameter, value) in [
        ("k_min", "k", d.printed_minima().0),
        ("phi_min", "phi", d.printed_minima().1),
    ] {
        let Some(value) = value else { continue };
        if spec.param(parameter).is_none() {
            continue;
        }
        let verdict = |v: f64| -> Result<&'static str, CliError> {
            let p = spec.with(parameter, v)?.resolve()?;
            Ok(analyse(&Poly::new(&p.char_poly(CharPolyRoute::Default)?)?)?.stability())
        };
        let (below, above) = (
            verdict(value * (1.0 - BOUNDARY_STEP))?,
            verdict(value * (1.0 + BOUNDARY_STEP))?,
        );
        boundaries.push(BoundaryCheck {
            name,
            parameter,
            value,
            below,
            above,
            confirmed: below != above,
        });
    }
    Ok(DesignReport {
        file: design.origin.clone(),
        name: design.name,
        description: design.description.clone(),
        units: design.units.name(),
        coordinates: design.coordinates.clone(),
        parameters: design
            .param_info
            .iter()
            .zip(d.values())
            .map(|(p, v)| ParamJson {
                name: p.name,
                value: *v,
                range: p.range,
            })
            .collect(),
        masses: design
            .mass_names()
            .into_iter()
            .zip(d.masses())
            .map(|(n, m)| MassJson {
                name: n.to_string(),
                mass: m,
            })
            .collect(),
        mirrors,
        forces,
        generalised_forces,
        dissipated_power: design.has_dissipated_power(),
        conditions: design
            .condition_names()
            .into_iter()
            .map(String::from)
            .collect(),
        start: d.start_report(),
        at_equilibrium,
        boundaries,
        eig,
    })
}

fn point(f: &mut fmt::Formatter<'_>, coordinates: &[String], p: &PointReport) -> fmt::Result {
    let at: Vec<String> = coordinates
        .iter()
        .zip(&p.coordinates)
        .map(|(n, v)| format!("{n} = {v:.10e}"))
        .collect();
    writeln!(f, "  coordinates: {}", at.join(", "))?;
    writeln!(
        f,
        "  mass matrix condition number: {:.4e}",
        p.mass_condition
    )?;
    for (name, v) in &p.conditions {
        writeln!(
            f,
            "  {:<8} {name} ({v:.4e})",
            if *v > 0.0 { "holds" } else { "FAILS" }
        )?;
    }
    Ok(())
}

impl fmt::Display for DesignReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "design '{}' ({}): {}",
            self.name, self.file, self.description
        )?;
        writeln!(
            f,
            "units: {} (the paper's); coordinates: {}",
            self.units,
            self.coordinates.join(", ")
        )?;
        writeln!(f, "parameters:")?;
        for p in &self.parameters {
            writeln!(
                f,
                "  {:<12} {:<22} {}",
                p.name,
                format!("{:.10e}", p.value),
                p.range
            )?;
        }
        let masses: Vec<String> = self
            .masses
            .iter()
            .map(|m| format!("{} {:.6e}", m.name, m.mass))
            .collect();
        writeln!(f, "masses: {}", masses.join(", "))?;
        writeln!(
            f,
            "{} mirrors, {} point forces, {} generalised forces; dissipated power {}",
            self.mirrors,
            self.forces,
            self.generalised_forces,
            if self.dissipated_power {
                "defined"
            } else {
                "not defined"
            }
        )?;
        writeln!(f, "start of the equilibrium search:")?;
        point(f, &self.coordinates, &self.start)?;
        let eq = &self.eig.equilibrium.equilibrium;
        writeln!(
            f,
            "equilibrium ({} Newton steps, residual {:.3e}, d2y/dt2 = {:.10e}):",
            eq.iterations, eq.residual, eq.acceleration_y
        )?;
        point(f, &self.coordinates, &self.at_equilibrium)?;
        let poly: Vec<String> = self
            .eig
            .char_poly
            .iter()
            .map(|c| format!("{c:.6e}"))
            .collect();
        writeln!(
            f,
            "characteristic polynomial (AD route, lambda^{} split off): {}",
            self.eig.trivial_zero_roots,
            poly.join(" ")
        )?;
        if let Some(d) = self.eig.routes_max_rel_diff {
            writeln!(
                f,
                "printed polynomial against the AD route: max relative difference {d:.3e}"
            )?;
        }
        writeln!(f, "eigenvalues (re, im, radius):")?;
        for r in &self.eig.eigenvalues {
            writeln!(f, "  {:>24.16e} {:>24.16e} {:>10.2e}", r.re, r.im, r.radius)?;
        }
        writeln!(
            f,
            "stability: {} (spectral abscissa {:.6e})",
            self.eig.stability, self.eig.spectral_abscissa.value
        )?;
        for b in &self.boundaries {
            writeln!(
                f,
                "printed {} = {:.10e}: {} at {}(1 - {BOUNDARY_STEP:e}), {} at {}(1 + {BOUNDARY_STEP:e}): {}",
                b.name,
                b.value,
                b.below,
                b.name,
                b.above,
                b.name,
                if b.confirmed {
                    "the verdict changes there"
                } else {
                    "NOT a boundary here"
                }
            )?;
        }
        Ok(())
    }
}
