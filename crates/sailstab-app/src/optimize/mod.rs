//! `sailstab optimize`: the parameters within a box where the sail's decay
//! is fastest (the spectral abscissa α = max Re λ of the non-trivial factor
//! at its least), or, with [`Sense::Maximize`], where it is slowest: the
//! worst case when the built values range over a tolerance box.
//!
//! α is continuous but not smooth: it has a kink where two modes tie in
//! real part and a square-root cusp where an eigenvalue is defective
//! (an exceptional point or a coalescence), and that is where the fastest
//! decay usually lies (Burke, Lewis and Overton). The search is therefore
//! one that compares values only:
//! 1. a scan of the box on a grid ([`scan_side`] points a side, in the
//!    varied parameters' own spacing),
//! 2. a deterministic multistart: the scan's best point and `starts` points
//!    of a shifted Halton sequence ([`halton`]),
//! 3. from each start a bounded Nelder–Mead search, restarted until a
//!    restart brings nothing ([`nelder_mead`]), to `tol` relative in every
//!    varied parameter.
//!
//! The best end point is the optimum. There the document gives the
//! eigenvalues with their guaranteed radii and the verdict (both covering
//! the coefficients' rounding, as `eig`'s), the modes tied in
//! real part with the abscissa (within √tol relative, radii included), and
//! whether the point is an exceptional point in Γ ([`crate::ep`]'s real
//! double roots) or a coalescence in (k, Γ) (Newton from the optimum, as
//! [`crate::coalescence`]) within [`EVENT_TOL`] relative. docs/optimize.md
//! explains the method and works the paper's Fig. 3 example.
//!
//! JSON ([`OptimizeDocument`]): `{"active_modes": [{"re", "im"}],
//! "eigenvalues", "evaluations", "event": null | "exceptional_point" |
//! "coalescence", "event_point", "events_unchecked", "failed_evaluations",
//! "first_failure",
//! "model", "objective", "optimum": {"agreeing_starts", "params": {NAME:
//! value}, "radius", "spread": {NAME: relative}, "value"}, "params", "scan", "seed", "sense", "starts": [{"origin",
//! "from", "params", "value", "evaluations", "restarts", "termination"}],
//! "symbols", "termination", "tol", "vary", "verdict", "verdict_basis",
//! "verdict_note" (where there is one)}`.

pub mod halton;
pub mod nelder_mead;

use crate::analysis::{analyse_bounded, basis_words, root_rows, LambdaJson, RootJson};
use crate::axis::{RangeRequest, Spacing};
use crate::document::{count, Document};
use crate::ep::double_roots;
use crate::error::{field, field_is, numerical, usage, AppError};
use crate::sail::SailRequest;
use crate::work::Work;
pub use nelder_mead::Termination;
use nelder_mead::{minimize, Settings};
use rayon::prelude::*;
use sailstab_model::error::ParamError;
use sailstab_poly::poly::Poly;
use sailstab_poly::verdict::{Basis as VerdictBasis, Stability};
use sailstab_sails::any::{canonical_name, CharPolyRoute, ParamValues, SailSpec};
use sailstab_trace::coalescence::{closest_upper_pair, locate, CoalescenceParams, Start};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// What is optimised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// max Re λ over the non-trivial factor's roots: the slowest mode's
    /// decay rate, negated.
    #[default]
    SpectralAbscissa,
}

impl Objective {
    pub fn name(self) -> &'static str {
        match self {
            Objective::SpectralAbscissa => "spectral_abscissa",
        }
    }
}

/// Whether the objective is minimised or maximised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sense {
    /// The fastest decay.
    #[default]
    Minimize,
    /// The slowest decay: the worst case over a tolerance box.
    Maximize,
}

impl Sense {
    fn sign(self) -> f64 {
        match self {
            Sense::Minimize => 1.0,
            Sense::Maximize => -1.0,
        }
    }
}

/// A varied parameter: `name` from `lo` to `hi`, searched evenly in the
/// value or, for [`Spacing::Log`], in its logarithm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Varied {
    pub hi: f64,
    pub lo: f64,
    pub name: String,
    pub spacing: Spacing,
}

