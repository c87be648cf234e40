//! `sailstab map`: a stability map over two parameters.
//!
//! At every grid point: the spectral abscissa max Re λ of the non-trivial
//! factor, the number of roots whose guaranteed disc lies entirely right of
//! the imaginary axis (`unstable_roots`) and of those whose disc meets it
//! (`axis_roots`), and the printed boundaries φ_min and k_min of the model
//! at that point for comparison (MM: Eq. `eq:kphi_min`; simple: Appendix
//! A's printed φ_min; none for MA), with the first-principles minima φ_min
//! and k_min there (a ratio axis' scale). Rows run in parallel (rayon).
//!
//! The discs are those of every polynomial within the coefficients'
//! rigorous error bounds ([`AnySail::char_poly_errors_with`]): first the
//! quick bounds (balls of f64 midpoints, Weierstrass–Gerschgorin radii
//! widened for them), and only where a disc then meets the axis the tight
//! ones `eig` uses (double-double balls and Rouché radii); both are
//! guaranteed, so a count is never taken from an unbounded disc. Where the
//! equilibrium cannot be enclosed every root counts on the axis.
//!
//! CSV: header `{x},{y},spectral_abscissa,unstable_roots,axis_roots,
//! phi_min_printed,k_min_printed,phi_min,k_min,status` (empty where the
//! model has no such formula; `status` empty where the point was computed,
//! else why not, its abscissa NaN and its counts empty), x fastest, read
//! back by [`MapDocument::read_csv`].
//! JSON: `{"model", "params", "x", "y", "x_values", "y_values",
//! "x_spacing", "y_spacing", "spectral_abscissa", "unstable_roots",
//! "axis_roots", "phi_min_printed", "k_min_printed", "phi_min", "k_min",
//! "failed": [{"x_index", "y_index", "reason"}]}`, each grid a list of rows
//! (one per y value; a failed cell's abscissa and counts null), read back by
//! [`MapDocument`]'s `Deserialize`.

use crate::axis::{Axis, AxisRequest, Spacing};
use crate::document::{csv_error, csv_reader, csv_writer, Document, Format};
use crate::error::{field_is, usage, AppError};
use crate::sail::SailRequest;
use crate::work::{too_many, Work, MAX_POINTS};
use rayon::prelude::*;
use sailstab_model::error::ModelError;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::{find_roots_from, RootParams, Roots};
use sailstab_sails::any::{AnySail, Bounds, CharPolyRoute, ParamValues, SailSpec};
use serde::ser::{Serialize, SerializeStruct, Serializer};
use serde::{Deserialize, Deserializer};
use std::collections::BTreeMap;
use std::fmt;
use std::io::Write;

/// `sailstab map`: a stability map over two parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct MapRequest {
    pub sail: SailRequest,
    pub x: Axis,
    pub y: Axis,
    /// Whether the roots are counted against the axis within the
    /// coefficients' bounds (the map's `unstable_roots`, `axis_roots`);
    /// `false` for a figure, which draws the abscissa only.
    pub counted: bool,
}

impl MapRequest {
    /// The default number of points along each axis.
    pub const POINTS: usize = 101;

    /// The request, checked: both axes against the sail, and two different
    /// parameters.
    pub fn new(sail: SailRequest, x: &AxisRequest, y: &AxisRequest) -> Result<Self, AppError> {
        let cells = x.points as u128 * y.points as u128;
        if cells > MAX_POINTS as u128 {
            return Err(too_many(
                &format!(
                    "{} × {}",
                    field_is("x_points", x.points),
                    field_is("y_points", y.points)
                ),
                cells,
                MAX_POINTS,
                100,
            ));
        }
        let base = sail.spec();
        let (xa, ya) = (x.resolve("x", &sail)?, y.resolve("y", &sail)?);
        let same = xa.name == ya.name
            || base.param(&xa.name).and_then(|p| p.ratio_of.as_deref()) == Some(&ya.name)
            || base.param(&ya.name).and_then(|p| p.ratio_of.as_deref()) == Some(&xa.name);
        if same {
            return Err(usage(format!(
                "{} and {} set the same parameter: a map needs two",
                field_is("x", &xa.name),
                field_is("y", &ya.name)
            )));
        }
        Ok(MapRequest {
            sail,
            x: xa,
            y: ya,
            counted: true,
        })
    }
}

