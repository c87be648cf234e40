//! `sailstab roots`: roots of real polynomials given on the command line or
//! one per line in a file.
//!
//! JSON (`--json`): one object per polynomial and line,
//! `{"line", "degree", "roots": [...], "stability", "routh_hurwitz": {...},
//! "spectral_abscissa"}` (see `report.rs`). CSV (`--format csv`): one row per
//! root, `line,degree,re,im,radius,multiplicity,stability`.
//! All input is parsed before anything is written: a malformed line is an
//! error naming its number (exit status 2) and no output is produced.

use crate::args::{RootsArgs, RootsFormat};
use crate::error::CliError;
use crate::report::{analyse_all, RootJson, RouthHurwitzJson, SpectralAbscissaJson};
use sailstab_poly::poly::Poly;
use serde::Serialize;
use std::fmt::Write as _;
use std::io::Read;

/// One polynomial's JSON line (fields in alphabetical order, see
/// `report.rs`).
#[derive(Serialize)]
struct RootsLine<'a> {
    degree: usize,
    line: usize,
    roots: Vec<RootJson>,
    routh_hurwitz: RouthHurwitzJson<'a>,
    spectral_abscissa: SpectralAbscissaJson,
    stability: &'static str,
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

/// Runs `sailstab roots`, returning what to print.
pub fn run(args: &RootsArgs) -> Result<String, CliError> {
    let (lines, polys): (Vec<usize>, Vec<Poly>) = inputs(args)?.into_iter().unzip();
    let format = if args.json {
        RootsFormat::Json
    } else {
        args.format
    };
    let mut out = String::new();
    if format == RootsFormat::Csv {
        out.push_str("line,degree,re,im,radius,multiplicity,stability\n");
    }
    let (analyses, (roots_t, t)) = analyse_all(&polys, args.timing_runs)?;
    if args.timing {
        let each = |t: f64| t / polys.len() as f64 * 1e6;
        eprintln!(
            "sailstab: {} polynomials in {t:.6} s ({:.3} us each: roots, radii, verdict; \
             roots and radii {:.3} us each)",
            polys.len(),
            each(t),
            each(roots_t)
        );
    }
    for ((line, p), a) in lines.iter().zip(&polys).zip(analyses) {
        match format {
            RootsFormat::Json => {
                let doc = RootsLine {
                    degree: p.degree(),
                    line: *line,
                    roots: a.roots_json(),
                    routh_hurwitz: a.routh_hurwitz_json(),
                    spectral_abscissa: a.spectral_abscissa_json(),
                    stability: a.stability(),
                };
                let text = serde_json::to_string(&doc)
                    .map_err(|e| CliError::Numerical(format!("cannot write JSON: {e}")))?;
                out.push_str(&text);
                out.push('\n');
            }
            RootsFormat::Csv => {
                for r in &a.roots.roots {
                    let _ = writeln!(
                        out,
                        "{line},{},{:e},{:e},{:e},{},{}",
                        p.degree(),
                        r.re,
                        r.im,
                        r.radius,
                        r.multiplicity,
                        a.stability()
                    );
                }
            }
            RootsFormat::Table => {
                let c = a.verdict.routh.counts;
                let _ = writeln!(
                    out,
                    "line {line}: degree {}, {} (Routh-Hurwitz: {} right, {} on the axis, {} left)",
                    p.degree(),
                    a.stability(),
                    c.rhp,
                    c.imag_axis,
                    c.lhp
                );
                let _ = writeln!(
                    out,
                    "  {:>24} {:>24} {:>10} {:>4}",
                    "re", "im", "radius", "mult"
                );
                for r in &a.roots.roots {
                    let _ = writeln!(
                        out,
                        "  {:>24.16e} {:>24.16e} {:>10.2e} {:>4}",
                        r.re, r.im, r.radius, r.multiplicity
                    );
                }
            }
        }
    }
    Ok(out)
}
