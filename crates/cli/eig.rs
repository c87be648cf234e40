//! `sailstab eig`: linearisation of one sail about its equilibrium.
//!
//! JSON document (one object):
//! `{"model", "params": {…, "phi_min", "k_min"}, "equilibrium": {"state",
//! "state_names", "residual", "acceleration_y", "iterations",
//! "paper_point_residual", "paper_point_is_equilibrium"}, "jacobian": [rows],
//! "char_poly": [1, …] (monic non-trivial factor, descending powers),
//! "char_poly_closed_form": [1, …], "routes_max_rel_diff", "trivial_zero_roots": 2,
//! "eigenvalues", "stability", "routh_hurwitz", "spectral_abscissa"}` (the last
//! four as specified in `report.rs`, for the non-trivial factor; the trivial
//! zero roots are the separate count).

use crate::args::EigArgs;
use crate::error::CliError;
use crate::report::analyse;
use crate::sail::{build, AnySail};
use sailstab_model::linearise::{linearise, Linearisation};
use sailstab_model::ma;
use sailstab_model::sail::Sail;
use sailstab_poly::poly::Poly;
use serde_json::{json, Value as Json};
use std::fmt::Write as _;

/// Linearises the sail and returns the JSON document.
pub fn document(sail: &AnySail) -> Result<Json, CliError> {
    let (lin, names, closed) = match sail {
        AnySail::Mm(s) => (
            linearise(s)?,
            s.state_names().to_vec(),
            s.closed_form_char_poly(),
        ),
        AnySail::Simple(s) => (
            linearise(s)?,
            s.state_names().to_vec(),
            s.closed_form_char_poly(),
        ),
        AnySail::Ma(s) => {
            let lin = linearise(s)?;
            let closed = ma::factors(&s.0, lin.equilibrium.state[3]).descending();
            (lin, s.state_names().to_vec(), closed)
        }
    };
    let Linearisation {
        equilibrium: eq,
        jacobian,
        char_poly,
        trivial_zero_roots,
    } = lin;
    let poly = Poly::new(&char_poly).map_err(|e| CliError::Numerical(e.to_string()))?;
    let analysis = analyse(&poly)?;
    Ok(json!({
        "model": sail.name(),
        "params": sail.params_json(),
        "equilibrium": {
            "state": eq.state,
            "state_names": names,
            "residual": eq.residual,
            "acceleration_y": eq.acceleration_y,
            "iterations": eq.iterations,
            "paper_point_residual": eq.paper_point_residual,
            "paper_point_is_equilibrium": eq.paper_point_is_equilibrium,
        },
        "jacobian": jacobian,
        "char_poly": char_poly,
        "routes_max_rel_diff": routes_disagreement(&char_poly, &closed, &jacobian),
        "char_poly_closed_form": closed,
        "trivial_zero_roots": trivial_zero_roots,
        "eigenvalues": analysis.roots_json(),
        "stability": analysis.stability(),
        "routh_hurwitz": analysis.routh_hurwitz_json(),
        "spectral_abscissa": analysis.spectral_abscissa_json(),
    }))
}

/// Largest relative difference between the AD and closed-form coefficients,
/// relative where the closed form is nonzero, else against the natural scale
/// C(n,k)‖J‖_F^k. Near 1e-15 at the paper's parameters; large values flag a
/// badly graded Jacobian (ε ≲ 10⁻⁶, say) where Hessenberg + La Budde loses
/// the small coefficients, or a coefficient near a cancellation (k ≈ k_min).
fn routes_disagreement(ad: &[f64], closed: &[f64], j: &[Vec<f64>]) -> f64 {
    let norm = j.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    let n = ad.len().saturating_sub(1);
    let binom = |k: usize| (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64);
    ad.iter()
        .zip(closed)
        .enumerate()
        .map(|(k, (&a, &c))| {
            // Relative where the closed form is nonzero; an exact zero (Γ = 0)
            // is measured against the coefficient's natural scale.
            let scale = if c == 0.0 {
                binom(k) * norm.powi(k as i32)
            } else {
                a.abs().max(c.abs())
            };
            if a == c {
                0.0
            } else {
                (a - c).abs() / scale
            }
        })
        .fold(0.0, f64::max)
}

