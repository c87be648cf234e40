//! `sailstab roots`: roots of real polynomials with guaranteed inclusion
//! radii and their stability verdict, one polynomial or one per line of a
//! text.
//!
//! JSON: one object per polynomial and line ([`RootsLine`]: `{"line",
//! "degree", "roots": [...], "stability", "verdict_basis", "routh_hurwitz":
//! {...}, "spectral_abscissa"}`, see `analysis.rs`), read back by
//! [`RootsDocument::read_json_lines`]. CSV: one row per root,
//! `line,degree,re,im,radius,multiplicity,stability`. All input is parsed
//! before anything is computed: a malformed line is an error naming its
//! number.

use crate::analysis::{
    analyse_all, basis_words, root_rows, Analysis, RootJson, RouthHurwitzJson, SpectralAbscissaJson,
};
use crate::document::{csv_error, csv_writer, Document, Format};
use crate::error::{field, usage, AppError};
use num_complex::Complex64;
use rayon::prelude::*;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::Kernel;
use sailstab_poly::verdict::{Basis, Stability};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::io::Write;

/// `sailstab roots`: polynomials (descending powers) with the line each
/// came from, the kernel, and how many timed runs.
#[derive(Debug, Clone, PartialEq)]
pub struct RootsRequest {
    pub lines: Vec<usize>,
    pub polys: Vec<Poly>,
    pub kernel: Kernel,
    /// Runs of the root finder (the fastest is timed; ≥ 1).
    pub runs: u32,
    /// In batches of [`CHUNK`] on the rayon pool, or as one batch on this
    /// thread (the command line's, which its `--timing` measures against
    /// numpy.roots on one core).
    pub parallel: bool,
}

impl RootsRequest {
    /// One polynomial from its coefficients.
    pub fn from_coefficients(coefficients: &[f64], kernel: Kernel) -> Result<Self, AppError> {
        if coefficients.is_empty() {
            return Err(usage(format!(
                "give coefficients (descending powers) or {}",
                field("file")
            )));
        }
        let p = Poly::new(coefficients).map_err(|e| usage(e.to_string()))?;
        Ok(RootsRequest {
            lines: vec![1],
            polys: vec![p],
            kernel,
            runs: 1,
            parallel: false,
        })
    }

    /// A batch of polynomials of one degree, one per row of coefficients
    /// (descending powers; an array's rows), numbered from 1 as lines; on
    /// the rayon pool where there are several. Refused: no coefficients, a
    /// row that is no polynomial, a row of another degree (a leading
    /// zero), each named by its row from 0.
    pub fn from_rows(rows: Vec<Vec<f64>>, kernel: Kernel) -> Result<Self, AppError> {
        if rows.first().is_none_or(|r| r.is_empty()) {
            return Err(usage("no coefficients"));
        }
        let polys = rows
            .into_iter()
            .enumerate()
            .map(|(i, r)| Poly::from_vec(r).map_err(|e| usage(format!("row {i}: {e}"))))
            .collect::<Result<Vec<Poly>, AppError>>()?;
        let degree = polys[0].degree();
        if let Some(i) = polys.iter().position(|p| p.degree() != degree) {
            return Err(usage(format!(
                "row {i}: degree {} where row 0 has {degree} (a leading zero?)",
                polys[i].degree()
            )));
        }
        Ok(RootsRequest {
            lines: (1..=polys.len()).collect(),
            parallel: polys.len() > 1,
            polys,
            kernel,
            runs: 1,
        })
    }

    /// One polynomial per line of `text` (whitespace or comma separated;
    /// blank lines and lines starting with `#` skipped); `what` names the
    /// text in messages.
    pub fn from_text(text: &str, what: &str, kernel: Kernel) -> Result<Self, AppError> {
        let (lines, polys): (Vec<usize>, Vec<Poly>) = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
            .map(|(i, l)| parse_line(l, i + 1).map(|p| (i + 1, p)))
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .unzip();
        if polys.is_empty() {
            return Err(usage(format!("{what} holds no polynomial")));
        }
        Ok(RootsRequest {
            lines,
            polys,
            kernel,
            runs: 1,
            parallel: false,
        })
    }
}

/// Parses one line of coefficients (whitespace or comma separated).
fn parse_line(line: &str, number: usize) -> Result<Poly, AppError> {
    let mut coeffs = Vec::new();
    for field in line
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|f| !f.is_empty())
    {
        let v: f64 = field
            .parse()
            .map_err(|_| usage(format!("line {number}: '{field}' is not a number")))?;
        coeffs.push(v);
    }
    Poly::new(&coeffs).map_err(|e| usage(format!("line {number}: {e}")))
}

/// A row of the CSV form: one root, with its polynomial's line, degree
/// and verdict (the numbers as `{:e}` writes them: `-1.8e-3`).
#[derive(Serialize)]
struct RootRow<'a> {
    line: usize,
    degree: usize,
    #[serde(serialize_with = "exp")]
    re: f64,
    #[serde(serialize_with = "exp")]
    im: f64,
    #[serde(serialize_with = "exp")]
    radius: f64,
    multiplicity: usize,
    stability: &'a str,
}

fn exp<S: serde::Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{x:e}"))
}

/// One polynomial's analysis (fields in alphabetical order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RootsLine {
    pub degree: usize,
    pub line: usize,
    pub roots: Vec<RootJson>,
    pub routh_hurwitz: RouthHurwitzJson,
    pub spectral_abscissa: SpectralAbscissaJson,
    pub stability: Stability,
    pub verdict_basis: Basis,
}

