//! `sailstab map`: a stability map over two parameters.
//!
//! At every grid point: the spectral abscissa max Re λ of the non-trivial
//! factor, the number of roots whose guaranteed disc lies entirely right of
//! the imaginary axis (`unstable_roots`) and of those whose disc meets it
//! (`axis_roots`), and the printed boundaries φ_min and k_min of the model at
//! that point for comparison (MM: Eq. `eq:kphi_min`; simple: Appendix A's
//! printed φ_min; none for MA). Rows run in parallel (rayon).
//!
//! CSV: header `{x},{y},spectral_abscissa,unstable_roots,axis_roots,
//! phi_min_printed,k_min_printed` (empty where the model has no such
//! formula), x fastest. JSON: `{"model", "x", "y", "x_values", "y_values",
//! "spectral_abscissa", "unstable_roots", "axis_roots", "phi_min_printed",
//! "k_min_printed"}`, each grid a list of rows (one per y value).

use crate::args::{MapArgs, TableFormat};
use crate::error::CliError;
use crate::output::emit;
use crate::sail::{spec, AnySail, SailSpec};
use crate::sweep::spaced;
use rayon::prelude::*;
use sailstab_model::{mm, simple};
use sailstab_poly::poly::Poly;
use serde_json::json;

/// One grid point's results.
#[derive(Debug, Clone, Copy)]
struct Cell {
    abscissa: f64,
    unstable: usize,
    axis: usize,
    phi_min: Option<f64>,
    k_min: Option<f64>,
}

/// The printed boundaries at the resolved sail.
fn printed_boundaries(sail: &AnySail) -> (Option<f64>, Option<f64>) {
    match sail {
        AnySail::Mm(s) => {
            let p = s.0;
            (
                Some(mm::phi_min(p.delta0, p.epsilon)),
                Some(mm::k_min(p.delta0, p.epsilon, p.phi)),
            )
        }
        AnySail::Simple(s) => (Some(simple::phi_min_printed(s.0.delta0)), None),
        AnySail::Ma(_) => (None, None),
    }
}

fn cell(base: &SailSpec, a: &MapArgs, x: f64, y: f64) -> Result<Cell, CliError> {
    let at = |e: CliError| {
        CliError::Usage(format!(
            "at {} = {x}, {} = {y}: {}",
            a.x.name(),
            a.y.name(),
            e.message()
        ))
    };
    let sail = base
        .with(a.x, x)
        .and_then(|s| s.with(a.y, y))
        .and_then(|s| s.resolve())
        .map_err(at)?;
    let poly = Poly::new(&sail.char_poly()?).map_err(|e| CliError::Numerical(e.to_string()))?;
    let roots = poly.roots().map_err(|e| {
        CliError::Numerical(format!(
            "at {} = {x}, {} = {y}: {e}",
            a.x.name(),
            a.y.name()
        ))
    })?;
    let (mut unstable, mut axis) = (0, 0);
    for r in &roots.roots {
        if r.re - r.radius > 0.0 {
            unstable += r.multiplicity;
        } else if r.re + r.radius >= 0.0 {
            axis += r.multiplicity;
        }
    }
    let (phi_min, k_min) = printed_boundaries(&sail);
    Ok(Cell {
        abscissa: roots.spectral_abscissa().0,
        unstable,
        axis,
        phi_min,
        k_min,
    })
}

fn csv(a: &MapArgs, xs: &[f64], ys: &[f64], grid: &[Vec<Cell>]) -> Vec<String> {
    let header = format!(
        "{},{},spectral_abscissa,unstable_roots,axis_roots,phi_min_printed,k_min_printed\n",
        a.x.name(),
        a.y.name()
    );
    let rows: Vec<String> = grid
        .par_iter()
        .zip(ys)
        .map(|(row, y)| {
            let mut buf = zmij::Buffer::new();
            let mut s = String::with_capacity(row.len() * 96);
            let opt = |v: Option<f64>, buf: &mut zmij::Buffer| {
                v.map_or(String::new(), |x| buf.format(x).to_string())
            };
            for (c, x) in row.iter().zip(xs) {
                s.push_str(buf.format(*x));
                s.push(',');
                s.push_str(buf.format(*y));
                s.push(',');
                s.push_str(buf.format(c.abscissa));
                s.push_str(&format!(",{},{},", c.unstable, c.axis));
                s.push_str(&opt(c.phi_min, &mut buf));
                s.push(',');
                s.push_str(&opt(c.k_min, &mut buf));
                s.push('\n');
            }
            s
        })
        .collect();
    std::iter::once(header).chain(rows).collect()
}

fn json_doc(a: &MapArgs, model: &str, xs: &[f64], ys: &[f64], grid: &[Vec<Cell>]) -> String {
    let field = |f: &dyn Fn(&Cell) -> serde_json::Value| -> Vec<Vec<serde_json::Value>> {
        grid.iter().map(|row| row.iter().map(f).collect()).collect()
    };
    let doc = json!({
        "model": model, "x": a.x.name(), "y": a.y.name(), "x_values": xs, "y_values": ys,
        "spectral_abscissa": field(&|c| json!(c.abscissa)),
        "unstable_roots": field(&|c| json!(c.unstable)),
        "axis_roots": field(&|c| json!(c.axis)),
        "phi_min_printed": field(&|c| json!(c.phi_min)),
        "k_min_printed": field(&|c| json!(c.k_min)),
    });
    format!("{doc}\n")
}

/// Runs `sailstab map`.
pub fn run(a: &MapArgs) -> Result<String, CliError> {
    if a.x == a.y {
        return Err(CliError::Usage(format!(
            "--x and --y are both {}: a map needs two parameters",
            a.x.name()
        )));
    }
    let xs = spaced("x-", a.x_from, a.x_to, a.x_points, a.x_log)?;
    let ys = spaced("y-", a.y_from, a.y_to, a.y_points, a.y_log)?;
    let base = spec(&a.sail)?;
    let model = base.resolve()?.name();
    // Both parameters must exist for the model (checked once, up front).
    base.with(a.x, xs[0])?.with(a.y, ys[0])?;
    let bar = crate::output::progress(xs.len() * ys.len());
    let grid: Vec<Vec<Cell>> = ys
        .par_iter()
        .map(|&y| {
            let row = xs.iter().map(|&x| cell(&base, a, x, y)).collect();
            if let Some(b) = &bar {
                b.inc(xs.len() as u64);
            }
            row
        })
        .collect::<Result<_, _>>()?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let format = a.out.format();
    let text = match format {
        TableFormat::Csv => csv(a, &xs, &ys, &grid),
        TableFormat::Json => vec![json_doc(a, model, &xs, &ys, &grid)],
    };
    emit(a.out.output.as_deref(), &text)?;
    Ok(String::new())
}
