//! `sailstab ensemble` and `sailstab merge` ([`sailstab_sim::ensemble`],
//! [`sailstab_sim::journal`]).
//!
//! JSON result: `{"settings": {…every resolved option…}, "groups": [{"vary",
//! "index", "value", "params", "trajectories", "outcomes", "flags",
//! "rhs_evaluations", "stats": {QUANTITY: {"p5", "p25", "p50", "p75",
//! "p95", "count", "flagged", "undefined"}}}]}`; CSV: one row per group and
//! quantity. `docs/dynamics.md` defines the quantities.

use crate::args::{EnsembleArgs, EnsemblePlanArgs, MergeArgs, SailArgs};
use crate::error::CliError;
use crate::output::{emit, Format, Report, Sink};
use crate::simulate::dop853_params;
use indicatif::{ProgressBar, ProgressStyle};
use sailstab_model::any::{canonical_name, Model, SailSpec};
use sailstab_sim::ensemble::{
    run_jobs, statistics, EnsembleResult, Plan, Record, Vary, PAPER_RANGES, QUANTITIES,
};
use sailstab_sim::journal::{read_shards, shard_jobs, write_shard, Journal, JournalError};
use sailstab_sim::sail::SimError;
use std::collections::BTreeSet;
use std::fmt;
use std::io::{IsTerminal, Write};
use std::sync::Mutex;

impl From<JournalError> for CliError {
    fn from(e: JournalError) -> Self {
        match e {
            JournalError::Invalid { .. } => CliError::Usage(e.to_string()),
            e => CliError::Numerical(e.to_string()),
        }
    }
}

/// The report of `ensemble` and `merge`.
pub struct EnsembleReport(pub EnsembleResult);

impl serde::Serialize for EnsembleReport {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

/// The quantities the readable form shows (medians).
const SHOWN: [&str; 7] = [
    "dt_x",
    "dt_vx",
    "dt_theta",
    "dt_vtheta",
    "dt_r_H",
    "r_H_final",
    "W_gamma",
];

impl fmt::Display for EnsembleReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.0.settings;
        writeln!(
            f,
            "ensemble: {} trajectories to t = {}, {} initial conditions per group; medians \
             over unflagged trajectories:",
            s["trajectories"],
            s["t_end"],
            self.0.groups.first().map_or(0, |g| g.trajectories)
        )?;
        write!(f, "{:<10} {:>2} {:>11}", "vary", "#", "value")?;
        for q in SHOWN {
            write!(f, " {q:>11}")?;
        }
        writeln!(f, "  flagged, outcomes")?;
        for g in &self.0.groups {
            write!(f, "{:<10} {:>2} {:>11.5e}", g.vary, g.index, g.value)?;
            for q in SHOWN {
                match g.stats[q].p50 {
                    Some(v) => write!(f, " {v:>11.5e}")?,
                    None => write!(f, " {:>11}", "-")?,
                }
            }
            let flags: Vec<String> = g.flags.iter().map(|(k, v)| format!("{k} {v}")).collect();
            let outcomes: Vec<String> =
                g.outcomes.iter().map(|(k, v)| format!("{k} {v}")).collect();
            writeln!(
                f,
                "  {}; {}",
                if flags.is_empty() {
                    "none".into()
                } else {
                    flags.join(", ")
                },
                outcomes.join(", ")
            )?;
        }
        Ok(())
    }
}

impl Report for EnsembleReport {
    const FORMATS: &'static [Format] = &[Format::Text, Format::Json, Format::Csv];

    fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        writeln!(
            w,
            "vary,index,value,quantity,p5,p25,p50,p75,p95,count,flagged,undefined"
        )?;
        let num = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:?}"));
        for g in &self.0.groups {
            for q in QUANTITIES {
                let s = &g.stats[q];
                writeln!(
                    w,
                    "{},{},{:?},{q},{},{},{},{},{},{},{},{}",
                    g.vary,
                    g.index,
                    g.value,
                    num(s.p5),
                    num(s.p25),
                    num(s.p50),
                    num(s.p75),
                    num(s.p95),
                    s.count,
                    s.flagged,
                    s.undefined
                )?;
            }
        }
        Ok(())
    }
}

/// The base point as the model crate takes it: the model's or design's
/// defaults and the values set over them (a preset's, then the flags').
fn base(a: &SailArgs) -> Result<(SailSpec, Vec<(String, f64)>), CliError> {
    crate::sail::spec(a)?;
    let mut given: Vec<(String, f64)> = Vec::new();
    let origin = match (&a.design, &a.preset) {
        (Some(_), _) => crate::sail::origin(a)?,
        (None, Some(p)) => {
            let preset = sailstab_model::presets::preset(p)?;
            given.extend(preset.values().map(|(n, v)| (n.to_string(), v)));
            SailSpec::new(Model::from_name(&preset.model)?)
        }
        (None, None) => crate::sail::origin(a)?,
    };
    given.extend(a.given());
    Ok((origin, given))
}

