//! The lanes' finish of the batched route ([`super::batch`]): after the
//! iteration, the approximations of sixteen polynomials stay in their SIMD
//! rows, and symmetrization ([`super::symmetrize`]), the radii
//! ([`crate::roots::inclusion`]), the shared radius of a conjugate pair, the
//! check that no two discs meet, and the output order ([`super::finish`])
//! are computed lane by lane with the scalar forms' arithmetic. Every lane
//! gets bit for bit what the scalar forms give (tested in `batch`); a lane
//! where a scalar form would take a rarer branch (two approximations
//! sharing their closest conjugate partner, coincident centres, a modulus
//! out of the normal range, discs that meet, a non-finite value) is
//! flagged, and the caller finishes it by the scalar forms.
//!
//! Rows are copied into locals around each lane loop, in the form the
//! compiler vectorises (no slices of rows indexed inside the loop).

use super::{within_in_squares, Root, PAIR_DISTANCE, REAL_SNAP};
use crate::roots::inclusion::{batch_radii, might_overlap};
use crate::simd::Points;
use crate::simd::{any, flag, select};
use crate::simd::{Batch, Row, RowMask, WIDTH};

/// The lanes' finish: radii and the position of each root in the sorted
/// output by lane, and the lanes where all of it holds (the usual case).
pub(super) struct Settled {
    radius: Points<Row>,
    rank: Points<[u64; WIDTH]>,
    pub(super) usual: RowMask,
}

/// Symmetrizes the approximations of `b` in place and computes their radii
/// and order.
pub(super) fn settle(b: &mut Batch) -> Settled {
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
pub(super) fn in_lane_order(b: &Batch, s: &Settled, l: usize) -> Vec<Root> {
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
        // (Separate rows of flags: on the stack up to degree 8.)
        let mut upper: Points<RowMask> = smallvec::smallvec![[0; WIDTH]; n];
        let mut complex: Points<RowMask> = smallvec::smallvec![[0; WIDTH]; n];
        let mut partner: Points<[u64; WIDTH]> = smallvec::smallvec![[NONE; WIDTH]; n];
        snap_real(self.re, self.im, &mut upper, &mut complex, &mut rare);
        pair_conjugates(
            self.re,
            self.im,
            &upper,
            &mut complex,
            &mut partner,
            &mut rare,
        );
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
    // Bit k: some lane has a partner for approximation k (the rows without
    // are skipped below: nothing in them would change).
    let mut paired = 0u64;
    for k in 0..n {
        let (xk, yk, uk) = (re[k], im[k], upper[k]);
        if !any(&uk) {
            continue;
        }
        let (mut best, mut pk) = ([f64::INFINITY; WIDTH], partner[k]);
        for j in 0..n {
            let (xj, yj, cj, uj) = (re[j], im[j], unpaired[j], upper[j]);
            let candidates: RowMask = std::array::from_fn(|l| uk[l] & cj[l] & !uj[l]);
            if !any(&candidates) {
                continue;
            }
            for l in 0..WIDTH {
                let candidate = candidates[l];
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
        paired |= u64::from(pk.iter().any(|&p| p != NONE)) << k;
    }
    *rare = flagged;
    let unpaired_row = |k: usize| paired & (1 << k) == 0;
    for k in 0..n {
        if unpaired_row(k) {
            continue;
        }
        for j in 0..k {
            for l in 0..WIDTH {
                rare[l] |= flag((partner[k][l] != NONE) & (partner[k][l] == partner[j][l]));
            }
        }
    }
    // Pairs are disjoint where no lane is flagged: each point changes at
    // most once, so the values read are the original ones.
    for k in 0..n {
        if unpaired_row(k) {
            continue;
        }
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
