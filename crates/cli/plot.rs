//! `sailstab plot`: the figures ([`sailstab_plot`]) from the same
//! computations as `table`, `trace`, `map`, `simulate` and `ensemble`, or
//! from a file one of them wrote (`--input`). The image's format is its
//! name's extension; it is written completely or not at all.

use crate::args::{
    FrameArgs, PlotCommand, PlotEigArgs, PlotEnsembleArgs, PlotMapArgs, PlotSimArgs, ScaleArg,
};
use crate::error::CliError;
use crate::output::Sink;
use crate::sail::spec;
use crate::sweep::{poly_at, sweep, AxisFlags};
use sailstab_model::any::{AnySail, SailSpec};
use sailstab_plot::boxes::{BoxFigure, BoxStat};
use sailstab_plot::eig::{Branch, EigColumn, EigFigure, Event};
use sailstab_plot::map::{Boundary, MapFigure};
use sailstab_plot::series::{Curve, Panel, PanelsFigure};
use sailstab_plot::{render, Figure, Frame, ImageFormat, PlotError};
use sailstab_trace::events::{find_events, EventParams};
use serde_json::Value;
use std::path::Path;

impl From<PlotError> for CliError {
    fn from(e: PlotError) -> Self {
        match e {
            PlotError::Data(m) => CliError::Usage(m),
            e => CliError::Numerical(e.to_string()),
        }
    }
}

/// Runs `sailstab plot …`.
pub fn run(c: &PlotCommand) -> Result<(), CliError> {
    match c {
        PlotCommand::Eig(a) => eig(a),
        PlotCommand::Map(a) => map(a),
        PlotCommand::Time(a) => time(a, false),
        PlotCommand::Heat(a) => time(a, true),
        PlotCommand::Ensemble(a) => ensemble(a),
    }
}

/// The parameter's symbol for an axis label.
pub fn symbol(name: &str) -> String {
    match name {
        "gamma" => "Γ".into(),
        "k" => "k".into(),
        "k_ratio" => "k/k_min".into(),
        "phi" => "φ".into(),
        "phi_ratio" => "φ/φ_min".into(),
        "delta0" => "δ₀".into(),
        "epsilon" => "ε".into(),
        "alpha0" => "α₀".into(),
        other => other.into(),
    }
}

/// The format from the name, the sink checked, before any work.
fn open(frame: &FrameArgs) -> Result<(ImageFormat, Sink), CliError> {
    let format = ImageFormat::from_path(&frame.output).ok_or_else(|| {
        CliError::Usage(format!(
            "--output {}: the name must end in .svg or .png",
            frame.output.display()
        ))
    })?;
    Ok((format, Sink::open(Some(&frame.output))?))
}

fn write(
    sink: Sink,
    format: ImageFormat,
    frame: &FrameArgs,
    size: (u32, u32),
    caption: String,
    figure: &impl Figure,
) -> Result<(), CliError> {
    let f = Frame {
        width: frame.width.unwrap_or(size.0),
        height: frame.height.unwrap_or(size.1),
        format,
        caption,
    };
    let bytes = render(&f, figure)?;
    sink.write(|w| w.write_all(&bytes))
}

/// "MM sail: δ₀ = 0.1, ε = 0.1, …" from the resolved values, leaving out
/// the swept ones (`skip`; a swept ratio's absolute value too).
fn describe(sail: &AnySail, skip: &[&str]) -> String {
    let swept =
        |n: &str| skip.contains(&n) || skip.iter().any(|s| s.strip_suffix("_ratio") == Some(n));
    let v: Vec<String> = sail
        .values()
        .0
        .iter()
        .filter(|(n, _)| !swept(n) && !n.ends_with("_min") && !n.ends_with("_printed"))
        .filter_map(|(n, v)| v.map(|v| format!("{} = {}", symbol(n), sailstab_plot::tick(v))))
        .collect();
    format!("{} sail: {}", sail.name().to_uppercase(), v.join(", "))
}

fn read(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path)
        .map_err(|e| CliError::Usage(format!("--input {}: {e}", path.display())))
}