/// Runs `sailstab eig`, returning what to print on stdout.
pub fn run(args: &EigArgs) -> Result<String, CliError> {
    let sail = build(&args.sail)?;
    let doc = document(&sail)?;
    if args.json {
        Ok(format!("{doc}\n"))
    } else {
        Ok(readable(&doc))
    }
}

/// The readable form of the document.
fn readable(doc: &Json) -> String {
    let mut out = String::new();
    let num = |v: &Json| {
        v.as_f64()
            .map(|x| format!("{x:.10e}"))
            .unwrap_or_else(|| "-".into())
    };
    let _ = writeln!(out, "model: {}", doc["model"].as_str().unwrap_or("?"));
    let _ = writeln!(out, "parameters:");
    if let Some(params) = doc["params"].as_object() {
        for (k, v) in params {
            let _ = writeln!(out, "  {k:<16} {}", num(v));
        }
    }
    let eq = &doc["equilibrium"];
    let _ = writeln!(out, "equilibrium (residual {}, {} Newton steps; paper's point is {}an equilibrium, residual {}):",
        num(&eq["residual"]), eq["iterations"], if eq["paper_point_is_equilibrium"].as_bool() == Some(true) { "" } else { "NOT " }, num(&eq["paper_point_residual"]));
    if let (Some(names), Some(state)) = (eq["state_names"].as_array(), eq["state"].as_array()) {
        for (n, v) in names.iter().zip(state) {
            let _ = writeln!(out, "  {:<16} {}", n.as_str().unwrap_or("?"), num(v));
        }
    }
    let _ = writeln!(out, "  {:<16} {}", "d2y/dt2", num(&eq["acceleration_y"]));
    let _ = writeln!(out, "jacobian:");
    if let Some(rows) = doc["jacobian"].as_array() {
        for row in rows {
            let cells: Vec<String> = row
                .as_array()
                .map(|r| {
                    r.iter()
                        .map(|v| format!("{:>11.4e}", v.as_f64().unwrap_or(f64::NAN)))
                        .collect()
                })
                .unwrap_or_default();
            let _ = writeln!(out, "  {}", cells.join(" "));
        }
    }
    let _ = writeln!(
        out,
        "characteristic polynomial: lambda^{} x [monic factor below], descending powers",
        doc["trivial_zero_roots"]
    );
    let _ = writeln!(
        out,
        "  {:<6} {:>22} {:>22}",
        "power", "AD route", "closed form"
    );
    if let (Some(ad), Some(cf)) = (
        doc["char_poly"].as_array(),
        doc["char_poly_closed_form"].as_array(),
    ) {
        let deg = ad.len().saturating_sub(1);
        for (i, (a, c)) in ad.iter().zip(cf).enumerate() {
            let _ = writeln!(out, "  {:<6} {:>22} {:>22}", deg - i, num(a), num(c));
        }
    }
    let _ = writeln!(
        out,
        "eigenvalues of the non-trivial factor (plus {} trivial zeros):",
        doc["trivial_zero_roots"]
    );
    let _ = writeln!(
        out,
        "  {:>24} {:>24} {:>10} {:>4}",
        "re", "im", "radius", "mult"
    );
    if let Some(ev) = doc["eigenvalues"].as_array() {
        for e in ev {
            let _ = writeln!(
                out,
                "  {:>24.16e} {:>24.16e} {:>10.2e} {:>4}",
                e["re"].as_f64().unwrap_or(f64::NAN),
                e["im"].as_f64().unwrap_or(f64::NAN),
                e["radius"].as_f64().unwrap_or(f64::NAN),
                e["multiplicity"]
            );
        }
    }
    let rh = &doc["routh_hurwitz"];
    let _ = writeln!(
        out,
        "stability: {} (Routh-Hurwitz: {} right, {} on the axis, {} left; Lienard-Chipart {})",
        doc["stability"].as_str().unwrap_or("?"),
        rh["rhp"],
        rh["imag_axis"],
        rh["lhp"],
        rh["lienard_chipart"]
    );
    if let Some(h) = rh["hurwitz"].as_array() {
        let cells: Vec<String> = h
            .iter()
            .map(|v| format!("{:.4e}", v.as_f64().unwrap_or(f64::NAN)))
            .collect();
        let _ = writeln!(out, "Hurwitz determinants: {}", cells.join(" "));
    }
    out
}
