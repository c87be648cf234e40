//! [`find_roots_batch`]: the roots of many polynomials, sixteen of one
//! degree at a time in SIMD lanes, from the iteration
//! ([`crate::aberth::batch`]) to the finished, sorted roots.
//!
//! After the iteration the approximations of a row's polynomials stay in
//! their lanes. Symmetrization, the radii, the conjugate radii, the check
//! that no two discs meet, and the order of the roots are computed lane
//! by lane with the scalar forms' arithmetic ([`super::symmetrize`],
//! [`crate::inclusion`], [`super::finish`]): every lane gets bit for bit
//! what the scalar forms give (tested). A lane where a scalar form would
//! take a rarer branch (two approximations sharing their closest conjugate
//! partner, coincident centres, a modulus out of the normal range, discs
//! that meet, a non-finite value) is finished by the scalar forms instead.

use super::{
    find_roots, finish, symmetrize, within_in_squares, Method, Points, Root, Roots, PAIR_DISTANCE,
    REAL_SNAP,
};
use crate::aberth::batch::{self, Batch, Row, RowMask, MAX_DEGREE, WIDTH};
use crate::aberth::{initial_points_into, AberthParams, Outcome, LANE_SWEEPS};
use crate::error::PolyError;
use crate::inclusion::{batch_radii, inclusion_radii, might_overlap};
use crate::lanes::{flag, select};
use crate::poly::Poly;
use num_complex::Complex64;

/// [`find_roots`] for many polynomials: the same guarantee and the same
/// contract for each, computed sixteen polynomials at a time in SIMD lanes
/// (module `aberth::batch`, one polynomial per lane, Gauss–Seidel order)
/// where polynomials share a degree ≤ 32, have p(0) ≠ 0 and start within
/// the lanes' range. Any other polynomial, and any the batch does not
/// settle, goes through [`find_roots`]. The approximations can differ from
/// [`find_roots`]'s in the last bits (another iteration order); the discs
/// are guaranteed either way.
///
/// ```
/// use sailstab_poly::{aberth::AberthParams, poly::Poly, roots::find_roots_batch};
/// let polys: Vec<Poly> = (1..=10)
///     .map(|c| Poly::new(&[1.0, 0.0, c as f64]).unwrap())
///     .collect();
/// let roots = find_roots_batch(&polys, &AberthParams::default());
/// // λ² + c: roots ±i√c.
/// for (c, r) in (1..=10).zip(&roots) {
///     let r = r.as_ref().unwrap();
///     assert!((r.roots[0].im - (c as f64).sqrt()).abs() <= r.roots[0].radius);
/// }
/// ```
pub fn find_roots_batch(polys: &[Poly], params: &AberthParams) -> Vec<Result<Roots, PolyError>> {
    // Blocks small enough for the working set (starts, approximations,
    // results) to stay in cache.
    let mut out = Vec::with_capacity(polys.len());
    for block in polys.chunks(BATCH_BLOCK) {
        out.extend(find_roots_block(block, params));
    }
    out
}

/// Polynomials per block of [`find_roots_batch`].
const BATCH_BLOCK: usize = 256;

/// A polynomial of a queue: its index and where its points begin in the
/// queue's flat buffer of starts.
type Entry = (usize, usize);

/// [`find_roots_batch`] on one block.
fn find_roots_block(polys: &[Poly], params: &AberthParams) -> Vec<Result<Roots, PolyError>> {
    Queues::new(polys).solve(polys, params)
}

/// The polynomials of a block that the lanes take, by degree, with their
/// Newton-polygon starts one after another.
struct Queues {
    starts: Vec<Complex64>,
    /// (degree, its polynomials), degrees in order of first appearance
    /// (usually one).
    by_degree: Vec<(usize, Vec<Entry>)>,
    /// The others.
    alone: Vec<usize>,
}