/// A CSV file as its header and rows of numbers (empty fields as NaN).
fn csv(path: &Path, text: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), CliError> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .ok_or_else(|| CliError::Usage(format!("--input {}: empty", path.display())))?
        .split(',')
        .map(|h| h.trim().to_string())
        .collect();
    let mut rows = Vec::new();
    for (k, l) in lines.enumerate() {
        let row: Vec<f64> = l
            .split(',')
            .map(|v| {
                let v = v.trim();
                if v.is_empty() {
                    Ok(f64::NAN)
                } else {
                    v.parse::<f64>().map_err(|_| {
                        CliError::Usage(format!(
                            "--input {}: line {}: '{v}' is not a number",
                            path.display(),
                            k + 2
                        ))
                    })
                }
            })
            .collect::<Result<_, _>>()?;
        if row.len() != header.len() {
            return Err(CliError::Usage(format!(
                "--input {}: line {} has {} fields, the header {}",
                path.display(),
                k + 2,
                row.len(),
                header.len()
            )));
        }
        rows.push(row);
    }
    Ok((header, rows))
}

fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Option<Vec<f64>> {
    let i = header.iter().position(|h| h == name)?;
    Some(rows.iter().map(|r| r[i]).collect())
}

fn wrong_kind(path: &Path, what: &str) -> CliError {
    CliError::Usage(format!(
        "--input {}: not {what} (see `sailstab plot --help`)",
        path.display()
    ))
}

// ---------------------------------------------------------------- eig

fn eig(a: &PlotEigArgs) -> Result<(), CliError> {
    let (format, sink) = open(&a.frame)?;
    let (figure, caption) = if a.input.is_empty() {
        eig_live(a)?
    } else {
        if a.x_from.is_some() || a.x_to.is_some() || a.k_ratios.is_some() {
            return Err(CliError::Usage(
                "--input draws the files' data: --x-from, --x-to and --k-ratios do not apply"
                    .into(),
            ));
        }
        let columns = a
            .input
            .iter()
            .map(|p| eig_column_from_file(p))
            .collect::<Result<Vec<_>, _>>()?;
        let over = columns[0].1.clone();
        let log_x = columns.iter().all(|(c, _)| log_spaced(&c.x));
        let names: Vec<String> = a.input.iter().map(|p| p.display().to_string()).collect();
        let figure = EigFigure {
            columns: columns.into_iter().map(|c| c.0).collect(),
            x_label: symbol(&over),
            log_x,
            re_label: "Re λ".into(),
            im_label: "Im λ".into(),
        };
        (figure, format!("from {}", names.join(", ")))
    };
    let n = figure.columns.len() as u32;
    write(
        sink,
        format,
        &a.frame,
        (560 * n.max(1), 760),
        caption,
        &figure,
    )
}

/// Whether the values are evenly spaced in their logarithm (a log sweep).
fn log_spaced(x: &[f64]) -> bool {
    if x.len() < 3 || x.iter().any(|v| *v <= 0.0) {
        return false;
    }
    let r0 = (x[1] / x[0]).ln();
    let r1 = (x[x.len() - 1] / x[x.len() - 2]).ln();
    let d0 = x[1] - x[0];
    let d1 = x[x.len() - 1] - x[x.len() - 2];
    (r0 - r1).abs() < 1e-6 * r0.abs().max(1e-300) && (d0 - d1).abs() > 1e-6 * d1.abs()
}

