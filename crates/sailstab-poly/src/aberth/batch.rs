//! Aberth's iteration on eight polynomials of one degree at once.
//!
//! Row l holds polynomial l: its coefficients, its n approximations and
//! their stopping states. The approximations are corrected one root index k
//! at a time for all eight polynomials together, in Gauss–Seidel order (the
//! correction of z_k uses the newest z_j, as in the scalar form), with the
//! lane form's arithmetic and stopping rules ([`super::lanes::correct`]).
//! Every vector operation then works on eight independent polynomials: no
//! lane idles at degree 6, no value is broadcast from one lane to the
//! others, and the Horner chains of successive k do not wait for one
//! another. Rows are independent: one polynomial's approximations never
//! enter another's arithmetic, so each lane's result is what it would be in a
//! batch of its own.

use super::lanes::{correct, Nudge, Outcome, Reciprocals};
use crate::lanes::{all, flag, horner, select};
use crate::poly::{gamma, UNIT_ROUNDOFF};
use num_complex::Complex64;

/// Largest degree a batch holds.
pub const MAX_DEGREE: usize = 32;

/// Polynomials per batch: two AVX-512 registers (four AVX2) per row, so
/// that each operation has independent chains in flight (one register's
/// worth leaves the iteration bound by the latency of its Horner chains).
pub const WIDTH: usize = 16;

/// One value per polynomial of a batch.
pub type Row = [f64; WIDTH];
/// One flag per polynomial of a batch (all bits set for true).
pub type RowMask = [u64; WIDTH];

/// Up to [`WIDTH`] polynomials of one degree n and their approximations,
/// lane by lane; unused lanes repeat lane 0 and are never reported.
pub struct Batch {
    /// n + 1 coefficient rows (descending powers), then n rows of real and
    /// n of imaginary parts of the approximations.
    rows: Vec<Row>,
    n: usize,
    used: usize,
}

impl Batch {
    /// The batch of the polynomials with descending coefficients `a[l]`
    /// (each of length n + 1, 1 ≤ n ≤ [`MAX_DEGREE`]) and the starting
    /// points `z[l]` (n each); `None` for any other shape or more than
    /// [`WIDTH`] polynomials.
    pub fn new(a: &[&[f64]], z: &[&[Complex64]]) -> Option<Batch> {
        let n = z.first()?.len();
        let fits = (1..=MAX_DEGREE).contains(&n)
            && a.len() == z.len()
            && a.len() <= WIDTH
            && a.iter().all(|c| c.len() == n + 1)
            && z.iter().all(|w| w.len() == n);
        if !fits {
            return None;
        }
        let mut b = Batch {
            rows: vec![[0.0; WIDTH]; 3 * n + 1],
            n,
            used: a.len(),
        };
        for l in 0..WIDTH {
            let src = if l < a.len() { l } else { 0 };
            for (i, &c) in a[src].iter().enumerate() {
                b.rows[i][l] = c;
            }
            b.set_points(l, z[src]);
        }
        Some(b)
    }

    /// Degree of the polynomials.
    pub fn degree(&self) -> usize {
        self.n
    }

    /// Coefficient rows: entry i holds the coefficient of z^{n−i} by lane.
    pub fn coefficients(&self) -> &[Row] {
        &self.rows[..=self.n]
    }

    /// Real and imaginary parts of approximation k by lane, for k < n.
    pub fn points(&self) -> (&[Row], &[Row]) {
        self.rows[self.n + 1..].split_at(self.n)
    }

    /// The coefficient rows, and the real and imaginary parts to change.
    fn parts_mut(&mut self) -> (&[Row], &mut [Row], &mut [Row]) {
        let (a, z) = self.rows.split_at_mut(self.n + 1);
        let (re, im) = z.split_at_mut(self.n);
        (a, re, im)
    }

    /// Replaces the approximations of lane `l` by `z` (n points).
    pub fn set_points(&mut self, l: usize, z: &[Complex64]) {
        let (_, re, im) = self.parts_mut();
        for (k, zk) in z.iter().enumerate().take(re.len()) {
            (re[k][l], im[k][l]) = (zk.re, zk.im);
        }
    }

    /// The approximations of polynomial `l`.
    pub fn roots(&self, l: usize) -> crate::roots::Points<Complex64> {
        let (re, im) = self.points();
        re.iter()
            .zip(im)
            .map(|(x, y)| Complex64::new(x[l], y[l]))
            .collect()
    }
}

