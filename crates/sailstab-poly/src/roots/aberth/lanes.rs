//! Aberth's iteration on eight approximations at once.
//!
//! The approximations are stored in blocks of [`LANES`] real and imaginary
//! parts, and each block is corrected in one pass: complex Horner for p(z_k),
//! p′(z_k) and the running error bound, the sum s_k = Σ_{j≠k} 1/(z_k − z_j)
//! over all approximations, and the correction w_k = p/(p′ − p s_k), each
//! written for one lane and vectorised across the block by the compiler
//! (one AVX-512 register, or two AVX2 registers, per block; the CPU is
//! detected at run time by `pulp`). Within a block the corrections use the
//! previous values of the block's approximations (the Jacobi form of the
//! iteration), across blocks the newest ones (Gauss–Seidel): for degree ≤ 8,
//! one block, it is the Jacobi form, which converges cubically to simple roots
//! as the Gauss–Seidel form does (Bini 1996, §2) at a sweep or so more.
//!
//! The arithmetic uses fused multiply–adds ([`crate::simd::horner_fused`]),
//! so the approximations are the same bits on every instruction set but
//! not the unfused scalar form's; nothing is guaranteed by them (the radii
//! are computed afterwards, unfused, in [`crate::roots::inclusion`]).
//!
//! Moduli are computed as √(x² + y²) here, without the overflow-safe
//! fallback of [`crate::poly::abs`]: callers check [`in_range`] first, and an
//! approximation that leaves the safe range ends the iteration with
//! [`Outcome::OutOfRange`], for the scalar form to redo.

use crate::poly::{gamma, UNIT_ROUNDOFF};
use crate::simd::{all, flag, horner_fused, select, Blocks, Horner, Lane, Mask, LANES, MAX_BLOCKS};
use num_complex::Complex64;

/// Squared moduli outside [`SAFE_MIN`, `SAFE_MAX`] end the lane iteration.
const SAFE_MIN: f64 = 1e-130;
const SAFE_MAX: f64 = 1e130;

/// How the lane iteration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Every approximation stopped after this many sweeps.
    Converged(usize),
    /// Not all stopped within the allowed sweeps.
    NoConvergence,
    /// An approximation or a value of p left the range where squared moduli
    /// are safe.
    OutOfRange,
}

/// Whether the lane iteration can start from `z` on the polynomial with
/// descending coefficients `a`: degree ≤ 32, every |z_k| within [1e-60, 1e60], the
/// Horner sums Σ|a_i| R^{n−i} at 4 max|z_k| below 1e140, so that the squares
/// taken stay finite and normal while the approximations stay near their
/// scale.
pub fn in_range(a: &[f64], z: &[Complex64]) -> bool {
    if z.len() > MAX_BLOCKS * LANES {
        return false;
    }
    let mut r2_max: f64 = 0.0;
    for zk in z {
        let r2 = zk.norm_sqr();
        if !(1e-120..=1e120).contains(&r2) {
            return false;
        }
        r2_max = r2_max.max(r2);
    }
    let big = 4.0 * r2_max.sqrt().max(1.0);
    a.iter().fold(0.0, |s, c| s * big + c.abs()) <= 1e140
}

/// Runs the iteration on `z` (one approximation per root of the polynomial
/// with descending coefficients `a`, degree = `z.len()` ≥ 1, distinct
/// approximations) for at most `max_sweeps` sweeps, with the same stopping
/// rules as the scalar form: |p(z_k)| below its evaluation error bound, a
/// correction at rounding level, or below 1e-8|z_k| at an approximation
/// 1e-2|z_k| away from all others.
pub fn iterate(a: &[f64], z: &mut [Complex64], max_sweeps: usize) -> Outcome {
    pulp::Arch::new().dispatch(Iterate { a, z, max_sweeps })
}

/// The iteration as a `pulp` operation: monomorphised, and inlined, once per
/// instruction set, so that the lane loops are vectorised for each.
struct Iterate<'a> {
    a: &'a [f64],
    z: &'a mut [Complex64],
    max_sweeps: usize,
}

impl pulp::WithSimd for Iterate<'_> {
    type Output = Outcome;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Outcome {
        iterate_inline(self.a, self.z, self.max_sweeps)
    }
}

#[inline(always)]
fn iterate_inline(a: &[f64], z: &mut [Complex64], max_sweeps: usize) -> Outcome {
    let n = z.len();
    let mut points = Blocks::new(z);
    let blocks = points.count;
    let (re, im) = (&mut points.re[..blocks], &mut points.im[..blocks]);
    // Unused lanes of the last block count as stopped from the start.
    let mut done = [[0u64; LANES]; MAX_BLOCKS];
    for k in n..blocks * LANES {
        done[k / LANES][k % LANES] = u64::MAX;
    }
    let done = &mut done[..blocks];
    let scale = gamma(4 * n + 4) * (1.0 + 4.0 * UNIT_ROUNDOFF);
    let mut outcome = Outcome::NoConvergence;
    for sweep in 1..=max_sweeps {
        match correct_all(a, scale, n, re, im, done) {
            Sweep::Stopped => {
                outcome = Outcome::Converged(sweep);
                break;
            }
            Sweep::OutOfRange => {
                outcome = Outcome::OutOfRange;
                break;
            }
            Sweep::Moving => {}
        }
    }
    for (k, zk) in z.iter_mut().enumerate() {
        *zk = Complex64::new(re[k / LANES][k % LANES], im[k / LANES][k % LANES]);
    }
    outcome
}

