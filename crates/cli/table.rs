//! `sailstab table`: eigenvalues against one swept parameter, branches
//! tracked (`sailstab-trace`). The values are converged approximations
//! (no radii: see [`crate::sweep::sweep`]).
//!
//! CSV: header `{over},re1,im1,…,reN,imN,spectral_abscissa`, one row per
//! value. JSON: `{"over", "model", "values", "branches": [{"label",
//! "points": [[value, re, im], …]}], "spectral_abscissa": [[value, s], …],
//! "refined_steps", "unresolved_steps"}`. Labels: `lambda1` … in the paper's
//! order at the first value (largest real part first, positive imaginary part
//! first within a pair). The sweep runs in one piece per thread (one per
//! core, or `RAYON_NUM_THREADS`), stitched at the shared end points.

use crate::args::TableArgs;
use crate::error::CliError;
use crate::output::{emit, Format, Report};
use crate::sail::spec;
use crate::sweep::{sweep, AxisFlags};
use num_complex::Complex64;
use sailstab_model::any::AnySail;
use sailstab_trace::track::Tracked;
use serde::ser::{Serialize, SerializeStruct, Serializer};
use std::fmt::{self, Write as _};
use std::io::Write;

fn spectral_abscissa(t: &Tracked, i: usize) -> f64 {
    t.branches
        .iter()
        .map(|b| b[i].re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Writes the CSV table: the header, then the rows formatted in parallel
/// blocks and written in order, a batch of blocks at a time (the table is
/// never held in memory whole). The blocks' buffers are reused from batch
/// to batch.
fn write_csv(t: &Tracked, header: &str, w: &mut dyn Write) -> std::io::Result<()> {
    use rayon::prelude::*;
    w.write_all(header.as_bytes())?;
    const BLOCK: usize = 4096;
    let n = t.values.len();
    const BATCH: usize = 16;
    let mut blocks: Vec<Vec<u8>> = vec![Vec::new(); BATCH];
    for batch in (0..n).step_by(BATCH * BLOCK) {
        let end = (batch + BATCH * BLOCK).min(n);
        blocks.par_iter_mut().enumerate().for_each(|(k, s)| {
            let a = (batch + k * BLOCK).min(end);
            format_rows(t, a, (a + BLOCK).min(end), s);
        });
        for b in &blocks {
            w.write_all(b)?;
        }
    }
    Ok(())
}

/// Appends the shortest round-trip digits (Żmij, the `zmij` crate) of `x`; returns their range.
fn push_num(s: &mut Vec<u8>, buf: &mut zmij::Buffer, x: f64) -> std::ops::Range<usize> {
    let a = s.len();
    s.extend_from_slice(buf.format(x).as_bytes());
    a..s.len()
}

/// Rows `a..b` of the CSV table. A branch that is the exact conjugate of
/// the one before reuses its digits (the imaginary part with the sign
/// flipped), and the spectral abscissa reuses the largest real part's:
/// formatting dominated large tables. The rows replace the contents of `s`.
fn format_rows(t: &Tracked, a: usize, b: usize, s: &mut Vec<u8>) {
    let nb = t.branches.len();
    let mut buf = zmij::Buffer::new();
    s.clear();
    s.reserve((b - a) * (2 * nb + 2) * 24);
    for i in a..b {
        push_num(s, &mut buf, t.values[i]);
        let mut prev: Option<(Complex64, std::ops::Range<usize>, std::ops::Range<usize>)> = None;
        let mut top: Option<(f64, std::ops::Range<usize>)> = None;
        for br in &t.branches {
            let z = br[i];
            s.push(b',');
            let (re, im_digits) = match &prev {
                Some((p, re, im)) if p.re == z.re && p.im == -z.im && z.im != 0.0 => {
                    let (re, im) = (re.clone(), im.clone());
                    let r = s.len()..s.len() + re.len();
                    s.extend_from_within(re);
                    s.push(b',');
                    if z.im < 0.0 {
                        s.push(b'-');
                    }
                    let d = s.len()..s.len() + im.len();
                    s.extend_from_within(im);
                    (r, d)
                }
                _ => {
                    let r = push_num(s, &mut buf, z.re);
                    s.push(b',');
                    if z.im.is_sign_negative() {
                        s.push(b'-');
                    }
                    (r, push_num(s, &mut buf, z.im.abs()))
                }
            };
            if top.as_ref().is_none_or(|(v, _)| z.re > *v) {
                top = Some((z.re, re.clone()));
            }
            prev = Some((z, re, im_digits));
        }
        s.push(b',');
        match top {
            Some((_, r)) => s.extend_from_within(r),
            None => {
                push_num(s, &mut buf, spectral_abscissa(t, i));
            }
        }
        s.push(b'\n');
    }
}

/// The report of `sailstab table`: the tracked branches along the axis.
pub struct TableReport {
    pub over: String,
    pub model: &'static str,
    pub tracked: Tracked,
    /// With `--dimensional`: the values are in SI units.
    pub units: Option<Units>,
}

/// The SI units of a `--dimensional` table.
#[derive(serde::Serialize)]
pub struct Units {
    /// Real parts in 1/s, imaginary parts in rad/s.
    pub lambda: &'static str,
    /// The time unit t_s, s, that divides the eigenvalues.
    pub t_s: f64,
    /// The swept parameter's unit (k or Γ), none for a dimensionless one.
    pub x: Option<&'static str>,
}

impl Units {
    /// Converts `t` into SI units: eigenvalues divided by t_s, a swept k or
    /// Γ multiplied by its unit.
    fn new(sail: &AnySail, over: &str, t: &mut Tracked) -> Units {
        let s = sail.si_scales();
        let (x, factor) = match over {
            "k" => (Some(s.k_unit), s.k_s),
            "gamma" => (Some(s.gamma_unit), s.gamma_s),
            _ => (None, 1.0),
        };
        for v in &mut t.values {
            *v *= factor;
        }
        for z in t.branches.iter_mut().flatten() {
            *z /= s.t_s;
        }
        Units {
            lambda: "1/s (real parts), rad/s (imaginary parts)",
            t_s: s.t_s,
            x,
        }
    }
}

/// A unit as a header suffix: `kg/s^2` is `kg_per_s2`, `N s` is `N_s`.
fn ascii_unit(unit: &str) -> String {
    unit.replace('/', "_per_")
        .replace('^', "")
        .replace(' ', "_")
}

impl TableReport {
    /// The CSV header: `{over},re1,im1,…,spectral_abscissa`, with unit
    /// suffixes in SI (`gamma_kg_per_s`, `re1_per_s`, `im1_rad_per_s`).
    fn header(&self) -> String {
        let (x, re, im, sa) = match &self.units {
            None => (String::new(), "", "", ""),
            Some(u) => (
                u.x.map_or(String::new(), |x| format!("_{}", ascii_unit(x))),
                "_per_s",
                "_rad_per_s",
                "_per_s",
            ),
        };
        let mut h = format!("{}{x}", self.over);
        for b in 1..=self.tracked.branches.len() {
            let _ = write!(h, ",re{b}{re},im{b}{im}");
        }
        let _ = writeln!(h, ",spectral_abscissa{sa}");
        h
    }
}

/// A sequence serialised from an iterator's items, made as it is written.
struct Items<F>(F);

impl<F, I, T> Serialize for Items<F>
where
    F: Fn() -> I,
    I: Iterator<Item = T>,
    T: Serialize,
{
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq((self.0)())
    }
}

/// `{"label", "points": [[value, re, im], …]}`.
#[derive(serde::Serialize)]
struct Branch<P: Serialize> {
    label: String,
    points: P,
}

impl Serialize for TableReport {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let t = &self.tracked;
        let mut doc = s.serialize_struct("TableReport", 7)?;
        let branches = Items(|| {
            t.branches.iter().enumerate().map(|(b, z)| Branch {
                label: format!("lambda{}", b + 1),
                points: Items(move || t.values.iter().zip(z).map(|(v, z)| [*v, z.re, z.im])),
            })
        });
        doc.serialize_field("branches", &branches)?;
        doc.serialize_field("model", self.model)?;
        doc.serialize_field("over", &self.over)?;
        doc.serialize_field("refined_steps", &t.refined_steps)?;
        let sa = Items(|| (0..t.values.len()).map(|i| [t.values[i], spectral_abscissa(t, i)]));
        doc.serialize_field("spectral_abscissa", &sa)?;
        if let Some(u) = &self.units {
            doc.serialize_field("units", u)?;
        }
        doc.serialize_field("unresolved_steps", &t.unresolved_steps)?;
        doc.serialize_field("values", &t.values)?;
        doc.end()
    }
}

