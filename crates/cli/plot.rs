//! `sailstab plot`: the figures ([`sailstab_plot`]) from the documents of
//! `table`, `map`, `simulate` and `ensemble`, computed live or read back
//! from a file one of them wrote (`--input`): both paths build the figure
//! from the same document type by the same function (`*_figure`), so a
//! figure drawn from a file is the figure drawn live. The image's format
//! is its name's extension; it is written completely or not at all.

use crate::args::{
    FrameArgs, PlotCommand, PlotEigArgs, PlotEnsembleArgs, PlotMapArgs, PlotSimArgs, ScaleArg,
};
use crate::commands::Watch;
use crate::output::Sink;
use sailstab_app::axis::{AxisRequest, Spacing};
use sailstab_app::ensemble::{ensemble, EnsembleDocument, EnsembleRequest};
use sailstab_app::error::AppError;
use sailstab_app::map::{map, MapDocument, MapRequest};
use sailstab_app::optimize::{OptimizeDocument, Sense};
use sailstab_app::simulate::{simulate, Band, Sampling, Series};
use sailstab_app::table::{table, TableDocument, TableRequest};
use sailstab_app::trace::{marks, Mark};
use sailstab_app::units::{si_factor, symbol_in, symbols};
use sailstab_plot::boxes::{BoxColumn, BoxFigure, BoxStat};
use sailstab_plot::eig::{Branch, EigColumn, EigFigure, Event};
use sailstab_plot::map::{Boundary, MapFigure, Mark as MapMark};
use sailstab_plot::series::{Bins, Curve, Panel, PanelsFigure};
use sailstab_plot::{render, Figure, Frame, ImageFormat, PlotError};
use sailstab_sails::any::{AnySail, ParamValues};
use std::collections::BTreeMap;
use std::path::Path;

fn plot_error(e: PlotError) -> AppError {
    match e {
        PlotError::Data(m) => AppError::Usage(m),
        e => AppError::Numerical(e.to_string()),
    }
}

/// A figure of any kind, as `plot` draws it.
#[derive(Debug, Clone, PartialEq)]
pub enum Drawn {
    Eig(EigFigure),
    Map(MapFigure),
    Panels(PanelsFigure),
    Boxes(BoxFigure),
}

impl Drawn {
    /// Its layout at `frame` ([`sailstab_plot::inspect`]): where every
    /// text and data pixel lands, for the checks that nothing is clipped.
    pub fn inspect(&self, frame: &Frame) -> Result<sailstab_plot::inspect::Layout, PlotError> {
        use sailstab_plot::inspect::inspect;
        match self {
            Drawn::Eig(f) => inspect(frame, f),
            Drawn::Map(f) => inspect(frame, f),
            Drawn::Panels(f) => inspect(frame, f),
            Drawn::Boxes(f) => inspect(frame, f),
        }
    }

    /// The image's size in pixels when none is given.
    pub fn size(&self) -> (u32, u32) {
        match self {
            Drawn::Eig(f) => (560 * (f.columns.len() as u32).max(1), 760),
            Drawn::Map(_) => (900, 720),
            Drawn::Panels(f) => (1100, 120 + 190 * f.panels.len().div_ceil(f.columns) as u32),
            Drawn::Boxes(f) => (
                260 * f.columns.len() as u32 + 90,
                150 * f.rows.len() as u32 + 120,
            ),
        }
    }
}

/// The figure the command asks for and its caption, live or from its
/// `--input` file.
pub fn figure(c: &PlotCommand) -> Result<(Drawn, String), AppError> {
    Ok(match c {
        PlotCommand::Eig(a) => {
            let (f, caption) = eig(a)?;
            (Drawn::Eig(f), caption)
        }
        PlotCommand::Map(a) => {
            let (f, caption) = map_plot(a)?;
            (Drawn::Map(f), caption)
        }
        PlotCommand::Time(a) => {
            let (f, caption) = time(a, false)?;
            (Drawn::Panels(f), caption)
        }
        PlotCommand::Heat(a) => {
            let (f, caption) = time(a, true)?;
            (Drawn::Panels(f), caption)
        }
        PlotCommand::Ensemble(a) => {
            let (f, caption) = ensemble_plot(a)?;
            (Drawn::Boxes(f), caption)
        }
    })
}

/// Runs `sailstab plot …`: the image's name checked first, then the
/// figure made and written.
pub fn run(c: &PlotCommand) -> Result<(), AppError> {
    let frame = match c {
        PlotCommand::Eig(a) => &a.frame,
        PlotCommand::Map(a) => &a.frame,
        PlotCommand::Time(a) | PlotCommand::Heat(a) => &a.frame,
        PlotCommand::Ensemble(a) => &a.frame,
    };
    let (format, sink) = open(frame)?;
    let (drawn, caption) = figure(c)?;
    let size = drawn.size();
    match &drawn {
        Drawn::Eig(f) => write(sink, format, frame, size, caption, f),
        Drawn::Map(f) => write(sink, format, frame, size, caption, f),
        Drawn::Panels(f) => write(sink, format, frame, size, caption, f),
        Drawn::Boxes(f) => write(sink, format, frame, size, caption, f),
    }
}

