//! `sailstab table`: eigenvalues against one swept parameter, branches
//! tracked (`sailstab-trace`). The values are converged approximations
//! (no radii: see [`crate::sweep::sweep`]).
//!
//! CSV: header `{over},re1,im1,…,reN,imN,spectral_abscissa,status`, one
//! row per value, `status` empty where the point was computed and the
//! reason where it could not be (its values NaN). JSON: `{"over",
//! "spacing", "model", "params", "values",
//! "branches": [{"label", "points": [[value, re, im], …]}],
//! "spectral_abscissa": [[value, s], …], "refined_steps",
//! "unresolved_steps", "failed": [{"index", "value", "reason"}]}` (and
//! `"units"` in SI; a failed point's numbers are null), read back by
//! [`TableDocument`]'s `Deserialize`. Labels: `lambda1` … in the paper's
//! order at the first value (largest real part first, positive imaginary part
//! first within a pair). The sweep runs in one piece per thread (one per
//! core, or `RAYON_NUM_THREADS`), stitched at the shared end points.

use crate::axis::{Axis, AxisRequest, Spacing};
use crate::document::{csv_error, csv_reader, csv_writer, push_num, Document, Format};
use crate::error::AppError;
use crate::sail::SailRequest;
use crate::sweep::{sweep_points, Failure};
use crate::units::{si_factor, symbols};
use crate::work::Work;
use num_complex::Complex64;
use sailstab_sails::any::{AnySail, ParamValues};
use sailstab_trace::track::Tracked;
use serde::ser::{Serialize, SerializeStruct, Serializer};
use serde::{Deserialize, Deserializer};
use std::collections::BTreeMap;
use std::fmt::{self, Write as _};
use std::io::Write;

/// `sailstab table`: the eigenvalues of a sail along one swept parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRequest {
    pub sail: SailRequest,
    pub x: Axis,
    /// In SI units instead, from Appendix C's nominal sail.
    pub dimensional: bool,
}

impl TableRequest {
    /// The request, its axis checked against the sail.
    pub fn new(sail: SailRequest, x: &AxisRequest, dimensional: bool) -> Result<Self, AppError> {
        let x = x.resolve("x", &sail)?;
        Ok(TableRequest {
            sail,
            x,
            dimensional,
        })
    }
}

/// max Re λ at point i (NaN at a point that failed).
fn spectral_abscissa(t: &Tracked, i: usize) -> f64 {
    if t.branches.first().is_some_and(|b| b[i].re.is_nan()) {
        return f64::NAN;
    }
    t.branches
        .iter()
        .map(|b| b[i].re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The reason point i failed, if it did (`failed` sorted by index).
fn failure(failed: &[Failure], i: usize) -> Option<&str> {
    failed
        .binary_search_by_key(&i, |f| f.index)
        .ok()
        .map(|k| failed[k].reason.as_str())
}

/// The CSV table as the `csv` writer writes it, one record per point:
/// the swept value, each branch's real and imaginary parts, the spectral
/// abscissa and the reason the point failed (empty where it did not), in
/// the shortest round-trip digits. The reference the fast [`write_csv`]
/// is held to, byte for byte.
pub fn write_csv_reference(
    t: &Tracked,
    failed: &[Failure],
    header: &str,
    w: &mut dyn Write,
) -> std::io::Result<()> {
    let mut out = csv_writer(w);
    out.write_record(header.trim_end().split(','))
        .map_err(csv_error)?;
    let mut buf = zmij::Buffer::new();
    let mut row = csv::ByteRecord::new();
    for i in 0..t.values.len() {
        row.clear();
        row.push_field(buf.format(t.values[i]).as_bytes());
        for b in &t.branches {
            row.push_field(buf.format(b[i].re).as_bytes());
            row.push_field(buf.format(b[i].im).as_bytes());
        }
        row.push_field(buf.format(spectral_abscissa(t, i)).as_bytes());
        row.push_field(failure(failed, i).unwrap_or("").as_bytes());
        out.write_byte_record(&row).map_err(csv_error)?;
    }
    out.flush()
}

/// A CSV field as the `csv` writer writes it: quoted (its quotes doubled)
/// where it holds a comma, a quote or a line break.
fn csv_field(s: &mut Vec<u8>, text: &str) {
    if text.contains([',', '"', '\n', '\r']) {
        s.push(b'"');
        s.extend_from_slice(text.replace('"', "\"\"").as_bytes());
        s.push(b'"');
    } else {
        s.extend_from_slice(text.as_bytes());
    }
}

/// Writes the CSV table ([`write_csv_reference`], fast): the header, then the rows formatted in parallel
/// blocks and written in order, a batch of blocks at a time (the table is
/// never held in memory whole). The blocks' buffers are reused from batch
/// to batch.
fn write_csv(
    t: &Tracked,
    failed: &[Failure],
    header: &str,
    w: &mut dyn Write,
) -> std::io::Result<()> {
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
            format_rows(t, failed, a, (a + BLOCK).min(end), s);
        });
        for b in &blocks {
            w.write_all(b)?;
        }
    }
    Ok(())
}

