//! Stability classification from roots with guaranteed radii, confirmed by
//! Routh–Hurwitz.

use crate::poly::Poly;
use crate::roots::{Kernel, Roots};
use exact::exact_counts;
use hurwitz::{from_routh, hurwitz_determinants};
use lienard_chipart::lienard_chipart_with;
use routh::batch::{RegularTables, MAX_DEGREE as BATCH_DEGREE, WIDTH};
use routh::{routh, Counts, Routh, Values};

pub mod balls;
pub mod exact;
pub mod hurwitz;
pub mod lienard_chipart;
pub mod routh;

/// The verdict on the zero solution of a linear system with this
/// characteristic polynomial (in documents: `asymptotically_stable`,
/// `marginally_stable`, `unstable`, `undecided`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// Every root in the open left half-plane.
    AsymptoticallyStable,
    /// No root to the right, the roots on the imaginary axis simple.
    MarginallyStable,
    /// A root to the right, or a multiple root on the axis.
    Unstable,
    /// Not decided: the coefficients are known only within error bounds
    /// ([`Poly::with_errors`]), and a root's disc meets the imaginary axis
    /// with nothing (Routh's table in balls, structure) to place it.
    Undecided,
}

impl Stability {
    /// The word used in JSON output.
    pub fn as_str(&self) -> &'static str {
        match self {
            Stability::AsymptoticallyStable => "asymptotically_stable",
            Stability::MarginallyStable => "marginally_stable",
            Stability::Unstable => "unstable",
            Stability::Undecided => "undecided",
        }
    }
}

/// Everything the crate says about a polynomial's stability.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    pub stability: Stability,
    /// Counts from the root discs: a disc meeting the axis counts as on it.
    pub disc_counts: Counts,
    /// The Routh table.
    pub routh: Routh,
    /// Hurwitz determinants Δ₁…Δₙ (of the polynomial with a₀ > 0).
    pub hurwitz: Values,
    /// Liénard–Chipart yes/no.
    pub lienard_chipart: bool,
    /// Whether the disc counts and the Routh counts agree (with the exact
    /// counts: whether those hold every disc off the axis).
    pub consistent: bool,
    /// What decided the verdict.
    pub basis: Basis,
    /// Why the verdict is what it is where the words alone do not say it
    /// (an `undecided` verdict's reason).
    pub note: Option<&'static str>,
}

/// What decided a verdict (in documents: `discs`, `exact`, `routh_balls`,
/// `structure`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Basis {
    /// The guaranteed root discs, every one off the imaginary axis, with
    /// the floating Routh counts agreeing.
    Discs,
    /// The exact Routh–Hurwitz counts in rational arithmetic ([`exact`]),
    /// where the discs or the floating table could not decide; the counts
    /// in [`Verdict::routh`] are then the exact ones.
    Exact,
    /// Routh's table in ball arithmetic over the coefficients' error
    /// bounds ([`balls::certain_counts`]): every first-column entry of
    /// certain sign, for every polynomial within the bounds.
    RouthBalls,
    /// The structure of an undamped sail: p(λ) = q(λ²) with exact zero odd
    /// coefficients, and every root of q proven real, negative and simple
    /// (a disc that holds one root of a real polynomial, symmetric about
    /// the real axis, holds a real root), so each root of p is a simple
    /// root on the axis, for every polynomial within the bounds.
    Structure,
}

impl Basis {
    /// The word used in JSON output.
    pub fn as_str(&self) -> &'static str {
        match self {
            Basis::Discs => "discs",
            Basis::Exact => "exact",
            Basis::RouthBalls => "routh_balls",
            Basis::Structure => "structure",
        }
    }
}

/// Classifies `p` with its `roots`.
///
/// A disc entirely right of the axis is an unstable root for certain. A disc
/// meeting the axis is taken as a root on the axis (its real part cannot be
/// resolved at the radius); the Routh counts then decide between marginal
/// stability and instability.
///
/// ```
/// use sailstab_poly::{poly::Poly, verdict::{classify, Stability}};
/// let p = Poly::new(&[1.0, 0.0, 5.0, 0.0, 4.0]).unwrap(); // (λ² + 1)(λ² + 4)
/// let v = classify(&p, &p.roots().unwrap());
/// assert_eq!(v.stability, Stability::MarginallyStable);
/// ```
pub fn classify(p: &Poly, roots: &Roots) -> Verdict {
    classify_with(p, roots, routh(p.coeffs()))
}

