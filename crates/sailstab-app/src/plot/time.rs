//! Figs. 4–5 (`plot time`, `plot heat`): a run's state and heat against t.

use super::{describe, file_brings_its_own, read, wrong_kind, Drawn, FigureDocument};
use crate::error::{field, field_is, usage, AppError};
use crate::simulate::{simulate, Band, Sampling, Series, SimulateRequest};
use crate::units::symbols;
use sailstab_plot::series::{Bins, Curve, Panel, PanelsFigure};
use std::path::{Path, PathBuf};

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

/// Time bins of a live run's ranges: several per pixel column at any
/// width up to 4000 pixels.
const BANDS: usize = 8192;

/// `plot time` and `plot heat`: Fig. 4 (every element of q and q̇) or
/// Fig. 5 (r_H and W_Γ) against t, from a live run (each curve drawn from
/// the run itself between samples) or a `simulate --output` file.
#[derive(Debug, Clone)]
pub struct TimePlotRequest {
    pub source: TimeSource,
    /// Fig. 5 instead of Fig. 4.
    pub heat: bool,
    pub dimensional: bool,
}

/// Where a time figure's data comes from.
#[derive(Debug, Clone)]
pub enum TimeSource {
    Live(Box<SimulateRequest>),
    File(PathBuf),
}

impl TimePlotRequest {
    /// The request: `run` (built only where there is no `input`) or the
    /// file, which refuses any field of a run the caller gave (`given`,
    /// as it gave it) and `dimensional`.
    pub fn new(
        run: Option<SimulateRequest>,
        given: Option<&str>,
        input: Option<&Path>,
        heat: bool,
        dimensional: bool,
    ) -> Result<Self, AppError> {
        let source = match (input, run) {
            (Some(path), _) => {
                file_brings_its_own(given, "time series")?;
                if dimensional {
                    return Err(usage(format!(
                        "{} conflicts with {}: the file's units are its own",
                        field("dimensional"),
                        field("input")
                    )));
                }
                TimeSource::File(path.to_path_buf())
            }
            (None, Some(mut r)) => {
                r.bands = BANDS;
                TimeSource::Live(Box::new(r))
            }
            (None, None) => {
                return Err(usage(format!(
                    "give a run or {} (a simulate time series)",
                    field("input")
                )))
            }
        };
        Ok(TimePlotRequest {
            source,
            heat,
            dimensional,
        })
    }
}

/// The time figure: the run integrated, or the file's samples joined.
pub(super) fn plot(r: &TimePlotRequest) -> Result<FigureDocument, AppError> {
    let what = if r.heat { "heat" } else { "time" };
    let mut warnings = Vec::new();
    let req = match &r.source {
        TimeSource::File(path) => {
            let series = series_from_file(path)?;
            // The file does not say its sail: its samples say how finely
            // they follow the fastest oscillation.
            let aliased = series
                .samples_per_oscillation()
                .filter(|v| *v < Sampling::ENOUGH);
            if let Some(v) = aliased {
                warnings.push(format!(
                    "warning: {}: about {v:.1} samples per oscillation (from the turning points \
                     of its samples), fewer than {}: drawn through its samples it aliases (a \
                     live `plot time` reads the run itself)",
                    path.display(),
                    Sampling::ENOUGH
                ));
            }
            return Ok(FigureDocument {
                figure: Drawn::Panels(time_figure(&series, &[], r.heat, None)?),
                caption: format!(
                    "from {} (sampled: {} samples joined by straight lines{})",
                    path.display(),
                    series.t.len(),
                    aliased.map_or(String::new(), |v| format!(
                        "; aliased: about {v:.1} samples per oscillation"
                    ))
                ),
                warnings,
            });
        }
        TimeSource::Live(req) => req,
    };
    let names = req.resolved.state_names();
    let init: Vec<String> = (names.iter().zip(&req.offsets))
        .filter(|(_, o)| **o != 0.0)
        .map(|(n, v)| format!("{n}={v}"))
        .collect();
    if init.is_empty() {
        let fig4: Vec<String> = ["x=0.5", "theta=0.35", "vx=0.15", "vtheta=0.15"]
            .iter()
            .map(|v| field_is("init", v))
            .collect();
        warnings.push(format!(
            "no {} offset: the figure is the equilibrium's own motion (the paper's Figs. 4–5 \
             start from {})",
            field("init"),
            fig4.join(" ")
        ));
    }
    let doc = simulate(req)?;
    let si = r.dimensional.then(|| {
        let u = req.resolved.si_scales();
        (u.t_s, u.l_s, u.m_s * u.l_s * u.l_s / (u.t_s * u.t_s))
    });
    let units = if si.is_some() {
        "SI units from Appendix C's nominal sail"
    } else {
        "non-dimensional (Appendix C scales)"
    };
    let caption = format!(
        "{}; start: equilibrium + ({}); {}; {units}; sailstab plot {what}",
        describe(&doc.model, &doc.params, &symbols(&req.resolved), &[]),
        if init.is_empty() {
            "no offset".into()
        } else {
            init.join(", ")
        },
        doc.outcome.name(),
    );
    Ok(FigureDocument {
        figure: Drawn::Panels(time_figure(&doc.series, &doc.bands, r.heat, si)?),
        caption,
        warnings,
    })
}

/// A `simulate --output` time series ([`Series::read`]).
pub fn series_from_file(path: &Path) -> Result<Series, AppError> {
    Series::read(&read(path)?).map_err(|e| wrong_kind(path, "a simulate time series", e))
}
