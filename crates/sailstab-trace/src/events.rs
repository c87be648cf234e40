//! Events along a tracked sweep of a polynomial family P(λ; t), each found
//! between two sweep points and refined to full precision:
//!
//! - **exceptional point**: two labels turn from a complex-conjugate pair
//!   into two real roots (or back). At the real double root λ_c the real
//!   critical point of P (P′(λ_c) = 0, P″ ≠ 0) has P(λ_c) = 0; on one side
//!   of it P(λ_c(t); t) has the sign between two real roots, on the other
//!   the sign away from them. g(t) = P(λ_c(t); t) therefore changes sign
//!   simply at the EP, and Brent's method on g brackets it to rounding.
//!   The square-root splitting |λ₁ − λ₂| ∝ |t − t_EP|^{1/2} is measured on
//!   both sides (exponent ½ marks a defective double root).
//! - **coalescence**: two distinct complex pairs come within a relative
//!   distance of each other; the minimum of their distance along t is located
//!   by Brent minimisation (a true complex double root needs two parameters:
//!   `locate coalescence`).
//! - **stability change**: the spectral abscissa max Re λ crosses zero;
//!   Brent's method on it brackets the crossing to rounding.

use crate::track::Tracked;
use argmin::core::{CostFunction, Executor};
use argmin::solver::brent::{BrentOpt, BrentRoot};
use num_complex::Complex64;
use sailstab_poly::jet::horner2;
use sailstab_poly::poly::Poly;
use std::cell::{Cell, RefCell};

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Detail {
    /// `to_real`: the pair turns real as t increases. `splitting_exponent`:
    /// measured below and above t_EP (½ for a square-root branch point).
    ExceptionalPoint {
        to_real: bool,
        splitting_exponent: [f64; 2],
    },
    /// Smallest distance |λ_a − λ_b| along t, and the same relative to
    /// max(|λ_a|, |λ_b|) there.
    Coalescence { distance: f64, relative: f64 },
    /// `destabilising`: the abscissa goes up through zero. `marginal`: one
    /// side is marginally stable (roots on the imaginary axis), so the end
    /// was located by bisection on the abscissa's sign with the dead zone
    /// [`AXIS_TOLERANCE`]: exact to rounding where the real parts grow like
    /// a square root (a Krein collision, the simple sail's φ_min), within
    /// about 1e-13 relative where they grow linearly (Γ = 0).
    StabilityChange { destabilising: bool, marginal: bool },
}

/// One refined event.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// The parameter value.
    pub value: f64,
    /// The eigenvalue there (upper half-plane for complex pairs).
    pub lambda: Complex64,
    /// The branches (indices into [`Tracked::branches`]) taking part.
    pub branches: Vec<usize>,
    /// Relative residual: |P(λ)| / Σ|c_j||λ|^j at the event (for an EP also
    /// |P′(λ)| relative, for a stability change |max Re λ| / max |λ|).
    pub residual: f64,
    pub detail: Detail,
}

impl Event {
    /// The kind's name in output: `exceptional_point`, `coalescence`,
    /// `stability_change`.
    pub fn kind(&self) -> &'static str {
        match self.detail {
            Detail::ExceptionalPoint { .. } => "exceptional_point",
            Detail::Coalescence { .. } => "coalescence",
            Detail::StabilityChange { .. } => "stability_change",
        }
    }
}

/// Settings of the event search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventParams {
    /// Report two complex pairs as coalescing when their relative distance
    /// has a local minimum below this.
    pub coalescence_distance: f64,
}

impl Default for EventParams {
    fn default() -> Self {
        EventParams {
            coalescence_distance: 0.05,
        }
    }
}

/// Why an event could not be refined.
#[derive(Debug, thiserror::Error)]
pub enum EventError<E: std::fmt::Display> {
    /// The caller's polynomial could not be evaluated.
    #[error("{0}")]
    Family(E),
    #[error("refining the {what} between {a} and {b} failed: {message}")]
    Refine {
        what: &'static str,
        a: f64,
        b: f64,
        message: String,
    },
}

