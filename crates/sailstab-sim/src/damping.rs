//! Peaks and damping times of a decaying quantity (paper Sec. IV,
//! `sec:stability_analysis`: "reduce to 1/e of their maximum values after
//! the damping time Δt_{1/e}"), from a continuous g(t) = |q(t)| on a grid
//! fine enough to resolve its extrema (a run's dense output, several points
//! per step):
//!
//! - the **peak** (t_p, g_p): the largest value on the grid, refined by
//!   golden-section search on g between the neighbouring grid points;
//! - **last crossing**: Δt = t_c − t_p with t_c the last time g = g_p/e,
//!   located by bisection on g to [`CROSSING_TOLERANCE`] between the last
//!   grid point at or above g_p/e and the next;
//! - **envelope fit**: Δt = −1/s with s the least-squares slope of
//!   ln g through the successive local maxima of g after the peak (each
//!   refined like the peak): the paper's "fitting a curve to the
//!   envelope of the absolute values", with the envelope taken as one
//!   exponential over the whole run after the peak.
//!
//! The flags say when a number is not to be read as a damping time: among
//! them, when the component never rose clear of the run's **noise floor**,
//! the error the integrator was allowed to make on it (its tolerance
//! atol + rtol·|q| at each accepted step, summed over the steps: what a
//! trajectory started at the equilibrium drifts by). A damping time is
//! read only where g_p/e lies above the floor, and the envelope is fitted
//! through the maxima above it; a run with no offset at all has no
//! perturbation to measure, whatever its rounding does.

use serde::{Deserialize, Serialize};

/// Crossings are located to this in t.
pub const CROSSING_TOLERANCE: f64 = 1e-12;

/// The share of the run at its end in which g still above g_p/e means the
/// horizon was too short for the damping time.
pub const HORIZON_TAIL: f64 = 0.2;

/// Why a damping time is not to be read as one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Flag {
    /// The run started at the equilibrium (no offset), or the peak is zero.
    NoPerturbation,
    /// g_p/e, the level the damping time is measured to, is at or below
    /// the run's noise floor: the component never rose clear of the
    /// integrator's own error.
    BelowNoiseFloor,
    /// g exceeds g_p/e somewhere in the last [`HORIZON_TAIL`] of the run.
    HorizonTooShort,
    /// The run ended before its horizon (left the valid region, diverged,
    /// …): what it saw is not the decay.
    RunEndedEarly,
}

impl Flag {
    pub fn name(self) -> &'static str {
        match self {
            Flag::NoPerturbation => "no_perturbation",
            Flag::BelowNoiseFloor => "below_noise_floor",
            Flag::HorizonTooShort => "horizon_too_short",
            Flag::RunEndedEarly => "run_ended_early",
        }
    }
}

/// The peak of g.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    pub t: f64,
    pub value: f64,
}

/// The damping-time estimates of g and the flags that qualify them (None
/// where an estimate does not exist: g never fell below g_p/e, or fewer
/// than two maxima followed the peak, or their fit does not decay).
/// `flag` qualifies `last_crossing` and `envelope_crossing` (both within
/// the run), `envelope_flag` the envelope fit, an extrapolation that can
/// lie past the horizon: `horizon_too_short` when the peak plus the fit's
/// time falls in the last [`HORIZON_TAIL`] of the run or beyond it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DampingTime {
    pub last_crossing: Option<f64>,
    pub envelope_fit: Option<f64>,
    pub envelope_crossing: Option<f64>,
    pub flag: Option<Flag>,
    #[serde(default)]
    pub envelope_flag: Option<Flag>,
}

/// The peak and damping times of g.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Decay {
    pub peak: Peak,
    pub damping_time: DampingTime,
}

/// The noise floor of a quantity that the integrator carried with
/// tolerances `rtol`, `atol` over `steps` accepted steps, at most `scale`
/// in size: steps·(atol + rtol·scale), the sum of the local errors each
/// step was allowed.
pub fn noise_floor(steps: usize, rtol: f64, atol: f64, scale: f64) -> f64 {
    steps as f64 * (atol + rtol * scale.abs())
}