/// [`classify`] from the general Routh table, without the regular case's
/// fast path: the reference.
pub fn classify_reference(p: &Poly, roots: &Roots) -> Verdict {
    classify_with(p, roots, routh::general_routh(p.coeffs()))
}

/// [`classify`] for many polynomials with their roots: the same verdicts,
/// with the Routh tables of each [`WIDTH`] polynomials of one degree
/// computed together in SIMD lanes ([`RegularTables`]), the general
/// form for the lanes it leaves.
///
/// ```
/// use sailstab_poly::{poly::Poly, verdict::{classify, classify_all}};
/// let polys: Vec<Poly> = (1..=20)
///     .map(|c| Poly::new(&[1.0, 3.0, c as f64, 1.0]).unwrap())
///     .collect();
/// let roots: Vec<_> = polys.iter().map(|p| p.roots().unwrap()).collect();
/// let all = classify_all(&polys, &roots);
/// for ((p, r), v) in polys.iter().zip(&roots).zip(&all) {
///     assert_eq!(*v, classify(p, r));
/// }
/// ```
pub fn classify_all(polys: &[Poly], roots: &[Roots]) -> Vec<Verdict> {
    classify_all_with(polys, roots, Kernel::Auto)
}

/// [`classify_all`] by the kernel `kernel`: [`Kernel::Reference`] classifies
/// one polynomial at a time from its general Routh table
/// ([`classify_reference`]); [`Kernel::Auto`] as [`classify_all`]. The
/// verdicts are the same (tested).
pub fn classify_all_with(polys: &[Poly], roots: &[Roots], kernel: Kernel) -> Vec<Verdict> {
    if kernel == Kernel::Reference {
        return polys
            .iter()
            .zip(roots)
            .map(|(p, r)| classify_reference(p, r))
            .collect();
    }
    let count = polys.len().min(roots.len());
    let (polys, roots) = (&polys[..count], &roots[..count]);
    let Some(len) = polys.first().map(|p| p.coeffs().len()) else {
        return Vec::new();
    };
    if len <= BATCH_DEGREE + 1 && polys.iter().all(|p| p.coeffs().len() == len) {
        // One batched degree (the usual case): chunk by chunk, in order,
        // each verdict moved once, into its place.
        let mut out = Vec::with_capacity(count);
        let all: Vec<usize> = (0..count).collect();
        for chunk in all.chunks(WIDTH) {
            batch_verdicts(polys, roots, chunk, |_, v| out.push(v));
        }
        return out;
    }
    let mut out: Vec<Option<Verdict>> = polys.iter().map(|_| None).collect();
    // Indices of polynomials waiting for a batch, by coefficient count.
    let mut waiting: Vec<Vec<usize>> = vec![Vec::new(); BATCH_DEGREE + 2];
    for (i, p) in polys.iter().enumerate() {
        let Some(group) = waiting.get_mut(p.coeffs().len()) else {
            continue;
        };
        group.push(i);
        if group.len() == WIDTH {
            batch_verdicts(polys, roots, group, |i, v| out[i] = Some(v));
            group.clear();
        }
    }
    for group in &waiting {
        batch_verdicts(polys, roots, group, |i, v| out[i] = Some(v));
    }
    // The rest (above the batched degrees) one at a time.
    out.into_iter()
        .zip(polys.iter().zip(roots))
        .map(|(v, (p, r))| v.unwrap_or_else(|| classify(p, r)))
        .collect()
}

/// The verdicts of the polynomials `group` (at most [`WIDTH`], one degree
/// ≤ the batched degrees), their Routh tables in lanes: `put(i, verdict)`
/// for each, in order.
fn batch_verdicts(
    polys: &[Poly],
    roots: &[Roots],
    group: &[usize],
    mut put: impl FnMut(usize, Verdict),
) {
    let a: smallvec::SmallVec<[&[f64]; WIDTH]> = group.iter().map(|&i| polys[i].coeffs()).collect();
    let tables = RegularTables::new(&a);
    for (l, &i) in group.iter().enumerate() {
        let (p, r) = (&polys[i], &roots[i]);
        let table = tables.table(l).unwrap_or_else(|| routh(p.coeffs()));
        put(i, classify_with(p, r, table));
    }
}

