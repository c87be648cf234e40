//! Aberth's iteration on [`WIDTH`] polynomials of one degree at once.
//!
//! Lane l of every row holds polynomial l: its coefficients, its n
//! approximations and their stopping states. The approximations are
//! corrected one root index k at a time for all the polynomials together,
//! in Gauss–Seidel order (the correction of z_k uses the newest z_j, as in
//! the scalar form), with the lane form's arithmetic and stopping rules
//! ([`super::lanes::correct`]). Every vector operation then works on
//! independent polynomials: no lane idles at degree 6 and no value is
//! broadcast from one lane to the others. Lanes are independent: one
//! polynomial's approximations never enter another's arithmetic, so each
//! polynomial's result is what it would be alone (tested).
//!
//! The polynomials form a queue ([`iterate_queue`]): at the end of each
//! sweep a lane whose polynomial has finished takes the next one, so that
//! no lane waits for the slowest polynomial of its row.

use super::lanes::{correct, Nudge, Outcome, Reciprocals};
use crate::poly::{gamma, UNIT_ROUNDOFF};
use crate::simd::{
    all, flag, horner_fused, select, Batch, Points, Row, RowMask, MAX_DEGREE, WIDTH,
};
use num_complex::Complex64;

/// Runs the iteration on the queue of polynomials `a[i]` (descending
/// coefficients, one degree n ≤ [`MAX_DEGREE`] for all) from the starts
/// `z[i]`, [`WIDTH`] at a time: whenever a lane's polynomial has finished,
/// at the end of a sweep, the next one in the queue takes its lane. Each
/// polynomial gets at most `max_sweeps` sweeps and the stopping rules of the
/// lane form; `finished(i, outcome, approximations)` is called once for
/// each. A polynomial whose approximations or values leave the safe range
/// stops with [`Outcome::OutOfRange`] (its approximations are then of no
/// use). `None`, and no call, if the shapes do not fit.
pub fn iterate_queue(
    a: &[&[f64]],
    z: &[&[Complex64]],
    max_sweeps: usize,
    finished: impl FnMut(usize, Outcome, &[Complex64]),
) -> Option<()> {
    let n = z.first()?.len();
    let fits = (1..=MAX_DEGREE).contains(&n)
        && a.len() == z.len()
        && a.iter().all(|c| c.len() == n + 1)
        && z.iter().all(|w| w.len() == n);
    if !fits {
        return None;
    }
    pulp::Arch::new().dispatch(Queue {
        a,
        z,
        max_sweeps,
        finished,
    });
    Some(())
}

struct Queue<'a, F> {
    a: &'a [&'a [f64]],
    z: &'a [&'a [Complex64]],
    max_sweeps: usize,
    finished: F,
}

impl<F: FnMut(usize, Outcome, &[Complex64])> pulp::WithSimd for Queue<'_, F> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        queue_inline(self.a, self.z, self.max_sweeps, self.finished)
    }
}

/// The lanes' state: which polynomial each holds, its sweeps so far, its
/// stopping flags.
struct Lanes {
    owner: [usize; WIDTH],
    sweeps: [usize; WIDTH],
    /// Lanes with nothing (more) to do.
    retired: RowMask,
    failed: RowMask,
    done: [RowMask; MAX_DEGREE],
}

#[inline(always)]
fn queue_inline(
    a: &[&[f64]],
    z: &[&[Complex64]],
    max_sweeps: usize,
    mut finished: impl FnMut(usize, Outcome, &[Complex64]),
) {
    let first = a.len().min(WIDTH);
    let Some(mut batch) = Batch::new(&a[..first], &z[..first]) else {
        return;
    };
    let n = batch.degree();
    let mut lanes = Lanes {
        owner: std::array::from_fn(|l| l),
        sweeps: [0; WIDTH],
        retired: std::array::from_fn(|l| flag(l >= first)),
        failed: [0; WIDTH],
        done: [[0; WIDTH]; MAX_DEGREE],
    };
    let mut next = first;
    let scale = gamma(4 * n + 4) * (1.0 + 4.0 * UNIT_ROUNDOFF);
    let mut roots: Points<Complex64> = smallvec::smallvec![Complex64::new(0.0, 0.0); n];
    while !all(&lanes.retired) {
        sweep(&mut batch, &mut lanes, scale);
        for l in 0..WIDTH {
            let Some(outcome) = lane_outcome(&mut lanes, n, l, max_sweeps) else {
                continue;
            };
            let (re, im) = batch.points();
            for (k, r) in roots.iter_mut().enumerate() {
                *r = Complex64::new(re[k][l], im[k][l]);
            }
            finished(lanes.owner[l], outcome, &roots);
            if next < a.len() {
                batch.load(l, a[next], z[next]);
                lanes.owner[l] = next;
                lanes.sweeps[l] = 0;
                lanes.failed[l] = 0;
                for d in &mut lanes.done[..n] {
                    d[l] = 0;
                }
                next += 1;
            } else {
                lanes.retired[l] = u64::MAX;
            }
        }
    }
}