/// One grid point's results.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    pub abscissa: f64,
    /// The root counts, where they were asked for and the point computed.
    pub unstable: Option<usize>,
    pub axis: Option<usize>,
    /// The printed boundaries there.
    pub phi_min: Option<f64>,
    pub k_min: Option<f64>,
    /// The first-principles minima there, against which φ/φ_min and
    /// k/k_min are resolved.
    pub resolved_phi_min: Option<f64>,
    pub resolved_k_min: Option<f64>,
}

/// The cell at (x, y): Err(bad input: a value outside its parameter's
/// range), Ok(Err(why this point failed: no sail there, no equilibrium, a
/// numerical failure)), or the cell.
fn cell(
    base: &SailSpec,
    x: (&str, f64),
    y: (&str, f64),
    counted: bool,
) -> Result<Result<Cell, AppError>, AppError> {
    let at = format!("at {} = {}, {} = {}", x.0, x.1, y.0, y.1);
    let sail = match base
        .with(x.0, x.1)
        .and_then(|s| s.with(y.0, y.1))
        .and_then(|s| s.resolve())
    {
        Ok(s) => s,
        Err(e) if crate::sweep::is_point_failure(&e) => return Ok(Err(AppError::from(e).at(&at))),
        Err(e) => return Err(AppError::from(e).at(&at)),
    };
    Ok(analysed(&sail, &at, counted))
}

/// The spectral abscissa at (x, y), where the point can be computed (the
/// figure's refinement of the stability boundary; no root counts).
pub fn abscissa_at(base: &SailSpec, x: (&str, f64), y: (&str, f64)) -> Option<f64> {
    let sail = base
        .with(x.0, x.1)
        .ok()?
        .with(y.0, y.1)
        .ok()?
        .resolve()
        .ok()?;
    let c = sail.char_poly(CharPolyRoute::Default).ok()?;
    let p = Poly::new(&c).ok()?;
    let mut roots = p.roots().ok()?;
    crate::analysis::on_the_axis(&p, roots.roots.iter_mut().map(|r| &mut r.re));
    Some(roots.spectral_abscissa().0)
}

/// The cell of `sail` (at `at`, for messages): the abscissa of the rounded
/// polynomial's roots, the counts from the discs of the polynomial within
/// the coefficients' error bounds ([`AnySail::char_poly_errors`]; every
/// disc unbounded, so counted on the axis, where they cannot be bounded).
fn analysed(sail: &AnySail, at: &str, counted: bool) -> Result<Cell, AppError> {
    let c = sail
        .char_poly(CharPolyRoute::Default)
        .map_err(|e| AppError::from(e).at(at))?;
    // Quick bounds and the double residuals' radii first; the tight ones
    // only where a disc then meets the axis (all guaranteed). The abscissa
    // is the first analysis'.
    let fail = |e: AppError| e.at(at);
    let find = |p: &Poly, start: Option<&[num_complex::Complex64]>, tight_radii| {
        let params = RootParams::default().with_tight_radii(tight_radii);
        find_roots_from(p, start, &params).map_err(|e| fail(e.into()))
    };
    let (mut roots, counts) = if counted {
        let quick = bounded(sail, &c, Bounds::Quick).map_err(fail)?;
        let roots = find(&quick, None, false)?;
        let mut counts = disc_counts(&quick, &roots);
        if counts.1 > 0 && quick.errors().is_some() {
            let tight = bounded(sail, &c, Bounds::Tight).map_err(fail)?;
            counts = disc_counts(&tight, &find(&tight, Some(&starts(&roots)), true)?);
        }
        (roots, Some(counts))
    } else {
        (
            find(&Poly::new(&c).map_err(|e| fail(e.into()))?, None, true)?,
            None,
        )
    };
    if let Ok(p) = Poly::new(&c) {
        crate::analysis::on_the_axis(&p, roots.roots.iter_mut().map(|r| &mut r.re));
    }
    let printed = sail.printed_boundaries();
    let v = sail.values();
    Ok(Cell {
        abscissa: roots.spectral_abscissa().0,
        unstable: counts.map(|c| c.0),
        axis: counts.map(|c| c.1),
        phi_min: printed.phi_min,
        k_min: printed.k_min,
        resolved_phi_min: v.get("phi_min"),
        resolved_k_min: v.get("k_min"),
    })
}