/// The format from the name, the sink checked, before any work.
fn open(frame: &FrameArgs) -> Result<(ImageFormat, Sink), AppError> {
    let format = ImageFormat::from_path(&frame.output).ok_or_else(|| {
        AppError::Usage(format!(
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
) -> Result<(), AppError> {
    let f = Frame {
        width: frame.width.unwrap_or(size.0),
        height: frame.height.unwrap_or(size.1),
        format,
        caption,
    };
    let bytes = render(&f, figure).map_err(plot_error)?;
    sink.write(|w| w.write_all(&bytes))
}

/// "MM sail: δ₀ = 0.1, ε = 0.1, …" from the resolved values and their
/// symbols, leaving out the swept ones (`skip`; a swept ratio's absolute
/// value too).
fn describe(
    model: &str,
    params: &ParamValues,
    sym: &BTreeMap<String, String>,
    skip: &[&str],
) -> String {
    let swept =
        |n: &str| skip.contains(&n) || skip.iter().any(|s| s.strip_suffix("_ratio") == Some(n));
    let v: Vec<String> = params
        .0
        .iter()
        .filter(|(n, _)| !swept(n) && !n.ends_with("_min") && !n.ends_with("_printed"))
        .filter_map(|(n, v)| {
            v.map(|v| format!("{} = {}", symbol_in(sym, n), sailstab_plot::tick(v)))
        })
        .collect();
    format!("{} sail: {}", model.to_uppercase(), v.join(", "))
}

fn read(path: &Path) -> Result<String, AppError> {
    std::fs::read_to_string(path)
        .map_err(|e| AppError::Usage(format!("--input {}: {e}", path.display())))
}

/// Refuses a flag that `--input` makes meaningless: the file holds its own
/// sail and settings.
fn file_brings_its_own(flag: Option<String>, what: &str) -> Result<(), AppError> {
    match flag {
        Some(f) => Err(AppError::Usage(format!(
            "--input draws the file's {what}: {f} does not apply (the file holds its own sail and settings)"
        ))),
        None => Ok(()),
    }
}

fn wrong_kind(path: &Path, what: &str, why: impl std::fmt::Display) -> AppError {
    AppError::Usage(format!(
        "--input {}: not {what} ({why}; see `sailstab plot --help`)",
        path.display()
    ))
}

fn is_json(text: &str) -> bool {
    text.trim_start().starts_with('{')
}

// ---------------------------------------------------------------- eig

/// One column of Fig. 3: a table, the events to mark on it, and the title
/// to use where the table does not say what it is of.
pub struct EigSource {
    pub table: TableDocument,
    pub marks: Vec<Mark>,
    pub fallback_title: String,
}

/// A column's title: k/k_min where several columns compare it, else the
/// sail's parameters, else the fallback (a CSV file's name).
fn column_title(s: &EigSource, several: bool) -> String {
    let t = &s.table;
    let (k, k_min) = (t.params.get("k"), t.params.get("k_min"));
    match (several, k.zip(k_min)) {
        _ if t.params.0.is_empty() => s.fallback_title.clone(),
        (true, Some((k, m))) if t.over != "k" && t.over != "k_ratio" && m > 0.0 => {
            format!("k/k_min = {}", sailstab_plot::tick(k / m))
        }
        _ => describe(&t.model, &t.params, &t.symbols, &[&t.over]),
    }
}

/// Fig. 3 from its columns' tables.
pub fn eig_figure(sources: &[EigSource]) -> EigFigure {
    let several = sources.len() > 1;
    let columns = sources
        .iter()
        .map(|s| {
            let t = &s.table.tracked;
            EigColumn {
                title: column_title(s, several),
                x: t.values.clone(),
                branches: t
                    .branches
                    .iter()
                    .enumerate()
                    .map(|(i, b)| Branch {
                        label: format!("λ{}", i + 1),
                        re: b.iter().map(|z| z.re).collect(),
                        im: b.iter().map(|z| z.im).collect(),
                    })
                    .collect(),
                events: s
                    .marks
                    .iter()
                    .map(|m| Event {
                        x: m.value,
                        kind: m.kind.clone(),
                    })
                    .collect(),
            }
        })
        .collect();
    let first = sources.first().map(|s| &s.table);
    let over = first.map_or(String::new(), |t| t.over.clone());
    let no_symbols = BTreeMap::new();
    let sym = first.map_or(&no_symbols, |t| &t.symbols);
    let units = first.and_then(|t| t.units.as_ref());
    let x_unit = units
        .and_then(|u| u.x.as_deref())
        .map_or(String::new(), |u| format!(" ({u})"));
    let (re_label, im_label) = match units {
        Some(_) => ("Re λ (1/s)".to_string(), "Im λ (rad/s)".to_string()),
        None => ("Re λ".into(), "Im λ".into()),
    };
    EigFigure {
        columns,
        x_label: format!("{}{x_unit}", symbol_in(sym, &over)),
        log_x: sources.iter().all(|s| s.table.spacing.is_log()),
        re_label,
        im_label,
    }
}

/// The default sweep of `plot eig`: Γ from 1e-4 to 1, log, 1000 points.
const EIG_POINTS: usize = 1000;
const EIG_GAMMA: (f64, f64) = (1e-4, 1.0);
/// Fig. 3's columns: k/k_min = 1.1, 4.6869, 33.717.
const FIG3_K_RATIOS: [f64; 3] = [1.1, 4.6869, 33.717];

fn eig(a: &PlotEigArgs) -> Result<(EigFigure, String), AppError> {
    if a.input.is_empty() {
        let sources = eig_live(a)?;
        let t = &sources[0].table;
        let x = &t.tracked.values;
        // One column's title is the sail and its parameters already: the
        // caption does not repeat them.
        let sail = if sources.len() > 1 {
            let skip = [t.over.as_str(), "k", "k_ratio"];
            format!("{}; ", describe(&t.model, &t.params, &t.symbols, &skip))
        } else {
            String::new()
        };
        let caption = format!(
            "{sail}{} from {} to {}{}; sailstab plot eig{}",
            symbol_in(&t.symbols, &t.over),
            x.first().copied().unwrap_or(f64::NAN),
            x.last().copied().unwrap_or(f64::NAN),
            if t.spacing.is_log() { " (log)" } else { "" },
            t.units.as_ref().map_or(String::new(), |u| format!(
                "; SI units from Appendix C (t_s = {:.4e} s)",
                u.t_s
            ))
        );
        return Ok((eig_figure(&sources), caption));
    }
    file_brings_its_own(a.sail.named(), "tables")?;
    if a.x.named() {
        return Err(AppError::Usage(
            "--input draws the files' data: --x, --x-from, --x-to and --x-points do not apply"
                .into(),
        ));
    }
    if a.k_ratios.is_some() {
        return Err(AppError::Usage(
            "--input draws the files' data: --k-ratios does not apply".into(),
        ));
    }
    let spacing = if a.x.log {
        Spacing::Log
    } else {
        Spacing::Linear
    };
    let sources = a
        .input
        .iter()
        .map(|p| eig_source_from_file(p, spacing))
        .collect::<Result<Vec<_>, _>>()?;
    let names: Vec<String> = a.input.iter().map(|p| p.display().to_string()).collect();
    Ok((eig_figure(&sources), format!("from {}", names.join(", "))))
}

/// The live columns: a table per k/k_min (Fig. 3's by default), its events
/// marked.
pub fn eig_live(a: &PlotEigArgs) -> Result<Vec<EigSource>, AppError> {
    let sail = a.sail.request()?;
    let name = a.x.name.clone().unwrap_or_else(|| "gamma".into());
    let (from, to, default_range) = match (a.x.from, a.x.to) {
        (Some(f), Some(t)) => (f, t, false),
        (None, None) if name == "gamma" => (EIG_GAMMA.0, EIG_GAMMA.1, true),
        (None, None) => {
            return Err(AppError::Usage(format!(
                "--x {name}: give --x-from and --x-to (the default range is Γ's)"
            )))
        }
        _ => return Err(AppError::Usage("give both --x-from and --x-to".into())),
    };
    let x = AxisRequest {
        name: name.clone(),
        from,
        to,
        points: a.x.points.unwrap_or(EIG_POINTS),
        spacing: if a.x.log || default_range {
            Spacing::Log
        } else {
            Spacing::Linear
        },
    };
    let over = sailstab_sails::any::canonical_name(&name);
    let k_given = sail.sets("k").is_some();
    let ratios: Vec<Option<f64>> = match &a.k_ratios {
        Some(_) if k_given => {
            return Err(AppError::Usage(
                "--k-ratios conflicts with --k and --k-ratio: give one".into(),
            ))
        }
        Some(r) => r.iter().map(|v| Some(*v)).collect(),
        None if k_given
            || over == "k"
            || over == "k_ratio"
            || sail.spec().param("k_ratio").is_none() =>
        {
            vec![None]
        }
        None => FIG3_K_RATIOS.map(Some).to_vec(),
    };
    let watch = Watch::new();
    let mut sources = Vec::new();
    for r in &ratios {
        let col = match r {
            Some(v) => {
                let mut given = a.sail.given();
                given.push(("k_ratio".into(), *v));
                with_given(a, given)?
            }
            None => sail.clone(),
        };
        let req = TableRequest::new(col.clone(), &x, false)?;
        let mut doc = table(&req, &watch.work())?;
        if let Some(line) = doc.failure_summary() {
            eprintln!("sailstab: {line}");
        }
        // The events are marks on the figure: where one cannot be refined
        // the figure is drawn without them, and says so on stderr.
        let mut found = match marks(col.spec(), &req.x.name, &doc.tracked) {
            Ok(m) => m,
            Err(e) => {
                let which = r.map_or("the".to_string(), |v| format!("the k/k_min = {v}"));
                eprintln!("sailstab: {which} column is drawn without its events: {e}");
                Vec::new()
            }
        };
        if a.dimensional {
            let factor = doc.to_si(&col.sail()?);
            for m in &mut found {
                m.value *= factor;
            }
        }
        sources.push(EigSource {
            table: doc,
            marks: found,
            fallback_title: String::new(),
        });
    }
    Ok(sources)
}

/// The sail of the flags with `given` in place of their values.
fn with_given(
    a: &PlotEigArgs,
    given: Vec<(String, f64)>,
) -> Result<sailstab_app::sail::SailRequest, AppError> {
    sailstab_app::sail::SailRequest::new(
        a.sail.model.as_deref(),
        a.sail.preset.as_deref(),
        a.sail.design.as_deref(),
        given,
    )
}

/// One column from a `table` output: JSON ([`TableDocument`]) or CSV
/// (`NAME,re1,im1,…`, drawn with the spacing `--x-log` says).
pub fn eig_source_from_file(path: &Path, spacing: Spacing) -> Result<EigSource, AppError> {
    let text = read(path)?;
    let table = if is_json(&text) {
        serde_json::from_str::<TableDocument>(&text)
            .map_err(|e| wrong_kind(path, "a table JSON output", e))?
    } else {
        TableDocument::read_csv(&text, spacing)
            .map_err(|e| wrong_kind(path, "a table CSV output", e))?
    };
    Ok(EigSource {
        table,
        marks: Vec::new(),
        fallback_title: path
            .file_stem()
            .map_or("input".into(), |s| s.to_string_lossy().into_owned()),
    })
}

// ---------------------------------------------------------------- map

/// The printed φ_min and k_min as curves in the map's axes, where an axis
/// is φ, φ/φ_min, k or k/k_min: x = φ_min(y) or y = k_min(x), each
/// converted to a ratio against the first-principles minimum on a ratio
/// axis (the document's cells hold both). The printed φ_min does not
/// depend on φ, nor k_min on k: each is read at the axis' first value.
fn boundaries(doc: &MapDocument) -> Vec<Boundary> {
    let mut out = Vec::new();
    for own_is_x in [true, false] {
        let (own, other) = if own_is_x {
            (&doc.x, &doc.y)
        } else {
            (&doc.y, &doc.x)
        };
        let (label, phi, ratio) = match own.name.as_str() {
            "phi" => ("φ_min (printed)", true, false),
            "phi_ratio" => ("φ_min (printed)", true, true),
            "k" => ("k_min (printed)", false, false),
            "k_ratio" => ("k_min (printed)", false, true),
            _ => continue,
        };
        let mut points = Vec::new();
        for (j, &v) in other.values.iter().enumerate() {
            let cell = if own_is_x {
                doc.grid.get(j).and_then(|r| r.first())
            } else {
                doc.grid.first().and_then(|r| r.get(j))
            };
            let Some(c) = cell else { continue };
            let (printed, resolved) = if phi {
                (c.phi_min, c.resolved_phi_min)
            } else {
                (c.k_min, c.resolved_k_min)
            };
            let Some(p) = printed else { continue };
            let b = match (ratio, resolved) {
                (false, _) => p,
                (true, Some(m)) if m > 0.0 => p / m,
                (true, _) => continue,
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
    out
}

/// A map figure from its document; `si`: the sail whose SI units the axes
/// (a k or Γ axis) and the abscissa (1/s) take; `marks` in the document's
/// units.
/// The map's figure; `abscissa(x, y)` (the doc's units), where the sail is
/// at hand, locates each crossing of the stability boundary on its cell
/// edge by bisection, else the crossings are interpolated linearly (in
/// the axis' own scale).
pub fn map_figure(
    doc: &MapDocument,
    si: Option<&AnySail>,
    marks: &[MapMark],
    abscissa: Option<&dyn Fn(f64, f64) -> f64>,
) -> MapFigure {
    let axis_unit = |name: &str| -> (f64, String) {
        let s = symbol_in(&doc.symbols, name);
        match si.and_then(|sail| si_factor(sail, name)) {
            Some((f, u)) => (f, format!("{s} ({u})")),
            None => (1.0, s),
        }
    };
    let (xs, x_label) = axis_unit(&doc.x.name);
    let (ys, y_label) = axis_unit(&doc.y.name);
    let mut bounds = boundaries(doc);
    for b in &mut bounds {
        for p in &mut b.points {
            *p = (p.0 * xs, p.1 * ys);
        }
    }
    let (rate, value_label) = match si {
        Some(s) => (1.0 / s.si_scales().t_s, "max Re λ (1/s)".to_string()),
        None => (1.0, "max Re λ".to_string()),
    };
    let values: Vec<Vec<f64>> = doc
        .grid
        .iter()
        .map(|r| r.iter().map(|c| c.abscissa).collect())
        .collect();
    let (gx, gy) = (&doc.x.values, &doc.y.values);
    let (lx, ly) = (doc.x.spacing.is_log(), doc.y.spacing.is_log());
    let lerp = |a: f64, b: f64, t: f64, log: bool| {
        if log && a > 0.0 && b > 0.0 {
            (a.ln() + t * (b.ln() - a.ln())).exp()
        } else {
            a + t * (b - a)
        }
    };
    let contour = sailstab_plot::contour::zero_segments(&values, |a, b, va, vb| {
        let t = va / (va - vb);
        let (x, y) = (lerp(gx[a.0], gx[b.0], t, lx), lerp(gy[a.1], gy[b.1], t, ly));
        let (x, y) = match abscissa {
            // To 1e-4 of the cell's edge: below a pixel.
            Some(f) if a.1 == b.1 => (
                sailstab_plot::contour::bisect(|x| f(x, gy[a.1]), gx[a.0], gx[b.0], 1e-4),
                y,
            ),
            Some(f) => (
                x,
                sailstab_plot::contour::bisect(|y| f(gx[a.0], y), gy[a.1], gy[b.1], 1e-4),
            ),
            None => (x, y),
        };
        (x * xs, y * ys)
    });
    MapFigure {
        xs: doc.x.values.iter().map(|v| v * xs).collect(),
        ys: doc.y.values.iter().map(|v| v * ys).collect(),
        values: doc
            .grid
            .iter()
            .map(|r| r.iter().map(|c| c.abscissa * rate).collect())
            .collect(),
        x_label,
        y_label,
        log_x: doc.x.spacing.is_log(),
        log_y: doc.y.spacing.is_log(),
        value_label,
        boundaries: bounds,
        marks: marks
            .iter()
            .map(|m| MapMark {
                label: m.label.clone(),
                x: m.x * xs,
                y: m.y * ys,
            })
            .collect(),
        contour,
    }
}

/// The optimum of an `optimize` document in the map's axes, labelled by
/// what it is; an error if the document lacks one of the axes' parameters.
pub fn optimum_mark(doc: &OptimizeDocument, x: &str, y: &str) -> Result<MapMark, String> {
    let value = |name: &str| -> Result<f64, String> {
        let ratio = |abs: &str, min: &str| Some(doc.params.get(abs)? / doc.params.get(min)?);
        doc.optimum
            .params
            .get(name)
            .copied()
            .or_else(|| doc.params.get(name))
            .or_else(|| match name {
                "k_ratio" => ratio("k", "k_min"),
                "phi_ratio" => ratio("phi", "phi_min"),
                _ => None,
            })
            .ok_or_else(|| {
                let varied: Vec<&str> = doc.vary.iter().map(|v| v.name.as_str()).collect();
                format!(
                    "the optimum has no value of {name} (it varied {}, on the {} sail)",
                    varied.join(", "),
                    doc.model
                )
            })
    };
    let what = match doc.sense {
        Sense::Minimize => "fastest decay",
        Sense::Maximize => "slowest decay",
    };
    Ok(MapMark {
        label: format!(
            "{what}: max Re λ = {}",
            sailstab_plot::tick(doc.optimum.value)
        ),
        x: value(x)?,
        y: value(y)?,
    })
}

/// The default number of points per axis of `plot map`.
const MAP_POINTS: usize = 201;
/// Time bins of a live run's ranges: several per pixel column at any
/// width up to 4000 pixels.
const BANDS: usize = 8192;

fn map_plot(a: &PlotMapArgs) -> Result<(MapFigure, String), AppError> {
    let named = |x: &crate::args::XAxis, y: &crate::args::YAxis| x.named() || y.named();
    match &a.input {
        Some(path) => {
            if named(&a.x, &a.y) {
                return Err(AppError::Usage(
                    "--input draws the file's map: the axes' flags do not apply (but --x-log \
                     and --y-log, for a CSV file)"
                        .into(),
                ));
            }
            file_brings_its_own(a.sail.named(), "map")?;
            let doc = map_from_file(path, a.x.log, a.y.log)?;
            let marks = map_marks(a, &doc)?;
            Ok((
                map_figure(&doc, None, &marks, None),
                format!("spectral abscissa from {}", path.display()),
            ))
        }
        None => {
            if !named(&a.x, &a.y) {
                return Err(AppError::Usage(
                    "give the map's axes (--x … --y …, as for `map`) or --input FILE".into(),
                ));
            }
            let (x, y) = (a.x.request(MAP_POINTS), a.y.request(MAP_POINTS));
            let (x, y) = match (x, y) {
                (Ok(x), Ok(y)) => (x, y),
                _ => {
                    return Err(AppError::Usage(
                        "a live map needs --x, --x-from, --x-to, --y, --y-from and --y-to".into(),
                    ))
                }
            };
            // The figure draws the abscissa: no root counts.
            let r = MapRequest {
                counted: false,
                ..MapRequest::new(a.sail.request()?, &x, &y)?
            };
            let doc = map(&r, &Watch::new().work())?;
            if let Some(line) = doc.failure_summary() {
                eprintln!(
                    "sailstab: {}",
                    line.replace(
                        "their cells are blank, their rows say why",
                        "their cells grey"
                    )
                );
            }
            let sail = r.sail.sail()?;
            let caption = format!(
                "{}; spectral abscissa; sailstab plot map",
                describe(
                    &doc.model,
                    &doc.params,
                    &doc.symbols,
                    &[&doc.x.name, &doc.y.name]
                )
            );
            let marks = map_marks(a, &doc)?;
            let base = r.sail.spec();
            let at = |x: f64, y: f64| {
                sailstab_app::map::abscissa_at(base, (&doc.x.name, x), (&doc.y.name, y))
                    .unwrap_or(f64::NAN)
            };
            Ok((
                map_figure(&doc, a.dimensional.then_some(&sail), &marks, Some(&at)),
                caption,
            ))
        }
    }
}

/// The marks `--mark` and `--mark-at` ask for, each inside the map.
fn map_marks(a: &PlotMapArgs, doc: &MapDocument) -> Result<Vec<MapMark>, AppError> {
    let mut marks = Vec::new();
    for path in &a.mark {
        let text = read(path)?;
        let o: OptimizeDocument = serde_json::from_str(&text).map_err(|e| {
            AppError::Usage(format!(
                "--mark {}: not an optimize --json output ({e})",
                path.display()
            ))
        })?;
        let m = optimum_mark(&o, &doc.x.name, &doc.y.name)
            .map_err(|e| AppError::Usage(format!("--mark {}: {e}", path.display())))?;
        marks.push(m);
    }
    for (x, y, label) in &a.mark_at {
        let (x, y) = (*x, *y);
        marks.push(MapMark {
            label: label.clone().unwrap_or_else(|| {
                format!("{}, {}", sailstab_plot::tick(x), sailstab_plot::tick(y))
            }),
            x,
            y,
        });
    }
    let inside = |v: f64, axis: &[f64]| {
        let (lo, hi) = axis
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &w| {
                (a.min(w), b.max(w))
            });
        v >= lo && v <= hi
    };
    for m in &marks {
        if !(inside(m.x, &doc.x.values) && inside(m.y, &doc.y.values)) {
            return Err(AppError::Usage(format!(
                "--mark: the point {} = {}, {} = {} lies outside the map",
                doc.x.name, m.x, doc.y.name, m.y
            )));
        }
    }
    Ok(marks)
}

/// A `map` output: JSON ([`MapDocument`]) or CSV (drawn with the spacing
/// `--x-log`, `--y-log` say).
pub fn map_from_file(path: &Path, x_log: bool, y_log: bool) -> Result<MapDocument, AppError> {
    let text = read(path)?;
    let spacing = |log: bool| if log { Spacing::Log } else { Spacing::Linear };
    if is_json(&text) {
        serde_json::from_str(&text).map_err(|e| wrong_kind(path, "a map output", e))
    } else {
        MapDocument::read_csv(&text, spacing(x_log), spacing(y_log))
            .map_err(|e| wrong_kind(path, "a map output", e))
    }
}

// ---------------------------------------------------------- time, heat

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

/// Fig. 4 (`heat`: Fig. 5) from a time series and, where the run gives
/// them, its quantities' ranges in fine time bins (`bands`, by column name;
/// each curve is then drawn from the run itself, not its samples); `si`:
/// SI units from the time, length and energy units (s, m, J): t in s,
/// lengths in m, velocities per s and W_Γ in J.
pub fn time_figure(
    series: &Series,
    bands: &[(String, Band)],
    heat: bool,
    si: Option<(f64, f64, f64)>,
) -> Result<PanelsFigure, AppError> {
    let t_s = si.map(|s| s.0);
    let l_s = si.map_or(1.0, |s| s.1);
    let scale = t_s.unwrap_or(1.0);
    let x: Vec<f64> = series.t.iter().map(|t| t * scale).collect();
    // `name`'s bins, its values times `f`.
    let bins = |name: &str, f: f64| {
        let (_, b) = bands.iter().find(|(n, _)| n == name)?;
        Some(Bins {
            x0: b.t0 * scale,
            x1: b.t1 * scale,
            lo: b.lo.iter().map(|v| v * f).collect(),
            hi: b.hi.iter().map(|v| v * f).collect(),
        })
    };
    let x_label = if t_s.is_some() { "t (s)" } else { "t" }.to_string();
    if heat {
        let e = series.energies.as_ref().ok_or_else(|| {
            AppError::Usage("no heat in this run: the model defines no dissipated power".into())
        })?;
        let panel = |label: &str, curve: &str, y: &[f64], column: &str, f: f64| Panel {
            y_label: label.into(),
            curves: vec![Curve {
                label: curve.into(),
                y: y.iter().map(|v| v * f).collect(),
                bins: bins(column, f),
            }],
        };
        let (joule, w_label) = match si {
            Some((_, _, e)) => (e, "W_Γ (J)"),
            None => (1.0, "W_Γ"),
        };
        return Ok(PanelsFigure {
            x,
            x_label,
            log_x: false,
            panels: vec![
                panel("r_H = W_Γ/E_L", "r_H", &e.r_h, "r_H", 1.0),
                panel(w_label, "W_Γ", &e.w_gamma, "W_gamma", joule),
            ],
            columns: 1,
        });
    }
    let label = |name: &str| -> String {
        if t_s.is_none() {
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
    let factor = |name: &str| {
        let is_angle = matches!(name.trim_start_matches('v'), "theta" | "alpha");
        let per_s = name.starts_with('v') && name.len() > 1;
        let length = if is_angle { 1.0 } else { l_s };
        if per_s {
            length / scale
        } else {
            length
        }
    };
    let column = |name: &str| -> Option<Vec<f64>> {
        let f = factor(name);
        Some(series.get(name)?.iter().map(|v| v * f).collect())
    };
    // q on the left, q̇ on the right, one row per coordinate.
    let mut panels = Vec::new();
    for n in series.names.iter().filter(|n| !n.starts_with('v')) {
        for name in [n.clone(), format!("v{n}")] {
            if let Some(y) = column(&name) {
                panels.push(Panel {
                    y_label: label(&name),
                    curves: vec![Curve {
                        label: name.clone(),
                        y,
                        bins: bins(&name, factor(&name)),
                    }],
                });
            }
        }
    }
    Ok(PanelsFigure {
        x,
        x_label,
        log_x: false,
        columns: 2,
        panels,
    })
}

fn time(a: &PlotSimArgs, heat: bool) -> Result<(PanelsFigure, String), AppError> {
    let what = if heat { "heat" } else { "time" };
    match &a.input {
        Some(path) => {
            file_brings_its_own(a.run.named(), "time series")?;
            let series = series_from_file(path)?;
            // The file does not say its sail: its samples say how finely
            // they follow the fastest oscillation.
            let aliased = series
                .samples_per_oscillation()
                .filter(|v| *v < Sampling::ENOUGH);
            if let Some(v) = aliased {
                eprintln!(
                    "sailstab: warning: {}: about {v:.1} samples per oscillation (from the \
                     turning points of its samples), fewer than {}: drawn through its samples \
                     it aliases (a live `plot time` reads the run itself)",
                    path.display(),
                    Sampling::ENOUGH
                );
            }
            Ok((
                time_figure(&series, &[], heat, None)?,
                format!(
                    "from {} (sampled: {} samples joined by straight lines{})",
                    path.display(),
                    series.t.len(),
                    aliased.map_or(String::new(), |v| format!(
                        "; aliased: about {v:.1} samples per oscillation"
                    ))
                ),
            ))
        }
        None => {
            let mut r = a.run.request()?;
            r.bands = BANDS;
            if r.offsets.iter().all(|o| *o == 0.0) {
                eprintln!(
                    "sailstab: no --init offset: the figure is the equilibrium's own motion \
                     (the paper's Figs. 4–5 start from --init x=0.5 --init theta=0.35 \
                     --init vx=0.15 --init vtheta=0.15)"
                );
            }
            let doc = simulate(&r)?;
            let si = a.dimensional.then(|| {
                let u = r.resolved.si_scales();
                (u.t_s, u.l_s, u.m_s * u.l_s * u.l_s / (u.t_s * u.t_s))
            });
            let init: Vec<String> = a.run.init.iter().map(|(n, v)| format!("{n}={v}")).collect();
            let units = if si.is_some() {
                "SI units from Appendix C's nominal sail"
            } else {
                "non-dimensional (Appendix C scales)"
            };
            let caption = format!(
                "{}; start: equilibrium + ({}); {}; {units}; sailstab plot {what}",
                describe(&doc.model, &doc.params, &symbols(&r.resolved), &[]),
                if init.is_empty() {
                    "no offset".into()
                } else {
                    init.join(", ")
                },
                doc.outcome.name(),
            );
            Ok((time_figure(&doc.series, &doc.bands, heat, si)?, caption))
        }
    }
}

/// A `simulate --output` time series ([`Series::read`]).
pub fn series_from_file(path: &Path) -> Result<Series, AppError> {
    Series::read(&read(path)?).map_err(|e| wrong_kind(path, "a simulate time series", e))
}

// ------------------------------------------------------------ ensemble

fn quantity_label(q: &str) -> String {
    match q {
        "dt_x" => "Δt_x".into(),
        "dt_vx" => "Δt_{dx/dt}".into(),
        "dt_theta" => "Δt_θ".into(),
        "dt_vtheta" => "Δt_{dθ/dt}".into(),
        "dt_r_H" => "Δt_{r_H}".into(),
        "r_H_max" => "max r_H".into(),
        "r_H_final" => "r_H(T)".into(),
        "W_gamma" => "W_Γ".into(),
        other => other.replace("_envelope", " (fit)"),
    }
}

/// What `plot ensemble` can check before any trajectory runs: `rows`
/// among the ensemble's `quantities`, and `--dimensional` only unscaled.
fn check_rows(
    rows: &[String],
    quantities: &[String],
    scale: ScaleArg,
    dimensional: bool,
) -> Result<(), AppError> {
    if dimensional && scale == ScaleArg::Paper {
        return Err(AppError::Usage(
            "--dimensional needs --scale none (the paper's rows are ratios)".into(),
        ));
    }
    if let Some(q) = rows.iter().find(|q| !quantities.contains(q)) {
        return Err(AppError::Usage(format!(
            "--rows: '{q}' is not a quantity of this ensemble (they are {})",
            quantities.join(", ")
        )));
    }
    Ok(())
}

/// Figs. 6–7 from an ensemble's document: the `rows` quantities, scaled as
/// the paper does or not, each box at its parameter's value (a log axis
/// where the values were spaced in the logarithm); `dimensional` (with no
/// scaling): damping times in s, in the units of the sail the document's
/// settings describe. Also the caption's sentence on the scales, and the
/// warnings for rows that could not be scaled (drawn unscaled).
pub fn box_figure(
    doc: &EnsembleDocument,
    rows: &[String],
    scale: ScaleArg,
    dimensional: bool,
) -> Result<(BoxFigure, String, Vec<String>), AppError> {
    let result = &doc.0;
    let groups = &result.groups;
    if groups.is_empty() {
        return Err(AppError::Usage("the ensemble has no groups".into()));
    }
    check_rows(rows, &result.quantities, scale, dimensional)?;
    let mut vary: Vec<&str> = Vec::new();
    for g in groups {
        if !vary.contains(&g.vary.as_str()) {
            vary.push(&g.vary);
        }
    }
    // The base point's group: params equal to the settings' base, else the
    // first group, named as such (the base point itself was not run).
    let (base, at, off) = match groups.iter().find(|g| g.params == result.settings.base) {
        Some(g) => (g, "at the base point".to_string(), ""),
        None => {
            let g = &groups[0];
            let v = sailstab_plot::significant(g.value, 3);
            let at = format!("in the group {} = {v}", g.vary);
            (g, at, " (no group is at the base point)")
        }
    };
    // "at the base point = 104", "in the group gamma = 0.0200 is 99.7".
    let is = if off.is_empty() { "=" } else { "is" };
    // The sail the settings describe (a design by its text) gives the
    // units and the symbols.
    let base_sail = EnsembleRequest::from_settings(&result.settings)?
        .plan
        .base_spec()?
        .resolve()?;
    let sym = symbols(&base_sail);
    let t_s = dimensional.then(|| base_sail.si_scales().t_s);
    let median = |q: &str| base.stats.get(q).and_then(|s| s.p50);
    let mut warnings = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    let mut scale_of = |q: &str| -> (f64, String) {
        if scale == ScaleArg::None {
            return match (t_s, q.starts_with("dt_")) {
                (Some(t), true) => (1.0 / t, " (s)".to_string()),
                _ => (1.0, String::new()),
            };
        }
        let by = if q.starts_with("dt_") { "dt_x" } else { q };
        match median(by).filter(|m| m.is_finite() && *m != 0.0) {
            Some(m) => {
                let m3 = sailstab_plot::significant(m, 3);
                let note = format!(
                    "median {} {at} {is} {m3}",
                    sailstab_plot::text::unicode(&quantity_label(by))
                );
                if !notes.contains(&note) {
                    notes.push(note);
                }
                (m, format!(" / {m3}"))
            }
            None => {
                warnings.push(format!(
                    "--scale paper: no median {by} {at} (every trajectory there flagged), so \
                     the {} row is drawn unscaled; --scale none draws every row so",
                    quantity_label(q)
                ));
                (1.0, " (unscaled)".to_string())
            }
        }
    };
    let mut labels = Vec::new();
    let mut cells = Vec::new();
    for q in rows {
        let (s, note) = scale_of(q);
        labels.push(format!("{}{note}", quantity_label(q)));
        let row = vary
            .iter()
            .map(|v| {
                groups
                    .iter()
                    .filter(|g| g.vary == *v)
                    .filter_map(|g| {
                        let st = g.stats.get(q)?;
                        let p = [st.p5?, st.p25?, st.p50?, st.p75?, st.p95?];
                        Some(BoxStat {
                            x: g.value,
                            p: p.map(|x| x / s),
                        })
                    })
                    .collect()
            })
            .collect();
        cells.push(row);
    }
    let columns = vary
        .iter()
        .map(|v| BoxColumn {
            symbol: symbol_in(&sym, v),
            log: result
                .settings
                .vary
                .iter()
                .any(|w| w.name == *v && w.spacing == sailstab_model::grid::Spacing::Log),
        })
        .collect();
    let caption = if notes.is_empty() {
        String::new()
    } else {
        format!("rows divided by the {}{off}", notes.join(", the "))
    };
    Ok((
        BoxFigure {
            rows: labels,
            columns,
            cells,
        },
        caption,
        warnings,
    ))
}

fn ensemble_plot(a: &PlotEnsembleArgs) -> Result<(BoxFigure, String), AppError> {
    let (doc, source) = match &a.input {
        None => {
            let r = a.plan.request()?;
            check_rows(
                &a.rows,
                &r.plan.quantities().names(),
                a.scale,
                a.dimensional,
            )?;
            (
                ensemble(&r, &Watch::new().work())?,
                "sailstab plot ensemble".to_string(),
            )
        }
        Some(path) => {
            file_brings_its_own(a.plan.named(), "ensemble")?;
            (
                ensemble_from_file(path)?,
                format!("from {}", path.display()),
            )
        }
    };
    let (figure, scales, warnings) = box_figure(&doc, &a.rows, a.scale, a.dimensional)?;
    for w in warnings {
        eprintln!("sailstab: {w}");
    }
    let caption = if scales.is_empty() {
        source
    } else {
        format!("{scales}; {source}")
    };
    Ok((figure, caption))
}

/// An `ensemble --json` output ([`EnsembleDocument`]).
pub fn ensemble_from_file(path: &Path) -> Result<EnsembleDocument, AppError> {
    serde_json::from_str(&read(path)?).map_err(|e| wrong_kind(path, "an ensemble --json output", e))
}