/// Analyses g ≥ 0 on the increasing `grid` (its values there in `values`),
/// for a run over [grid₀, t_horizon] that `completed` or not, whose noise
/// floor in g is `floor` ([`noise_floor`]; None for a run that started at
/// the equilibrium, which has no perturbation to measure).
pub fn analyse(
    g: impl Fn(f64) -> f64,
    grid: &[f64],
    values: &[f64],
    t_horizon: f64,
    completed: bool,
    floor: Option<f64>,
) -> Decay {
    assert_eq!(grid.len(), values.len());
    let last = grid.len() - 1;
    let bracket = |j: usize| (grid[j.saturating_sub(1)], grid[(j + 1).min(last)]);
    let mut j_peak = 0;
    for (j, v) in values.iter().enumerate() {
        if *v > values[j_peak] {
            j_peak = j;
        }
    }
    let peak = {
        let (a, b) = bracket(j_peak);
        let (t, value) = maximise(&g, a, b);
        if value >= values[j_peak] {
            Peak { t, value }
        } else {
            Peak {
                t: grid[j_peak],
                value: values[j_peak],
            }
        }
    };
    let threshold = peak.value / std::f64::consts::E;
    let unread = match floor {
        None => Some(Flag::NoPerturbation),
        Some(_) if peak.value == 0.0 => Some(Flag::NoPerturbation),
        Some(f) if threshold <= f => Some(Flag::BelowNoiseFloor),
        Some(_) => None,
    };
    if let Some(flag) = unread {
        return Decay {
            peak,
            damping_time: DampingTime {
                last_crossing: None,
                envelope_fit: None,
                envelope_crossing: None,
                flag: Some(flag),
                envelope_flag: Some(flag),
            },
        };
    }
    let floor = floor.unwrap_or(0.0);
    // The local maxima after the peak above the noise floor, each refined
    // between its grid neighbours.
    let mut maxima: Vec<(f64, f64)> = Vec::new();
    for j in j_peak + 1..last {
        if values[j] > values[j - 1] && values[j] >= values[j + 1] {
            let (a, b) = bracket(j);
            let (t, v) = maximise(&g, a, b);
            let (t, v) = if v >= values[j] {
                (t, v)
            } else {
                (grid[j], values[j])
            };
            if v > floor && t > maxima.last().map_or(peak.t, |m| m.0) {
                maxima.push((t, v));
            }
        }
    }
    // The last time g is at the threshold: after the last grid value at or
    // above it, or after the last refined maximum at or above it where that
    // maximum lies between grid values below it (an excursion the grid
    // does not see).
    let j_last = (j_peak..=last)
        .rev()
        .find(|&j| values[j] >= threshold)
        .unwrap_or(j_peak);
    let hidden = maxima
        .iter()
        .rev()
        .find(|m| m.1 >= threshold)
        .filter(|m| m.0 > grid[j_last]);
    let bracket_after = match hidden {
        Some(&(t_max, _)) => {
            let k = grid.partition_point(|&t| t <= t_max);
            (k <= last).then(|| (t_max, grid[k]))
        }
        None => (j_last < last).then(|| (grid[j_last].max(peak.t), grid[j_last + 1])),
    };
    let t_crossing = bracket_after.map(|(mut lo, mut hi)| {
        while hi - lo > CROSSING_TOLERANCE {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if g(mid) >= threshold {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    });
    let t0 = grid[0];
    let tail_start = t_horizon - HORIZON_TAIL * (t_horizon - t0);
    let flag = if !completed {
        Some(Flag::RunEndedEarly)
    } else if t_crossing.is_none_or(|t| t > tail_start) {
        Some(Flag::HorizonTooShort)
    } else {
        None
    };
    let envelope_fit = envelope_time(&maxima);
    let envelope_flag = if !completed {
        Some(Flag::RunEndedEarly)
    } else if envelope_fit.is_some_and(|tau| peak.t + tau > tail_start) {
        Some(Flag::HorizonTooShort)
    } else {
        None
    };
    Decay {
        peak,
        damping_time: DampingTime {
            last_crossing: t_crossing.map(|t| t - peak.t),
            envelope_fit,
            envelope_crossing: envelope_crossing(peak, &maxima, threshold),
            flag,
            envelope_flag,
        },
    }
}

/// The time after the peak at which the envelope, the maxima joined by
/// straight lines in ln g, falls to `threshold` for the last time.
fn envelope_crossing(peak: Peak, maxima: &[(f64, f64)], threshold: f64) -> Option<f64> {
    let points: Vec<(f64, f64)> = std::iter::once((peak.t, peak.value))
        .chain(maxima.iter().copied())
        .collect();
    let i = points.iter().rposition(|p| p.1 >= threshold)?;
    let (a, b) = (points[i], *points.get(i + 1)?);
    let s = (threshold.ln() - a.1.ln()) / (b.1.ln() - a.1.ln());
    Some(a.0 + s * (b.0 - a.0) - peak.t)
}

/// −1/slope of the least-squares line through (t, ln v), if there are at
/// least three points and the line falls.
pub fn envelope_time(maxima: &[(f64, f64)]) -> Option<f64> {
    if maxima.len() < 3 {
        return None;
    }
    let n = maxima.len() as f64;
    let (mt, ml) = maxima
        .iter()
        .fold((0.0, 0.0), |(a, b), (t, v)| (a + t / n, b + v.ln() / n));
    let (mut stl, mut stt) = (0.0, 0.0);
    for (t, v) in maxima {
        stl += (t - mt) * (v.ln() - ml);
        stt += (t - mt) * (t - mt);
    }
    let slope = stl / stt;
    (slope < 0.0 && slope.is_finite()).then(|| -1.0 / slope)
}

/// The maximum of g on [a, b] (g unimodal there) by Brent's method:
/// parabolic steps through the three best points, golden-section steps
/// where those fail (R. P. Brent, *Algorithms for Minimization without
/// Derivatives*, 1973, Ch. 5, procedure `localmin`), to a relative
/// tolerance in t of 1e-9: the value to rounding.
fn maximise(g: &impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    const GOLD: f64 = 0.381_966_011_250_105_1; // (3 − √5)/2
    const TOL: f64 = 1e-9;
    let f = |t: f64| -g(t);
    let mut x = a + GOLD * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = f(x);
    let (mut fw, mut fv) = (fx, fx);
    let (mut d, mut e) = (0.0f64, 0.0f64);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        let tol = TOL * x.abs() + 1e-300;
        let t2 = 2.0 * tol;
        if (x - m).abs() <= t2 - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol {
            // A parabola through x, w, v.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let r = e;
            e = d;
            if p.abs() < (0.5 * q * r).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < t2 || b - u < t2 {
                    d = if x < m { tol } else { -tol };
                }
                golden = false;
            }
        }
        if golden {
            e = if x < m { b - x } else { a - x };
            d = GOLD * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else if d > 0.0 {
            x + tol
        } else {
            x - tol
        };
        let fu = f(u);
        if fu <= fx {
            if u < x {
                b = x;
            } else {
                a = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    (x, -fx)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sailstab_testkit::rel_diff;

    fn grid(t_end: f64, n: usize) -> Vec<f64> {
        (0..=n).map(|k| t_end * k as f64 / n as f64).collect()
    }

    /// A last excursion above g_p/e between grid points: g = e^{−t/10}
    /// plus a narrow bump at t = 31.05 whose top exceeds 1/e by 1e-4 while
    /// the grid values beside it (31.0, 31.1) lie far below. The last
    /// crossing is on the bump's falling side, at 31.05 + σ√(2 ln(h/θ))
    /// for the bump's height h over the threshold θ (the base's 0.045
    /// there added and solved for exactly by bisection on g, independent
    /// of the grid), not the base's crossing at t = 10.
    #[test]
    fn an_excursion_between_grid_points_is_not_missed() {
        let threshold = (-1.0f64).exp();
        let (centre, sigma) = (31.05, 0.03);
        let height = threshold * (1.0 + 1e-4);
        let bump = move |t: f64| height * (-(t - centre).powi(2) / (2.0 * sigma * sigma)).exp();
        let g = move |t: f64| (-t / 10.0).exp().max(bump(t));
        let ts = grid(60.0, 600);
        let vs: Vec<f64> = ts.iter().map(|&t| g(t)).collect();
        assert!(vs.iter().skip(101).all(|v| *v < threshold));
        let d = analyse(g, &ts, &vs, 60.0, true, Some(0.0));
        assert_eq!(d.peak.t, 0.0);
        let lc = d.damping_time.last_crossing.unwrap();
        // The crossing of the bump alone, where e^{−t/10} < bump.
        let exact = centre + sigma * (2.0 * (height / threshold).ln()).sqrt();
        assert!((lc - exact).abs() < 1e-9, "{lc} against {exact}");
        // Without the bump: the base's crossing at 10.
        let base = |t: f64| (-t / 10.0).exp();
        let vs: Vec<f64> = ts.iter().map(|&t| base(t)).collect();
        let d = analyse(base, &ts, &vs, 60.0, true, Some(0.0));
        assert!((d.damping_time.last_crossing.unwrap() - 10.0).abs() < 1e-9);
    }

    /// g = e^{−t/τ}|cos ωt| from its peak at t = 0: the maxima after it,
    /// at ωt = nπ − atan(1/(ωτ)), are e^{−t/τ} times one constant, so
    /// their line has the slope −1/τ exactly; the last
    /// crossing of 1/e is the last t with e^{−t/τ}|cos ωt| = 1/e, found here
    /// by a fine independent scan.
    #[test]
    fn a_damped_cosine_gives_its_decay_time() {
        let (tau, omega) = (50.0, 1.3);
        let g = |t: f64| (-t / tau).exp() * (omega * t).cos().abs();
        let ts = grid(400.0, 4000);
        let vs: Vec<f64> = ts.iter().map(|&t| g(t)).collect();
        let d = analyse(g, &ts, &vs, 400.0, true, Some(0.0));
        assert!(d.peak.t.abs() < 1e-8 && rel_diff(d.peak.value, 1.0, 0.0) < 1e-14);
        let fit = d.damping_time.envelope_fit.unwrap();
        assert!(rel_diff(fit, tau, 0.0) < 1e-9, "{fit}");
        // The independent route: scan from the end for the last g ≥ 1/e.
        let fine = grid(400.0, 40_000_000);
        let t_c = *fine.iter().rev().find(|&&t| g(t) >= (-1f64).exp()).unwrap();
        let lc = d.damping_time.last_crossing.unwrap();
        assert!((lc - t_c).abs() < 1e-5, "{lc} against {t_c}");
        assert_eq!(d.damping_time.flag, None);
    }

    #[test]
    fn flags_say_when_a_time_is_not_one() {
        let ts = grid(100.0, 1000);
        // No perturbation.
        let zero = |_t: f64| 0.0;
        let d = analyse(zero, &ts, &vec![0.0; ts.len()], 100.0, true, Some(0.0));
        assert_eq!(d.damping_time.flag, Some(Flag::NoPerturbation));
        // Too slow a decay for the horizon: never below 1/e.
        let slow = |t: f64| (-t / 500.0).exp() * (t).cos().abs();
        let vs: Vec<f64> = ts.iter().map(|&t| slow(t)).collect();
        let d = analyse(slow, &ts, &vs, 100.0, true, Some(0.0));
        assert_eq!(d.damping_time.flag, Some(Flag::HorizonTooShort));
        assert_eq!(d.damping_time.last_crossing, None);
        // Crossing inside the last 20 %.
        let late = |t: f64| (-t / 85.0).exp();
        let vs: Vec<f64> = ts.iter().map(|&t| late(t)).collect();
        let d = analyse(late, &ts, &vs, 100.0, true, Some(0.0));
        assert_eq!(d.damping_time.flag, Some(Flag::HorizonTooShort));
        assert!(rel_diff(d.damping_time.last_crossing.unwrap(), 85.0, 0.0) < 1e-12);
        // A run that ended early.
        let d = analyse(late, &ts, &vs, 100.0, false, Some(0.0));
        assert_eq!(d.damping_time.flag, Some(Flag::RunEndedEarly));
        assert_eq!(d.damping_time.envelope_flag, Some(Flag::RunEndedEarly));
        // A fast first decay and a slow tail: the last crossing (about 5)
        // stands, but the envelope fit over the whole run is dominated by
        // the tail and lies in the run's last 20 %, so it is flagged.
        let two =
            |t: f64| (0.9 * (-t / 5.0).exp() + 0.1 * (-t / 2000.0).exp()) * (3.0 * t).cos().abs();
        let vs: Vec<f64> = ts.iter().map(|&t| two(t)).collect();
        let d = analyse(two, &ts, &vs, 100.0, true, Some(0.0));
        let fit = d.damping_time.envelope_fit.unwrap();
        assert!(fit > 80.0, "{fit}");
        assert!(d.damping_time.last_crossing.unwrap() < 20.0);
        assert_eq!(d.damping_time.flag, None);
        assert_eq!(d.damping_time.envelope_flag, Some(Flag::HorizonTooShort));
        // The damped cosine's fit (τ = 50 in 400) is not flagged.
        let g = |t: f64| (-t / 50.0).exp() * (1.3 * t).cos().abs();
        let ts = grid(400.0, 4000);
        let vs: Vec<f64> = ts.iter().map(|&t| g(t)).collect();
        assert_eq!(
            analyse(g, &ts, &vs, 400.0, true, Some(0.0))
                .damping_time
                .envelope_flag,
            None
        );
    }

    /// A decay that falls into a floor of noise: g = e^{−t/10}|cos 2t| plus
    /// a wobble of size 10⁻⁸. Above a floor of 10⁻⁷ the maxima are the
    /// decay's own, the wobble at most 20 % of the lowest (0.18 in ln g
    /// over the fit's span of 16), so their line has the slope −1/10 to
    /// 1 %; with no floor the fit runs on through the wobble's maxima
    /// and is far from 10. A quantity whose g_p/e lies under the floor
    /// (the wobble alone) is `below_noise_floor`, and a run with no offset
    /// is `no_perturbation` whatever it did.
    #[test]
    fn the_noise_floor_bounds_what_is_read() {
        let g = |t: f64| (-t / 10.0).exp() * (2.0 * t).cos().abs() + 1e-8 * (1.0 + (7.0 * t).sin());
        let ts = grid(400.0, 8000);
        let vs: Vec<f64> = ts.iter().map(|&t| g(t)).collect();
        let with = analyse(g, &ts, &vs, 400.0, true, Some(1e-7)).damping_time;
        let fit = with.envelope_fit.unwrap();
        assert!(rel_diff(fit, 10.0, 0.0) < 1e-2, "{fit}");
        assert_eq!((with.flag, with.envelope_flag), (None, None));
        let without = analyse(g, &ts, &vs, 400.0, true, Some(0.0)).damping_time;
        assert!(without.envelope_fit.unwrap() > 20.0, "{without:?}");
        // The last crossing does not depend on the floor.
        assert_eq!(with.last_crossing, without.last_crossing);
        let wobble = |t: f64| 1e-8 * (1.0 + (7.0 * t).sin());
        let vs: Vec<f64> = ts.iter().map(|&t| wobble(t)).collect();
        let d = analyse(wobble, &ts, &vs, 400.0, true, Some(1e-8)).damping_time;
        assert_eq!(d.flag, Some(Flag::BelowNoiseFloor));
        assert_eq!(d.envelope_flag, Some(Flag::BelowNoiseFloor));
        assert_eq!((d.last_crossing, d.envelope_fit), (None, None));
        let vs: Vec<f64> = ts.iter().map(|&t| g(t)).collect();
        let d = analyse(g, &ts, &vs, 400.0, true, None);
        assert_eq!(d.damping_time.flag, Some(Flag::NoPerturbation));
        assert!(rel_diff(d.peak.value, 1.0 + 1e-8, 0.0) < 1e-12);
    }

    #[test]
    fn the_noise_floor_sums_the_allowed_local_errors() {
        assert_eq!(
            noise_floor(300, 1e-10, 1e-12, -2.0),
            300.0 * (1e-12 + 2e-10)
        );
        assert_eq!(noise_floor(0, 1e-10, 1e-12, 1.0), 0.0);
    }

    #[test]
    fn the_peak_is_refined_between_grid_points() {
        let g = |t: f64| (-(t - 3.3) * (t - 3.3)).exp();
        let ts = grid(10.0, 10);
        let vs: Vec<f64> = ts.iter().map(|&t| g(t)).collect();
        let d = analyse(g, &ts, &vs, 10.0, true, Some(0.0));
        assert!((d.peak.t - 3.3).abs() < 1e-6, "{:?}", d.peak);
    }
}
