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
//! core, or `RAYON_NUM_THREADS`), stitched at the shared end points. With
//! `--output FILE` the file is written completely or not at all (a
//! temporary file renamed into place).

use crate::args::{TableArgs, TableFormat};
use crate::error::CliError;
use crate::output::{emit, emit_with};
use crate::sweep::{sweep, values};
use num_complex::Complex64;
use sailstab_trace::track::Tracked;
use serde_json::json;
use std::fmt::Write as _;

fn spectral_abscissa(t: &Tracked, i: usize) -> f64 {
    t.branches
        .iter()
        .map(|b| b[i].re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Writes the CSV table: the header, then the rows formatted in parallel
/// blocks and written in order, a batch of blocks at a time (the table is
/// never held in memory whole). The blocks' buffers are reused from batch
/// to batch: fresh ones cost a page fault per 4 KiB of output.
fn write_csv(t: &Tracked, over: &str, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    use rayon::prelude::*;
    let nb = t.branches.len();
    let mut header = String::from(over);
    for b in 1..=nb {
        let _ = write!(header, ",re{b},im{b}");
    }
    header.push_str(",spectral_abscissa\n");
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

fn json_doc(t: &Tracked, over: &str, model: &str) -> String {
    let branches: Vec<_> = t
        .branches
        .iter()
        .enumerate()
        .map(|(b, z)| {
            json!({
                "label": format!("lambda{}", b + 1),
                "points": t.values.iter().zip(z).map(|(v, z)| [*v, z.re, z.im]).collect::<Vec<_>>(),
            })
        })
        .collect();
    let sa: Vec<[f64; 2]> = (0..t.values.len())
        .map(|i| [t.values[i], spectral_abscissa(t, i)])
        .collect();
    let doc = json!({
        "over": over,
        "model": model,
        "values": t.values,
        "branches": branches,
        "spectral_abscissa": sa,
        "refined_steps": t.refined_steps,
        "unresolved_steps": t.unresolved_steps,
    });
    format!("{doc}\n")
}

/// Runs `sailstab table`.
pub fn run(a: &TableArgs) -> Result<String, CliError> {
    let values = values(&a.sweep)?;
    let (tracked, model) = sweep(&a.sail, &a.sweep, &values)?;
    let format = a.out.format();
    let path = a.out.output.as_deref();
    match format {
        TableFormat::Csv => emit_with(path, |w| write_csv(&tracked, a.sweep.over.name(), w))?,
        TableFormat::Json => emit(path, &[json_doc(&tracked, a.sweep.over.name(), model)])?,
    }
    Ok(String::new())
}