fn eig_live(a: &PlotEigArgs) -> Result<(EigFigure, String), CliError> {
    let base = spec(&a.sail)?;
    let default_range = a.x_from.is_none() && a.x_to.is_none();
    if default_range && a.x != "gamma" {
        return Err(CliError::Usage(format!(
            "--x {}: give --x-from and --x-to (the default range is Γ's)",
            a.x
        )));
    }
    let (from, to) = match (a.x_from, a.x_to) {
        (Some(f), Some(t)) => (f, t),
        (None, None) => (1e-4, 1.0),
        _ => return Err(CliError::Usage("give both --x-from and --x-to".into())),
    };
    let log = a.x_log || default_range;
    let over = sailstab_model::any::canonical_name(&a.x);
    let k_given = a.sail.k.is_some() || a.sail.k_ratio.is_some();
    let ratios: Vec<Option<f64>> = match &a.k_ratios {
        Some(r) if k_given => {
            let _ = r;
            return Err(CliError::Usage(
                "--k-ratios conflicts with --k and --k-ratio: give one".into(),
            ));
        }
        Some(r) => r.iter().map(|v| Some(*v)).collect(),
        None if k_given || over == "k" || over == "k_ratio" || base.param("k_ratio").is_none() => {
            vec![None]
        }
        None => vec![Some(1.1), Some(4.6869), Some(33.717)],
    };
    let mut columns = Vec::new();
    for r in &ratios {
        let col_spec: SailSpec = match r {
            Some(v) => base.with("k_ratio", *v)?,
            None => base.clone(),
        };
        let axis = AxisFlags {
            prefix: "x",
            name: &a.x,
            from,
            to,
            points: a.x_points,
            log,
        }
        .resolve(&col_spec, &a.sail)?;
        let tracked = sweep(&col_spec, &axis)?;
        let params = EventParams {
            coalescence_distance: 0.05,
        };
        // The events are marks on the figure: where one cannot be refined
        // the figure is drawn without them, and says so on stderr.
        let events = match find_events(&tracked, |v| poly_at(&col_spec, &axis.name, v), &params) {
            Ok(e) => e,
            Err(e) => {
                let which = r.map_or("the".to_string(), |v| format!("the k/k_min = {v}"));
                eprintln!("sailstab: {which} column is drawn without its events: {e}");
                Vec::new()
            }
        };
        let title = match r {
            Some(v) => format!("k/k_min = {v}"),
            None => describe(&col_spec.resolve()?, &[&axis.name]),
        };
        // SI units: rates and frequencies per t_s, a swept k or Γ in its unit.
        let si = col_spec.resolve()?.si_scales();
        let (rate, xs) = if a.dimensional {
            let xs = match axis.name.as_str() {
                "gamma" => si.gamma_s,
                "k" => si.k_s,
                _ => 1.0,
            };
            (1.0 / si.t_s, xs)
        } else {
            (1.0, 1.0)
        };
        let labels = ["λ1", "λ2", "λ3", "λ4", "λ5", "λ6", "λ7", "λ8", "λ9", "λ10"];
        columns.push(EigColumn {
            title,
            x: tracked.values.iter().map(|v| v * xs).collect(),
            branches: tracked
                .branches
                .iter()
                .enumerate()
                .map(|(i, b)| Branch {
                    label: labels
                        .get(i)
                        .map_or(format!("λ{}", i + 1), |s| s.to_string()),
                    re: b.iter().map(|z| z.re * rate).collect(),
                    im: b.iter().map(|z| z.im * rate).collect(),
                })
                .collect(),
            events: events
                .iter()
                .map(|e| Event {
                    x: e.value * xs,
                    kind: e.kind().to_string(),
                })
                .collect(),
        });
    }
    let skip: Vec<&str> = if ratios.iter().any(|r| r.is_some()) {
        vec![over.as_str(), "k", "k_ratio"]
    } else {
        vec![over.as_str()]
    };
    let caption = format!(
        "{}; {} from {} to {}{}; sailstab plot eig",
        describe(&base.resolve()?, &skip),
        symbol(&over),
        from,
        to,
        if log { " (log)" } else { "" }
    );
    let si = base.resolve()?.si_scales();
    let (x_label, re_label, im_label) = if a.dimensional {
        let unit = match over.as_str() {
            "gamma" => format!(" ({})", si.gamma_unit),
            "k" => format!(" ({})", si.k_unit),
            _ => String::new(),
        };
        (
            format!("{}{unit}", symbol(&over)),
            "Re λ (1/s)".to_string(),
            "Im λ (rad/s)".to_string(),
        )
    } else {
        (symbol(&over), "Re λ".into(), "Im λ".into())
    };
    let caption = if a.dimensional {
        format!(
            "{caption}; SI units from Appendix C (t_s = {:.4e} s)",
            si.t_s
        )
    } else {
        caption
    };
    Ok((
        EigFigure {
            columns,
            x_label,
            log_x: log,
            re_label,
            im_label,
        },
        caption,
    ))
}

/// One column from a `table` output: CSV (`NAME,re1,im1,…`) or JSON
/// (`{"over", "branches": [{"label", "points": [[x, re, im], …]}]}`).
fn eig_column_from_file(path: &Path) -> Result<(EigColumn, String), CliError> {
    let text = read(path)?;
    let title = path
        .file_stem()
        .map_or("input".into(), |s| s.to_string_lossy().into_owned());
    if text.trim_start().starts_with('{') {
        let v: Value =
            serde_json::from_str(&text).map_err(|_| wrong_kind(path, "a table JSON output"))?;
        let over = v["over"]
            .as_str()
            .ok_or_else(|| wrong_kind(path, "a table JSON output"))?
            .to_string();
        let branches = v["branches"]
            .as_array()
            .ok_or_else(|| wrong_kind(path, "a table JSON output"))?;
        let mut x = Vec::new();
        let mut out = Vec::new();
        for (k, b) in branches.iter().enumerate() {
            let pts = b["points"]
                .as_array()
                .ok_or_else(|| wrong_kind(path, "a table JSON output"))?;
            let get = |p: &Value, i: usize| p[i].as_f64().unwrap_or(f64::NAN);
            if k == 0 {
                x = pts.iter().map(|p| get(p, 0)).collect();
            }
            out.push(Branch {
                label: b["label"].as_str().unwrap_or("λ").replace("lambda", "λ"),
                re: pts.iter().map(|p| get(p, 1)).collect(),
                im: pts.iter().map(|p| get(p, 2)).collect(),
            });
        }
        return Ok((
            EigColumn {
                title,
                x,
                branches: out,
                events: Vec::new(),
            },
            over,
        ));
    }
    let (header, rows) = csv(path, &text)?;
    if header.len() < 3 || header[1] != "re1" || header[2] != "im1" {
        return Err(wrong_kind(path, "a table CSV output (NAME,re1,im1,…)"));
    }
    let over = header[0].clone();
    let x = column(&header, &rows, &over).unwrap_or_default();
    let mut branches = Vec::new();
    for k in 1.. {
        let (Some(re), Some(im)) = (
            column(&header, &rows, &format!("re{k}")),
            column(&header, &rows, &format!("im{k}")),
        ) else {
            break;
        };
        branches.push(Branch {
            label: format!("λ{k}"),
            re,
            im,
        });
    }
    Ok((
        EigColumn {
            title,
            x,
            branches,
            events: Vec::new(),
        },
        over,
    ))
}

