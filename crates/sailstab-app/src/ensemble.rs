//! `sailstab ensemble` and `sailstab merge` ([`sailstab_sim::ensemble`],
//! [`sailstab_sim::journal`]).
//!
//! JSON result ([`EnsembleDocument`]): `{"settings": {…every resolved
//! option…}, "quantities": [names], "groups": [{"vary", "index", "value",
//! "params", "trajectories", "outcomes", "flags", "rhs_evaluations",
//! "stats": {QUANTITY: {"p5", "p25", "p50", "p75", "p95", "count",
//! "flagged", "undefined"}}}]}`; CSV: one row per group and quantity.
//! `docs/dynamics.md` defines the quantities.

pub use crate::axis::RangeRequest;
use crate::document::{csv_error, csv_num, csv_opt_num, csv_writer, Document, Format};
use crate::error::{field, field_is, usage, AppError};
use crate::sail::SailRequest;
use crate::simulate::{horizon, IntegratorRequest};
use crate::work::{too_many, Work, MAX_TRAJECTORIES};
use sailstab_sails::any::canonical_name;
use sailstab_sim::ensemble::{
    run_jobs, statistics, EnsembleResult, Group, Plan, Record, Settings, Vary, PAPER_IC,
    PAPER_RANGES,
};
use sailstab_sim::journal::{read_shards, shard_jobs, Journal};
use sailstab_sim::sail::SimError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::fmt;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Mutex;

/// An ensemble's plan as a request gives it, each part optional (the
/// defaults: the paper's Sec. VI design).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EnsembleOptions {
    /// The parameters varied one at a time [default: the paper's five].
    pub vary: Option<Vec<String>>,
    /// Values per varied parameter, ends included [default: 7].
    pub values: Option<usize>,
    /// Ranges that replace the paper's (every one named among `vary`).
    pub ranges: Vec<RangeRequest>,
    /// The state components offset from the equilibrium [default: x, θ, ẋ,
    /// θ̇].
    pub ic: Option<Vec<String>>,
    /// Values per component, from −ic_max to ic_max [default: 7].
    pub ic_points: Option<usize>,
    /// [default: 0.15]
    pub ic_max: Option<f64>,
    /// The horizon of every trajectory [default: 1000].
    pub t_end: Option<f64>,
    pub integrator: IntegratorRequest,
}

/// `sailstab ensemble`: a plan, checked, with its groups resolved.
#[derive(Debug, Clone)]
pub struct EnsembleRequest {
    pub plan: Plan,
    pub groups: Vec<Group>,
    pub settings: Settings,
}

impl EnsembleRequest {
    pub const VALUES: usize = 7;
    pub const IC_POINTS: usize = 7;
    pub const IC_MAX: f64 = 0.15;
    pub const T_END: f64 = 1000.0;

    /// The parameters varied when none are named: the paper's.
    pub fn default_vary() -> Vec<String> {
        PAPER_RANGES.iter().map(|r| r.0.to_string()).collect()
    }

    /// The components offset when none are named: the paper's.
    pub fn default_ic() -> Vec<String> {
        PAPER_IC.map(String::from).to_vec()
    }

