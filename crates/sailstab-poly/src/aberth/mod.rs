//! Aberth–Ehrlich simultaneous iteration for all roots of a polynomial.
//!
//! Each approximation z_k moves by the Aberth correction
//!
//! $$ w_k = \frac{N_k}{1 - N_k \sum_{j\ne k} (z_k - z_j)^{-1}}, \qquad N_k = p(z_k)/p'(z_k), $$
//!
//! (Bini, "Numerical computation of polynomial zeros by means of Aberth's
//! method", Numer. Algorithms 13, 1996), in two forms: `lanes`, eight
//! approximations corrected at once in SIMD lanes (Jacobi order within a
//! block of eight, Gauss–Seidel across blocks), used whenever the
//! approximations stay within 1e±60 in modulus; and `scalar`, one at a time
//! in Gauss–Seidel order with overflow-safe moduli, for the rest. Many
//! polynomials of one degree go through `batch` instead: sixteen at a
//! time, one per lane, in Gauss–Seidel order. Starting
//! points lie on circles whose radii come from the Newton polygon of the
//! coefficient moduli (the upper convex hull of (i, log|a_i|)), so that roots
//! of very different magnitudes start near their own scale. An approximation
//! stops moving once |p(z_k)| is below the guaranteed bound on its evaluation
//! error: nothing more can be learnt from p there.

use crate::error::PolyError;
use crate::poly::Poly;
use num_complex::Complex64;
use std::f64::consts::PI;

pub(crate) mod batch;
mod lanes;
mod scalar;

pub(crate) use lanes::Outcome;

/// Sweeps of the lane form before the scalar form takes over: cold starts
/// need 5–10, warm starts 1–3.
pub(crate) const LANE_SWEEPS: usize = 50;

/// Settings of the iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AberthParams {
    /// Largest number of sweeps over all approximations.
    pub max_iterations: usize,
}

impl Default for AberthParams {
    fn default() -> Self {
        AberthParams {
            max_iterations: 200,
        }
    }
}

/// How the iteration ended, and with what.
#[derive(Debug, Clone, PartialEq)]
pub struct AberthResult {
    /// One approximation per root (multiple roots appear repeatedly).
    pub roots: Vec<Complex64>,
    /// Sweeps taken.
    pub iterations: usize,
}

/// Starting points from the Newton polygon (Bini 1996, §3): for each edge
/// of the upper convex hull of (i, log|a_i|) (ascending powers) from i to j,
/// j − i points evenly spaced on the circle of radius (|a_i|/|a_j|)^{1/(j−i)},
/// rotated by 2πi/n + σ (σ = 0.7). The logarithms, and the powers of two
/// back from them, are taken to within 0.09 (binary exponent plus the
/// mantissa's linear part) and the rotations from
/// a table: starting radii need no more, and the start costs no more than a
/// sweep.
pub fn initial_points(p: &Poly) -> Vec<Complex64> {
    let mut z = vec![Complex64::new(0.0, 0.0); p.degree()];
    initial_points_into(p, &mut z);
    z
}

/// [`initial_points`] into `z` (n points).
pub(crate) fn initial_points_into(p: &Poly, z: &mut [Complex64]) {
    let n = p.degree();
    // Scratch on the stack for the usual degrees.
    if n < 32 {
        let (mut logs, mut hull) = ([0.0; 32], [0; 32]);
        newton_polygon_points(p, &mut logs[..=n], &mut hull[..=n], z)
    } else {
        newton_polygon_points(p, &mut vec![0.0; n + 1], &mut vec![0; n + 1], z)
    }
}

