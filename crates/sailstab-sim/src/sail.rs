//! A sail's nonlinear equations of motion through [`dop853`] (paper
//! Sec. IV–V): from its solved equilibrium plus offsets, the heat
//! W_Γ = ∫P_Γ dt (Eq. `eq:heat_generated`) and the incident laser energy
//! E_L = (c t_s/2L)∫Σ Ī(x_i)(−n̂_i·ŷ) dt (Eq. `eq:energy_absorbed`) carried as
//! quadratures, and the run stopped where the model's equations stop
//! holding. Any model, through [`AnySail::visit`]: the state on the stack,
//! the right-hand side monomorphised.

use crate::damping::{analyse, noise_floor, Decay};
use crate::dense::DenseSolution;
use crate::dop853::{self, integrate, Dop853Params, Outcome, Problem, Stats};
use crate::envelope::{bands, Band};
use sailstab_model::equilibrium::{solve, NewtonParams};
use sailstab_model::error::ModelError;
use sailstab_model::sail::Sail;
use sailstab_sails::any::{AnySail, SailVisitor};
use std::sync::atomic::{AtomicBool, Ordering};
use thiserror::Error;

/// Why a run could not start.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// The equilibrium to start from could not be solved.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The offsets are not one per state component.
    #[error("{given} offsets for a state of {dim} components")]
    Offsets { given: usize, dim: usize },
    /// The time span, the samples or the integrator's settings do not make
    /// a run.
    #[error("{0}")]
    Settings(String),
    /// The caller stopped the work (an ensemble between trajectories).
    #[error("interrupted")]
    Cancelled,
    /// Writing a record failed (an ensemble's journal).
    #[error("{0}")]
    Io(String),
}

/// A run of a sail: samples of the state and of the two energies on evenly
/// spaced times from the dense output, and how the run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The state components' names.
    pub names: Vec<String>,
    /// The equilibrium the offsets were added to.
    pub equilibrium: Vec<f64>,
    pub outcome: Outcome,
    pub stats: Stats,
    /// Where the run ended (t_end unless the outcome says otherwise).
    pub t: f64,
    /// The sample times (those up to where the run ended) and the states
    /// there.
    pub times: Vec<f64>,
    pub states: Vec<Vec<f64>>,
    /// W_Γ and E_L at the sample times, where the model defines its
    /// dissipated power ([`AnySail::dissipated_power`]).
    pub energies: Option<Energies>,
    /// Peaks, damping times and heat, from the dense output.
    pub summary: Summary,
    /// Each quantity's range in equal time bins of [0, t] from the dense
    /// output, where they were asked for: the state components by name,
    /// then `W_gamma`, `E_L` and `r_H` where the model defines its heat.
    pub bands: Vec<(String, Band)>,
}

/// The damper's heat W_Γ and the incident laser energy E_L at a run's
/// sample times.
#[derive(Debug, Clone, PartialEq)]
pub struct Energies {
    pub w_gamma: Vec<f64>,
    pub e_l: Vec<f64>,
}

impl Energies {
    /// r_H = W_Γ/E_L at every sample.
    pub fn r_h(&self) -> Vec<f64> {
        self.w_gamma
            .iter()
            .zip(&self.e_l)
            .map(|(w, e)| r_h(*w, *e))
            .collect()
    }
}

/// What a run says about the decay of its perturbation (paper Sec. IV–V),
/// located on the dense output.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// The peak and damping times of |q − q_eq| for every state component
    /// but y and ẏ (which do not decay: the sail accelerates along the
    /// beam), in the state's order, then of r_H = W_Γ/E_L where the model
    /// defines its heat.
    pub decays: Vec<(String, Decay)>,
    /// The energies where the model defines its heat.
    pub heat: Option<Heat>,
}

/// The damper's heat and the laser's energy at the run's end, and the
/// largest ratio (paper Sec. V).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heat {
    pub w_gamma: f64,
    pub e_l: f64,
    pub r_h_final: f64,
    pub r_h_max: f64,
    pub r_h_max_t: f64,
}

