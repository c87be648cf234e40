//! DOP853: the explicit Runge–Kutta pair of order 8(5,3) of Dormand and
//! Prince with its degree-7 dense output, after Hairer's `dop853.f`
//! (Hairer, Nørsett, Wanner, *Solving Ordinary Differential Equations I*,
//! 2nd ed., Springer 1993, Sec. II.10; the coefficients in [`tableau`]).
//!
//! One step from (t, y) with step h takes the stages
//! $$ k_i = f\Big(t + c_i h,\; y + h\sum_{j<i} a_{ij} k_j\Big),\quad i = 1…12, $$
//! the 8th-order solution $y_1 = y + h\sum b_i k_i$, and the error estimate
//! of Hairer's code, which blends the 5th- and 3rd-order embedded
//! solutions:
//! $$ \mathrm{err} = |h|\,\frac{e_5}{\sqrt{n\,(e_5 + 0.01\,e_3)}},\qquad
//!    e_p = \sum_i \Big(\frac{\sum_j E^{(p)}_j k_{j,i}}{\mathrm{sc}_i}\Big)^2,\quad
//!    \mathrm{sc}_i = \mathrm{atol} + \mathrm{rtol}\max(|y_i|, |y_{1,i}|). $$
//!
//! **Step-size control: Hairer's**, as `dop853.f` does it with its
//! defaults (safety 0.9, the step at most 6 times larger and 3 times
//! smaller per step, no increase right after a rejection, exponent 1/8, no
//! Lund stabilisation), and his initial step (`HINIT`). Hairer's rather
//! than SciPy's (safety 0.9, factors 0.2–10) because the published runs
//! to test against are his: with the same control the step and
//! function-call counts of his van der Pol run are reproduced (tested),
//! which they would not be with another.
//!
//! The run never ends silently ([`Outcome`]): it completes, or the state
//! leaves the problem's validity region (located on the dense output to
//! [`EVENT_TOLERANCE`] in t), or becomes non-finite, or the step size falls
//! below the rounding of t, or the step limit is reached.
//!
//! ```
//! use sailstab_sim::dop853::{integrate, Dop853Params, Outcome};
//! // y' = −y from y(0) = 1: y(1) = 1/e.
//! let run = integrate(&|_t: f64, y: &[f64; 1]| [-y[0]], 0.0, [1.0], 1.0, &Dop853Params::default(), |_| {});
//! assert_eq!(run.outcome, Outcome::Completed);
//! assert!((run.y[0] - (-1f64).exp()).abs() < 1e-11);
//! ```

pub mod tableau;

use tableau::{A, B, C, D, E3, E5, STAGES, STAGES_EXTENDED};

/// Events and the validity boundary are located to this in t (absolute,
/// relative to the step's length at most 1).
pub const EVENT_TOLERANCE: f64 = 1e-12;

/// A system y′ = f(t, y) of dimension N, with Q quadratures
/// w′ = q(t, y) carried along (integrals of the solution such as a
/// dissipated energy: the stages and the error control treat (y, w) as one
/// system of dimension N + Q), and the region where it holds.
pub trait Problem<const N: usize, const Q: usize = 0> {
    /// The right-hand side f(t, y).
    fn rhs(&self, t: f64, y: &[f64; N]) -> [f64; N];

    /// The quadratures' integrands q(t, y) (none by default).
    fn quadrature(&self, _t: f64, _y: &[f64; N]) -> [f64; Q] {
        [0.0; Q]
    }

    /// f and q together: the integrator's call, for problems whose two
    /// share terms (the two methods by default).
    fn rhs_and_quadrature(&self, t: f64, y: &[f64; N]) -> ([f64; N], [f64; Q]) {
        (self.rhs(t, y), self.quadrature(t, y))
    }

    /// `Err(condition)` where the equations no longer hold (the whole
    /// space by default).
    fn check(&self, _y: &[f64; N]) -> Result<(), String> {
        Ok(())
    }

    /// Whether the caller asks the run to stop (read once a step: an
    /// interrupt ends the run as [`Outcome::Interrupted`] within a step;
    /// never by default).
    fn stopped(&self) -> bool {
        false
    }
}

impl<const N: usize, F: Fn(f64, &[f64; N]) -> [f64; N]> Problem<N> for F {
    fn rhs(&self, t: f64, y: &[f64; N]) -> [f64; N] {
        self(t, y)
    }
}