    /// The plan about the base point `sail`, checked: every varied
    /// parameter the sail's, once, with a range (the paper's, or one of
    /// `ranges`, each of which must be among them; a value `sail` gives a
    /// varied parameter is the other groups' base, refused where it is
    /// varied alone); at least one value and
    /// one initial condition; every group a valid sail; the components in
    /// every group's state; a finite positive horizon and a finite
    /// amplitude ≥ 0; valid integrator settings.
    pub fn new(sail: SailRequest, o: &EnsembleOptions) -> Result<Self, AppError> {
        let spec = sail.spec();
        let params = o.integrator.params()?;
        let values = o.values.unwrap_or(Self::VALUES);
        let ic_points = o.ic_points.unwrap_or(Self::IC_POINTS);
        if values == 0 {
            return Err(usage(format!("{} must be at least 1", field("values"))));
        }
        if ic_points < 2 {
            return Err(usage(format!(
                "{}: at least 2 (one point is the zero offset alone, where every trajectory \
                 starts at the equilibrium)",
                field_is("ic_points", ic_points)
            )));
        }
        let vary_names: Vec<String> = o
            .vary
            .clone()
            .unwrap_or_else(Self::default_vary)
            .iter()
            .map(|n| canonical_name(n.trim()))
            .collect();
        if vary_names.is_empty() {
            return Err(usage(format!(
                "{}: name at least one parameter",
                field("vary")
            )));
        }
        for (i, name) in vary_names.iter().enumerate() {
            if spec.param(name).is_none() {
                let known: Vec<&str> = spec.params().iter().map(|p| p.name.as_ref()).collect();
                return Err(usage(format!(
                    "{}: '{name}' is not a parameter of the {} sail (it has {})",
                    field("vary"),
                    spec.name(),
                    known.join(", ")
                )));
            }
            if vary_names[..i].contains(name) {
                return Err(usage(format!("{}: '{name}' is named twice", field("vary"))));
            }
            // A varied parameter's given value is the base the other groups
            // use; varied alone, no group would use it.
            if let (Some(given), 1) = (sail.sets(name), vary_names.len()) {
                return Err(usage(format!(
                    "{} conflicts with {}: the varied parameter takes its group's values \
                     (give them with {}), and no other group is varied to use it as their base",
                    sail.quoted(given),
                    field_is("vary", name),
                    field_is("range", format!("{name}=FROM:TO"))
                )));
            }
        }
        let ic_names = o.ic.clone().unwrap_or_else(Self::default_ic);
        let per_group = (ic_points as u128).checked_pow(ic_names.len() as u32);
        let total = per_group
            .and_then(|g| g.checked_mul(values as u128))
            .and_then(|g| g.checked_mul(vary_names.len() as u128))
            .unwrap_or(u128::MAX);
        if total > MAX_TRAJECTORIES as u128 {
            return Err(too_many(
                &format!(
                    "{} and {} ({} components, {} varied) give trajectories",
                    field_is("values", values),
                    field_is("ic_points", ic_points),
                    ic_names.len(),
                    vary_names.len()
                ),
                total,
                MAX_TRAJECTORIES,
                300,
            ));
        }
        let ranges: Vec<RangeRequest> = o
            .ranges
            .iter()
            .map(|r| RangeRequest {
                name: canonical_name(r.name.trim()),
                ..r.clone()
            })
            .collect();
        for r in &ranges {
            if !vary_names.contains(&r.name) {
                return Err(usage(format!(
                    "{}: '{}' is not among {}",
                    field_is("range", format!("{}={}:{}", r.name, r.from, r.to)),
                    r.name,
                    field("vary")
                )));
            }
        }
        let vary = vary_names
            .iter()
            .map(|name| {
                let (from, to, spacing) = ranges
                    .iter()
                    .rev()
                    .find(|r| &r.name == name)
                    .map(|r| (r.from, r.to, r.spacing))
                    .or_else(|| {
                        PAPER_RANGES
                            .iter()
                            .find(|r| r.0 == name)
                            .map(|r| (r.1, r.2, r.3))
                    })
                    .ok_or_else(|| {
                        usage(format!(
                            "{}: no default range; give {}",
                            field_is("vary", name),
                            field_is("range", format!("{name}=FROM:TO"))
                        ))
                    })?;
                Ok(Vary::spaced(name, from, to, values, spacing)?)
            })
            .collect::<Result<Vec<Vary>, AppError>>()?;
        let t_end = horizon(o.t_end.unwrap_or(Self::T_END))?;
        let ic_max = o.ic_max.unwrap_or(Self::IC_MAX);
        if !(ic_max.is_finite() && ic_max >= 0.0) {
            return Err(usage(format!(
                "{} must be finite and at least 0",
                field_is("ic_max", ic_max)
            )));
        }
        let (origin, base) = sail.base();
        let plan = Plan {
            origin,
            base,
            vary,
            ic_names: o
                .ic
                .clone()
                .unwrap_or_else(Self::default_ic)
                .iter()
                .map(|n| n.trim().to_string())
                .collect(),
            ic_points,
            ic_max,
            t_end,
            params,
        };
        let groups = plan.groups()?;
        plan.validate(&groups)?;
        let settings = plan.settings()?;
        Ok(EnsembleRequest {
            plan,
            groups,
            settings,
        })
    }

    /// The request a file's settings describe (a merge, a figure).
    pub fn from_settings(settings: &Settings) -> Result<Self, AppError> {
        let plan = Plan::from_settings(settings)?;
        let groups = plan.groups()?;
        if &plan.settings()? != settings {
            return Err(usage(
                "the settings are not ones this version of sailstab writes",
            ));
        }
        Ok(EnsembleRequest {
            plan,
            groups,
            settings: settings.clone(),
        })
    }
}

/// How a run keeps its records: in memory only, or also in a journal (to
/// resume), and all jobs or one shard's.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunOptions {
    /// Append every finished trajectory to this file.
    pub trajectories: Option<PathBuf>,
    /// Continue the run recorded in `trajectories`.
    pub resume: bool,
    /// Run only shard (I, N): the jobs j with j mod N = I − 1.
    pub shard: Option<(usize, usize)>,
}

