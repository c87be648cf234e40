//! Each command: its request from the flags ([`crate::args`]), the
//! application layer's call, the document written ([`crate::output`]). The
//! format and the output path are checked before any work.

use crate::args::{
    CheckArgs, DesignCheckArgs, EigArgs, EnsembleArgs, LocateCommand, MapArgs, MergeArgs,
    OptimizeArgs, RootsArgs, SimulateArgs, TableArgs, TraceArgs,
};
use crate::output::{chosen, emit, format_of, Bar, Sink};
use sailstab_app::check::{check, CheckDocument};
use sailstab_app::coalescence::{coalescence, CoalescenceDocument};
use sailstab_app::design::{design_check, DesignDocument};
use sailstab_app::document::{count, Format};
use sailstab_app::eig::{eig, EigDocument};
use sailstab_app::ensemble::{merge, run, summarise, EnsembleDocument};
use sailstab_app::ep::{ep, ep_curve, CurveDocument, EpDocument};
use sailstab_app::error::AppError;
use sailstab_app::map::{map, MapDocument};
use sailstab_app::optimize::{optimize, OptimizeDocument};
use sailstab_app::roots::{roots, RootsDocument, RootsRequest};
use sailstab_app::simulate::{simulate, SimulateDocument};
use sailstab_app::table::{table, TableDocument};
use sailstab_app::trace::{trace, TraceDocument};
use sailstab_app::work::Work;
use sailstab_sim::dop853::OutcomeKind;
use sailstab_sim::journal::write_shard;
use std::io::Read;
use std::sync::atomic::AtomicBool;

/// The command line's watch on long work: a bar on a terminal; never
/// cancelled from within (Ctrl-C ends the process, and removes a partly
/// written output file).
pub struct Watch {
    bar: Bar,
    never: AtomicBool,
}

impl Watch {
    pub fn new() -> Watch {
        Watch {
            bar: Bar::default(),
            never: AtomicBool::new(false),
        }
    }

    pub fn work(&self) -> Work<'_> {
        Work {
            progress: &self.bar,
            cancel: &self.never,
        }
    }
}

impl Default for Watch {
    fn default() -> Self {
        Watch::new()
    }
}

pub fn eig_cmd(a: &EigArgs) -> Result<(), AppError> {
    let (format, sink) = a.out.prepare::<EigDocument>("eig")?;
    emit(&eig(&a.request()?)?, format, sink)
}

pub fn table_cmd(a: &TableArgs) -> Result<(), AppError> {
    let (format, sink) = a.out.prepare::<TableDocument>("table")?;
    let r = a.request()?;
    let doc = table(&r, &Watch::new().work())?;
    if let Some(line) = doc.failure_summary() {
        eprintln!("sailstab: {line}");
    }
    emit(&doc, format, sink)
}

pub fn trace_cmd(a: &TraceArgs) -> Result<(), AppError> {
    let (format, sink) = a.out.prepare::<TraceDocument>("trace")?;
    let r = a.request()?;
    emit(&trace(&r, &Watch::new().work())?, format, sink)
}

pub fn map_cmd(a: &MapArgs) -> Result<(), AppError> {
    let (format, sink) = a.out.prepare::<MapDocument>("map")?;
    let r = a.request()?;
    let doc = map(&r, &Watch::new().work())?;
    if let Some(line) = doc.failure_summary() {
        eprintln!("sailstab: {line}");
    }
    emit(&doc, format, sink)
}

pub fn optimize_cmd(a: &OptimizeArgs) -> Result<(), AppError> {
    let (format, sink) = a.out.prepare::<OptimizeDocument>("optimize")?;
    let r = a.request()?;
    emit(&optimize(&r, &Watch::new().work())?, format, sink)
}

pub fn locate_cmd(c: &LocateCommand) -> Result<(), AppError> {
    match c {
        LocateCommand::Ep(a) => {
            let (format, sink) = a.out.prepare::<EpDocument>("locate ep")?;
            emit(&ep(&a.request()?)?, format, sink)
        }
        LocateCommand::EpCurve(a) => {
            let (format, sink) = a.out.prepare::<CurveDocument>("locate ep-curve")?;
            let r = a.request()?;
            emit(&ep_curve(&r, &Watch::new().work())?, format, sink)
        }
        LocateCommand::Coalescence(a) => {
            let (format, sink) = a.out.prepare::<CoalescenceDocument>("locate coalescence")?;
            emit(&coalescence(&a.request()?)?, format, sink)
        }
    }
}

/// `sailstab check`: exit status 0 whatever the findings (a disagreement is
/// a finding); with `--strict`, 1 if any item disagrees, after the document
/// is written, so the findings are seen.
pub fn check_cmd(a: &CheckArgs) -> Result<(), AppError> {
    let asked = if a.markdown {
        Some(Format::Markdown)
    } else {
        a.out.asked()
    };
    let format = a.out.format_with::<CheckDocument>(asked, "check")?;
    let sink = Sink::open(a.out.output.as_deref())?;
    let doc = check(&a.request()?, &Watch::new().work())?;
    let disagree = doc.summary.disagrees;
    emit(&doc, format, sink)?;
    if a.strict && disagree > 0 {
        return Err(AppError::Numerical(format!(
            "{disagree} printed items disagree with first principles (--strict)"
        )));
    }
    Ok(())
}

pub fn design_cmd(a: &DesignCheckArgs) -> Result<(), AppError> {
    let (format, sink) = a.out.prepare::<DesignDocument>("design check")?;
    emit(&design_check(&a.request()?)?, format, sink)
}

