//! Relative equilibria: y is cyclic and ÿ a uniform acceleration, every other
//! coordinate at rest. Newton's method on the accelerations of the non-cyclic
//! coordinates, with its Jacobian from automatic differentiation.

use crate::error::{ModelError, StateError};
use crate::sail::Sail;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Settings of the Newton solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonParams {
    /// Largest number of Newton steps.
    pub max_iterations: usize,
    /// Stop when max |q̈| of the non-cyclic coordinates is at most this.
    pub tolerance: f64,
}

impl Default for NewtonParams {
    fn default() -> Self {
        NewtonParams {
            max_iterations: 50,
            tolerance: 1e-14,
        }
    }
}

/// A point is called an equilibrium when the largest acceleration of a
/// non-cyclic coordinate is below this (non-dimensional units, forces O(1)).
pub const EQUILIBRIUM_TOLERANCE: f64 = 1e-12;

/// A solved relative equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Equilibrium {
    /// The state (velocities zero, y = 0).
    pub state: Vec<f64>,
    /// max |q̈| over the non-cyclic coordinates at `state`.
    pub residual: f64,
    /// ÿ at `state`: the uniform acceleration along the beam.
    pub acceleration_y: f64,
    /// Newton steps taken.
    pub iterations: usize,
    /// The residual at the point the paper linearises about.
    pub paper_point_residual: f64,
    /// Whether the paper's point is itself an equilibrium.
    pub paper_point_is_equilibrium: bool,
}

/// Residual max |q̈_i| over the non-cyclic coordinates i of `f`.
fn residual<const N: usize>(f: &[f64; N], cyclic: usize) -> f64 {
    (0..N / 2)
        .filter(|&i| i != cyclic)
        .map(|i| f[N / 2 + i].abs())
        .fold(0.0, f64::max)
}

/// Solves for the relative equilibrium from the paper's point.
///
/// Unknowns are the non-cyclic coordinates (x, θ and the internal one), the
/// equations their accelerations; velocities stay zero. Every iterate must lie
/// in the model's validity region.
///
/// ```
/// use sailstab_model::{equilibrium::{solve, NewtonParams}, ma::{MaSail, DEFAULT}};
/// let eq = solve(&MaSail(DEFAULT), &NewtonParams::default()).unwrap();
/// assert!(!eq.paper_point_is_equilibrium);  // Appendix B linearises about a non-equilibrium
/// assert!(eq.residual < 1e-14);
/// ```
pub fn solve<S: Sail<N>, const N: usize>(
    sail: &S,
    params: &NewtonParams,
) -> Result<Equilibrium, ModelError> {
    Ok(solve_with_jacobian(sail, params)?.0)
}

/// [`solve`], and the Jacobian ∂f/∂z at the equilibrium it found (the last
/// Newton iterate's, so that a linearisation need not evaluate it again).
pub(crate) fn solve_with_jacobian<S: Sail<N>, const N: usize>(
    sail: &S,
    params: &NewtonParams,
) -> Result<(Equilibrium, [[f64; N]; N]), ModelError> {
    let y = sail.cyclic();
    let unknowns: Vec<usize> = (0..N / 2).filter(|&i| i != y).collect();
    let mut z = sail.paper_point();
    sail.check_state(&z)?;
    // The first iterate's f and J; `f` is finite for a valid state, and
    // the loop checks every iterate.
    let mut first = Some(sail.jacobian(&z));
    let paper_point_residual = first.as_ref().map_or(0.0, |(f, _)| residual(f, y));
    let done = |z: &[f64; N], residual: f64, acceleration_y: f64, iterations: usize| Equilibrium {
        state: z.to_vec(),
        residual,
        acceleration_y,
        iterations,
        paper_point_residual,
        paper_point_is_equilibrium: paper_point_residual <= EQUILIBRIUM_TOLERANCE,
    };
    let mut iterations = 0;
    loop {
        let (f, j) = first.take().unwrap_or_else(|| sail.jacobian(&z));
        if f.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::NonFinite {
                what: "the right-hand side f(z) at the Newton iterate",
            });
        }
        let r = residual(&f, y);
        if r <= params.tolerance {
            return Ok((done(&z, r, f[N / 2 + y], iterations), j));
        }
        let m = unknowns.len();
        let a = DMatrix::from_fn(m, m, |r, c| j[N / 2 + unknowns[r]][unknowns[c]]);
        let b = DVector::from_fn(m, |r, _| -f[N / 2 + unknowns[r]]);
        let step = a.lu().solve(&b).ok_or(ModelError::EquilibriumSingular {
            iteration: iterations,
        })?;
        let stalled = |iterations: usize| match pinned(sail, &z, &unknowns, step.as_slice()) {
            Some(outside) => ModelError::EquilibriumOutside(outside),
            None => ModelError::EquilibriumNoConvergence {
                iterations,
                residual: r,
            },
        };
        if iterations == params.max_iterations {
            return Err(stalled(iterations));
        }
        iterations += 1;
        match damped_step(sail, &z, &unknowns, step.as_slice(), r) {
            Some(next) => z = next,
            None if r <= EQUILIBRIUM_TOLERANCE => {
                // No step improves on rounding level: this is the equilibrium.
                return Ok((done(&z, r, f[N / 2 + y], iterations), j));
            }
            None => return Err(stalled(iterations)),
        }
    }
}

