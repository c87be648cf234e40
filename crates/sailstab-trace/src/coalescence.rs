//! Coalescence points: complex double roots of a two-parameter polynomial
//! family P(λ; k, Γ), located by Newton's method on the augmented system
//!
//! $$ P(\lambda; k, \Gamma) = 0, \qquad \partial_\lambda P(\lambda; k, \Gamma) = 0 $$
//!
//! in the four real unknowns (k, Γ, Re λ, Im λ). Two complex equations in two
//! real parameters and one complex root: generically isolated points of the
//! (k, Γ) plane, where two complex-conjugate pairs meet (paper Sec. IV,
//! Fig. 3(b) and (c)). The Jacobian of the system is exact: λ-derivatives by
//! Horner, parameter derivatives from the caller's automatic differentiation
//! ([`PolyJet`]). A complex derivative f′ gives the real 2 × 2 block
//! [[Re f′, −Im f′], [Im f′, Re f′]] in (Re λ, Im λ).

use nalgebra::{Matrix4, Vector4};
use num_complex::Complex64;
use sailstab_poly::jet::{JetValues, PolyJet};
use sailstab_poly::poly::Poly;

/// Where Newton starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    pub k: f64,
    pub gamma: f64,
    /// Upper half-plane (Im λ > 0).
    pub lambda: Complex64,
}

/// A located coalescence point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coalescence {
    pub k: f64,
    pub gamma: f64,
    pub lambda: Complex64,
    /// max(|P(λ)| / Σ|c_j||λ|^j, |P′(λ)| / Σ j|c_j||λ|^(j−1)): relative,
    /// rounding level at a converged point.
    pub residual: f64,
    pub iterations: usize,
}

/// Settings of the Newton iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoalescenceParams {
    pub max_iterations: usize,
    /// Converged when the largest relative step is below this.
    pub step_tolerance: f64,
}

impl Default for CoalescenceParams {
    fn default() -> Self {
        CoalescenceParams {
            max_iterations: 60,
            step_tolerance: 1e-14,
        }
    }
}

/// Why no coalescence point came out.
#[derive(Debug, thiserror::Error)]
pub enum CoalescenceError<E: std::fmt::Display> {
    /// The family could not be evaluated (e.g. Newton stepped to k < 0).
    #[error("{0}")]
    Family(E),
    #[error("the coalescence Newton iteration did not converge after {iterations} steps (last relative step {step:e})")]
    NoConvergence { iterations: usize, step: f64 },
    #[error("the coalescence Newton system is singular at step {iteration}")]
    Singular { iteration: usize },
    /// The pair met on the real axis: an exceptional point, a curve in the
    /// (k, Γ) plane rather than a point (`locate ep` finds it).
    #[error("the iteration converged to a real double root at k = {k}, gamma = {gamma} (an exceptional point: use `locate ep`)")]
    RealDoubleRoot { k: f64, gamma: f64 },
    #[error("the start has Im lambda = {0}; a coalescence of complex pairs needs Im lambda > 0")]
    NotComplex(f64),
}

/// The scaled residual [Re P, Im P, Re P′, Im P′] / scales.
fn residual_vector(v: &JetValues) -> Vector4<f64> {
    let (sp, sd) = (
        v.scale_p.max(f64::MIN_POSITIVE),
        v.scale_dp.max(f64::MIN_POSITIVE),
    );
    Vector4::new(v.p.re / sp, v.p.im / sp, v.dp.re / sd, v.dp.im / sd)
}

