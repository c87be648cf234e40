//! Every printed item of the paper held against its first-principles
//! counterpart: equations of motion against the d'Alembert engine
//! ([`sailstab_model::dalembert`]), closed forms against the exact AD
//! Jacobian's characteristic polynomial of the engine's equations, stability
//! conditions against boundaries located by bisection on Routh–Hurwitz
//! counts, dimensional numbers against the stated nominal values.
//!
//! A check *agrees* when the largest relative difference over the sample is
//! at most [`AGREE_TOL`] (or, for printed decimal numbers, within half a unit
//! of their last printed digit). A disagreement is a finding, not an error.
//!
//! ```
//! let settings = sailstab_check::Settings { samples: 2, seed: 1, stop: None };
//! let checks = sailstab_check::run(&settings);
//! let k_min = checks.iter().find(|c| c.name == "mm.k_min").unwrap();
//! assert!(k_min.agrees());
//! ```

mod ma;
mod mm;
mod nominal;
mod sample;
mod simple;

pub use sample::Sampler;
use serde_json::{json, Value as Json};
use std::sync::atomic::{AtomicBool, Ordering};

/// Largest relative difference at which a computed item agrees.
pub const AGREE_TOL: f64 = 1e-8;

/// How a check came out (`agrees`, `disagrees`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Agrees,
    Disagrees,
}

/// One checked item.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Check {
    /// `mm.Lambda5`, `ma.time_scale`, …
    pub name: String,
    /// The equation's LaTeX `\label` (or the section) it comes from.
    pub source: String,
    pub status: Status,
    /// Largest relative difference between printed and first principles
    /// (infinite where an evaluation failed: written as `null`).
    #[serde(deserialize_with = "sailstab_model::params::null_as_nan")]
    pub max_rel_diff: f64,
    /// Where it was largest (parameters, and the state for equations of motion).
    pub worst_point: Json,
    /// When the item agrees: "≤ 1e-8", "within the printed rounding", …
    pub criterion: String,
    pub note: String,
}

impl Check {
    pub fn agrees(&self) -> bool {
        self.status == Status::Agrees
    }

    pub fn to_json(&self) -> Json {
        json!({
            "name": self.name, "source": self.source,
            "status": match self.status { Status::Agrees => "agrees", Status::Disagrees => "disagrees" },
            "max_rel_diff": self.max_rel_diff, "worst_point": self.worst_point,
            "criterion": self.criterion, "note": self.note,
        })
    }
}

/// Sampling settings.
#[derive(Debug, Clone, Copy)]
pub struct Settings<'a> {
    /// Random parameter points per check (states per point for equations of
    /// motion).
    pub samples: usize,
    pub seed: u64,
    /// Set by a caller that wants the work stopped (an interrupt): every
    /// check's sampling ends at its next point, and the checks are then
    /// partial.
    pub stop: Option<&'a AtomicBool>,
}

impl Default for Settings<'static> {
    fn default() -> Self {
        Settings {
            samples: 12,
            seed: 20261213,
            stop: None,
        }
    }
}

impl Settings<'_> {
    /// The sample indices 0..samples, cut short once `stop` is set.
    pub(crate) fn draws(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.samples).take_while(|_| !self.stop.is_some_and(|s| s.load(Ordering::Relaxed)))
    }
}

/// The largest difference seen and where.
#[derive(Debug, Clone)]
pub(crate) struct Worst {
    pub diff: f64,
    pub point: Json,
}

impl Worst {
    pub fn new() -> Self {
        Worst {
            diff: 0.0,
            point: Json::Null,
        }
    }

    /// Records `diff` at `point` if it is the largest so far (NaN counts as
    /// infinitely large: a failed evaluation is never hidden).
    pub fn see(&mut self, diff: f64, point: impl FnOnce() -> Json) {
        let d = if diff.is_nan() { f64::INFINITY } else { diff };
        if d > self.diff || self.point.is_null() {
            self.diff = d;
            self.point = point();
        }
    }

    /// The check, agreeing when the difference is at most `tol`.
    pub fn into_check(
        self,
        name: &'static str,
        source: &'static str,
        tol: f64,
        note: String,
    ) -> Check {
        Check {
            name: name.into(),
            source: source.into(),
            status: if self.diff <= tol {
                Status::Agrees
            } else {
                Status::Disagrees
            },
            max_rel_diff: self.diff,
            worst_point: self.point,
            criterion: format!("max rel. diff ≤ {tol:.0e}"),
            note,
        }
    }
}

/// The largest difference seen relative to what each point allows, for
/// items whose attainable accuracy varies from point to point (a boundary
/// located numerically is only as sharp as its conditioning).
#[derive(Debug, Clone)]
pub(crate) struct WorstAgainst {
    /// Largest diff/allowed, and that point's diff and allowance.
    ratio: f64,
    diff: f64,
    allowed: f64,
    point: Json,
}