// ---------------------------------------------------------------- map

fn map(a: &PlotMapArgs) -> Result<(), CliError> {
    let (format, sink) = open(&a.frame)?;
    let axes = match (&a.x, a.x_from, a.x_to, &a.y, a.y_from, a.y_to) {
        (Some(x), Some(xf), Some(xt), Some(y), Some(yf), Some(yt)) => Some((
            crate::args::XAxis {
                name: x.clone(),
                from: xf,
                to: xt,
                points: a.x_points,
                log: a.x_log,
            },
            crate::args::YAxis {
                name: y.clone(),
                from: yf,
                to: yt,
                points: a.y_points,
                log: a.y_log,
            },
        )),
        (None, None, None, None, None, None) => None,
        _ => {
            return Err(CliError::Usage(
                "a live map needs --x, --x-from, --x-to, --y, --y-from and --y-to".into(),
            ))
        }
    };
    let axes = axes.as_ref().map(|(x, y)| PlotMapAxesRef { x, y });
    let (figure, caption) = match (&axes, &a.input) {
        (Some(axes), None) => {
            let report = crate::map::compute(&a.sail, axes.x, axes.y)?;
            let base = spec(&a.sail)?;
            let mut boundaries = live_boundaries(&base, &report.x, &report.y)?;
            let si = base.resolve()?.si_scales();
            // SI units: a k or Γ axis in its unit, the abscissa in 1/s.
            let axis_unit = |name: &str| -> (f64, String) {
                match (a.dimensional, name) {
                    (true, "gamma") => {
                        (si.gamma_s, format!("{} ({})", symbol(name), si.gamma_unit))
                    }
                    (true, "k") => (si.k_s, format!("{} ({})", symbol(name), si.k_unit)),
                    _ => (1.0, symbol(name)),
                }
            };
            let (xs, x_label) = axis_unit(&report.x.name);
            let (ys, y_label) = axis_unit(&report.y.name);
            for b in &mut boundaries {
                for p in &mut b.points {
                    *p = (p.0 * xs, p.1 * ys);
                }
            }
            let (rate, value_label) = if a.dimensional {
                (1.0 / si.t_s, "max Re λ (1/s)".to_string())
            } else {
                (1.0, "max Re λ".to_string())
            };
            let figure = MapFigure {
                xs: report.x.values.iter().map(|v| v * xs).collect(),
                ys: report.y.values.iter().map(|v| v * ys).collect(),
                values: report
                    .grid
                    .iter()
                    .map(|r| r.iter().map(|c| c.abscissa * rate).collect())
                    .collect(),
                x_label,
                y_label,
                log_x: axes.x.log,
                log_y: axes.y.log,
                value_label,
                boundaries,
            };
            let caption = format!(
                "{}; spectral abscissa; sailstab plot map",
                describe(&base.resolve()?, &[&report.x.name, &report.y.name])
            );
            (figure, caption)
        }
        (None, Some(path)) => (
            map_from_file(path)?,
            format!("spectral abscissa from {}", path.display()),
        ),
        (None, None) => {
            return Err(CliError::Usage(
                "give the map's axes (--x … --y …, as for `map`) or --input FILE".into(),
            ))
        }
        (Some(_), Some(_)) => {
            return Err(CliError::Usage(
                "--input draws the file's map: the axes' flags do not apply".into(),
            ))
        }
    };
    let w = 900;
    write(sink, format, &a.frame, (w, 720), caption, &figure)
}