impl Varied {
    /// The value at `u` ∈ [0, 1] of the box's side (the ends exact).
    pub fn at(&self, u: f64) -> f64 {
        if u <= 0.0 {
            return self.lo;
        }
        if u >= 1.0 {
            return self.hi;
        }
        match self.spacing {
            Spacing::Linear => self.lo + (self.hi - self.lo) * u,
            Spacing::Log => (self.lo.ln() + (self.hi / self.lo).ln() * u).exp(),
        }
    }

    /// Whether `a` and `b` agree to `tol` relative (absolute near zero,
    /// relative to a millionth of the side there).
    fn agree(&self, a: f64, b: f64, tol: f64) -> bool {
        let floor = 1e-6 * (self.hi - self.lo);
        (a - b).abs() <= tol * a.abs().max(floor)
    }
}

/// An optimisation's options as a request gives them, each optional.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OptimizeOptions {
    pub sense: Sense,
    pub objective: Objective,
    /// Halton starts [default: 16 per varied parameter].
    pub starts: Option<usize>,
    /// The seed of the starts' rotation [default: 1].
    pub seed: Option<u64>,
    /// The tolerance on each varied parameter, relative [default: 1e-10].
    pub tol: Option<f64>,
}

/// `sailstab optimize`: checked.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeRequest {
    pub sail: SailRequest,
    pub vary: Vec<Varied>,
    pub sense: Sense,
    pub objective: Objective,
    pub starts: usize,
    pub seed: u64,
    pub tol: f64,
}

/// Two points closer than this, relative in k and Γ, are one event.
pub const EVENT_TOL: f64 = 1e-6;

impl OptimizeRequest {
    /// Halton starts per varied parameter when `starts` is not given.
    pub const STARTS_PER_PARAMETER: usize = 16;
    pub const SEED: u64 = 1;
    pub const TOL: f64 = 1e-10;
    /// The most starts a request may ask for.
    pub const MAX_STARTS: usize = 100_000;
    /// The most parameters varied at once (the scan's 2⁸ corners and
    /// centres stay small; a simplex in more dimensions is slow).
    pub const MAX_VARIED: usize = 8;

    /// The request, checked: at least one varied parameter and at most
    /// [`Self::MAX_VARIED`]; each the sail's, once (a ratio and its
    /// absolute form are one parameter), not also set by a flag; finite
    /// bounds LO < HI, LO > 0 for a log range, both inside the parameter's
    /// allowed range; 1 ≤ starts ≤ [`Self::MAX_STARTS`]; 1e-15 ≤ tol ≤ 0.1.
    pub fn new(
        sail: SailRequest,
        vary: &[RangeRequest],
        o: &OptimizeOptions,
    ) -> Result<Self, AppError> {
        let spec = sail.spec().clone();
        sail.sail()?;
        if vary.is_empty() {
            return Err(usage(format!(
                "{}: name at least one parameter and its range, e.g. {}",
                field("vary"),
                field_is("vary", "gamma=1e-3:1:log")
            )));
        }
        if vary.len() > Self::MAX_VARIED {
            return Err(usage(format!(
                "{}: at most {} parameters, got {}",
                field("vary"),
                Self::MAX_VARIED,
                vary.len()
            )));
        }
        let mut out: Vec<Varied> = Vec::new();
        for r in vary {
            let name = canonical_name(r.name.trim());
            let shown = field_is(
                "vary",
                format!(
                    "{name}={}:{}{}",
                    r.from,
                    r.to,
                    if r.spacing.is_log() { ":log" } else { "" }
                ),
            );
            let info = spec.param(&name).ok_or_else(|| {
                let known: Vec<&str> = spec.params().iter().map(|q| q.name.as_ref()).collect();
                usage(format!(
                    "{shown}: the {} sail has no parameter '{name}' (its parameters: {})",
                    spec.name(),
                    known.join(", ")
                ))
            })?;
            let partner =
                |a: &str, b: &str| spec.param(a).and_then(|p| p.ratio_of.as_deref()) == Some(b);
            if let Some(other) = out
                .iter()
                .find(|v| v.name == name || partner(&v.name, &name) || partner(&name, &v.name))
            {
                return Err(usage(if other.name == name {
                    format!("{}: '{name}' is varied twice", field("vary"))
                } else {
                    format!(
                        "{}: '{name}' and '{}' are the same parameter; vary one",
                        field("vary"),
                        other.name
                    )
                }));
            }
            if let Some(given) = sail.sets(&info.name) {
                return Err(usage(format!(
                    "{} conflicts with {shown}: the varied parameter takes the search's values",
                    sail.quoted(given),
                )));
            }
            if !(r.from.is_finite() && r.to.is_finite()) {
                return Err(usage(format!("{shown}: the bounds must be finite")));
            }
            if r.from >= r.to {
                return Err(usage(format!(
                    "{shown}: LO must be below HI (LO:HI, e.g. 1e-3:1)"
                )));
            }
            if r.spacing.is_log() && r.from <= 0.0 {
                return Err(usage(format!("{shown}: a log range needs LO > 0")));
            }
            for bound in [r.from, r.to] {
                if let Err(
                    e @ (ParamError::OutOfRange { .. }
                    | ParamError::NotFinite { .. }
                    | ParamError::NoRelativeForm { .. }),
                ) = spec.with(&name, bound).and_then(|s| s.resolve())
                {
                    return Err(usage(format!(
                        "{shown}: the box leaves the allowed values ({e})"
                    )));
                }
            }
            out.push(Varied {
                hi: r.to,
                lo: r.from,
                name,
                spacing: r.spacing,
            });
        }
        let starts = o.starts.unwrap_or(Self::STARTS_PER_PARAMETER * out.len());
        if starts == 0 {
            return Err(usage(format!("{} must be at least 1", field("starts"))));
        }
        if starts > Self::MAX_STARTS {
            return Err(usage(format!(
                "{}: at most {}",
                field_is("starts", starts),
                Self::MAX_STARTS
            )));
        }
        let tol = o.tol.unwrap_or(Self::TOL);
        if !(1e-15..=0.1).contains(&tol) {
            return Err(usage(format!(
                "{} must be between 1e-15 and 0.1",
                field_is("tol", tol)
            )));
        }
        Ok(OptimizeRequest {
            sail,
            vary: out,
            sense: o.sense,
            objective: o.objective,
            starts,
            seed: o.seed.unwrap_or(Self::SEED),
            tol,
        })
    }