/// [`initial_points`] into `z`, with scratch space for n + 1 logarithms and
/// hull indices.
fn newton_polygon_points(p: &Poly, logs: &mut [f64], hull: &mut [usize], z: &mut [Complex64]) {
    let a = p.coeffs();
    let n = p.degree();
    // Ascending index i ↔ coefficient of z^i is a[n − i].
    for (i, l) in logs.iter_mut().enumerate() {
        *l = rough_log2(a[n - i].abs());
    }
    let hull = upper_hull(logs, hull);
    // e^{iσ}, σ = 0.7.
    let sigma = Complex64::new(0.764_842_187_284_488_5, 0.644_217_687_237_691);
    for w in hull.windows(2) {
        let (i, j) = (w[0], w[1]);
        let m = j - i;
        let u = rough_exp2((logs[i] - logs[j]) / m as f64);
        let first = sigma * unit_root(n, i) * u;
        for (t, zt) in z[i..j].iter_mut().enumerate() {
            *zt = first * unit_root(m, t);
        }
    }
}

/// log₂ x to within 0.09 for finite x > 0 (exponent plus mantissa − 1),
/// exact for powers of two; −∞ at 0.
fn rough_log2(x: f64) -> f64 {
    if x < f64::MIN_POSITIVE {
        return x.log2();
    }
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as f64 - 1023.0;
    let mantissa = f64::from_bits((bits & ((1 << 52) - 1)) | (1023 << 52));
    exponent + (mantissa - 1.0)
}

/// 2^x to within 0.09 in log₂ (the inverse of [`rough_log2`]: exponent
/// from the integer part, mantissa 1 + the fractional part), exact at
/// integers; 2^x by the library outside the normal range.
fn rough_exp2(x: f64) -> f64 {
    if !(-1020.0..1020.0).contains(&x) {
        return x.exp2();
    }
    // ⌊x⌋ without a library call (|x| < 1020 here).
    let t = x as i64 as f64;
    let e = if t > x { t - 1.0 } else { t };
    let mantissa = 1.0 + (x - e);
    // Adding e to the exponent field (two's complement: e may be negative).
    f64::from_bits(mantissa.to_bits().wrapping_add(((e as i64) << 52) as u64))
}

/// e^{2πik/m}, from a table for m ≤ 32 (each point is then independent of
/// the others: no chain of rotations).
fn unit_root(m: usize, k: usize) -> Complex64 {
    static TABLE: std::sync::OnceLock<[[Complex64; 32]; 33]> = std::sync::OnceLock::new();
    let table = TABLE.get_or_init(|| {
        std::array::from_fn(|m| {
            std::array::from_fn(|k| {
                Complex64::from_polar(1.0, 2.0 * PI * k as f64 / m.max(1) as f64)
            })
        })
    });
    match table.get(m).and_then(|row| row.get(k)) {
        Some(&r) if k < m => r,
        _ => unit_root_beyond_table(m, k),
    }
}

/// e^{2πik/m} beyond the table. Out of line: inlined, its sine and cosine
/// were computed speculatively on every call, table hit or not.
#[cold]
#[inline(never)]
fn unit_root_beyond_table(m: usize, k: usize) -> Complex64 {
    Complex64::from_polar(1.0, 2.0 * PI * k as f64 / m as f64)
}

/// Indices of the upper convex hull of the points (i, v[i]) with finite v[i],
/// from the first to the last (both always finite: a₀ ≠ 0 and aₙ ≠ 0 here).
fn upper_hull<'h>(v: &[f64], hull: &'h mut [usize]) -> &'h [usize] {
    let mut len = 0;
    for (i, &vi) in v.iter().enumerate() {
        if !vi.is_finite() {
            continue;
        }
        while len >= 2 {
            let (a, b) = (hull[len - 2], hull[len - 1]);
            // Remove b if it lies on or below the segment a → i.
            let cross = (b - a) as f64 * (vi - v[a]) - (i - a) as f64 * (v[b] - v[a]);
            if cross >= 0.0 {
                len -= 1;
            } else {
                break;
            }
        }
        hull[len] = i;
        len += 1;
    }
    &hull[..len]
}

/// A unit direction for separating coincident approximations, varying with
/// `k`, from a table (a trigonometric call here was executed speculatively
/// on every sweep by the optimiser, whether or not a nudge was needed).
fn direction(k: usize) -> Complex64 {
    let (re, im) = DIRECTIONS[k % DIRECTIONS.len()];
    Complex64::new(re, im)
}

