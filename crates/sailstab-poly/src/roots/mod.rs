//! All roots of a real polynomial, each with a guaranteed inclusion radius,
//! exact conjugate symmetry, exactly real isolated real roots, and clusters
//! (multiple roots) reported as one entry with their multiplicity.
//!
//! The route, as [`find_roots`] takes it with [`Kernel::Reference`] (read
//! it first; [`RootParams`] selects it):
//! 1. exact zero roots split off, then starting points on circles from the
//!    Newton polygon of the coefficient moduli (`starts.rs`);
//! 2. Aberth's iteration, one approximation at a time in Gauss–Seidel
//!    order (`aberth/scalar.rs`; [`aberth`] has the correction's formula),
//!    with the companion matrix's eigenvalues as the fallback
//!    ([`companion`]);
//! 3. conjugate symmetry made exact, Weierstrass–Gerschgorin radii
//!    ([`inclusion::reference_radii`]), overlapping discs merged into
//!    clusters, and the check that each disc is isolated (`finish`).
//!
//! [`Kernel::Auto`] (the default) runs steps 2 and 3 in SIMD lanes where
//! they apply (`aberth/lanes.rs`, [`inclusion::inclusion_radii`]), and
//! [`find_roots_batch`] sixteen polynomials of one degree at a time
//! (`batch.rs`, `aberth/batch.rs`, `settle.rs`). [`approximate_roots_from`]
//! gives approximations without radii from warm starts (`newton.rs`). The
//! kernels' roots hold each other's discs and give the same verdicts on
//! every test polynomial (`tests/roots.rs`).

use crate::error::PolyError;
use aberth::{aberth_from, initial_points, separate_coincident};
use companion::companion_roots;
use inclusion::{components, inclusion_radii};

pub mod aberth;
mod batch;
pub mod companion;
pub mod inclusion;
mod newton;
mod params;
mod settle;
mod starts;
use crate::poly::{abs, Poly};
pub use batch::find_roots_batch;
use num_complex::Complex64;
pub use params::{Kernel, RootParams};

/// A root, or a cluster of `multiplicity` roots, of a polynomial: the disc of
/// `radius` about (re, im) holds exactly `multiplicity` roots (guaranteed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    pub re: f64,
    pub im: f64,
    pub radius: f64,
    pub multiplicity: usize,
}

impl Root {
    pub fn value(&self) -> Complex64 {
        Complex64::new(self.re, self.im)
    }
}

/// Which method produced the approximations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    Aberth,
    /// Aberth did not converge; the companion eigenvalues were used.
    CompanionFallback,
}

/// The roots of a polynomial and how they were found.
#[derive(Debug, Clone, PartialEq)]
pub struct Roots {
    /// Roots and clusters, sorted by real part descending, then imaginary part
    /// descending. Multiplicities add up to the degree.
    pub roots: Vec<Root>,
    pub method: Method,
    /// Aberth sweeps (0 for the fallback).
    pub iterations: usize,
}

