//! `sailstab simulate`: one trajectory of the full nonlinear equations
//! ([`sailstab_sim::sail::simulate`]).
//!
//! JSON summary (one object): `{"model", "params", "init" {NAME: offset},
//! "equilibrium" {NAME: value}, "settings" {"scales" (Appendix C's, with
//! E_L's factor `laser_energy`), "t_end", "rtol", "atol", "max_steps",
//! "samples"}, "outcome", "outcome_detail" {"t", "condition"}
//! (null when completed), "t_end" (where the run ended), "steps",
//! "accepted", "rejected", "rhs_evaluations", "peaks" {NAME: {"t",
//! "value"}}, "damping_time" {NAME: {"last_crossing", "envelope_fit",
//! "envelope_crossing", "flag"}}, "heat" {"W_gamma", "E_L", "r_H_final",
//! "r_H_max", "r_H_max_t"} (null where the model defines no heat),
//! "acceleration_y" {"y_over_t_squared", "half_equilibrium_acceleration"}}`
//! with NAME over the state components but y and vy, then r_H; the peaks
//! are of |q − q_eq|. `docs/dynamics.md` defines each quantity.
//!
//! Exit status: 0 when the run completed or left the model's validity
//! region (a finding, reported as the outcome and on stderr); 1 when it
//! diverged, its step size underflowed or it ran out of steps (the summary
//! is written first).

use crate::args::{SimRunArgs, SimulateArgs};
use crate::error::CliError;
use crate::output::{emit, Format, Report, Sink};
use crate::sail::build;
use sailstab_model::any::{AnySail, ParamValues};
use sailstab_sim::damping::{DampingTime, Peak};
use sailstab_sim::dop853::{Dop853Params, Outcome};
use sailstab_sim::sail::{offsets_by_name, r_h, simulate, SimError, Trajectory};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt;
use std::io::Write;

/// `--init NAME=VALUE` pairs, parsed (names not yet checked).
pub fn parse_init(init: &[String]) -> Result<Vec<(String, f64)>, CliError> {
    init.iter()
        .map(|s| {
            let (name, value) = s.split_once('=').ok_or_else(|| {
                CliError::Usage(format!("--init {s}: expected NAME=VALUE, e.g. x=0.5"))
            })?;
            let v: f64 = value
                .trim()
                .parse()
                .map_err(|_| CliError::Usage(format!("--init {s}: '{value}' is not a number")))?;
            Ok((name.trim().to_string(), v))
        })
        .collect()
}

impl From<SimError> for CliError {
    fn from(e: SimError) -> Self {
        match e {
            SimError::Model(m) => m.into(),
            e => CliError::Usage(e.to_string()),
        }
    }
}

/// The integrator's settings from the flags, checked.
pub fn dop853_params(a: &crate::args::IntegratorArgs) -> Result<Dop853Params, CliError> {
    let p = Dop853Params {
        rtol: a.rtol,
        atol: a.atol,
        max_steps: a.max_steps,
        ..Dop853Params::default()
    };
    p.validate()
        .map_err(|e| CliError::Usage(format!("--{e}")))?;
    Ok(p)
}

#[derive(Serialize)]
struct Settings {
    /// The nominal scales (Appendix C), E_L's factor among them.
    scales: sailstab_model::any::SiScales,
    t_end: f64,
    rtol: f64,
    atol: f64,
    max_steps: usize,
    samples: usize,
}

#[derive(Serialize)]
pub struct OutcomeDetail {
    pub t: f64,
    pub condition: Option<String>,
}

/// An outcome's time and condition (None when completed).
pub fn outcome_detail(o: &Outcome) -> Option<OutcomeDetail> {
    match o {
        Outcome::Completed => None,
        Outcome::LeftValidRegion { t, condition } => Some(OutcomeDetail {
            t: *t,
            condition: Some(condition.clone()),
        }),
        Outcome::Diverged { t } | Outcome::MaxStepsReached { t } => Some(OutcomeDetail {
            t: *t,
            condition: None,
        }),
        Outcome::StepSizeTooSmall { t, h } => Some(OutcomeDetail {
            t: *t,
            condition: Some(format!("step size {h:e}")),
        }),
    }
}