impl RootsLine {
    fn new(line: usize, p: &Poly, a: &Analysis) -> Self {
        RootsLine {
            degree: p.degree(),
            line,
            roots: a.roots_json(),
            routh_hurwitz: a.routh_hurwitz_json(),
            spectral_abscissa: a.spectral_abscissa_json(),
            stability: a.stability(),
            verdict_basis: a.verdict_basis(),
        }
    }

    /// The roots expanded by multiplicity: values, radii and each one's
    /// cluster multiplicity, in the root finder's order.
    pub fn expanded(&self) -> impl Iterator<Item = (Complex64, f64, usize)> + '_ {
        self.roots.iter().flat_map(|r| {
            std::iter::repeat_n((r.value(), r.radius, r.multiplicity), r.multiplicity)
        })
    }
}

/// The document of `sailstab roots`: each polynomial's analysis, in input
/// order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RootsDocument {
    pub polynomials: Vec<RootsLine>,
}

impl RootsDocument {
    /// The JSON lines [`Document::write_json`] writes, read back.
    pub fn read_json_lines(text: &str) -> Result<RootsDocument, serde_json::Error> {
        let polynomials = serde_json::Deserializer::from_str(text)
            .into_iter::<RootsLine>()
            .collect::<Result<_, _>>()?;
        Ok(RootsDocument { polynomials })
    }
}

/// The fastest run's times, s: roots with radii, and everything.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    pub roots: f64,
    pub all: f64,
}

/// Rows per batch of the analysis (the same results whatever the number of
/// threads).
const CHUNK: usize = 4096;

/// Solves and classifies every polynomial ([`analyse_all`]: in SIMD
/// lanes), in one batch or in parallel batches ([`RootsRequest::parallel`]).
pub fn roots(r: &RootsRequest) -> Result<(RootsDocument, Timing), AppError> {
    let line = |i: usize| format!("line {}", r.lines[i]);
    let (found, timing) = if r.parallel {
        let start = std::time::Instant::now();
        let parts = r
            .polys
            .par_chunks(CHUNK)
            .enumerate()
            .map(|(k, chunk)| analyse_all(chunk, 1, r.kernel, |i| line(k * CHUNK + i)))
            .collect::<Result<Vec<_>, AppError>>()?;
        let all = start.elapsed().as_secs_f64();
        let found: Vec<Analysis> = parts.into_iter().flat_map(|(a, _)| a).collect();
        (found, Timing { roots: all, all })
    } else {
        let (found, (roots, all)) = analyse_all(&r.polys, r.runs, r.kernel, line)?;
        (found, Timing { roots, all })
    };
    let polynomials = r
        .lines
        .iter()
        .zip(&r.polys)
        .zip(&found)
        .map(|((line, p), a)| RootsLine::new(*line, p, a))
        .collect();
    Ok((RootsDocument { polynomials }, timing))
}

impl fmt::Display for RootsDocument {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for p in &self.polynomials {
            let c = &p.routh_hurwitz;
            writeln!(
                f,
                "line {}: degree {}, {} (Routh-Hurwitz: {} right, {} on the axis, {} left; decided by the {})",
                p.line,
                p.degree,
                p.stability.as_str(),
                c.rhp,
                c.imag_axis,
                c.lhp,
                basis_words(p.verdict_basis)
            )?;
            root_rows(f, &p.roots)?;
        }
        Ok(())
    }
}

impl Document for RootsDocument {
    const FORMATS: &'static [Format] = &[Format::Text, Format::Json, Format::Csv];

    /// One object per polynomial and line.
    fn write_json(&self, w: &mut dyn Write) -> std::io::Result<()> {
        for p in &self.polynomials {
            serde_json::to_writer(&mut *w, p)?;
            w.write_all(b"\n")?;
        }
        Ok(())
    }

    /// One row per root ([`RootRow`]).
    fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let mut out = csv_writer(w);
        for p in &self.polynomials {
            for r in &p.roots {
                out.serialize(RootRow {
                    line: p.line,
                    degree: p.degree,
                    re: r.re,
                    im: r.im,
                    radius: r.radius,
                    multiplicity: r.multiplicity,
                    stability: p.stability.as_str(),
                })
                .map_err(csv_error)?;
            }
        }
        out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An array's rows as a batch: numbered as lines from 1, on the pool
    /// where there are several; the refusals name the row.
    #[test]
    fn rows_are_a_batch_of_one_degree() {
        let r = RootsRequest::from_rows(
            vec![vec![1.0, -3.0, 2.0], vec![1.0, 0.0, 1.0]],
            Kernel::Auto,
        )
        .unwrap();
        assert_eq!((r.lines.clone(), r.parallel), (vec![1, 2], true));
        let doc = roots(&r).unwrap().0;
        assert_eq!(doc.polynomials[0].stability, Stability::Unstable);
        let one = RootsRequest::from_rows(vec![vec![1.0, 2.0]], Kernel::Auto).unwrap();
        assert!(!one.parallel);
        let e = RootsRequest::from_rows(vec![vec![1.0, 2.0], vec![0.0, 1.0]], Kernel::Auto)
            .unwrap_err();
        assert_eq!(
            e.message(),
            "row 1: degree 0 where row 0 has 1 (a leading zero?)"
        );
        let e = RootsRequest::from_rows(vec![], Kernel::Auto).unwrap_err();
        assert_eq!(e.message(), "no coefficients");
    }
}