    /// The varied parameters' values at `u` in the unit box.
    fn values_at(&self, u: &[f64]) -> Vec<f64> {
        self.vary.iter().zip(u).map(|(v, &u)| v.at(u)).collect()
    }

    /// The sail's parameters with the varied ones at `p`.
    fn spec_at(&self, p: &[f64]) -> Result<SailSpec, AppError> {
        let mut s = self.sail.spec().clone();
        for (v, &x) in self.vary.iter().zip(p) {
            s.set(&v.name, x)?;
        }
        Ok(s)
    }

    fn named(&self, p: &[f64]) -> BTreeMap<String, f64> {
        self.vary
            .iter()
            .zip(p)
            .map(|(v, &x)| (v.name.clone(), x))
            .collect()
    }
}

/// The points a side of the scan has in `d` ≤ 8 dimensions: about 10³
/// points in all, 101 on a line, at least 2 a side (2⁸ = 256 in eight).
pub fn scan_side(d: usize) -> usize {
    match d {
        1 => 101,
        2 => 31,
        _ => ((1000f64).powf(1.0 / d as f64).floor() as usize).max(2),
    }
}

/// The objective α at `spec`: the spectral abscissa of the characteristic
/// polynomial's non-trivial factor (the root finder's, its radius aside).
pub fn abscissa(spec: &SailSpec) -> Result<f64, AppError> {
    let sail = spec.resolve()?;
    let poly = Poly::new(&sail.char_poly(CharPolyRoute::Default)?)?;
    Ok(poly.roots()?.spectral_abscissa().0)
}

/// Counts the points that could not be evaluated and keeps the first
/// reason.
struct Failures {
    count: AtomicUsize,
    first: Mutex<Option<String>>,
}

impl OptimizeRequest {
    /// sign × α at `u`, +∞ where it cannot be evaluated.
    fn value(&self, u: &[f64], failures: &Failures) -> f64 {
        let p = self.values_at(u);
        match self.spec_at(&p).and_then(|s| abscissa(&s)) {
            Ok(a) if a.is_finite() => self.sense.sign() * a,
            other => {
                failures.count.fetch_add(1, Ordering::Relaxed);
                if let Ok(mut first) = self.first_failure(&failures.first) {
                    if first.is_none() {
                        let why = match other {
                            Err(e) => e.message(),
                            Ok(a) => format!("the abscissa is {a}"),
                        };
                        let at: Vec<String> = self
                            .vary
                            .iter()
                            .zip(&p)
                            .map(|(v, x)| format!("{} = {x}", v.name))
                            .collect();
                        *first = Some(format!("at {}: {why}", at.join(", ")));
                    }
                }
                f64::INFINITY
            }
        }
    }

