//! `sailstab design check FILE`: a design file parsed, validated and
//! summarised (coordinates, parameters, masses, the start point, the
//! equilibrium, the verdict), with its printed closed forms held against
//! the first-principles route: a printed polynomial against the AD route
//! (as `eig` does), a printed k_min or φ_min by the verdict on either side
//! of it.

use crate::analysis::analyse_bounded;
use crate::document::Document;
use crate::eig::{linearised, EigDocument};
use crate::error::{usage, AppError};
use crate::sail::SailRequest;
use sailstab_design::file::Design;
use sailstab_poly::verdict::Stability;
use sailstab_sails::any::{AnySail, CharPolyRoute};
use sailstab_sails::design::PointReport;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;

/// `sailstab design check`: a design file and the values to check it at.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignCheckRequest {
    pub file: PathBuf,
    pub design: Arc<Design>,
    pub sail: SailRequest,
}

impl DesignCheckRequest {
    /// The file, read and checked, and the values given over its defaults.
    pub fn new(file: PathBuf, given: Vec<(String, f64)>) -> Result<Self, AppError> {
        let design = Arc::new(Design::read(&file)?);
        let sail = SailRequest::design(design.clone(), given)?;
        Ok(DesignCheckRequest { file, design, sail })
    }
}

/// A parameter at the point checked.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamJson {
    pub name: String,
    pub value: f64,
    pub range: String,
}

/// A point mass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MassJson {
    pub name: String,
    pub mass: f64,
}

/// A printed boundary (k_min, φ_min) and the verdicts just below and just
/// above it (relative step [`BOUNDARY_STEP`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BoundaryCheck {
    /// `k_min` or `phi_min`.
    pub name: String,
    /// The parameter it bounds (`k`, `phi`).
    pub parameter: String,
    pub value: f64,
    pub below: Stability,
    pub above: Stability,
    /// The verdict changes across it.
    pub confirmed: bool,
}

/// A mirror's response table, as `design check` lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableJson {
    /// The file, as the design names it.
    pub file: String,
    pub rows: usize,
    pub angles: usize,
    /// [first, last] angle (rad).
    pub angle_range: [f64; 2],
    /// The wavelengths, on a two-axis table.
    pub wavelengths: Option<usize>,
    pub wavelength_range: Option<[f64; 2]>,
    /// The spline of every other point against the points it leaves out
    /// (largest difference in f_x or f_y); the table's own interpolation
    /// error is about 1/16 of it. `None` below 7 points on every axis.
    pub half_resolution_error: Option<f64>,
    /// Where the mirrors read it at the equilibrium.
    pub reads: Vec<TableReadJson>,
}

/// Where a mirror reads its table at the equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableReadJson {
    /// 1-based, in the file's order.
    pub mirror: usize,
    pub angle: f64,
    pub wavelength: Option<f64>,
    /// The read's place in the angle range, 0 at its first angle, 1 at
    /// its last.
    pub angle_fraction: f64,
}

/// The relative distance from a printed boundary at which the verdicts on
/// its two sides are taken.
pub const BOUNDARY_STEP: f64 = 1e-4;

/// The document of `sailstab design check`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignDocument {
    pub file: String,
    pub name: String,
    pub description: String,
    pub units: String,
    pub coordinates: Vec<String>,
    pub parameters: Vec<ParamJson>,
    pub masses: Vec<MassJson>,
    pub mirrors: usize,
    pub forces: usize,
    pub generalised_forces: usize,
    pub dissipated_power: bool,
    /// Which route evaluates the equations, and which code runs them.
    #[serde(default)]
    pub route: String,
    pub conditions: Vec<String>,
    /// The start of the equilibrium search.
    pub start: PointReport,
    /// The same at the equilibrium.
    pub at_equilibrium: PointReport,
    pub boundaries: Vec<BoundaryCheck>,
    /// The mirrors' response tables.
    #[serde(default)]
    pub tables: Vec<TableJson>,
    /// The linearisation, as `eig` reports it.
    pub eig: EigDocument,
}

impl Document for DesignDocument {}