/// The Hurwitz determinants of the polynomial `a` (made a₀ > 0): from its
/// Routh table where that is regular, else directly.
fn hurwitz_of(a: &[f64], table: &Routh) -> Values {
    from_routh(table).unwrap_or_else(|| {
        let sign = if a[0] < 0.0 { -1.0 } else { 1.0 };
        hurwitz_determinants(&a.iter().map(|x| x * sign).collect::<Vec<_>>()).into()
    })
}

/// [`classify`] with the Routh table of `p` at hand.
fn classify_with(p: &Poly, roots: &Roots, table: Routh) -> Verdict {
    let mut disc = Counts::default();
    let mut multiple_on_axis = false;
    for r in &roots.roots {
        if r.re - r.radius > 0.0 {
            disc.rhp += r.multiplicity;
        } else if r.re + r.radius < 0.0 {
            disc.lhp += r.multiplicity;
        } else {
            disc.imag_axis += r.multiplicity;
            multiple_on_axis |= r.multiplicity > 1;
        }
    }
    let a = p.coeffs();
    let rc = table.counts;
    let consistent = rc == disc;
    if !p.is_exact() {
        return classify_inexact(p, disc, multiple_on_axis, table);
    }
    let hurwitz = hurwitz_of(a, &table);
    let lienard_chipart = lienard_chipart_with(a, &hurwitz);
    // Certain from the discs alone: every disc off the axis, and the
    // floating Routh table regular and agreeing with them. Otherwise the
    // exact counts decide (a disc meets the axis, a pivot was tiny or zero,
    // or the floating counts disagree with the discs); they are always
    // available for a polynomial's finite coefficients.
    let certain = disc.imag_axis == 0 && consistent && table.regular;
    let exact = if certain { None } else { exact_counts(a) };
    let Some((exact, stability)) = exact else {
        let stability = if disc.rhp > 0 || rc.rhp > 0 && disc.imag_axis > 0 || multiple_on_axis {
            Stability::Unstable
        } else if disc.imag_axis == 0 {
            Stability::AsymptoticallyStable
        } else {
            Stability::MarginallyStable
        };
        return Verdict {
            stability,
            disc_counts: disc,
            routh: table,
            lienard_chipart,
            hurwitz,
            consistent,
            basis: Basis::Discs,
            note: None,
        };
    };
    // The discs are certain of their left and right counts; the exact counts
    // must hold them, and place the uncertain ones.
    let consistent = exact.rhp >= disc.rhp
        && exact.lhp >= disc.lhp
        && exact.rhp <= disc.rhp + disc.imag_axis
        && exact.lhp <= disc.lhp + disc.imag_axis;
    Verdict {
        stability,
        disc_counts: disc,
        routh: Routh {
            counts: exact,
            ..table
        },
        lienard_chipart: stability == Stability::AsymptoticallyStable,
        hurwitz,
        consistent,
        basis: Basis::Exact,
        note: None,
    }
}

/// Why an `undecided` verdict is undecided.
pub const UNDECIDED_NOTE: &str = "a root's inclusion disc meets the imaginary axis, and with the \
    coefficients known only within their error bounds neither Routh's table in balls nor the \
    sail's structure decides on which side the root lies";

/// [`classify_with`] for a polynomial with coefficient error bounds: the
/// verdict must hold for every polynomial within them (module `balls`).
/// In order: the discs where none meets the axis; Routh's table in balls;
/// a disc right of the axis (unstable); the undamped structure q(λ²);
/// otherwise `undecided`. The exact rational counts of the rounded
/// coefficients, which speak for one polynomial of the box only, are not
/// used.
fn classify_inexact(p: &Poly, disc: Counts, multiple_on_axis: bool, table: Routh) -> Verdict {
    let a = p.coeffs();
    let hurwitz = hurwitz_of(a, &table);
    let lienard_chipart = lienard_chipart_with(a, &hurwitz);
    let certain = balls::certain_counts(p);
    let verdict = |stability, counts: Counts, basis, note| Verdict {
        stability,
        disc_counts: disc,
        routh: Routh {
            counts,
            ..table.clone()
        },
        hurwitz: hurwitz.clone(),
        lienard_chipart,
        consistent: certain.is_none_or(|c| {
            c.rhp >= disc.rhp
                && c.lhp >= disc.lhp
                && c.rhp <= disc.rhp + disc.imag_axis
                && c.lhp <= disc.lhp + disc.imag_axis
        }),
        basis,
        note,
    };
    let from_counts = |c: &Counts| {
        if c.rhp > 0 {
            Stability::Unstable
        } else {
            Stability::AsymptoticallyStable
        }
    };
    if disc.imag_axis == 0 {
        let counts = certain.unwrap_or(disc);
        return verdict(from_counts(&disc), counts, Basis::Discs, None);
    }
    if let Some(c) = certain {
        return verdict(from_counts(&c), c, Basis::RouthBalls, None);
    }
    if disc.rhp > 0 {
        return verdict(Stability::Unstable, disc, Basis::Discs, None);
    }
    match undamped_structure(p) {
        Some(true) if !multiple_on_axis => {
            let counts = Counts {
                rhp: 0,
                imag_axis: p.degree(),
                lhp: 0,
            };
            verdict(Stability::MarginallyStable, counts, Basis::Structure, None)
        }
        Some(false) => verdict(Stability::Unstable, disc, Basis::Structure, None),
        _ => verdict(
            Stability::Undecided,
            disc,
            Basis::Discs,
            Some(UNDECIDED_NOTE),
        ),
    }
}

