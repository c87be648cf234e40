//! `sailstab roots`: roots of real polynomials given on the command line or
//! one per line in a file.
//!
//! JSON: one object per polynomial and line, `{"line", "degree", "roots":
//! [...], "stability", "routh_hurwitz": {...}, "spectral_abscissa"}` (see
//! `report.rs`). CSV: one row per root,
//! `line,degree,re,im,radius,multiplicity,stability`. All input is parsed
//! before anything is written: a malformed line is an error naming its
//! number (exit status 2) and no output is produced.

use crate::args::RootsArgs;
use crate::error::CliError;
use crate::output::{count, emit, Format, Report};
use crate::report::{
    analyse_all, root_rows, Analysis, RootJson, RouthHurwitzJson, SpectralAbscissaJson,
};
use sailstab_poly::poly::Poly;
use serde::ser::{Serialize, SerializeSeq, Serializer};
use std::cell::RefCell;
use std::fmt;
use std::io::{Read, Write};

/// One polynomial's JSON line (fields in alphabetical order).
#[derive(serde::Serialize)]
struct RootsLine<'a> {
    degree: usize,
    line: usize,
    roots: Vec<RootJson>,
    routh_hurwitz: RouthHurwitzJson<'a>,
    spectral_abscissa: SpectralAbscissaJson,
    stability: &'static str,
    verdict_basis: &'static str,
}

impl<'a> RootsLine<'a> {
    fn new(line: usize, p: &Poly, a: &'a Analysis) -> Self {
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
}

/// The report of `sailstab roots`: each polynomial with its line number and
/// analysis. The analyses are paired as they are written, without a vector
/// of them, so the report is written once.
pub struct RootsReport<I> {
    lines: Vec<usize>,
    polys: Vec<Poly>,
    analyses: RefCell<Option<I>>,
}

impl<I: Iterator<Item = Analysis>> RootsReport<I> {
    /// Each polynomial with its analysis, in input order.
    fn each(
        &self,
        mut f: impl FnMut(usize, &Poly, &Analysis) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        let analyses = self
            .analyses
            .borrow_mut()
            .take()
            .ok_or_else(|| std::io::Error::other("the roots report is written once"))?;
        for ((line, p), a) in self.lines.iter().zip(&self.polys).zip(analyses) {
            f(*line, p, &a)?;
        }
        Ok(())
    }
}

/// JSON as one array of the lines' objects (the CLI writes JSON lines).
impl<I: Iterator<Item = Analysis>> Serialize for RootsReport<I> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.lines.len()))?;
        let mut err = None;
        let _ = self.each(|line, p, a| {
            if let Err(e) = seq.serialize_element(&RootsLine::new(line, p, a)) {
                err = Some(e);
                return Err(std::io::Error::other("serialisation failed"));
            }
            Ok(())
        });
        match err {
            Some(e) => Err(e),
            None => seq.end(),
        }
    }
}

impl<I: Iterator<Item = Analysis>> fmt::Display for RootsReport<I> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut result = Ok(());
        let _ = self.each(|line, p, a| {
            let c = a.verdict.routh.counts;
            result = writeln!(
                f,
                "line {line}: degree {}, {} (Routh-Hurwitz: {} right, {} on the axis, {} left; decided by the {})",
                p.degree(),
                a.stability(),
                c.rhp,
                c.imag_axis,
                c.lhp,
                basis_words(a.verdict_basis())
            )
            .and_then(|_| root_rows(f, &a.roots));
            result.map_err(|_| std::io::Error::other("format failed"))
        });
        result
    }
}

impl<I: Iterator<Item = Analysis>> Report for RootsReport<I> {
    const FORMATS: &'static [Format] = &[Format::Text, Format::Json, Format::Csv];

    /// One object per polynomial and line.
    fn write_json(&self, w: &mut dyn Write) -> std::io::Result<()> {
        self.each(|line, p, a| {
            serde_json::to_writer(&mut *w, &RootsLine::new(line, p, a))?;
            w.write_all(b"\n")
        })
    }

    fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        w.write_all(b"line,degree,re,im,radius,multiplicity,stability\n")?;
        self.each(|line, p, a| {
            for r in &a.roots.roots {
                writeln!(
                    w,
                    "{line},{},{:e},{:e},{:e},{},{}",
                    p.degree(),
                    r.re,
                    r.im,
                    r.radius,
                    r.multiplicity,
                    a.stability()
                )?;
            }
            Ok(())
        })
    }
}

/// How the readable output names a verdict's basis.
pub fn basis_words(basis: &str) -> &'static str {
    match basis {
        "exact" => "exact counts",
        _ => "root discs",
    }
}

/// Parses one line of coefficients (whitespace or comma separated).
fn parse_line(line: &str, number: usize) -> Result<Poly, CliError> {
    let mut coeffs = Vec::new();
    for field in line
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|f| !f.is_empty())
    {
        let v: f64 = field
            .parse()
            .map_err(|_| CliError::Usage(format!("line {number}: '{field}' is not a number")))?;
        coeffs.push(v);
    }
    Poly::new(&coeffs).map_err(|e| CliError::Usage(format!("line {number}: {e}")))
}

/// The polynomials to solve, with their line numbers.
fn inputs(args: &RootsArgs) -> Result<Vec<(usize, Poly)>, CliError> {
    match &args.file {
        None => {
            if args.coefficients.is_empty() {
                return Err(CliError::Usage(
                    "give coefficients (descending powers) or --file FILE".into(),
                ));
            }
            let p = Poly::new(&args.coefficients).map_err(|e| CliError::Usage(e.to_string()))?;
            Ok(vec![(1, p)])
        }
        Some(path) => {
            if !args.coefficients.is_empty() {
                return Err(CliError::Usage(
                    "give either coefficients or --file, not both".into(),
                ));
            }
            let mut text = String::new();
            if path == "-" {
                std::io::stdin()
                    .read_to_string(&mut text)
                    .map_err(|e| CliError::Usage(format!("cannot read standard input: {e}")))?;
            } else {
                text = std::fs::read_to_string(path)
                    .map_err(|e| CliError::Usage(format!("cannot read {path}: {e}")))?;
            }
            let polys: Vec<(usize, Poly)> = text
                .lines()
                .enumerate()
                .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
                .map(|(i, l)| parse_line(l, i + 1).map(|p| (i + 1, p)))
                .collect::<Result<_, _>>()?;
            if polys.is_empty() {
                return Err(CliError::Usage(format!("{path} holds no polynomial")));
            }
            Ok(polys)
        }
    }
}

/// Runs `sailstab roots`.
pub fn run(args: &RootsArgs) -> Result<(), CliError> {
    type Any = std::iter::Empty<Analysis>;
    let (format, sink) = args.out.prepare::<RootsReport<Any>>("roots")?;
    let (lines, polys): (Vec<usize>, Vec<Poly>) = inputs(args)?.into_iter().unzip();
    let (analyses, (roots_t, t)) = analyse_all(&polys, args.timing_runs, args.kernel.into())?;
    if args.timing {
        let each = |t: f64| t / polys.len() as f64 * 1e6;
        eprintln!(
            "sailstab: {} in {t:.6} s ({:.3} us each: roots, radii, verdict; \
             roots and radii {:.3} us each)",
            count(polys.len(), "polynomial"),
            each(t),
            each(roots_t)
        );
    }
    let report = RootsReport {
        lines,
        polys,
        analyses: RefCell::new(Some(analyses)),
    };
    emit(&report, format, sink)
}
