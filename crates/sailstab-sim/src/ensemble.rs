//! Ensembles of trajectories (paper Sec. VI, Figs. 6–7): one parameter
//! varied at a time over N values about a base point, and for each value a
//! grid of initial offsets; each trajectory summarised by its damping times,
//! peak r_H and heat, and each group by the percentiles of those.
//!
//! The work is a list of jobs numbered 0… in a fixed order (groups in the
//! order of the varied parameters then their index, initial conditions in
//! the grid's order, its first component slowest); a job's [`Record`]
//! depends on nothing but the plan and its number, so the records can be
//! computed in any order, on any number of threads or machines, and put
//! together ([`statistics`]) into the same result.

use crate::damping::Flag;
use crate::dop853::{Dop853Params, Outcome, OutcomeKind};
use crate::sail::{simulate_decays, SimError};
use rayon::prelude::*;
use sailstab_design::file::Design;
use sailstab_model::grid::{self, Spacing};
use sailstab_sails::any::{canonical_name, AnySail, Model, SailSpec};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

/// The quantities each trajectory of a built-in model's ensemble gives,
/// in the order records and statistics list them: the last-crossing
/// damping times (`dt_…`), the envelope-fit ones (`dt_…_envelope`), the
/// peak r_H, r_H at the horizon and W_Γ there (the paper's Figs. 6–7).
pub const QUANTITIES: [&str; 13] = [
    "dt_x",
    "dt_vx",
    "dt_theta",
    "dt_vtheta",
    "dt_r_H",
    "dt_x_envelope",
    "dt_vx_envelope",
    "dt_theta_envelope",
    "dt_vtheta_envelope",
    "dt_r_H_envelope",
    "r_H_max",
    "r_H_final",
    "W_gamma",
];

/// The components whose damping times a built-in model's quantities name.
const DECAYING: [&str; 5] = ["x", "vx", "theta", "vtheta", "r_H"];

/// What each trajectory of an ensemble reports, in order: the damping
/// times (last crossing, then envelope fit) of `decaying`, the peaks of
/// `peaks`, and the heat (r_H's peak and final value, W_Γ) where the sail
/// defines it.
#[derive(Debug, Clone, PartialEq)]
pub struct Quantities {
    pub decaying: Vec<String>,
    pub peaks: Vec<String>,
    pub heat: bool,
}

impl Quantities {
    /// A built-in model's: the paper's columns ([`QUANTITIES`]).
    pub fn paper() -> Quantities {
        Quantities {
            decaying: DECAYING.map(String::from).to_vec(),
            peaks: Vec::new(),
            heat: true,
        }
    }

    /// A design's: the damping times and peaks of each of its state
    /// components but y and ẏ (and of r_H where it defines its heat), and
    /// the heat.
    pub fn of_design(state_names: &[&str], heat: bool) -> Quantities {
        let own: Vec<String> = crate::sail::decaying_components(state_names)
            .into_iter()
            .map(|i| state_names[i].to_string())
            .collect();
        let mut decaying = own.clone();
        if heat {
            decaying.push("r_H".into());
        }
        Quantities {
            decaying,
            peaks: own,
            heat,
        }
    }

    /// The quantities' names, in the records' order.
    pub fn names(&self) -> Vec<String> {
        let mut out: Vec<String> = self.decaying.iter().map(|n| format!("dt_{n}")).collect();
        out.extend(self.decaying.iter().map(|n| format!("dt_{n}_envelope")));
        out.extend(self.peaks.iter().map(|n| format!("peak_{n}")));
        if self.heat {
            out.extend(["r_H_max", "r_H_final", "W_gamma"].map(String::from));
        }
        out
    }
}

/// One varied parameter: its name, the values it takes and their spacing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vary {
    pub name: String,
    pub values: Vec<f64>,
    #[serde(default)]
    pub spacing: Spacing,
}

impl Vary {
    /// `n` values from `from` to `to` ([`grid::spaced`]), increasing.
    pub fn spaced(
        name: &str,
        from: f64,
        to: f64,
        n: usize,
        spacing: Spacing,
    ) -> Result<Vary, SimError> {
        let bad = |why: String| SimError::Settings(format!("range of {name}: {why}"));
        if n > 1 && from >= to {
            return Err(bad(format!("{from}:{to} is empty or inverted")));
        }
        let values = grid::spaced(from, to, n, spacing).map_err(|e| bad(e.to_string()))?;
        Ok(Vary {
            name: canonical_name(name),
            values,
            spacing,
        })
    }
}