impl Queues {
    /// The queues of `polys`.
    fn new(polys: &[Poly]) -> Queues {
        let total = polys.iter().map(|p| p.degree()).sum();
        let mut q = Queues {
            starts: vec![Complex64::new(0.0, 0.0); total],
            by_degree: Vec::new(),
            alone: Vec::new(),
        };
        let mut offset = 0;
        for (i, p) in polys.iter().enumerate() {
            let n = p.degree();
            let z = &mut q.starts[offset..offset + n];
            let batchable = (1..=MAX_DEGREE).contains(&n) && p.coeffs()[n] != 0.0;
            if batchable {
                initial_points_into(p, z);
            }
            if batchable && batch::fits(p.coeffs(), z) {
                match q.by_degree.iter_mut().find(|(d, _)| *d == n) {
                    Some((_, group)) => group.push((i, offset)),
                    None => q.by_degree.push((n, vec![(i, offset)])),
                }
            } else {
                q.alone.push(i);
            }
            offset += n;
        }
        q
    }

    /// The roots of all of `polys`: through [`find_roots`] for those the
    /// lanes do not take or do not settle, through [`finish_chunk`] for each
    /// chunk of at most [`WIDTH`] converged ones of a degree.
    fn solve(&self, polys: &[Poly], params: &AberthParams) -> Vec<Result<Roots, PolyError>> {
        let alone = |i: usize| find_roots(&polys[i], params);
        let mut out: Vec<Option<Result<Roots, PolyError>>> = polys.iter().map(|_| None).collect();
        for &i in &self.alone {
            out[i] = Some(alone(i));
        }
        for (n, group) in &self.by_degree {
            let (settled, z, unsettled) = self.iterate(polys, *n, group, params);
            for i in unsettled {
                out[i] = Some(alone(i));
            }
            for (chunk, z) in settled.chunks(WIDTH).zip(z.chunks(WIDTH * *n)) {
                finish_chunk(polys, chunk, z, &mut out);
            }
        }
        // Every entry is filled by now; alone would be the answer anyway.
        out.into_iter()
            .enumerate()
            .map(|(i, r)| r.unwrap_or_else(|| alone(i)))
            .collect()
    }

    /// The lanes' iteration over `group` (degree n): the converged
    /// polynomials (index, sweeps) with their approximations one after
    /// another, and the others.
    fn iterate(
        &self,
        polys: &[Poly],
        n: usize,
        group: &[Entry],
        params: &AberthParams,
    ) -> (Vec<(usize, usize)>, Vec<Complex64>, Vec<usize>) {
        let a: Vec<&[f64]> = group.iter().map(|&(i, _)| polys[i].coeffs()).collect();
        let z: Vec<&[Complex64]> = group.iter().map(|&(_, o)| &self.starts[o..o + n]).collect();
        let mut settled: Vec<(usize, usize)> = Vec::with_capacity(group.len());
        let mut approximations: Vec<Complex64> = Vec::with_capacity(group.len() * n);
        let mut unsettled: Vec<usize> = Vec::new();
        let sweeps = params.max_iterations.min(LANE_SWEEPS);
        let ran = batch::iterate_queue(&a, &z, sweeps, |q, outcome, roots| match outcome {
            Outcome::Converged(sweeps) => {
                settled.push((group[q].0, sweeps));
                approximations.extend_from_slice(roots);
            }
            _ => unsettled.push(group[q].0),
        });
        if ran.is_none() {
            settled.clear();
            approximations.clear();
            unsettled = group.iter().map(|&(i, _)| i).collect();
        }
        (settled, approximations, unsettled)
    }
}

/// The finished roots of converged polynomials (index, sweeps; at most
/// [`WIDTH`], degree n) from their approximations `z` (n each, one after
/// another): in lanes where the usual case holds, by the scalar forms
/// elsewhere.
fn finish_chunk(
    polys: &[Poly],
    chunk: &[(usize, usize)],
    z: &[Complex64],
    out: &mut [Option<Result<Roots, PolyError>>],
) {
    let n = z.len() / chunk.len();
    let a: smallvec::SmallVec<[&[f64]; WIDTH]> =
        chunk.iter().map(|&(i, _)| polys[i].coeffs()).collect();
    let zs: smallvec::SmallVec<[&[Complex64]; WIDTH]> = z.chunks(n).collect();
    let finished = Batch::new(&a, &zs).map(|mut b| (settle(&mut b), b));
    for (l, &(i, sweeps)) in chunk.iter().enumerate() {
        out[i] = Some(match &finished {
            Some((settled, b)) if settled.usual[l] != 0 => Ok(Roots {
                roots: in_lane_order(b, settled, l),
                method: Method::Aberth,
                iterations: sweeps,
            }),
            _ => finish_alone(&polys[i], zs[l], sweeps),
        });
    }
}