/// `NAME=FROM:TO[:log]`.
fn parse_range(s: &str) -> Result<(String, f64, f64, bool), CliError> {
    let bad = |why: &str| CliError::Usage(format!("--range {s}: {why}"));
    let (name, rest) = s
        .split_once('=')
        .ok_or_else(|| bad("expected NAME=FROM:TO or NAME=FROM:TO:log"))?;
    let parts: Vec<&str> = rest.split(':').collect();
    let log = match parts.as_slice() {
        [_, _] => false,
        [_, _, "log"] => true,
        [_, _, other] => return Err(bad(&format!("'{other}' is not 'log'"))),
        _ => return Err(bad("expected FROM:TO or FROM:TO:log")),
    };
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| bad(&format!("'{t}' is not a number")))
    };
    Ok((
        canonical_name(name.trim()),
        num(parts[0])?,
        num(parts[1])?,
        log,
    ))
}

/// `I/N` with 1 ≤ I ≤ N.
fn parse_shard(s: &str) -> Result<(usize, usize), CliError> {
    let bad = |why: &str| CliError::Usage(format!("--shard {s}: {why}"));
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| bad("expected I/N, e.g. 3/8"))?;
    let num = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|_| bad(&format!("'{t}' is not a whole number")))
    };
    let (i, n) = (num(i)?, num(n)?);
    if n == 0 || i == 0 || i > n {
        return Err(bad("I must be between 1 and N"));
    }
    Ok((i, n))
}

fn usage(e: SimError) -> CliError {
    match e {
        SimError::Model(m) => m.into(),
        e => CliError::Usage(e.to_string()),
    }
}

/// The plan from the flags, checked.
pub fn plan(a: &EnsemblePlanArgs) -> Result<Plan, CliError> {
    let (origin, given) = base(&a.sail)?;
    let params = dop853_params(&a.integrator)?;
    let ranges: Vec<(String, f64, f64, bool)> = a
        .ranges
        .iter()
        .map(|r| parse_range(r))
        .collect::<Result<_, _>>()?;
    let vary_names: Vec<String> = a.vary.iter().map(|n| canonical_name(n.trim())).collect();
    let spec = crate::sail::spec(&a.sail)?;
    for (i, name) in vary_names.iter().enumerate() {
        if spec.param(name).is_none() {
            let known: Vec<&str> = spec.params().iter().map(|p| p.name).collect();
            return Err(CliError::Usage(format!(
                "--vary: '{name}' is not a parameter of the {} sail (it has {})",
                spec.name(),
                known.join(", ")
            )));
        }
        if vary_names[..i].contains(name) {
            return Err(CliError::Usage(format!("--vary: '{name}' is named twice")));
        }
    }
    for (name, ..) in &ranges {
        if !vary_names.contains(name) {
            return Err(CliError::Usage(format!(
                "--range {name}: '{name}' is not among --vary"
            )));
        }
    }
    let vary = vary_names
        .iter()
        .map(|name| {
            let (from, to, log) = ranges
                .iter()
                .rev()
                .find(|r| &r.0 == name)
                .map(|r| (r.1, r.2, r.3))
                .or_else(|| {
                    PAPER_RANGES
                        .iter()
                        .find(|r| r.0 == name)
                        .map(|r| (r.1, r.2, r.3))
                })
                .ok_or_else(|| {
                    CliError::Usage(format!(
                        "--vary {name}: no default range; give --range {name}=FROM:TO"
                    ))
                })?;
            Vary::spaced(name, from, to, a.values, log).map_err(usage)
        })
        .collect::<Result<Vec<Vary>, CliError>>()?;
    if !(a.t_end.is_finite() && a.t_end > 0.0) {
        return Err(CliError::Usage(format!(
            "--t-end {} must be finite and positive",
            a.t_end
        )));
    }
    if !(a.ic_max.is_finite() && a.ic_max >= 0.0) {
        return Err(CliError::Usage(format!(
            "--ic-max {} must be finite and at least 0",
            a.ic_max
        )));
    }
    Ok(Plan {
        origin,
        base: given,
        vary,
        ic_names: a.ic.iter().map(|n| n.trim().to_string()).collect(),
        ic_points: a.ic_points,
        ic_max: a.ic_max,
        t_end: a.t_end,
        params,
    })
}

/// A progress bar on stderr when it is a terminal.
fn progress(len: usize) -> Option<ProgressBar> {
    std::io::stderr().is_terminal().then(|| {
        let b = ProgressBar::new(len as u64);
        if let Ok(style) =
            ProgressStyle::with_template("{bar:40} {pos}/{len} trajectories, {per_sec}, ETA {eta}")
        {
            b.set_style(style);
        }
        b
    })
}