/// `c` as the polynomial within the coefficient bounds `bounds` asks for,
/// or as the rounded polynomial where they cannot be had (the equilibrium
/// not enclosed).
fn bounded(sail: &AnySail, c: &[f64], bounds: Bounds) -> Result<Poly, AppError> {
    Ok(match sail.char_poly_errors_with(c, bounds) {
        Ok(errors) => Poly::with_errors(c, &errors)?,
        Err(ModelError::NotEnclosed(_)) => Poly::new(c)?,
        Err(e) => return Err(e.into()),
    })
}

/// The multiplicities of `p`'s discs entirely right of the imaginary axis
/// and of those that meet it; every root on the axis where `p` has no
/// error bounds.
fn disc_counts(p: &Poly, roots: &Roots) -> (usize, usize) {
    if p.errors().is_none() {
        return (0, p.degree());
    }
    let (mut unstable, mut axis) = (0, 0);
    for r in &roots.roots {
        if r.re - r.radius > 0.0 {
            unstable += r.multiplicity;
        } else if r.re + r.radius >= 0.0 {
            axis += r.multiplicity;
        }
    }
    (unstable, axis)
}

/// Aberth's starts from `roots`: each value as often as its multiplicity,
/// exact zeros left out (they are split off first).
fn starts(roots: &Roots) -> Vec<num_complex::Complex64> {
    roots
        .roots
        .iter()
        .flat_map(|r| std::iter::repeat_n(r.value(), r.multiplicity))
        .filter(|z| *z != num_complex::Complex64::new(0.0, 0.0))
        .collect()
}

/// A grid point that could not be computed, and why.
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
pub struct MapFailure {
    pub x_index: usize,
    pub y_index: usize,
    pub reason: String,
}

impl Cell {
    /// A point that could not be computed: abscissa NaN, no roots counted.
    pub fn failed() -> Cell {
        Cell {
            abscissa: f64::NAN,
            unstable: None,
            axis: None,
            phi_min: None,
            k_min: None,
            resolved_phi_min: None,
            resolved_k_min: None,
        }
    }
}

/// The document of `sailstab map`.
#[derive(Debug, Clone, PartialEq)]
pub struct MapDocument {
    pub model: String,
    /// The base point's resolved parameters.
    pub params: ParamValues,
    /// The parameters' symbols, by name (figures label them so).
    pub symbols: BTreeMap<String, String>,
    pub x: Axis,
    pub y: Axis,
    /// One row per y value.
    pub grid: Vec<Vec<Cell>>,
    /// The points that could not be computed ([`Cell::failed`] in the
    /// grid), y then x.
    pub failed: Vec<MapFailure>,
}

impl MapDocument {
    /// Why the point (x index i, y index j) failed, if it did.
    pub fn failure(&self, i: usize, j: usize) -> Option<&str> {
        self.failed
            .binary_search_by_key(&(j, i), |f| (f.y_index, f.x_index))
            .ok()
            .map(|k| self.failed[k].reason.as_str())
    }

    /// One line on the points that failed, for stderr: how many, the
    /// first and why; `None` when every point was computed.
    pub fn failure_summary(&self) -> Option<String> {
        let first = self.failed.first()?;
        Some(format!(
            "{} of {} points could not be computed (their cells are blank, their rows say \
             why); the first {}",
            self.failed.len(),
            self.x.values.len() * self.y.values.len(),
            first.reason
        ))
    }

