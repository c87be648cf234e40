//! A run's range in each of many equal time bins: the least and the
//! greatest value a quantity of the dense solution takes in each bin, for
//! figures drawn at the image's resolution (a pixel column gathers the bins
//! it covers) rather than from samples that alias.
//!
//! In each bin, each step's interpolant (degree 7, [`DenseSolution`]) is
//! sampled at the bin's and the step's ends and at [`PER_PIECE`] interior
//! points of each piece; a sample that is a discrete maximum or minimum of
//! its piece (an end of it included) is refined by golden-section search
//! between its neighbours ([`band`], the reference). [`bands`] samples
//! the same points for many quantities at once and refines only the
//! extrema of the whole run's sequence of samples (the figures' route).
//! The steps are chosen by the error control, so a step's interpolant
//! follows the solution's own time scale (several steps a period): an
//! extremum hidden between samples a sixteenth of a step apart would need
//! a wiggle the error control would have resolved.

use crate::dense::DenseSolution;

/// Interior samples per piece (the overlap of one step with one bin).
pub const PER_PIECE: usize = 15;

/// The least and greatest value of a quantity in each of `lo.len()` equal
/// bins of [t0, t1].
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    pub t0: f64,
    pub t1: f64,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
}

/// The [`Band`] of `f` (a function of every component at a time, as
/// [`DenseSolution::eval_all_in`] gives them) over [t0, t1] in `bins`
/// bins; None without steps, for an empty interval or no bins.
pub fn band(
    sol: &DenseSolution,
    (t0, t1): (f64, f64),
    bins: usize,
    f: impl Fn(&[f64]) -> f64,
) -> Option<Band> {
    if sol.steps() == 0 || bins == 0 || t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let mut z = vec![0.0; sol.dim()];
    let mut at = |s: usize, t: f64| {
        sol.eval_all_in(s, t, &mut z);
        f(&z)
    };
    let width = (t1 - t0) / bins as f64;
    let (mut lo, mut hi) = (vec![f64::INFINITY; bins], vec![f64::NEG_INFINITY; bins]);
    let mut s = sol.step_of(t0);
    let mut values = [0.0; PER_PIECE + 2];
    let mut times = [0.0; PER_PIECE + 2];
    for b in 0..bins {
        let a = t0 + width * b as f64;
        let e = if b + 1 == bins { t1 } else { a + width };
        // Every step that overlaps [a, e], piece by piece.
        while s > 0 && sol.step_interval(s).0 > a {
            s -= 1;
        }
        loop {
            let (sa, sb) = sol.step_interval(s);
            let (pa, pb) = (a.max(sa), e.min(sb));
            if pa <= pb {
                let n = PER_PIECE + 1;
                for (k, (t, v)) in times.iter_mut().zip(values.iter_mut()).enumerate() {
                    *t = pa + (pb - pa) * k as f64 / n as f64;
                    *v = at(s, *t);
                    lo[b] = lo[b].min(*v);
                    hi[b] = hi[b].max(*v);
                }
                // A discrete extremum (an end's too: the true one may lie
                // between it and its one neighbour) refined between its
                // neighbours.
                for k in 0..=n {
                    let v = values[k];
                    let l = if k > 0 { values[k - 1] } else { v };
                    let r = if k < n { values[k + 1] } else { v };
                    let (ta, tb) = (times[k.saturating_sub(1)], times[(k + 1).min(n)]);
                    if v >= l && v >= r && (v > l || v > r) {
                        let m = golden(|t| -at(s, t), ta, tb);
                        hi[b] = hi[b].max(-m);
                    }
                    if v <= l && v <= r && (v < l || v < r) {
                        let m = golden(|t| at(s, t), ta, tb);
                        lo[b] = lo[b].min(m);
                    }
                }
            }
            if sb >= e || s + 1 == sol.steps() {
                break;
            }
            s += 1;
        }
    }
    Some(Band { t0, t1, lo, hi })
}

