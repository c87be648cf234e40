//! Guaranteed inclusion discs for approximate roots.
//!
//! Theorem (Gerschgorin applied to the Weierstrass form; Bini & Fiorentino,
//! "Design, analysis, and implementation of a multiprecision polynomial
//! rootfinder", Numer. Algorithms 23, 2000, Thm. 9, after Neumaier): let
//! z₁, …, zₙ be pairwise distinct and p of degree n with leading coefficient
//! a₀. With the Weierstrass corrections
//!
//! $$ W_k = \frac{p(z_k)}{a_0 \prod_{j\ne k} (z_k - z_j)}, $$
//!
//! every root of p lies in the union of the discs D_k = {|z − z_k| ≤ n|W_k|},
//! and every connected component of that union formed by m discs holds exactly
//! m roots, counted with multiplicity.
//!
//! Rounding is accounted for: |p(z_k)| is replaced by its computed value plus
//! the guaranteed Horner bound ([`Poly::eval_with_bound`]), and the product by
//! a lower bound (its computed value shrunk by γ_{2n}); the radius is then
//! inflated by γ_{4}.

use crate::ball::dd::DdBall;
use crate::poly::{abs, gamma, Poly, UNIT_ROUNDOFF};
use crate::simd::{flag, horner_value, Blocks, Horner, LANES, MAX_BLOCKS};
use crate::simd::{Batch, Row, RowMask, MAX_DEGREE, WIDTH};
use num_complex::Complex64;

/// The radii n|W_k| (rounding included) for the approximations `z`. A radius
/// is infinite where two approximations coincide.
///
/// Computed eight at a time in SIMD lanes (module `lanes`), bit for bit
/// the values of the scalar formula, which takes over where a modulus
/// leaves the range in which √(x² + y²) is exact to 2u (there it uses
/// `hypot`).
pub fn inclusion_radii(p: &Poly, z: &[Complex64]) -> Vec<f64> {
    pulp::Arch::new()
        .dispatch(Radii { a: p.coeffs(), z })
        .unwrap_or_else(|| reference_radii(p, z))
}

/// [`inclusion_radii`] by the scalar formula, one root at a time: the
/// reference the lanes reproduce bit for bit.
pub fn reference_radii(p: &Poly, z: &[Complex64]) -> Vec<f64> {
    let n = z.len();
    let a0 = p.coeffs()[0].abs();
    (0..n)
        .map(|k| {
            let (v, e) = p.eval_with_bound(z[k]);
            n as f64 * (abs(v) + e) / (a0 * distance_product_lower(z, k)) * (1.0 + gamma(4))
        })
        .map(|r| if r.is_nan() { f64::INFINITY } else { r })
        .collect()
}

/// Widens the radii `r` of the approximations `z` of `p`'s roots to hold
/// the roots of every polynomial within `p`'s coefficient errors
/// ([`Poly::with_errors`]; unchanged for exact coefficients).
///
/// For q within the bounds e_i, |q(z_k)| ≤ |p(z_k)| + Σ e_i |z_k|^{n−i}
/// and |q₀| ≥ |a₀| − e₀, so the Weierstrass–Gerschgorin radius of q at z_k
/// is at most r_k |a₀|/(|a₀| − e₀) + n Σ e_i |z_k|^{n−i} / ((|a₀| − e₀)
/// ∏_{j≠k} |z_k − z_j|) (the theorem and its count then hold for each q;
/// MPSolve's treatment of approximate coefficients, Bini & Fiorentino
/// 2000, §3). Where p's discs are pairwise disjoint (one root each),
/// Rouché's theorem gives a radius without the factor n, nearly the
/// first-order perturbation ([`rouche_radius`]); the smaller is kept.
/// Before widening, p's own radii are recomputed from |p(z_k)| in
/// double-double balls ([`residual_upper`]): the double Horner's rounding
/// bound would otherwise dominate them. Both refinements only where
/// `tight`. Every step rounds upwards.
pub fn widen_for_errors(p: &Poly, z: &[Complex64], r: &mut [f64], tight: bool) {
    let Some(e) = p.errors() else {
        return;
    };
    let n = z.len();
    let a0 = p.coeffs()[0].abs();
    for k in (0..n).filter(|_| tight) {
        let tight = n as f64 * residual_upper(p.coeffs(), z[k])
            / (a0 * distance_product_lower(z, k))
            * (1.0 + gamma(4));
        if tight < r[k] {
            r[k] = tight.next_up();
        }
    }
    let lead = ((a0 - e[0]) * (1.0 - gamma(1))).max(0.0);
    let scale = (a0 / lead * (1.0 + gamma(2))).next_up();
    let base = r.to_vec();
    let disjoint = tight
        && (0..n).all(|k| {
            (0..k).all(|j| abs(z[k] - z[j]) * (1.0 - gamma(2)) > (base[k] + base[j]).next_up())
        });
    for k in 0..n {
        let x = abs(z[k]) * (1.0 + gamma(2));
        let extra = n as f64 * perturbation(e, x) / (lead * distance_product_lower(z, k))
            * (1.0 + gamma(4));
        let widened = if e[0] > 0.0 { r[k] * scale } else { r[k] };
        r[k] = (widened + extra).next_up();
        if disjoint {
            if let Some(rho) = rouche_radius(a0, e, z, &base, k) {
                r[k] = r[k].min(rho);
            }
        }
        if r[k].is_nan() {
            r[k] = f64::INFINITY;
        }
    }
}

