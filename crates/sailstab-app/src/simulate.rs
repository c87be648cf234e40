//! `sailstab simulate`: one trajectory of the full nonlinear equations
//! ([`sailstab_sim::sail::simulate`]).
//!
//! JSON summary ([`SimulateDocument`]): `{"model", "params", "init" {NAME:
//! offset}, "equilibrium" {NAME: value}, "components" (the summary's
//! order), "settings" {"scales" (Appendix C's, with E_L's factor
//! `laser_energy`), "t_end", "rtol", "atol", "max_steps", "samples"},
//! "outcome", "outcome_detail" {"t", "condition"} (null when completed),
//! "t_end" (where the run ended), "steps", "accepted", "rejected",
//! "rhs_evaluations", "peaks" {NAME: {"t", "value"}}, "damping_time" {NAME:
//! {"last_crossing", "envelope_fit", "envelope_crossing", "flag",
//! "envelope_flag"}}, "heat"
//! {"W_gamma", "E_L", "r_H_final", "r_H_max", "r_H_max_t"} (null where the
//! model defines no heat), "acceleration_y" {"y_over_t_squared",
//! "half_equilibrium_acceleration", "late", "equilibrium"}}` with NAME over the state components
//! but y and vy, then r_H; the peaks are of |q − q_eq|. `docs/dynamics.md`
//! defines each quantity.
//!
//! The time series ([`Series`]): CSV `t,` the state names,
//! `W_gamma,E_L,r_H` (the heat columns empty where the model defines no
//! heat); JSON `{"names", "t", NAME: […], "W_gamma", "E_L", "r_H"}` (the
//! heat null then). Both are read back by [`Series::read`].

use crate::document::{csv_error, csv_reader, csv_writer, Document, Format};
use crate::error::{field, field_is, usage, AppError};
use crate::sail::SailRequest;
use crate::work::{too_many, MAX_POINTS};
use sailstab_sails::any::{AnySail, ParamValues, SiScales};
use sailstab_sim::damping::{DampingTime, Peak};
use sailstab_sim::dop853::{Dop853Params, Outcome, OutcomeKind};
use sailstab_sim::ensemble::check_horizon;
pub use sailstab_sim::envelope::Band;
use sailstab_sim::sail::{offsets_by_name, simulate_until as run_simulation, Trajectory};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::io::Write;

/// The integrator's settings a request gives: DOP853's tolerances and its
/// step budget (the defaults: [`Dop853Params::default`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IntegratorRequest {
    pub rtol: Option<f64>,
    pub atol: Option<f64>,
    pub max_steps: Option<usize>,
}

impl IntegratorRequest {
    /// The settings, checked ([`Dop853Params::validate`]).
    pub fn params(&self) -> Result<Dop853Params, AppError> {
        let d = Dop853Params::default();
        let p = d
            .with_rtol(self.rtol.unwrap_or(d.rtol))
            .with_atol(self.atol.unwrap_or(d.atol))
            .with_max_steps(self.max_steps.unwrap_or(d.max_steps));
        // The message starts with the field it is about (`rtol = 0 must …`).
        p.validate().map_err(|e| {
            let (name, rest) = e.split_once(' ').unwrap_or((&e, ""));
            usage(format!("{} {rest}", field(name)))
        })?;
        Ok(p)
    }
}

/// A horizon, checked ([`check_horizon`]), in the field's words.
pub(crate) fn horizon(t_end: f64) -> Result<f64, AppError> {
    check_horizon(t_end).map(|_| t_end).map_err(|_| {
        usage(format!(
            "{} must be finite and positive",
            field_is("t_end", t_end)
        ))
    })
}

/// `sailstab simulate`: a sail, the offsets from its equilibrium by state
/// name, the horizon, the integrator's settings and the number of samples
/// of the time series.
#[derive(Debug, Clone)]
pub struct SimulateRequest {
    pub sail: SailRequest,
    pub resolved: AnySail,
    /// One offset per state component (unnamed ones 0).
    pub offsets: Vec<f64>,
    pub t_end: f64,
    pub params: Dop853Params,
    pub samples: usize,
    /// Time bins of each quantity's range from the dense output (a
    /// figure's pixel columns gather them); 0 (the default) for none.
    pub bands: usize,
}

