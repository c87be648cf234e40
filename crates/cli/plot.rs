//! `sailstab plot`: the flags as the application layer's plot requests
//! ([`sailstab_app::plot`]), the figure made there and written here: the
//! image's format is its name's extension, checked before any work, and
//! the file is written completely or not at all.

use crate::args::{
    FrameArgs, PlotCommand, PlotEigArgs, PlotEnsembleArgs, PlotMapArgs, PlotSimArgs, ScaleArg,
    XAxis, YAxis,
};
use crate::commands::Watch;
use crate::output::Sink;
use sailstab_app::error::AppError;
use sailstab_app::plot::{
    plot, AxisOptions, EigPlotOptions, EigPlotRequest, EnsemblePlotRequest, FigureDocument,
    MapPlotOptions, MapPlotRequest, PlotRequest, Scale, TimePlotRequest,
};
use sailstab_app::sail::SailRequest;
use sailstab_plot::{Frame, ImageFormat};

pub use sailstab_app::plot::Drawn;

/// The request the command's flags state.
pub fn request(c: &PlotCommand) -> Result<PlotRequest, AppError> {
    Ok(match c {
        PlotCommand::Eig(a) => PlotRequest::Eig(eig_request(a)?),
        PlotCommand::Map(a) => PlotRequest::Map(map_request(a)?),
        PlotCommand::Time(a) => PlotRequest::Time(time_request(a, false)?),
        PlotCommand::Heat(a) => PlotRequest::Time(time_request(a, true)?),
        PlotCommand::Ensemble(a) => PlotRequest::Ensemble(ensemble_request(a)?),
    })
}

/// The sail of the flags, where there is no input file to bring its own.
fn sail(a: &crate::args::SailArgs, input: bool) -> Result<SailRequest, AppError> {
    if input {
        Ok(SailRequest::default())
    } else {
        a.request()
    }
}

fn x_axis(x: &XAxis) -> AxisOptions {
    AxisOptions {
        name: x.name.clone(),
        from: x.from,
        to: x.to,
        points: x.points,
        log: x.log,
    }
}

fn y_axis(y: &YAxis) -> AxisOptions {
    AxisOptions {
        name: y.name.clone(),
        from: y.from,
        to: y.to,
        points: y.points,
        log: y.log,
    }
}

fn eig_request(a: &PlotEigArgs) -> Result<EigPlotRequest, AppError> {
    EigPlotRequest::new(&EigPlotOptions {
        sail: sail(&a.sail, !a.input.is_empty())?,
        sail_given: a.sail.named(),
        x: x_axis(&a.x),
        k_ratios: a.k_ratios.clone(),
        input: a.input.clone(),
        dimensional: a.dimensional,
    })
}

fn map_request(a: &PlotMapArgs) -> Result<MapPlotRequest, AppError> {
    MapPlotRequest::new(&MapPlotOptions {
        sail: sail(&a.sail, a.input.is_some() || !(a.x.named() || a.y.named()))?,
        sail_given: a.sail.named(),
        x: x_axis(&a.x),
        y: y_axis(&a.y),
        input: a.input.clone(),
        mark: a.mark.clone(),
        mark_at: a.mark_at.clone(),
        dimensional: a.dimensional,
    })
}

fn time_request(a: &PlotSimArgs, heat: bool) -> Result<TimePlotRequest, AppError> {
    let run = match a.input {
        Some(_) => None,
        None => Some(a.run.request()?),
    };
    TimePlotRequest::new(
        run,
        a.run.named().as_deref(),
        a.input.as_deref(),
        heat,
        a.dimensional,
    )
}

fn ensemble_request(a: &PlotEnsembleArgs) -> Result<EnsemblePlotRequest, AppError> {
    let plan = match a.input {
        Some(_) => None,
        None => Some(a.plan.request()?),
    };
    EnsemblePlotRequest::new(
        plan,
        a.plan.named().as_deref(),
        a.input.as_deref(),
        a.rows.clone(),
        match a.scale {
            ScaleArg::Paper => Scale::Paper,
            ScaleArg::None => Scale::None,
        },
        a.dimensional,
    )
}

/// The figure the command asks for and its caption, live or from its
/// `--input` file; what it cannot show, on stderr.
pub fn figure(c: &PlotCommand) -> Result<(Drawn, String), AppError> {
    let FigureDocument {
        figure,
        caption,
        warnings,
    } = plot(&request(c)?, &Watch::new().work())?;
    for w in warnings {
        eprintln!("sailstab: {}", crate::args::spelled_text(&w));
    }
    Ok((figure, caption))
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
    let bytes = drawn.render(&Frame {
        width: frame.width.unwrap_or(size.0),
        height: frame.height.unwrap_or(size.1),
        format,
        caption,
    })?;
    sink.write(|w| w.write_all(&bytes))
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
