//! Newton's iteration from warm starts along a sweep: one root of each
//! conjugate pair and each real root, each on its own.
//!
//! Along a fine sweep the predicted positions are already close to the
//! roots, and Aberth's coupling between approximations buys nothing but its
//! cost. For a real polynomial the roots are conjugate-symmetric, so only
//! the starts with Im z ≥ 0 need iterating: a real start stays real (real
//! Horner), an upper start moves in the upper half-plane and its partner is
//! its exact conjugate.
//!
//! The result is accepted only when it is provably all n roots: about each
//! approximation z the disc of radius
//!
//! $$ r = n\,\frac{|p(z)| + e}{|p'(z)|} $$
//!
//! holds a root (p′/p = Σ 1/(z − ζ_j), so some |z − ζ_j| ≤ n|p|/|p′|; e
//! bounds the rounding error of p, that of p′ is neglected), and when the n
//! discs are pairwise disjoint each holds exactly one: no root is found
//! twice and none is missed. Everything is done in squares, without a
//! square root: an upper bound ρ ≥ r² per disc, and two discs apart when
//! |z_i − z_j|² > 4 max(ρ_i, ρ_j) ≥ (r_i + r_j)². A pair's disc must also
//! stay off the real axis (its root is then non-real and its conjugate is
//! in the mirror disc), and a real start's disc, symmetric about the axis
//! and holding one root, holds a real one.
//!
//! A root stops at the first point where |p| is below its evaluation error
//! bound e (nothing more can be learnt there), after a step at rounding
//! level, or after a step |Δ| ≤ 1e-9 |z| if, at the end, its distance s to
//! every other approximation has (n − 1)|Δ|² ≤ u|z|s: Newton's error after
//! a step is about |p″/2p′| |Δ|², and at a simple root p″/2p′ is
//! Σ_{j≠k} 1/(ζ_k − ζ_j), at most (n − 1)/s in modulus, so the error left
//! is at rounding level u|z|. (Warm starts along a fine sweep then take one
//! evaluation fewer.) Anything else (no convergence in [`MAX_STEPS`],
//! overlapping discs near a double root or an exceptional point, an early
//! stop the separations do not justify, starts that are not
//! conjugate-symmetric) returns `None`, and the caller runs Aberth.

use super::REAL_SNAP;
use crate::poly::{Poly, UNIT_ROUNDOFF};
use num_complex::Complex64;

/// Largest degree taken (larger ones go to Aberth).
use crate::simd::MAX_DEGREE;

/// Newton steps per root before giving up: warm starts along a fine sweep
/// take one or two.
const MAX_STEPS: usize = 8;

/// A step this small relative to |z| may end the iteration, if the
/// separations allow (see the module doc).
const EARLY_STEP: f64 = 1e-9;

/// A root's approximation, a bound ρ on its squared disc radius, and its
/// squared last step |Δ|² if it stopped early (else 0), for the
/// separations to justify.
type Newton<Z> = (Z, f64, f64);

/// Converged approximations of the roots of `q` from `start`, in the order
/// of `start`, conjugate pairs exact and real starts real; `None` unless the
/// inclusion discs show they are all the roots (see the module doc).
pub(crate) fn newton_from(q: &Poly, start: &[Complex64]) -> Option<Vec<Complex64>> {
    let n = q.degree();
    if n == 0 || n > MAX_DEGREE || start.len() != n {
        return None;
    }
    let partner = conjugate_partners(start)?;
    let mut z = start.to_vec();
    let mut rho = [0.0; MAX_DEGREE];
    // The least squared separation each early stop needs:
    // (n − 1)²|Δ|⁴/(u²|z|²).
    let mut need = [0.0; MAX_DEGREE];
    let c = ((n - 1) * (n - 1)) as f64 / (UNIT_ROUNDOFF * UNIT_ROUNDOFF);
    for k in 0..n {
        if start[k].im < 0.0 {
            continue;
        }
        if start[k].im == 0.0 {
            let (x, r2, step2) = real_newton(q, start[k].re)?;
            z[k] = Complex64::new(x, 0.0);
            rho[k] = r2;
            if step2 > 0.0 {
                need[k] = c * step2 * (step2 / (x * x));
            }
            continue;
        }
        let (w, r2, step2) = complex_newton(q, start[k])?;
        let im2 = w.im * w.im;
        if !(r2 < im2 && im2 > REAL_SNAP * REAL_SNAP * w.norm_sqr()) {
            return None;
        }
        let j = partner[k];
        (z[k], z[j]) = (w, w.conj());
        (rho[k], rho[j]) = (r2, r2);
        if step2 > 0.0 {
            let m = c * step2 * (step2 / w.norm_sqr());
            (need[k], need[j]) = (m, m);
        }
    }
    disjoint(&z, &rho[..n], &need[..n]).then_some(z)
}