impl SimulateRequest {
    /// The default horizon (the paper's Fig. 4).
    pub const T_END: f64 = 1000.0;
    /// The default number of samples of the time series.
    pub const SAMPLES: usize = 10_001;

    /// The request, checked: the offsets' names against the sail's state,
    /// a finite positive horizon, at least two samples, valid integrator
    /// settings.
    pub fn new(
        sail: SailRequest,
        init: &[(String, f64)],
        t_end: Option<f64>,
        integrator: &IntegratorRequest,
        samples: Option<usize>,
    ) -> Result<Self, AppError> {
        let resolved = sail.sail()?;
        let names = resolved.state_names();
        let offsets =
            offsets_by_name(&names, init).map_err(|e| usage(format!("{}: {e}", field("init"))))?;
        // A start already outside the valid region is bad input, not a run
        // that left it at t = 0 (where the equilibrium cannot be found,
        // the run reports that).
        if let Ok(eq) = resolved.equilibrium() {
            let z0: Vec<f64> = eq.state.iter().zip(&offsets).map(|(a, b)| a + b).collect();
            if let Err(e) = resolved.rhs(&z0) {
                return Err(usage(format!(
                    "{}: the start (the equilibrium plus the offsets) is outside the sail's \
                     valid region: {e}",
                    field("init")
                )));
            }
        }
        let params = integrator.params()?;
        let t_end = horizon(t_end.unwrap_or(Self::T_END))?;
        let samples = samples.unwrap_or(Self::SAMPLES);
        if samples < 2 {
            return Err(usage(format!("{} must be at least 2", field("samples"))));
        }
        if samples > MAX_POINTS {
            let each = 8 * (names.len() as u128 + 4);
            return Err(too_many(
                &field_is("samples", samples),
                samples as u128,
                MAX_POINTS,
                each,
            ));
        }
        Ok(SimulateRequest {
            sail,
            resolved,
            offsets,
            t_end,
            params,
            samples,
            bands: 0,
        })
    }
}

/// The run's settings, resolved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimSettings {
    /// The nominal scales (Appendix C), E_L's factor among them.
    pub scales: SiScales,
    pub t_end: f64,
    pub rtol: f64,
    pub atol: f64,
    pub max_steps: usize,
    pub samples: usize,
}

/// Where and why a run ended early.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutcomeDetail {
    pub t: f64,
    pub condition: Option<String>,
}

/// An outcome's time and condition (None when completed).
pub fn outcome_detail(o: &Outcome) -> Option<OutcomeDetail> {
    let t = o.t()?;
    let condition = match o {
        Outcome::LeftValidRegion { condition, .. } => Some(condition.clone()),
        Outcome::StepSizeTooSmall { h, .. } => Some(format!("step size {h:e}")),
        _ => None,
    };
    Some(OutcomeDetail { t, condition })
}

/// The heat at the run's end (paper Sec. V).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeatJson {
    #[serde(rename = "W_gamma")]
    pub w_gamma: f64,
    #[serde(rename = "E_L")]
    pub e_l: f64,
    #[serde(rename = "r_H_final")]
    pub r_h_final: f64,
    #[serde(rename = "r_H_max")]
    pub r_h_max: f64,
    #[serde(rename = "r_H_max_t")]
    pub r_h_max_t: f64,
}

/// The sail's motion along the beam.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AccelerationY {
    /// y(T)/T² at the run's end.
    pub y_over_t_squared: f64,
    /// Half the equilibrium's ÿ: what y/t² tends to while the lateral
    /// motion stays small.
    pub half_equilibrium_acceleration: f64,
    /// The late acceleration (v_y(T) − v_y(t_m))/(T − t_m), t_m the sample
    /// nearest T/2: what the equilibrium's ÿ is once the lateral motion
    /// has died down (docs/dynamics.md, "late ÿ").
    #[serde(default)]
    pub late: Option<f64>,
    /// The equilibrium's ÿ.
    #[serde(default)]
    pub equilibrium: Option<f64>,
}