    fn column<T: Serialize>(&self, f: impl Fn(&Cell) -> T) -> Vec<Vec<T>> {
        self.grid
            .iter()
            .map(|row| row.iter().map(&f).collect())
            .collect()
    }
}

/// One row of the CSV form.
#[derive(Deserialize)]
struct CsvRow {
    x: f64,
    y: f64,
    spectral_abscissa: f64,
    unstable_roots: Option<usize>,
    axis_roots: Option<usize>,
    phi_min_printed: Option<f64>,
    k_min_printed: Option<f64>,
    #[serde(default)]
    phi_min: Option<f64>,
    #[serde(default)]
    k_min: Option<f64>,
    #[serde(default)]
    status: Option<String>,
}

impl MapDocument {
    /// The CSV form read back: the grid, x fastest; the axes' spacing as
    /// given (the CSV form does not hold it), the parameters unknown.
    pub fn read_csv(text: &str, x_spacing: Spacing, y_spacing: Spacing) -> Result<Self, String> {
        let (mut rdr, header) = csv_reader(text)?;
        if header.len() < 7 || header[2] != "spectral_abscissa" {
            return Err("not a map CSV output (X,Y,spectral_abscissa,…)".into());
        }
        let (xn, yn) = (header[0].clone(), header[1].clone());
        let mut named = header.clone();
        (named[0], named[1]) = ("x".into(), "y".into());
        let named = csv::StringRecord::from(named);
        let rows = rdr
            .records()
            .enumerate()
            .map(|(k, r)| {
                r.and_then(|r| r.deserialize::<CsvRow>(Some(&named)))
                    .map_err(|e| format!("line {}: {e}", k + 2))
            })
            .collect::<Result<Vec<CsvRow>, String>>()?;
        let mut xs: Vec<f64> = Vec::new();
        for r in &rows {
            if r.y == rows[0].y {
                xs.push(r.x);
            }
        }
        let nx = xs.len().max(1);
        if !rows.len().is_multiple_of(nx) {
            return Err(format!(
                "{} rows are not a grid of {nx} columns",
                rows.len()
            ));
        }
        let ys: Vec<f64> = rows.iter().step_by(nx).map(|r| r.y).collect();
        let failed: Vec<MapFailure> = rows
            .iter()
            .enumerate()
            .filter_map(|(k, r)| {
                let reason = r.status.as_ref().filter(|s| !s.is_empty())?;
                Some(MapFailure {
                    x_index: k % nx,
                    y_index: k / nx,
                    reason: reason.clone(),
                })
            })
            .collect();
        let grid: Vec<Vec<Cell>> = rows
            .chunks(nx)
            .enumerate()
            .map(|(j, row)| {
                row.iter()
                    .enumerate()
                    .map(|(i, r)| {
                        if r.x != xs[i] || r.y != ys[j] {
                            return Err(format!(
                                "the row at x = {}, y = {} breaks the {nx} × {} grid",
                                r.x,
                                r.y,
                                ys.len()
                            ));
                        }
                        Ok(Cell {
                            abscissa: r.spectral_abscissa,
                            unstable: r.unstable_roots,
                            axis: r.axis_roots,
                            phi_min: r.phi_min_printed,
                            k_min: r.k_min_printed,
                            resolved_phi_min: r.phi_min,
                            resolved_k_min: r.k_min,
                        })
                    })
                    .collect()
            })
            .collect::<Result<_, String>>()?;
        Ok(MapDocument {
            model: String::new(),
            params: no_params(),
            symbols: BTreeMap::new(),
            x: Axis {
                name: xn,
                values: xs,
                spacing: x_spacing,
            },
            y: Axis {
                name: yn,
                values: ys,
                spacing: y_spacing,
            },
            grid,
            failed,
        })
    }
}