/// An upper bound on |p(z)| for the polynomial with coefficients `a`
/// (descending) as the doubles they are: Horner in complex double-double
/// balls, so the bound exceeds |p(z)| by about 2⁻¹⁰⁶ Σ |a_i||z|^{n−i}.
pub fn residual_upper(a: &[f64], z: Complex64) -> f64 {
    let (x, y) = (DdBall::exact(z.re), DdBall::exact(z.im));
    let (mut re, mut im) = (DdBall::exact(0.0), DdBall::exact(0.0));
    for &c in a {
        (re, im) = (re * x - im * y + DdBall::exact(c), re * y + im * x);
    }
    (re.mag_upper().hypot(im.mag_upper()) * (1.0 + gamma(1))).next_up()
}

/// An upper bound on Σ e_i x^{n−i} (x ≥ 0): Horner on non-negatives, each
/// step rounded up.
fn perturbation(e: &[f64], x: f64) -> f64 {
    let n = e.len();
    e.iter()
        .fold(0.0f64, |acc, &ei| (acc * x).next_up().max(0.0) + ei)
        * (1.0 + gamma(2 * n + 2))
}

/// A radius ρ > r_k about z_k holding exactly one root of every q within
/// the errors `e` of p (leading coefficient of modulus `a0`), where p's
/// discs D(z_j, r_j) are pairwise disjoint, each holding one root ζ_j.
///
/// Rouché's theorem: on the circle |z − z_k| = ρ, |p(z)| = |a₀| ∏ |z − ζ_j|
/// ≥ |a₀| (ρ − r_k) ∏_{j≠k} (|z_k − z_j| − ρ − r_j), and |q(z) − p(z)| ≤
/// Σ e_i (|z_k| + ρ)^{n−i}; where the first exceeds the second, q has as
/// many roots inside as p, which is one (ζ_k; every other ζ_j lies outside
/// when |z_k − z_j| − r_j > ρ). ρ starts from the first-order perturbation
/// r_k + Σ e_i |z_k|^{n−i} / (|a₀| ∏ (|z_k − z_j| − r_j)) and doubles its
/// excess over r_k until the inequality holds (`None` after eight tries).
pub fn rouche_radius(a0: f64, e: &[f64], z: &[Complex64], r: &[f64], k: usize) -> Option<f64> {
    let n = z.len();
    let lower = |x: f64| x * (1.0 - gamma(2));
    let gaps: Vec<f64> = (0..n)
        .filter(|&j| j != k)
        .map(|j| lower(lower(abs(z[k] - z[j])) - r[j]))
        .collect();
    let modulus = abs(z[k]) * (1.0 + gamma(2));
    let product: f64 = gaps.iter().product::<f64>() * (1.0 - gamma(n + 1));
    let first = perturbation(e, modulus) / (a0 * product) * (1.0 + gamma(3));
    if !(first.is_finite() && product > 0.0) {
        return None;
    }
    let mut excess = first * (1.0 + 1e-3) + f64::MIN_POSITIVE;
    for _ in 0..8 {
        let rho = (r[k] + excess).next_up();
        let inside = gaps.iter().all(|&g| g > rho);
        if inside {
            let around = gaps.iter().map(|&g| lower(g - rho)).product::<f64>() * (1.0 - gamma(n));
            let floor = a0 * lower(rho - r[k]) * around * (1.0 - gamma(2));
            let ceiling = perturbation(e, (modulus + rho) * (1.0 + gamma(1)));
            if floor > ceiling {
                return Some(rho);
            }
        }
        excess *= 2.0;
    }
    None
}