/// r_H = W_Γ/E_L (0 while no laser energy has arrived).
pub fn r_h(w_gamma: f64, e_l: f64) -> f64 {
    if e_l > 0.0 {
        w_gamma / e_l
    } else {
        0.0
    }
}

impl Trajectory {
    /// Component `i` at every sample.
    pub fn column(&self, i: usize) -> Vec<f64> {
        self.states.iter().map(|z| z[i]).collect()
    }

    /// r_H at every sample, where the model defines its heat.
    pub fn r_h(&self) -> Option<Vec<f64>> {
        self.energies.as_ref().map(Energies::r_h)
    }
}

/// Grid points per step at which the quantities are scanned for their
/// extrema and crossings (then refined on the interpolant).
const GRID_PER_STEP: usize = 4;

/// The components whose decay a summary reports: all but y and ẏ.
pub fn decaying_components(names: &[&str]) -> Vec<usize> {
    (0..names.len())
        .filter(|&i| names[i] != "y" && names[i] != "vy")
        .collect()
}

/// A thread's buffers for runs, reused from run to run (an ensemble's runs
/// would otherwise map and unmap megabytes each).
#[derive(Default)]
struct Scratch {
    sol: DenseSolution,
    grid: Vec<f64>,
    /// Each summarised quantity's values on the grid, one after another.
    columns: Vec<f64>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// The summary of a run from its dense solution (state components, then
/// W_Γ and E_L): the decay of each of [`decaying_components`] that
/// `decays` names (every one for None), and r_H's and the heat where
/// `heat_defined`, measured above the noise floor of a run of `accepted`
/// steps with `params`' tolerances (`accepted` None for a run with no
/// offset: no perturbation). None when `stop` is set part way.
#[allow(clippy::too_many_arguments)]
fn summarise(
    sol: &DenseSolution,
    (grid, columns): (&mut Vec<f64>, &mut Vec<f64>),
    names: &[&str],
    equilibrium: &[f64],
    (t_end, params, accepted): (f64, &Dop853Params, Option<usize>),
    (completed, heat_defined): (bool, bool),
    decays: Option<&[String]>,
    stop: Option<&AtomicBool>,
) -> Option<Summary> {
    let stopped = || stop.is_some_and(|s| s.load(Ordering::Relaxed));
    let dim = sol.dim();
    let n = names.len();
    // The quantities: a state component's distance from the equilibrium,
    // or r_H (None).
    let mut quantities: Vec<Option<usize>> = decaying_components(names)
        .into_iter()
        .filter(|&i| decays.is_none_or(|d| d.iter().any(|w| w == names[i])))
        .map(Some)
        .collect();
    if heat_defined {
        quantities.push(None);
    }
    let value = |q: Option<usize>, z: &[f64]| match q {
        Some(i) => (z[i] - equilibrium[i]).abs(),
        None => r_h(z[n], z[n + 1]),
    };
    // The grid, and every quantity there (column after column).
    let steps = sol.steps();
    let points = if steps == 0 {
        0
    } else {
        steps * GRID_PER_STEP + 1
    };
    grid.clear();
    columns.clear();
    columns.resize(quantities.len() * points, 0.0);
    let mut z = vec![0.0; dim];
    for s in 0..steps {
        if s % 4096 == 0 && stopped() {
            return None;
        }
        let (a, b) = sol.step_interval(s);
        let last = if s + 1 == steps {
            GRID_PER_STEP + 1
        } else {
            GRID_PER_STEP
        };
        for j in 0..last {
            let t = a + (b - a) * j as f64 / GRID_PER_STEP as f64;
            sol.eval_all_in(s, t, &mut z);
            let p = grid.len();
            grid.push(t);
            for (k, &q) in quantities.iter().enumerate() {
                columns[k * points + p] = value(q, &z);
            }
        }
    }
    let mut decays = Vec::new();
    if grid.is_empty() {
        return Some(Summary { decays, heat: None });
    }
    for (k, &q) in quantities.iter().enumerate() {
        if stopped() {
            return None;
        }
        let hint = std::cell::Cell::new(0);
        let g = |t: f64| {
            let s = sol.step_near(t, hint.get());
            hint.set(s);
            match q {
                Some(i) => (sol.eval_in(s, i, t) - equilibrium[i]).abs(),
                None => r_h(sol.eval_in(s, n, t), sol.eval_in(s, n + 1, t)),
            }
        };
        let values = &columns[k * points..(k + 1) * points];
        let name = q.map_or("r_H", |i| names[i]);
        // The floor: q's own, at its largest |q| on the grid; r_H's, W_Γ's
        // (at its end, where it is largest) over E_L there.
        let floor = accepted.map(|steps| {
            let floor = |scale| noise_floor(steps, params.rtol, params.atol, scale);
            match q {
                Some(i) => floor(equilibrium[i].abs() + values.iter().fold(0.0, |a, &v| v.max(a))),
                None => {
                    let e_l = z_end(sol, n + 1);
                    if e_l > 0.0 {
                        floor(z_end(sol, n)) / e_l
                    } else {
                        0.0
                    }
                }
            }
        });
        decays.push((
            name.to_string(),
            analyse(g, grid, values, t_end, completed, floor),
        ));
    }
    // z: the state and the quadratures at the run's end, the grid's last
    // point.
    let heat = heat_defined.then(|| {
        let d = decays[decays.len() - 1].1;
        Heat {
            w_gamma: z[n],
            e_l: z[n + 1],
            r_h_final: r_h(z[n], z[n + 1]),
            r_h_max: d.peak.value,
            r_h_max_t: d.peak.t,
        }
    });
    Some(Summary { decays, heat })
}

/// Component `i` of a dense solution at its end.
fn z_end(sol: &DenseSolution, i: usize) -> f64 {
    let s = sol.steps() - 1;
    sol.eval_in(s, i, sol.step_interval(s).1)
}

/// The offsets vector from `NAME=VALUE` pairs over the sail's state names
/// (unnamed components 0). An unknown or repeated name is an error that
/// lists the valid names.
pub fn offsets_by_name(names: &[&str], given: &[(String, f64)]) -> Result<Vec<f64>, SimError> {
    let mut offsets = vec![0.0; names.len()];
    let mut seen = vec![false; names.len()];
    for (name, v) in given {
        let Some(i) = names.iter().position(|n| n == name) else {
            return Err(SimError::Settings(format!(
                "'{name}' is not a state component of this sail (it has {})",
                names.join(", ")
            )));
        };
        if seen[i] {
            return Err(SimError::Settings(format!("'{name}' is given twice")));
        }
        if !v.is_finite() {
            return Err(SimError::Settings(format!("{name} = {v} is not finite")));
        }
        (offsets[i], seen[i]) = (*v, true);
    }
    Ok(offsets)
}

/// Integrates `sail` from its equilibrium plus `offsets` (one per state
/// component) over [0, t_end], sampled at `samples` ≥ 2 evenly spaced times.
pub fn simulate(
    sail: &AnySail,
    offsets: &[f64],
    t_end: f64,
    params: &Dop853Params,
    samples: usize,
) -> Result<Trajectory, SimError> {
    simulate_until(sail, offsets, t_end, params, (samples, 0), None)
}

/// [`simulate`] with each quantity's range in `bands` equal time bins
/// ([`Trajectory::bands`]; none for 0), ending as [`Outcome::Interrupted`]
/// within a step of `stop` being set (a caller's interrupt).
pub fn simulate_until(
    sail: &AnySail,
    offsets: &[f64],
    t_end: f64,
    params: &Dop853Params,
    (samples, bands): (usize, usize),
    stop: Option<&AtomicBool>,
) -> Result<Trajectory, SimError> {
    sail.visit(Simulate {
        samples: (samples, bands),
        stop,
        ..Simulate::of(sail, offsets, t_end, params)
    })
}

/// [`simulate`] for any [`Sail`]: a built-in model, or a sail the
/// d'Alembert engine builds from a geometry (`Engine<G>`);
/// `laser_factor` turns its intercepted power into E_L in its units
/// ([`sailstab_sails::any::SiScales::laser_energy`]).
pub fn simulate_sail<S: Sail<N>, const N: usize>(
    sail: &S,
    laser_factor: f64,
    offsets: &[f64],
    t_end: f64,
    params: &Dop853Params,
    samples: usize,
) -> Result<Trajectory, SimError> {
    simulate_sail_until(
        sail,
        laser_factor,
        offsets,
        t_end,
        params,
        (samples, 0),
        None,
        None,
    )
}

/// [`simulate`] whose summary holds the decays of the state components
/// `decays` names (and r_H's, where the sail defines its heat) only: what
/// an ensemble's records read.
pub fn simulate_decays(
    sail: &AnySail,
    offsets: &[f64],
    t_end: f64,
    params: &Dop853Params,
    decays: &[String],
) -> Result<Trajectory, SimError> {
    sail.visit(Simulate {
        decays: Some(decays),
        ..Simulate::of(sail, offsets, t_end, params)
    })
}

/// [`simulate_sail`] with `bands` time bins of ranges ([`simulate_until`]),
/// stopped within a step of `stop` being set, summarising the decays
/// `decays` names (every one for None).
#[allow(clippy::too_many_arguments)]
fn simulate_sail_until<S: Sail<N>, const N: usize>(
    sail: &S,
    laser_factor: f64,
    offsets: &[f64],
    t_end: f64,
    params: &Dop853Params,
    (samples, bands): (usize, usize),
    stop: Option<&AtomicBool>,
    decays: Option<&[String]>,
) -> Result<Trajectory, SimError> {
    crate::ensemble::check_horizon(t_end)?;
    params.validate().map_err(SimError::Settings)?;
    if samples < 2 {
        return Err(SimError::Settings(format!(
            "{samples} samples: at least 2 are needed"
        )));
    }
    let equilibrium = solve(sail, &NewtonParams::default())?.state;
    if offsets.len() != N {
        return Err(SimError::Offsets {
            given: offsets.len(),
            dim: N,
        });
    }
    let z0: [f64; N] = std::array::from_fn(|i| equilibrium[i] + offsets[i]);
    let heat_defined = sail.dissipated_power(&z0).is_some();
    let names = sail.state_names().to_vec();
    let (run, summary, bands) = SCRATCH.with(|scratch| {
        let mut scratch = scratch.borrow_mut();
        let Scratch { sol, grid, columns } = &mut *scratch;
        let mut run = run(sail, z0, t_end, params, samples, (laser_factor, stop), sol);
        if !heat_defined {
            run.energies = None;
        }
        // An interrupted run is not summarised, and a summary stopped
        // part way makes the run interrupted: the caller stopped it.
        let summary = if matches!(run.outcome, Outcome::Interrupted { .. }) {
            None
        } else {
            summarise(
                sol,
                (grid, columns),
                &names,
                &equilibrium,
                (
                    t_end,
                    params,
                    offsets
                        .iter()
                        .any(|o| *o != 0.0)
                        .then_some(run.stats.accepted),
                ),
                (run.outcome == Outcome::Completed, heat_defined),
                decays,
                stop,
            )
        };
        let summary = summary.unwrap_or_else(|| {
            run.outcome = Outcome::Interrupted { t: run.t };
            Summary {
                decays: Vec::new(),
                heat: None,
            }
        });
        let bands = if matches!(run.outcome, Outcome::Interrupted { .. }) {
            Vec::new()
        } else {
            quantity_bands(sol, &names, (run.t, bands), heat_defined)
        };
        (run, summary, bands)
    });
    Ok(Trajectory {
        names: names.iter().map(|n| n.to_string()).collect(),
        equilibrium,
        summary,
        bands,
        ..run
    })
}

/// Each state component's range, then W_Γ's, E_L's and r_H's where
/// `heat` (the dense solution holds the state, then W_Γ and E_L), in
/// `bins` bins of [0, t]; none for 0 bins.
fn quantity_bands(
    sol: &DenseSolution,
    names: &[&str],
    (t, bins): (f64, usize),
    heat: bool,
) -> Vec<(String, Band)> {
    let n = names.len();
    type Quantity = Box<dyn Fn(&[f64]) -> f64>;
    let mut quantities: Vec<(String, Quantity)> = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            (
                name.to_string(),
                Box::new(move |z: &[f64]| z[i]) as Quantity,
            )
        })
        .collect();
    if heat {
        quantities.push(("W_gamma".into(), Box::new(move |z: &[f64]| z[n])));
        quantities.push(("E_L".into(), Box::new(move |z: &[f64]| z[n + 1])));
        quantities.push(("r_H".into(), Box::new(move |z: &[f64]| r_h(z[n], z[n + 1]))));
    }
    if bins == 0 {
        return Vec::new();
    }
    let (names, fs): (Vec<String>, Vec<Quantity>) = quantities.into_iter().unzip();
    bands(sol, (0.0, t), bins, &fs)
        .map(|b| names.into_iter().zip(b).collect())
        .unwrap_or_default()
}

