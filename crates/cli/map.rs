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

use crate::args::MapArgs;
use crate::error::CliError;
use crate::output::{emit, Format, Report};
use crate::sail::spec;
use crate::sweep::{Axis, AxisFlags};
use rayon::prelude::*;
use sailstab_model::any::{CharPolyRoute, SailSpec};
use sailstab_poly::poly::Poly;
use serde::ser::{Serialize, SerializeStruct, Serializer};
use std::fmt;
use std::io::Write;

/// One grid point's results.
#[derive(Debug, Clone, Copy)]
pub struct Cell {
    pub abscissa: f64,
    pub unstable: usize,
    pub axis: usize,
    pub phi_min: Option<f64>,
    pub k_min: Option<f64>,
}

fn cell(base: &SailSpec, x: (&str, f64), y: (&str, f64)) -> Result<Cell, CliError> {
    let at = format!("at {} = {}, {} = {}", x.0, x.1, y.0, y.1);
    let sail = base
        .with(x.0, x.1)
        .and_then(|s| s.with(y.0, y.1))
        .and_then(|s| s.resolve())
        .map_err(|e| CliError::Usage(format!("{at}: {e}")))?;
    let poly = Poly::new(&sail.char_poly(CharPolyRoute::Default)?)?;
    let roots = poly.roots().map_err(|e| CliError::from(e).at(&at))?;
    let (mut unstable, mut axis) = (0, 0);
    for r in &roots.roots {
        if r.re - r.radius > 0.0 {
            unstable += r.multiplicity;
        } else if r.re + r.radius >= 0.0 {
            axis += r.multiplicity;
        }
    }
    let printed = sail.printed_boundaries();
    Ok(Cell {
        abscissa: roots.spectral_abscissa().0,
        unstable,
        axis,
        phi_min: printed.phi_min,
        k_min: printed.k_min,
    })
}

/// The report of `sailstab map`.
pub struct MapReport {
    pub model: &'static str,
    pub x: Axis,
    pub y: Axis,
    /// One row per y value.
    pub grid: Vec<Vec<Cell>>,
}

impl MapReport {
    fn column<T: Serialize>(&self, f: impl Fn(&Cell) -> T) -> Vec<Vec<T>> {
        self.grid
            .iter()
            .map(|row| row.iter().map(&f).collect())
            .collect()
    }
}

impl Serialize for MapReport {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut doc = s.serialize_struct("MapReport", 10)?;
        doc.serialize_field("axis_roots", &self.column(|c| c.axis))?;
        doc.serialize_field("k_min_printed", &self.column(|c| c.k_min))?;
        doc.serialize_field("model", self.model)?;
        doc.serialize_field("phi_min_printed", &self.column(|c| c.phi_min))?;
        doc.serialize_field("spectral_abscissa", &self.column(|c| c.abscissa))?;
        doc.serialize_field("unstable_roots", &self.column(|c| c.unstable))?;
        doc.serialize_field("x", &self.x.name)?;
        doc.serialize_field("x_values", &self.x.values)?;
        doc.serialize_field("y", &self.y.name)?;
        doc.serialize_field("y_values", &self.y.values)?;
        doc.end()
    }
}

/// Aligned columns, as the CSV rows.
impl fmt::Display for MapReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "stability map ({} model, non-dimensional, Appendix C scales)",
            self.model
        )?;
        writeln!(
            f,
            "{:>14} {:>14} {:>14} {:>8} {:>6} {:>14} {:>14}",
            self.x.name,
            self.y.name,
            "abscissa",
            "unstable",
            "axis",
            "phi_min_print",
            "k_min_print"
        )?;
        let opt = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.6e}"));
        for (row, y) in self.grid.iter().zip(&self.y.values) {
            for (c, x) in row.iter().zip(&self.x.values) {
                writeln!(
                    f,
                    "{x:>14.6e} {y:>14.6e} {:>14.6e} {:>8} {:>6} {:>14} {:>14}",
                    c.abscissa,
                    c.unstable,
                    c.axis,
                    opt(c.phi_min),
                    opt(c.k_min)
                )?;
            }
        }
        Ok(())
    }
}

impl Report for MapReport {
    const FORMATS: &'static [Format] = &[Format::Csv, Format::Json, Format::Text];

    fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        writeln!(
            w,
            "{},{},spectral_abscissa,unstable_roots,axis_roots,phi_min_printed,k_min_printed",
            self.x.name, self.y.name
        )?;
        let rows: Vec<String> = self
            .grid
            .par_iter()
            .zip(&self.y.values)
            .map(|(row, y)| {
                let mut buf = zmij::Buffer::new();
                let mut s = String::with_capacity(row.len() * 96);
                let opt = |v: Option<f64>, buf: &mut zmij::Buffer| {
                    v.map_or(String::new(), |x| buf.format(x).to_string())
                };
                for (c, x) in row.iter().zip(&self.x.values) {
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
        for r in rows {
            w.write_all(r.as_bytes())?;
        }
        Ok(())
    }
}

/// Runs `sailstab map`.
pub fn run(a: &MapArgs) -> Result<(), CliError> {
    let (format, sink) = a.out.prepare::<MapReport>("map")?;
    emit(&compute(&a.sail, &a.x, &a.y)?, format, sink)
}

/// The map the flags ask for.
pub fn compute(
    sail: &crate::args::SailArgs,
    xa: &crate::args::XAxis,
    ya: &crate::args::YAxis,
) -> Result<MapReport, CliError> {
    let a = (sail, xa, ya);
    let base = spec(a.0)?;
    let model = base.resolve()?.name();
    let x = AxisFlags::from(a.1).resolve(&base, a.0)?;
    let y = AxisFlags::from(a.2).resolve(&base, a.0)?;
    let same = x.name == y.name
        || base.param(&x.name).and_then(|p| p.ratio_of) == Some(&y.name)
        || base.param(&y.name).and_then(|p| p.ratio_of) == Some(&x.name);
    if same {
        return Err(CliError::Usage(format!(
            "--x {} and --y {} set the same parameter: a map needs two",
            x.name, y.name
        )));
    }
    let bar = crate::output::progress(x.values.len() * y.values.len());
    let grid: Vec<Vec<Cell>> = y
        .values
        .par_iter()
        .map(|&yv| {
            let row = x
                .values
                .iter()
                .map(|&xv| cell(&base, (&x.name, xv), (&y.name, yv)))
                .collect();
            if let Some(b) = &bar {
                b.inc(x.values.len() as u64);
            }
            row
        })
        .collect::<Result<_, _>>()?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(MapReport { model, x, y, grid })
}