impl RunOptions {
    /// The options, checked: `resume` needs `trajectories`; a shard is
    /// 1 ≤ I ≤ N.
    pub fn new(
        trajectories: Option<PathBuf>,
        resume: bool,
        shard: Option<(usize, usize)>,
    ) -> Result<Self, AppError> {
        if resume && trajectories.is_none() {
            return Err(usage(format!(
                "{} needs {}",
                field("resume"),
                field("trajectories")
            )));
        }
        if let Some((i, n)) = shard {
            if n == 0 || i == 0 || i > n {
                return Err(usage(format!(
                    "{}: I must be between 1 and N",
                    field_is("shard", format!("{i}/{n}"))
                )));
            }
        }
        Ok(RunOptions {
            trajectories,
            resume,
            shard,
        })
    }
}

/// Runs the jobs `o` asks for (a shard's or all), the ones a resumed
/// journal holds read back, the others computed in parallel; the records,
/// each job once.
pub fn run(r: &EnsembleRequest, o: &RunOptions, work: &Work) -> Result<Vec<Record>, AppError> {
    let wanted: Vec<usize> = match o.shard {
        Some(s) => shard_jobs(r.plan.jobs(), s),
        None => (0..r.plan.jobs()).collect(),
    };
    let (journal, done) = match &o.trajectories {
        None => (None, Vec::new()),
        Some(path) if o.resume => {
            let (j, done) = Journal::resume(path, &r.settings)?;
            (Some(j), done)
        }
        Some(path) => (Some(Journal::create(path, &r.settings)?), Vec::new()),
    };
    let wanted_set: BTreeSet<usize> = wanted.iter().copied().collect();
    let mut have = BTreeSet::new();
    let mut records: Vec<Record> = Vec::new();
    for rec in done {
        if wanted_set.contains(&rec.job) && have.insert(rec.job) {
            records.push(rec);
        }
    }
    let todo: Vec<usize> = wanted
        .iter()
        .copied()
        .filter(|j| !have.contains(j))
        .collect();
    let steps = work.resumed(wanted.len(), wanted.len() - todo.len(), "trajectories");
    let journal = Mutex::new(journal);
    let fresh = Mutex::new(Vec::with_capacity(todo.len()));
    run_jobs(&r.plan, &r.groups, &todo, |rec| {
        if work.cancelled() {
            return Err(SimError::Cancelled);
        }
        if let Some(j) = journal.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
            j.append(&rec)
                .map_err(|e| SimError::Io(format!("writing the trajectories file: {e}")))?;
        }
        fresh.lock().unwrap_or_else(|e| e.into_inner()).push(rec);
        steps.advance(1);
        Ok(())
    })
    .map_err(|e| match e {
        SimError::Model(m) => AppError::from(m),
        SimError::Cancelled => AppError::Cancelled,
        SimError::Io(m) => AppError::Io(std::io::Error::other(m)),
        e => AppError::Numerical(e.to_string()),
    })?;
    records.extend(fresh.into_inner().unwrap_or_else(|e| e.into_inner()));
    Ok(records)
}

/// The groups' statistics from every job's record.
pub fn summarise(r: &EnsembleRequest, records: &[Record]) -> EnsembleDocument {
    let quantities = r.plan.quantities();
    EnsembleDocument(EnsembleResult {
        settings: r.settings.clone(),
        quantities: quantities.names(),
        groups: statistics(&r.groups, &quantities, records),
    })
}

/// The whole ensemble in this process, without a journal.
pub fn ensemble(r: &EnsembleRequest, work: &Work) -> Result<EnsembleDocument, AppError> {
    let records = run(r, &RunOptions::default(), work)?;
    Ok(summarise(r, &records))
}

/// `sailstab merge`: the shard files of one ensemble, put together into the
/// result the unsharded run gives (shards of other settings, duplicates
/// and missing ones refused).
pub fn merge(shards: &[PathBuf]) -> Result<EnsembleDocument, AppError> {
    // A shard file that is not there, or not a file, is bad input.
    for p in shards {
        if !p.is_file() {
            return Err(usage(format!(
                "{}: no such shard file (give the files an ensemble with {} wrote)",
                p.display(),
                field("shard")
            )));
        }
    }
    let (settings, records): (Settings, Vec<Record>) = read_shards(shards, |s: &Settings| {
        let plan = Plan::from_settings(s).map_err(|e| e.to_string())?;
        Ok(plan.jobs())
    })?;
    let r = EnsembleRequest::from_settings(&settings)
        .map_err(|e| usage(format!("the shards' settings: {e}")))?;
    Ok(summarise(&r, &records))
}