/// The radii as a `pulp` operation (inlined once per instruction set).
struct Radii<'a> {
    a: &'a [f64],
    z: &'a [Complex64],
}

impl pulp::WithSimd for Radii<'_> {
    type Output = Option<Vec<f64>>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Option<Vec<f64>> {
        radii_in_lanes(self.a, self.z)
    }
}

/// [`reference_radii`] in lanes, or `None` where a modulus or the distance
/// product leaves the normal range.
#[inline(always)]
fn radii_in_lanes(a: &[f64], z: &[Complex64]) -> Option<Vec<f64>> {
    let n = z.len();
    if n > MAX_BLOCKS * LANES {
        return None;
    }
    let points = Blocks::new(z);
    let f = Factors::new(n);
    let a0 = a[0].abs();
    let mut out = Vec::with_capacity(n);
    for b in 0..points.count {
        let (zr, zi) = (points.re[b], points.im[b]);
        let h = horner_value(a, &zr, &zi);
        let mut sq = [1.0; LANES];
        for j in 0..n {
            let (xj, yj) = points.get(j);
            for l in 0..LANES {
                let (dx, dy) = (zr[l] - xj, zi[l] - yj);
                let d2 = dx * dx + dy * dy;
                sq[l] = if b * LANES + l == j {
                    sq[l]
                } else {
                    sq[l] * d2
                };
            }
        }
        let mut r = [0.0; LANES];
        let mut outside = 0u32;
        for l in 0..LANES {
            let (radius, normal) = f.radius(&h, l, a0, (zr[l], zi[l]), sq[l]);
            r[l] = radius;
            outside += u32::from(b * LANES + l < n && !normal);
        }
        if outside > 0 {
            return None;
        }
        out.extend_from_slice(&r[..LANES.min(n - b * LANES)]);
    }
    Some(out)
}

/// The radii of a batch of polynomials ([`crate::roots::aberth::batch`]), bit for
/// bit [`reference_radii`] of each: entry k of `r` (n entries) receives n|W_k|
/// by lane; a lane's flag in the result is clear where a modulus or a
/// distance product of its polynomial leaves the normal range (the scalar
/// formula must redo it).
pub(crate) fn batch_radii(batch: &Batch, r: &mut [Row]) -> RowMask {
    pulp::Arch::new().dispatch(BatchRadii { batch, r })
}

struct BatchRadii<'a> {
    batch: &'a Batch,
    r: &'a mut [Row],
}

impl pulp::WithSimd for BatchRadii<'_> {
    type Output = RowMask;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> RowMask {
        batch_radii_inline(self.batch, self.r)
    }
}

#[inline(always)]
fn batch_radii_inline(batch: &Batch, r: &mut [Row]) -> RowMask {
    let n = batch.degree();
    let a = batch.coefficients();
    let (re, im) = batch.points();
    let f = Factors::new(n);
    let mut ok = [u64::MAX; WIDTH];
    for (k, rk) in r.iter_mut().enumerate().take(n) {
        let h = horner_value(a, &re[k], &im[k]);
        let mut sq = [1.0; WIDTH];
        for j in (0..n).filter(|&j| j != k) {
            for l in 0..WIDTH {
                let (dx, dy) = (re[k][l] - re[j][l], im[k][l] - im[j][l]);
                sq[l] *= dx * dx + dy * dy;
            }
        }
        for l in 0..WIDTH {
            let (radius, normal) = f.radius(&h, l, a[0][l].abs(), (re[k][l], im[k][l]), sq[l]);
            rk[l] = radius;
            ok[l] &= flag(normal);
        }
    }
    ok
}