/// The time series of a run: the sample times, every state component
/// there, and the energies where the sail defines its heat.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    pub names: Vec<String>,
    pub t: Vec<f64>,
    /// One column per state component, in `names`' order.
    pub columns: Vec<Vec<f64>>,
    pub energies: Option<SeriesEnergies>,
}

/// W_Γ, E_L and r_H = W_Γ/E_L at the sample times.
#[derive(Debug, Clone, PartialEq)]
pub struct SeriesEnergies {
    pub w_gamma: Vec<f64>,
    pub e_l: Vec<f64>,
    pub r_h: Vec<f64>,
}

impl Series {
    fn of(run: &Trajectory) -> Series {
        Series {
            names: run.names.iter().map(|n| n.to_string()).collect(),
            t: run.times.clone(),
            columns: (0..run.names.len()).map(|i| run.column(i)).collect(),
            energies: run.energies.as_ref().map(|e| SeriesEnergies {
                w_gamma: e.w_gamma.clone(),
                e_l: e.e_l.clone(),
                r_h: e.r_h(),
            }),
        }
    }

    /// The column called `name` (a state component, `W_gamma`, `E_L`,
    /// `r_H`).
    pub fn get(&self, name: &str) -> Option<&Vec<f64>> {
        if let Some(i) = self.names.iter().position(|n| n == name) {
            return self.columns.get(i);
        }
        let e = self.energies.as_ref()?;
        match name {
            "W_gamma" => Some(&e.w_gamma),
            "E_L" => Some(&e.e_l),
            "r_H" => Some(&e.r_h),
            _ => None,
        }
    }

    /// The fewest samples per oscillation among the state components but
    /// y and ẏ, read off the samples alone (for a series whose sail is not
    /// at hand): 2 × samples / turning points, a turning point being a
    /// sample above or below both neighbours. A component sampled finely
    /// turns twice a period, so this is its samples per period; one
    /// sampled below the Nyquist rate turns at nearly every other sample
    /// and reads 3 or 4. None where no component turns.
    pub fn samples_per_oscillation(&self) -> Option<f64> {
        let n = self.t.len();
        self.names
            .iter()
            .zip(&self.columns)
            .filter(|(name, _)| !matches!(name.as_str(), "y" | "vy"))
            .filter_map(|(_, c)| {
                let turns = c
                    .windows(3)
                    .filter(|w| (w[1] - w[0]) * (w[2] - w[1]) < 0.0)
                    .count();
                (turns > 0).then(|| 2.0 * n as f64 / turns as f64)
            })
            .min_by(f64::total_cmp)
    }