/// Rows `a..b` of the CSV table. A branch that is the exact conjugate of
/// the one before reuses its digits (the imaginary part with the sign
/// flipped), and the spectral abscissa reuses the largest real part's:
/// formatting dominated large tables. The rows replace the contents of `s`.
fn format_rows(t: &Tracked, failed: &[Failure], a: usize, b: usize, s: &mut Vec<u8>) {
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
        s.push(b',');
        if let Some(reason) = failure(failed, i) {
            csv_field(s, reason);
        }
        s.push(b'\n');
    }
}

/// The document of `sailstab table`: the tracked branches along the axis.
#[derive(Debug, Clone, PartialEq)]
pub struct TableDocument {
    pub over: String,
    pub spacing: Spacing,
    pub model: String,
    /// The base point's resolved parameters (the minima of a ratio axis
    /// among them).
    pub params: ParamValues,
    /// The parameters' symbols, by name (figures label them so).
    pub symbols: BTreeMap<String, String>,
    pub tracked: Tracked,
    /// The points that could not be computed (their roots NaN), by index.
    pub failed: Vec<Failure>,
    /// With `--dimensional`: the values are in SI units.
    pub units: Option<Units>,
}

impl TableDocument {
    /// max Re λ at each point (NaN at a point that failed), as the CSV and
    /// JSON forms give it.
    pub fn spectral_abscissa(&self) -> Vec<f64> {
        let t = &self.tracked;
        (0..t.values.len())
            .map(|i| spectral_abscissa(t, i))
            .collect()
    }
}

/// The SI units of a `--dimensional` table.
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
pub struct Units {
    /// Real parts in 1/s, imaginary parts in rad/s.
    pub lambda: String,
    /// The time unit t_s, s, that divides the eigenvalues.
    pub t_s: f64,
    /// The swept parameter's unit (k or Γ), none for a dimensionless one.
    pub x: Option<String>,
}

