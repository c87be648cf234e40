//! Stability classification from roots with guaranteed radii, confirmed by
//! Routh–Hurwitz.

use crate::poly::Poly;
use crate::roots::{Kernel, Roots};
use exact::exact_counts;
use hurwitz::{from_routh, hurwitz_determinants};
use lienard_chipart::lienard_chipart_with;
use routh::batch::{RegularTables, MAX_DEGREE as BATCH_DEGREE, WIDTH};
use routh::{routh, Counts, Routh, Values};

pub mod exact;
pub mod hurwitz;
pub mod lienard_chipart;
pub mod routh;

/// The verdict on the zero solution of a linear system with this
/// characteristic polynomial (in documents: `asymptotically_stable`,
/// `marginally_stable`, `unstable`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// Every root in the open left half-plane.
    AsymptoticallyStable,
    /// No root to the right, the roots on the imaginary axis simple.
    MarginallyStable,
    /// A root to the right, or a multiple root on the axis.
    Unstable,
}

impl Stability {
    /// The word used in JSON output.
    pub fn as_str(&self) -> &'static str {
        match self {
            Stability::AsymptoticallyStable => "asymptotically_stable",
            Stability::MarginallyStable => "marginally_stable",
            Stability::Unstable => "unstable",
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
}

/// What decided a verdict (in documents: `discs`, `exact`).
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
}

impl Basis {
    /// The word used in JSON output.
    pub fn as_str(&self) -> &'static str {
        match self {
            Basis::Discs => "discs",
            Basis::Exact => "exact",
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
    let hurwitz = from_routh(&table).unwrap_or_else(|| {
        let sign = if a[0] < 0.0 { -1.0 } else { 1.0 };
        hurwitz_determinants(&a.iter().map(|x| x * sign).collect::<Vec<_>>()).into()
    });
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
    }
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
}
