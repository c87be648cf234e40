//! Fig. 3 (`plot eig`): the eigenvalues against a swept parameter, one
//! column per table, its events (coalescences, exceptional points) marked.

use super::{
    describe, file_brings_its_own, is_json, read, wrong_kind, AxisOptions, Drawn, FigureDocument,
};
use crate::axis::{AxisRequest, Spacing};
use crate::error::{field, field_is, usage, AppError};
use crate::sail::SailRequest;
use crate::table::{table, TableDocument, TableRequest};
use crate::trace::{marks, Mark};
use crate::units::symbol_in;
use crate::work::Work;
use sailstab_plot::eig::{Branch, EigColumn, EigFigure, Event};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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

/// `plot eig` as a front end states it.
#[derive(Debug, Clone, Default)]
pub struct EigPlotOptions {
    /// The sail (the model's defaults where nothing is given).
    pub sail: SailRequest,
    /// The first of the sail's fields the caller gave, as it gave it
    /// (refused beside `input`).
    pub sail_given: Option<String>,
    pub x: AxisOptions,
    /// One column per k/k_min (default: Fig. 3's, where the sail has a
    /// k_min and neither k nor the axis is given).
    pub k_ratios: Option<Vec<f64>>,
    /// `table` outputs to draw, one column each, instead of computing.
    pub input: Vec<PathBuf>,
    pub dimensional: bool,
}

/// `plot eig`: Fig. 3, live (a table per column) or from `table` outputs.
#[derive(Debug, Clone)]
pub enum EigPlotRequest {
    /// A table per column, each with the k/k_min it stands for (None: the
    /// sail's own k).
    Live {
        columns: Vec<(Option<f64>, TableRequest)>,
        dimensional: bool,
    },
    /// `table` outputs (a CSV one's spacing as given).
    Files {
        paths: Vec<PathBuf>,
        spacing: Spacing,
    },
}

impl EigPlotRequest {
    /// The request, checked: with `input`, no sail, axis or k/k_min is
    /// given (the files hold them); live, the axis is Γ from 1e-4 to 1
    /// (log, 1000 points) unless given, another parameter needs its range,
    /// `k_ratios` conflicts with a given k, and each column's table is
    /// checked against its sail.
    pub fn new(o: &EigPlotOptions) -> Result<Self, AppError> {
        if !o.input.is_empty() {
            file_brings_its_own(o.sail_given.as_deref(), "tables")?;
            if o.x.named() {
                return Err(usage(format!(
                    "{} draws the files' data: {}, {}, {} and {} do not apply",
                    field("input"),
                    field("x"),
                    field("x_from"),
                    field("x_to"),
                    field("x_points")
                )));
            }
            if o.k_ratios.is_some() {
                return Err(usage(format!(
                    "{} draws the files' data: {} does not apply",
                    field("input"),
                    field("k_ratios")
                )));
            }
            return Ok(EigPlotRequest::Files {
                paths: o.input.clone(),
                spacing: super::spacing(o.x.log),
            });
        }
        let sail = &o.sail;
        let name = o.x.name.clone().unwrap_or_else(|| "gamma".into());
        let (from, to, default_range) = match (o.x.from, o.x.to) {
            (Some(f), Some(t)) => (f, t, false),
            (None, None) if name == "gamma" => (EIG_GAMMA.0, EIG_GAMMA.1, true),
            (None, None) => {
                return Err(usage(format!(
                    "{}: give {} and {} (the default range is Γ's)",
                    field_is("x", &name),
                    field("x_from"),
                    field("x_to")
                )))
            }
            _ => {
                return Err(usage(format!(
                    "give both {} and {}",
                    field("x_from"),
                    field("x_to")
                )))
            }
        };
        let x = AxisRequest {
            name: name.clone(),
            from,
            to,
            points: o.x.points.unwrap_or(EIG_POINTS),
            spacing: super::spacing(o.x.log || default_range),
        };
        let over = sailstab_sails::any::canonical_name(&name);
        let k_given = sail.sets("k").is_some();
        let ratios: Vec<Option<f64>> = match &o.k_ratios {
            Some(_) if k_given => {
                return Err(usage(format!(
                    "{} conflicts with {} and {}: give one",
                    field("k_ratios"),
                    field("k"),
                    field("k_ratio")
                )))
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
        let columns = ratios
            .iter()
            .map(|r| {
                let col = match r {
                    Some(v) => sail.clone().with(vec![("k_ratio".into(), *v)])?,
                    None => sail.clone(),
                };
                Ok((*r, TableRequest::new(col, &x, false)?))
            })
            .collect::<Result<Vec<_>, AppError>>()?;
        Ok(EigPlotRequest::Live {
            columns,
            dimensional: o.dimensional,
        })
    }
}

/// Fig. 3: the columns' tables computed (their events marked) or read.
pub(super) fn plot(r: &EigPlotRequest, work: &Work) -> Result<FigureDocument, AppError> {
    let (columns, dimensional) = match r {
        EigPlotRequest::Files { paths, spacing } => {
            let sources = paths
                .iter()
                .map(|p| eig_source_from_file(p, *spacing))
                .collect::<Result<Vec<_>, _>>()?;
            let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
            return Ok(FigureDocument {
                figure: Drawn::Eig(eig_figure(&sources)),
                caption: format!("from {}", names.join(", ")),
                warnings: Vec::new(),
            });
        }
        EigPlotRequest::Live {
            columns,
            dimensional,
        } => (columns, *dimensional),
    };
    let mut warnings = Vec::new();
    let mut sources = Vec::new();
    for (r, req) in columns {
        let mut doc = table(req, work)?;
        warnings.extend(doc.failure_summary());
        // The events are marks on the figure: where one cannot be refined
        // the figure is drawn without them, and says so.
        let mut found = match marks(req.sail.spec(), &req.x.name, &doc.tracked) {
            Ok(m) => m,
            Err(e) => {
                let which = r.map_or("the".to_string(), |v| format!("the k/k_min = {v}"));
                warnings.push(format!("{which} column is drawn without its events: {e}"));
                Vec::new()
            }
        };
        if dimensional {
            let factor = doc.to_si(&req.sail.sail()?);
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
    Ok(FigureDocument {
        figure: Drawn::Eig(eig_figure(&sources)),
        caption,
        warnings,
    })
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