/// [`simulate_sail`] for the sail an [`AnySail`] holds.
struct Simulate<'a> {
    laser_factor: f64,
    offsets: &'a [f64],
    t_end: f64,
    params: &'a Dop853Params,
    samples: (usize, usize),
    stop: Option<&'a AtomicBool>,
    decays: Option<&'a [String]>,
}

impl<'a> Simulate<'a> {
    /// A run of `sail` with two samples, no bins, no interrupt and every
    /// decay summarised.
    fn of(
        sail: &AnySail,
        offsets: &'a [f64],
        t_end: f64,
        params: &'a Dop853Params,
    ) -> Simulate<'a> {
        Simulate {
            laser_factor: sail.si_scales().laser_energy,
            offsets,
            t_end,
            params,
            samples: (2, 0),
            stop: None,
            decays: None,
        }
    }
}

impl SailVisitor for Simulate<'_> {
    type Output = Result<Trajectory, SimError>;

    fn visit<S: Sail<N>, const N: usize>(self, sail: &S) -> Self::Output {
        simulate_sail_until(
            sail,
            self.laser_factor,
            self.offsets,
            self.t_end,
            self.params,
            self.samples,
            self.stop,
            self.decays,
        )
    }
}

/// A sail as a [`Problem`] with the two quadratures [W_Γ, E_L], stopped
/// when `stop` is set.
struct SailProblem<'a, S> {
    sail: &'a S,
    laser_factor: f64,
    stop: Option<&'a AtomicBool>,
}