    /// The CSV form: `t,` the state names, `W_gamma,E_L,r_H` (empty where
    /// the sail defines no heat), every number in its shortest round-trip
    /// digits.
    pub fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let mut out = csv_writer(w);
        let header = std::iter::once("t")
            .chain(self.names.iter().map(String::as_str))
            .chain(ENERGY_COLUMNS);
        out.write_record(header).map_err(csv_error)?;
        let mut buf = zmij::Buffer::new();
        let mut row = csv::ByteRecord::new();
        for (k, t) in self.t.iter().enumerate() {
            row.clear();
            row.push_field(buf.format(*t).as_bytes());
            for c in &self.columns {
                row.push_field(buf.format(c[k]).as_bytes());
            }
            for i in 0..3 {
                match &self.energies {
                    Some(e) => {
                        row.push_field(buf.format([e.w_gamma[k], e.e_l[k], e.r_h[k]][i]).as_bytes())
                    }
                    None => row.push_field(b""),
                }
            }
            out.write_byte_record(&row).map_err(csv_error)?;
        }
        out.flush()
    }

    /// The JSON form: `{"names", "t", NAME: […], "W_gamma", "E_L", "r_H"}`.
    pub fn write_json(&self, w: &mut dyn Write) -> std::io::Result<()> {
        serde_json::to_writer(&mut *w, self)?;
        w.write_all(b"\n")
    }

    /// A series from the text [`Series::write_csv`] or
    /// [`Series::write_json`] wrote (JSON when it starts with `{`).
    pub fn read(text: &str) -> Result<Series, String> {
        if text.trim_start().starts_with('{') {
            return serde_json::from_str(text).map_err(|e| e.to_string());
        }
        let (mut rdr, header) = csv_reader(text)?;
        let n = header.len();
        if header.first().map(String::as_str) != Some("t")
            || n < 4
            || header[n - 3..] != ENERGY_COLUMNS
        {
            return Err(format!(
                "the header is not t,NAME…,{} (a simulate time series)",
                ENERGY_COLUMNS.join(",")
            ));
        }
        let names = header[1..n - 3].to_vec();
        let mut cols: Vec<Vec<Option<f64>>> = vec![Vec::new(); n];
        for (k, row) in rdr.deserialize::<Vec<Option<f64>>>().enumerate() {
            let row = row.map_err(|e| format!("line {}: {e}", k + 2))?;
            for (c, v) in cols.iter_mut().zip(row) {
                c.push(v);
            }
        }
        let all = |c: &[Option<f64>], name: &str| -> Result<Vec<f64>, String> {
            c.iter()
                .map(|v| v.ok_or_else(|| format!("column {name} has an empty field")))
                .collect()
        };
        let t = all(&cols[0], "t")?;
        let columns = names
            .iter()
            .enumerate()
            .map(|(i, name)| all(&cols[i + 1], name))
            .collect::<Result<Vec<_>, _>>()?;
        let energy = &cols[n - 3..];
        let energies = if energy.iter().all(|c| c.iter().all(Option::is_none)) {
            None
        } else {
            Some(SeriesEnergies {
                w_gamma: all(&energy[0], "W_gamma")?,
                e_l: all(&energy[1], "E_L")?,
                r_h: all(&energy[2], "r_H")?,
            })
        };
        Ok(Series {
            names,
            t,
            columns,
            energies,
        })
    }
}

/// The energy columns of a series, after the state's.
const ENERGY_COLUMNS: [&str; 3] = ["W_gamma", "E_L", "r_H"];

impl Serialize for Series {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("names", &self.names)?;
        m.serialize_entry("t", &self.t)?;
        for (n, c) in self.names.iter().zip(&self.columns) {
            m.serialize_entry(n, c)?;
        }
        let e = self.energies.as_ref();
        m.serialize_entry("W_gamma", &e.map(|e| &e.w_gamma))?;
        m.serialize_entry("E_L", &e.map(|e| &e.e_l))?;
        m.serialize_entry("r_H", &e.map(|e| &e.r_h))?;
        m.end()
    }
}

impl<'de> Deserialize<'de> for Series {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let mut m = serde_json::Map::<String, serde_json::Value>::deserialize(d)?;
        let names: Vec<String> = match m.remove("names") {
            Some(v) => serde_json::from_value(v).map_err(D::Error::custom)?,
            None => return Err(D::Error::missing_field("names")),
        };
        let mut take = |key: &str| -> Result<Option<Vec<f64>>, D::Error> {
            match m.remove(key) {
                None | Some(serde_json::Value::Null) => Ok(None),
                Some(v) => serde_json::from_value(v)
                    .map(Some)
                    .map_err(D::Error::custom),
            }
        };
        let t = take("t")?.ok_or_else(|| D::Error::missing_field("t"))?;
        let columns = names
            .iter()
            .map(|n| take(n)?.ok_or_else(|| D::Error::custom(format!("no column {n}"))))
            .collect::<Result<Vec<_>, _>>()?;
        let energies = match (take("W_gamma")?, take("E_L")?, take("r_H")?) {
            (Some(w_gamma), Some(e_l), Some(r_h)) => Some(SeriesEnergies { w_gamma, e_l, r_h }),
            (None, None, None) => None,
            _ => return Err(D::Error::custom("W_gamma, E_L and r_H: all or none")),
        };
        Ok(Series {
            names,
            t,
            columns,
            energies,
        })
    }
}