/// The paper's Sec. VI ranges: (name, from, to, spacing), and the
/// parameters an ensemble varies by default.
pub const PAPER_RANGES: [(&str, f64, f64, Spacing); 5] = [
    ("delta0", 0.0, 0.3, Spacing::Linear),
    ("epsilon", 0.1, 0.4, Spacing::Linear),
    ("phi_ratio", 1.05, 1.2, Spacing::Linear),
    ("k_ratio", 1.1, 5.6, Spacing::Linear),
    ("gamma", 0.01, 0.1, Spacing::Log),
];

/// The paper's initial offsets' components (Sec. VI): x, θ, ẋ, θ̇.
pub const PAPER_IC: [&str; 4] = ["x", "theta", "vx", "vtheta"];

/// Every setting that decides an ensemble's result, resolved: the base
/// point's model (or design, by its text) and parameters, the varied
/// parameters and their values, the initial-condition grid, the horizon and
/// the integrator's settings. Its hash ([`crate::journal::settings_hash`])
/// identifies journals and shards.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub atol: f64,
    /// The base point's resolved parameters.
    pub base: BTreeMap<String, Option<f64>>,
    /// The values set over the model's or design's defaults, in order.
    pub base_given: Vec<(String, f64)>,
    /// A design's file text, so that shards merge without the file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design: Option<String>,
    /// The design's response tables (its path for each as the file names
    /// it, and the table's text), for the same reason.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub design_tables: Vec<(String, String)>,
    pub ic_max: f64,
    pub ic_names: Vec<String>,
    pub ic_points: usize,
    pub ic_values: Vec<f64>,
    pub max_steps: usize,
    /// The model's or the design's name.
    pub model: String,
    pub rtol: f64,
    pub t_end: f64,
    pub trajectories: usize,
    pub vary: Vec<Vary>,
}

/// Checks a horizon: finite and positive.
pub fn check_horizon(t_end: f64) -> Result<(), SimError> {
    if t_end.is_finite() && t_end > 0.0 {
        Ok(())
    } else {
        Err(SimError::Settings(format!(
            "t_end = {t_end} must be finite and positive"
        )))
    }
}

/// Everything that decides an ensemble's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The base point (each group changes one parameter of it): the
    /// model's or design's defaults, and the parameters set over them, in
    /// order, as [`SailSpec::set`] takes them (a preset's values, then the
    /// flags'), so that a value given relative to a minimum stays relative
    /// as the minimum moves with the varied parameter.
    pub origin: SailSpec,
    pub base: Vec<(String, f64)>,
    pub vary: Vec<Vary>,
    /// The initial offsets' components (by state name) and the grid of
    /// `ic_points` values from −ic_max to ic_max in each.
    pub ic_names: Vec<String>,
    pub ic_points: usize,
    pub ic_max: f64,
    pub t_end: f64,
    pub params: Dop853Params,
}

/// One group: a varied parameter at one of its values.
#[derive(Debug, Clone)]
pub struct Group {
    pub vary: String,
    /// 1…N.
    pub index: usize,
    pub value: f64,
    pub sail: AnySail,
}

impl Plan {
    /// The base point's spec.
    pub fn base_spec(&self) -> Result<SailSpec, SimError> {
        let mut spec = self.origin.clone();
        for (name, v) in &self.base {
            spec.set(name, *v)
                .map_err(|e| SimError::Settings(format!("the base point: {e}")))?;
        }
        Ok(spec)
    }

    /// The plan that [`Plan::settings`] describes (for `merge`, which has
    /// only the shards' settings, and for a figure drawn from a file).
    pub fn from_settings(v: &Settings) -> Result<Plan, SimError> {
        let origin = match &v.design {
            Some(text) => {
                let tables = |path: &str| {
                    v.design_tables
                        .iter()
                        .find(|(p, _)| p == path)
                        .map(|(_, text)| text.clone())
                        .ok_or_else(|| format!("table '{path}' is not in the settings"))
                };
                let d = Design::parse_with(text, &tables)
                    .map_err(|e| SimError::Settings(format!("settings: the design: {e}")))?;
                SailSpec::design(Arc::new(d))
            }
            None => SailSpec::new(
                Model::from_name(&v.model)
                    .map_err(|e| SimError::Settings(format!("settings: {e}")))?,
            ),
        };
        Ok(Plan {
            origin,
            base: v.base_given.clone(),
            vary: v.vary.clone(),
            ic_names: v.ic_names.clone(),
            ic_points: v.ic_points,
            ic_max: v.ic_max,
            t_end: v.t_end,
            params: Dop853Params {
                rtol: v.rtol,
                atol: v.atol,
                max_steps: v.max_steps,
                ..Dop853Params::default()
            },
        })
    }