impl WorstAgainst {
    pub fn new() -> Self {
        WorstAgainst {
            ratio: 0.0,
            diff: 0.0,
            allowed: 0.0,
            point: Json::Null,
        }
    }

    /// Records `diff` against the point's `allowed` (NaN counts as
    /// infinitely large).
    pub fn see(&mut self, diff: f64, allowed: f64, point: impl FnOnce() -> Json) {
        let d = if diff.is_nan() { f64::INFINITY } else { diff };
        let ratio = d / allowed;
        if ratio > self.ratio || self.point.is_null() {
            (self.ratio, self.diff, self.allowed) = (ratio, d, allowed);
            self.point = point();
        }
    }

    /// The check, agreeing when every point's difference is within its
    /// allowance; `criterion` says how the allowance is made.
    pub fn into_check(
        self,
        name: &'static str,
        source: &'static str,
        criterion: String,
        note: String,
    ) -> Check {
        let mut point = self.point;
        if let Some(o) = point.as_object_mut() {
            o.insert("allowed_rel_diff".into(), json!(self.allowed));
        }
        Check {
            name: name.into(),
            source: source.into(),
            status: if self.ratio <= 1.0 {
                Status::Agrees
            } else {
                Status::Disagrees
            },
            max_rel_diff: self.diff,
            worst_point: point,
            criterion,
            note,
        }
    }
}

/// Records the largest relative difference (natural scale 1) between the
/// right-hand sides of `engine` and `printed` at the valid states `z`.
pub(crate) fn compare_rhs<A, B>(engine: &A, printed: &B, z: &[f64; 8], w: &mut Worst, params: &Json)
where
    A: sailstab_model::sail::Sail<8>,
    B: sailstab_model::sail::Sail<8>,
{
    if printed.check_state(z).is_err() {
        return;
    }
    let (a, b) = (engine.rhs(z), printed.rhs(z));
    let d = a
        .iter()
        .zip(&b)
        .map(|(x, y)| rel(*x, *y, 1.0))
        .fold(0.0, f64::max);
    w.see(d, || json!({"params": params, "state": z}));
}

/// |a − b| / max(|a|, |b|, floor).
pub(crate) fn rel(a: f64, b: f64, floor: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    (a - b).abs() / a.abs().max(b.abs()).max(floor)
}

/// Runs every check, in the order of the issue's list.
pub fn run(s: &Settings) -> Vec<Check> {
    let mut out = Vec::new();
    out.extend(mm::checks(s));
    out.extend(simple::checks(s));
    out.extend(ma::checks(s));
    out.extend(nominal::checks());
    out
}

/// `{"checks": […], "summary": {"agrees", "disagrees"}}`.
pub fn to_json(checks: &[Check]) -> Json {
    let agrees = checks.iter().filter(|c| c.agrees()).count();
    json!({
        "checks": checks.iter().map(Check::to_json).collect::<Vec<_>>(),
        "summary": {"agrees": agrees, "disagrees": checks.len() - agrees},
    })
}

/// The readable table: per item a line with name, source, status and the
/// largest relative difference, then the parameter point where it was
/// largest and the note, indented.
pub fn to_table(checks: &[Check]) -> String {
    let mut out = format!(
        "{:<20} {:<42} {:<10} {:>12}\n",
        "name", "source", "status", "max_rel_diff"
    );
    for c in checks {
        out.push_str(&format!(
            "{:<20} {:<42} {:<10} {:>12.3e}\n    criterion: {}\n    worst at: {}\n    note: {}\n",
            c.name,
            c.source,
            if c.agrees() { "agrees" } else { "disagrees" },
            c.max_rel_diff,
            c.criterion,
            c.worst_point,
            c.note
        ));
    }
    let agrees = checks.iter().filter(|c| c.agrees()).count();
    out.push_str(&format!(
        "{} checks: {} agree, {} disagree\n",
        checks.len(),
        agrees,
        checks.len() - agrees
    ));
    out
}

/// A markdown table of the checks (embedded in `docs/errata.md`): name,
/// source, status, criterion, and for a disagreement its largest relative
/// difference to 3 digits. Agreeing items show their criterion only, so that
/// the table does not change with the last bits of a machine's libm.
pub fn to_markdown(checks: &[Check]) -> String {
    let mut out = String::from(
        "| name | source | status | criterion | max rel. diff |\n| --- | --- | --- | --- | --- |\n",
    );
    for c in checks {
        let diff = if c.agrees() {
            "within the criterion".to_string()
        } else {
            format!("{:.2e}", c.max_rel_diff)
        };
        out.push_str(&format!(
            "| `{}` | `{}` | {} | {} | {} |\n",
            c.name,
            c.source,
            if c.agrees() {
                "agrees"
            } else {
                "**disagrees**"
            },
            c.criterion,
            diff
        ));
    }
    out
}
