//! `sailstab table`: eigenvalues against one swept parameter, branches
//! tracked (`sailstab-trace`). The values are converged Aberth
//! approximations (no radii: see [`crate::sweep::sweep`]).
//!
//! CSV: header `{over},re1,im1,…,reN,imN,spectral_abscissa`, one row per
//! value. JSON: `{"over", "model", "values", "branches": [{"label",
//! "points": [[value, re, im], …]}], "spectral_abscissa": [[value, s], …],
//! "refined_steps", "unresolved_steps"}`. Labels: `lambda1` … in the paper's
//! order at the first value (largest real part first, positive imaginary part
//! first within a pair). The sweep runs in one piece per core, stitched at
//! the shared end points. With `--output FILE` the file is written completely
//! or not at all (a temporary file renamed into place).

use crate::args::{TableArgs, TableFormat};
use crate::error::CliError;
use crate::output::{emit, emit_with};
use crate::sweep::{sweep, values};
use sailstab_trace::track::Tracked;
use serde_json::json;
use std::fmt::Write as _;

fn spectral_abscissa(t: &Tracked, i: usize) -> f64 {
    t.branches
        .iter()
        .map(|b| b[i].re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The CSV text in blocks (header first), to be written in order.
/// Shortest round-trip digits (ryu) for the numbers of one row, formatting
/// each distinct magnitude once: a conjugate pair shares its real part and
/// the negated imaginary part, the spectral abscissa repeats a real part.
struct RowFormatter {
    buf: ryu::Buffer,
    /// (|x| bits, start and end of its digits in `text`, without sign).
    seen: Vec<(u64, usize, usize)>,
    text: String,
}

impl RowFormatter {
    fn new() -> Self {
        RowFormatter {
            buf: ryu::Buffer::new(),
            seen: Vec::with_capacity(16),
            text: String::with_capacity(512),
        }
    }

    /// Appends `x` to `out`.
    fn push(&mut self, out: &mut String, x: f64) {
        let key = x.abs().to_bits();
        if x.is_sign_negative() && !x.is_nan() {
            out.push('-');
        }
        if let Some(&(_, a, b)) = self.seen.iter().find(|e| e.0 == key) {
            out.push_str(&self.text[a..b]);
            return;
        }
        let digits = self.buf.format(x.abs());
        let a = self.text.len();
        self.text.push_str(digits);
        self.seen.push((key, a, self.text.len()));
        out.push_str(digits);
    }

    fn next_row(&mut self) {
        self.seen.clear();
        self.text.clear();
    }
}

/// Writes the CSV table: the header, then the rows formatted in parallel
/// blocks and written in order, a batch of blocks at a time (the table is
/// never held in memory whole).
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
    for batch in (0..n).step_by(16 * BLOCK) {
        let end = (batch + 16 * BLOCK).min(n);
        let blocks: Vec<String> = (batch..end)
            .step_by(BLOCK)
            .collect::<Vec<_>>()
            .par_iter()
            .map(|&a| format_rows(t, a, (a + BLOCK).min(end)))
            .collect();
        for b in &blocks {
            w.write_all(b.as_bytes())?;
        }
    }
    Ok(())
}

/// Rows `a..b` of the CSV table.
fn format_rows(t: &Tracked, a: usize, b: usize) -> String {
    let nb = t.branches.len();
    let mut f = RowFormatter::new();
    let mut s = String::with_capacity((b - a) * (2 * nb + 2) * 24);
    for i in a..b {
        f.next_row();
        f.push(&mut s, t.values[i]);
        for br in &t.branches {
            s.push(',');
            f.push(&mut s, br[i].re);
            s.push(',');
            f.push(&mut s, br[i].im);
        }
        s.push(',');
        f.push(&mut s, spectral_abscissa(t, i));
        s.push('\n');
    }
    s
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