    fn first_failure<'a>(
        &self,
        m: &'a Mutex<Option<String>>,
    ) -> Result<std::sync::MutexGuard<'a, Option<String>>, ()> {
        m.lock().map_err(|_| ())
    }
}

/// Where a local search started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// The best point of the scan.
    Scan,
    /// A point of the shifted Halton sequence.
    Halton,
}

/// One local search: where it started and the best it reached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartRun {
    pub evaluations: usize,
    /// The start's values of the varied parameters.
    pub from: BTreeMap<String, f64>,
    pub origin: Origin,
    /// The best point reached.
    pub params: BTreeMap<String, f64>,
    pub restarts: usize,
    pub termination: Termination,
    /// α at the best point reached.
    pub value: f64,
}

/// The scan's size and best point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scan {
    pub best: BTreeMap<String, f64>,
    pub points: usize,
    pub value: f64,
}

/// The optimum: the varied parameters, α there and its radius.
///
/// The parameters are fixed only as far as α tells them apart: at a kink
/// (modes tied) to about the tolerance, at a smooth minimum to about √ε
/// relative, where α changes by its own rounding. `spread` shows it: over
/// the `agreeing_starts` searches that ended in the same basin (every
/// parameter within 10⁻³ relative of the optimum's) at the same value
/// (within √tol relative, radii included, as modes tie), each parameter's
/// largest relative distance from the optimum's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Optimum {
    pub agreeing_starts: usize,
    pub params: BTreeMap<String, f64>,
    pub radius: f64,
    pub spread: BTreeMap<String, f64>,
    pub value: f64,
}

/// The kind of event the optimum sits at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// A real double root in Γ with an eigenvalue that parts like √|Γ − Γ₀|.
    ExceptionalPoint,
    /// A complex double root in (k, Γ).
    Coalescence,
}

/// The located event near the optimum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EventPoint {
    /// The largest relative distance from the optimum in k and Γ.
    pub distance: f64,
    pub gamma: f64,
    pub k: Option<f64>,
    pub lambda: LambdaJson,
}

/// The document of `sailstab optimize`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OptimizeDocument {
    /// The eigenvalues whose real part ties with the abscissa (one per
    /// complex-conjugate pair, Im λ ≥ 0).
    pub active_modes: Vec<LambdaJson>,
    pub eigenvalues: Vec<RootJson>,
    /// Every evaluation of α, the scan's included.
    pub evaluations: usize,
    pub event: Option<EventKind>,
    pub event_point: Option<EventPoint>,
    /// The event checks that could not be run, and why.
    pub events_unchecked: Vec<String>,
    pub failed_evaluations: usize,
    /// Why the first point that could not be evaluated failed.
    pub first_failure: Option<String>,
    pub model: String,
    pub objective: Objective,
    pub optimum: Optimum,
    /// Every parameter at the optimum, resolved.
    pub params: ParamValues,
    pub scan: Scan,
    pub seed: u64,
    pub sense: Sense,
    pub starts: Vec<StartRun>,
    /// The parameters' symbols, by name.
    pub symbols: BTreeMap<String, String>,
    /// How the search from the best start ended.
    pub termination: Termination,
    pub tol: f64,
    pub vary: Vec<Varied>,
    pub verdict: Stability,
    pub verdict_basis: VerdictBasis,
    /// Why the verdict is what it is, where the words alone do not say it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verdict_note: Option<String>,
}

