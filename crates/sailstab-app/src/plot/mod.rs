//! `plot`: the paper's figures ([`sailstab_plot`]) from the documents of
//! `table`, `map`, `simulate` and `ensemble`, computed live or read back
//! from a file one of them wrote (`input`): both paths build the figure
//! from the same document type by the same function (`*_figure`), so a
//! figure drawn from a file is the figure drawn live. One request per kind
//! of figure ([`PlotRequest`]), each constructor holding its defaults and
//! rules; one document for all ([`FigureDocument`]: the figure, its
//! caption and the warnings a front end shows), which any front end
//! renders ([`Drawn::render`]).

mod eig;
mod ensemble;
mod map;
mod time;

pub use eig::{eig_figure, eig_source_from_file, EigPlotOptions, EigPlotRequest, EigSource};
pub use ensemble::{box_figure, ensemble_from_file, EnsemblePlotRequest, Scale};
pub use map::{map_figure, map_from_file, optimum_mark, MapPlotOptions, MapPlotRequest};
pub use time::{series_from_file, time_figure, TimePlotRequest};

use crate::axis::{AxisRequest, Spacing};
use crate::error::{field, field_is, usage, AppError};
use crate::units::symbol_in;
use crate::work::Work;
use sailstab_plot::boxes::BoxFigure;
use sailstab_plot::eig::EigFigure;
use sailstab_plot::map::MapFigure;
use sailstab_plot::series::PanelsFigure;
use sailstab_plot::{render, Frame, PlotError};
use sailstab_sails::any::ParamValues;
use std::collections::BTreeMap;
use std::path::Path;

/// A figure request of any kind.
#[derive(Debug, Clone)]
pub enum PlotRequest {
    Eig(EigPlotRequest),
    Map(MapPlotRequest),
    Time(TimePlotRequest),
    Ensemble(EnsemblePlotRequest),
}

/// A figure of any kind.
#[derive(Debug, Clone, PartialEq)]
pub enum Drawn {
    Eig(EigFigure),
    Map(MapFigure),
    Panels(PanelsFigure),
    Boxes(BoxFigure),
}

/// What `plot` makes: the figure, its caption, and what the figure cannot
/// show (points not computed, events not refined, an aliased series), for
/// the front end to say. Unlike the commands' documents it is not written
/// as JSON: what is written is the image, and the data it is drawn from
/// are the documents of `table`, `map`, `simulate` and `ensemble`, which
/// are (the figure holds NaN for points not computed, which JSON cannot).
#[derive(Debug, Clone, PartialEq)]
pub struct FigureDocument {
    pub figure: Drawn,
    pub caption: String,
    pub warnings: Vec<String>,
}

/// The figure a request asks for, computed live or read from its file.
pub fn plot(r: &PlotRequest, work: &Work) -> Result<FigureDocument, AppError> {
    match r {
        PlotRequest::Eig(r) => eig::plot(r, work),
        PlotRequest::Map(r) => map::plot(r, work),
        PlotRequest::Time(r) => time::plot(r),
        PlotRequest::Ensemble(r) => ensemble::plot(r, work),
    }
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

    /// The image (`frame`'s format, size and caption).
    pub fn render(&self, frame: &Frame) -> Result<Vec<u8>, AppError> {
        match self {
            Drawn::Eig(f) => render(frame, f),
            Drawn::Map(f) => render(frame, f),
            Drawn::Panels(f) => render(frame, f),
            Drawn::Boxes(f) => render(frame, f),
        }
        .map_err(plot_error)
    }
}

fn plot_error(e: PlotError) -> AppError {
    match e {
        PlotError::Data(m) => AppError::Usage(m),
        e => AppError::Numerical(e.to_string()),
    }
}

/// A swept axis as a front end states it, every part optional: the
/// figures have defaults where the plain commands need each given.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AxisOptions {
    pub name: Option<String>,
    pub from: Option<f64>,
    pub to: Option<f64>,
    pub points: Option<usize>,
    pub log: bool,
}

impl AxisOptions {
    /// Whether any part but `log` is given (a CSV input's spacing takes
    /// that one).
    pub fn named(&self) -> bool {
        self.name.is_some() || self.from.is_some() || self.to.is_some() || self.points.is_some()
    }