/// The rounding factors of the radius formula at degree n.
struct Factors {
    n: f64,
    /// Turns a Horner bound sum into the evaluation error bound.
    bound: f64,
    /// Shrink the squared distance product and its root to lower bounds.
    shrink: f64,
    shrink1: f64,
    /// Inflates the quotient to cover its own rounding.
    inflate: f64,
}

impl Factors {
    #[inline(always)]
    fn new(n: usize) -> Factors {
        Factors {
            n: n as f64,
            bound: gamma(4 * n + 4),
            shrink: 1.0 - gamma(5 * n + 2),
            shrink1: 1.0 - gamma(1),
            inflate: 1.0 + gamma(4),
        }
    }

    /// The radius of lane `l` of `h` (at z = (x, y), leading coefficient
    /// modulus `a0`, squared distance product `sq`), infinite for coincident
    /// approximations, and whether every modulus it used was a normal
    /// number (else the scalar formula must redo it).
    #[inline(always)]
    fn radius<const W: usize>(
        &self,
        h: &Horner<W>,
        l: usize,
        a0: f64,
        (x, y): (f64, f64),
        sq: f64,
    ) -> (f64, bool) {
        let (pr, pi) = (h.pr[l], h.pi[l]);
        let v2 = pr * pr + pi * pi;
        let e = self.bound * h.bound[l] * (1.0 + 4.0 * UNIT_ROUNDOFF);
        let z2 = x * x + y * y;
        let lower = (sq * self.shrink).sqrt() * self.shrink1;
        let radius = self.n * (v2.sqrt() + e) / (a0 * lower) * self.inflate;
        let normal = |x: f64| (1e-290..f64::INFINITY).contains(&x);
        let exact_zero = pr == 0.0 && pi == 0.0;
        let radius = if radius.is_nan() {
            f64::INFINITY
        } else {
            radius
        };
        (
            radius,
            (normal(v2) || exact_zero) && normal(z2) && normal(sq),
        )
    }
}

/// A lower bound on ∏_{j≠k} |z_k − z_j|: one square root of the product of
/// squared moduli (each squared modulus within 4u of the exact one, the
/// product n more roundings: γ_{5n+2} in all, halved by the root), or,
/// where that product leaves the normal range, the product of moduli with
/// γ_{4n+2}. Zero where two approximations coincide.
fn distance_product_lower(z: &[Complex64], k: usize) -> f64 {
    let n = z.len();
    let sq: f64 = (0..n)
        .filter(|&j| j != k)
        .map(|j| (z[k] - z[j]).norm_sqr())
        .product();
    if sq.is_finite() && sq >= 1e-290 {
        return (sq * (1.0 - gamma(5 * n + 2))).sqrt() * (1.0 - gamma(1));
    }
    let prod: f64 = (0..n)
        .filter(|&j| j != k)
        .map(|j| abs(z[k] - z[j]))
        .product();
    (prod * (1.0 - gamma(4 * n + 2))).max(0.0)
}

/// Whether |d| ≤ r, erring towards overlap: in squares (no square root)
/// with a margin of 8u for their rounding where they are normal numbers,
/// with overflow-safe moduli and the same margin otherwise. A false overlap
/// only merges two discs into a cluster; a missed one would break the count.
fn overlap(d: Complex64, r: f64) -> bool {
    let margin = 1.0 + 8.0 * UNIT_ROUNDOFF;
    let (d2, r2) = (d.norm_sqr(), r * r);
    if (1e-290..1e290).contains(&d2) && (1e-290..1e290).contains(&r2) {
        d2 <= r2 * margin
    } else {
        abs(d) <= r * margin
    }
}

/// Whether [`overlap`] may hold for a distance of squared modulus `d2`:
/// true where it holds, and wherever the squares leave the normal range
/// (there [`overlap`] decides).
#[inline(always)]
pub(crate) fn might_overlap(d2: f64, r: f64) -> bool {
    let r2 = r * r;
    let normal = (1e-290..1e290).contains(&d2) & (1e-290..1e290).contains(&r2);
    !normal | (d2 <= r2 * (1.0 + 8.0 * UNIT_ROUNDOFF))
}