/// One Gauss–Seidel sweep over the root indices of every lane still at work.
#[inline(always)]
fn sweep(batch: &mut Batch, lanes: &mut Lanes, scale: f64) {
    let n = batch.degree();
    let (a, re, im) = batch.parts_mut();
    for k in 0..n {
        let stop = or(&lanes.done[k], &lanes.retired);
        if all(&stop) {
            continue;
        }
        let (zr, zi) = (re[k], im[k]);
        let h = horner_fused(a, &zr, &zi);
        let s = reciprocal_sum(re, im, k, (&zr, &zi));
        let c = correct(&h, &s, scale, (&zr, &zi), &nudge(k));
        for l in 0..WIDTH {
            let keep = stop[l] | c.below[l];
            re[k][l] = select(keep, zr[l], c.re[l]);
            im[k][l] = select(keep, zi[l], c.im[l]);
            lanes.failed[l] |= !(keep | c.safe[l]);
            lanes.done[k][l] = keep | c.stopped[l];
        }
    }
}

/// How lane `l`'s polynomial ended after the sweep just made, if it did:
/// out of range, every approximation stopped, or out of sweeps.
#[inline(always)]
fn lane_outcome(lanes: &mut Lanes, n: usize, l: usize, max_sweeps: usize) -> Option<Outcome> {
    if lanes.retired[l] != 0 {
        return None;
    }
    lanes.sweeps[l] += 1;
    let stopped = lanes.done[..n].iter().all(|d| d[l] != 0);
    if lanes.failed[l] != 0 {
        Some(Outcome::OutOfRange)
    } else if stopped {
        Some(Outcome::Converged(lanes.sweeps[l]))
    } else if lanes.sweeps[l] >= max_sweeps {
        Some(Outcome::NoConvergence)
    } else {
        None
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
            let d1 = dx1.mul_add(dx1, dy1 * dy1);
            let d2 = dx2.mul_add(dx2, dy2 * dy2);
            let inv = 1.0 / (d1 * d2);
            s.sr[l] = dx1.mul_add(d2, dx2 * d1).mul_add(inv, s.sr[l]);
            s.si[l] = (-dy1.mul_add(d2, dy2 * d1)).mul_add(inv, s.si[l]);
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

/// [`fits`] for polynomials `a[i]` of one degree n ≤ [`MAX_DEGREE`] with
/// their starts one after another in `z` (n each), [`WIDTH`] at a time in
/// lanes with the arithmetic of [`super::lanes::in_range`], so that each
/// answer is [`fits`]'s (tested).
pub fn fits_all(a: &[&[f64]], z: &[Complex64]) -> Vec<bool> {
    let n = z.len() / a.len().max(1);
    let fits_shape = (1..=MAX_DEGREE).contains(&n)
        && z.len() == n * a.len()
        && a.iter().all(|c| c.len() == n + 1);
    if !fits_shape {
        return a
            .iter()
            .zip(z.chunks(n.max(1)))
            .map(|(c, w)| fits(c, w))
            .collect();
    }
    let mut out = Vec::with_capacity(a.len());
    for (a, z) in a.chunks(WIDTH).zip(z.chunks(WIDTH * n)) {
        let ok = pulp::Arch::new().dispatch(InRange { a, z, n });
        out.extend(ok[..a.len()].iter().map(|&m| m != 0));
    }
    out
}

/// [`super::lanes::in_range`] on up to [`WIDTH`] polynomials of degree n
/// in lanes, as a `pulp` operation.
struct InRange<'a> {
    a: &'a [&'a [f64]],
    z: &'a [Complex64],
    n: usize,
}

