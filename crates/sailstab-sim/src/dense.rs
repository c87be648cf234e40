//! A run's continuous solution: every accepted step's degree-7 interpolant
//! ([`DenseStep`], Hairer's `CONTD8`) kept, so that the solution can be
//! evaluated anywhere in the run after it ended (peaks and crossings are
//! located on it, not on samples).

use crate::dop853::DenseStep;

/// The interpolants of a run's accepted steps, for `dim` components (the
/// state's N, then the quadratures' Q).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DenseSolution {
    dim: usize,
    /// Each step's start, its end (the valid part's) and its length h.
    t_old: Vec<f64>,
    t_new: Vec<f64>,
    h: Vec<f64>,
    /// Per step and component: y_old, r₁…r₇.
    coef: Vec<[f64; 8]>,
}

impl DenseSolution {
    /// An empty solution of `dim` components.
    pub fn new(dim: usize) -> DenseSolution {
        DenseSolution {
            dim,
            ..DenseSolution::default()
        }
    }

    /// Empties the solution for a run of `dim` components, keeping its
    /// memory for reuse.
    pub fn reset(&mut self, dim: usize) {
        self.dim = dim;
        self.t_old.clear();
        self.t_new.clear();
        self.h.clear();
        self.coef.clear();
    }

    /// Appends an accepted step (its state's N components, then its Q
    /// quadratures).
    pub fn push<const N: usize, const Q: usize>(&mut self, step: &DenseStep<N, Q>) {
        debug_assert_eq!(N + Q, self.dim);
        self.t_old.push(step.t_old);
        self.t_new.push(step.t_new);
        self.h.push(step.h());
        let (r, rq) = step.coefficients();
        let column = |start: f64, r: &dyn Fn(usize) -> f64| {
            let mut c = [start, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            for (k, ck) in c[1..].iter_mut().enumerate() {
                *ck = r(k);
            }
            c
        };
        for (i, &y) in step.y_old.iter().enumerate() {
            self.coef.push(column(y, &|k| r[k][i]));
        }
        for (i, &w) in step.w_old.iter().enumerate() {
            self.coef.push(column(w, &|k| rq[k][i]));
        }
    }

    /// The number of components.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The number of steps.
    pub fn steps(&self) -> usize {
        self.h.len()
    }

    /// Step `s`'s interval [t_old, t_new].
    pub fn step_interval(&self, s: usize) -> (f64, f64) {
        (self.t_old[s], self.t_new[s])
    }

    /// The interval the solution covers (None without steps).
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((*self.t_old.first()?, *self.t_new.last()?))
    }

    /// The step whose interval holds `t` (clamped to the first or last).
    pub fn step_of(&self, t: f64) -> usize {
        let s = self.t_new.partition_point(|&end| end < t);
        s.min(self.steps().saturating_sub(1))
    }

    /// The step that holds `t`, trying `hint` and its neighbours first (a
    /// search that moves little between calls, as a refinement does).
    pub fn step_near(&self, t: f64, hint: usize) -> usize {
        let n = self.steps();
        for s in [hint, hint + 1, hint.wrapping_sub(1)] {
            if s < n && self.t_old[s] <= t && t <= self.t_new[s] {
                return s;
            }
        }
        self.step_of(t)
    }

    /// Component `i` at `t` in step `s`'s interval.
    pub fn eval_in(&self, s: usize, i: usize, t: f64) -> f64 {
        let h = self.h[s];
        let x = if h == 0.0 {
            1.0
        } else {
            (t - self.t_old[s]) / h
        };
        contd8(&self.coef[s * self.dim + i], x)
    }

    /// Every component at `t` in step `s`'s interval, into `out`.
    pub fn eval_all_in(&self, s: usize, t: f64, out: &mut [f64]) {
        let h = self.h[s];
        let x = if h == 0.0 {
            1.0
        } else {
            (t - self.t_old[s]) / h
        };
        let row = &self.coef[s * self.dim..(s + 1) * self.dim];
        for (o, c) in out.iter_mut().zip(row) {
            *o = contd8(c, x);
        }
    }

    /// Every component at `t` (in the step that holds it), into `out`.
    pub fn eval_all(&self, t: f64, out: &mut [f64]) {
        self.eval_all_in(self.step_of(t), t, out)
    }
}

/// Hairer's `CONTD8` for one component: y_old + θ(r₁ + (1−θ)(r₂ + θ(r₃ +
/// (1−θ)(r₄ + θ(r₅ + (1−θ)(r₆ + θ r₇)))))).
#[inline]
fn contd8(c: &[f64; 8], x: f64) -> f64 {
    let x1 = 1.0 - x;
    let p = c[6] + x * c[7];
    let p = c[5] + x1 * p;
    let p = c[4] + x * p;
    let p = c[3] + x1 * p;
    let p = c[2] + x * p;
    let p = c[1] + x1 * p;
    c[0] + x * p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dop853::{integrate, Dop853Params};

    /// The kept interpolants reproduce each step's own, anywhere in the run:
    /// y′ = (y₁, −y₀) from (1, 0) is (cos t, −sin t).
    #[test]
    fn the_kept_solution_evaluates_as_the_steps_did() {
        let f = |_t: f64, y: &[f64; 2]| [y[1], -y[0]];
        let mut sol = DenseSolution::new(2);
        integrate(&f, 0.0, [1.0, 0.0], 20.0, &Dop853Params::default(), |s| {
            sol.push(s)
        });
        assert!(sol.steps() > 10);
        assert_eq!(sol.span(), Some((0.0, 20.0)));
        let mut out = [0.0; 2];
        for k in 0..=2000 {
            let t = 20.0 * k as f64 / 2000.0;
            sol.eval_all(t, &mut out);
            assert!((out[0] - t.cos()).abs() < 1e-9, "t = {t}: {out:?}");
            assert!((out[1] + t.sin()).abs() < 1e-9, "t = {t}: {out:?}");
        }
    }
}