/// What [`super::find_roots`] does after a converged iteration, from the
/// approximations `z`: symmetrize, radii, clusters, order.
fn finish_alone(p: &Poly, z: &[Complex64], sweeps: usize) -> Result<Roots, PolyError> {
    let mut z: Points<Complex64> = z.iter().copied().collect();
    symmetrize(&mut z);
    let mut r: Points<f64> = inclusion_radii(p, &z).into_iter().collect();
    finish(0, &z, &mut r, Method::Aberth, sweeps)
}

/// The lanes' finish: radii and the position of each root in the sorted
/// output by lane, and the lanes where all of it holds (the usual case).
struct Settled {
    radius: Points<Row>,
    rank: Points<[u64; WIDTH]>,
    usual: RowMask,
}

/// Symmetrizes the approximations of `b` in place and computes their radii
/// and order.
fn settle(b: &mut Batch) -> Settled {
    let n = b.degree();
    let mut s = Settled {
        radius: smallvec::smallvec![[0.0; WIDTH]; n],
        rank: smallvec::smallvec![[0; WIDTH]; n],
        usual: [u64::MAX; WIDTH],
    };
    let (re, im) = b.points_mut();
    let rare = pulp::Arch::new().dispatch(Symmetrize { re, im });
    let normal = batch_radii(b, &mut s.radius);
    let (re, im) = b.points();
    let apart = pulp::Arch::new().dispatch(Order {
        re,
        im,
        radius: &mut s.radius,
        rank: &mut s.rank,
    });
    for l in 0..WIDTH {
        s.usual[l] = !rare[l] & normal[l] & apart[l];
    }
    s
}

/// Lane `l`'s roots in their sorted order.
fn in_lane_order(b: &Batch, s: &Settled, l: usize) -> Vec<Root> {
    let (re, im) = b.points();
    let blank = Root {
        re: 0.0,
        im: 0.0,
        radius: 0.0,
        multiplicity: 1,
    };
    let mut roots = vec![blank; re.len()];
    for k in 0..re.len() {
        // Ranks are a permutation of 0..n in the usual case.
        if let Some(slot) = roots.get_mut(s.rank[k][l] as usize) {
            (slot.re, slot.im, slot.radius) = (re[k][l], im[k][l], s.radius[k][l]);
        }
    }
    roots
}

/// [`super::symmetrize`] in every lane, as a `pulp` operation; the lanes
/// where it would take a rarer branch.
struct Symmetrize<'a> {
    re: &'a mut [Row],
    im: &'a mut [Row],
}

impl pulp::WithSimd for Symmetrize<'_> {
    type Output = RowMask;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> RowMask {
        let n = self.re.len();
        let mut rare = [0; WIDTH];
        let mut flags: Points<RowMask> = smallvec::smallvec![[0; WIDTH]; 2 * n];
        let (upper, complex) = flags.split_at_mut(n);
        let mut partner: Points<[u64; WIDTH]> = smallvec::smallvec![[NONE; WIDTH]; n];
        snap_real(self.re, self.im, upper, complex, &mut rare);
        pair_conjugates(self.re, self.im, upper, complex, &mut partner, &mut rare);
        flag_coincident(self.re, self.im, &mut rare);
        rare
    }
}