/// The Jacobian of [`residual_vector`] in (k, Γ, Re λ, Im λ), scales frozen.
fn jacobian(v: &JetValues) -> Matrix4<f64> {
    let (sp, sd) = (
        v.scale_p.max(f64::MIN_POSITIVE),
        v.scale_dp.max(f64::MIN_POSITIVE),
    );
    let rows = |f: Complex64, f_k: Complex64, f_g: Complex64, df: Complex64, s: f64| {
        [
            [f_k.re / s, f_g.re / s, df.re / s, -df.im / s],
            [f_k.im / s, f_g.im / s, df.im / s, df.re / s],
            [f.re, f.im, 0.0, 0.0],
        ]
    };
    let a = rows(v.p, v.p_s, v.p_t, v.dp, sp);
    let b = rows(v.dp, v.dp_s, v.dp_t, v.d2p, sd);
    Matrix4::from_rows(&[a[0].into(), a[1].into(), b[0].into(), b[1].into()])
}

fn norm(r: &Vector4<f64>) -> f64 {
    r.amax()
}

/// Largest step relative to the unknowns' own sizes (λ's parts relative to |λ|).
fn relative_step(u: &Vector4<f64>, d: &Vector4<f64>) -> f64 {
    let lam = u[2].hypot(u[3]).max(f64::MIN_POSITIVE);
    let rel = |i: usize, s: f64| d[i].abs() / s.max(f64::MIN_POSITIVE);
    rel(0, u[0].abs())
        .max(rel(1, u[1].abs()))
        .max(rel(2, lam))
        .max(rel(3, lam))
}

/// Locates the coalescence point nearest `start` for the family `jet`.
///
/// Steps are halved (at most 30 times) while they increase the scaled
/// residual or leave the family's valid region; near convergence, where the
/// residual is rounding noise, full steps are taken. Converged when the
/// relative step falls below `step_tolerance`, or stagnates below 1e-9
/// (rounding floor).
///
/// ```
/// use num_complex::Complex64;
/// use sailstab_poly::jet::PolyJet;
/// use sailstab_trace::coalescence::{locate, CoalescenceParams, Start};
/// // (λ² + λ + 1)² + (k − 1) + (Γ − 1)λ = λ⁴ + 2λ³ + 3λ² + (1 + Γ)λ + k has
/// // the double root −1/2 + i√3/2 at k = Γ = 1.
/// let family = |k: f64, g: f64| -> Result<PolyJet, String> {
///     Ok(PolyJet {
///         p: vec![1.0, 2.0, 3.0, 1.0 + g, k],
///         dp_ds: vec![0.0, 0.0, 0.0, 0.0, 1.0],
///         dp_dt: vec![0.0, 0.0, 0.0, 1.0, 0.0],
///     })
/// };
/// let start = Start { k: 1.2, gamma: 0.8, lambda: Complex64::new(-0.4, 0.9) };
/// let c = locate(family, start, &CoalescenceParams::default()).unwrap();
/// assert!((c.k - 1.0).abs() < 1e-14 && (c.gamma - 1.0).abs() < 1e-14);
/// ```
pub fn locate<F, E>(
    mut jet: F,
    start: Start,
    params: &CoalescenceParams,
) -> Result<Coalescence, CoalescenceError<E>>
where
    F: FnMut(f64, f64) -> Result<PolyJet, E>,
    E: std::fmt::Display,
{
    if start.lambda.im.is_nan() || start.lambda.im <= 0.0 {
        return Err(CoalescenceError::NotComplex(start.lambda.im));
    }
    let mut u = Vector4::new(start.k, start.gamma, start.lambda.re, start.lambda.im);
    let mut values = jet(u[0], u[1])
        .map_err(CoalescenceError::Family)?
        .at(Complex64::new(u[2], u[3]));
    let mut last_step = f64::INFINITY;
    for iteration in 1..=params.max_iterations {
        let r = residual_vector(&values);
        let d = jacobian(&values)
            .lu()
            .solve(&(-r))
            .filter(|d| d.iter().all(|x| x.is_finite()))
            .ok_or(CoalescenceError::Singular { iteration })?;
        let step = relative_step(&u, &d);
        let (next, next_values) = damped_step(&mut jet, &u, &d, norm(&r), step)?;
        u = next;
        values = next_values;
        let done = step < params.step_tolerance || (step < 1e-9 && step >= last_step);
        if done {
            return finish(u, &values, iteration);
        }
        last_step = step;
    }
    Err(CoalescenceError::NoConvergence {
        iterations: params.max_iterations,
        step: last_step,
    })
}