/// The document of `sailstab simulate`: the run's summary, and its time
/// series (not part of the JSON summary: [`Series`] is written on its own).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulateDocument {
    pub model: String,
    pub params: ParamValues,
    pub init: BTreeMap<String, f64>,
    pub equilibrium: BTreeMap<String, f64>,
    /// The components the summary reports, in the state's order.
    pub components: Vec<String>,
    pub settings: SimSettings,
    pub outcome: OutcomeKind,
    pub outcome_detail: Option<OutcomeDetail>,
    pub t_end: f64,
    pub steps: usize,
    pub accepted: usize,
    pub rejected: usize,
    pub rhs_evaluations: usize,
    pub peaks: BTreeMap<String, Peak>,
    pub damping_time: BTreeMap<String, DampingTime>,
    pub heat: Option<HeatJson>,
    pub acceleration_y: Option<AccelerationY>,
    /// The time series' samples against the fastest mode of the
    /// linearisation at rest (none where no mode oscillates or the sail
    /// cannot be linearised).
    #[serde(default)]
    pub sampling: Option<Sampling>,
    #[serde(skip)]
    pub series: Series,
    /// Each quantity's range in the request's time bins (none unless asked
    /// for): the run's own values between the samples.
    #[serde(skip)]
    pub bands: Vec<(String, Band)>,
}

/// How finely the time series samples the fastest oscillation: the
/// period 2π/max|Im λ| of the linearisation at rest, the samples' spacing
/// and their number per period. Below [`Sampling::ENOUGH`] per period, a
/// curve drawn through the samples aliases (a figure drawn live does not:
/// it reads the dense output).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sampling {
    pub fastest_period: f64,
    pub interval: f64,
    pub per_period: f64,
}

impl Sampling {
    /// Samples per period below which the series is called undersampled.
    pub const ENOUGH: f64 = 10.0;

    /// The sampling of `samples` points over [0, `t_end`] against `sail`'s
    /// fastest mode.
    pub fn of(sail: &AnySail, t_end: f64, samples: usize) -> Option<Sampling> {
        // The frequencies only (no bounds needed for a sampling advice).
        let c = sail.linearise().ok()?.char_poly;
        let roots = sailstab_poly::poly::Poly::new(&c).ok()?.roots().ok()?;
        let omega = roots.roots.iter().map(|r| r.im.abs()).fold(0.0, f64::max);
        if omega.is_nan() || omega <= 0.0 || samples < 2 {
            return None;
        }
        let fastest_period = std::f64::consts::TAU / omega;
        let interval = t_end / (samples - 1) as f64;
        Some(Sampling {
            fastest_period,
            interval,
            per_period: fastest_period / interval,
        })
    }

    pub fn undersampled(&self) -> bool {
        self.per_period < Self::ENOUGH
    }

    /// The warning for an undersampled series: what it is, and the
    /// samples (after `flag`: `--samples `, `samples=`) that would give
    /// [`Sampling::ENOUGH`] per period.
    pub fn warning(&self, t_end: f64, flag: &str) -> String {
        let need = (Self::ENOUGH * t_end / self.fastest_period).ceil() as u64 + 1;
        format!(
            "the time series has {:.1} samples per period of the fastest mode \
             (2π/max|Im λ| = {:.4}), fewer than {}: drawn through its samples it aliases; \
             {flag}{need} gives {} (a live `plot time` reads the run itself)",
            self.per_period,
            self.fastest_period,
            Self::ENOUGH,
            Self::ENOUGH
        )
    }
}

/// Runs the request.
pub fn simulate(r: &SimulateRequest) -> Result<SimulateDocument, AppError> {
    simulate_until(r, &crate::work::Work::quiet())
}