/// Runs the search the request asks for.
pub fn optimize(r: &OptimizeRequest, work: &Work) -> Result<OptimizeDocument, AppError> {
    let d = r.vary.len();
    let failures = Failures {
        count: AtomicUsize::new(0),
        first: Mutex::new(None),
    };
    // 1. The scan.
    let m = scan_side(d);
    let total = m.pow(d as u32);
    let grid: Vec<Vec<f64>> = (0..total)
        .map(|mut i| {
            (0..d)
                .map(|_| {
                    let j = i % m;
                    i /= m;
                    j as f64 / (m - 1) as f64
                })
                .collect()
        })
        .collect();
    let scanned: Vec<f64> = grid
        .par_iter()
        .map(|u| {
            if work.cancelled() {
                f64::INFINITY
            } else {
                r.value(u, &failures)
            }
        })
        .collect();
    work.check()?;
    let best_scan = (0..total)
        .min_by(|&a, &b| scanned[a].total_cmp(&scanned[b]))
        .unwrap_or(0);
    // 2. The starts.
    let mut starts: Vec<(Origin, Vec<f64>)> = vec![(Origin::Scan, grid[best_scan].clone())];
    starts.extend(
        halton::points(r.starts, d, r.seed)
            .into_iter()
            .map(|u| (Origin::Halton, u)),
    );
    // 3. A local search from each.
    let close = |a: &[f64], b: &[f64]| {
        let (pa, pb) = (r.values_at(a), r.values_at(b));
        r.vary
            .iter()
            .zip(pa.iter().zip(&pb))
            .all(|(v, (x, y))| v.agree(*x, *y, r.tol))
    };
    let settings = Settings {
        max_evaluations: 2000 * d + 2000,
        ..Settings::default()
    };
    let bar = work.resumed(starts.len(), 0, "starts");
    let runs: Vec<nelder_mead::Minimum> = starts
        .par_iter()
        .map(|(_, u)| {
            let m = minimize(
                &mut |x| r.value(x, &failures),
                u,
                &close,
                &|| work.cancelled(),
                &settings,
            );
            bar.advance(1);
            m
        })
        .collect();
    drop(bar);
    work.check()?;
    let evaluations = total + runs.iter().map(|m| m.evaluations).sum::<usize>();
    let failed = failures.count.load(Ordering::Relaxed);
    let first_failure = failures.first.lock().ok().and_then(|f| f.clone());
    let best = (0..runs.len())
        .min_by(|&a, &b| runs[a].value.total_cmp(&runs[b].value))
        .filter(|&i| runs[i].value.is_finite())
        .ok_or_else(|| {
            numerical(format!(
                "no point of the box could be evaluated ({})",
                first_failure.as_deref().unwrap_or("no reason given")
            ))
        })?;
    let sign = r.sense.sign();
    let start_runs: Vec<StartRun> = starts
        .iter()
        .zip(&runs)
        .map(|((origin, u), m)| StartRun {
            evaluations: m.evaluations,
            from: r.named(&r.values_at(u)),
            origin: *origin,
            params: r.named(&r.values_at(&m.x)),
            restarts: m.restarts,
            termination: m.ended,
            value: sign * m.value,
        })
        .collect();
    // The optimum, analysed.
    let p = r.values_at(&runs[best].x);
    let spec = r.spec_at(&p)?;
    let sail = spec.resolve()?;
    let coeffs = sail.char_poly(CharPolyRoute::Default)?;
    // Radii and verdict of the exact polynomial (the coefficients' rounding
    // bounded, as `eig` does).
    let (a, _) = analyse_bounded(&sail, &coeffs)?;
    let eigenvalues = a.roots_json();
    let abscissa = a.spectral_abscissa_json();
    let radius_max = eigenvalues.iter().map(|e| e.radius).fold(0.0, f64::max);
    let tie = r.tol.sqrt() * abscissa.value.abs().max(f64::MIN_POSITIVE) + radius_max;
    let active_modes = eigenvalues
        .iter()
        .filter(|e| e.im >= 0.0 && (e.re - abscissa.value).abs() <= tie + e.radius)
        .map(|e| LambdaJson { im: e.im, re: e.re })
        .collect();
    let (event, events_unchecked) = event_at(&spec, &sail.values());
    let agreeing: Vec<Vec<f64>> = runs
        .iter()
        .filter(|m| (sign * m.value - abscissa.value).abs() <= tie)
        .map(|m| r.values_at(&m.x))
        .filter(|q| q.iter().zip(&p).all(|(a, b)| relative(*a, *b) <= 1e-3))
        .collect();
    let spread = r
        .vary
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let most = agreeing
                .iter()
                .map(|q| relative(q[i], p[i]))
                .fold(0.0, f64::max);
            (v.name.clone(), most)
        })
        .collect();
    Ok(OptimizeDocument {
        active_modes,
        eigenvalues,
        evaluations,
        event: event.map(|e| e.0),
        event_point: event.map(|e| e.1),
        events_unchecked,
        failed_evaluations: failed,
        first_failure,
        model: spec.name().to_string(),
        objective: r.objective,
        optimum: Optimum {
            agreeing_starts: agreeing.len(),
            params: r.named(&p),
            radius: abscissa.radius,
            spread,
            value: abscissa.value,
        },
        params: sail.values(),
        scan: Scan {
            best: r.named(&r.values_at(&grid[best_scan])),
            points: total,
            value: sign * scanned[best_scan],
        },
        seed: r.seed,
        sense: r.sense,
        starts: start_runs,
        symbols: spec
            .params()
            .iter()
            .map(|p| (p.name.to_string(), p.symbol.to_string()))
            .collect(),
        termination: runs[best].ended,
        tol: r.tol,
        vary: r.vary.clone(),
        verdict: a.stability(),
        verdict_basis: a.verdict_basis(),
        verdict_note: a.verdict_note(),
    })
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
}