/// [`band`] for many quantities at once, faster: each piece is sampled as
/// [`band`] samples it, every component evaluated once per sample for all
/// of `fs`, and only the discrete extrema of the whole run's sequence of
/// samples are refined (a run's ends included), each into the bin where
/// its refined time falls. A piece's end that is an extremum of its piece
/// only (the function runs on into the next bin) needs no search: the
/// neighbouring bin's samples continue the sequence. Tests hold it to
/// [`band`].
pub fn bands<F: Fn(&[f64]) -> f64>(
    sol: &DenseSolution,
    (t0, t1): (f64, f64),
    bins: usize,
    fs: &[F],
) -> Option<Vec<Band>> {
    if sol.steps() == 0
        || bins == 0
        || fs.is_empty()
        || t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater)
    {
        return None;
    }
    let q = fs.len();
    let width = (t1 - t0) / bins as f64;
    let bin_of = |t: f64| (((t - t0) / width).floor().max(0.0) as usize).min(bins - 1);
    let mut z = vec![0.0; sol.dim()];
    let (mut lo, mut hi) = (
        vec![f64::INFINITY; bins * q],
        vec![f64::NEG_INFINITY; bins * q],
    );
    // The run's samples in time order: times, their steps, and q values
    // each.
    let mut times: Vec<f64> = Vec::new();
    let mut steps: Vec<usize> = Vec::new();
    let mut values: Vec<f64> = Vec::new();
    let mut s = sol.step_of(t0);
    // Each bin starts where the one before ended, so that a sample at a
    // bin's edge is one sample of the sequence (two a rounding apart would
    // leave an extremum between them unbracketed).
    let mut a = t0;
    for b in 0..bins {
        let e = if b + 1 == bins {
            t1
        } else {
            t0 + width * (b + 1) as f64
        };
        while s > 0 && sol.step_interval(s).0 > a {
            s -= 1;
        }
        loop {
            let (sa, sb) = sol.step_interval(s);
            let (pa, pb) = (a.max(sa), e.min(sb));
            if pa <= pb {
                let n = PER_PIECE + 1;
                for k in 0..=n {
                    let t = pa + (pb - pa) * k as f64 / n as f64;
                    sol.eval_all_in(s, t, &mut z);
                    let shared = times.last() == Some(&t);
                    for (i, f) in fs.iter().enumerate() {
                        let v = f(&z);
                        lo[b * q + i] = lo[b * q + i].min(v);
                        hi[b * q + i] = hi[b * q + i].max(v);
                        if !shared {
                            values.push(v);
                        }
                    }
                    if !shared {
                        times.push(t);
                        steps.push(s);
                    }
                }
            }
            if sb >= e || s + 1 == sol.steps() {
                break;
            }
            s += 1;
        }
        a = e;
    }
    let m = times.len();
    for (i, f) in fs.iter().enumerate() {
        let v = |j: usize| values[j * q + i];
        for j in 0..m {
            let (l, r) = (
                if j > 0 { v(j - 1) } else { v(j) },
                if j + 1 < m { v(j + 1) } else { v(j) },
            );
            let c = v(j);
            let is_max = c >= l && c >= r && (c > l || c > r);
            let is_min = c <= l && c <= r && (c < l || c < r);
            if !(is_max || is_min) {
                continue;
            }
            let (ta, tb) = (times[j.saturating_sub(1)], times[(j + 1).min(m - 1)]);
            let mut hint = steps[j];
            let sign = if is_max { -1.0 } else { 1.0 };
            let (t, g) = golden_at(
                |t| {
                    hint = sol.step_near(t, hint);
                    sol.eval_all_in(hint, t, &mut z);
                    sign * f(&z)
                },
                ta,
                tb,
            );
            let b = bin_of(t);
            if is_max {
                hi[b * q + i] = hi[b * q + i].max(-g);
            } else {
                lo[b * q + i] = lo[b * q + i].min(g);
            }
        }
    }
    Some(
        (0..q)
            .map(|i| Band {
                t0,
                t1,
                lo: (0..bins).map(|b| lo[b * q + i]).collect(),
                hi: (0..bins).map(|b| hi[b * q + i]).collect(),
            })
            .collect(),
    )
}