/// Every event along `tracked`; `poly_at(t)` gives P's descending
/// coefficients at t. Events are sorted by value.
pub fn find_events<F, E>(
    tracked: &Tracked,
    poly_at: F,
    params: &EventParams,
) -> Result<Vec<Event>, EventError<E>>
where
    F: Fn(f64) -> Result<Vec<f64>, E>,
    E: std::fmt::Display,
{
    let mut events = Vec::new();
    let n = tracked.values.len();
    for i in 0..n.saturating_sub(1) {
        for pair in changed_pairs(tracked, i) {
            events.push(exceptional_point(tracked, i, pair, &poly_at)?);
        }
        if i > 0 {
            for pair in near_pairs(tracked, i, params.coalescence_distance) {
                events.push(coalescence(tracked, i, pair, &poly_at)?);
            }
        }
    }
    events.extend(stability_changes(tracked, &poly_at)?);
    events.sort_by(|a, b| a.value.total_cmp(&b.value));
    Ok(events)
}

/// Labels whose realness differs between points i and i+1, paired so that
/// at the complex end the two are conjugates.
fn changed_pairs(t: &Tracked, i: usize) -> Vec<[usize; 2]> {
    let real = |b: usize, j: usize| t.branches[b][j].im == 0.0;
    let mut changed: Vec<usize> = (0..t.branches.len())
        .filter(|&b| real(b, i) != real(b, i + 1))
        .collect();
    let mut pairs = Vec::new();
    while let Some(b) = changed.pop() {
        let complex_end = if real(b, i) { i + 1 } else { i };
        let z = t.branches[b][complex_end];
        let partner = changed
            .iter()
            .enumerate()
            .min_by(|(_, &c), (_, &d)| {
                let dc = (t.branches[c][complex_end] - z.conj()).norm();
                let dd = (t.branches[d][complex_end] - z.conj()).norm();
                dc.total_cmp(&dd)
            })
            .map(|(k, _)| k);
        if let Some(k) = partner {
            let c = changed.remove(k);
            pairs.push([b.min(c), b.max(c)]);
        }
    }
    pairs
}

/// A scalar function of the parameter for argmin.
struct Scalar<'a>(&'a dyn Fn(f64) -> Result<f64, String>);

impl CostFunction for Scalar<'_> {
    type Param = f64;
    type Output = f64;
    fn cost(&self, t: &f64) -> Result<f64, argmin::core::Error> {
        (self.0)(*t).map_err(argmin::core::Error::msg)
    }
}

/// The root of `f` in [a, b] (signs differ at the ends) to rounding.
fn brent_root(f: &dyn Fn(f64) -> Result<f64, String>, a: f64, b: f64) -> Result<f64, String> {
    let res = Executor::new(Scalar(f), BrentRoot::new(a, b, 0.0))
        .configure(|s| s.max_iters(200))
        .run()
        .map_err(|e| e.to_string())?;
    res.state
        .best_param
        .ok_or_else(|| "Brent's method returned no point".to_string())
}

/// The minimiser of `f` in [a, b] (Brent; relative tolerance √ε).
fn brent_min(f: &dyn Fn(f64) -> Result<f64, String>, a: f64, b: f64) -> Result<f64, String> {
    let solver = BrentOpt::new(a, b).set_tolerance(f64::EPSILON.sqrt(), f64::MIN_POSITIVE);
    let res = Executor::new(Scalar(f), solver)
        .configure(|s| s.max_iters(200))
        .run()
        .map_err(|e| e.to_string())?;
    res.state
        .best_param
        .ok_or_else(|| "Brent's method returned no point".to_string())
}

/// Σ|c_j||x|^j, the natural size of P's terms at x.
fn scale(c: &[f64], x: f64) -> f64 {
    c.iter()
        .fold(0.0, |s, a| s * x.abs() + a.abs())
        .max(f64::MIN_POSITIVE)
}