/// The design checked at the request's values.
pub fn design_check(r: &DesignCheckRequest) -> Result<DesignDocument, AppError> {
    let design = &r.design;
    let spec = r.sail.spec();
    let sail = spec.resolve()?;
    let AnySail::Design(d) = &sail else {
        return Err(usage("not a design"));
    };
    let eig = linearised(&sail, false)?;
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
        let verdict = |v: f64| -> Result<Stability, AppError> {
            let p = spec.with(parameter, v)?.resolve()?;
            Ok(analyse_bounded(&p, &p.char_poly(CharPolyRoute::Default)?)?
                .0
                .stability())
        };
        let (below, above) = (
            verdict(value * (1.0 - BOUNDARY_STEP))?,
            verdict(value * (1.0 + BOUNDARY_STEP))?,
        );
        boundaries.push(BoundaryCheck {
            name: name.into(),
            parameter: parameter.into(),
            value,
            below,
            above,
            confirmed: below != above,
        });
    }
    let reads = d.table_reads(&eig.equilibrium.equilibrium.state);
    let tables = design
        .tables()
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let (lo, hi) = t.angle_range();
            TableJson {
                file: t.origin.clone(),
                rows: t.rows,
                angles: t.angles.len(),
                angle_range: [lo, hi],
                wavelengths: t.wavelengths.as_ref().map(Vec::len),
                wavelength_range: t.wavelength_range().map(|(a, b)| [a, b]),
                half_resolution_error: t.half_resolution_error(),
                reads: reads
                    .iter()
                    .filter(|r| r.table == i)
                    .map(|r| TableReadJson {
                        mirror: r.mirror,
                        angle: r.angle,
                        wavelength: r.wavelength,
                        angle_fraction: (r.angle - lo) / (hi - lo),
                    })
                    .collect(),
            }
        })
        .collect();
    Ok(DesignDocument {
        file: design.origin.clone(),
        name: design.name.to_string(),
        description: design.description.clone(),
        units: design.units.name().to_string(),
        coordinates: design.coordinates.clone(),
        parameters: design
            .param_info
            .iter()
            .zip(d.values())
            .map(|(p, v)| ParamJson {
                name: p.name.to_string(),
                value: *v,
                range: p.range.to_string(),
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
        route: d.design().route_description(),
        conditions: design
            .condition_names()
            .into_iter()
            .map(String::from)
            .collect(),
        start: d.start_report(),
        at_equilibrium,
        boundaries,
        tables,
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

impl fmt::Display for DesignDocument {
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
        writeln!(f, "route: {}", self.route)?;
        for t in &self.tables {
            write!(
                f,
                "table {}: {} rows, {} angles in [{:.6}, {:.6}] rad",
                t.file, t.rows, t.angles, t.angle_range[0], t.angle_range[1]
            )?;
            if let (Some(n), Some([a, b])) = (t.wavelengths, t.wavelength_range) {
                write!(f, " x {n} wavelengths in [{a:.6e}, {b:.6e}]")?;
            }
            match t.half_resolution_error {
                Some(e) => writeln!(
                    f,
                    "; at half resolution it errs by {e:.2e} (its own error about {:.1e})",
                    e / 16.0
                )?,
                None => writeln!(f, "; too few points for an error estimate")?,
            }
            for r in &t.reads {
                write!(
                    f,
                    "  mirror {} reads it at the equilibrium at angle {:.6} ({:.1} % into its range)",
                    r.mirror,
                    r.angle,
                    100.0 * r.angle_fraction
                )?;
                match r.wavelength {
                    Some(w) => writeln!(f, ", wavelength {w:.6e}")?,
                    None => writeln!(f)?,
                }
            }
        }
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
            self.eig.stability.as_str(),
            self.eig.spectral_abscissa.value
        )?;
        for b in &self.boundaries {
            writeln!(
                f,
                "printed {} = {:.10e}: {} at {}(1 - {BOUNDARY_STEP:e}), {} at {}(1 + {BOUNDARY_STEP:e}): {}",
                b.name,
                b.value,
                b.below.as_str(),
                b.name,
                b.above.as_str(),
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