struct PlotMapAxesRef<'a> {
    x: &'a crate::args::XAxis,
    y: &'a crate::args::YAxis,
}

/// The printed φ_min and k_min as curves in the map's axes, where an axis
/// is φ, φ/φ_min, k or k/k_min: x = φ_min(y) or y = k_min(x), each
/// converted to a ratio against the resolved minimum on a ratio axis.
fn live_boundaries(
    base: &SailSpec,
    x: &crate::sweep::Axis,
    y: &crate::sweep::Axis,
) -> Result<Vec<Boundary>, CliError> {
    let mut out = Vec::new();
    let at = |name: &str, v: f64| -> Option<AnySail> { base.with(name, v).ok()?.resolve().ok() };
    // (the boundary's own axis, the other one, whether own is x).
    for (own, other, own_is_x) in [(x, y, true), (y, x, false)] {
        let (label, key, ratio_of) = match own.name.as_str() {
            "phi" => ("φ_min (printed)", "phi_min", None),
            "phi_ratio" => ("φ_min (printed)", "phi_min", Some("phi_min")),
            "k" => ("k_min (printed)", "k_min", None),
            "k_ratio" => ("k_min (printed)", "k_min", Some("k_min")),
            _ => continue,
        };
        let mut points = Vec::new();
        for &v in &other.values {
            let Some(s) = at(&other.name, v) else {
                continue;
            };
            let printed = s.printed_boundaries();
            let p = if key == "phi_min" {
                printed.phi_min
            } else {
                printed.k_min
            };
            let Some(p) = p else { continue };
            let b = match ratio_of {
                Some(r) => match s.values().get(r) {
                    Some(m) if m > 0.0 => p / m,
                    _ => continue,
                },
                None => p,
            };
            points.push(if own_is_x { (b, v) } else { (v, b) });
        }
        if !points.is_empty() {
            out.push(Boundary {
                label: label.into(),
                points,
            });
        }
    }
    Ok(out)
}

/// A `map` output: CSV (`X,Y,spectral_abscissa,…,phi_min_printed,k_min_printed`)
/// or JSON (`{"x", "y", "x_values", "y_values", "spectral_abscissa": rows}`).
fn map_from_file(path: &Path) -> Result<MapFigure, CliError> {
    let text = read(path)?;
    let (xn, yn, xs, ys, values, phi, kmin) = if text.trim_start().starts_with('{') {
        let v: Value = serde_json::from_str(&text).map_err(|_| wrong_kind(path, "a map output"))?;
        let nums =
            |v: &Value| -> Option<Vec<f64>> { v.as_array()?.iter().map(|x| x.as_f64()).collect() };
        let rows = |v: &Value| -> Option<Vec<Vec<f64>>> {
            v.as_array()?
                .iter()
                .map(|r| {
                    r.as_array()
                        .map(|r| r.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
                })
                .collect()
        };
        let bad = || wrong_kind(path, "a map output");
        (
            v["x"].as_str().ok_or_else(bad)?.to_string(),
            v["y"].as_str().ok_or_else(bad)?.to_string(),
            nums(&v["x_values"]).ok_or_else(bad)?,
            nums(&v["y_values"]).ok_or_else(bad)?,
            rows(&v["spectral_abscissa"]).ok_or_else(bad)?,
            rows(&v["phi_min_printed"]),
            rows(&v["k_min_printed"]),
        )
    } else {
        let (header, data) = csv(path, &text)?;
        if header.len() < 3 || header[2] != "spectral_abscissa" {
            return Err(wrong_kind(path, "a map CSV output"));
        }
        let xc: Vec<f64> = data.iter().map(|r| r[0]).collect();
        let yc: Vec<f64> = data.iter().map(|r| r[1]).collect();
        let mut xs: Vec<f64> = Vec::new();
        for v in &xc {
            if !xs.contains(v) {
                xs.push(*v);
            }
        }
        let mut ys: Vec<f64> = Vec::new();
        for v in &yc {
            if !ys.contains(v) {
                ys.push(*v);
            }
        }
        if xs.len() * ys.len() != data.len() {
            return Err(CliError::Usage(format!(
                "--input {}: {} rows are not a {} × {} grid",
                path.display(),
                data.len(),
                xs.len(),
                ys.len()
            )));
        }
        let nx = xs.len();
        let grid = |col: usize| -> Vec<Vec<f64>> {
            data.chunks(nx)
                .map(|r| r.iter().map(|c| c[col]).collect())
                .collect()
        };
        let pi = header.iter().position(|h| h == "phi_min_printed");
        let ki = header.iter().position(|h| h == "k_min_printed");
        (
            header[0].clone(),
            header[1].clone(),
            xs,
            ys,
            grid(2),
            pi.map(grid),
            ki.map(grid),
        )
    };
    // The printed boundaries where an axis is the absolute parameter.
    let mut boundaries = Vec::new();
    if let Some(p) = &phi {
        if xn == "phi" {
            let pts = ys.iter().zip(p).map(|(y, r)| (r[0], *y)).collect();
            boundaries.push(Boundary {
                label: "φ_min (printed)".into(),
                points: pts,
            });
        } else if yn == "phi" {
            let pts = xs.iter().enumerate().map(|(i, x)| (*x, p[0][i])).collect();
            boundaries.push(Boundary {
                label: "φ_min (printed)".into(),
                points: pts,
            });
        }
    }
    if let Some(k) = &kmin {
        if yn == "k" {
            let pts = xs.iter().enumerate().map(|(i, x)| (*x, k[0][i])).collect();
            boundaries.push(Boundary {
                label: "k_min (printed)".into(),
                points: pts,
            });
        } else if xn == "k" {
            let pts = ys.iter().zip(k).map(|(y, r)| (r[0], *y)).collect();
            boundaries.push(Boundary {
                label: "k_min (printed)".into(),
                points: pts,
            });
        }
    }
    Ok(MapFigure {
        log_x: log_spaced(&xs),
        log_y: log_spaced(&ys),
        xs,
        ys,
        values,
        x_label: symbol(&xn),
        y_label: symbol(&yn),
        value_label: "max Re λ".into(),
        boundaries,
    })
}

// ---------------------------------------------------------- time, heat

/// A time series: the times and named columns.
struct Series {
    t: Vec<f64>,
    columns: Vec<(String, Vec<f64>)>,
}

impl Series {
    fn get(&self, name: &str) -> Option<&Vec<f64>> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }
}