/// Whether the undamped structure proves every root of `p` simple and on
/// the imaginary axis (p(λ) = q(λ²) with exact zero odd coefficients, every
/// root of q real, negative and simple, for every polynomial within `p`'s
/// bounds): where it does, each root's real part is exactly 0, whatever
/// its approximation's rounding left (a root's disc about the
/// approximation then also holds it about the point on the axis at the
/// same height).
pub fn roots_on_the_axis(p: &Poly) -> bool {
    undamped_structure(p) == Some(true)
}

/// For p(λ) = q(λ²) (every odd coefficient an exact zero): `Some(true)`
/// where every root of q is proven real, negative and simple (every root
/// of p simple on the axis), `Some(false)` where a root of q is proven off
/// the closed negative half-line (a root of p right of the axis), `None`
/// otherwise.
fn undamped_structure(p: &Poly) -> Option<bool> {
    let a = p.coeffs();
    let e = p.errors().unwrap_or(&[]);
    let odd_exact = (1..a.len())
        .step_by(2)
        .all(|i| a[i] == 0.0 && e.get(i).is_none_or(|&x| x == 0.0));
    if a.len().is_multiple_of(2) || !odd_exact {
        return None;
    }
    let qc: Vec<f64> = a.iter().step_by(2).copied().collect();
    let qe: Vec<f64> = (0..a.len())
        .step_by(2)
        .map(|i| e.get(i).copied().unwrap_or(0.0))
        .collect();
    let q = Poly::with_errors(&qc, &qe).ok()?;
    let roots = q.roots().ok()?;
    let mut all_negative = true;
    for r in &roots.roots {
        let real = r.im == 0.0 && r.multiplicity == 1;
        if real && r.re + r.radius < 0.0 {
            continue;
        }
        all_negative = false;
        // Off the closed negative half-line for certain: a disc right of 0,
        // or one clear of the real axis.
        if r.re - r.radius > 0.0 || r.im.abs() > r.radius {
            return Some(false);
        }
    }
    all_negative.then_some(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Random polynomials of the degrees `degree(i)`, every seventh even
    /// (an all-zero row in its table), every eleventh with a zero root.
    fn with_singular_tables(count: usize, seed: u64, degree: impl Fn(usize) -> usize) -> Vec<Poly> {
        let mut s = sailstab_testkit::Stream::new(seed);
        (0..count)
            .map(|i| {
                let n = degree(i);
                let mut c: Vec<f64> = (0..=n).map(|_| s.signed()).collect();
                if i % 7 == 0 {
                    c.iter_mut().skip(1).step_by(2).for_each(|x| *x = 0.0);
                }
                if i % 11 == 0 {
                    c[n] = 0.0;
                }
                Poly::new(&c).unwrap()
            })
            .collect()
    }

    /// classify_all against classify, one polynomial at a time.
    fn each_verdict_is_classifys(polys: &[Poly]) {
        let roots: Vec<Roots> = polys.iter().map(|p| p.roots().unwrap()).collect();
        let all = classify_all(polys, &roots);
        assert_eq!(all.len(), polys.len());
        for ((p, r), v) in polys.iter().zip(&roots).zip(&all) {
            assert_eq!(*v, classify(p, r), "{:?}", p.coeffs());
        }
        assert!(all.iter().any(|v| !v.routh.regular));
        // Fewer roots than polynomials: a verdict for each pair.
        assert_eq!(classify_all(polys, &roots[..40]).len(), 40);
    }

    #[test]
    fn classify_all_gives_each_polynomials_verdict() {
        // Mixed degrees in one call.
        each_verdict_is_classifys(&with_singular_tables(300, 53, |i| 1 + i % 9));
    }

    #[test]
    fn one_degree_is_classified_in_order() {
        // 100 polynomials of degree 6: several chunks and a partial one.
        each_verdict_is_classifys(&with_singular_tables(100, 59, |_| 6));
    }

    /// Coefficients with error bounds: the discs, Routh's table in balls
    /// and the undamped structure decide where they can; `undecided`
    /// otherwise, never `marginally_stable` from the rounded coefficients.
    #[test]
    fn inexact_coefficients_are_decided_only_where_every_polynomial_agrees() {
        let verdict = |c: &[f64], e: &[f64]| {
            let p = Poly::with_errors(c, e).unwrap();
            classify(&p, &p.roots().unwrap())
        };
        // (λ² + 1)(λ² + 4), even coefficients ± 1e-12, odd exact zeros.
        let undamped = [1.0, 0.0, 5.0, 0.0, 4.0];
        let v = verdict(&undamped, &[0.0, 0.0, 1e-12, 0.0, 1e-12]);
        assert_eq!(
            (v.stability, v.basis),
            (Stability::MarginallyStable, Basis::Structure)
        );
        // An odd coefficient uncertain: the roots may leave the axis either way.
        let v = verdict(&undamped, &[0.0, 1e-12, 1e-12, 0.0, 1e-12]);
        assert_eq!(v.stability, Stability::Undecided);
        assert_eq!(v.note, Some(UNDECIDED_NOTE));
        // Exact, the rational counts decide as before.
        let p = Poly::new(&undamped).unwrap();
        assert_eq!(
            classify(&p, &p.roots().unwrap()).stability,
            Stability::MarginallyStable
        );
        // Damped, certain from the discs; weakly damped within the bounds'
        // reach of the axis, from Routh's table in balls.
        let v = verdict(&[1.0, 2.0, 1.0], &[0.0, 1e-9, 1e-9]);
        assert_eq!(
            (v.stability, v.basis),
            (Stability::AsymptoticallyStable, Basis::Discs)
        );
        let v = verdict(&[1.0, 1e-8, 1.0], &[0.0, 1e-12, 1e-3]);
        assert_eq!(v.stability, Stability::AsymptoticallyStable);
        // A root right of the axis for every polynomial in the box.
        let v = verdict(&[1.0, -1.0, 2.0], &[0.0, 1e-9, 1e-9]);
        assert_eq!(v.stability, Stability::Unstable);
        // q(μ) = μ² − 5μ + 4: λ² = 1 gives λ = ±1, unstable by structure or discs.
        let v = verdict(&[1.0, 0.0, -5.0, 0.0, 4.0], &[0.0, 0.0, 1e-12, 0.0, 1e-12]);
        assert_eq!(v.stability, Stability::Unstable);
    }

    /// Every root of every polynomial at the corners of the error box lies
    /// in a disc of the bounded polynomial.
    #[test]
    fn radii_cover_the_roots_of_every_polynomial_within_the_bounds() {
        let mut s = sailstab_testkit::Stream::new(20261222);
        for i in 0..200 {
            let n = 2 + i % 7;
            let c = crate::testing::random_monic(&mut s, n);
            let rel = [1e-12, 1e-9, 1e-6][i % 3];
            let e: Vec<f64> = c
                .iter()
                .enumerate()
                .map(|(k, x)| if k == 0 { 0.0 } else { rel * x.abs() })
                .collect();
            let bounded = Poly::with_errors(&c, &e).unwrap().roots().unwrap();
            for corner in 0..8u32 {
                let q: Vec<f64> = c
                    .iter()
                    .zip(&e)
                    .enumerate()
                    .map(|(k, (x, d))| {
                        if corner >> (k % 3) & 1 == 1 {
                            x + d
                        } else {
                            x - d
                        }
                    })
                    .collect();
                for r in &Poly::new(&q).unwrap().roots().unwrap().roots {
                    let inside = bounded
                        .roots
                        .iter()
                        .any(|b| (r.value() - b.value()).norm() <= b.radius + r.radius);
                    assert!(inside, "{c:?} ± {rel}: root {:?} of {q:?}", r.value());
                }
            }
        }
    }
}