/// [`simulate`], stopped within an integration step when `work` is
/// cancelled ([`AppError::Cancelled`]).
pub fn simulate_until(
    r: &SimulateRequest,
    work: &crate::work::Work,
) -> Result<SimulateDocument, AppError> {
    let stop = Some(work.cancel);
    let run = run_simulation(
        &r.resolved,
        &r.offsets,
        r.t_end,
        &r.params,
        (r.samples, r.bands),
        stop,
    )?;
    if run.outcome.kind() == OutcomeKind::Interrupted {
        return Err(AppError::Cancelled);
    }
    Ok(document(r, run))
}

fn document(r: &SimulateRequest, run: Trajectory) -> SimulateDocument {
    let sail = &r.resolved;
    let names = &run.names;
    let summary = &run.summary;
    let acceleration_y = names.iter().position(|n| *n == "y").and_then(|iy| {
        let a = sail.equilibrium().ok()?.acceleration_y;
        let y = run.states.last()?[iy];
        let t = *run.times.last()?;
        let ivy = names.iter().position(|n| *n == "vy");
        let late = ivy.and_then(|ivy| {
            let t0 = *run.times.first()?;
            let half = 0.5 * (t0 + t);
            let m = run
                .times
                .iter()
                .enumerate()
                .min_by(|a, b| (a.1 - half).abs().total_cmp(&(b.1 - half).abs()))?
                .0;
            let dt = t - run.times[m];
            let end = run.states.last()?[ivy];
            (dt > 0.0).then(|| (end - run.states[m][ivy]) / dt)
        });
        Some(AccelerationY {
            y_over_t_squared: y / (t * t),
            half_equilibrium_acceleration: 0.5 * a,
            late,
            equilibrium: Some(a),
        })
    });
    let sampling = Sampling::of(sail, r.t_end, r.samples);
    SimulateDocument {
        sampling,
        model: sail.name().to_string(),
        params: sail.values(),
        init: names
            .iter()
            .zip(&r.offsets)
            .filter(|(_, o)| **o != 0.0)
            .map(|(n, o)| (n.to_string(), *o))
            .collect(),
        equilibrium: names
            .iter()
            .zip(&run.equilibrium)
            .map(|(n, v)| (n.to_string(), *v))
            .collect(),
        components: summary.decays.iter().map(|(n, _)| n.to_string()).collect(),
        settings: SimSettings {
            scales: sail.si_scales(),
            t_end: r.t_end,
            rtol: r.params.rtol,
            atol: r.params.atol,
            max_steps: r.params.max_steps,
            samples: r.samples,
        },
        outcome: run.outcome.kind(),
        outcome_detail: outcome_detail(&run.outcome),
        t_end: run.t,
        steps: run.stats.steps,
        accepted: run.stats.accepted,
        rejected: run.stats.rejected,
        rhs_evaluations: run.stats.rhs_evaluations,
        peaks: summary
            .decays
            .iter()
            .map(|(n, d)| (n.to_string(), d.peak))
            .collect(),
        damping_time: summary
            .decays
            .iter()
            .map(|(n, d)| (n.to_string(), d.damping_time))
            .collect(),
        heat: summary.heat.map(|h| HeatJson {
            w_gamma: h.w_gamma,
            e_l: h.e_l,
            r_h_final: h.r_h_final,
            r_h_max: h.r_h_max,
            r_h_max_t: h.r_h_max_t,
        }),
        acceleration_y,
        series: Series::of(&run),
        bands: run.bands.clone(),
    }
}

impl SimulateDocument {
    /// Why the run is a failure, if it is one: it diverged, its step size
    /// underflowed or it ran out of steps (leaving the valid region is a
    /// finding, not a failure).
    pub fn failure(&self) -> Option<String> {
        match self.outcome {
            OutcomeKind::Completed | OutcomeKind::LeftValidRegion => None,
            o => Some(format!(
                "the integration failed: {} at t = {}",
                o.name(),
                self.t_end
            )),
        }
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |v| format!("{v:.6}"))
}