fn time(a: &PlotSimArgs, heat: bool) -> Result<(), CliError> {
    let (format, sink) = open(&a.frame)?;
    let (series, caption) = match &a.input {
        None => {
            let (sail, run) = crate::simulate::trajectory(&a.run)?;
            let mut columns: Vec<(String, Vec<f64>)> = run
                .names
                .iter()
                .enumerate()
                .map(|(i, n)| (n.to_string(), run.column(i)))
                .collect();
            if run.heat_defined {
                columns.push(("W_gamma".into(), run.heat.clone()));
                columns.push(("r_H".into(), run.r_h()));
            }
            if a.dimensional {
                let t_s = sail.si_scales().t_s;
                for (n, v) in columns.iter_mut() {
                    if n.starts_with('v') {
                        v.iter_mut().for_each(|x| *x /= t_s);
                    }
                }
            }
            let init: Vec<String> = a.run.init.clone();
            let caption = format!(
                "{}; start: equilibrium + ({}); {}; sailstab plot {}",
                describe(&sail, &[]),
                if init.is_empty() {
                    "no offset".into()
                } else {
                    init.join(", ")
                },
                run.outcome.name(),
                if heat { "heat" } else { "time" }
            );
            let t_s = if a.dimensional {
                sail.si_scales().t_s
            } else {
                1.0
            };
            (
                Series {
                    t: run.times.iter().map(|t| t * t_s).collect(),
                    columns,
                },
                caption,
            )
        }
        Some(path) => (series_from_file(path)?, format!("from {}", path.display())),
    };
    let unit = |name: &str| -> String {
        if !a.dimensional {
            return pretty(name);
        }
        let is_angle = matches!(name.trim_start_matches('v'), "theta" | "alpha");
        let per_s = name.starts_with('v') && name.len() > 1;
        let u = match (is_angle, per_s) {
            (true, true) => "rad/s",
            (true, false) => "rad",
            (false, true) => "m/s",
            (false, false) => "m",
        };
        format!("{} ({u})", pretty(name))
    };
    let t_label = if a.dimensional { "t (s)" } else { "t" };
    let figure = if heat {
        let (Some(r), Some(w)) = (series.get("r_H"), series.get("W_gamma")) else {
            return Err(CliError::Usage(
                "no heat in this run: the model defines no dissipated power".into(),
            ));
        };
        if r.iter().any(|v| v.is_nan()) {
            return Err(CliError::Usage(
                "no heat in this run: the model defines no dissipated power".into(),
            ));
        }
        PanelsFigure {
            x: series.t.clone(),
            x_label: t_label.into(),
            log_x: false,
            panels: vec![
                Panel {
                    y_label: "r_H = W_Γ/E_L".into(),
                    curves: vec![Curve {
                        label: "r_H".into(),
                        y: r.clone(),
                    }],
                },
                Panel {
                    y_label: "W_Γ".into(),
                    curves: vec![Curve {
                        label: "W_Γ".into(),
                        y: w.clone(),
                    }],
                },
            ],
            columns: 1,
        }
    } else {
        // q on the left, q̇ on the right, one row per coordinate.
        let coords: Vec<&(String, Vec<f64>)> = series
            .columns
            .iter()
            .filter(|(n, _)| {
                !n.starts_with('v') && !matches!(n.as_str(), "W_gamma" | "E_L" | "r_H")
            })
            .collect();
        let mut panels = Vec::new();
        for (n, v) in coords {
            panels.push(Panel {
                y_label: unit(n),
                curves: vec![Curve {
                    label: n.clone(),
                    y: v.clone(),
                }],
            });
            let vn = format!("v{n}");
            if let Some(vv) = series.get(&vn) {
                panels.push(Panel {
                    y_label: unit(&vn),
                    curves: vec![Curve {
                        label: vn.clone(),
                        y: vv.clone(),
                    }],
                });
            }
        }
        PanelsFigure {
            x: series.t.clone(),
            x_label: t_label.into(),
            log_x: false,
            columns: 2,
            panels,
        }
    };
    let rows = figure.panels.len().div_ceil(figure.columns) as u32;
    write(
        sink,
        format,
        &a.frame,
        (1100, 120 + 190 * rows),
        caption,
        &figure,
    )
}