    /// What each trajectory reports: the paper's columns for a built-in
    /// model, a design's own components ([`Quantities::of_design`]).
    pub fn quantities(&self) -> Quantities {
        match self.origin.resolve() {
            Ok(AnySail::Design(d)) => {
                let names = d.state_names();
                Quantities::of_design(&names, d.design().has_dissipated_power())
            }
            _ => Quantities::paper(),
        }
    }

    /// The groups, each resolved (an invalid point is an error naming it).
    pub fn groups(&self) -> Result<Vec<Group>, SimError> {
        let mut groups = Vec::new();
        for v in &self.vary {
            let base = self.base_spec()?;
            for (k, &value) in v.values.iter().enumerate() {
                let sail = base
                    .with(&v.name, value)
                    .and_then(|s| s.resolve())
                    .map_err(|e| {
                        SimError::Settings(format!("{} = {value} (index {}): {e}", v.name, k + 1))
                    })?;
                groups.push(Group {
                    vary: v.name.clone(),
                    index: k + 1,
                    value,
                    sail,
                });
            }
        }
        Ok(groups)
    }

    /// Initial conditions per group: ic_points to the power of the number of
    /// components.
    pub fn ics_per_group(&self) -> usize {
        self.ic_points.pow(self.ic_names.len() as u32)
    }

    /// The number of jobs.
    pub fn jobs(&self) -> usize {
        self.vary.iter().map(|v| v.values.len()).sum::<usize>() * self.ics_per_group()
    }

    /// The grid's values in one component: −A…A in ic_points steps (0 alone
    /// for one point).
    pub fn ic_values(&self) -> Vec<f64> {
        let n = self.ic_points;
        (0..n)
            .map(|k| {
                if n == 1 {
                    0.0
                } else {
                    self.ic_max * (2.0 * k as f64 / (n - 1) as f64 - 1.0)
                }
            })
            .collect()
    }

    /// Initial condition `ic` of a group: one value per component of
    /// [`Plan::ic_names`], the first slowest.
    pub fn ic(&self, ic: usize) -> Vec<f64> {
        let values = self.ic_values();
        let n = self.ic_points;
        let d = self.ic_names.len();
        (0..d)
            .map(|c| values[(ic / n.pow((d - 1 - c) as u32)) % n])
            .collect()
    }

    /// Every setting that decides the result, resolved ([`Settings`]).
    pub fn settings(&self) -> Result<Settings, SimError> {
        let base = self
            .base_spec()?
            .resolve()
            .map_err(|e| SimError::Settings(format!("the base point: {e}")))?;
        let (design, design_tables) = match &base {
            AnySail::Design(d) => (
                Some(d.design().source.clone()),
                d.design().table_texts.clone(),
            ),
            _ => (None, Vec::new()),
        };
        Ok(Settings {
            atol: self.params.atol,
            base: base.values().0,
            base_given: self.base.clone(),
            design,
            design_tables,
            ic_max: self.ic_max,
            ic_names: self.ic_names.clone(),
            ic_points: self.ic_points,
            ic_values: self.ic_values(),
            max_steps: self.params.max_steps,
            model: base.name().to_string(),
            rtol: self.params.rtol,
            t_end: self.t_end,
            trajectories: self.jobs(),
            vary: self.vary.clone(),
        })
    }

    /// Checks the plan: at least one group and one initial condition, the
    /// components named once and present in every group's state, a positive
    /// finite horizon and amplitude, valid integrator settings.
    pub fn validate(&self, groups: &[Group]) -> Result<(), SimError> {
        let bad = |m: String| Err(SimError::Settings(m));
        if self.vary.is_empty() {
            return bad("nothing to vary".into());
        }
        if self.ic_points == 0 {
            return bad("at least one initial-condition point is needed".into());
        }
        if !(self.ic_max.is_finite() && self.ic_max >= 0.0) {
            return bad(format!("ic_max = {} must be finite and ≥ 0", self.ic_max));
        }
        check_horizon(self.t_end)?;
        self.params.validate().map_err(SimError::Settings)?;
        for (i, n) in self.ic_names.iter().enumerate() {
            if self.ic_names[..i].contains(n) {
                return bad(format!("initial-condition component '{n}' is named twice"));
            }
        }
        for g in groups {
            let names = g.sail.state_names();
            for n in &self.ic_names {
                if !names.contains(&n.as_str()) {
                    return bad(format!(
                        "'{n}' is not a state component of the {} sail (it has {})",
                        g.sail.name(),
                        names.join(", ")
                    ));
                }
            }
        }
        Ok(())
    }
}