impl Roots {
    /// The largest real part over all discs: max(re + radius). An upper bound
    /// on the spectral abscissa max Re λ.
    pub fn spectral_abscissa_bound(&self) -> f64 {
        self.roots
            .iter()
            .map(|r| r.re + r.radius)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The spectral abscissa estimate max re, with its radius.
    pub fn spectral_abscissa(&self) -> (f64, f64) {
        self.roots
            .iter()
            .max_by(|a, b| a.re.total_cmp(&b.re))
            .map(|r| (r.re, r.radius))
            .unwrap_or((f64::NEG_INFINITY, 0.0))
    }

    /// The root or cluster whose centre is nearest `z` (`None` only for no
    /// roots).
    pub fn nearest(&self, z: Complex64) -> Option<&Root> {
        self.roots
            .iter()
            .min_by(|a, b| (a.value() - z).norm().total_cmp(&(b.value() - z).norm()))
    }
}

impl Poly {
    /// All roots with guaranteed radii: [`find_roots`] with default settings.
    ///
    /// ```
    /// use sailstab_poly::poly::Poly;
    /// // λ² + 2λ + 5 = (λ + 1)² + 4: roots −1 ± 2i.
    /// let r = Poly::new(&[1.0, 2.0, 5.0]).unwrap().roots().unwrap();
    /// assert_eq!(r.roots.len(), 2);
    /// assert_eq!(r.roots[0].im, -r.roots[1].im);          // exact conjugates
    /// assert!((r.roots[0].re + 1.0).abs() <= r.roots[0].radius.max(1e-15));
    /// ```
    pub fn roots(&self) -> Result<Roots, PolyError> {
        find_roots(self, &RootParams::default())
    }
}

/// All roots of `p`. Exact zero roots (trailing zero coefficients) are split
/// off first and reported with radius 0.
pub fn find_roots(p: &Poly, params: &RootParams) -> Result<Roots, PolyError> {
    find_roots_from(p, None, params)
}

/// [`find_roots`] with Aberth started from `start` (the roots of a nearby
/// polynomial, one per root counted with multiplicity, exact zero roots
/// excluded) instead of the Newton-polygon points: along a fine sweep this
/// needs one or two sweeps instead of four to six. The guarantee is the same.
pub fn find_roots_from(
    p: &Poly,
    start: Option<&[Complex64]>,
    params: &RootParams,
) -> Result<Roots, PolyError> {
    let (q, zeros) = deflate(p)?;
    let q = q.as_ref();
    let (z, method, iterations) = approximations(q, start, params)?;
    let mut r = match params.kernel {
        Kernel::Reference => inclusion::reference_radii(q, &z),
        Kernel::Auto => inclusion_radii(q, &z),
    };
    inclusion::widen_for_errors(q, &z, &mut r, params.tight_radii);
    let mut roots = finish(q, zeros, &z, &mut r, method, iterations)?;
    if zeros > 0
        && p.errors()
            .is_some_and(|e| e[e.len() - zeros..].iter().any(|&x| x > 0.0))
    {
        // Zero coefficients with errors: the zero roots are not exact, and
        // nothing here bounds them.
        for root in &mut roots.roots {
            if root.re == 0.0 && root.im == 0.0 {
                root.radius = f64::INFINITY;
            }
        }
    }
    Ok(roots)
}

/// The roots from `zeros` exact zero roots and the symmetric, distinct
/// approximations `z` of the others with their radii `r`.
fn finish(
    p: &Poly,
    zeros: usize,
    z: &[Complex64],
    r: &mut [f64],
    method: Method,
    iterations: usize,
) -> Result<Roots, PolyError> {
    let mut out = Vec::with_capacity(z.len() + 1);
    if zeros > 0 {
        out.push(Root {
            re: 0.0,
            im: 0.0,
            radius: 0.0,
            multiplicity: zeros,
        });
    }
    if !z.is_empty() {
        assemble(p, z, r, &mut out);
        if zeros > 0 {
            merge_zero_roots(&mut out);
        }
    }
    // A non-finite centre or radius voids the guarantee: the coefficients span
    // more than double precision can evaluate (overflow in |z|ⁿ).
    if out
        .iter()
        .any(|r| !(r.re.is_finite() && r.im.is_finite() && r.radius.is_finite()))
    {
        return Err(PolyError::OutOfRange);
    }
    out.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    Ok(Roots {
        roots: out,
        method,
        iterations,
    })
}

/// p without its exact zero roots (trailing zero coefficients), and how
/// many there were.
fn deflate(p: &Poly) -> Result<(std::borrow::Cow<'_, Poly>, usize), PolyError> {
    let c = p.coeffs();
    let zeros = c.iter().rev().take_while(|&&x| x == 0.0).count();
    if zeros == 0 {
        return Ok((std::borrow::Cow::Borrowed(p), 0));
    }
    let kept = &c[..c.len() - zeros];
    let q = match p.errors() {
        Some(e) => Poly::with_errors(kept, &e[..kept.len()])?,
        None => Poly::new(kept)?,
    };
    Ok((std::borrow::Cow::Owned(q), zeros))
}

/// Converged, conjugate-symmetric approximations of the roots of `q`
/// (q(0) ≠ 0): Aberth from `start` or the Newton polygon, the companion
/// eigenvalues (polished) if Aberth does not converge.
fn approximations(
    q: &Poly,
    start: Option<&[Complex64]>,
    params: &RootParams,
) -> Result<(Vec<Complex64>, Method, usize), PolyError> {
    if q.degree() == 0 {
        return Ok((Vec::new(), Method::Aberth, 0));
    }
    let z0 = match start {
        Some(s) if s.len() == q.degree() => s.to_vec(),
        _ => initial_points(q),
    };
    let (mut z, method, iterations) = match aberth_from(q, z0, params) {
        Ok(r) => (r.roots, Method::Aberth, r.iterations),
        Err(_) => (companion_roots(q)?, Method::CompanionFallback, 0),
    };
    // Aberth stops each root where |p| is below its evaluation error bound
    // or the correction is at rounding level: a Newton step cannot improve
    // on that. Only the companion fallback needs it.
    if method == Method::CompanionFallback {
        polish(q, &mut z);
    }
    symmetrize(&mut z);
    Ok((z, method, iterations))
}

/// The approximations alone, one per root with multiplicity (exact zero
/// roots as exact zeros), conjugate pairs exact and near-real roots real,
/// without inclusion radii or clusters: for sweeps whose output carries no
/// radii (`sailstab table`), at a fraction of the cost. A multiple root comes
/// back as nearby approximations (about u^{1/m} apart) rather than one
/// cluster centre; [`find_roots_from`] is the guaranteed route.
///
/// With a warm `start` (one point per root, conjugate-symmetric, as a
/// sweep's predictions are), Newton's iteration runs on one member of each
/// pair and on each real start alone, and its result is kept, in the order
/// of `start`, when its inclusion discs prove it is every root once
/// (`newton.rs`); otherwise, and without a start, Aberth's iteration runs.
///
/// ```
/// use sailstab_poly::{poly::Poly, roots::{RootParams, approximate_roots_from}};
/// let z = approximate_roots_from(&Poly::new(&[1.0, 0.0, 4.0, 0.0]).unwrap(), None, &RootParams::default()).unwrap();
/// assert_eq!(z.len(), 3);
/// assert!(z.iter().any(|r| *r == num_complex::Complex64::new(0.0, 0.0)));
///
/// // A warm start: the roots come back in the order of the start.
/// use num_complex::Complex64;
/// let p = Poly::new(&[1.0, 1.0, 4.0]).unwrap(); // z² + z + 4 = 0: z = −½ ± i√15/2
/// let start = [Complex64::new(-0.5, -1.9), Complex64::new(-0.5, 1.9)];
/// let w = approximate_roots_from(&p, Some(&start), &RootParams::default()).unwrap();
/// assert_eq!(w[0], w[1].conj());
/// assert!((w[1] - Complex64::new(-0.5, 15f64.sqrt() / 2.0)).norm() < 1e-15);
/// ```
pub fn approximate_roots_from(
    p: &Poly,
    start: Option<&[Complex64]>,
    params: &RootParams,
) -> Result<Vec<Complex64>, PolyError> {
    let (q, zeros) = deflate(p)?;
    let q = q.as_ref();
    // Warm starts cover every root, the exact zeros included: with zeros
    // split off they no longer match, so start afresh.
    let start = if zeros == 0 { start } else { None };
    let warm = start.and_then(|s| newton::newton_from(q, s));
    let mut z = match warm {
        Some(z) => z,
        None => approximations(q, start, params)?.0,
    };
    if z.iter().any(|r| !(r.re.is_finite() && r.im.is_finite())) {
        return Err(PolyError::OutOfRange);
    }
    z.extend(std::iter::repeat_n(Complex64::new(0.0, 0.0), zeros));
    Ok(z)
}

/// The exact zero roots (first entry, radius 0) join a disc of the other
/// roots that contains 0: that disc then holds them too, and the guarantee
/// "exactly `multiplicity` roots in the disc" must count them.
fn merge_zero_roots(out: &mut Vec<Root>) {
    let Some(first) = out.first().copied() else {
        return;
    };
    if !(first.re == 0.0 && first.im == 0.0 && first.radius == 0.0) {
        return;
    }
    let covering = out[1..]
        .iter()
        .position(|r| abs(r.value()) <= r.radius)
        .map(|i| i + 1);
    if let Some(i) = covering {
        out[i].multiplicity += first.multiplicity;
        out.remove(0);
    }
}

/// One Newton step per approximation, kept where it lowers |p|.
fn polish(p: &Poly, z: &mut [Complex64]) {
    for zk in z.iter_mut() {
        let (v, dp) = p.eval_with_derivative(*zk);
        let next = *zk - v / dp;
        if next.re.is_finite()
            && next.im.is_finite()
            && p.eval_with_derivative(next).0.norm_sqr() < v.norm_sqr()
        {
            *zk = next;
        }
    }
}

/// Relative size of Im z below which an approximation is taken as real.
const REAL_SNAP: f64 = 1e-10;

/// Largest relative distance |z_k − conj(z_j)| / |z_k| at which two
/// approximations are taken as one conjugate pair.
const PAIR_DISTANCE: f64 = 1e-2;

/// Makes the approximations conjugate-symmetric: those with
/// |Im z| ≤ `REAL_SNAP`·|z| become real; the others are matched with their
/// conjugate partners, closest pairs first, and replaced by the pair's
/// average; one left without a partner becomes real. This never
/// weakens the guarantee, which holds for any distinct centres: a wrong snap
/// only shows as overlapping discs, i.e. a cluster.
fn symmetrize(z: &mut [Complex64]) {
    let n = z.len();
    let mut paired: smallvec::SmallVec<[bool; crate::simd::MAX_DEGREE]> =
        smallvec::smallvec![false; n];
    let (mut upper, mut lower) = (Indices::new(), Indices::new());
    for (k, zk) in z.iter_mut().enumerate() {
        if within(Complex64::new(0.0, zk.im), *zk, REAL_SNAP) {
            zk.im = 0.0;
            paired[k] = true;
        } else if zk.im > 0.0 {
            upper.push(k);
        } else {
            lower.push(k);
        }
    }
    // Pair closest first (an index-order greedy pairing can join an
    // approximation of a clustered real root with a distant complex root),
    // and only partners within PAIR_DISTANCE of each other's conjugate.
    // When no two upper approximations share their closest lower partner,
    // closest-first pairing pairs exactly those (the closest remaining
    // candidate is always someone's closest): no sort needed.
    let mut closest: smallvec::SmallVec<[(f64, usize, usize); 16]> = smallvec::SmallVec::new();
    let mut shared = false;
    for &k in &upper {
        let mut best = (f64::INFINITY, usize::MAX);
        for &j in &lower {
            let d = z[k] - z[j].conj();
            let d2 = d.norm_sqr();
            if d2 < best.0 && within(d, z[k], PAIR_DISTANCE) {
                best = (d2, j);
            }
        }
        if best.1 != usize::MAX {
            shared |= closest.iter().any(|c| c.2 == best.1);
            closest.push((best.0, k, best.1));
        }
    }
    if shared {
        closest = all_pairs_closest_first(z, &upper, &lower);
    }
    pair_up(z, &mut paired, &closest);
    // A non-real approximation left without a partner cannot be one of a
    // conjugate pair of roots: make it real too.
    for (zk, &paired) in z.iter_mut().zip(paired.iter()) {
        zk.im = if paired { zk.im } else { 0.0 };
    }
    // Distinct centres are needed; separate exact duplicates by a few ulps.
    separate_coincident(z, |_, zk| {
        let shift = 4.0 * f64::EPSILON * zk.re.abs().max(f64::MIN_POSITIVE);
        Complex64::new(zk.re + shift, zk.im)
    });
}

/// Every candidate pair (upper k, lower j) within `PAIR_DISTANCE`, closest
/// first.
fn all_pairs_closest_first(
    z: &[Complex64],
    upper: &[usize],
    lower: &[usize],
) -> smallvec::SmallVec<[(f64, usize, usize); 16]> {
    let mut all: smallvec::SmallVec<[(f64, usize, usize); 16]> = smallvec::SmallVec::new();
    for &k in upper {
        for &j in lower {
            let d = z[k] - z[j].conj();
            if within(d, z[k], PAIR_DISTANCE) {
                all.push((d.norm_sqr(), k, j));
            }
        }
    }
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    all
}

/// Replaces each candidate pair (_, k, j) in order whose members are both
/// still unpaired by its average and the conjugate.
fn pair_up(z: &mut [Complex64], paired: &mut [bool], pairs: &[(f64, usize, usize)]) {
    for &(_, k, j) in pairs {
        if paired[k] || paired[j] {
            continue;
        }
        let m = (z[k] + z[j].conj()) * 0.5;
        z[k] = m;
        z[j] = m.conj();
        paired[k] = true;
        paired[j] = true;
    }
}

/// Approximation indices (upper or lower half-plane).
type Indices = smallvec::SmallVec<[usize; crate::simd::MAX_DEGREE]>;

/// |d| ≤ rel·|z|, compared in squares where they are normal numbers (no
/// square roots), with overflow-safe moduli otherwise.
#[inline]
fn within(d: Complex64, z: Complex64, rel: f64) -> bool {
    if d.re == 0.0 && d.im == 0.0 {
        return true;
    }
    match within_in_squares(d.norm_sqr(), z.norm_sqr(), rel) {
        (w, true) => w,
        (_, false) => abs(d) <= rel * abs(z),
    }
}

/// [`within`] from the squared moduli d2 of d and z2 of z, and whether both
/// are normal numbers (else the answer is void and the moduli decide).
#[inline(always)]
fn within_in_squares(d2: f64, z2: f64, rel: f64) -> (bool, bool) {
    let normal = (1e-290..1e290).contains(&d2) & (1e-290..1e290).contains(&z2);
    (d2 <= rel * rel * z2, normal)
}

/// Radii and clusters for symmetric, distinct approximations `z` with the
/// radii `r`, appended to `out`.
fn assemble(p: &Poly, z: &[Complex64], r: &mut [f64], out: &mut Vec<Root>) {
    // Conjugates get one radius, the larger of the two computed.
    for k in 0..z.len() {
        if z[k].im > 0.0 {
            if let Some(j) = (0..z.len()).find(|&j| z[j] == z[k].conj()) {
                let m = r[k].max(r[j]);
                r[k] = m;
                r[j] = m;
            }
        }
    }
    let (label, count) = components(z, r);
    if count == z.len() {
        // No two discs meet: every root is simple.
        out.extend(z.iter().zip(r.iter()).map(|(zk, &rk)| Root {
            re: zk.re,
            im: zk.im,
            radius: rk,
            multiplicity: 1,
        }));
        return;
    }
    for c in 0..count {
        out.push(cluster(p, z, r, |k| label[k] == c));
    }
}

/// The root or cluster formed by the approximations k with `member(k)`:
/// a cluster of m is centred where p^{(m−1)} vanishes nearest the mean of
/// its approximations ([`cluster_centre`]), its radius the smallest about
/// that centre that holds every member's disc (so it holds the m roots).
fn cluster(p: &Poly, z: &[Complex64], r: &[f64], member: impl Fn(usize) -> bool) -> Root {
    let members = || (0..z.len()).filter(|&k| member(k));
    let m = members().count();
    if m == 1 {
        let k = members().next().unwrap_or(0);
        return Root {
            re: z[k].re,
            im: z[k].im,
            radius: r[k],
            multiplicity: 1,
        };
    }
    let centre = members().map(|k| z[k]).sum::<Complex64>() / m as f64;
    let symmetric = members().all(|k| members().any(|j| z[j] == z[k].conj()));
    let centre = if symmetric {
        Complex64::new(centre.re, 0.0)
    } else {
        centre
    };
    let reach = members()
        .map(|k| abs(z[k] - centre) + r[k])
        .fold(0.0, f64::max);
    let centre = cluster_centre(p, m, centre, reach);
    let radius = members()
        .map(|k| abs(z[k] - centre) + r[k])
        .fold(0.0, f64::max);
    Root {
        re: centre.re,
        im: centre.im,
        radius: radius * (1.0 + 4.0 * f64::EPSILON),
        multiplicity: m,
    }
}

/// The centre of a cluster of m approximations: at an m-fold root of p the
/// (m−1)-th derivative has a simple root, which Newton's method finds to
/// rounding from the approximations' mean (they scatter about the root by
/// about u^{1/m}). The mean itself where Newton leaves the cluster's disc
/// (`reach` about the mean) or does not settle; a real mean stays real.
fn cluster_centre(p: &Poly, m: usize, mean: Complex64, reach: f64) -> Complex64 {
    let a = p.coeffs();
    let n = a.len() - 1;
    // Descending coefficients of p^{(m−1)}: a_i (n−i)!/(n−i−m+1)!.
    let d: Vec<f64> = a[..=n + 1 - m]
        .iter()
        .enumerate()
        .map(|(i, &c)| ((n + 2 - m - i)..=(n - i)).fold(c, |acc, f| acc * f as f64))
        .collect();
    let real = mean.im == 0.0;
    let mut c = mean;
    for _ in 0..50 {
        let (v, dv) = d.iter().fold(
            (Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0)),
            |(v, dv), &x| (v * c + x, dv * c + v),
        );
        if dv == Complex64::new(0.0, 0.0) || !dv.is_finite() {
            return mean;
        }
        let step = v / dv;
        c -= step;
        if real {
            c.im = 0.0;
        }
        let off = abs(c - mean);
        if off.is_nan() || off > reach {
            return mean;
        }
        if abs(step) <= 4.0 * f64::EPSILON * abs(c) {
            return c;
        }
    }
    mean
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_roots_inside_another_disc_are_counted_there() {
        let zero = Root {
            re: 0.0,
            im: 0.0,
            radius: 0.0,
            multiplicity: 2,
        };
        let wide = Root {
            re: 0.5,
            im: 0.0,
            radius: 1.0,
            multiplicity: 3,
        };
        let far = Root {
            re: 5.0,
            im: 0.0,
            radius: 0.1,
            multiplicity: 1,
        };
        let mut out = vec![zero, far, wide];
        merge_zero_roots(&mut out);
        assert_eq!(out.len(), 2);
        assert_eq!(out[1].multiplicity, 5);
        let mut apart = vec![zero, far];
        merge_zero_roots(&mut apart);
        assert_eq!(apart.len(), 2);
    }

    #[test]
    fn pairing_never_joins_a_cluster_point_with_a_distant_pair() {
        // Approximations of a triple real root at −4.5 (spread 1e-4, as
        // Aberth leaves them) next to the pair 4.5 ± 1.5i.
        let mut z = vec![
            Complex64::new(-4.49988, 4e-5),
            Complex64::new(4.5, -1.5),
            Complex64::new(-4.50002, -9e-5),
            Complex64::new(-4.50012, 1.1e-4),
            Complex64::new(4.5, 1.5),
        ];
        symmetrize(&mut z);
        assert!(z.iter().all(|x| (x.re.abs() - 4.5).abs() < 1e-3), "{z:?}");
        assert_eq!(z.iter().filter(|x| x.im.abs() > 1.0).count(), 2);
    }
}