#[derive(Serialize)]
struct HeatJson {
    #[serde(rename = "W_gamma")]
    w_gamma: f64,
    #[serde(rename = "E_L")]
    e_l: f64,
    #[serde(rename = "r_H_final")]
    r_h_final: f64,
    #[serde(rename = "r_H_max")]
    r_h_max: f64,
    #[serde(rename = "r_H_max_t")]
    r_h_max_t: f64,
}

#[derive(Serialize)]
struct AccelerationY {
    /// y(T)/T² at the run's end.
    y_over_t_squared: f64,
    /// Half the equilibrium's ÿ: what y/t² tends to while the lateral
    /// motion stays small.
    half_equilibrium_acceleration: f64,
}

/// The report of `sailstab simulate`.
#[derive(Serialize)]
pub struct SimulateReport {
    model: &'static str,
    params: ParamValues,
    init: BTreeMap<&'static str, f64>,
    equilibrium: BTreeMap<&'static str, f64>,
    settings: Settings,
    outcome: &'static str,
    outcome_detail: Option<OutcomeDetail>,
    t_end: f64,
    steps: usize,
    accepted: usize,
    rejected: usize,
    rhs_evaluations: usize,
    peaks: BTreeMap<&'static str, Peak>,
    damping_time: BTreeMap<&'static str, DampingTime>,
    heat: Option<HeatJson>,
    acceleration_y: Option<AccelerationY>,
    #[serde(skip)]
    order: Vec<&'static str>,
    #[serde(skip)]
    run: Trajectory,
}

impl SimulateReport {
    fn new(sail: &AnySail, offsets: &[f64], settings: Settings, run: Trajectory) -> Self {
        let names = run.names.clone();
        let summary = &run.summary;
        let order: Vec<&'static str> = summary.decays.iter().map(|(n, _)| *n).collect();
        let acceleration_y = names.iter().position(|n| *n == "y").and_then(|iy| {
            let a = sail.equilibrium().ok()?.acceleration_y;
            let y = run.states.last()?[iy];
            let t = *run.times.last()?;
            Some(AccelerationY {
                y_over_t_squared: y / (t * t),
                half_equilibrium_acceleration: 0.5 * a,
            })
        });
        SimulateReport {
            model: sail.name(),
            params: sail.values(),
            init: names
                .iter()
                .zip(offsets)
                .filter(|(_, o)| **o != 0.0)
                .map(|(n, o)| (*n, *o))
                .collect(),
            equilibrium: names
                .iter()
                .zip(&run.equilibrium)
                .map(|(n, v)| (*n, *v))
                .collect(),
            settings,
            outcome: run.outcome.name(),
            outcome_detail: outcome_detail(&run.outcome),
            t_end: run.t,
            steps: run.stats.steps,
            accepted: run.stats.accepted,
            rejected: run.stats.rejected,
            rhs_evaluations: run.stats.rhs_evaluations,
            peaks: summary.decays.iter().map(|(n, d)| (*n, d.peak)).collect(),
            damping_time: summary
                .decays
                .iter()
                .map(|(n, d)| (*n, d.damping_time))
                .collect(),
            heat: summary.heat.map(|h| HeatJson {
                w_gamma: h.w_gamma,
                e_l: h.e_l,
                r_h_final: h.r_h_final,
                r_h_max: h.r_h_max,
                r_h_max_t: h.r_h_max_t,
            }),
            acceleration_y,
            order,
            run,
        }
    }