/// u + t·d for the largest t = 2^−j (j ≤ 30) that the family accepts and that
/// does not increase the residual (any accepted t once the step is tiny).
fn damped_step<F, E>(
    jet: &mut F,
    u: &Vector4<f64>,
    d: &Vector4<f64>,
    r0: f64,
    step: f64,
) -> Result<(Vector4<f64>, JetValues), CoalescenceError<E>>
where
    F: FnMut(f64, f64) -> Result<PolyJet, E>,
    E: std::fmt::Display,
{
    let mut t = 1.0;
    let mut last_err = None;
    for _ in 0..=30 {
        let trial = u + d * t;
        match jet(trial[0], trial[1]) {
            Ok(j) => {
                let v = j.at(Complex64::new(trial[2], trial[3]));
                if step * t < 1e-8 || norm(&residual_vector(&v)) < r0 {
                    return Ok((trial, v));
                }
            }
            Err(e) => last_err = Some(e),
        }
        t *= 0.5;
    }
    match last_err {
        Some(e) => Err(CoalescenceError::Family(e)),
        None => Err(CoalescenceError::NoConvergence {
            iterations: 0,
            step,
        }),
    }
}

fn finish<E: std::fmt::Display>(
    u: Vector4<f64>,
    v: &JetValues,
    iterations: usize,
) -> Result<Coalescence, CoalescenceError<E>> {
    let lambda = Complex64::new(u[2], u[3]);
    if lambda.im.abs() <= 1e-8 * lambda.norm().max(1e-300) {
        return Err(CoalescenceError::RealDoubleRoot {
            k: u[0],
            gamma: u[1],
        });
    }
    Ok(Coalescence {
        k: u[0],
        gamma: u[1],
        lambda,
        residual: norm(&residual_vector(v)),
        iterations,
    })
}

/// A start for [`locate`] at spring constant `k`: the Γ on `gammas` where two
/// distinct roots in the upper half-plane come closest (relative to their
/// size), with λ the midpoint of that pair. `None` if no Γ has two such
/// roots or the family cannot be evaluated anywhere on the grid.
pub fn scan_start<F, E>(mut jet: F, k: f64, gammas: &[f64]) -> Option<Start>
where
    F: FnMut(f64, f64) -> Result<PolyJet, E>,
{
    let mut best: Option<(f64, Start)> = None;
    for &g in gammas {
        let Ok(j) = jet(k, g) else { continue };
        let Some((dist, lambda)) = closest_upper_pair(&j.p) else {
            continue;
        };
        if best.as_ref().is_none_or(|(d, _)| dist < *d) {
            best = Some((
                dist,
                Start {
                    k,
                    gamma: g,
                    lambda,
                },
            ));
        }
    }
    best.map(|(_, s)| s)
}