/// Whether the sail at `spec` sits at an exceptional point in Γ or a
/// coalescence in (k, Γ) within [`EVENT_TOL`], and the checks that could
/// not be run.
fn event_at(
    spec: &SailSpec,
    values: &ParamValues,
) -> (Option<(EventKind, EventPoint)>, Vec<String>) {
    let mut unchecked = Vec::new();
    let Some(gamma) = values.get("gamma") else {
        unchecked.push(format!(
            "the {} sail has no damping gamma: no exceptional point or coalescence to check",
            spec.name()
        ));
        return (None, unchecked);
    };
    match double_roots(spec) {
        Ok((points, _)) => {
            if let Some(e) = points
                .iter()
                .find(|e| relative(e.gamma, gamma) <= EVENT_TOL)
            {
                let point = EventPoint {
                    distance: relative(e.gamma, gamma),
                    gamma: e.gamma,
                    k: values.get("k"),
                    lambda: e.lambda,
                };
                return (Some((EventKind::ExceptionalPoint, point)), unchecked);
            }
        }
        Err(e) => unchecked.push(format!("exceptional points: {}", e.message())),
    }
    let Some(k) = values.get("k") else {
        unchecked.push(format!(
            "coalescence: the {} sail has no spring constant k",
            spec.name()
        ));
        return (None, unchecked);
    };
    let sail = match spec.resolve() {
        Ok(s) => s,
        Err(e) => {
            unchecked.push(format!("coalescence: {e}"));
            return (None, unchecked);
        }
    };
    match sail.k_gamma_family() {
        Ok(family) => {
            let f = family.as_ref();
            let pair = f.jet(k, gamma).ok().and_then(|j| closest_upper_pair(&j.p));
            if let Some((_, lambda)) = pair {
                let found = locate(
                    |k, g| f.jet(k, g),
                    Start { k, gamma, lambda },
                    &CoalescenceParams::default(),
                );
                if let Ok(c) = found {
                    let distance = relative(c.k, k).max(relative(c.gamma, gamma));
                    if distance <= EVENT_TOL {
                        let point = EventPoint {
                            distance,
                            gamma: c.gamma,
                            k: Some(c.k),
                            lambda: c.lambda.into(),
                        };
                        return (Some((EventKind::Coalescence, point)), unchecked);
                    }
                }
            }
        }
        Err(e) => unchecked.push(format!("coalescence: {e}")),
    }
    (None, unchecked)
}