enum Sweep {
    Moving,
    Stopped,
    OutOfRange,
}

/// One sweep over all blocks.
#[inline(always)]
fn correct_all(
    a: &[f64],
    scale: f64,
    n: usize,
    re: &mut [Lane],
    im: &mut [Lane],
    done: &mut [Mask],
) -> Sweep {
    let mut stopped = true;
    for b in 0..re.len() {
        if all(&done[b]) {
            continue;
        }
        let (zr, zi) = (re[b], im[b]);
        let h = horner_fused(a, &zr, &zi);
        let s = reciprocal_sum(re, im, n, b, &zr, &zi);
        let c = correct(&h, &s, scale, (&zr, &zi), &NUDGE);
        let (mut nr, mut ni, mut nd) = (zr, zi, done[b]);
        let mut outside = 0;
        for l in 0..LANES {
            let keep = nd[l] | c.below[l];
            nr[l] = select(keep, zr[l], c.re[l]);
            ni[l] = select(keep, zi[l], c.im[l]);
            outside |= !(keep | c.safe[l]);
            nd[l] = keep | c.stopped[l];
        }
        if outside != 0 {
            return Sweep::OutOfRange;
        }
        (re[b], im[b], done[b]) = (nr, ni, nd);
        stopped &= all(&nd);
    }
    if stopped {
        Sweep::Stopped
    } else {
        Sweep::Moving
    }
}

/// Σ_{j≠k} 1/(z_k − z_j) over all n approximations for the lanes of block
/// `b`, and the smallest squared distance to another approximation.
pub(super) struct Reciprocals<const W: usize = LANES> {
    pub(super) sr: [f64; W],
    pub(super) si: [f64; W],
    pub(super) nearest: [f64; W],
}

#[inline(always)]
fn reciprocal_sum(
    re: &[Lane],
    im: &[Lane],
    n: usize,
    b: usize,
    zr: &Lane,
    zi: &Lane,
) -> Reciprocals {
    let mut s = Reciprocals {
        sr: [0.0; LANES],
        si: [0.0; LANES],
        nearest: [f64::INFINITY; LANES],
    };
    // Two approximations per division: 1/d₁ + 1/d₂ with one reciprocal of
    // |d₁|²|d₂|² (safe: squared moduli stay within 1e±130 here).
    let mut j = 0;
    while j < n {
        let (x1, y1) = (re[j / LANES][j % LANES], im[j / LANES][j % LANES]);
        let pair = j + 1 < n;
        let j2 = if pair { j + 1 } else { j };
        let (x2, y2) = (re[j2 / LANES][j2 % LANES], im[j2 / LANES][j2 % LANES]);
        for l in 0..LANES {
            let k = b * LANES + l;
            // The own lane's difference is exactly 0: give it |d|² = 1.
            let (own1, own2) = (k == j, k == j2 || !pair);
            let (dx1, dy1) = (zr[l] - x1, zi[l] - y1);
            let (dx2, dy2) = (zr[l] - x2, zi[l] - y2);
            let (dx2, dy2) = if pair { (dx2, dy2) } else { (0.0, 0.0) };
            let d1 = dx1.mul_add(dx1, dy1 * dy1);
            let d2 = dx2.mul_add(dx2, dy2 * dy2);
            let (e1, e2) = (if own1 { 1.0 } else { d1 }, if own2 { 1.0 } else { d2 });
            let inv = 1.0 / (e1 * e2);
            s.sr[l] = dx1.mul_add(e2, dx2 * e1).mul_add(inv, s.sr[l]);
            s.si[l] = (-dy1.mul_add(e2, dy2 * e1)).mul_add(inv, s.si[l]);
            let m1 = if own1 { f64::INFINITY } else { d1 };
            let m2 = if own2 { f64::INFINITY } else { d2 };
            let m = if m1 < m2 { m1 } else { m2 };
            s.nearest[l] = if m < s.nearest[l] { m } else { s.nearest[l] };
        }
        j += 2;
    }
    s
}

/// The corrected approximations of a block and their stopping states.
pub(super) struct Corrected<const W: usize = LANES> {
    pub(super) re: [f64; W],
    pub(super) im: [f64; W],
    /// |p(z)| is below its error bound: z stays where it is.
    pub(super) below: [u64; W],
    /// The correction was small enough to stop after it.
    pub(super) stopped: [u64; W],
    /// The new point's squared modulus is in the safe range.
    pub(super) safe: [u64; W],
}