impl fmt::Display for SimulateDocument {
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
        write!(f, "outcome: {} at t = {}", self.outcome.name(), self.t_end)?;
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
        for n in &self.components {
            let (Some(p), Some(d)) = (self.peaks.get(n), self.damping_time.get(n)) else {
                continue;
            };
            writeln!(
                f,
                "{n:<8} {:>10.4} {:>13.6e} {:>13} {:>13} {:>13}  {}",
                p.t,
                p.value,
                opt(d.last_crossing),
                opt(d.envelope_fit),
                opt(d.envelope_crossing),
                match (d.flag, d.envelope_flag) {
                    (f, e) if f == e => f.map_or(String::new(), |f| f.name().to_string()),
                    (f, Some(e)) => format!(
                        "{}envelope fit: {}",
                        f.map_or(String::new(), |f| format!("{}; ", f.name())),
                        e.name()
                    ),
                    (f, None) => f.map_or(String::new(), |f| f.name().to_string()),
                }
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
            match (a.late, a.equilibrium) {
                (Some(late), Some(eq)) => writeln!(
                    f,
                    "acceleration along the beam: late d2y/dt2 {late:.6} (v_y over the run's \
                     second half), the equilibrium's {eq:.6}"
                )?,
                _ => writeln!(
                    f,
                    "y/t^2 at the end {:.6}, half the equilibrium acceleration {:.6}",
                    a.y_over_t_squared, a.half_equilibrium_acceleration
                )?,
            }
            if a.equilibrium.is_some_and(|e| e < 0.0) {
                writeln!(
                    f,
                    "warning: the equilibrium's acceleration along the beam is negative: the \
                     beam pushes the sail backwards"
                )?;
            }
        }
        if let Some(s) = &self.sampling {
            writeln!(
                f,
                "sampling: {} samples, {:.1} per period of the fastest mode (2π/max|Im λ| = {:.4})",
                self.settings.samples, s.per_period, s.fastest_period
            )?;
        }
        Ok(())
    }
}

impl Document for SimulateDocument {
    const FORMATS: &'static [Format] = &[Format::Text, Format::Json, Format::Csv];

    /// The time series.
    fn write_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        self.series.write_csv(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run() -> SimulateDocument {
        let init = [("x".to_string(), 0.1), ("vtheta".to_string(), 0.05)];
        let r = SimulateRequest::new(
            SailRequest::default(),
            &init,
            Some(50.0),
            &IntegratorRequest::default(),
            Some(101),
        )
        .unwrap();
        simulate(&r).unwrap()
    }

    /// The time series as written, in both forms, reads back the same.
    #[test]
    fn a_series_reads_back_from_csv_and_json() {
        let doc = run();
        let s = &doc.series;
        assert_eq!(s.t.len(), 101);
        assert!(s.energies.is_some());
        for write in [Series::write_csv, Series::write_json] {
            let mut buf = Vec::new();
            write(s, &mut buf).unwrap();
            let back = Series::read(std::str::from_utf8(&buf).unwrap()).unwrap();
            assert_eq!(&back, s);
        }
        let summary = serde_json::to_string(&doc).unwrap();
        let back: SimulateDocument = serde_json::from_str(&summary).unwrap();
        assert_eq!(back.peaks, doc.peaks);
        assert_eq!(back.series, Series::default());
    }

    #[test]
    fn bad_settings_name_their_field() {
        let req = |t: Option<f64>, samples: Option<usize>, init: &[(String, f64)]| {
            SimulateRequest::new(
                SailRequest::default(),
                init,
                t,
                &IntegratorRequest::default(),
                samples,
            )
            .unwrap_err()
            .to_string()
        };
        assert!(req(Some(0.0), None, &[]).contains("t_end = 0"));
        assert!(req(None, Some(1), &[]).contains("samples"));
        let e = req(None, None, &[("zeta".into(), 0.1)]);
        assert!(e.starts_with("init: 'zeta'"), "{e}");
        let bad = IntegratorRequest {
            rtol: Some(0.0),
            ..Default::default()
        };
        let e = bad.params().unwrap_err().to_string();
        assert!(e.starts_with("rtol = 0"), "{e}");
    }
}