/// Runs the iteration for at most `max_sweeps` sweeps; one outcome per
/// polynomial of the batch (the first `used` lanes), with the stopping rules
/// of the lane form. A polynomial whose approximations or values leave the
/// safe range stops there with [`Outcome::OutOfRange`] (its approximations
/// are then of no use); the others go on.
pub fn iterate(batch: &mut Batch, max_sweeps: usize) -> Vec<Outcome> {
    pulp::Arch::new().dispatch(Iterate { batch, max_sweeps })
}

struct Iterate<'a> {
    batch: &'a mut Batch,
    max_sweeps: usize,
}

impl pulp::WithSimd for Iterate<'_> {
    type Output = Vec<Outcome>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Vec<Outcome> {
        iterate_inline(self.batch, self.max_sweeps)
    }
}

#[inline(always)]
fn iterate_inline(batch: &mut Batch, max_sweeps: usize) -> Vec<Outcome> {
    let (n, used) = (batch.n, batch.used);
    let (a, re, im) = batch.parts_mut();
    let mut outcome = [Outcome::NoConvergence; WIDTH];
    // Rows that take no further part: unused, out of range, or converged.
    let mut retired: RowMask = std::array::from_fn(|l| flag(l >= used));
    let mut failed: RowMask = [0; WIDTH];
    let mut done: [RowMask; MAX_DEGREE] = [[0; WIDTH]; MAX_DEGREE];
    let scale = gamma(4 * n + 4) * (1.0 + 4.0 * UNIT_ROUNDOFF);
    for sweep in 1..=max_sweeps {
        for k in 0..n {
            let stop = or(&done[k], &retired);
            if all(&stop) {
                continue;
            }
            let (zr, zi) = (re[k], im[k]);
            let h = horner(a, &zr, &zi);
            let s = reciprocal_sum(re, im, k, (&zr, &zi));
            let c = correct(&h, &s, scale, (&zr, &zi), &nudge(k));
            for l in 0..WIDTH {
                let keep = stop[l] | c.below[l];
                re[k][l] = select(keep, zr[l], c.re[l]);
                im[k][l] = select(keep, zi[l], c.im[l]);
                failed[l] |= !(keep | c.safe[l]);
                done[k][l] = keep | c.stopped[l];
            }
        }
        retire(&mut outcome, &mut retired, &failed, &done[..n], sweep);
        if all(&retired) {
            break;
        }
    }
    outcome[..used].to_vec()
}

/// Marks lanes whose approximations have all stopped as converged after
/// `sweep` sweeps, and failed lanes as out of range; both retire.
#[inline(always)]
fn retire(
    outcome: &mut [Outcome; WIDTH],
    retired: &mut RowMask,
    failed: &RowMask,
    done: &[RowMask],
    sweep: usize,
) {
    let mut stopped = [u64::MAX; WIDTH];
    for d in done {
        for l in 0..WIDTH {
            stopped[l] &= d[l];
        }
    }
    for l in 0..WIDTH {
        if retired[l] != 0 {
            continue;
        }
        if failed[l] != 0 {
            outcome[l] = Outcome::OutOfRange;
            retired[l] = u64::MAX;
        } else if stopped[l] != 0 {
            outcome[l] = Outcome::Converged(sweep);
            retired[l] = u64::MAX;
        }
    }
}

#[inline(always)]
fn or(a: &RowMask, b: &RowMask) -> RowMask {
    std::array::from_fn(|l| a[l] | b[l])
}

/// The scalar form's direction(k + 3) in every lane.
#[inline(always)]
fn nudge(k: usize) -> Nudge<WIDTH> {
    let (x, y) = super::DIRECTIONS[(k + 3) % super::DIRECTIONS.len()];
    ([x; WIDTH], [y; WIDTH])
}