/// A state component's symbol.
fn pretty(name: &str) -> String {
    let base = |n: &str| match n {
        "theta" => "θ".to_string(),
        "xi" => "ξ".into(),
        "alpha" => "α".into(),
        "eta" => "η".into(),
        other => other.to_string(),
    };
    match name.strip_prefix('v') {
        Some(rest) if !rest.is_empty() => format!("d{}/dt", base(rest)),
        _ => base(name),
    }
}

/// A `simulate --output` time series: CSV (`t,NAME…,W_gamma,E_L,r_H`) or
/// JSON (`{"names", "t", NAME: […], …}`).
fn series_from_file(path: &Path) -> Result<Series, CliError> {
    let text = read(path)?;
    if text.trim_start().starts_with('{') {
        let v: Value =
            serde_json::from_str(&text).map_err(|_| wrong_kind(path, "a simulate time series"))?;
        let nums =
            |v: &Value| -> Option<Vec<f64>> { v.as_array()?.iter().map(|x| x.as_f64()).collect() };
        let t = nums(&v["t"]).ok_or_else(|| wrong_kind(path, "a simulate time series"))?;
        let names = v["names"]
            .as_array()
            .ok_or_else(|| wrong_kind(path, "a simulate time series"))?;
        let mut columns = Vec::new();
        for n in names.iter().filter_map(|n| n.as_str()) {
            columns.push((n.to_string(), nums(&v[n]).unwrap_or_default()));
        }
        for n in ["W_gamma", "E_L", "r_H"] {
            if let Some(c) = nums(&v[n]) {
                columns.push((n.to_string(), c));
            }
        }
        return Ok(Series { t, columns });
    }
    let (header, rows) = csv(path, &text)?;
    if header.first().map(String::as_str) != Some("t") || header.len() < 2 {
        return Err(wrong_kind(path, "a simulate time series (t,…)"));
    }
    Ok(Series {
        t: rows.iter().map(|r| r[0]).collect(),
        columns: header[1..]
            .iter()
            .enumerate()
            .map(|(i, n)| (n.clone(), rows.iter().map(|r| r[i + 1]).collect()))
            .collect(),
    })
}

// ------------------------------------------------------------ ensemble