/// For each start with Im z ≠ 0, the index of its exact conjugate (each
/// used once); `None` when one has none.
fn conjugate_partners(start: &[Complex64]) -> Option<[usize; MAX_DEGREE]> {
    let mut partner = [usize::MAX; MAX_DEGREE];
    for (k, zk) in start.iter().enumerate() {
        if zk.im > 0.0 {
            // A sweep's labels keep a pair together, upper member first.
            let free = |j: usize| partner[j] == usize::MAX && start[j] == zk.conj();
            let j = if k + 1 < start.len() && free(k + 1) {
                k + 1
            } else {
                (0..start.len()).find(|&j| free(j))?
            };
            (partner[k], partner[j]) = (j, k);
        }
    }
    let unpaired = start
        .iter()
        .zip(&partner)
        .any(|(zk, &j)| zk.im != 0.0 && j == usize::MAX);
    (!unpaired).then_some(partner)
}

/// Whether the discs about `z` of squared radii at most `rho` are
/// pairwise disjoint, |z_k − z_j|² > 4 max(ρ_k, ρ_j) ≥ (r_k + r_j)², and
/// every squared separation is at least the `need` of both ends.
fn disjoint(z: &[Complex64], rho: &[f64], need: &[f64]) -> bool {
    let mut apart = true;
    for k in 1..z.len() {
        for j in 0..k {
            let m = if rho[k] > rho[j] { rho[k] } else { rho[j] };
            let d2 = (z[k] - z[j]).norm_sqr();
            apart &= (d2 > 4.0 * m) & (d2 >= need[k]) & (d2 >= need[j]);
        }
    }
    apart
}

/// Newton on the real axis from `x`: the root and its squared disc
/// radius.
fn real_newton(q: &Poly, mut x: f64) -> Option<Newton<f64>> {
    let n = q.degree() as f64;
    let radius = |p: f64, dp: f64, e: f64| n * (p.abs() + e) / dp.abs();
    for _ in 0..MAX_STEPS {
        let (p, dp, e) = q.eval_real_with_bound(x);
        if p.abs() <= e {
            let r = radius(p, dp, e);
            return finite(x, r * r, 0.0);
        }
        let dx = p / dp;
        x -= dx;
        if dx.abs() <= EARLY_STEP * x.abs() {
            let r = radius(p, dp, e) + dx.abs();
            let rounding = dx.abs() <= 4.0 * f64::EPSILON * x.abs();
            return finite(x, r * r, if rounding { 0.0 } else { dx * dx });
        }
    }
    None
}

/// Newton in the complex plane from `z`: the root and a bound ρ on its
/// squared disc radius. Goertzel's recurrence away from the real axis,
/// complex Horner near it (as in Aberth's scalar form). The tests are on
/// squared moduli; an overflow or underflow on the way makes a non-finite
/// step, and `None`.
fn complex_newton(q: &Poly, mut z: Complex64) -> Option<Newton<Complex64>> {
    let n2 = (q.degree() * q.degree()) as f64;
    let factor = q.complex_bound_factor();
    // r² = n²(|p| + e)²/|p′|² ≤ 2n²(|p|² + e²)/|p′|².
    let rho =
        |p: Complex64, dp: Complex64, e: f64| 2.0 * n2 * (p.norm_sqr() + e * e) / dp.norm_sqr();
    for _ in 0..MAX_STEPS {
        let (p, dp, scale) = if z.im.abs() >= 0.25 * z.re.abs() {
            q.eval_real_quadratic_scaled(z)
        } else {
            q.eval_all_scaled(z)
        };
        let e = factor * scale;
        if p.norm_sqr() <= e * e {
            return finite(z, rho(p, dp, e), 0.0);
        }
        let dz = p * dp.conj() * dp.norm_sqr().recip();
        z -= dz;
        let (step2, z2) = (dz.norm_sqr(), z.norm_sqr());
        if step2 <= EARLY_STEP * EARLY_STEP * z2 {
            let rounding = step2 <= (4.0 * f64::EPSILON) * (4.0 * f64::EPSILON) * z2;
            // (r + |dz|)² ≤ 2r² + 2|dz|².
            let r2 = 2.0 * (rho(p, dp, e) + step2);
            return finite(z, r2, if rounding { 0.0 } else { step2 });
        }
    }
    None
}