const TWO_100: f64 = 1.2676506002282294e30;
const TWO_200: f64 = TWO_100 * TWO_100;

/// Unit directions for separating colliding approximations, by lane: the
/// scalar form's `direction(k + 3)` for approximation k = 8b + l.
const NUDGE: Nudge = {
    let mut t = ([0.0; LANES], [0.0; LANES]);
    let mut l = 0;
    while l < LANES {
        let d = super::DIRECTIONS[(l + 3) % super::DIRECTIONS.len()];
        (t.0[l], t.1[l]) = d;
        l += 1;
    }
    t
};

/// Unit directions (real and imaginary parts) by lane for separating
/// colliding approximations.
pub(super) type Nudge<const W: usize = LANES> = ([f64; W], [f64; W]);

/// The Aberth corrections of the points (zr, zi), from p, p′ and the bound
/// sums at them (`h`) and the reciprocal sums `s`; `scale` turns a bound sum
/// into the evaluation error bound, and `nudge` says where to move a point
/// whose correction is not finite.
#[inline(always)]
pub(super) fn correct<const W: usize>(
    h: &Horner<W>,
    s: &Reciprocals<W>,
    scale: f64,
    (zr, zi): (&[f64; W], &[f64; W]),
    nudge_to: &Nudge<W>,
) -> Corrected<W> {
    let mut c = Corrected {
        re: [0.0; W],
        im: [0.0; W],
        below: [0; W],
        stopped: [0; W],
        safe: [0; W],
    };
    let tiny = (4.0 * f64::EPSILON) * (4.0 * f64::EPSILON);
    for l in 0..W {
        let (pr, pi) = (h.pr[l], h.pi[l]);
        let v2 = pr * pr + pi * pi;
        let e = scale * h.bound[l];
        // |p| ≤ e, without a square root where |p|² is a normal number.
        // (Below that, both sides scaled by 2²⁰⁰: exact, and no square root.)
        let (big, scaled) = (v2 <= e * e, v2 * TWO_200 <= (e * TWO_100) * (e * TWO_100));
        c.below[l] = flag(if v2 >= 1e-290 { big } else { scaled });
        // N/(1 − N s) with N = p/p′, as one division: p/(p′ − p s).
        let (sr, si) = (s.sr[l], s.si[l]);
        let denr = (-pr).mul_add(sr, pi.mul_add(si, h.dr[l]));
        let deni = (-pr).mul_add(si, (-pi).mul_add(sr, h.di[l]));
        let inv = 1.0 / denr.mul_add(denr, deni * deni);
        let wr = pr.mul_add(denr, pi * deni) * inv;
        let wi = pi.mul_add(denr, -(pr * deni)) * inv;
        let w2 = wr.mul_add(wr, wi * wi);
        // p′(z) = p s or a collision (w not finite): nudge instead.
        let finite = w2.is_finite();
        let nudge = 1e-8 * (1.0 + zr[l].abs() + zi[l].abs());
        let f = flag(finite);
        c.re[l] = select(f, zr[l] - wr, zr[l] + nudge_to.0[l] * nudge);
        c.im[l] = select(f, zi[l] - wi, zi[l] + nudge_to.1[l] * nudge);
        let z2 = c.re[l] * c.re[l] + c.im[l] * c.im[l];
        // A correction at rounding level cannot be improved on; nor, by
        // cubic convergence, one below 1e-8|z| at a root at least 1e-2|z|
        // from every other approximation (the error left is of order
        // |w|³/min|z − z_j|²).
        let rounding = flag(w2 <= tiny * z2);
        let cubic = flag(w2 <= 1e-16 * z2) & flag(s.nearest[l] >= 1e-4 * z2);
        c.stopped[l] = flag(finite) & (rounding | cubic);
        c.safe[l] = flag(z2 >= SAFE_MIN) & flag(z2 <= SAFE_MAX);
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converges_on_more_than_one_block() {
        // z^11 − 1: eleven roots of unity over two blocks.
        let mut a = vec![1.0];
        a.extend(std::iter::repeat_n(0.0, 10));
        a.push(-1.0);
        let mut z: Vec<Complex64> = (0..11)
            .map(|k| Complex64::from_polar(1.3, 0.7 + k as f64 * 0.57))
            .collect();
        assert!(in_range(&a, &z));
        assert!(matches!(iterate(&a, &mut z, 100), Outcome::Converged(_)));
        for zk in &z {
            assert!((zk.powi(11) - 1.0).norm() < 1e-13, "{zk}");
        }
    }

    #[test]
    fn extreme_scales_are_left_to_the_scalar_form() {
        let z = [Complex64::new(1e-100, 0.0)];
        assert!(!in_range(&[1.0, -1e-100], &z));
        assert!(!in_range(
            &[1.0, 1e150, 1.0],
            &[Complex64::new(1.0, 1.0); 2]
        ));
    }
}
