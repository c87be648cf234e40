//! The local search of `optimize`: Nelder–Mead's simplex method (Nelder and
//! Mead 1965, in the form of Lagarias, Reeds, Wright and Wright 1998) in the
//! unit box [0, 1]^d, each trial point projected onto the box, restarted
//! from its best point until a restart no longer improves it.
//!
//! The method compares values only, so it needs no gradient and does not
//! assume one: the spectral abscissa it minimises is not differentiable
//! where two modes tie in real part or where an eigenvalue is defective
//! (Burke, Lewis and Overton), which is where the interesting optima lie.
//! A simplex can collapse onto a ridge short of a minimum of such a
//! function; a fresh simplex about the best point (Kelley 1999's remedy)
//! takes it on, and the search ends when a restart brings no improvement.
//! In more than two dimensions the coefficients follow the dimension (Gao
//! and Han 2012).

use serde::{Deserialize, Serialize};

/// How a local search ended (the document's `termination`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// Every vertex within the tolerance of the best, and a restart there
    /// brought no improvement.
    Converged,
    /// The budget of evaluations was spent first.
    MaxEvaluations,
    /// The caller asked the search to stop (a document never holds it: a
    /// stopped search is an interrupted command).
    Cancelled,
}

impl Termination {
    pub fn words(self) -> &'static str {
        match self {
            Termination::Converged => "converged",
            Termination::MaxEvaluations => "evaluation budget spent",
            Termination::Cancelled => "stopped",
        }
    }
}

/// The settings of one local search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// The first simplex's edge, in the unit box.
    pub step: f64,
    /// The edge of each restart's simplex.
    pub restart_step: f64,
    /// Restarts at most, after the first convergence.
    pub restarts: usize,
    /// Evaluations at most.
    pub max_evaluations: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            step: 0.05,
            restart_step: 0.01,
            restarts: 8,
            max_evaluations: 4000,
        }
    }
}

/// The best point a search found.
#[derive(Debug, Clone, PartialEq)]
pub struct Minimum {
    pub x: Vec<f64>,
    pub value: f64,
    pub evaluations: usize,
    pub restarts: usize,
    pub ended: Termination,
}

/// The reflection, expansion, contraction and shrink coefficients in `d`
/// dimensions: the classic (1, 2, ½, ½) up to two dimensions, Gao and
/// Han's (1, 1 + 2/d, ¾ − 1/(2d), 1 − 1/d) above.
fn coefficients(d: usize) -> (f64, f64, f64, f64) {
    if d <= 2 {
        (1.0, 2.0, 0.5, 0.5)
    } else {
        let n = d as f64;
        (1.0, 1.0 + 2.0 / n, 0.75 - 0.5 / n, 1.0 - 1.0 / n)
    }
}

fn project(x: &mut [f64]) {
    for v in x {
        *v = v.clamp(0.0, 1.0);
    }
}

/// `x0 + t (x − x0)`, projected.
fn toward(x0: &[f64], x: &[f64], t: f64) -> Vec<f64> {
    let mut y: Vec<f64> = x0.iter().zip(x).map(|(a, b)| a + t * (b - a)).collect();
    project(&mut y);
    y
}

/// A simplex about `x` with edges `step` along the axes, each turned
/// inwards where it would leave the box.
fn simplex(x: &[f64], step: f64) -> Vec<Vec<f64>> {
    let mut s = vec![x.to_vec()];
    for i in 0..x.len() {
        let mut v = x.to_vec();
        v[i] = if x[i] + step <= 1.0 {
            x[i] + step
        } else {
            x[i] - step
        };
        project(&mut v);
        s.push(v);
    }
    s
}