fn ensemble(a: &PlotEnsembleArgs) -> Result<(), CliError> {
    let (format, sink) = open(&a.frame)?;
    let (doc, caption) = match &a.input {
        None => {
            let result = crate::ensemble::compute(&a.plan)?;
            (
                serde_json::to_value(&result).map_err(|e| CliError::Numerical(e.to_string()))?,
                "sailstab plot ensemble".to_string(),
            )
        }
        Some(path) => {
            let text = read(path)?;
            let v: Value = serde_json::from_str(&text)
                .map_err(|_| wrong_kind(path, "an ensemble --json output"))?;
            if !v["groups"].is_array() || !v["settings"].is_object() {
                return Err(wrong_kind(path, "an ensemble --json output"));
            }
            (v, format!("from {}", path.display()))
        }
    };
    let groups = doc["groups"].as_array().cloned().unwrap_or_default();
    if groups.is_empty() {
        return Err(CliError::Usage("the ensemble has no groups".into()));
    }
    let mut vary: Vec<String> = Vec::new();
    for g in &groups {
        let v = g["vary"].as_str().unwrap_or("?").to_string();
        if !vary.contains(&v) {
            vary.push(v);
        }
    }
    // The base point's group: params equal to the settings' base, else the
    // first group.
    let base = &doc["settings"]["base"];
    let default = groups
        .iter()
        .find(|g| &g["params"] == base)
        .unwrap_or(&groups[0]);
    let median = |g: &Value, q: &str| g["stats"][q]["p50"].as_f64();
    if a.dimensional && a.scale == ScaleArg::Paper {
        return Err(CliError::Usage(
            "--dimensional needs --scale none (the paper's rows are ratios)".into(),
        ));
    }
    let t_s = match (a.dimensional, &a.input) {
        (false, _) => None,
        (true, None) => Some(crate::sail::build(&a.plan.sail)?.si_scales().t_s),
        (true, Some(_)) => {
            let model = doc["settings"]["model"].as_str().unwrap_or("mm");
            let spec = SailSpec::new(sailstab_model::any::Model::from_name(model)?);
            Some(spec.resolve()?.si_scales().t_s)
        }
    };
    let scale_of = |q: &str| -> Result<(f64, String), CliError> {
        if a.scale == ScaleArg::None {
            return Ok(match (t_s, q.starts_with("dt_")) {
                (Some(t), true) => (1.0 / t, " (s)".to_string()),
                _ => (1.0, String::new()),
            });
        }
        let by = if q.starts_with("dt_") { "dt_x" } else { q };
        let m = median(default, by).filter(|m| *m != 0.0).ok_or_else(|| {
            CliError::Usage(format!(
                "--scale paper: no median {by} at the base point to scale by"
            ))
        })?;
        Ok((m, format!(" / {}", sailstab_plot::tick(m))))
    };
    let mut rows = Vec::new();
    let mut cells = Vec::new();
    for q in &a.rows {
        if !sailstab_sim::ensemble::QUANTITIES.contains(&q.as_str()) {
            return Err(CliError::Usage(format!(
                "--rows: '{q}' is not a quantity (they are {})",
                sailstab_sim::ensemble::QUANTITIES.join(", ")
            )));
        }
        let (s, note) = scale_of(q)?;
        rows.push(format!("{}{note}", quantity_label(q)));
        let mut row = Vec::new();
        for v in &vary {
            let boxes: Vec<BoxStat> = groups
                .iter()
                .filter(|g| g["vary"].as_str() == Some(v))
                .filter_map(|g| {
                    let st = &g["stats"][q];
                    let p = ["p5", "p25", "p50", "p75", "p95"].map(|k| st[k].as_f64());
                    if p.iter().any(|x| x.is_none()) {
                        return None;
                    }
                    Some(BoxStat {
                        index: g["index"].as_u64().unwrap_or(1) as usize,
                        p: p.map(|x| x.unwrap_or(0.0) / s),
                    })
                })
                .collect();
            row.push(boxes);
        }
        cells.push(row);
    }
    let columns: Vec<String> = vary
        .iter()
        .map(|v| {
            let vals: Vec<String> = groups
                .iter()
                .filter(|g| g["vary"].as_str() == Some(v))
                .filter_map(|g| g["value"].as_f64())
                .map(sailstab_plot::tick)
                .collect();
            match (vals.first(), vals.last()) {
                (Some(a), Some(b)) => format!("{}: {a} … {b}", symbol(v)),
                _ => symbol(v),
            }
        })
        .collect();
    let figure = BoxFigure {
        rows,
        columns,
        cells,
    };
    let (nr, nc) = (figure.rows.len() as u32, figure.columns.len() as u32);
    write(
        sink,
        format,
        &a.frame,
        (260 * nc + 90, 150 * nr + 90),
        caption,
        &figure,
    )
}

fn quantity_label(q: &str) -> String {
    match q {
        "dt_x" => "Δt x".into(),
        "dt_vx" => "Δt dx/dt".into(),
        "dt_theta" => "Δt θ".into(),
        "dt_vtheta" => "Δt dθ/dt".into(),
        "dt_r_H" => "Δt r_H".into(),
        "r_H_max" => "max r_H".into(),
        "r_H_final" => "r_H(T)".into(),
        "W_gamma" => "W_Γ".into(),
        other => other.replace("_envelope", " (fit)"),
    }
}