/// The real critical point of P near `x0` by Newton on P′.
fn critical_point(c: &[f64], x0: f64) -> Result<f64, String> {
    let mut x = x0;
    for _ in 0..100 {
        let (_, d, d2) = horner2(c, Complex64::new(x, 0.0));
        let step = d.re / d2.re;
        if !step.is_finite() {
            return Err(format!("P'' vanishes near {x}"));
        }
        x -= step;
        if step.abs() <= 4.0 * f64::EPSILON * x.abs().max(f64::MIN_POSITIVE) {
            return Ok(x);
        }
    }
    Err(format!("Newton for P' = 0 did not converge from {x0}"))
}

/// A critical point of P in [lo, hi], where P′ changes sign (two simple
/// real roots bound one), by bisection on P′ to rounding; their midpoint
/// if P′ does not change sign there.
fn critical_point_between(c: &[f64], lo: f64, hi: f64) -> f64 {
    let d = |x: f64| horner2(c, Complex64::new(x, 0.0)).1.re;
    let (mut lo, mut hi) = (lo, hi);
    let negative_at_lo = d(lo) < 0.0;
    if (d(hi) < 0.0) == negative_at_lo {
        return 0.5 * (lo + hi);
    }
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if m == lo || m == hi {
            break;
        }
        if (d(m) < 0.0) == negative_at_lo {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

/// All roots of P at t, clusters repeated by multiplicity.
fn roots_of(c: &[f64]) -> Result<Vec<Complex64>, String> {
    let r = Poly::new(c)
        .and_then(|p| p.roots())
        .map_err(|e| e.to_string())?;
    Ok(r.roots
        .iter()
        .flat_map(|x| std::iter::repeat_n(x.value(), x.multiplicity))
        .collect())
}

/// Distance between the two roots nearest `z`.
fn split_near(c: &[f64], z: Complex64) -> Result<f64, String> {
    let mut r = roots_of(c)?;
    if r.len() < 2 {
        return Err("fewer than two roots to split".into());
    }
    r.sort_by(|a, b| (a - z).norm().total_cmp(&(b - z).norm()));
    Ok((r[0] - r[1]).norm())
}

fn exceptional_point<F, E>(
    t: &Tracked,
    i: usize,
    [b1, b2]: [usize; 2],
    poly_at: &F,
) -> Result<Event, EventError<E>>
where
    F: Fn(f64) -> Result<Vec<f64>, E>,
    E: std::fmt::Display,
{
    let (a, b) = (t.values[i], t.values[i + 1]);
    let to_real = t.branches[b1][i + 1].im == 0.0;
    let real_end = if to_real { i + 1 } else { i };
    let (r1, r2) = (t.branches[b1][real_end].re, t.branches[b2][real_end].re);
    let fail = |message: String| EventError::Refine {
        what: "exceptional point",
        a,
        b,
        message,
    };
    // The pair's critical point: the one between its two real roots (Newton
    // from their midpoint may run off to another).
    let c_real = poly_at(t.values[real_end]).map_err(EventError::Family)?;
    let x0 = critical_point_between(&c_real, r1.min(r2), r1.max(r2));
    let last = Cell::new(x0);
    let family_err = RefCell::new(None);
    let g = |v: f64| -> Result<f64, String> {
        let c = poly_at(v).map_err(|e| {
            let m = e.to_string();
            *family_err.borrow_mut() = Some(e);
            m
        })?;
        let x = critical_point(&c, last.get())?;
        last.set(x);
        Ok(horner2(&c, Complex64::new(x, 0.0)).0.re / scale(&c, x))
    };
    // Bracket the sign change of g by walking from the step's real end
    // (where x0 is the pair's critical point) towards its complex end, so
    // that the critical point followed by Newton stays the pair's on a
    // coarse sweep; then bisection inside the sub-interval, each Newton
    // started from the critical point at the bracket's real end.
    let (from, to) = if to_real { (b, a) } else { (a, b) };
    let walk = || -> Result<Option<(f64, f64, f64, bool)>, String> {
        const PIECES: usize = 32;
        let mut prev = (from, g(from)?, last.get());
        for k in 1..=PIECES {
            let v = from + (to - from) * k as f64 / PIECES as f64;
            let gv = g(v)?;
            if gv == 0.0 || (gv < 0.0) != (prev.1 < 0.0) {
                return Ok(Some((prev.0, v, prev.2, prev.1 < 0.0)));
            }
            prev = (v, gv, last.get());
        }
        Ok(None)
    };
    let bisect = |mut real: f64, mut complex: f64, mut x_real: f64, negative: bool| {
        for _ in 0..200 {
            let m = 0.5 * (real + complex);
            if m == real || m == complex {
                break;
            }
            last.set(x_real);
            let gm = g(m)?;
            if gm == 0.0 {
                return Ok(m);
            }
            if (gm < 0.0) == negative {
                (real, x_real) = (m, last.get());
            } else {
                complex = m;
            }
        }
        last.set(x_real);
        Ok(0.5 * (real + complex))
    };
    let found = match walk() {
        Ok(Some((u, v, x_at_u, negative))) => bisect(u, v, x_at_u, negative),
        Ok(None) => {
            last.set(x0);
            brent_root(&g, a, b)
        }
        Err(e) => Err(e),
    };
    if let Some(e) = family_err.into_inner() {
        return Err(EventError::Family(e));
    }
    let t_ep = found.map_err(fail)?;
    let c = poly_at(t_ep).map_err(EventError::Family)?;
    let x = critical_point(&c, last.get()).map_err(fail)?;
    let (p, _, _) = horner2(&c, Complex64::new(x, 0.0));
    let exponent = |dir: f64| -> Result<f64, String> {
        let h = |s: f64| t_ep + dir * s * t_ep.abs().max(f64::MIN_POSITIVE);
        let lam = Complex64::new(x, 0.0);
        let near = split_near(&poly_at(h(1e-4)).map_err(|e| e.to_string())?, lam)?;
        let far = split_near(&poly_at(h(1e-6)).map_err(|e| e.to_string())?, lam)?;
        Ok((near / far).ln() / 100f64.ln())
    };
    Ok(Event {
        value: t_ep,
        lambda: Complex64::new(x, 0.0),
        branches: vec![b1, b2],
        residual: p.norm() / scale(&c, x),
        detail: Detail::ExceptionalPoint {
            to_real,
            splitting_exponent: [exponent(-1.0).map_err(fail)?, exponent(1.0).map_err(fail)?],
        },
    })
}

fn abscissa(t: &Tracked, i: usize) -> f64 {
    t.branches
        .iter()
        .map(|b| b[i].re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Spectral abscissae within this fraction of the largest |λ| count as zero:
/// roots on the imaginary axis (the simple sail, Γ = 0) come back from the
/// root finder with real parts of rounding size.
pub const AXIS_TOLERANCE: f64 = 1e-13;

/// Sign of a spectral abscissa `s` among roots of size `size`, with the
/// dead zone of [`AXIS_TOLERANCE`].
fn sign(s: f64, size: f64) -> i8 {
    let dead = AXIS_TOLERANCE * size;
    if s > dead {
        1
    } else if s < -dead {
        -1
    } else {
        0
    }
}

/// The sign of the spectral abscissa at every sweep point.
fn signs(t: &Tracked) -> Vec<i8> {
    (0..t.values.len())
        .map(|i| {
            let size = t.branches.iter().map(|b| b[i].norm()).fold(0.0, f64::max);
            sign(abscissa(t, i), size)
        })
        .collect()
}

/// Stability changes: the abscissa's sign changes from + to − (or back)
/// across at most one zero sample (a crossing, refined by Brent's method on
/// the abscissa), or a run of zeros begins or ends (a marginally stable
/// stretch, its end refined by bisection on the sign).
fn stability_changes<F, E>(t: &Tracked, poly_at: &F) -> Result<Vec<Event>, EventError<E>>
where
    F: Fn(f64) -> Result<Vec<f64>, E>,
    E: std::fmt::Display,
{
    let sg = signs(t);
    let mut out = Vec::new();
    for i in 0..sg.len().saturating_sub(1) {
        let (a, b) = (sg[i], sg[i + 1]);
        if a == b {
            continue;
        }
        let crossing_through_sample = b == 0 && i + 2 < sg.len() && sg[i + 2] == -a && a != 0;
        let after_crossing_sample = a == 0 && i > 0 && sg[i - 1] == -b && b != 0;
        if after_crossing_sample {
            continue; // reported with the interval before
        }
        let (lo, hi) = if crossing_through_sample {
            (i, i + 2)
        } else {
            (i, i + 1)
        };
        out.push(stability_change(t, lo, hi, sg[lo], sg[hi], poly_at)?);
    }
    Ok(out)
}

/// The roots at v and their largest one by real part.
fn top_root<F, E>(poly_at: &F, v: f64) -> Result<(Complex64, f64), String>
where
    F: Fn(f64) -> Result<Vec<f64>, E>,
    E: std::fmt::Display,
{
    let r = roots_of(&poly_at(v).map_err(|e| e.to_string())?)?;
    let size = r.iter().map(|z| z.norm()).fold(0.0, f64::max);
    r.into_iter()
        .max_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)))
        .map(|z| (z, size))
        .ok_or_else(|| "no roots".to_string())
}

fn stability_change<F, E>(
    t: &Tracked,
    lo: usize,
    hi: usize,
    s_lo: i8,
    s_hi: i8,
    poly_at: &F,
) -> Result<Event, EventError<E>>
where
    F: Fn(f64) -> Result<Vec<f64>, E>,
    E: std::fmt::Display,
{
    let (a, b) = (t.values[lo], t.values[hi]);
    let fail = |message: String| EventError::Refine {
        what: "stability change",
        a,
        b,
        message,
    };
    let value = if s_lo != 0 && s_hi != 0 {
        brent_root(&|v| top_root(poly_at, v).map(|z| z.0.re), a, b).map_err(fail)?
    } else {
        // Bisection on the sign: keep `x` on the side of the non-zero sign.
        let nonzero = if s_lo != 0 { s_lo } else { s_hi };
        let (mut x, mut y) = if s_lo != 0 { (a, b) } else { (b, a) };
        for _ in 0..200 {
            let m = 0.5 * (x + y);
            if m == x || m == y {
                break;
            }
            let (z, size) = top_root(poly_at, m).map_err(fail)?;
            if sign(z.re, size) == nonzero {
                x = m;
            } else {
                y = m;
            }
        }
        0.5 * (x + y)
    };
    let (lambda, size) = top_root(poly_at, value).map_err(fail)?;
    let unstable_end = if s_hi > s_lo { hi } else { lo };
    let branch = (0..t.branches.len())
        .max_by(|&x, &y| {
            t.branches[x][unstable_end]
                .re
                .total_cmp(&t.branches[y][unstable_end].re)
        })
        .unwrap_or(0);
    Ok(Event {
        value,
        lambda: Complex64::new(lambda.re, lambda.im.abs()),
        branches: vec![branch],
        residual: lambda.re.abs() / size.max(f64::MIN_POSITIVE),
        detail: Detail::StabilityChange {
            destabilising: s_hi > s_lo,
            marginal: s_lo == 0 || s_hi == 0,
        },
    })
}

fn rel_distance(x: Complex64, y: Complex64) -> f64 {
    (x - y).norm() / x.norm().max(y.norm()).max(f64::MIN_POSITIVE)
}

/// Pairs of upper-half-plane branches (not conjugates of each other) whose
/// relative distance has a local minimum at point i below `threshold`.
fn near_pairs(t: &Tracked, i: usize, threshold: f64) -> Vec<[usize; 2]> {
    let upper = |b: usize| (i - 1..=i + 1).all(|j| t.branches[b][j].im > 0.0);
    let ids: Vec<usize> = (0..t.branches.len()).filter(|&b| upper(b)).collect();
    let mut out = Vec::new();
    for (k, &p) in ids.iter().enumerate() {
        for &q in &ids[k + 1..] {
            let d = |j: usize| rel_distance(t.branches[p][j], t.branches[q][j]);
            let (dl, dm, dr) = (d(i - 1), d(i), d(i + 1));
            if dm < threshold && dm <= dl && dm < dr {
                out.push([p, q]);
            }
        }
    }
    out
}

fn coalescence<F, E>(
    t: &Tracked,
    i: usize,
    [p, q]: [usize; 2],
    poly_at: &F,
) -> Result<Event, EventError<E>>
where
    F: Fn(f64) -> Result<Vec<f64>, E>,
    E: std::fmt::Display,
{
    let (a, b) = (t.values[i - 1], t.values[i + 1]);
    let fail = |message: String| EventError::Refine {
        what: "coalescence",
        a,
        b,
        message,
    };
    // The two upper roots nearest the pair's interpolated midpoint.
    let mid = |v: f64| {
        let s = (v - t.values[i]) / (t.values[i + 1] - t.values[i]);
        let z = |br: usize| t.branches[br][i] + (t.branches[br][i + 1] - t.branches[br][i]) * s;
        (z(p) + z(q)) * 0.5
    };
    let pair_at = |v: f64| -> Result<(Complex64, Complex64), String> {
        let m = mid(v);
        let mut r: Vec<Complex64> = roots_of(&poly_at(v).map_err(|e| e.to_string())?)?
            .into_iter()
            .filter(|z| z.im > 0.0)
            .collect();
        if r.len() < 2 {
            return Err(format!("fewer than two complex roots at {v}"));
        }
        r.sort_by(|x, y| (x - m).norm().total_cmp(&(y - m).norm()));
        Ok((r[0], r[1]))
    };
    let value = brent_min(&|v| pair_at(v).map(|(x, y)| (x - y).norm()), a, b).map_err(fail)?;
    let (x, y) = pair_at(value).map_err(fail)?;
    let lambda = (x + y) * 0.5;
    let c = poly_at(value).map_err(EventError::Family)?;
    let (pv, _, _) = horner2(&c, lambda);
    let size: f64 = c.iter().fold(0.0, |s, a| s * lambda.norm() + a.abs());
    Ok(Event {
        value,
        lambda,
        branches: vec![p, q],
        residual: pv.norm() / size.max(f64::MIN_POSITIVE),
        detail: Detail::Coalescence {
            distance: (x - y).norm(),
            relative: rel_distance(x, y),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::{track, TrackParams};

    /// The events of the family `poly` tracked over `values`.
    fn events(values: &[f64], poly: impl Fn(f64) -> Vec<f64> + Copy) -> Vec<Event> {
        let tr = sweep(values, poly);
        find_events(&tr, |t| Ok::<_, String>(poly(t)), &EventParams::default()).unwrap()
    }

    /// Only the events of `kind`.
    fn of_kind<'a>(ev: &'a [Event], kind: &str) -> Vec<&'a Event> {
        ev.iter().filter(|e| e.kind() == kind).collect()
    }

    fn sweep(values: &[f64], poly: impl Fn(f64) -> Vec<f64>) -> Tracked {
        track(
            values,
            |v, _| roots_of(&poly(v)).map_err(|e| e.to_string()),
            &TrackParams::default(),
        )
        .unwrap()
    }

    /// λ² + tλ + 1: a complex pair for t < 2, real for t > 2; the EP at
    /// t = 2, λ = −1, with square-root splitting.
    #[test]
    fn damped_oscillator_ep_at_critical_damping() {
        let poly = |t: f64| vec![1.0, t, 1.0];
        let values: Vec<f64> = (0..=30).map(|i| 0.1 * i as f64 + 0.05).collect();
        let ev = events(&values, poly);
        assert_eq!(ev.len(), 1, "{ev:?}");
        let e = &ev[0];
        assert_eq!(e.kind(), "exceptional_point");
        assert!((e.value - 2.0).abs() < 4e-16 * 2.0, "{e:?}");
        assert!((e.lambda.re + 1.0).abs() < 1e-15, "{e:?}");
        let Detail::ExceptionalPoint {
            to_real,
            splitting_exponent,
        } = e.detail
        else {
            panic!("{e:?}")
        };
        assert!(to_real);
        for x in splitting_exponent {
            assert!((x - 0.5).abs() < 1e-3, "{splitting_exponent:?}");
        }
    }

    /// (λ² − tλ + 1)(λ + 3): the pair crosses into Re λ > 0 at t = 0.
    #[test]
    fn stability_change_of_a_pair_at_zero_damping() {
        let poly = |t: f64| vec![1.0, 3.0 - t, 1.0 - 3.0 * t, 3.0];
        let values: Vec<f64> = (0..=20).map(|i| -1.0 + 0.1 * i as f64 + 0.03).collect();
        let ev = events(&values, poly);
        let s = of_kind(&ev, "stability_change");
        assert_eq!(s.len(), 1, "{ev:?}");
        assert!(s[0].value.abs() < 1e-15, "{:?}", s[0]);
        assert!((s[0].lambda.im - 1.0).abs() < 1e-14, "{:?}", s[0]);
        assert_eq!(
            s[0].detail,
            Detail::StabilityChange {
                destabilising: true,
                marginal: false
            }
        );
    }

    /// λ² − t: unstable (a positive real root) for t > 0, marginally stable
    /// (±i√−t) for t < 0; the boundary t = 0 by bisection on the sign.
    #[test]
    fn marginal_stretch_ends_where_the_real_pair_appears() {
        let poly = |t: f64| vec![1.0, 0.0, -t];
        let values: Vec<f64> = (0..=10).map(|i| -1.0 + 0.2 * i as f64 + 0.01).collect();
        let ev = events(&values, poly);
        let s = of_kind(&ev, "stability_change");
        assert_eq!(s.len(), 1, "{ev:?}");
        assert!(s[0].value.abs() < 1e-13, "{:?}", s[0]);
    }

    /// A sweep point exactly on the crossing is one event, not two.
    #[test]
    fn a_sample_on_the_boundary_is_one_crossing() {
        let poly = |t: f64| vec![1.0, 2.0, -t]; // roots −1 ± √(1 + t): one crosses 0 at t = 0
        let values = [-1.0 + 1e-3, -0.5, 0.0, 0.5, 1.0];
        let ev = events(&values, poly);
        let s = of_kind(&ev, "stability_change");
        assert_eq!(s.len(), 1, "{ev:?}");
        assert!(s[0].value.abs() < 1e-15, "{:?}", s[0]);
    }

    /// Two pairs passing near each other: roots z₁ = −0.5 + it and
    /// z₂ = −0.49 + i (and conjugates), closest at t = 1, distance 0.01.
    #[test]
    fn coalescence_is_the_distance_minimum() {
        let poly = |t: f64| {
            let (z1, z2) = (Complex64::new(-0.5, t), Complex64::new(-0.49, 1.0));
            let q = |z: Complex64| [1.0, -2.0 * z.re, z.norm_sqr()];
            let (a, b) = (q(z1), q(z2));
            vec![
                1.0,
                a[1] + b[1],
                a[2] + a[1] * b[1] + b[2],
                a[1] * b[2] + a[2] * b[1],
                a[2] * b[2],
            ]
        };
        let values: Vec<f64> = (0..=20).map(|i| 0.5 + 0.05 * i as f64 + 0.013).collect();
        let ev = events(&values, poly);
        assert_eq!(ev.len(), 1, "{ev:?}");
        assert_eq!(ev[0].kind(), "coalescence");
        assert!((ev[0].value - 1.0).abs() < 1e-7, "{:?}", ev[0]);
        let Detail::Coalescence { distance, relative } = ev[0].detail else {
            panic!()
        };
        assert!((distance - 0.01).abs() < 1e-12, "{distance}");
        let expect = 0.01 / Complex64::new(-0.5, 1.0).norm(); // max(|z₁|, |z₂|) = |z₁|
        assert!((relative - expect).abs() < 1e-9, "{relative} vs {expect}");
    }
}