/// The document of `ensemble` and `merge`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct EnsembleDocument(pub EnsembleResult);

/// The quantities the readable form shows (medians), where the ensemble
/// has them.
const SHOWN: [&str; 7] = [
    "dt_x",
    "dt_vx",
    "dt_theta",
    "dt_vtheta",
    "dt_r_H",
    "r_H_final",
    "W_gamma",
];

impl EnsembleDocument {
    /// The quantities the readable form shows: the paper's where the
    /// ensemble has them, else its first seven.
    fn shown(&self) -> Vec<&str> {
        let q = &self.0.quantities;
        let paper: Vec<&str> = SHOWN
            .into_iter()
            .filter(|s| q.iter().any(|n| n == s))
            .collect();
        if paper.is_empty() {
            q.iter().take(7).map(String::as_str).collect()
        } else {
            paper
        }
    }
}

impl fmt::Display for EnsembleDocument {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.0.settings;
        writeln!(
            f,
            "ensemble: {} trajectories to t = {}, {} initial conditions per group; medians \
             over unflagged trajectories:",
            s.trajectories,
            s.t_end,
            self.0.groups.first().map_or(0, |g| g.trajectories)
        )?;
        let shown = self.shown();
        write!(f, "{:<10} {:>2} {:>11}", "vary", "#", "value")?;
        for q in &shown {
            write!(f, " {q:>11}")?;
        }
        writeln!(f, "  flagged trajectories (in which quantities); outcomes")?;
        for g in &self.0.groups {
            write!(f, "{:<10} {:>2} {:>11.5e}", g.vary, g.index, g.value)?;
            for q in &shown {
                match g.stats.get(*q).and_then(|s| s.p50) {
                    Some(v) => write!(f, " {v:>11.5e}")?,
                    None => write!(f, " {:>11}", "-")?,
                }
            }
            // Trajectories by flag, then the quantities flagged (counts of
            // trajectories each).
            let mut flags: Vec<String> = g
                .flagged_trajectories
                .iter()
                .map(|(k, v)| format!("{} {v}/{}", k.name(), g.trajectories))
                .collect();
            let quantities: Vec<String> = g
                .stats
                .iter()
                .filter(|(_, s)| s.flagged > 0)
                .map(|(q, s)| format!("{q} {}", s.flagged))
                .collect();
            if !quantities.is_empty() {
                flags.push(format!("({})", quantities.join(", ")));
            }
            let outcomes: Vec<String> = g
                .outcomes
                .iter()
                .map(|(k, v)| format!("{} {v}", k.name()))
                .collect();
            writeln!(
                f,
                "  {}; {}",
                if flags.is_empty() {
                    "none".into()
                } else {
                    flags.join(" ")
                },
                outcomes.join(", ")
            )?;
        }
        Ok(())
    }
}

/// A row of an ensemble's CSV form: a group's statistics of one quantity.
#[derive(Serialize)]
struct StatsRow<'a> {
    vary: &'a str,
    index: usize,
    #[serde(serialize_with = "csv_num")]
    value: f64,
    quantity: &'a str,
    #[serde(serialize_with = "csv_opt_num")]
    p5: Option<f64>,
    #[serde(serialize_with = "csv_opt_num")]
    p25: Option<f64>,
    #[serde(serialize_with = "csv_opt_num")]
    p50: Option<f64>,
    #[serde(serialize_with = "csv_opt_num")]
    p75: Option<f64>,
    #[serde(serialize_with = "csv_opt_num")]
    p95: Option<f64>,
    count: usize,
    flagged: usize,
    undefined: usize,
}

impl Document for EnsembleDocument {
    const FORMATS: &'static [Format] = &[Format::Text, Format::Json, Format::Csv];

    /// One row per group and quantity ([`StatsRow`]).
    fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let mut out = csv_writer(w);
        for g in &self.0.groups {
            for q in &self.0.quantities {
                let Some(s) = g.stats.get(q) else { continue };
                out.serialize(StatsRow {
                    vary: &g.vary,
                    index: g.index,
                    value: g.value,
                    quantity: q,
                    p5: s.p5,
                    p25: s.p25,
                    p50: s.p50,
                    p75: s.p75,
                    p95: s.p95,
                    count: s.count,
                    flagged: s.flagged,
                    undefined: s.undefined,
                })
                .map_err(csv_error)?;
            }
        }
        out.flush()
    }
}