/// The connected components of the union of discs (centres `z`, radii `r`):
/// a label per disc, labels numbered 0, 1, … in order of first appearance,
/// and the number of components.
pub fn components(z: &[Complex64], r: &[f64]) -> (smallvec::SmallVec<[usize; MAX_DEGREE]>, usize) {
    let n = z.len();
    // Usually no two discs meet: look for a pair that might, without a
    // branch per pair, before building the union-find.
    let mut any = false;
    for i in 0..n {
        for j in i + 1..n {
            any |= might_overlap((z[i] - z[j]).norm_sqr(), r[i] + r[j]);
        }
    }
    if !any {
        return ((0..n).collect(), n);
    }
    let mut parent: smallvec::SmallVec<[usize; 32]> = (0..n).collect();
    fn find(parent: &mut [usize], i: usize) -> usize {
        let mut i = i;
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            if overlap(z[i] - z[j], r[i] + r[j]) {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    // Roots of the union-find trees are the smallest index of each component,
    // so first appearance order is index order of the roots.
    let mut label: smallvec::SmallVec<[usize; 32]> = smallvec::smallvec![usize::MAX; n];
    let mut count = 0;
    for i in 0..n {
        let root = find(&mut parent, i);
        if label[root] == usize::MAX {
            label[root] = count;
            count += 1;
        }
        label[i] = label[root];
    }
    (label, count)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_give_the_scalar_radii_bit_for_bit() {
        let mut s = sailstab_testkit::Stream::new(11);
        for n in [1, 2, 5, 6, 8, 9, 17] {
            let c: Vec<f64> = (0..=n).map(|_| s.signed()).collect();
            let p = Poly::new(&c).unwrap();
            let z: Vec<Complex64> = (0..n)
                .map(|_| Complex64::new(s.signed(), s.signed()))
                .collect();
            let lanes = Radii {
                a: p.coeffs(),
                z: &z,
            };
            assert_eq!(
                pulp::Arch::new().dispatch(lanes),
                Some(reference_radii(&p, &z)),
                "n = {n}"
            );
        }
        // A modulus below the normal range is left to the scalar formula.
        let p = Poly::new(&[1.0, 1.0]).unwrap();
        assert_eq!(
            radii_in_lanes(p.coeffs(), &[Complex64::new(1e-160, 0.0)]),
            None
        );
    }

    #[test]
    fn batches_give_the_scalar_radii_bit_for_bit() {
        let mut s = sailstab_testkit::Stream::new(12);
        for n in [1, 2, 6, 9] {
            let a: Vec<Vec<f64>> = (0..5)
                .map(|_| (0..=n).map(|_| s.signed()).collect())
                .collect();
            let z: Vec<Vec<Complex64>> = (0..5)
                .map(|_| {
                    (0..n)
                        .map(|_| Complex64::new(s.signed(), s.signed()))
                        .collect()
                })
                .collect();
            let rows: Vec<&[f64]> = a.iter().map(|c| c.as_slice()).collect();
            let starts: Vec<&[Complex64]> = z.iter().map(|w| w.as_slice()).collect();
            let batch = Batch::new(&rows, &starts).unwrap();
            let mut r = vec![[0.0; WIDTH]; n];
            let normal = batch_radii(&batch, &mut r);
            for l in 0..5 {
                assert_ne!(normal[l], 0);
                let column: Vec<f64> = r.iter().map(|rk| rk[l]).collect();
                assert_eq!(
                    column,
                    reference_radii(&Poly::new(&a[l]).unwrap(), &z[l]),
                    "n = {n}, lane {l}"
                );
            }
        }
    }

    #[test]
    fn discs_contain_the_roots_of_a_perturbed_guess() {
        // p = (z − 1)(z − 2)(z − 3); guesses off by 1e-3.
        let p = Poly::new(&[1.0, -6.0, 11.0, -6.0]).unwrap();
        let z = [1.001, 1.999, 3.0005].map(|x| Complex64::new(x, 0.0));
        let r = inclusion_radii(&p, &z);
        for (k, root) in [1.0, 2.0, 3.0].iter().enumerate() {
            assert!(
                (z[k].re - root).abs() <= r[k],
                "{k}: {} > {}",
                (z[k].re - root).abs(),
                r[k]
            );
            assert!(r[k] < 1e-2);
        }
        assert_eq!(components(&z, &r).1, 3);
    }
}