/// Σ_{j≠k} 1/(z_k − z_j) in every lane, and the smallest squared distance
/// from z_k to another approximation; two approximations per division
/// (1/d₁ + 1/d₂ with one reciprocal of |d₁|²|d₂|², safe: squared moduli
/// stay within 1e±130 here).
#[inline(always)]
fn reciprocal_sum(re: &[Row], im: &[Row], k: usize, (zr, zi): (&Row, &Row)) -> Reciprocals<WIDTH> {
    let mut s = Reciprocals {
        sr: [0.0; WIDTH],
        si: [0.0; WIDTH],
        nearest: [f64::INFINITY; WIDTH],
    };
    // The t-th approximation other than z_k.
    let other = |t: usize| t + usize::from(t >= k);
    let count = re.len() - 1;
    for t in (0..count - count % 2).step_by(2) {
        let (j1, j2) = (other(t), other(t + 1));
        for l in 0..WIDTH {
            let (dx1, dy1) = (zr[l] - re[j1][l], zi[l] - im[j1][l]);
            let (dx2, dy2) = (zr[l] - re[j2][l], zi[l] - im[j2][l]);
            let d1 = dx1 * dx1 + dy1 * dy1;
            let d2 = dx2 * dx2 + dy2 * dy2;
            let inv = 1.0 / (d1 * d2);
            s.sr[l] += (dx1 * d2 + dx2 * d1) * inv;
            s.si[l] -= (dy1 * d2 + dy2 * d1) * inv;
            let m = if d1 < d2 { d1 } else { d2 };
            s.nearest[l] = if m < s.nearest[l] { m } else { s.nearest[l] };
        }
    }
    // An odd count of others leaves the last one alone.
    if count % 2 == 1 {
        let j = other(count - 1);
        for l in 0..WIDTH {
            let (dx, dy) = (zr[l] - re[j][l], zi[l] - im[j][l]);
            let d = dx * dx + dy * dy;
            let inv = 1.0 / d;
            s.sr[l] += dx * inv;
            s.si[l] -= dy * inv;
            s.nearest[l] = if d < s.nearest[l] { d } else { s.nearest[l] };
        }
    }
    s
}

/// Whether the polynomial `a` can be iterated in a batch from `z`: the lane
/// form's range conditions ([`super::lanes::in_range`]) and degree ≤
/// [`MAX_DEGREE`].
pub fn fits(a: &[f64], z: &[Complex64]) -> bool {
    z.len() <= MAX_DEGREE && super::lanes::in_range(a, z)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random polynomials of degree `n` with coefficients in [−1, 1], and
    /// their Newton-polygon starts.
    fn random(n: usize, count: usize, seed: u64) -> (Vec<Vec<f64>>, Vec<Vec<Complex64>>) {
        let mut s = sailstab_testkit::Stream::new(seed);
        let a: Vec<Vec<f64>> = (0..count)
            .map(|_| (0..=n).map(|_| s.signed()).collect())
            .collect();
        let z = a
            .iter()
            .map(|c| super::super::initial_points(&crate::poly::Poly::new(c).unwrap()))
            .collect();
        (a, z)
    }

    #[test]
    fn each_polynomial_gets_what_it_gets_alone() {
        let (a, z) = random(7, WIDTH, 5);
        let rows: Vec<&[f64]> = a.iter().map(|c| c.as_slice()).collect();
        let starts: Vec<&[Complex64]> = z.iter().map(|w| w.as_slice()).collect();
        let mut all = Batch::new(&rows, &starts).unwrap();
        let outcomes = iterate(&mut all, 50);
        for l in 0..WIDTH {
            let mut alone = Batch::new(&rows[l..=l], &starts[l..=l]).unwrap();
            assert_eq!(iterate(&mut alone, 50), vec![outcomes[l]], "lane {l}");
            assert_eq!(alone.roots(0), all.roots(l), "lane {l}");
        }
    }

    #[test]
    fn converged_approximations_are_roots() {
        let (a, z) = random(12, 5, 9);
        let rows: Vec<&[f64]> = a.iter().map(|c| c.as_slice()).collect();
        let starts: Vec<&[Complex64]> = z.iter().map(|w| w.as_slice()).collect();
        let mut b = Batch::new(&rows, &starts).unwrap();
        for (l, outcome) in iterate(&mut b, 50).into_iter().enumerate() {
            assert!(matches!(outcome, Outcome::Converged(_)), "{outcome:?}");
            let p = crate::poly::Poly::new(&a[l]).unwrap();
            for zk in b.roots(l) {
                // |p(z)| within a small multiple of its evaluation error bound.
                let (v, e) = p.eval_with_bound(zk);
                assert!(
                    v.norm() <= 64.0 * e + f64::MIN_POSITIVE,
                    "lane {l}: |p({zk})| = {}",
                    v.norm()
                );
            }
        }
    }

    #[test]
    fn shapes_that_do_not_fit_are_refused() {
        let (a, z) = random(3, 2, 1);
        let rows: Vec<&[f64]> = a.iter().map(|c| c.as_slice()).collect();
        assert!(Batch::new(&rows, &[z[0].as_slice()]).is_none());
        assert!(Batch::new(&rows[..1], &[&z[0][..2]]).is_none());
        assert!(Batch::new(&[], &[]).is_none());
    }
}