impl Units {
    /// Converts `t` into SI units: eigenvalues divided by t_s, a swept
    /// parameter with a unit multiplied by it.
    fn new(sail: &AnySail, over: &str, t: &mut Tracked) -> Units {
        let t_s = sail.si_scales().t_s;
        let (factor, x) = match si_factor(sail, over) {
            Some((f, u)) => (f, Some(u)),
            None => (1.0, None),
        };
        for v in &mut t.values {
            *v *= factor;
        }
        for z in t.branches.iter_mut().flatten() {
            *z /= t_s;
        }
        Units {
            lambda: "1/s (real parts), rad/s (imaginary parts)".into(),
            t_s,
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

impl TableDocument {
    /// The CSV header: `{over},re1,im1,…,spectral_abscissa`, with unit
    /// suffixes in SI (`gamma_kg_per_s`, `re1_per_s`, `im1_rad_per_s`).
    fn header(&self) -> String {
        let (x, re, im, sa) = match &self.units {
            None => (String::new(), "", "", ""),
            Some(u) => (
                u.x.as_deref()
                    .map_or(String::new(), |x| format!("_{}", ascii_unit(x))),
                "_per_s",
                "_rad_per_s",
                "_per_s",
            ),
        };
        let mut h = format!("{}{x}", self.over);
        for b in 1..=self.tracked.branches.len() {
            let _ = write!(h, ",re{b}{re},im{b}{im}");
        }
        let _ = writeln!(h, ",spectral_abscissa{sa},status");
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
#[derive(serde::Serialize, Deserialize)]
struct Branch<P> {
    label: String,
    points: P,
}

/// The branches written as they are made, from the tracked values (a
/// table of 10⁵ points is never copied into points).
impl Serialize for TableDocument {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let t = &self.tracked;
        let mut doc = s.serialize_struct("TableDocument", 12)?;
        let branches = Items(|| {
            t.branches.iter().enumerate().map(|(b, z)| Branch {
                label: format!("lambda{}", b + 1),
                points: Items(move || t.values.iter().zip(z).map(|(v, z)| [*v, z.re, z.im])),
            })
        });
        doc.serialize_field("branches", &branches)?;
        doc.serialize_field("failed", &self.failed)?;
        doc.serialize_field("model", &self.model)?;
        doc.serialize_field("over", &self.over)?;
        doc.serialize_field("params", &self.params)?;
        doc.serialize_field("refined_steps", &t.refined_steps)?;
        let sa = Items(|| (0..t.values.len()).map(|i| [t.values[i], spectral_abscissa(t, i)]));
        doc.serialize_field("spacing", &self.spacing)?;
        doc.serialize_field("spectral_abscissa", &sa)?;
        doc.serialize_field("symbols", &self.symbols)?;
        if let Some(u) = &self.units {
            doc.serialize_field("units", u)?;
        }
        doc.serialize_field("unresolved_steps", &t.unresolved_steps)?;
        doc.serialize_field("values", &t.values)?;
        doc.end()
    }
}

impl TableDocument {
    /// The CSV form read back (`NAME,re1,im1,…,spectral_abscissa`, the SI
    /// form's unit suffixes included): the values and branches; the
    /// spacing as given (the CSV form does not hold it), the model and
    /// parameters unknown.
    pub fn read_csv(text: &str, spacing: Spacing) -> Result<TableDocument, String> {
        let (mut rdr, header) = csv_reader(text)?;
        let si = header.get(1).map(String::as_str) == Some("re1_per_s");
        let (re1, im1) = if si {
            ("re1_per_s", "im1_rad_per_s")
        } else {
            ("re1", "im1")
        };
        // The status column (absent from files written before it).
        let status = header.last().map(String::as_str) == Some("status");
        let n = header.len() - usize::from(status);
        if n < 4
            || header[1] != re1
            || header[2] != im1
            || !header[n - 1].starts_with("spectral_abscissa")
            || !(n - 2).is_multiple_of(2)
        {
            return Err("not a table CSV output (NAME,re1,im1,…,spectral_abscissa,status)".into());
        }
        let branches = (n - 2) / 2;
        let mut values = Vec::new();
        let mut failed = Vec::new();
        let mut z: Vec<Vec<Complex64>> = vec![Vec::new(); branches];
        for (k, row) in rdr.records().enumerate() {
            let line = k + 2;
            let row = row.map_err(|e| format!("line {line}: {e}"))?;
            let num = |i: usize| -> Result<f64, String> {
                let f = row.get(i).unwrap_or("");
                f.trim()
                    .parse()
                    .map_err(|_| format!("line {line}: '{f}' is not a number"))
            };
            values.push(num(0)?);
            for (b, zb) in z.iter_mut().enumerate() {
                zb.push(Complex64::new(num(1 + 2 * b)?, num(2 + 2 * b)?));
            }
            if let Some(reason) = row.get(n).filter(|r| status && !r.is_empty()) {
                failed.push(Failure {
                    index: k,
                    value: values[k],
                    reason: reason.to_string(),
                });
            }
        }
        Ok(TableDocument {
            over: header[0].clone(),
            spacing,
            model: String::new(),
            params: no_params(),
            symbols: BTreeMap::new(),
            tracked: Tracked {
                values,
                branches: z,
                refined_steps: 0,
                unresolved_steps: 0,
            },
            failed,
            units: si.then(|| Units {
                lambda: "1/s (real parts), rad/s (imaginary parts)".into(),
                t_s: f64::NAN,
                x: None,
            }),
        })
    }
}

/// The JSON form as it is read.
#[derive(Deserialize)]
struct TableJson {
    /// A failed point's numbers are null.
    branches: Vec<Branch<Vec<[Option<f64>; 3]>>>,
    #[serde(default)]
    failed: Vec<Failure>,
    model: String,
    over: String,
    #[serde(default = "no_params")]
    params: ParamValues,
    refined_steps: usize,
    #[serde(default)]
    spacing: Spacing,
    #[serde(default)]
    symbols: BTreeMap<String, String>,
    units: Option<Units>,
    unresolved_steps: usize,
    values: Vec<f64>,
}

fn no_params() -> ParamValues {
    ParamValues(Default::default())
}

impl<'de> Deserialize<'de> for TableDocument {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let j = TableJson::deserialize(d)?;
        let n = j.values.len();
        let branches = j
            .branches
            .iter()
            .map(|b| {
                if b.points.len() != n {
                    return Err(D::Error::custom(format!(
                        "branch {} has {} points for {n} values",
                        b.label,
                        b.points.len()
                    )));
                }
                let nan = |x: Option<f64>| x.unwrap_or(f64::NAN);
                Ok(b.points
                    .iter()
                    .map(|p| Complex64::new(nan(p[1]), nan(p[2])))
                    .collect())
            })
            .collect::<Result<Vec<Vec<Complex64>>, D::Error>>()?;
        Ok(TableDocument {
            over: j.over,
            spacing: j.spacing,
            model: j.model,
            params: j.params,
            symbols: j.symbols,
            tracked: Tracked {
                values: j.values,
                branches,
                refined_steps: j.refined_steps,
                unresolved_steps: j.unresolved_steps,
            },
            failed: j.failed,
            units: j.units,
        })
    }
}

/// Aligned columns: the swept value, each branch's real and imaginary
/// parts, the spectral abscissa.
impl fmt::Display for TableDocument {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = &self.tracked;
        let units = match &self.units {
            None => "non-dimensional, Appendix C scales".to_string(),
            Some(u) => format!(
                "SI: {}{}",
                u.lambda,
                u.x.as_deref()
                    .map_or(String::new(), |x| format!(", {} in {x}", self.over))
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
            write!(f, " {:>11.4e}", spectral_abscissa(t, i))?;
            match failure(&self.failed, i) {
                Some(reason) => writeln!(f, "  failed: {reason}")?,
                None => writeln!(f)?,
            }
        }
        Ok(())
    }
}

impl Document for TableDocument {
    const FORMATS: &'static [Format] = &[Format::Csv, Format::Json, Format::Text];

    fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        write_csv(&self.tracked, &self.failed, &self.header(), w)
    }
}

/// The table the request asks for.
pub fn table(r: &TableRequest, work: &Work) -> Result<TableDocument, AppError> {
    let base = r.sail.spec();
    let sail = r.sail.sail()?;
    let (tracked, failed) = sweep_points(base, &r.x, work)?;
    let mut doc = TableDocument {
        over: r.x.name.clone(),
        spacing: r.x.spacing,
        model: sail.name().to_string(),
        params: sail.values(),
        symbols: symbols(&sail),
        tracked,
        failed,
        units: None,
    };
    if r.dimensional {
        doc.to_si(&sail);
    }
    Ok(doc)
}

impl TableDocument {
    /// One line on the points that failed, for stderr: how many, the
    /// first and why; `None` when every point was computed.
    pub fn failure_summary(&self) -> Option<String> {
        let first = self.failed.first()?;
        Some(format!(
            "{} of {} points could not be computed (their rows say why, their values are NaN); \
             the first {}",
            self.failed.len(),
            self.tracked.values.len(),
            first.reason
        ))
    }

    /// Converts a non-dimensional table of `sail` into SI units
    /// (eigenvalues divided by t_s, a swept parameter with a unit
    /// multiplied by it) and returns the swept parameter's factor.
    pub fn to_si(&mut self, sail: &AnySail) -> f64 {
        let factor = si_factor(sail, &self.over).map_or(1.0, |f| f.0);
        self.units = Some(Units::new(sail, &self.over, &mut self.tracked));
        for f in &mut self.failed {
            f.value *= factor;
        }
        factor
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::axis::AxisRequest;
    use num_complex::Complex64;

    fn both(t: &Tracked, failed: &[Failure], header: &str) -> (String, String) {
        let (mut fast, mut reference) = (Vec::new(), Vec::new());
        write_csv(t, failed, header, &mut fast).unwrap();
        write_csv_reference(t, failed, header, &mut reference).unwrap();
        (
            String::from_utf8(fast).unwrap(),
            String::from_utf8(reference).unwrap(),
        )
    }

    /// The fast writer is the `csv` writer, byte for byte: on Fig. 3(a)'s
    /// sweep, and on the cases its shortcuts touch (conjugates reusing
    /// digits, −0, a point not computed, a reason that needs quoting and
    /// one that does not), across its blocks.
    #[test]
    fn the_fast_csv_is_the_csv_writers() {
        let sail = SailRequest::new(None, Some("fig3a"), None, vec![]).unwrap();
        let x = AxisRequest {
            name: "gamma".into(),
            from: 1e-4,
            to: 1.0,
            points: 9000,
            spacing: Spacing::Log,
        };
        let doc = table(&TableRequest::new(sail, &x, false).unwrap(), &Work::quiet()).unwrap();
        let (fast, reference) = both(&doc.tracked, &doc.failed, &doc.header());
        assert_eq!(fast, reference);
        let z = |re: f64, im: f64| Complex64::new(re, im);
        let nan = f64::NAN;
        let t = Tracked {
            values: vec![0.0, -0.0, 1.5, 2.0],
            branches: vec![
                vec![z(-1.0, 2.0), z(-0.0, -0.0), z(nan, nan), z(-3.0, 0.0)],
                vec![z(-1.0, -2.0), z(-0.0, 0.0), z(nan, nan), z(-3.0, -0.0)],
            ],
            refined_steps: 0,
            unresolved_steps: 0,
        };
        let failed = [
            Failure {
                index: 2,
                value: 1.5,
                reason: "no root \"here\", none".into(),
            },
            Failure {
                index: 3,
                value: 2.0,
                reason: "plain".into(),
            },
        ];
        let (fast, reference) = both(
            &t,
            &failed,
            "gamma,re1,im1,re2,im2,spectral_abscissa,status\n",
        );
        assert_eq!(fast, reference);
        assert!(fast.contains("\"no root \"\"here\"\", none\""), "{fast}");
        assert!(fast.ends_with(",plain\n"), "{fast}");
    }
}