/// Minimises `f` over [0, 1]^d from `x0`. `close(best, other)` says whether
/// a vertex is within the tolerance of the best one; `stop()` whether to
/// end now. A point where `f` cannot be evaluated is given +∞ by the
/// caller and is never the best.
pub fn minimize(
    f: &mut dyn FnMut(&[f64]) -> f64,
    x0: &[f64],
    close: &dyn Fn(&[f64], &[f64]) -> bool,
    stop: &dyn Fn() -> bool,
    s: &Settings,
) -> Minimum {
    let d = x0.len();
    let (alpha, beta, gamma, delta) = coefficients(d);
    let mut evaluations = 0;
    let mut eval = |x: &[f64], n: &mut usize| {
        *n += 1;
        let v = f(x);
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    };
    let mut start = x0.to_vec();
    project(&mut start);
    let mut pts = simplex(&start, s.step);
    // Nothing is evaluated once stopped (the loop then ends at once).
    let mut vals: Vec<f64> = pts
        .iter()
        .map(|p| {
            if stop() {
                f64::INFINITY
            } else {
                eval(p, &mut evaluations)
            }
        })
        .collect();
    let (mut restarts, mut before) = (0, f64::INFINITY);
    let ended = loop {
        let mut order: Vec<usize> = (0..=d).collect();
        order.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
        pts = order.iter().map(|&i| pts[i].clone()).collect();
        vals = order.iter().map(|&i| vals[i]).collect();
        if stop() {
            break Termination::Cancelled;
        }
        if pts[1..].iter().all(|p| close(&pts[0], p)) {
            // Converged: restart about the best point unless the last
            // restart brought nothing.
            if vals[0] >= before || restarts == s.restarts {
                break Termination::Converged;
            }
            before = vals[0];
            restarts += 1;
            let best = pts[0].clone();
            pts = simplex(&best, s.restart_step);
            vals = std::iter::once(vals[0])
                .chain(pts[1..].iter().map(|p| eval(p, &mut evaluations)))
                .collect();
            continue;
        }
        if evaluations >= s.max_evaluations {
            break Termination::MaxEvaluations;
        }
        let worst = pts[d].clone();
        let centroid: Vec<f64> = (0..d)
            .map(|j| pts[..d].iter().map(|p| p[j]).sum::<f64>() / d as f64)
            .collect();
        let xr = toward(&centroid, &worst, -alpha);
        let fr = eval(&xr, &mut evaluations);
        if fr < vals[0] {
            let xe = toward(&centroid, &worst, -alpha * beta);
            let fe = eval(&xe, &mut evaluations);
            (pts[d], vals[d]) = if fe < fr { (xe, fe) } else { (xr, fr) };
            continue;
        }
        if fr < vals[d - 1] {
            (pts[d], vals[d]) = (xr, fr);
            continue;
        }
        // Contract: outside the simplex if the reflection improved on the
        // worst point, inside otherwise; shrink towards the best point if
        // the contraction fails too.
        let (xc, bound) = if fr < vals[d] {
            (toward(&centroid, &xr, gamma), fr)
        } else {
            (toward(&centroid, &worst, gamma), vals[d])
        };
        let fc = eval(&xc, &mut evaluations);
        if fc < bound || (fc <= bound && fr < vals[d]) {
            (pts[d], vals[d]) = (xc, fc);
            continue;
        }
        for i in 1..=d {
            pts[i] = toward(&pts[0].clone(), &pts[i], delta);
            vals[i] = eval(&pts[i], &mut evaluations);
        }
    };
    Minimum {
        x: pts[0].clone(),
        value: vals[0],
        evaluations,
        restarts,
        ended,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn near(a: &[f64], b: &[f64]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-12)
    }

    fn run(f: &mut dyn FnMut(&[f64]) -> f64, x0: &[f64]) -> Minimum {
        minimize(f, x0, &near, &|| false, &Settings::default())
    }

    #[test]
    fn a_smooth_bowl() {
        let m = run(
            &mut |x| (x[0] - 0.3).powi(2) + 10.0 * (x[1] - 0.7).powi(2),
            &[0.9, 0.1],
        );
        assert_eq!(m.ended, Termination::Converged);
        assert!(
            (m.x[0] - 0.3).abs() < 1e-6 && (m.x[1] - 0.7).abs() < 1e-6,
            "{m:?}"
        );
    }

    #[test]
    fn a_kink_where_two_smooth_functions_tie() {
        // max(f1, f2) = |x − y| + (x + y − 0.6)², zero at (0.3, 0.3) on the
        // curve f1 = f2, where neither f1's gradient nor f2's vanishes:
        // found to the tolerance, not stalled on the ridge.
        let f = |x: &[f64]| {
            let f1 = x[0] - x[1] + (x[0] + x[1] - 0.6).powi(2);
            let f2 = x[1] - x[0] + (x[0] + x[1] - 0.6).powi(2);
            f1.max(f2)
        };
        let m = run(&mut |x| f(x), &[0.9, 0.05]);
        assert!(
            (m.x[0] - 0.3).abs() < 1e-9 && (m.x[1] - 0.3).abs() < 1e-9,
            "{m:?}"
        );
        assert!(m.value < 1e-9);
    }

    #[test]
    fn bounds_hold_and_a_corner_is_found() {
        let m = run(&mut |x| -x[0] - 2.0 * x[1], &[0.5, 0.5]);
        assert!(m.x.iter().all(|&v| (0.0..=1.0).contains(&v)));
        assert!(near(&m.x, &[1.0, 1.0]), "{m:?}");
    }

    #[test]
    fn a_cusp_of_a_square_root() {
        // |x − a|^½, non-Lipschitz at its minimum as the real part is near
        // an exceptional point.
        let m = run(&mut |x| (x[0] - 0.4142).abs().sqrt(), &[0.9]);
        assert!((m.x[0] - 0.4142).abs() < 1e-12, "{m:?}");
    }

    #[test]
    fn a_budget_and_a_stop_end_the_search() {
        let s = Settings {
            max_evaluations: 10,
            ..Settings::default()
        };
        let mut f = |x: &[f64]| (x[0] - 0.5).powi(2);
        let m = minimize(&mut f, &[0.1], &|_, _| false, &|| false, &s);
        assert_eq!(m.ended, Termination::MaxEvaluations);
        let m = minimize(&mut f, &[0.1], &near, &|| true, &s);
        assert_eq!(m.ended, Termination::Cancelled);
    }

    #[test]
    fn unevaluable_points_are_never_the_best() {
        let m = run(&mut |x| if x[0] > 0.6 { f64::NAN } else { -x[0] }, &[0.2]);
        assert!((m.x[0] - 0.6).abs() < 1e-11, "{m:?}");
        assert!(m.value.is_finite());
    }
}