    /// The time series as CSV: `t,` the state names, `W_gamma,E_L,r_H`
    /// (the heat columns empty where the model defines no heat).
    fn write_series_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let run = &self.run;
        let mut buf = zmij::Buffer::new();
        let mut line = Vec::with_capacity(256);
        line.extend_from_slice(b"t");
        for n in run.names.iter().chain(&["W_gamma", "E_L", "r_H"]) {
            line.push(b',');
            line.extend_from_slice(n.as_bytes());
        }
        line.push(b'\n');
        w.write_all(&line)?;
        for (k, t) in run.times.iter().enumerate() {
            line.clear();
            line.extend_from_slice(buf.format(*t).as_bytes());
            for v in &run.states[k] {
                line.push(b',');
                line.extend_from_slice(buf.format(*v).as_bytes());
            }
            let (wg, el) = (run.heat[k], run.laser_energy[k]);
            for v in [wg, el, r_h(wg, el)] {
                line.push(b',');
                if run.heat_defined {
                    line.extend_from_slice(buf.format(v).as_bytes());
                }
            }
            line.push(b'\n');
            w.write_all(&line)?;
        }
        Ok(())
    }

    /// The time series as JSON: `{"names", "t": […], NAME: […], "W_gamma",
    /// "E_L", "r_H"}` (the heat null where the model defines none).
    fn write_series_json(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let run = &self.run;
        let mut doc = serde_json::Map::new();
        let names: Vec<&str> = run.names.clone();
        doc.insert("names".into(), serde_json::json!(names));
        doc.insert("t".into(), serde_json::json!(run.times));
        for (i, n) in run.names.iter().enumerate() {
            doc.insert((*n).into(), serde_json::json!(run.column(i)));
        }
        let heat = |v: Vec<f64>| {
            if run.heat_defined {
                serde_json::json!(v)
            } else {
                serde_json::Value::Null
            }
        };
        let r = run.r_h();
        doc.insert("W_gamma".into(), heat(run.heat.clone()));
        doc.insert("E_L".into(), heat(run.laser_energy.clone()));
        doc.insert("r_H".into(), heat(r));
        serde_json::to_writer(&mut *w, &doc)?;
        w.write_all(b"\n")
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.6}"))
}

impl fmt::Display for SimulateReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "model: {}", self.model)?;
        let init: Vec<String> = self.init.iter().map(|(n, v)| format!("{n}={v}")).collect();
        writeln!(
            f,
            "start: equilibrium + ({})",
            if init.is_empty() {
                "no offset".into()
            } else {
                init.join(", ")
            }
        )?;
        write!(f, "outcome: {} at t = {}", self.outcome, self.t_end)?;
        if let Some(OutcomeDetail {
            condition: Some(c), ..
        }) = &self.outcome_detail
        {
            write!(f, " ({c})")?;
        }
        writeln!(
            f,
            "\nsteps: {} ({} accepted, {} rejected), {} right-hand sides; rtol {:e}, atol {:e}",
            self.steps,
            self.accepted,
            self.rejected,
            self.rhs_evaluations,
            self.settings.rtol,
            self.settings.atol
        )?;
        writeln!(
            f,
            "{:<8} {:>10} {:>13} {:>13} {:>13} {:>13}  flag",
            "", "peak t", "peak |q|", "last 1/e", "envelope fit", "envelope 1/e"
        )?;
        for n in &self.order {
            let (p, d) = (&self.peaks[n], &self.damping_time[n]);
            writeln!(
                f,
                "{n:<8} {:>10.4} {:>13.6e} {:>13} {:>13} {:>13}  {}",
                p.t,
                p.value,
                opt(d.last_crossing),
                opt(d.envelope_fit),
                opt(d.envelope_crossing),
                d.flag.map_or("", |f| f.name())
            )?;
        }
        if let Some(h) = &self.heat {
            writeln!(
                f,
                "heat: W_gamma {:.6e}, E_L {:.6e}, E_L/W_gamma {:.4e}; r_H final {:.6e}, max {:.6e} at t = {:.4}",
                h.w_gamma,
                h.e_l,
                h.e_l / h.w_gamma,
                h.r_h_final,
                h.r_h_max,
                h.r_h_max_t
            )?;
        } else {
            writeln!(f, "heat: not defined for this model")?;
        }
        if let Some(a) = &self.acceleration_y {
            writeln!(
                f,
                "y/t^2 at the end {:.6}, half the equilibrium acceleration {:.6}",
                a.y_over_t_squared, a.half_equilibrium_acceleration
            )?;
        }
        Ok(())
    }
}