/// The closest two roots with Im > 0 (a cluster counts as two at distance
/// 0): their relative distance and midpoint.
pub fn closest_upper_pair(p: &[f64]) -> Option<(f64, Complex64)> {
    let roots = Poly::new(p).ok()?.roots().ok()?;
    let upper: Vec<_> = roots.roots.iter().filter(|r| r.im > r.radius).collect();
    let mut best: Option<(f64, Complex64)> = None;
    for (i, a) in upper.iter().enumerate() {
        if a.multiplicity >= 2 {
            return Some((0.0, a.value()));
        }
        for b in &upper[i + 1..] {
            let (za, zb) = (a.value(), b.value());
            let dist = (za - zb).norm() / za.norm().max(zb.norm());
            if best.is_none_or(|(d, _)| dist < d) {
                best = Some((dist, (za + zb) * 0.5));
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (λ² + λ + 1)² + (k − 1) + (Γ − 1)λ: the double root λ₀ = −1/2 + i√3/2
    /// at k = Γ = 1, where ∂P/∂k = 1 and ∂P/∂Γ = λ₀ are independent over the
    /// reals, so the point is a regular solution of P = P′ = 0.
    fn family(k: f64, g: f64) -> Result<PolyJet, String> {
        if k < 0.0 {
            return Err(format!("k = {k} < 0"));
        }
        Ok(PolyJet {
            p: vec![1.0, 2.0, 3.0, 1.0 + g, k],
            dp_ds: vec![0.0, 0.0, 0.0, 0.0, 1.0],
            dp_dt: vec![0.0, 0.0, 0.0, 1.0, 0.0],
        })
    }

    /// A product of two factors, each moved by one parameter, that share a
    /// root: P = AB makes ∂P/∂k and ∂P/∂Γ vanish at the common root, the
    /// Newton system is singular there and convergence only linear. Reported
    /// as an error, not as a point.
    #[test]
    fn a_shared_factor_root_is_not_claimed_as_converged() {
        let product = |k: f64, g: f64| -> Result<PolyJet, String> {
            // (λ² + gλ + 1)(λ² + λ + k)
            Ok(PolyJet {
                p: vec![1.0, 1.0 + g, k + g + 1.0, g * k + 1.0, k],
                dp_ds: vec![0.0, 0.0, 1.0, g, 1.0],
                dp_dt: vec![0.0, 1.0, 1.0, k, 0.0],
            })
        };
        let start = Start {
            k: 1.2,
            gamma: 0.8,
            lambda: Complex64::new(-0.4, 0.9),
        };
        let r = locate(product, start, &CoalescenceParams::default());
        assert!(
            matches!(r, Err(CoalescenceError::NoConvergence { .. })),
            "{r:?}"
        );
    }

    #[test]
    fn finds_the_constructed_coalescence_to_rounding() {
        let start = Start {
            k: 1.2,
            gamma: 0.8,
            lambda: Complex64::new(-0.4, 0.9),
        };
        let c = locate(family, start, &CoalescenceParams::default()).unwrap();
        let l = Complex64::new(-0.5, 3f64.sqrt() / 2.0);
        assert!((c.k - 1.0).abs() < 1e-14, "{c:?}");
        assert!((c.gamma - 1.0).abs() < 1e-14, "{c:?}");
        assert!((c.lambda - l).norm() < 1e-14, "{c:?}");
        assert!(c.residual < 1e-15 && c.iterations < 12, "{c:?}");
    }

    #[test]
    fn scan_finds_a_start_that_converges() {
        let gammas: Vec<f64> = (1..40).map(|i| 0.05 * i as f64).collect();
        let s = scan_start(family, 1.0, &gammas).unwrap();
        assert!((s.gamma - 1.0).abs() < 0.03, "{s:?}");
        let c = locate(family, s, &CoalescenceParams::default()).unwrap();
        assert!((c.gamma - 1.0).abs() < 1e-14);
    }

    #[test]
    fn a_real_start_is_refused() {
        let s = Start {
            k: 1.0,
            gamma: 1.0,
            lambda: Complex64::new(-0.5, 0.0),
        };
        assert!(matches!(
            locate(family, s, &CoalescenceParams::default()),
            Err(CoalescenceError::NotComplex(_))
        ));
    }

    #[test]
    fn a_family_that_refuses_every_step_is_an_error_not_a_result() {
        let refuse = |_: f64, _: f64| -> Result<PolyJet, String> { Err("outside".into()) };
        let s = Start {
            k: 1.0,
            gamma: 1.0,
            lambda: Complex64::new(-0.5, 0.8),
        };
        assert!(matches!(
            locate(refuse, s, &CoalescenceParams::default()),
            Err(CoalescenceError::Family(_))
        ));
    }
}