/// One finished trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// The job's number, its group's position and its initial condition's.
    pub job: usize,
    pub group: usize,
    pub ic: usize,
    /// The initial offsets, in the plan's components.
    pub init: Vec<f64>,
    pub outcome: OutcomeKind,
    pub steps: usize,
    pub rhs_evaluations: usize,
    /// The plan's [`Quantities`] in order (None where undefined).
    pub values: Vec<Option<f64>>,
    /// Their flags, None where the value is to be read.
    pub flags: Vec<Option<Flag>>,
}

/// Runs job `job` of `plan` on `groups` ([`Plan::groups`]), reporting
/// `quantities` ([`Plan::quantities`]).
pub fn run_job(
    plan: &Plan,
    groups: &[Group],
    quantities: &Quantities,
    job: usize,
) -> Result<Record, SimError> {
    let per = plan.ics_per_group();
    let (group, ic) = (job / per, job % per);
    let g = &groups[group];
    let names = g.sail.state_names();
    let init = plan.ic(ic);
    let mut offsets = vec![0.0; names.len()];
    for (n, v) in plan.ic_names.iter().zip(&init) {
        if let Some(i) = names.iter().position(|m| m == n) {
            offsets[i] = *v;
        }
    }
    let summarised: Vec<String> = (quantities.decaying.iter())
        .chain(&quantities.peaks)
        .cloned()
        .collect();
    let run = simulate_decays(&g.sail, &offsets, plan.t_end, &plan.params, &summarised)?;
    let completed = run.outcome == Outcome::Completed;
    let decay = |name: &str| run.summary.decays.iter().find(|(n, _)| *n == name);
    let mut values = Vec::new();
    let mut flags = Vec::new();
    for envelope in [false, true] {
        for name in &quantities.decaying {
            match decay(name) {
                Some((_, d)) => {
                    let t = &d.damping_time;
                    values.push(if envelope {
                        t.envelope_fit
                    } else {
                        t.last_crossing
                    });
                    flags.push(if envelope { t.envelope_flag } else { t.flag });
                }
                None => {
                    values.push(None);
                    flags.push(None);
                }
            }
        }
    }
    let early = (!completed).then_some(Flag::RunEndedEarly);
    for name in &quantities.peaks {
        // A peak is noise where its damping time is (no offset, or not
        // clear of the run's noise floor).
        let d = decay(name).map(|(_, d)| d);
        let noise = d
            .and_then(|d| d.damping_time.flag)
            .filter(|f| matches!(f, Flag::NoPerturbation | Flag::BelowNoiseFloor));
        values.push(d.map(|d| d.peak.value));
        flags.push(early.or(noise));
    }
    if quantities.heat {
        let heat = run.summary.heat;
        values.push(heat.map(|h| h.r_h_max));
        flags.push(early);
        values.push(heat.map(|h| h.r_h_final));
        flags.push(early);
        values.push(heat.map(|h| h.w_gamma));
        flags.push(early);
    }
    Ok(Record {
        job,
        group,
        ic,
        init,
        outcome: run.outcome.kind(),
        steps: run.stats.steps,
        rhs_evaluations: run.stats.rhs_evaluations,
        values,
        flags,
    })
}

/// Runs `jobs` in parallel (rayon's pool), handing each record to
/// `on_record` as it finishes (from the worker threads); the first error
/// stops the rest.
pub fn run_jobs(
    plan: &Plan,
    groups: &[Group],
    jobs: &[usize],
    on_record: impl Fn(Record) -> Result<(), SimError> + Sync,
) -> Result<(), SimError> {
    let quantities = plan.quantities();
    jobs.par_iter()
        .with_max_len(1)
        .try_for_each(|&j| on_record(run_job(plan, groups, &quantities, j)?))
}