/// `sailstab roots`: the polynomials from the arguments or a file (`-` is
/// stdin), all parsed before any is solved.
pub fn roots_cmd(a: &RootsArgs) -> Result<(), AppError> {
    let (format, sink) = a.out.prepare::<RootsDocument>("roots")?;
    let kernel = a.kernel.into();
    let mut r = match &a.file {
        None => RootsRequest::from_coefficients(&a.coefficients, kernel)?,
        Some(_) if !a.coefficients.is_empty() => {
            return Err(AppError::Usage(
                "give either coefficients or --file, not both".into(),
            ))
        }
        Some(path) => {
            let mut text = String::new();
            if path == "-" {
                std::io::stdin()
                    .read_to_string(&mut text)
                    .map_err(|e| AppError::Usage(format!("cannot read standard input: {e}")))?;
            } else {
                text = std::fs::read_to_string(path)
                    .map_err(|e| AppError::Usage(format!("cannot read {path}: {e}")))?;
            }
            RootsRequest::from_text(&text, path, kernel)?
        }
    };
    r.runs = a.timing_runs;
    let (doc, t) = roots(&r)?;
    if a.timing {
        let n = r.polys.len();
        let each = |t: f64| t / n as f64 * 1e6;
        eprintln!(
            "sailstab: {} in {:.6} s ({:.3} us each: roots, radii, verdict; \
             roots and radii {:.3} us each)",
            count(n, "polynomial"),
            t.all,
            each(t.all),
            each(t.roots)
        );
    }
    emit(&doc, format, sink)
}

/// `sailstab simulate`: the summary on stdout, the time series to
/// `--output`. Exit status 0 when the run completed or left the model's
/// validity region (a finding, reported as the outcome and on stderr); 1
/// when it diverged, its step size underflowed or it ran out of steps (the
/// summary is written first).
pub fn simulate_cmd(a: &SimulateArgs) -> Result<(), AppError> {
    let asked = if a.json {
        Some(Format::Json)
    } else {
        a.format.map(Format::from)
    };
    let format = format_of::<SimulateDocument>(asked, "simulate")?;
    if format == Format::Markdown {
        return Err(AppError::Usage("simulate has no markdown form".into()));
    }
    // --format csv is the time series, which --output names too.
    if let (Format::Csv, Some(path)) = (format, &a.output) {
        chosen(Some(Format::Csv), Some(path))?;
    }
    let series = Sink::open(a.output.as_deref())?;
    let series_json = a
        .output
        .as_ref()
        .and_then(|p| p.extension())
        .is_some_and(|e| e == "json");
    let r = a.run.request()?;
    let mut best = f64::INFINITY;
    let mut doc = None;
    for _ in 0..if a.timing { a.timing_runs } else { 1 } {
        let start = std::time::Instant::now();
        doc = Some(simulate(&r)?);
        best = best.min(start.elapsed().as_secs_f64());
    }
    let doc = doc.ok_or_else(|| AppError::Numerical("no run".into()))?;
    if a.timing {
        eprintln!(
            "sailstab: simulate took {:.3} ms (best of {})",
            best * 1e3,
            a.timing_runs
        );
        if let sailstab_sails::any::AnySail::Design(d) = &r.resolved {
            eprintln!("sailstab: design route: {}", d.design().route_description());
        }
    }
    // A data file that aliases its fastest mode says so.
    if a.output.is_some() || format == Format::Csv {
        if let Some(s) = doc.sampling.filter(|s| s.undersampled()) {
            eprintln!(
                "sailstab: warning: {}",
                s.warning(doc.settings.t_end, "--samples ")
            );
        }
    }
    if a.output.is_some() {
        series.write(|w| {
            if series_json {
                doc.series.write_json(w)
            } else {
                doc.series.write_csv(w)
            }
        })?;
    }
    emit(&doc, format, Sink::Stdout)?;
    if let Some(why) = doc.failure() {
        return Err(AppError::Numerical(why));
    }
    if doc.outcome == OutcomeKind::LeftValidRegion {
        if let Some(d) = &doc.outcome_detail {
            eprintln!(
                "sailstab: the sail left the model's valid region at t = {} ({}); \
                 the run ends there",
                d.t,
                d.condition.as_deref().unwrap_or("")
            );
        }
    }
    Ok(())
}

/// `sailstab ensemble`: the result, or with `--shard` a shard file for
/// `merge`.
pub fn ensemble_cmd(a: &EnsembleArgs) -> Result<(), AppError> {
    let opts = a.run_options()?;
    if opts.shard.is_some() && a.out.asked().is_some() {
        return Err(AppError::Usage(
            "--shard writes a shard file (JSON lines for merge): --format does not apply".into(),
        ));
    }
    let format = match opts.shard {
        Some(_) => Format::Json,
        None => a.out.format::<EnsembleDocument>("ensemble")?,
    };
    let sink = Sink::open(a.out.output.as_deref())?;
    let r = a.plan.request()?;
    let watch = Watch::new();
    let records = run(&r, &opts, &watch.work())?;
    match opts.shard {
        Some(s) => sink.write(|w| write_shard(w, &r.settings, s, &records)),
        None => emit(&summarise(&r, &records), format, sink),
    }
}

pub fn merge_cmd(a: &MergeArgs) -> Result<(), AppError> {
    let (format, sink) = a.out.prepare::<EnsembleDocument>("merge")?;
    emit(&merge(&a.shards)?, format, sink)
}