/// Settings of a run: the defaults ([`Default`]) changed by the `with_*`
/// methods (new settings can be added without breaking a caller):
///
/// ```
/// use sailstab_sim::dop853::Dop853Params;
/// let p = Dop853Params::default().with_rtol(1e-8).with_max_steps(500);
/// assert_eq!((p.rtol, p.atol, p.max_steps), (1e-8, 1e-12, 500));
/// ```
///
/// and never by a struct literal from another crate:
///
/// ```compile_fail
/// use sailstab_sim::dop853::Dop853Params;
/// let p = Dop853Params { rtol: 1e-8, atol: 1e-10, max_steps: 10, max_step: None, first_step: None, dense: true };
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct Dop853Params {
    /// Relative tolerance of the local error.
    pub rtol: f64,
    /// Absolute tolerance of the local error.
    pub atol: f64,
    /// Largest number of steps, accepted and rejected.
    pub max_steps: usize,
    /// Largest step size (None: the whole interval).
    pub max_step: Option<f64>,
    /// The first step size (None: Hairer's `HINIT` chooses).
    pub first_step: Option<f64>,
    /// Whether the dense output is built for every accepted step (three
    /// more right-hand sides per step).
    pub dense: bool,
}

impl Default for Dop853Params {
    /// rtol = 1e-10, atol = 1e-12, 10⁶ steps, dense output.
    fn default() -> Self {
        Dop853Params {
            rtol: 1e-10,
            atol: 1e-12,
            max_steps: 1_000_000,
            max_step: None,
            first_step: None,
            dense: true,
        }
    }
}

impl Dop853Params {
    /// The same settings with the relative tolerance `rtol`.
    pub fn with_rtol(self, rtol: f64) -> Self {
        Dop853Params { rtol, ..self }
    }

    /// The same settings with the absolute tolerance `atol`.
    pub fn with_atol(self, atol: f64) -> Self {
        Dop853Params { atol, ..self }
    }

    /// The same settings with at most `max_steps` steps.
    pub fn with_max_steps(self, max_steps: usize) -> Self {
        Dop853Params { max_steps, ..self }
    }

    /// The same settings with steps of at most `max_step` (None: the whole
    /// interval).
    pub fn with_max_step(self, max_step: Option<f64>) -> Self {
        Dop853Params { max_step, ..self }
    }

    /// The same settings with the first step `first_step` (None: Hairer's
    /// `HINIT` chooses).
    pub fn with_first_step(self, first_step: Option<f64>) -> Self {
        Dop853Params { first_step, ..self }
    }

    /// The same settings with the dense output built or not.
    pub fn with_dense(self, dense: bool) -> Self {
        Dop853Params { dense, ..self }
    }

    /// Checks the settings: positive finite tolerances (rtol at least
    /// 10 ε, as `dop853.f` requires), at least one step, a positive step
    /// bound. The message names the setting.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.rtol.is_finite() && self.rtol >= 10.0 * f64::EPSILON && self.rtol < 1.0) {
            return Err(format!(
                "rtol = {:e} must be at least 10 ε ≈ 2.2e-15 and below 1 (a relative error)",
                self.rtol
            ));
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return Err(format!("atol = {} must be finite and positive", self.atol));
        }
        if self.max_steps == 0 {
            return Err("max_steps must be at least 1".into());
        }
        for (name, v) in [("max_step", self.max_step), ("first_step", self.first_step)] {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(format!("{name} = {v} must be finite and positive"));
            }
        }
        Ok(())
    }
}

/// How a run ended. Every end but [`Outcome::Completed`] is before t_end,
/// at the run's `t`.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// t_end reached.
    Completed,
    /// The state left the problem's validity region: `condition` fails
    /// from `t` on (located on the dense output); the run's state is the
    /// last valid one, at `t`.
    LeftValidRegion { t: f64, condition: String },
    /// A stage or the new state was not finite.
    Diverged { t: f64 },
    /// The step size fell below the rounding of t (a singularity, or a
    /// tolerance too strict for double precision).
    StepSizeTooSmall { t: f64, h: f64 },
    /// [`Dop853Params::max_steps`] steps were taken.
    MaxStepsReached { t: f64 },
    /// The caller asked the run to stop ([`Problem::stopped`]).
    Interrupted { t: f64 },
}

/// How a run ended, without its details ([`Outcome`]'s kind): what an
/// ensemble's records keep.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum OutcomeKind {
    Completed,
    LeftValidRegion,
    Diverged,
    StepSizeTooSmall,
    MaxStepsReached,
    Interrupted,
}