/// Approximations within `REAL_SNAP` of the real axis become real; the
/// others are in the upper or the lower half-plane (flags into `upper` and
/// `complex`).
#[inline(always)]
fn snap_real(
    re: &[Row],
    im: &mut [Row],
    upper: &mut [RowMask],
    complex: &mut [RowMask],
    rare: &mut RowMask,
) {
    for k in 0..re.len() {
        for l in 0..WIDTH {
            let (x, y) = (re[k][l], im[k][l]);
            let (near, normal) = within_in_squares(y * y, x * x + y * y, REAL_SNAP);
            let zero = y == 0.0;
            rare[l] |= flag(!zero & !normal);
            let real = zero | near;
            im[k][l] = select(flag(real), 0.0, y);
            upper[k][l] = flag(!real & (y > 0.0));
            complex[k][l] = flag(!real);
        }
    }
}

/// Each upper approximation k with its closest lower j (by |z_k − conj z_j|,
/// within `PAIR_DISTANCE`): both replaced by the pair's average and its
/// conjugate. Unpaired non-real approximations (`unpaired`: at first the
/// non-real ones) become real. Lanes where two share a closest partner
/// are flagged (closest-first pairing needs the scalar form's sort there).
/// `partner` (n rows of [`NONE`]) is scratch.
#[inline(always)]
fn pair_conjugates(
    re: &mut [Row],
    im: &mut [Row],
    upper: &[RowMask],
    unpaired: &mut [RowMask],
    partner: &mut [[u64; WIDTH]],
    rare: &mut RowMask,
) {
    let n = re.len();
    // (Rows are copied into locals around each lane loop: with slices
    // indexed inside it, the loop was not vectorised.)
    let mut flagged = *rare;
    for k in 0..n {
        let (xk, yk, uk) = (re[k], im[k], upper[k]);
        let (mut best, mut pk) = ([f64::INFINITY; WIDTH], partner[k]);
        for j in 0..n {
            let (xj, yj, cj, uj) = (re[j], im[j], unpaired[j], upper[j]);
            for l in 0..WIDTH {
                let candidate = uk[l] & cj[l] & !uj[l];
                let (dx, dy) = (xk[l] - xj[l], yk[l] - -yj[l]);
                let d2 = dx * dx + dy * dy;
                let z2 = xk[l] * xk[l] + yk[l] * yk[l];
                let (near, normal) = within_in_squares(d2, z2, PAIR_DISTANCE);
                let zero = (dx == 0.0) & (dy == 0.0);
                flagged[l] |= candidate & flag(!zero & !normal);
                let better = candidate & flag((zero | near) & (d2 < best[l]));
                best[l] = select(better, d2, best[l]);
                pk[l] = select_u64(better, j as u64, pk[l]);
            }
        }
        partner[k] = pk;
    }
    *rare = flagged;
    for k in 0..n {
        for j in 0..k {
            for l in 0..WIDTH {
                rare[l] |= flag((partner[k][l] != NONE) & (partner[k][l] == partner[j][l]));
            }
        }
    }
    // Pairs are disjoint where no lane is flagged: each point changes at
    // most once, so the values read are the original ones.
    for k in 0..n {
        for j in 0..n {
            let (mut zk, mut zj) = ((re[k], im[k]), (re[j], im[j]));
            let (mut uk, mut uj) = (unpaired[k], unpaired[j]);
            for l in 0..WIDTH {
                let pair = flag(partner[k][l] == j as u64);
                let mr = (zk.0[l] + zj.0[l]) * 0.5;
                let mi = (zk.1[l] + -zj.1[l]) * 0.5;
                zk.0[l] = select(pair, mr, zk.0[l]);
                zk.1[l] = select(pair, mi, zk.1[l]);
                zj.0[l] = select(pair, mr, zj.0[l]);
                zj.1[l] = select(pair, -mi, zj.1[l]);
                uk[l] &= !pair;
                uj[l] &= !pair;
            }
            (unpaired[j], unpaired[k]) = (uj, uk);
            (re[j], im[j]) = zj;
            (re[k], im[k]) = zk;
        }
    }
    for k in 0..n {
        for l in 0..WIDTH {
            im[k][l] = select(unpaired[k][l], 0.0, im[k][l]);
        }
    }
}

/// No partner.
const NONE: u64 = u64::MAX;