/// One grid per quantity, as the JSON form holds them.
impl Serialize for MapDocument {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut doc = s.serialize_struct("MapDocument", 17)?;
        doc.serialize_field("axis_roots", &self.column(|c| c.axis))?;
        doc.serialize_field("failed", &self.failed)?;
        doc.serialize_field("k_min", &self.column(|c| c.resolved_k_min))?;
        doc.serialize_field("k_min_printed", &self.column(|c| c.k_min))?;
        doc.serialize_field("model", &self.model)?;
        doc.serialize_field("params", &self.params)?;
        doc.serialize_field("phi_min", &self.column(|c| c.resolved_phi_min))?;
        doc.serialize_field("phi_min_printed", &self.column(|c| c.phi_min))?;
        doc.serialize_field("spectral_abscissa", &self.column(|c| c.abscissa))?;
        doc.serialize_field("symbols", &self.symbols)?;
        doc.serialize_field("unstable_roots", &self.column(|c| c.unstable))?;
        doc.serialize_field("x", &self.x.name)?;
        doc.serialize_field("x_spacing", &self.x.spacing)?;
        doc.serialize_field("x_values", &self.x.values)?;
        doc.serialize_field("y", &self.y.name)?;
        doc.serialize_field("y_spacing", &self.y.spacing)?;
        doc.serialize_field("y_values", &self.y.values)?;
        doc.end()
    }
}

/// The JSON form as it is read.
#[derive(Deserialize)]
struct MapJson {
    /// A failed cell's is null.
    axis_roots: Vec<Vec<Option<usize>>>,
    #[serde(default)]
    failed: Vec<MapFailure>,
    #[serde(default)]
    k_min: Option<Vec<Vec<Option<f64>>>>,
    k_min_printed: Vec<Vec<Option<f64>>>,
    model: String,
    #[serde(default = "no_params")]
    params: ParamValues,
    #[serde(default)]
    phi_min: Option<Vec<Vec<Option<f64>>>>,
    phi_min_printed: Vec<Vec<Option<f64>>>,
    /// A failed cell's is null.
    spectral_abscissa: Vec<Vec<Option<f64>>>,
    #[serde(default)]
    symbols: BTreeMap<String, String>,
    /// A failed cell's is null.
    unstable_roots: Vec<Vec<Option<usize>>>,
    x: String,
    #[serde(default)]
    x_spacing: Spacing,
    x_values: Vec<f64>,
    y: String,
    #[serde(default)]
    y_spacing: Spacing,
    y_values: Vec<f64>,
}

fn no_params() -> ParamValues {
    ParamValues(Default::default())
}

impl<'de> Deserialize<'de> for MapDocument {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let j = MapJson::deserialize(d)?;
        let (nx, ny) = (j.x_values.len(), j.y_values.len());
        let shaped = |rows: usize, cols: &[usize]| rows == ny && cols.iter().all(|&c| c == nx);
        let lens_u = |g: &[Vec<Option<usize>>]| g.iter().map(Vec::len).collect::<Vec<_>>();
        let lens_o = |g: &[Vec<Option<f64>>]| g.iter().map(Vec::len).collect::<Vec<_>>();
        let ok = shaped(j.spectral_abscissa.len(), &lens_o(&j.spectral_abscissa))
            && shaped(j.axis_roots.len(), &lens_u(&j.axis_roots))
            && shaped(j.unstable_roots.len(), &lens_u(&j.unstable_roots))
            && shaped(j.phi_min_printed.len(), &lens_o(&j.phi_min_printed))
            && shaped(j.k_min_printed.len(), &lens_o(&j.k_min_printed))
            && [&j.phi_min, &j.k_min]
                .iter()
                .all(|g| g.as_ref().is_none_or(|g| shaped(g.len(), &lens_o(g))));
        if !ok {
            return Err(D::Error::custom(format!(
                "the grids are not {ny} rows of {nx} values"
            )));
        }
        let grid = (0..ny)
            .map(|r| {
                (0..nx)
                    .map(|c| Cell {
                        abscissa: j.spectral_abscissa[r][c].unwrap_or(f64::NAN),
                        unstable: j.unstable_roots[r][c],
                        axis: j.axis_roots[r][c],
                        phi_min: j.phi_min_printed[r][c],
                        k_min: j.k_min_printed[r][c],
                        resolved_phi_min: j.phi_min.as_ref().and_then(|g| g[r][c]),
                        resolved_k_min: j.k_min.as_ref().and_then(|g| g[r][c]),
                    })
                    .collect()
            })
            .collect();
        Ok(MapDocument {
            model: j.model,
            params: j.params,
            symbols: j.symbols,
            x: Axis {
                name: j.x,
                values: j.x_values,
                spacing: j.x_spacing,
            },
            y: Axis {
                name: j.y,
                values: j.y_values,
                spacing: j.y_spacing,
            },
            grid,
            failed: j.failed,
        })
    }
}