/// The result of an ensemble: `{"settings", "quantities", "groups"}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleResult {
    pub settings: Settings,
    /// The quantities each group's `stats` has, in the plan's order.
    pub quantities: Vec<String>,
    pub groups: Vec<GroupStats>,
}

/// Percentiles of one quantity over a group's unflagged values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    pub p5: Option<f64>,
    pub p25: Option<f64>,
    pub p50: Option<f64>,
    pub p75: Option<f64>,
    pub p95: Option<f64>,
    /// Values used.
    pub count: usize,
    /// Values left out for a flag.
    pub flagged: usize,
    /// Values left out as undefined without a flag (no envelope to fit, no
    /// heat in the model).
    pub undefined: usize,
}

/// A group's statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupStats {
    pub vary: String,
    pub index: usize,
    pub value: f64,
    pub params: BTreeMap<String, Option<f64>>,
    pub trajectories: usize,
    pub outcomes: BTreeMap<OutcomeKind, usize>,
    /// Flags by name, over every quantity (a trajectory flagged in three
    /// quantities counts three).
    pub flags: BTreeMap<Flag, usize>,
    /// By flag, the trajectories flagged so in at least one quantity.
    #[serde(default)]
    pub flagged_trajectories: BTreeMap<Flag, usize>,
    pub rhs_evaluations: usize,
    /// By quantity ([`Plan::quantities`]).
    pub stats: BTreeMap<String, Stat>,
}

