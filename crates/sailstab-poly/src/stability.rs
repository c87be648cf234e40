//! Stability classification from roots with guaranteed radii, confirmed by
//! Routh–Hurwitz.

use crate::hurwitz::{from_routh, hurwitz_determinants};
use crate::poly::Poly;
use crate::roots::Roots;
use crate::routh::{lienard_chipart_with, routh, Counts, Routh};

/// The verdict on the zero solution of a linear system with this
/// characteristic polynomial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
    pub hurwitz: Vec<f64>,
    /// Liénard–Chipart yes/no.
    pub lienard_chipart: bool,
    /// Whether the disc counts and the Routh counts agree.
    pub consistent: bool,
}

/// Classifies `p` with its `roots`.
///
/// A disc entirely right of the axis is an unstable root for certain. A disc
/// meeting the axis is taken as a root on the axis (its real part cannot be
/// resolved at the radius); the Routh counts then decide between marginal
/// stability and instability.
///
/// ```
/// use sailstab_poly::{poly::Poly, stability::{classify, Stability}};
/// let p = Poly::new(&[1.0, 0.0, 5.0, 0.0, 4.0]).unwrap(); // (λ² + 1)(λ² + 4)
/// let v = classify(&p, &p.roots().unwrap());
/// assert_eq!(v.stability, Stability::MarginallyStable);
/// ```
pub fn classify(p: &Poly, roots: &Roots) -> Verdict {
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
    let table = routh(a);
    let rc = table.counts;
    let consistent = rc == disc;
    let hurwitz = from_routh(&table).unwrap_or_else(|| {
        let sign = if a[0] < 0.0 { -1.0 } else { 1.0 };
        hurwitz_determinants(&a.iter().map(|x| x * sign).collect::<Vec<_>>())
    });
    let stability = if disc.rhp > 0 || rc.rhp > 0 && disc.imag_axis > 0 {
        Stability::Unstable
    } else if disc.imag_axis == 0 {
        Stability::AsymptoticallyStable
    } else if multiple_on_axis {
        Stability::Unstable
    } else {
        Stability::MarginallyStable
    };
    Verdict {
        stability,
        disc_counts: disc,
        routh: table,
        lienard_chipart: lienard_chipart_with(a, &hurwitz),
        hurwitz,
        consistent,
    }
}