impl fmt::Display for OptimizeDocument {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let sense = match self.sense {
            Sense::Minimize => "least",
            Sense::Maximize => "greatest",
        };
        writeln!(
            f,
            "optimize ({} model): the {sense} {} over",
            self.model,
            self.objective.name().replace('_', " ")
        )?;
        for v in &self.vary {
            writeln!(
                f,
                "  {:<10} [{}, {}]{}",
                v.name,
                v.lo,
                v.hi,
                if v.spacing.is_log() { " (log)" } else { "" }
            )?;
        }
        writeln!(
            f,
            "optimum: {} = {:.16e} (radius {:.2e})",
            self.objective.name(),
            self.optimum.value,
            self.optimum.radius
        )?;
        for (name, v) in &self.optimum.params {
            let spread = self.optimum.spread.get(name).copied().unwrap_or(0.0);
            writeln!(f, "  {name:<10} {v:.16e}  (spread {spread:.1e})")?;
        }
        writeln!(
            f,
            "  (spread: the largest relative distance of the {} starts that ended here at the same value)",
            self.optimum.agreeing_starts
        )?;
        writeln!(f, "eigenvalues there:")?;
        root_rows(f, &self.eigenvalues)?;
        let modes: Vec<String> = self
            .active_modes
            .iter()
            .map(|m| format!("{:.6e} {:+.6e}i", m.re, m.im))
            .collect();
        writeln!(
            f,
            "active modes (tied in real part with the abscissa): {}",
            modes.join(", ")
        )?;
        match (&self.event, &self.event_point) {
            (Some(kind), Some(p)) => {
                let what = match kind {
                    EventKind::ExceptionalPoint => "an exceptional point",
                    EventKind::Coalescence => "a coalescence",
                };
                let k = p.k.map_or(String::new(), |k| format!("k = {k:.10e}, "));
                writeln!(
                    f,
                    "event: {what} at {k}gamma = {:.10e}, lambda = {:.6e} {:+.6e}i (relative distance {:.1e})",
                    p.gamma, p.lambda.re, p.lambda.im, p.distance
                )?;
            }
            _ if self.events_unchecked.is_empty() => writeln!(
                f,
                "event: none within {EVENT_TOL:e} (exceptional points in gamma and coalescences in (k, gamma) checked)"
            )?,
            _ => writeln!(f, "event: none found within {EVENT_TOL:e}")?,
        }
        for why in &self.events_unchecked {
            writeln!(f, "  not checked: {why}")?;
        }
        writeln!(
            f,
            "verdict: {} ({})",
            self.verdict.as_str(),
            basis_words(self.verdict_basis)
        )?;
        writeln!(
            f,
            "search: {}; {} ({} failed) from {}, seed {}, tol {:e}",
            self.termination.words(),
            count(self.evaluations, "evaluation"),
            self.failed_evaluations,
            count(self.starts.len(), "start"),
            self.seed,
            self.tol
        )?;
        if let Some(why) = &self.first_failure {
            writeln!(f, "  first failure: {why}")?;
        }
        let mut order: Vec<&StartRun> = self.starts.iter().collect();
        order.sort_by(|a, b| {
            (self.sense.sign() * a.value).total_cmp(&(self.sense.sign() * b.value))
        });
        writeln!(f, "the best value reached from each start (best first):")?;
        let names: Vec<&String> = self.optimum.params.keys().collect();
        write!(f, "  {:>24}", "value")?;
        for n in &names {
            write!(f, " {n:>22}")?;
        }
        writeln!(f, "  from")?;
        for s in order {
            write!(f, "  {:>24.16e}", s.value)?;
            for n in &names {
                write!(f, " {:>22.14e}", s.params[*n])?;
            }
            writeln!(
                f,
                "  {}{}",
                match s.origin {
                    Origin::Scan => "scan",
                    Origin::Halton => "halton",
                },
                match s.termination {
                    Termination::Converged => "",
                    Termination::MaxEvaluations => " (budget spent)",
                    Termination::Cancelled => " (stopped)",
                }
            )?;
        }
        Ok(())
    }
}