impl OutcomeKind {
    /// The snake-case name (`completed`, `left_valid_region`, …).
    pub fn name(self) -> &'static str {
        match self {
            OutcomeKind::Completed => "completed",
            OutcomeKind::LeftValidRegion => "left_valid_region",
            OutcomeKind::Diverged => "diverged",
            OutcomeKind::StepSizeTooSmall => "step_size_too_small",
            OutcomeKind::MaxStepsReached => "max_steps_reached",
            OutcomeKind::Interrupted => "interrupted",
        }
    }
}

impl Outcome {
    /// The kind of ending.
    pub fn kind(&self) -> OutcomeKind {
        match self {
            Outcome::Completed => OutcomeKind::Completed,
            Outcome::LeftValidRegion { .. } => OutcomeKind::LeftValidRegion,
            Outcome::Diverged { .. } => OutcomeKind::Diverged,
            Outcome::StepSizeTooSmall { .. } => OutcomeKind::StepSizeTooSmall,
            Outcome::MaxStepsReached { .. } => OutcomeKind::MaxStepsReached,
            Outcome::Interrupted { .. } => OutcomeKind::Interrupted,
        }
    }

    /// The snake-case name (`completed`, `left_valid_region`, …).
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// Where the run ended early (None when completed).
    pub fn t(&self) -> Option<f64> {
        match self {
            Outcome::Completed => None,
            Outcome::LeftValidRegion { t, .. }
            | Outcome::Diverged { t }
            | Outcome::StepSizeTooSmall { t, .. }
            | Outcome::MaxStepsReached { t }
            | Outcome::Interrupted { t } => Some(*t),
        }
    }
}

/// The work a run took, counted as Hairer's code counts it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Steps attempted, accepted and rejected.
    pub steps: usize,
    pub accepted: usize,
    /// Rejected steps after the first accepted one (as `dop853.f` counts).
    pub rejected: usize,
    /// Right-hand side evaluations (f and q together count once).
    pub rhs_evaluations: usize,
}

/// The end of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run<const N: usize, const Q: usize = 0> {
    pub outcome: Outcome,
    /// Where the run ended, its state and its quadratures there (from 0).
    pub t: f64,
    pub y: [f64; N],
    pub w: [f64; Q],
    pub stats: Stats,
}

/// One accepted step with its continuous extension: y(t) for t in
/// [t_old, t_new] by Hairer's `CONTD8`,
/// $$ y(t_{old} + \theta h) = y_{old} + \theta\big(r_1 + (1-\theta)(r_2 + \theta(r_3 + (1-\theta)(r_4 + \theta(r_5 + (1-\theta)(r_6 + \theta r_7)))))\big), $$
/// and the quadratures w(t) alike.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseStep<const N: usize, const Q: usize = 0> {
    pub t_old: f64,
    /// The end of the step (of its valid part, where the run left the
    /// validity region within it).
    pub t_new: f64,
    /// The step's length h (the interpolant's scale).
    h: f64,
    pub y_old: [f64; N],
    pub y_new: [f64; N],
    pub w_old: [f64; Q],
    pub w_new: [f64; Q],
    /// r₁…r₇ of y and of w (all zero without [`Dop853Params::dense`]: then
    /// only the ends are known).
    r: [[f64; N]; 7],
    rq: [[f64; Q]; 7],
}

impl<const N: usize, const Q: usize> DenseStep<N, Q> {
    /// y at `t` in [t_old, t_new] from the interpolant (degree 7, error of
    /// the order of the step's).
    pub fn eval(&self, t: f64) -> [f64; N] {
        contd8(&self.y_old, &self.r, self.theta(t))
    }

    /// The quadratures w at `t`, from their interpolant.
    pub fn eval_quadratures(&self, t: f64) -> [f64; Q] {
        contd8(&self.w_old, &self.rq, self.theta(t))
    }

    /// The step's length h (the interpolant's scale; t_new − t_old
    /// unless the run left the validity region within the step).
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The interpolant's coefficients r₁…r₇ of y and of w.
    pub fn coefficients(&self) -> (&[[f64; N]; 7], &[[f64; Q]; 7]) {
        (&self.r, &self.rq)
    }

    fn theta(&self, t: f64) -> f64 {
        if self.h == 0.0 {
            1.0
        } else {
            (t - self.t_old) / self.h
        }
    }
}