/// The Newton step, halved until the iterate stays in the validity region and
/// lowers the residual (at most 40 halvings); `None` if no such step exists.
fn damped_step<S: Sail<N>, const N: usize>(
    sail: &S,
    z: &[f64; N],
    unknowns: &[usize],
    step: &[f64],
    r: f64,
) -> Option<[f64; N]> {
    let mut t = 1.0;
    for _ in 0..40 {
        let next = along(z, unknowns, step, t);
        if next != *z && sail.check_state(&next).is_ok() {
            let f = sail.rhs(&next);
            let rn = residual(&f, sail.cyclic());
            if rn < r {
                return Some(next);
            }
        }
        t *= 0.5;
    }
    None
}

/// `z` moved by `t` times the Newton `step` in the unknowns.
fn along<const N: usize>(z: &[f64; N], unknowns: &[usize], step: &[f64], t: f64) -> [f64; N] {
    let mut next = *z;
    for (u, s) in unknowns.iter().zip(step) {
        next[*u] += t * s;
    }
    next
}

/// Why a stalled search is pinned to the validity region's edge: the full
/// Newton step leaves the region, and no more than 10⁻⁶ of it (in its
/// largest component) stays inside. `None` where the search stalled for
/// another reason (a local minimum of the residual inside the region).
fn pinned<S: Sail<N>, const N: usize>(
    sail: &S,
    z: &[f64; N],
    unknowns: &[usize],
    step: &[f64],
) -> Option<StateError> {
    let outside = sail.check_state(&along(z, unknowns, step, 1.0)).err()?;
    let size = step.iter().fold(0.0f64, |m, s| m.max(s.abs()));
    let mut t = 0.5;
    while t * size > 1e-6 {
        if sail.check_state(&along(z, unknowns, step, t)).is_ok() {
            return None;
        }
        t *= 0.5;
    }
    Some(outside)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ma::{equilibrium_residual, MaParams, MaSail};
    use crate::mm::{MmSail, MmSpec};
    use crate::simple::{SimpleSail, SimpleSpec};

    #[test]
    fn mm_and_simple_paper_points_are_equilibria() {
        let mm = solve(
            &MmSail::new(MmSpec::default().resolve().unwrap()),
            &NewtonParams::default(),
        )
        .unwrap();
        assert!(mm.paper_point_is_equilibrium && mm.iterations == 0);
        assert_eq!(mm.state, vec![0.0; 8]);
        let s = solve(
            &SimpleSail(SimpleSpec::default().resolve().unwrap()),
            &NewtonParams::default(),
        )
        .unwrap();
        assert!(s.paper_point_is_equilibrium);
    }

    #[test]
    fn mm_acceleration_matches_sec4() {
        // Sec. IV: y(t) ≈ (1 + δ₀) cos³φ t², i.e. ÿ = 2(1 + δ₀) cos³φ.
        let p = MmSpec {
            delta0: 0.1,
            ..MmSpec::default()
        }
        .resolve()
        .unwrap();
        let eq = solve(&MmSail::new(p), &NewtonParams::default()).unwrap();
        let expect = 2.0 * 1.1 * p.phi.cos().powi(3);
        assert!((eq.acceleration_y - expect).abs() < 1e-15);
    }

    #[test]
    fn ma_equilibrium_balances_spring_and_laser() {
        let p = MaParams::new(0.1, 0.2, 1.0, 0.1, 1.0).unwrap();
        let eq = solve(&MaSail(p), &NewtonParams::default()).unwrap();
        let a = eq.state[3];
        assert!(equilibrium_residual(&p, a).abs() < 1e-14);
        assert!(eq.state[0] == 0.0 && eq.state[2] == 0.0);
        assert!(a < p.alpha0 && a > p.phi, "alpha* = {a}");
        assert!((eq.paper_point_residual - equilibrium_residual(&p, 1.0).abs()).abs() < 1e-14);
    }

    #[test]
    fn unreachable_equilibrium_is_an_error_not_a_result() {
        // α₀ = 2.35 > π/2: the only root of the α̈ residual lies just above the
        // pole at π/2; Newton from α₀ stalls at a local minimum of |α̈|.
        let p = MaParams::new(0.0, 0.05, 0.6042, 0.0, 2.3469).unwrap();
        let e = solve(&MaSail(p), &NewtonParams::default()).unwrap_err();
        assert!(
            matches!(e, ModelError::EquilibriumNoConvergence { .. }),
            "{e}"
        );
        assert!(e.to_string().contains("did not converge"));
    }
}
