//! The stability map (`plot map`): the spectral abscissa over two
//! parameters, its zero contour, the printed φ_min and k_min, and marks.

use super::{
    describe, file_brings_its_own, is_json, read, wrong_kind, AxisOptions, Drawn, FigureDocument,
};
use crate::axis::Spacing;
use crate::error::{field, field_is, usage, AppError};
use crate::map::{map, MapDocument, MapRequest};
use crate::optimize::{OptimizeDocument, Sense};
use crate::sail::SailRequest;
use crate::units::{si_factor, symbol_in};
use crate::work::Work;
use sailstab_plot::map::{Boundary, MapFigure, Mark as MapMark};
use sailstab_sails::any::AnySail;
use std::path::{Path, PathBuf};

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

/// `plot map` as a front end states it.
#[derive(Debug, Clone, Default)]
pub struct MapPlotOptions {
    /// The sail (the model's defaults where nothing is given).
    pub sail: SailRequest,
    /// The first of the sail's fields the caller gave, as it gave it
    /// (refused beside `input`).
    pub sail_given: Option<String>,
    pub x: AxisOptions,
    pub y: AxisOptions,
    /// A `map` output to draw instead of computing.
    pub input: Option<PathBuf>,
    /// `optimize --json` outputs whose optimum to mark.
    pub mark: Vec<PathBuf>,
    /// Points to mark, each with its label (default: its coordinates).
    pub mark_at: Vec<(f64, f64, Option<String>)>,
    pub dimensional: bool,
}

/// `plot map`: the spectral abscissa over two parameters, live or from a
/// `map` output, with marks.
#[derive(Debug, Clone)]
pub struct MapPlotRequest {
    pub source: MapSource,
    pub mark: Vec<PathBuf>,
    pub mark_at: Vec<(f64, f64, Option<String>)>,
    pub dimensional: bool,
}

/// Where a map figure's data comes from.
#[derive(Debug, Clone)]
pub enum MapSource {
    /// Computed: the abscissa only, no root counts.
    Live(Box<MapRequest>),
    /// A `map` output (a CSV one's spacings as given).
    File { path: PathBuf, log: (bool, bool) },
}

impl MapPlotRequest {
    /// The request, checked: with `input`, no axis (but its spacing) and no
    /// sail field is given; live, both axes are given whole (201 points
    /// each unless given) and checked against the sail.
    pub fn new(o: &MapPlotOptions) -> Result<Self, AppError> {
        let named = o.x.named() || o.y.named();
        let source = match &o.input {
            Some(path) => {
                if named {
                    return Err(usage(format!(
                        "{} draws the file's map: the axes' fields do not apply (but {} and {}, \
                         for a CSV file)",
                        field("input"),
                        field("x_log"),
                        field("y_log")
                    )));
                }
                file_brings_its_own(o.sail_given.as_deref(), "map")?;
                MapSource::File {
                    path: path.clone(),
                    log: (o.x.log, o.y.log),
                }
            }
            None => {
                if !named {
                    return Err(usage(format!(
                        "give the map's axes ({} … {} …, as for `map`) or {}",
                        field("x"),
                        field("y"),
                        field("input")
                    )));
                }
                let (Some(x), Some(y)) = (o.x.request(MAP_POINTS), o.y.request(MAP_POINTS)) else {
                    return Err(usage(format!(
                        "a live map needs {}, {}, {}, {}, {} and {}",
                        field("x"),
                        field("x_from"),
                        field("x_to"),
                        field("y"),
                        field("y_from"),
                        field("y_to")
                    )));
                };
                // The figure draws the abscissa: no root counts.
                MapSource::Live(Box::new(MapRequest {
                    counted: false,
                    ..MapRequest::new(o.sail.clone(), &x, &y)?
                }))
            }
        };
        Ok(MapPlotRequest {
            source,
            mark: o.mark.clone(),
            mark_at: o.mark_at.clone(),
            dimensional: o.dimensional,
        })
    }
}

/// The map figure: computed (the stability boundary located on the sail
/// itself) or read.
pub(super) fn plot(r: &MapPlotRequest, work: &Work) -> Result<FigureDocument, AppError> {
    let req = match &r.source {
        MapSource::File { path, log } => {
            let doc = map_from_file(path, log.0, log.1)?;
            let marks = map_marks(r, &doc)?;
            return Ok(FigureDocument {
                figure: Drawn::Map(map_figure(&doc, None, &marks, None)),
                caption: format!("spectral abscissa from {}", path.display()),
                warnings: Vec::new(),
            });
        }
        MapSource::Live(req) => req,
    };
    let doc = map(req, work)?;
    let warnings = doc
        .failure_summary()
        .map(|line| {
            line.replace(
                "their cells are blank, their rows say why",
                "their cells grey",
            )
        })
        .into_iter()
        .collect();
    let sail = req.sail.sail()?;
    let caption = format!(
        "{}; spectral abscissa; sailstab plot map",
        describe(
            &doc.model,
            &doc.params,
            &doc.symbols,
            &[&doc.x.name, &doc.y.name]
        )
    );
    let marks = map_marks(r, &doc)?;
    let base = req.sail.spec();
    let at = |x: f64, y: f64| {
        crate::map::abscissa_at(base, (&doc.x.name, x), (&doc.y.name, y)).unwrap_or(f64::NAN)
    };
    Ok(FigureDocument {
        figure: Drawn::Map(map_figure(
            &doc,
            r.dimensional.then_some(&sail),
            &marks,
            Some(&at),
        )),
        caption,
        warnings,
    })
}

/// The marks the request asks for, each inside the map.
fn map_marks(r: &MapPlotRequest, doc: &MapDocument) -> Result<Vec<MapMark>, AppError> {
    let mut marks = Vec::new();
    for path in &r.mark {
        let text = read(path)?;
        let mark = field_is("mark", path.display());
        let o: OptimizeDocument = serde_json::from_str(&text)
            .map_err(|e| usage(format!("{mark}: not an optimize --json output ({e})")))?;
        let m = optimum_mark(&o, &doc.x.name, &doc.y.name)
            .map_err(|e| usage(format!("{mark}: {e}")))?;
        marks.push(m);
    }
    for (x, y, label) in &r.mark_at {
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
            return Err(usage(format!(
                "{}: the point {} = {}, {} = {} lies outside the map",
                field("mark"),
                doc.x.name,
                m.x,
                doc.y.name,
                m.y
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