/// `a` where the flag is set, `b` elsewhere.
#[inline(always)]
fn select_u64(m: u64, a: u64, b: u64) -> u64 {
    (a & m) | (b & !m)
}

/// Lanes with two equal approximations (the scalar form separates them).
#[inline(always)]
fn flag_coincident(re: &[Row], im: &[Row], rare: &mut RowMask) {
    for k in 1..re.len() {
        for j in 0..k {
            for l in 0..WIDTH {
                rare[l] |= flag((re[j][l] == re[k][l]) & (im[j][l] == im[k][l]));
            }
        }
    }
}

/// The conjugate radii, the disc check and the order, as a `pulp`
/// operation: the lanes where no two discs might meet and every value is
/// finite.
struct Order<'a> {
    re: &'a [Row],
    im: &'a [Row],
    radius: &'a mut [Row],
    rank: &'a mut [[u64; WIDTH]],
}

impl pulp::WithSimd for Order<'_> {
    type Output = RowMask;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> RowMask {
        let (re, im) = (self.re, self.im);
        share_conjugate_radii(re, im, self.radius);
        let apart = apart_and_finite(re, im, self.radius);
        rank(re, im, self.rank);
        apart
    }
}

/// Conjugates get one radius, the larger of the two (as in
/// [`super::assemble`]).
#[inline(always)]
fn share_conjugate_radii(re: &[Row], im: &[Row], radius: &mut [Row]) {
    // A radius changes only to the larger of the pair's: the order of the
    // updates does not matter. (Radii are never NaN.)
    for k in 0..re.len() {
        for j in 0..re.len() {
            let (mut rk, rj) = (radius[k], radius[j]);
            for l in 0..WIDTH {
                let conjugate =
                    (im[k][l] != 0.0) & (re[j][l] == re[k][l]) & (im[j][l] == -im[k][l]);
                let larger = if rj[l] > rk[l] { rj[l] } else { rk[l] };
                rk[l] = select(flag(conjugate), larger, rk[l]);
            }
            radius[k] = rk;
        }
    }
}

/// Lanes where no two discs might meet ([`might_overlap`]) and every
/// centre and radius is finite.
#[inline(always)]
fn apart_and_finite(re: &[Row], im: &[Row], radius: &[Row]) -> RowMask {
    let mut apart = [u64::MAX; WIDTH];
    for k in 0..re.len() {
        for l in 0..WIDTH {
            let finite = re[k][l].is_finite() & im[k][l].is_finite() & radius[k][l].is_finite();
            apart[l] &= flag(finite);
        }
        for j in k + 1..re.len() {
            for l in 0..WIDTH {
                let (dx, dy) = (re[k][l] - re[j][l], im[k][l] - im[j][l]);
                let meet = might_overlap(dx * dx + dy * dy, radius[k][l] + radius[j][l]);
                apart[l] &= flag(!meet);
            }
        }
    }
    apart
}

/// The position of each root in [`super::finish`]'s order (real part
/// descending, then imaginary part descending, by `total_cmp`): the number
/// of roots that come before it. A permutation for distinct centres.
#[inline(always)]
fn rank(re: &[Row], im: &[Row], rank: &mut [[u64; WIDTH]]) {
    let keys =
        |rows: &[Row]| -> Points<[i64; WIDTH]> { rows.iter().map(|r| r.map(total_key)).collect() };
    let (x, y) = (keys(re), keys(im));
    for (k, rk) in rank.iter_mut().enumerate() {
        let (xk, yk) = (x[k], y[k]);
        let mut count = [0u64; WIDTH];
        for (xj, yj) in x.iter().zip(&y) {
            for l in 0..WIDTH {
                let before = (xj[l] > xk[l]) | ((xj[l] == xk[l]) & (yj[l] > yk[l]));
                count[l] += u64::from(before);
            }
        }
        *rk = count;
    }
}