/// Aligned columns: the swept value, each branch's real and imaginary
/// parts, the spectral abscissa.
impl fmt::Display for TableReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = &self.tracked;
        let units = match &self.units {
            None => "non-dimensional, Appendix C scales".to_string(),
            Some(u) => format!(
                "SI: {}{}",
                u.lambda,
                u.x.map_or(String::new(), |x| format!(", {} in {x}", self.over))
            ),
        };
        writeln!(
            f,
            "eigenvalues against {} ({} model, {units})",
            self.over, self.model
        )?;
        write!(f, "{:>14}", self.over)?;
        for b in 1..=t.branches.len() {
            write!(f, " {:>23}", format!("lambda{b}"))?;
        }
        writeln!(f, " {:>11}", "abscissa")?;
        for (i, v) in t.values.iter().enumerate() {
            write!(f, "{v:>14.6e}")?;
            for br in &t.branches {
                write!(f, " {:>11.4e}{:>+11.4e}i", br[i].re + 0.0, br[i].im + 0.0)?;
            }
            writeln!(f, " {:>11.4e}", spectral_abscissa(t, i))?;
        }
        Ok(())
    }
}

impl Report for TableReport {
    const FORMATS: &'static [Format] = &[Format::Csv, Format::Json, Format::Text];

    fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write_csv(&self.tracked, &self.header(), w)
    }
}

/// Runs `sailstab table`.
pub fn run(a: &TableArgs) -> Result<(), CliError> {
    let (format, sink) = a.out.prepare::<TableReport>("table")?;
    emit(&compute(a)?, format, sink)
}

/// The table the flags ask for.
pub fn compute(a: &TableArgs) -> Result<TableReport, CliError> {
    let base = spec(&a.sail)?;
    let sail = base.resolve()?;
    let axis = AxisFlags::from(&a.x).resolve(&base, &a.sail)?;
    let mut tracked = sweep(&base, &axis)?;
    let units = a
        .dimensional
        .then(|| Units::new(&sail, &axis.name, &mut tracked));
    Ok(TableReport {
        over: axis.name,
        model: sail.name(),
        tracked,
        units,
    })
}