/// Hairer's `CONTD8` at θ for components of length L.
fn contd8<const L: usize>(y_old: &[f64; L], r: &[[f64; L]; 7], x: f64) -> [f64; L] {
    let x1 = 1.0 - x;
    std::array::from_fn(|i| {
        let c = |k: usize| r[k][i];
        let p = c(5) + x * c(6);
        let p = c(4) + x1 * p;
        let p = c(3) + x * p;
        let p = c(2) + x1 * p;
        let p = c(1) + x * p;
        let p = c(0) + x1 * p;
        y_old[i] + x * p
    })
}

/// The stages of a step: f and q at each stage point.
struct Stages<const N: usize, const Q: usize> {
    k: [[f64; N]; STAGES_EXTENDED],
    kq: [[f64; Q]; STAGES_EXTENDED],
}

/// The step length below which an exit from the valid region found at a
/// stage (where the equations are undefined outside) is reported at that
/// stage's time rather than approached by a shorter step (relative to
/// the time, and at least 1e-9).
fn exit_tol(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// The first stage point of a step of length h from y (its stage
/// derivatives `k`) outside the problem's valid region: the stage's node
/// c and the condition it fails.
fn first_invalid<P: Problem<N, Q> + ?Sized, const N: usize, const Q: usize>(
    problem: &P,
    y: &[f64; N],
    h: f64,
    k: &[[f64; N]; STAGES_EXTENDED],
) -> Option<(f64, String)> {
    (1..STAGES).find_map(|s| {
        let ys = combine(y, h, k, &A[s], s);
        problem.check(&ys).err().map(|c| (C[s], c))
    })
}

/// Integrates `problem` from (t0, y0) to t_end (> t0), its quadratures
/// from 0, calling `on_step` with each accepted step (its dense output,
/// see [`DenseStep`]).
pub fn integrate<P: Problem<N, Q> + ?Sized, const N: usize, const Q: usize>(
    problem: &P,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    params: &Dop853Params,
    mut on_step: impl FnMut(&DenseStep<N, Q>),
) -> Run<N, Q> {
    let mut stats = Stats::default();
    let end = |outcome, t, y, w, stats| Run {
        outcome,
        t,
        y,
        w,
        stats,
    };
    let mut w = [0.0; Q];
    if let Err(condition) = problem.check(&y0) {
        let outcome = Outcome::LeftValidRegion { t: t0, condition };
        return end(outcome, t0, y0, w, stats);
    }
    let mut f = |t: f64, y: &[f64; N], stats: &mut Stats| {
        stats.rhs_evaluations += 1;
        problem.rhs_and_quadrature(t, y)
    };
    let h_max = params.max_step.unwrap_or(t_end - t0).abs();
    let (mut t, mut y) = (t0, y0);
    let mut k1 = f(t, &y, &mut stats);
    if !finite(&k1.0) || !finite(&k1.1) {
        return end(Outcome::Diverged { t }, t, y, w, stats);
    }
    let mut h = match params.first_step {
        Some(h) => h.min(h_max),
        None => initial_step(&mut f, &mut stats, t, &y, &k1.0, h_max, params),
    };
    let (mut reject, mut last) = (false, false);
    let mut st = Stages {
        k: [[0.0; N]; STAGES_EXTENDED],
        kq: [[0.0; Q]; STAGES_EXTENDED],
    };
    loop {
        if stats.steps >= params.max_steps {
            return end(Outcome::MaxStepsReached { t }, t, y, w, stats);
        }
        if problem.stopped() {
            return end(Outcome::Interrupted { t }, t, y, w, stats);
        }
        if 0.1 * h.abs() <= t.abs() * UROUND {
            return end(Outcome::StepSizeTooSmall { t, h }, t, y, w, stats);
        }
        if t + 1.01 * h - t_end > 0.0 {
            h = t_end - t;
            last = true;
        }
        stats.steps += 1;
        (st.k[0], st.kq[0]) = k1;
        for s in 1..STAGES {
            let ys = combine(&y, h, &st.k, &A[s], s);
            (st.k[s], st.kq[s]) = f(t + C[s] * h, &ys, &mut stats);
        }
        let y_new = combine(&y, h, &st.k, &B, STAGES);
        let w_new = combine(&w, h, &st.kq, &B, STAGES);
        if !finite(&y_new) || !finite(&w_new) {
            // A stage outside the valid region (where the equations may be
            // undefined: a response table's edge): a shorter step, until
            // the exit is pinned to EXIT_TOL.
            match first_invalid(problem, &y, h, &st.k) {
                Some((c, condition)) => {
                    if h <= exit_tol(t) {
                        let outcome = Outcome::LeftValidRegion {
                            t: t + c * h,
                            condition,
                        };
                        return end(outcome, t, y, w, stats);
                    }
                    (h, reject, last) = (0.25 * h, true, false);
                    continue;
                }
                None => return end(Outcome::Diverged { t }, t, y, w, stats),
            }
        }
        let err = error_norm(&st, h, (&y, &y_new), (&w, &w_new), params);
        // Hairer's control: fac = err^{1/8}/safe, clamped to [1/6, 3].
        let fac11 = err.powf(0.125);
        let fac = (fac11 / SAFE).clamp(1.0 / FAC_MAX, 1.0 / FAC_MIN);
        let mut h_new = h / fac;
        if err <= 1.0 {
            stats.accepted += 1;
            let t_new = t + h;
            let k13 = f(t_new, &y_new, &mut stats);
            if !finite(&k13.0) || !finite(&k13.1) {
                if let Err(condition) = problem.check(&y_new) {
                    // As for a stage outside: a shorter step.
                    if h <= exit_tol(t) {
                        let outcome = Outcome::LeftValidRegion {
                            t: t_new,
                            condition,
                        };
                        return end(outcome, t, y, w, stats);
                    }
                    stats.accepted -= 1;
                    (h, reject, last) = (0.25 * h, true, false);
                    continue;
                }
                return end(Outcome::Diverged { t }, t, y, w, stats);
            }
            let mut step = DenseStep {
                t_old: t,
                t_new,
                h,
                y_old: y,
                y_new,
                w_old: w,
                w_new,
                r: [[0.0; N]; 7],
                rq: [[0.0; Q]; 7],
            };
            if params.dense {
                (st.k[STAGES], st.kq[STAGES]) = k13;
                for s in STAGES + 1..STAGES_EXTENDED {
                    let ys = combine(&y, h, &st.k, &A[s], s);
                    (st.k[s], st.kq[s]) = f(t + C[s] * h, &ys, &mut stats);
                }
                step.r = dense_coefficients(&st.k, h, &y, &y_new);
                step.rq = dense_coefficients(&st.kq, h, &w, &w_new);
            }
            if let Err(condition) = problem.check(&y_new) {
                let t_exit = locate_exit(problem, &step);
                let exit = DenseStep {
                    t_new: t_exit,
                    y_new: step.eval(t_exit),
                    w_new: step.eval_quadratures(t_exit),
                    ..step
                };
                on_step(&exit);
                let outcome = Outcome::LeftValidRegion {
                    t: t_exit,
                    condition,
                };
                return end(outcome, t_exit, exit.y_new, exit.w_new, stats);
            }
            on_step(&step);
            (t, y, w, k1) = (t_new, y_new, w_new, k13);
            if last {
                return end(Outcome::Completed, t, y, w, stats);
            }
            h_new = h_new.min(h_max);
            if reject {
                h_new = h_new.min(h);
            }
            reject = false;
        } else {
            h_new = h / (1.0 / FAC_MIN).min(fac11 / SAFE);
            reject = true;
            if stats.accepted >= 1 {
                stats.rejected += 1;
            }
            last = false;
        }
        h = h_new;
    }
}

/// Hairer's rounding unit (`UROUND`).
const UROUND: f64 = 2.3e-16;
/// Safety factor.
const SAFE: f64 = 0.9;
/// Hairer's FAC1 and FAC2: a new step is between FAC_MIN·h and FAC_MAX·h.
const FAC_MIN: f64 = 0.333;
const FAC_MAX: f64 = 6.0;

fn finite<const L: usize>(y: &[f64; L]) -> bool {
    y.iter().all(|v| v.is_finite())
}

/// y + h Σ_{j<s} w_j k_j, accumulated stage by stage over the components
/// (contiguous, so the loop vectorises), skipping the tableau's zeros.
#[inline(always)]
fn combine<const L: usize>(
    y: &[f64; L],
    h: f64,
    k: &[[f64; L]; STAGES_EXTENDED],
    w: &[f64],
    s: usize,
) -> [f64; L] {
    let mut acc = [0.0; L];
    for j in 0..s {
        if w[j] != 0.0 {
            let c = w[j];
            for i in 0..L {
                acc[i] += c * k[j][i];
            }
        }
    }
    std::array::from_fn(|i| y[i] + h * acc[i])
}

/// The two sums of Hairer's error norm over components of length L:
/// Σ (E5·k / sc)² and Σ (E3·k / sc)².
fn error_sums<const L: usize>(
    k: &[[f64; L]; STAGES_EXTENDED],
    y: &[f64; L],
    y_new: &[f64; L],
    params: &Dop853Params,
) -> (f64, f64) {
    let (mut a, mut b) = ([0.0; L], [0.0; L]);
    for j in 0..STAGES {
        for i in 0..L {
            a[i] += E5[j] * k[j][i];
            b[i] += E3[j] * k[j][i];
        }
    }
    let (mut e5, mut e3) = (0.0, 0.0);
    for i in 0..L {
        let sc = params.atol + params.rtol * y[i].abs().max(y_new[i].abs());
        e5 += (a[i] / sc).powi(2);
        e3 += (b[i] / sc).powi(2);
    }
    (e5, e3)
}

/// Hairer's error norm of the step over the N + Q components (≤ 1:
/// accepted).
fn error_norm<const N: usize, const Q: usize>(
    st: &Stages<N, Q>,
    h: f64,
    (y, y_new): (&[f64; N], &[f64; N]),
    (w, w_new): (&[f64; Q], &[f64; Q]),
    params: &Dop853Params,
) -> f64 {
    let (a5, a3) = error_sums(&st.k, y, y_new, params);
    let (b5, b3) = error_sums(&st.kq, w, w_new, params);
    let (e5, e3) = (a5 + b5, a3 + b3);
    let mut deno = e5 + 0.01 * e3;
    if deno <= 0.0 {
        deno = 1.0;
    }
    h.abs() * e5 * (1.0 / ((N + Q) as f64 * deno)).sqrt()
}

/// Hairer's `HINIT`: a first step from an explicit Euler step's estimate of
/// the second derivative, for order 8 (from the state y; the quadratures
/// start at 0 and do not feed back).
fn initial_step<const N: usize, const Q: usize>(
    f: &mut impl FnMut(f64, &[f64; N], &mut Stats) -> ([f64; N], [f64; Q]),
    stats: &mut Stats,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    h_max: f64,
    params: &Dop853Params,
) -> f64 {
    let sc: [f64; N] = std::array::from_fn(|i| params.atol + params.rtol * y[i].abs());
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..N {
        dnf += (f0[i] / sc[i]).powi(2);
        dny += (y[i] / sc[i]).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_max);
    let y1: [f64; N] = std::array::from_fn(|i| y[i] + h * f0[i]);
    let (f1, _) = f(t + h, &y1, stats);
    let mut der2 = 0.0;
    for i in 0..N {
        der2 += ((f1[i] - f0[i]) / sc[i]).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        1e-6f64.max(h.abs() * 1e-3)
    } else {
        (0.01 / der12).powf(1.0 / 8.0)
    };
    (100.0 * h.abs()).min(h1).min(h_max)
}

/// Hairer's `CONTD8` coefficients r₁…r₇ of components of length L from the
/// step's 16 stages (k[12] = f at the new point, k[13..16] the dense
/// output's three).
fn dense_coefficients<const L: usize>(
    k: &[[f64; L]; STAGES_EXTENDED],
    h: f64,
    y: &[f64; L],
    y_new: &[f64; L],
) -> [[f64; L]; 7] {
    let mut r = [[0.0; L]; 7];
    for i in 0..L {
        let dy = y_new[i] - y[i];
        let bspl = h * k[0][i] - dy;
        r[0][i] = dy;
        r[1][i] = bspl;
        r[2][i] = dy - h * k[STAGES][i] - bspl;
    }
    for (d, row) in D.iter().enumerate() {
        let mut acc = [0.0; L];
        for (j, kj) in k.iter().enumerate() {
            if row[j] != 0.0 {
                for i in 0..L {
                    acc[i] += row[j] * kj[i];
                }
            }
        }
        for i in 0..L {
            r[3 + d][i] = h * acc[i];
        }
    }
    r
}

/// The first time in the step where the state leaves the validity region,
/// by bisection on the dense output to [`EVENT_TOLERANCE`]: the last valid
/// time found.
fn locate_exit<P: Problem<N, Q> + ?Sized, const N: usize, const Q: usize>(
    problem: &P,
    step: &DenseStep<N, Q>,
) -> f64 {
    let (mut lo, mut hi) = (step.t_old, step.t_new);
    while hi - lo > EVENT_TOLERANCE * (1.0f64).max(hi.abs()) {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if problem.check(&step.eval(mid)).is_ok() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests;