/// Runs `sailstab ensemble`.
pub fn run(a: &EnsembleArgs) -> Result<(), CliError> {
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    if shard.is_some() && (a.out.json || a.out.format.is_some()) {
        return Err(CliError::Usage(
            "--shard writes a shard file (JSON lines for merge): --format does not apply".into(),
        ));
    }
    let format = if shard.is_some() {
        Format::Json
    } else {
        a.out.format::<EnsembleReport>("ensemble")?
    };
    let sink = Sink::open(a.out.output.as_deref())?;
    let plan = plan(&a.plan)?;
    let groups = plan.groups().map_err(usage)?;
    plan.validate(&groups).map_err(usage)?;
    let settings = plan.settings().map_err(usage)?;
    let wanted: Vec<usize> = match shard {
        Some(s) => shard_jobs(plan.jobs(), s),
        None => (0..plan.jobs()).collect(),
    };
    let (journal, done) = match &a.trajectories {
        None => (None, Vec::new()),
        Some(path) if a.resume => {
            let (j, done) = Journal::resume(path, &settings)?;
            (Some(j), done)
        }
        Some(path) => (Some(Journal::create(path, &settings)?), Vec::new()),
    };
    let wanted_set: BTreeSet<usize> = wanted.iter().copied().collect();
    let mut have = BTreeSet::new();
    let mut records: Vec<Record> = Vec::new();
    for r in done {
        if wanted_set.contains(&r.job) && have.insert(r.job) {
            records.push(r);
        }
    }
    let todo: Vec<usize> = wanted
        .iter()
        .copied()
        .filter(|j| !have.contains(j))
        .collect();
    let bar = progress(wanted.len());
    if let Some(b) = &bar {
        b.set_position((wanted.len() - todo.len()) as u64);
    }
    let journal = Mutex::new(journal);
    let fresh = Mutex::new(Vec::with_capacity(todo.len()));
    let result = run_jobs(&plan, &groups, &todo, |r| {
        if let Some(j) = journal.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
            j.append(&r)
                .map_err(|e| SimError::Settings(format!("writing the trajectories file: {e}")))?;
        }
        fresh.lock().unwrap_or_else(|e| e.into_inner()).push(r);
        if let Some(b) = &bar {
            b.inc(1);
        }
        Ok(())
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    result.map_err(|e| match e {
        SimError::Model(m) => CliError::from(m),
        e => CliError::Numerical(e.to_string()),
    })?;
    records.extend(fresh.into_inner().unwrap_or_else(|e| e.into_inner()));
    match shard {
        Some(s) => sink.write(|w| write_shard(w, &settings, s, &records)),
        None => {
            let report = EnsembleReport(EnsembleResult {
                settings,
                groups: statistics(&groups, &records),
            });
            emit(&report, format, sink)
        }
    }
}

/// The whole ensemble in this process, without a journal (for `plot
/// ensemble`), with a progress bar on a terminal.
pub fn compute(a: &EnsemblePlanArgs) -> Result<EnsembleResult, CliError> {
    compute_with(a, &std::sync::atomic::AtomicBool::new(false))
}

/// [`compute`], stopped (an error) as soon as `cancel` is set.
pub fn compute_with(
    a: &EnsemblePlanArgs,
    cancel: &std::sync::atomic::AtomicBool,
) -> Result<EnsembleResult, CliError> {
    let plan = plan(a)?;
    let groups = plan.groups().map_err(usage)?;
    plan.validate(&groups).map_err(usage)?;
    let settings = plan.settings().map_err(usage)?;
    let jobs: Vec<usize> = (0..plan.jobs()).collect();
    let bar = progress(jobs.len());
    let records = Mutex::new(Vec::with_capacity(jobs.len()));
    run_jobs(&plan, &groups, &jobs, |r| {
        if cancel.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(SimError::Settings("interrupted".into()));
        }
        records.lock().unwrap_or_else(|e| e.into_inner()).push(r);
        if let Some(b) = &bar {
            b.inc(1);
        }
        Ok(())
    })
    .map_err(|e| CliError::Numerical(e.to_string()))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let records = records.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok(EnsembleResult {
        settings,
        groups: statistics(&groups, &records),
    })
}

/// Runs `sailstab merge`.
pub fn merge(a: &MergeArgs) -> Result<(), CliError> {
    let (format, sink) = a.out.prepare::<EnsembleReport>("merge")?;
    let (settings, records) = read_shards(&a.shards, |s| {
        let plan = Plan::from_settings(s).map_err(|e| e.to_string())?;
        Ok(plan.jobs())
    })?;
    let plan = Plan::from_settings(&settings).map_err(usage)?;
    if plan.settings().map_err(usage)? != settings {
        return Err(CliError::Usage(
            "the shards' settings are not ones this version of sailstab writes".into(),
        ));
    }
    let groups = plan.groups().map_err(usage)?;
    let report = EnsembleReport(EnsembleResult {
        settings,
        groups: statistics(&groups, &records),
    });
    emit(&report, format, sink)
}