impl Report for SimulateReport {
    const FORMATS: &'static [Format] = &[Format::Text, Format::Json, Format::Csv];

    fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        self.write_series_csv(w)
    }
}

/// The sail, the offsets and the integrator's settings from the flags,
/// checked.
pub fn prepare(r: &SimRunArgs) -> Result<(AnySail, Vec<f64>, Dop853Params), CliError> {
    let sail = build(&r.sail)?;
    let names = sail.state_names();
    let offsets = offsets_by_name(&names, &parse_init(&r.init)?)
        .map_err(|e| CliError::Usage(format!("--init: {e}")))?;
    let params = dop853_params(&r.integrator)?;
    if !(r.t_end.is_finite() && r.t_end > 0.0) {
        return Err(CliError::Usage(format!(
            "--t-end {} must be finite and positive",
            r.t_end
        )));
    }
    if r.samples < 2 {
        return Err(CliError::Usage("--samples must be at least 2".into()));
    }
    Ok((sail, offsets, params))
}

/// One run from the flags (for `plot time|heat`).
pub fn trajectory(r: &SimRunArgs) -> Result<(AnySail, Trajectory), CliError> {
    let (sail, offsets, params) = prepare(r)?;
    let run = simulate(&sail, &offsets, r.t_end, &params, r.samples)?;
    Ok((sail, run))
}

/// Runs `sailstab simulate`.
pub fn run(a: &SimulateArgs) -> Result<(), CliError> {
    let out = crate::output::OutputArgs {
        format: a.format,
        json: a.json,
        output: None,
    };
    let format = out.format::<SimulateReport>("simulate")?;
    if format == Format::Markdown {
        return Err(CliError::Usage("simulate has no markdown form".into()));
    }
    let series = Sink::open(a.output.as_deref())?;
    let series_json = a
        .output
        .as_ref()
        .and_then(|p| p.extension())
        .is_some_and(|e| e == "json");
    let (sail, offsets, params) = prepare(&a.run)?;
    let mut best = f64::INFINITY;
    let mut run = None;
    for _ in 0..if a.timing { a.timing_runs } else { 1 } {
        let start = std::time::Instant::now();
        run = Some(simulate(
            &sail,
            &offsets,
            a.run.t_end,
            &params,
            a.run.samples,
        )?);
        best = best.min(start.elapsed().as_secs_f64());
    }
    let run = run.ok_or_else(|| CliError::Numerical("no run".into()))?;
    if a.timing {
        eprintln!(
            "sailstab: simulate took {:.3} ms (best of {})",
            best * 1e3,
            a.timing_runs
        );
    }
    let settings = Settings {
        scales: sail.si_scales(),
        t_end: a.run.t_end,
        rtol: params.rtol,
        atol: params.atol,
        max_steps: params.max_steps,
        samples: a.run.samples,
    };
    let report = SimulateReport::new(&sail, &offsets, settings, run);
    if let Some(_path) = &a.output {
        series.write(|w| {
            if series_json {
                report.write_series_json(w)
            } else {
                report.write_series_csv(w)
            }
        })?;
    }
    emit(&report, format, Sink::Stdout)?;
    match &report.run.outcome {
        Outcome::Completed => Ok(()),
        Outcome::LeftValidRegion { t, condition } => {
            eprintln!(
                "sailstab: the sail left the model's valid region at t = {t} ({condition}); \
                 the run ends there"
            );
            Ok(())
        }
        o => Err(CliError::Numerical(format!(
            "the integration failed: {} at t = {}",
            o.name(),
            report.t_end
        ))),
    }
}