impl<S: Sail<N>, const N: usize> Problem<N, 2> for SailProblem<'_, S> {
    fn rhs(&self, _t: f64, y: &[f64; N]) -> [f64; N] {
        self.sail.rhs(y)
    }

    fn quadrature(&self, _t: f64, y: &[f64; N]) -> [f64; 2] {
        [
            self.sail.dissipated_power(y).unwrap_or(0.0),
            self.laser_factor * self.sail.intercepted_power(y).unwrap_or(0.0),
        ]
    }

    fn rhs_and_quadrature(&self, _t: f64, y: &[f64; N]) -> ([f64; N], [f64; 2]) {
        let (f, dissipated, intercepted) = self.sail.rhs_and_powers(y);
        (
            f,
            [
                dissipated.unwrap_or(0.0),
                self.laser_factor * intercepted.unwrap_or(0.0),
            ],
        )
    }

    fn check(&self, y: &[f64; N]) -> Result<(), String> {
        self.sail.check_state(y).map_err(|e| e.to_string())
    }

    fn stopped(&self) -> bool {
        self.stop.is_some_and(|s| s.load(Ordering::Relaxed))
    }
}

/// The run itself: the samples, and every step's interpolant into `sol`.
fn run<S: Sail<N>, const N: usize>(
    sail: &S,
    z0: [f64; N],
    t_end: f64,
    params: &Dop853Params,
    samples: usize,
    (laser_factor, stop): (f64, Option<&AtomicBool>),
    sol: &mut DenseSolution,
) -> Trajectory {
    {
        let problem = SailProblem {
            sail,
            laser_factor,
            stop,
        };
        let n = samples;
        let at = |k: usize| t_end * k as f64 / (n - 1) as f64;
        let (mut times, mut states, mut heat, mut laser) =
            (vec![0.0], vec![z0.to_vec()], vec![0.0], vec![0.0]);
        let mut next = 1;
        sol.reset(N + 2);
        let run = integrate(
            &problem,
            0.0,
            z0,
            t_end,
            params,
            |step: &dop853::DenseStep<N, 2>| {
                sol.push(step);
                while next < n && at(next) <= step.t_new {
                    let t = at(next);
                    let (y, w) = if t == step.t_new {
                        (step.y_new, step.w_new)
                    } else {
                        (step.eval(t), step.eval_quadratures(t))
                    };
                    times.push(t);
                    states.push(y.to_vec());
                    heat.push(w[0]);
                    laser.push(w[1]);
                    next += 1;
                }
            },
        );
        Trajectory {
            names: Vec::new(),
            equilibrium: Vec::new(),
            outcome: run.outcome,
            stats: run.stats,
            t: run.t,
            times,
            states,
            energies: Some(Energies {
                w_gamma: heat,
                e_l: laser,
            }),
            summary: Summary {
                decays: Vec::new(),
                heat: None,
            },
            bands: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sailstab_poly::poly::Poly;
    use sailstab_sails::any::{CharPolyRoute, SailSpec};

    /// A small perturbation of the Fig. 4 sail decays at the rate of its
    /// slowest eigenvalue (the linearisation's spectral abscissa): the
    /// largest |x| over one slow period early and one late fall by
    /// e^{Re λ₁ Δt}.
    #[test]
    fn small_oscillations_decay_at_the_slowest_eigenvalue_rate() {
        let sail = SailSpec::preset("fig4").unwrap().resolve().unwrap();
        let poly = Poly::new(&sail.char_poly(CharPolyRoute::Default).unwrap()).unwrap();
        let (abscissa, _) = poly.roots().unwrap().spectral_abscissa();
        let mut offsets = vec![0.0; sail.dim()];
        offsets[0] = 1e-6;
        let run = simulate(&sail, &offsets, 400.0, &Dop853Params::default(), 40001).unwrap();
        assert_eq!(run.outcome, Outcome::Completed);
        assert_eq!(run.times.len(), 40001);
        let window = |from: f64, to: f64| {
            run.times
                .iter()
                .zip(&run.states)
                .filter(|(t, _)| **t >= from && **t < to)
                .map(|(_, z)| z[0].abs())
                .fold(0.0, f64::max)
        };
        // Im λ₁ ≈ 0.52 (Sec. IV): one slow period.
        let period = 2.0 * std::f64::consts::PI / 0.52;
        let (t1, t2) = (200.0, 400.0 - period);
        let rate = (window(t2, t2 + period) / window(t1, t1 + period)).ln() / (t2 - t1);
        assert!(
            (rate / abscissa - 1.0).abs() < 0.05,
            "decay rate {rate} against Re λ₁ = {abscissa}"
        );
        // The heat grows and is a tiny share of the laser energy.
        let en = run.energies.as_ref().unwrap();
        let (w, e) = (*en.w_gamma.last().unwrap(), *en.e_l.last().unwrap());
        assert!(w > 0.0 && e > 0.0 && w < 1e-6 * e, "{w} {e}");
    }

    /// A run asked to stop ends within a step as `interrupted`, wherever
    /// it is: set before it starts, at its start; set from another thread
    /// while it runs, long before its horizon.
    /// A summary of some decays holds exactly what the full summary says
    /// of them, and nothing else (the ensemble's route).
    #[test]
    fn a_summary_of_some_decays_is_the_full_summary_s() {
        let sail = SailSpec::preset("fig4").unwrap().resolve().unwrap();
        let offsets = [0.3, 0.0, 0.2, 0.0, 0.1, 0.0, 0.1, 0.0];
        let p = Dop853Params::default();
        let full = simulate(&sail, &offsets, 300.0, &p, 2).unwrap();
        let wanted = ["x", "vtheta"].map(String::from);
        let some = simulate_decays(&sail, &offsets, 300.0, &p, &wanted).unwrap();
        let names: Vec<&str> = some
            .summary
            .decays
            .iter()
            .map(|(n, _)| n.as_str())
            .collect();
        assert_eq!(names, ["x", "vtheta", "r_H"]);
        for (name, d) in &some.summary.decays {
            let theirs = full.summary.decays.iter().find(|(n, _)| n == name).unwrap();
            assert_eq!(*d, theirs.1, "{name}");
        }
        assert_eq!(some.summary.heat, full.summary.heat);
        assert_eq!(some.states, full.states);
    }

    #[test]
    fn a_stopped_run_ends_as_interrupted() {
        let sail = SailSpec::preset("sec6-default").unwrap().resolve().unwrap();
        let offsets = [0.1, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0];
        let params = Dop853Params::default();
        let stop = AtomicBool::new(true);
        let run = simulate_until(&sail, &offsets, 100.0, &params, (11, 0), Some(&stop)).unwrap();
        assert_eq!(run.outcome, Outcome::Interrupted { t: 0.0 });
        let stop = std::sync::Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let setter = std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(30));
            flag.store(true, Ordering::Relaxed);
        });
        // A horizon that takes seconds to reach.
        let run = simulate_until(&sail, &offsets, 1e6, &params, (11, 0), Some(&stop)).unwrap();
        setter.join().unwrap();
        let Outcome::Interrupted { t } = run.outcome else {
            panic!("{:?}", run.outcome)
        };
        assert!(t > 0.0 && t < 1e6, "{t}");
    }

    /// The d'Alembert engine's MM geometry, which derives its equations,
    /// heat and laser power from positions, forces and normals alone, runs
    /// the same trajectory as the hand-typed MM sail; every geometry runs,
    /// with its own power flows (none for the printed MA forces, E6).
    #[test]
    fn the_engine_geometries_simulate_as_the_models_do() {
        use sailstab_model::dalembert::Engine;
        use sailstab_model::geometry::{
            CrossMassGeometry, MaGeometry, MaInternalGeometry, MmGeometry,
        };
        use sailstab_model::ma::MaSpec;
        use sailstab_model::mm::{MmSail, MmSpec};
        let p = MmSpec::default().resolve().unwrap();
        let factor = SailSpec::preset("sec6-default")
            .unwrap()
            .resolve()
            .unwrap()
            .si_scales()
            .laser_energy;
        let offsets = [0.1, 0.0, 0.05, 0.0, 0.0, 0.0, 0.02, 0.0];
        let params = Dop853Params::default();
        let hand = simulate_sail(&MmSail::new(p), factor, &offsets, 100.0, &params, 11).unwrap();
        let engine =
            simulate_sail(&Engine(MmGeometry(p)), factor, &offsets, 100.0, &params, 11).unwrap();
        assert_eq!(engine.outcome, Outcome::Completed);
        for (a, b) in hand.states.iter().zip(&engine.states) {
            for (x, y) in a.iter().zip(b) {
                assert!((x - y).abs() < 1e-8 * (1.0 + x.abs()), "{x} {y}");
            }
        }
        let last = |r: &Trajectory| {
            let en = r.energies.as_ref().unwrap();
            (*en.w_gamma.last().unwrap(), *en.e_l.last().unwrap())
        };
        let ((w1, e1), (w2, e2)) = (last(&hand), last(&engine));
        assert!((w1 - w2).abs() < 1e-8 * w1 && (e1 - e2).abs() < 1e-10 * e1);
        let cross = simulate_sail(
            &Engine(CrossMassGeometry(p)),
            factor,
            &offsets,
            100.0,
            &params,
            2,
        )
        .unwrap();
        assert!(cross.energies.is_some() && cross.summary.heat.unwrap().w_gamma > 0.0);
        let ma = MaSpec::default().resolve().unwrap();
        let mut ma_offsets = [0.0; 8];
        ma_offsets[3] = 0.01;
        let internal = simulate_sail(
            &Engine(MaInternalGeometry(ma)),
            1.0,
            &ma_offsets,
            50.0,
            &params,
            2,
        )
        .unwrap();
        assert_eq!(internal.outcome, Outcome::Completed);
        assert!(internal.summary.heat.unwrap().w_gamma > 0.0);
        let printed =
            simulate_sail(&Engine(MaGeometry(ma)), 1.0, &ma_offsets, 50.0, &params, 2).unwrap();
        assert!(printed.energies.is_none() && printed.summary.heat.is_none());
    }

    #[test]
    fn bad_settings_are_errors_not_runs() {
        let sail = SailSpec::preset("fig4").unwrap().resolve().unwrap();
        let p = Dop853Params::default();
        assert!(matches!(
            simulate(&sail, &[0.0; 3], 1.0, &p, 10),
            Err(SimError::Offsets { .. })
        ));
        assert!(simulate(&sail, &[0.0; 8], -1.0, &p, 10).is_err());
        assert!(simulate(&sail, &[0.0; 8], 1.0, &p, 1).is_err());
    }

    /// Turned far enough that a mirror faces away from the beam, the run
    /// stops where the MM sail's equations stop holding (0 < φ − θ).
    #[test]
    fn leaving_the_valid_region_ends_the_run_there() {
        let sail = SailSpec::preset("fig4").unwrap().resolve().unwrap();
        let mut offsets = vec![0.0; sail.dim()];
        offsets[6] = 3.0; // a hard spin: θ̇ = 3
        let run = simulate(&sail, &offsets, 100.0, &Dop853Params::default(), 101).unwrap();
        let Outcome::LeftValidRegion { t, condition } = &run.outcome else {
            panic!("{:?}", run.outcome)
        };
        assert!(condition.contains("eq:angle_restriction_mm"), "{condition}");
        assert!(*t > 0.0 && *t < 100.0 && run.t == *t);
        assert!(run.times.iter().all(|s| s <= t));
    }

    /// The paper's Sec. IV–V case (Fig. 4 parameters; x₀ = 0.5, θ₀ = 0.35,
    /// ẋ₀ = θ̇₀ = 0.15) to t = 1000, the horizon at which the printed heat
    /// and energy ratio come out: W_Γ, E_L/W_Γ, the peak of r_H = W_Γ/E_L
    /// and the peak times of θ, ẋ, θ̇, each within half a unit of the
    /// printed last digit (`data/paper_values.json`). (x's peak, at
    /// t = 6.04 against the printed 6.1, is left to the errata.)
    #[test]
    fn the_sec4_case_reproduces_the_printed_heat_and_peaks() {
        use sailstab_model::presets::paper_value;
        let sail = SailSpec::preset("fig4").unwrap().resolve().unwrap();
        let mut offsets = vec![0.0; sail.dim()];
        (offsets[0], offsets[2], offsets[4], offsets[6]) = (0.5, 0.35, 0.15, 0.15);
        let run = simulate(&sail, &offsets, 1000.0, &Dop853Params::default(), 100_001).unwrap();
        assert_eq!(run.outcome, Outcome::Completed);
        let within = |name: &str, ours: f64| {
            let p = paper_value(name).unwrap();
            assert!(
                (ours - p.value).abs() <= p.half_width,
                "{name}: {ours} against {}",
                p.value
            );
        };
        let en = run.energies.as_ref().unwrap();
        let (w, e) = (*en.w_gamma.last().unwrap(), *en.e_l.last().unwrap());
        within("sec5.total_heat", w);
        within("sec5.laser_to_heat_ratio", e / w);
        let r_h_max = en
            .w_gamma
            .iter()
            .zip(&en.e_l)
            .skip(1)
            .map(|(w, e)| w / e)
            .fold(0.0, f64::max);
        within("sec5.peak_absorption_equivalent", r_h_max);
        let peak_time = |k: usize| {
            let (mut best, mut at) = (0.0, 0.0);
            for (t, z) in run.times.iter().zip(&run.states) {
                let v = (z[k] - run.equilibrium[k]).abs();
                if v > best {
                    (best, at) = (v, *t);
                }
            }
            at
        };
        within("sec4.t_max_theta", peak_time(2));
        within("sec4.t_max_vx", peak_time(4));
        within("sec4.t_max_vtheta", peak_time(6));
    }
}