/// The unit directions of [`direction`], shared with the lane form.
const DIRECTIONS: [(f64, f64); 8] = [
    (0.6, 0.8),
    (-0.8, 0.6),
    (0.28, -0.96),
    (-0.96, -0.28),
    (0.8, 0.6),
    (-0.6, 0.8),
    (0.96, -0.28),
    (-0.28, -0.96),
];

/// Replaces each point equal to an earlier one by `moved(k, z_k)`. There
/// are rarely any: they are looked for first without a branch per pair.
pub(crate) fn separate_coincident(
    z: &mut [Complex64],
    moved: impl Fn(usize, Complex64) -> Complex64,
) {
    let n = z.len();
    let mut any = false;
    for k in 1..n {
        for j in 0..k {
            any |= z[j] == z[k];
        }
    }
    if !any {
        return;
    }
    for k in 1..n {
        for j in 0..k {
            if z[j] == z[k] {
                z[k] = moved(k, z[k]);
            }
        }
    }
}

/// All roots of `p` (which must have p(0) ≠ 0 and degree ≥ 1) by Aberth's
/// method. Non-convergence within `max_iterations` sweeps is an error.
pub fn aberth(p: &Poly, params: &AberthParams) -> Result<AberthResult, PolyError> {
    aberth_from(p, initial_points(p), params)
}

/// Aberth's method from the starting points `start` (one per root, e.g. the
/// roots of a neighbouring polynomial along a sweep; coincident points are
/// separated first). Falls back to the Newton-polygon start if `start` has
/// the wrong length.
pub fn aberth_from(
    p: &Poly,
    start: Vec<Complex64>,
    params: &AberthParams,
) -> Result<AberthResult, PolyError> {
    let n = p.degree();
    let mut z = if start.len() == n {
        start
    } else {
        initial_points(p)
    };
    separate_coincident(&mut z, |k, zk| {
        zk + direction(k) * (1e-7 * (1.0 + zk.norm()))
    });
    if lanes::in_range(p.coeffs(), &z) {
        let sweeps = params.max_iterations.min(LANE_SWEEPS);
        match lanes::iterate(p.coeffs(), &mut z, sweeps) {
            lanes::Outcome::Converged(iterations) => {
                return Ok(AberthResult {
                    roots: z,
                    iterations,
                })
            }
            // An approximation left the lanes' safe range, or the Jacobi
            // order did not settle (it can cycle where Gauss–Seidel does
            // not, e.g. at a few warm starts next to exceptional points):
            // start again in the scalar form from the Newton polygon.
            lanes::Outcome::NoConvergence | lanes::Outcome::OutOfRange => {
                z = initial_points(p);
            }
        }
    }
    scalar::iterate(p, z, params)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newton_polygon_radii_follow_the_root_magnitudes() {
        // (z − 1e-3)(z − 1)(z − 1e3): start radii near 1e-3, 1, 1e3.
        let p = Poly::new(&[1.0, -1001.001, 1001.001, -1.0]).unwrap();
        let mut r: Vec<f64> = initial_points(&p).iter().map(|z| z.norm()).collect();
        r.sort_by(f64::total_cmp);
        for (got, want) in r.iter().zip([1e-3, 1.0, 1e3]) {
            assert!((got / want).ln().abs() < 0.1, "{got} vs {want}");
        }
    }

    #[test]
    fn rough_exponentials_are_within_their_bound() {
        // Normal results only: 2^x for |x| < 1020.
        for k in -3960..3960 {
            let x = k as f64 * 0.2571;
            let got = rough_exp2(x);
            assert!((got.log2() - x).abs() <= 0.09, "{x}: {got}");
            assert!((rough_log2(got) - x).abs() <= 1e-12, "{x}");
        }
        assert_eq!(rough_exp2(3.0), 8.0);
        assert_eq!(rough_exp2(-2.0), 0.25);
    }

    #[test]
    fn converges_on_a_quadratic() {
        let p = Poly::new(&[1.0, 0.0, 1.0]).unwrap();
        let r = aberth(&p, &AberthParams::default()).unwrap();
        for z in r.roots {
            assert!(((z * z) + 1.0).norm() < 1e-15);
        }
    }
}