/// An integer that orders as `f64::total_cmp` orders the floats.
#[inline(always)]
fn total_key(x: f64) -> i64 {
    let bits = x.to_bits() as i64;
    bits ^ (((bits >> 63) as u64) >> 1) as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What the scalar forms make of each polynomial's converged iteration.
    fn scalar_finish(polys: &[Poly]) -> Vec<Option<Roots>> {
        polys
            .iter()
            .map(|p| {
                let z = crate::aberth::initial_points(p);
                let mut got = None;
                batch::iterate_queue(&[p.coeffs()], &[&z], LANE_SWEEPS, |_, o, roots| {
                    if let Outcome::Converged(s) = o {
                        got = finish_alone(p, roots, s).ok();
                    }
                });
                got
            })
            .collect()
    }

    /// Monic real polynomial with the real roots `x` and the conjugate
    /// pairs `w ± conj w` (descending coefficients).
    fn from_roots(x: &[f64], w: &[Complex64]) -> Vec<f64> {
        let mut c = vec![1.0];
        let mut times = |f: &[f64]| {
            let mut next = vec![0.0; c.len() + f.len() - 1];
            for (i, a) in c.iter().enumerate() {
                for (j, b) in f.iter().enumerate() {
                    next[i + j] += a * b;
                }
            }
            c = next;
        };
        x.iter().for_each(|x| times(&[1.0, -x]));
        w.iter()
            .for_each(|w| times(&[1.0, -2.0 * w.re, w.norm_sqr()]));
        c
    }

    /// Random polynomials, and products with double, close and near-real
    /// roots (the scalar forms' share of the lanes).
    fn mixed(count: usize) -> Vec<Poly> {
        let mut s = sailstab_testkit::Stream::new(61);
        (0..count)
            .map(|i| {
                let n = 2 + i % 7;
                let c = match i % 5 {
                    0 | 1 => (0..=n).map(|_| s.signed()).collect(),
                    2 => {
                        let x = s.signed();
                        from_roots(&[x, x, s.signed()], &[Complex64::new(s.signed(), 0.5)])
                    }
                    3 => from_roots(&[s.signed()], &[Complex64::new(s.signed(), 1e-12)]),
                    _ => {
                        let x: Vec<f64> = (0..n).map(|_| 2.0 * s.signed()).collect();
                        from_roots(&x, &[])
                    }
                };
                Poly::new(&c).unwrap()
            })
            .collect()
    }

    #[test]
    fn each_lane_finishes_as_the_scalar_forms_do() {
        let polys = mixed(500);
        let want = scalar_finish(&polys);
        let got = find_roots_batch(&polys, &AberthParams::default());
        let mut compared = 0;
        for ((p, w), g) in polys.iter().zip(&want).zip(&got) {
            if let Some(w) = w {
                assert_eq!(Some(w), g.as_ref().ok(), "{:?}", p.coeffs());
                compared += 1;
            }
        }
        assert!(compared > 450, "{compared}");
    }

    #[test]
    fn the_lanes_take_the_usual_case_and_leave_the_rest() {
        let polys: Vec<Poly> = mixed(500).into_iter().filter(|p| p.degree() == 5).collect();
        let (mut usual, mut rest) = (0, 0);
        for chunk in polys.chunks(WIDTH) {
            let a: Vec<&[f64]> = chunk.iter().map(|p| p.coeffs()).collect();
            let starts: Vec<Vec<Complex64>> =
                chunk.iter().map(crate::aberth::initial_points).collect();
            let z: Vec<&[Complex64]> = starts.iter().map(|z| z.as_slice()).collect();
            let mut approximations = vec![Vec::new(); chunk.len()];
            batch::iterate_queue(&a, &z, LANE_SWEEPS, |q, _, r| {
                approximations[q] = r.to_vec()
            });
            let z: Vec<&[Complex64]> = approximations.iter().map(|z| z.as_slice()).collect();
            let mut b = Batch::new(&a, &z).unwrap();
            let s = settle(&mut b);
            for l in 0..chunk.len() {
                if s.usual[l] != 0 {
                    usual += 1;
                } else {
                    rest += 1;
                }
            }
        }
        assert!(usual > 20 && rest > 5, "{usual} usual, {rest} not");
    }
}