/// [`golden`] with the point where it found its least value.
fn golden_at(mut g: impl FnMut(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    const R: f64 = 0.618_033_988_749_894_9;
    let (mut c, mut d) = (b - R * (b - a), a + R * (b - a));
    let (mut gc, mut gd) = (g(c), g(d));
    let mut best = if gc < gd { (c, gc) } else { (d, gd) };
    for _ in 0..48 {
        if gc < gd {
            b = d;
            d = c;
            gd = gc;
            c = b - R * (b - a);
            gc = g(c);
            if gc < best.1 {
                best = (c, gc);
            }
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + R * (b - a);
            gd = g(d);
            if gd < best.1 {
                best = (d, gd);
            }
        }
    }
    best
}

/// The least value of `g` found by golden-section search on [a, b]
/// (48 iterations: the bracket shrinks to 1e-10 of its length).
fn golden(mut g: impl FnMut(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    const R: f64 = 0.618_033_988_749_894_9;
    let (mut c, mut d) = (b - R * (b - a), a + R * (b - a));
    let (mut gc, mut gd) = (g(c), g(d));
    let mut best = gc.min(gd);
    for _ in 0..48 {
        if gc < gd {
            b = d;
            d = c;
            gd = gc;
            c = b - R * (b - a);
            gc = g(c);
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + R * (b - a);
            gd = g(d);
        }
        best = best.min(gc).min(gd);
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dop853::{integrate, Dop853Params};

    /// y′ = (y₁, −ω²y₀) from (1, 0): y₀ = cos ωt, whose range in a bin is
    /// known in closed form; the bins are wide (many periods) and narrow
    /// (a fraction of a step), and the extrema fall between samples.
    #[test]
    fn the_band_is_the_exact_range_of_the_solution_in_each_bin() {
        let w = 7.3_f64;
        let f = move |_t: f64, y: &[f64; 2]| [y[1], -w * w * y[0]];
        let mut sol = DenseSolution::new(2);
        let p = Dop853Params {
            rtol: 1e-12,
            atol: 1e-12,
            ..Dop853Params::default()
        };
        integrate(&f, 0.0, [1.0, 0.0], 30.0, &p, |s| sol.push(s));
        let exact = |a: f64, b: f64| {
            let (mut lo, mut hi) = (
                (w * a).cos().min((w * b).cos()),
                (w * a).cos().max((w * b).cos()),
            );
            let k0 = (w * a / std::f64::consts::PI).ceil() as i64;
            let k1 = (w * b / std::f64::consts::PI).floor() as i64;
            for k in k0..=k1 {
                let v = if k % 2 == 0 { 1.0 } else { -1.0 };
                lo = lo.min(v);
                hi = hi.max(v);
            }
            (lo, hi)
        };
        for bins in [7, 300, 5000] {
            let band = band(&sol, (0.0, 30.0), bins, |z| z[0]).unwrap();
            let fast = &bands(&sol, (0.0, 30.0), bins, &[|z: &[f64]| z[0]]).unwrap()[0];
            let width = 30.0 / bins as f64;
            for b in 0..bins {
                let (lo, hi) = exact(width * b as f64, width * (b + 1) as f64);
                assert!(
                    (fast.lo[b] - lo).abs() < 1e-9 && (fast.hi[b] - hi).abs() < 1e-9,
                    "{bins} bins, bin {b}: [{}, {}] against [{lo}, {hi}]",
                    fast.lo[b],
                    fast.hi[b]
                );
                assert!(
                    (band.lo[b] - lo).abs() < 1e-9,
                    "{bins} bins, bin {b}: {} against {lo}",
                    band.lo[b]
                );
                assert!(
                    (band.hi[b] - hi).abs() < 1e-9,
                    "{bins} bins, bin {b}: {} against {hi}",
                    band.hi[b]
                );
            }
        }
    }

    /// The fast route gives the reference route's bands, for several
    /// quantities at once, on a damped two-frequency run, at bins wider
    /// and narrower than its steps.
    #[test]
    fn bands_are_the_reference_band_of_each_quantity() {
        let f = |_t: f64, y: &[f64; 4]| {
            [
                y[1],
                -9.0 * y[0] - 0.05 * y[1] + 0.3 * y[2],
                y[3],
                -0.5 * y[2] - 0.02 * y[3],
            ]
        };
        let mut sol = DenseSolution::new(4);
        integrate(
            &f,
            0.0,
            [1.0, 0.0, 0.5, 0.2],
            80.0,
            &Dop853Params::default(),
            |s| sol.push(s),
        );
        type Quantity<'a> = &'a dyn Fn(&[f64]) -> f64;
        let fs: [Quantity; 3] = [&|z| z[0], &|z| z[1] * z[1] + z[3], &|z| z[2].abs()];
        for bins in [3, 64, 2000] {
            let fast = bands(&sol, (0.0, 80.0), bins, &fs).unwrap();
            for (i, f) in fs.iter().enumerate() {
                let slow = band(&sol, (0.0, 80.0), bins, f).unwrap();
                for b in 0..bins {
                    for (x, y) in [(fast[i].lo[b], slow.lo[b]), (fast[i].hi[b], slow.hi[b])] {
                        assert!(
                            (x - y).abs() <= 1e-9 * (1.0 + y.abs()),
                            "{bins} bins, quantity {i}, bin {b}: {x} against {y}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn an_empty_run_or_interval_has_no_band() {
        let sol = DenseSolution::new(1);
        assert!(band(&sol, (0.0, 1.0), 10, |z| z[0]).is_none());
    }
}