    /// The axis with fields `p`, `p_from`, `p_to` (`p` its prefix, `x`),
    /// or None where one of them is missing; `default_points` where no
    /// number is given.
    fn request(&self, default_points: usize) -> Option<AxisRequest> {
        Some(AxisRequest {
            name: self.name.clone()?,
            from: self.from?,
            to: self.to?,
            points: self.points.unwrap_or(default_points),
            spacing: spacing(self.log),
        })
    }
}

fn spacing(log: bool) -> Spacing {
    if log {
        Spacing::Log
    } else {
        Spacing::Linear
    }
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
        .map_err(|e| usage(format!("{}: {e}", field_is("input", path.display()))))
}

/// Refuses a live field (`given`: as the caller gave it) that an input
/// file makes meaningless: the file holds its own sail and settings.
fn file_brings_its_own(given: Option<&str>, what: &str) -> Result<(), AppError> {
    match given {
        Some(f) => Err(usage(format!(
            "{} draws the file's {what}: {f} does not apply (the file holds its own sail and \
             settings)",
            field("input")
        ))),
        None => Ok(()),
    }
}

fn wrong_kind(path: &Path, what: &str, why: impl std::fmt::Display) -> AppError {
    usage(format!(
        "{}: not {what} ({why}; see `sailstab plot --help`)",
        field_is("input", path.display())
    ))
}

fn is_json(text: &str) -> bool {
    text.trim_start().starts_with('{')
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sail::SailRequest;
    use crate::simulate::{IntegratorRequest, SimulateRequest};

    /// The figures without the command line: Fig. 3's three columns by
    /// default, Fig. 4's eight panels, and the rules in the fields' names.
    #[test]
    fn any_front_end_makes_the_figures() {
        let work = Work::quiet();
        let eig = EigPlotRequest::new(&EigPlotOptions {
            x: AxisOptions {
                points: Some(30),
                ..Default::default()
            },
            ..Default::default()
        })
        .unwrap();
        let doc = plot(&PlotRequest::Eig(eig), &work).unwrap();
        let Drawn::Eig(f) = &doc.figure else {
            panic!("{doc:?}")
        };
        let titles: Vec<&str> = f.columns.iter().map(|c| c.title.as_str()).collect();
        assert_eq!(
            titles,
            ["k/k_min = 1.1", "k/k_min = 4.6869", "k/k_min = 33.717"]
        );
        assert!(
            doc.caption.contains("Γ from 0.0001 to 1 (log)"),
            "{}",
            doc.caption
        );
        let run = SimulateRequest::new(
            SailRequest::default(),
            &[("x".into(), 0.5)],
            Some(20.0),
            &IntegratorRequest::default(),
            Some(201),
        )
        .unwrap();
        let time = TimePlotRequest::new(Some(run), None, None, false, false).unwrap();
        let doc = plot(&PlotRequest::Time(time), &work).unwrap();
        let Drawn::Panels(f) = &doc.figure else {
            panic!("{doc:?}")
        };
        assert_eq!(f.panels.len(), 8);
        assert!(doc.warnings.is_empty(), "{:?}", doc.warnings);
        assert!(
            doc.caption.contains("start: equilibrium + (x=0.5)"),
            "{}",
            doc.caption
        );
        // The rules, in the request's field names.
        let e = EigPlotRequest::new(&EigPlotOptions {
            input: vec!["t.csv".into()],
            k_ratios: Some(vec![2.0]),
            ..Default::default()
        })
        .unwrap_err();
        assert_eq!(
            e.message(),
            "input draws the files' data: k_ratios does not apply"
        );
        let e = MapPlotRequest::new(&MapPlotOptions::default()).unwrap_err();
        assert_eq!(
            e.message(),
            "give the map's axes (x … y …, as for `map`) or input"
        );
        let e = TimePlotRequest::new(None, Some("gamma"), Some(Path::new("s.csv")), false, false)
            .unwrap_err();
        assert!(
            e.message().contains("gamma does not apply"),
            "{}",
            e.message()
        );
    }
}