/// Aligned columns, as the CSV rows.
impl fmt::Display for MapDocument {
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
        let count = |v: Option<usize>| v.map_or_else(|| "-".to_string(), |v| v.to_string());
        for (row, y) in self.grid.iter().zip(&self.y.values) {
            for (c, x) in row.iter().zip(&self.x.values) {
                writeln!(
                    f,
                    "{x:>14.6e} {y:>14.6e} {:>14.6e} {:>8} {:>6} {:>14} {:>14}",
                    c.abscissa,
                    count(c.unstable),
                    count(c.axis),
                    opt(c.phi_min),
                    opt(c.k_min)
                )?;
            }
        }
        Ok(())
    }
}

impl MapDocument {
    /// The CSV form as the `csv` writer writes it, one record per cell
    /// (rows of y, x fastest): the reference the fast `write_csv` (rows
    /// formatted in parallel) is held to, byte for byte.
    pub fn write_csv_reference(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let mut out = csv_writer(w);
        out.write_record([
            self.x.name.as_str(),
            self.y.name.as_str(),
            "spectral_abscissa",
            "unstable_roots",
            "axis_roots",
            "phi_min_printed",
            "k_min_printed",
            "phi_min",
            "k_min",
            "status",
        ])
        .map_err(csv_error)?;
        let mut buf = zmij::Buffer::new();
        let num = |v: f64, buf: &mut zmij::Buffer| buf.format(v).to_string();
        let opt = |v: Option<f64>, buf: &mut zmij::Buffer| v.map_or(String::new(), |v| num(v, buf));
        let count = |v: Option<usize>| v.map_or(String::new(), |v| v.to_string());
        for (j, (row, y)) in self.grid.iter().zip(&self.y.values).enumerate() {
            for (i, (c, x)) in row.iter().zip(&self.x.values).enumerate() {
                out.write_record([
                    num(*x, &mut buf),
                    num(*y, &mut buf),
                    num(c.abscissa, &mut buf),
                    count(c.unstable),
                    count(c.axis),
                    opt(c.phi_min, &mut buf),
                    opt(c.k_min, &mut buf),
                    opt(c.resolved_phi_min, &mut buf),
                    opt(c.resolved_k_min, &mut buf),
                    self.failure(i, j).unwrap_or("").to_string(),
                ])
                .map_err(csv_error)?;
            }
        }
        out.flush()
    }
}

impl Document for MapDocument {
    const FORMATS: &'static [Format] = &[Format::Csv, Format::Json, Format::Text];

    fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        writeln!(
            w,
            "{},{},spectral_abscissa,unstable_roots,axis_roots,phi_min_printed,k_min_printed,phi_min,k_min,status",
            self.x.name, self.y.name
        )?;
        let rows: Vec<String> = self
            .grid
            .par_iter()
            .zip(&self.y.values)
            .enumerate()
            .map(|(j, (row, y))| {
                let mut buf = zmij::Buffer::new();
                let mut s = String::with_capacity(row.len() * 96);
                let opt = |v: Option<f64>, buf: &mut zmij::Buffer| {
                    v.map_or(String::new(), |x| buf.format(x).to_string())
                };
                for (i, (c, x)) in row.iter().zip(&self.x.values).enumerate() {
                    s.push_str(buf.format(*x));
                    s.push(',');
                    s.push_str(buf.format(*y));
                    s.push(',');
                    s.push_str(buf.format(c.abscissa));
                    let count = |v: Option<usize>| v.map_or(String::new(), |v| v.to_string());
                    s.push_str(&format!(",{},{},", count(c.unstable), count(c.axis)));
                    s.push_str(&opt(c.phi_min, &mut buf));
                    s.push(',');
                    s.push_str(&opt(c.k_min, &mut buf));
                    s.push(',');
                    s.push_str(&opt(c.resolved_phi_min, &mut buf));
                    s.push(',');
                    s.push_str(&opt(c.resolved_k_min, &mut buf));
                    s.push(',');
                    if let Some(f) = self.failure(i, j) {
                        if f.contains([',', '"', '\n', '\r']) {
                            s.push('"');
                            s.push_str(&f.replace('"', "\"\""));
                            s.push('"');
                        } else {
                            s.push_str(f);
                        }
                    }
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

/// The map the request asks for.
pub fn map(r: &MapRequest, work: &Work) -> Result<MapDocument, AppError> {
    let base = r.sail.spec();
    let sail = r.sail.sail()?;
    let (x, y) = (&r.x, &r.y);
    let steps = work.steps(x.values.len() * y.values.len(), "points");
    // A point that cannot be computed is a failure in its cell; the map
    // goes on (an interrupt stops it).
    let rows: Vec<(Vec<Cell>, Vec<MapFailure>)> = y
        .values
        .par_iter()
        .enumerate()
        .map(|(j, &yv)| {
            let mut failed = Vec::new();
            let mut row = Vec::with_capacity(x.values.len());
            for (i, &xv) in x.values.iter().enumerate() {
                work.check()?;
                row.push(match cell(base, (&x.name, xv), (&y.name, yv), r.counted)? {
                    Ok(c) => c,
                    Err(e) => {
                        failed.push(MapFailure {
                            x_index: i,
                            y_index: j,
                            reason: e.message(),
                        });
                        Cell::failed()
                    }
                });
            }
            steps.advance(x.values.len());
            Ok((row, failed))
        })
        .collect::<Result<_, AppError>>()?;
    let (grid, failed): (Vec<Vec<Cell>>, Vec<Vec<MapFailure>>) = rows.into_iter().unzip();
    let failed: Vec<MapFailure> = failed.into_iter().flatten().collect();
    if failed.len() == x.values.len() * y.values.len() {
        let first = failed.first().map_or(String::new(), |f| f.reason.clone());
        return Err(AppError::Numerical(format!(
            "no point of the map could be computed: the first {first}"
        )));
    }
    Ok(MapDocument {
        model: sail.name().to_string(),
        params: sail.values(),
        symbols: crate::units::symbols(&sail),
        x: x.clone(),
        y: y.clone(),
        grid,
        failed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::axis::{AxisRequest, Spacing};
    use crate::document::Document;

    /// The fast writer is the `csv` writer, byte for byte, on a map with
    /// cells that cannot be computed (the pendulum design at ℓ = 0).
    #[test]
    fn the_fast_csv_is_the_csv_writers() {
        let design = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../data/designs/pendulum.toml");
        let sail = SailRequest::new(None, None, Some(&design), vec![]).unwrap();
        let axis = |name: &str, from: f64, to: f64| AxisRequest {
            name: name.into(),
            from,
            to,
            points: 21,
            spacing: Spacing::Linear,
        };
        let r = MapRequest::new(sail, &axis("ell", -1.0, 1.0), &axis("phi", 0.5, 1.5)).unwrap();
        let doc = map(&r, &Work::quiet()).unwrap();
        let (mut fast, mut reference) = (Vec::new(), Vec::new());
        doc.write_csv(&mut fast).unwrap();
        doc.write_csv_reference(&mut reference).unwrap();
        assert_eq!(
            String::from_utf8(fast).unwrap(),
            String::from_utf8(reference).unwrap()
        );
        assert!(
            !doc.failed.is_empty(),
            "no failed cell to test the status with"
        );
    }
}