/// `(z, ρ, early)` when z and ρ are finite.
fn finite<Z: Copy>(z: Z, r: f64, early: f64) -> Option<Newton<Z>>
where
    Complex64: From<Z>,
{
    let w = Complex64::from(z);
    (w.re.is_finite() && w.im.is_finite() && r.is_finite()).then_some((z, r, early))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::poly::Poly;

    fn product(roots: &[Complex64]) -> Poly {
        Poly::new(&crate::testing::from_listed_roots(roots)).unwrap()
    }

    #[test]
    fn converges_from_nearby_starts_in_their_order() {
        let c = |re, im| Complex64::new(re, im);
        let roots = [
            c(-0.1, 2.0),
            c(-0.1, -2.0),
            c(-1.0, 0.0),
            c(-0.5, 0.7),
            c(-0.5, -0.7),
        ];
        let p = product(&roots);
        let start: Vec<Complex64> = [
            c(-0.5, -0.7),
            c(-1.0, 0.0),
            c(-0.1, 2.0),
            c(-0.1, -2.0),
            c(-0.5, 0.7),
        ]
        .iter()
        .map(|z| z * (1.0 + 1e-6))
        .collect();
        let z = newton_from(&p, &start).unwrap();
        for (w, s) in z.iter().zip(&start) {
            assert!((w - s).norm() < 1e-5, "{w} from {s}");
            let nearest = roots
                .iter()
                .map(|r| (w - r).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-14, "{w}");
        }
        assert_eq!(z[0], z[4].conj());
        assert_eq!(z[2], z[3].conj());
        assert_eq!(z[1].im, 0.0);
    }

    #[test]
    fn agrees_with_the_guaranteed_discs_on_random_root_sets() {
        // Degrees 2–12, conjugate pairs and real roots of moduli 0.1–10 at
        // least 5 % apart; starts 1e-7 or 1e-11 off (a fine sweep's
        // prediction error), so that both the converged stop and the early
        // one are taken. Each approximation must lie in the guaranteed disc
        // of `find_roots` (the independent route), up to half its radius
        // (the attainable accuracy) and rounding, and every set is accepted.
        let mut s = sailstab_testkit::Stream::new(11);
        for _ in 0..300 {
            let degree = 2 + (s.unit() * 11.0) as usize;
            let mut roots: Vec<Complex64> = Vec::new();
            while roots.len() < degree {
                let r = 0.1 * 100f64.powf(s.unit());
                let w = Complex64::from_polar(r, std::f64::consts::PI * s.unit());
                let pair = roots.len() + 2 <= degree && s.unit() < 0.7;
                let w = if pair {
                    w
                } else {
                    Complex64::new(r * s.signed().signum(), 0.0)
                };
                let near = roots
                    .iter()
                    .any(|z| (z - w).norm() < 0.05 * r || (z - w.conj()).norm() < 0.05 * r);
                if near || (pair && w.im.abs() < 0.05 * r) {
                    continue;
                }
                roots.push(w);
                if pair {
                    roots.push(w.conj());
                }
            }
            let p = product(&roots);
            let off = if s.unit() < 0.5 { 1e-7 } else { 1e-11 };
            let start: Vec<Complex64> = roots
                .iter()
                .map(|z| {
                    let f = 1.0 + off * (z.re + z.im.abs()).signum();
                    Complex64::new(z.re * f, z.im * f)
                })
                .collect();
            let z = newton_from(&p, &start).expect("well-separated roots are accepted");
            let discs = crate::roots::find_roots(&p, &crate::roots::RootParams::default()).unwrap();
            for w in &z {
                let in_a_disc = discs.roots.iter().any(|d| {
                    let slack = 0.5 * d.radius + 4.0 * UNIT_ROUNDOFF * d.value().norm();
                    (w - d.value()).norm() <= d.radius + slack
                });
                assert!(in_a_disc, "{w} outside every disc of {:?}", discs.roots);
            }
        }
    }

    #[test]
    fn follows_a_sail_sweep_inside_the_guaranteed_discs() {
        // The MM sail's polynomial along Γ (Fig. 3(a) parameters) is
        // P0 + Γ(P1 − P0), with P0, P1 its coefficients at Γ = 0 and 1 from
        // `sailstab eig --preset fig3a --gamma 0|1 --json`. A log sweep of
        // 2000 values from 1e-4 to 1, through the bifurcation of λ5,6, each
        // start predicted linearly from the last two points.
        let p0 = [
            1.0,
            5.135291424171799e-16,
            3.004687279224947,
            1.3249903334324056e-15,
            0.7714351191545106,
            3.0987664660822596e-16,
            0.005005686546424776,
        ];
        let p1 = [
            1.0,
            22.222222222222225,
            3.0046872792249677,
            61.81053314253278,
            0.7714351191545084,
            14.542646244115812,
            0.0050056865464249605,
        ];
        let params = crate::roots::RootParams::default();
        let n = 2000;
        let at = |i: usize| {
            let g = (1e-4f64.ln() * (1.0 - i as f64 / (n - 1) as f64)).exp();
            Poly::new(
                &p0.iter()
                    .zip(&p1)
                    .map(|(a, b)| a + g * (b - a))
                    .collect::<Vec<_>>(),
            )
            .unwrap()
        };
        let mut last = crate::roots::approximate_roots_from(&at(0), None, &params).unwrap();
        let mut before = last.clone();
        let mut refused = 0;
        for i in 1..n {
            let p = at(i);
            let pred: Vec<Complex64> = last.iter().zip(&before).map(|(a, b)| a + (a - b)).collect();
            match newton_from(&p, &pred) {
                None => refused += 1,
                Some(z) => {
                    let discs = crate::roots::find_roots(&p, &params).unwrap();
                    for w in &z {
                        assert!(
                            discs
                                .roots
                                .iter()
                                .any(|d| (w - d.value()).norm() <= d.radius),
                            "{w} at step {i}"
                        );
                    }
                }
            }
            let z = crate::roots::approximate_roots_from(&p, Some(&pred), &params).unwrap();
            before = std::mem::replace(&mut last, z);
        }
        // Only next to the exceptional point does Aberth take over.
        assert!(refused <= 4, "{refused} refusals");
    }

    #[test]
    fn refuses_what_it_cannot_prove() {
        let c = |re, im| Complex64::new(re, im);
        // A double root: the two discs meet.
        let p = product(&[c(-1.0, 0.0), c(-1.0, 0.0), c(-3.0, 0.0)]);
        assert!(newton_from(&p, &[c(-0.99, 0.0), c(-1.01, 0.0), c(-3.0, 0.0)]).is_none());
        // Two starts drawn to one root: the second root is missed.
        let p = product(&[c(-1.0, 0.0), c(-2.0, 0.0)]);
        assert!(newton_from(&p, &[c(-1.01, 0.0), c(-0.99, 0.0)]).is_none());
        // Starts that are not conjugate-symmetric.
        let p = product(&[c(0.0, 1.0), c(0.0, -1.0)]);
        assert!(newton_from(&p, &[c(0.0, 1.0), c(0.1, -1.0)]).is_none());
        // A pair whose root is real: its disc meets the axis.
        let p = product(&[c(-1.0, 0.0), c(-1.5, 0.0)]);
        assert!(newton_from(&p, &[c(-1.0, 1e-3), c(-1.0, -1e-3)]).is_none());
    }
}