impl pulp::WithSimd for InRange<'_> {
    type Output = RowMask;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> RowMask {
        let (a, z, n) = (self.a, self.z, self.n);
        // Lane l holds polynomial l (unused lanes repeat polynomial 0).
        let src = |l: usize| if l < a.len() { l } else { 0 };
        let mut ok = [u64::MAX; WIDTH];
        let mut r2_max = [0.0; WIDTH];
        for k in 0..n {
            let zk: Row = std::array::from_fn(|l| z[src(l) * n + k].re);
            let wk: Row = std::array::from_fn(|l| z[src(l) * n + k].im);
            for l in 0..WIDTH {
                let r2 = zk[l] * zk[l] + wk[l] * wk[l];
                ok[l] &= flag((1e-120..=1e120).contains(&r2));
                // (A NaN r2 has failed the range already.)
                r2_max[l] = if r2 > r2_max[l] { r2 } else { r2_max[l] };
            }
        }
        let mut big = [0.0; WIDTH];
        for l in 0..WIDTH {
            let r = r2_max[l].sqrt();
            big[l] = 4.0 * if r > 1.0 { r } else { 1.0 };
        }
        // Coefficient i (descending) by lane.
        let coefficient = |i: usize| -> Row { std::array::from_fn(|l| a[src(l)][i]) };
        let mut sum = [0.0; WIDTH];
        for i in 0..=n {
            let c = coefficient(i);
            for l in 0..WIDTH {
                sum[l] = sum[l] * big[l] + c[l].abs();
            }
        }
        for l in 0..WIDTH {
            ok[l] &= flag(sum[l] <= 1e140);
        }
        ok
    }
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

    /// Every finished polynomial of the queue: index, outcome, approximations.
    fn run(a: &[Vec<f64>], z: &[Vec<Complex64>]) -> Vec<(usize, Outcome, Vec<Complex64>)> {
        let rows: Vec<&[f64]> = a.iter().map(|c| c.as_slice()).collect();
        let starts: Vec<&[Complex64]> = z.iter().map(|w| w.as_slice()).collect();
        let mut out = Vec::new();
        iterate_queue(&rows, &starts, 50, |i, o, r| out.push((i, o, r.to_vec()))).unwrap();
        out.sort_by_key(|x| x.0);
        out
    }

    #[test]
    fn each_polynomial_gets_what_it_gets_alone() {
        // More than two batches' worth: lanes are refilled as they finish.
        let (a, z) = random(7, 2 * WIDTH + 5, 5);
        let all = run(&a, &z);
        assert_eq!(
            all.iter().map(|x| x.0).collect::<Vec<_>>(),
            (0..a.len()).collect::<Vec<_>>()
        );
        for (i, got) in all.iter().enumerate() {
            let alone = run(&a[i..=i], &z[i..=i]);
            assert_eq!((alone[0].1, &alone[0].2), (got.1, &got.2), "polynomial {i}");
        }
    }

    #[test]
    fn converged_approximations_are_roots() {
        let (a, z) = random(12, 5, 9);
        for (i, outcome, roots) in run(&a, &z) {
            assert!(matches!(outcome, Outcome::Converged(_)), "{outcome:?}");
            let p = crate::poly::Poly::new(&a[i]).unwrap();
            for zk in roots {
                // |p(z)| within a small multiple of its evaluation error bound.
                let (v, e) = p.eval_with_bound(zk);
                assert!(
                    v.norm() <= 64.0 * e + f64::MIN_POSITIVE,
                    "{i}: |p({zk})| = {}",
                    v.norm()
                );
            }
        }
    }

    #[test]
    fn fits_all_answers_as_fits_does() {
        // Starts in and out of range, and Horner sums on either side of
        // 1e140, over more than one chunk of lanes.
        let (mut a, mut z) = random(5, 3 * WIDTH + 3, 17);
        for (i, (c, w)) in a.iter_mut().zip(&mut z).enumerate() {
            match i % 5 {
                1 => c[1] = 1e150,
                2 => w[3] = Complex64::new(1e-70, 0.0),
                3 => w[0] = Complex64::new(0.0, 2e60),
                4 => w[2] = Complex64::new(f64::NAN, 0.0),
                _ => {}
            }
        }
        let rows: Vec<&[f64]> = a.iter().map(|c| c.as_slice()).collect();
        let flat: Vec<Complex64> = z.concat();
        let each: Vec<bool> = a.iter().zip(&z).map(|(c, w)| fits(c, w)).collect();
        assert_eq!(fits_all(&rows, &flat), each);
        // Only the unchanged fifth fits.
        assert_eq!(each.iter().filter(|&&f| f).count(), a.len().div_ceil(5));
    }

    #[test]
    fn a_refilled_batch_is_a_new_one() {
        let (a, z) = random(4, WIDTH + 3, 21);
        let rows: Vec<&[f64]> = a.iter().map(|c| c.as_slice()).collect();
        let starts: Vec<&[Complex64]> = z.iter().map(|w| w.as_slice()).collect();
        let mut b = Batch::new(&rows[..WIDTH], &starts[..WIDTH]).unwrap();
        assert!(b.refill(&rows[WIDTH..], &starts[WIDTH..]));
        let fresh = Batch::new(&rows[WIDTH..], &starts[WIDTH..]).unwrap();
        assert_eq!(
            (b.coefficients(), b.points()),
            (fresh.coefficients(), fresh.points())
        );
        // Another degree, or nothing, leaves the batch as it is.
        let (a5, z5) = random(5, 2, 22);
        assert!(!b.refill(&[a5[0].as_slice()], &[z5[0].as_slice()]));
        assert!(!b.refill(&[], &[]));
        assert_eq!(
            (b.coefficients(), b.points()),
            (fresh.coefficients(), fresh.points())
        );
    }

    #[test]
    fn shapes_that_do_not_fit_are_refused() {
        let (a, z) = random(3, 2, 1);
        let rows: Vec<&[f64]> = a.iter().map(|c| c.as_slice()).collect();
        assert!(Batch::new(&rows, &[z[0].as_slice()]).is_none());
        assert!(Batch::new(&rows[..1], &[&z[0][..2]]).is_none());
        assert!(Batch::new(&[], &[]).is_none());
        assert!(iterate_queue(&rows, &[z[0].as_slice()], 50, |_, _, _| {}).is_none());
    }
}