impl Document for OptimizeDocument {}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(
        vary: &[(&str, f64, f64, Spacing)],
        given: &[(&str, f64)],
    ) -> Result<OptimizeRequest, AppError> {
        let sail = SailRequest::new(
            None,
            None,
            None,
            given.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        )?;
        let vary: Vec<RangeRequest> = vary
            .iter()
            .map(|&(name, from, to, spacing)| RangeRequest {
                name: name.into(),
                from,
                to,
                spacing,
            })
            .collect();
        OptimizeRequest::new(sail, &vary, &OptimizeOptions::default())
    }

    #[test]
    fn events_are_found_where_the_locators_put_them() {
        use crate::coalescence::{coalescence, CoalescenceRequest};
        use crate::ep::{ep, EpRequest};
        // The paper's coalescence of Fig. 3(b), by Newton from k/k_min = 4.6869.
        let sail = SailRequest::new(None, Some("fig3b"), None, vec![]).unwrap();
        let c =
            coalescence(&CoalescenceRequest::new(sail.clone(), None, Some(4.6869), None).unwrap())
                .unwrap();
        let at = sail
            .spec()
            .with("k", c.k)
            .unwrap()
            .with("gamma", c.gamma)
            .unwrap();
        let (found, unchecked) = event_at(&at, &at.resolve().unwrap().values());
        assert!(unchecked.is_empty(), "{unchecked:?}");
        let (kind, point) = found.expect("a coalescence");
        assert_eq!(kind, EventKind::Coalescence);
        assert!(relative(point.k.unwrap(), c.k) < 1e-12 && relative(point.gamma, c.gamma) < 1e-12);
        // 1e-4 away in Γ is not at it.
        let off = at.with("gamma", c.gamma * (1.0 + 1e-4)).unwrap();
        assert_eq!(event_at(&off, &off.resolve().unwrap().values()).0, None);
        // The exceptional point in Γ at the Sec. VI sail.
        let sail = SailRequest::default();
        let e = ep(&EpRequest { sail: sail.clone() }).unwrap();
        let g = e.points[0].gamma;
        let at = sail.spec().with("gamma", g).unwrap();
        let (found, _) = event_at(&at, &at.resolve().unwrap().values());
        assert_eq!(found.map(|f| f.0), Some(EventKind::ExceptionalPoint));
        // A sail without damping says what it could not check.
        let simple = SailSpec::new(sailstab_sails::any::Model::Simple);
        let (found, unchecked) = event_at(&simple, &simple.resolve().unwrap().values());
        assert_eq!(found, None);
        assert!(unchecked[0].contains("no damping"), "{unchecked:?}");
    }

    /// One termination type: the local search's own is the document's,
    /// by its JSON names, a stopped search named as such.
    #[test]
    fn the_search_says_how_it_ended_in_the_documents_words() {
        for (t, name) in [
            (Termination::Converged, "\"converged\""),
            (Termination::MaxEvaluations, "\"max_evaluations\""),
            (Termination::Cancelled, "\"cancelled\""),
        ] {
            assert_eq!(serde_json::to_string(&t).unwrap(), name);
            assert_eq!(serde_json::from_str::<Termination>(name).unwrap(), t);
        }
        let stop = || true;
        let m = minimize(
            &mut |x: &[f64]| x[0] * x[0],
            &[0.5],
            &|_: &[f64], _: &[f64]| false,
            &stop,
            &Settings::default(),
        );
        assert_eq!(m.ended, Termination::Cancelled);
        assert_eq!(m.ended.words(), "stopped");
    }

    #[test]
    fn the_box_is_checked() {
        use Spacing::*;
        let msg = |r: Result<OptimizeRequest, AppError>| r.unwrap_err().to_string();
        assert!(msg(req(&[("gamma", 1.0, 0.1, Log)], &[])).contains("LO must be below HI"));
        assert!(msg(req(&[("gamma", 0.0, 1.0, Log)], &[])).contains("needs LO > 0"));
        assert!(msg(req(&[("gamma", -1.0, 1.0, Linear)], &[])).contains("allowed values"));
        assert!(msg(req(&[("muu", 0.1, 1.0, Linear)], &[])).contains("no parameter 'muu'"));
        assert!(msg(req(
            &[("gamma", 0.1, 1.0, Linear), ("gamma", 0.2, 1.0, Linear)],
            &[]
        ))
        .contains("varied twice"));
        assert!(msg(req(
            &[("k", 0.01, 0.1, Linear), ("k_ratio", 2.0, 3.0, Linear)],
            &[]
        ))
        .contains("are the same parameter"));
        assert!(msg(req(&[("gamma", 0.1, 1.0, Linear)], &[("gamma", 0.2)]))
            .contains("gamma conflicts with vary = gamma="));
        assert!(msg(req(&[("k", 0.01, 0.1, Linear)], &[("k_ratio", 2.0)]))
            .contains("k_ratio conflicts with vary = k="));
        assert!(msg(req(&[], &[])).contains("name at least one"));
        let nine: Vec<(&str, f64, f64, Spacing)> = ["delta0", "epsilon", "phi", "k", "gamma"]
            .iter()
            .cycle()
            .take(9)
            .map(|&n| (n, 0.1, 0.2, Linear))
            .collect();
        assert!(msg(req(&nine, &[])).contains("at most 8 parameters"));
        let r = req(&[("gamma", 1e-3, 1.0, Log)], &[]).unwrap();
        assert_eq!((r.starts, r.tol, r.seed), (16, 1e-10, 1));
        assert_eq!(r.vary[0].at(0.0), 1e-3);
        assert_eq!(r.vary[0].at(1.0), 1.0);
        assert!((r.vary[0].at(0.5) - 10f64.powf(-1.5)).abs() < 1e-15);
    }
}