/// The percentile `p` (0–100) of sorted `v` by linear interpolation between
/// order statistics (numpy's default, `method="linear"`).
pub fn percentile(v: &[f64], p: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let pos = p / 100.0 * (v.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(v.len() - 1);
    let frac = pos - lo as f64;
    Some(v[lo] + frac * (v[hi] - v[lo]))
}

/// Every group's statistics of `quantities` ([`Plan::quantities`]) from
/// the records of all jobs (each exactly once, in any order).
pub fn statistics(
    groups: &[Group],
    quantities: &Quantities,
    records: &[Record],
) -> Vec<GroupStats> {
    let names = quantities.names();
    let mut by_group: Vec<Vec<&Record>> = vec![Vec::new(); groups.len()];
    for r in records {
        by_group[r.group].push(r);
    }
    groups
        .iter()
        .zip(by_group)
        .map(|(g, mut rs)| {
            rs.sort_by_key(|r| r.job);
            let mut outcomes = BTreeMap::new();
            let mut flags = BTreeMap::new();
            let mut flagged_trajectories = BTreeMap::new();
            for r in &rs {
                *outcomes.entry(r.outcome).or_insert(0) += 1;
                let mut kinds: Vec<Flag> = Vec::new();
                for f in r.flags.iter().flatten() {
                    *flags.entry(*f).or_insert(0) += 1;
                    if !kinds.contains(f) {
                        kinds.push(*f);
                    }
                }
                for f in kinds {
                    *flagged_trajectories.entry(f).or_insert(0) += 1;
                }
            }
            let stats = names
                .iter()
                .enumerate()
                .map(|(q, name)| {
                    let mut v: Vec<f64> = Vec::new();
                    let (mut flagged, mut undefined) = (0, 0);
                    for r in &rs {
                        match (&r.flags[q], r.values[q]) {
                            (Some(_), _) => flagged += 1,
                            (None, Some(x)) => v.push(x),
                            (None, None) => undefined += 1,
                        }
                    }
                    v.sort_by(f64::total_cmp);
                    let p = |p: f64| percentile(&v, p);
                    let stat = Stat {
                        p5: p(5.0),
                        p25: p(25.0),
                        p50: p(50.0),
                        p75: p(75.0),
                        p95: p(95.0),
                        count: v.len(),
                        flagged,
                        undefined,
                    };
                    (name.clone(), stat)
                })
                .collect();
            GroupStats {
                vary: g.vary.clone(),
                index: g.index,
                value: g.value,
                params: g.sail.values().0,
                trajectories: rs.len(),
                outcomes,
                flags,
                flagged_trajectories,
                rhs_evaluations: rs.iter().map(|r| r.rhs_evaluations).sum(),
                stats,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// numpy.percentile(v, p) (method "linear") on v = [1, 2, 4, 8, 16]:
    /// 5 → 1.2, 25 → 2, 50 → 4, 75 → 8, 95 → 14.4.
    #[test]
    fn percentiles_interpolate_as_numpy_does() {
        let v = [1.0, 2.0, 4.0, 8.0, 16.0];
        let want = [
            (5.0, 1.2),
            (25.0, 2.0),
            (50.0, 4.0),
            (75.0, 8.0),
            (95.0, 14.4),
        ];
        for (p, w) in want {
            let got = percentile(&v, p).unwrap();
            assert!((got - w).abs() < 1e-12, "p{p}: {got} against {w}");
        }
        assert_eq!(percentile(&[], 50.0), None);
        assert_eq!(percentile(&[3.0], 95.0), Some(3.0));
    }

    fn small_plan() -> Plan {
        Plan {
            origin: SailSpec::new(Model::Mm),
            base: Vec::new(),
            vary: vec![Vary::spaced("gamma", 0.01, 0.1, 2, Spacing::Log).unwrap()],
            ic_names: ["x", "theta", "vx", "vtheta"].map(String::from).to_vec(),
            ic_points: 3,
            ic_max: 0.15,
            t_end: 200.0,
            params: Dop853Params::default(),
        }
    }

    #[test]
    fn the_grid_and_the_jobs_are_numbered_as_documented() {
        let plan = small_plan();
        assert_eq!(plan.ics_per_group(), 81);
        assert_eq!(plan.jobs(), 162);
        assert_eq!(plan.ic(0), vec![-0.15; 4]);
        assert_eq!(plan.ic(1), vec![-0.15, -0.15, -0.15, 0.0]);
        assert_eq!(plan.ic(27), vec![0.0, -0.15, -0.15, -0.15]);
        assert_eq!(plan.ic(40), vec![0.0; 4]);
        let v = Vary::spaced("gamma", 0.01, 0.1, 7, Spacing::Log).unwrap();
        assert_eq!((v.values[0], v.values[6]), (0.01, 0.1));
        assert!((v.values[3] - 0.1f64.sqrt() * 0.1).abs() < 1e-15);
        assert!(Vary::spaced("k", 1.0, 1.0, 2, Spacing::Linear).is_err());
        assert!(Vary::spaced("k", 2.0, 1.0, 2, Spacing::Linear).is_err());
        assert!(Vary::spaced("k", 0.0, 1.0, 2, Spacing::Log).is_err());
        assert!(Vary::spaced("k", 0.0, 1.0, 0, Spacing::Linear).is_err());
    }

    /// Records computed in any order give the same statistics; the centre
    /// of the grid (no offset) is flagged, not counted.
    #[test]
    fn statistics_do_not_depend_on_the_order_of_the_records() {
        let plan = small_plan();
        let groups = plan.groups().unwrap();
        plan.validate(&groups).unwrap();
        let jobs: Vec<usize> = (0..plan.jobs()).step_by(7).chain([40]).collect();
        let out = std::sync::Mutex::new(Vec::new());
        run_jobs(&plan, &groups, &jobs, |r| {
            out.lock().unwrap().push(r);
            Ok(())
        })
        .unwrap();
        let mut records = out.into_inner().unwrap();
        let forward = statistics(&groups, &plan.quantities(), &records);
        records.reverse();
        assert_eq!(statistics(&groups, &plan.quantities(), &records), forward);
        let centre = records.iter().find(|r| r.job == 40).unwrap();
        assert_eq!(centre.init, vec![0.0; 4]);
        assert_eq!(centre.flags[0], Some(Flag::NoPerturbation));
        assert!(forward[0].stats["dt_x"].count > 0);
    }

    /// The settings describe the plan: rebuilt from them, it has the same
    /// settings (so the same hash), a base given relative to a minimum
    /// included.
    #[test]
    fn a_plan_round_trips_through_its_settings() {
        let mut plan = small_plan();
        plan.base = vec![("phi_ratio".into(), 1.1), ("gamma".into(), 0.02)];
        plan.vary
            .push(Vary::spaced("epsilon", 0.1, 0.4, 3, Spacing::Linear).unwrap());
        let s = plan.settings().unwrap();
        let back = Plan::from_settings(&s).unwrap();
        assert_eq!(back, plan);
        assert_eq!(back.settings().unwrap(), s);
        let groups = plan.groups().unwrap();
        let phi = |g: &Group| g.sail.values().get("phi").unwrap();
        let phi_min = |g: &Group| g.sail.values().get("phi_min").unwrap();
        let last = &groups[groups.len() - 1];
        assert!((phi(last) / phi_min(last) - 1.1).abs() < 1e-14);
    }
}
