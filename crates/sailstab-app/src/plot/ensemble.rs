//! Figs. 6–7 (`plot ensemble`): box plots of an ensemble's damping times
//! and heat against each varied parameter.

use super::{file_brings_its_own, read, wrong_kind, Drawn, FigureDocument};
use crate::ensemble::{ensemble, EnsembleDocument, EnsembleRequest};
use crate::error::{field, field_is, usage, AppError};
use crate::units::{symbol_in, symbols};
use crate::work::Work;
use sailstab_plot::boxes::{BoxColumn, BoxFigure, BoxStat};
use std::path::{Path, PathBuf};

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
    scale: Scale,
    dimensional: bool,
) -> Result<(), AppError> {
    if dimensional && scale == Scale::Paper {
        return Err(usage(format!(
            "{} needs {} (the paper's rows are ratios)",
            field("dimensional"),
            field_is("scale", "none")
        )));
    }
    if let Some(q) = rows.iter().find(|q| !quantities.contains(q)) {
        return Err(usage(format!(
            "{}: '{q}' is not a quantity of this ensemble (they are {})",
            field("rows"),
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
    scale: Scale,
    dimensional: bool,
) -> Result<(BoxFigure, String, Vec<String>), AppError> {
    let result = &doc.0;
    let groups = &result.groups;
    if groups.is_empty() {
        return Err(usage("the ensemble has no groups"));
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
        if scale == Scale::None {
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
                    "{}: no median {by} {at} (every trajectory there flagged), so the {} row is \
                     drawn unscaled; {} draws every row so",
                    field_is("scale", "paper"),
                    quantity_label(q),
                    field_is("scale", "none")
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

/// How the rows of Figs. 6–7 are scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scale {
    /// The paper's: damping times over the base point's median Δt_x, the
    /// heat rows over their own medians.
    #[default]
    Paper,
    /// As computed.
    None,
}

/// `plot ensemble`: Figs. 6–7, live or from an `ensemble --json` output.
#[derive(Debug, Clone)]
pub struct EnsemblePlotRequest {
    pub source: EnsembleSource,
    /// The quantities drawn, one row each.
    pub rows: Vec<String>,
    pub scale: Scale,
    pub dimensional: bool,
}

/// Where an ensemble figure's data comes from.
#[derive(Debug, Clone)]
pub enum EnsembleSource {
    Live(Box<EnsembleRequest>),
    File(PathBuf),
}

impl EnsemblePlotRequest {
    /// The request: `plan` (built only where there is no `input`) with
    /// its rows checked against its quantities, or the file, which refuses
    /// any field of a plan the caller gave (`given`, as it gave it).
    pub fn new(
        plan: Option<EnsembleRequest>,
        given: Option<&str>,
        input: Option<&Path>,
        rows: Vec<String>,
        scale: Scale,
        dimensional: bool,
    ) -> Result<Self, AppError> {
        let source = match (input, plan) {
            (Some(path), _) => {
                file_brings_its_own(given, "ensemble")?;
                EnsembleSource::File(path.to_path_buf())
            }
            (None, Some(r)) => {
                check_rows(&rows, &r.plan.quantities().names(), scale, dimensional)?;
                EnsembleSource::Live(Box::new(r))
            }
            (None, None) => {
                return Err(usage(format!(
                    "give a plan or {} (an ensemble --json output)",
                    field("input")
                )))
            }
        };
        Ok(EnsemblePlotRequest {
            source,
            rows,
            scale,
            dimensional,
        })
    }
}

/// Figs. 6–7: the ensemble run or read, its rows scaled.
pub(super) fn plot(r: &EnsemblePlotRequest, work: &Work) -> Result<FigureDocument, AppError> {
    let (doc, source) = match &r.source {
        EnsembleSource::Live(req) => (ensemble(req, work)?, "sailstab plot ensemble".to_string()),
        EnsembleSource::File(path) => (
            ensemble_from_file(path)?,
            format!("from {}", path.display()),
        ),
    };
    let (figure, scales, warnings) = box_figure(&doc, &r.rows, r.scale, r.dimensional)?;
    let caption = if scales.is_empty() {
        source
    } else {
        format!("{scales}; {source}")
    };
    Ok(FigureDocument {
        figure: Drawn::Boxes(figure),
        caption,
        warnings,
    })
}

/// An `ensemble --json` output ([`EnsembleDocument`]).
pub fn ensemble_from_file(path: &Path) -> Result<EnsembleDocument, AppError> {
    serde_json::from_str(&read(path)?).map_err(|e| wrong_kind(path, "an ensemble --json output", e))
}
