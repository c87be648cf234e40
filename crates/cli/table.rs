//! `sailstab table`: eigenvalues against one swept parameter, branches
//! tracked (`sailstab-trace`).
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

fn csv(t: &Tracked, over: &str) -> String {
    // Shortest round-trip formatting (ryu): the bulk of a large table's time
    // was float formatting with `{:e}`.
    let mut buf = ryu::Buffer::new();
    let nb = t.branches.len();
    let mut out = String::with_capacity((t.values.len() + 1) * (2 * nb + 2) * 24);
    out.push_str(over);
    for b in 1..=nb {
        let _ = write!(out, ",re{b},im{b}");
    }
    out.push_str(",spectral_abscissa\n");
    for (i, v) in t.values.iter().enumerate() {
        out.push_str(buf.format(*v));
        for b in &t.branches {
            out.push(',');
            out.push_str(buf.format(b[i].re));
            out.push(',');
            out.push_str(buf.format(b[i].im));
        }
        out.push(',');
        out.push_str(buf.format(spectral_abscissa(t, i)));
        out.push('\n');
    }
    out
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

/// Writes `text` to `path` completely or not at all.
fn write_atomically(path: &str, text: &str) -> Result<(), CliError> {
    let target = std::path::Path::new(path);
    let tmp = target.with_file_name(format!(
        ".{}.tmp-{}",
        target
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("table"),
        std::process::id()
    ));
    let result = std::fs::write(&tmp, text).and_then(|_| std::fs::rename(&tmp, target));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|e| CliError::Usage(format!("cannot write {path}: {e}")))
}

/// Runs `sailstab table`.
pub fn run(a: &TableArgs) -> Result<String, CliError> {
    let values = values(&a.sweep)?;
    let (tracked, model) = sweep(&a.sail, &a.sweep, &values)?;
    let format = if a.json { TableFormat::Json } else { a.format };
    let text = match format {
        TableFormat::Csv => csv(&tracked, a.sweep.over.name()),
        TableFormat::Json => json_doc(&tracked, a.sweep.over.name(), model),
    };
    match &a.output {
        Some(path) => {
            write_atomically(path, &text)?;
            Ok(String::new())
        }
        None => Ok(text),
    }
}
