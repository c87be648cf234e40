//! The roots-and-verdict part of the documents, specified once:
//! `"roots"`/`"eigenvalues"`: `[{"re", "im", "radius", "multiplicity"}]`,
//! `"stability"`: `asymptotically_stable` | `marginally_stable` | `unstable`
//! | `undecided`, `"verdict_basis"`: `discs` | `exact` | `routh_balls` |
//! `structure`, `"routh_hurwitz"`: `{"rhp",
//! "imag_axis", "lhp", "hurwitz": [Δ1…Δn], "lienard_chipart",
//! "consistent_with_discs"}`, `"spectral_abscissa"`: `{"value", "radius"}`.
//!
//! Fields are declared in alphabetical order, as every JSON object of the
//! tool writes its keys. The readable root rows are here too ([`root_rows`]).

use crate::error::AppError;
use num_complex::Complex64;
use sailstab_model::error::ModelError;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::{find_roots_batch, Kernel, Root, RootParams, Roots};
use sailstab_poly::verdict::{
    classify, classify_all_with, roots_on_the_axis, Basis as VerdictBasis, Stability, Verdict,
};
use sailstab_sails::any::AnySail;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Roots, verdict and Routh–Hurwitz data of `p`.
pub struct Analysis {
    pub roots: Roots,
    pub verdict: Verdict,
}

/// Finds the roots of `p` and classifies it; non-convergence is a numerical
/// failure.
pub fn analyse(p: &Poly) -> Result<Analysis, AppError> {
    let mut roots = p.roots()?;
    on_the_axis(p, roots.roots.iter_mut().map(|r| &mut r.re));
    let verdict = classify(p, &roots);
    Ok(Analysis { roots, verdict })
}

/// The real parts `re` of `p`'s roots set to exactly 0 where the undamped
/// structure proves every root on the axis ([`roots_on_the_axis`]: an
/// undamped sail, Γ = 0), rather than the ±1e-30 their rounding leaves
/// (which would read as a growing or decaying mode).
pub fn on_the_axis<'a>(p: &Poly, re: impl Iterator<Item = &'a mut f64>) {
    if roots_on_the_axis(p) {
        re.for_each(|x| *x = 0.0);
    }
}

/// Why a verdict is undecided where the coefficients' rounding could not be
/// bounded.
pub const UNBOUNDED_NOTE: &str = "the coefficients' rounding errors could not be bounded (the \
    equilibrium was not enclosed by Krawczyk's test), so the radii hold the rounded polynomial's \
    roots only";

/// [`analyse`] for floating coefficients `c` of `sail`'s characteristic
/// polynomial, as the polynomial within their rigorous error bounds
/// ([`AnySail::char_poly_errors`], [`Poly::with_errors`]): the radii and
/// the verdict hold for the exact polynomial. The bounds are returned with
/// the analysis; where the enclosure fails they are `None`, the roots those
/// of the rounded polynomial and the verdict `undecided`
/// ([`UNBOUNDED_NOTE`]).
pub fn analyse_bounded(
    sail: &AnySail,
    c: &[f64],
) -> Result<(Analysis, Option<Vec<f64>>), AppError> {
    match sail.char_poly_errors(c) {
        Ok(errors) => Ok((analyse(&Poly::with_errors(c, &errors)?)?, Some(errors))),
        Err(ModelError::NotEnclosed(_)) => {
            let mut analysis = analyse(&Poly::new(c)?)?;
            analysis.verdict.stability = Stability::Undecided;
            analysis.verdict.note = Some(UNBOUNDED_NOTE);
            Ok((analysis, None))
        }
        Err(e) => Err(e.into()),
    }
}

/// [`analyse`] for many polynomials: the roots in batches
/// ([`find_roots_batch`]), the first failure being the error (`line` names
/// it), then the verdicts in batches ([`classify_all_with`]), by `kernel`.
/// Runs `runs` (≥ 1) times and returns the last run's analyses with the
/// fastest run's times in seconds: (roots with radii, everything).
pub fn analyse_all(
    polys: &[Poly],
    runs: u32,
    kernel: Kernel,
    line: impl Fn(usize) -> String,
) -> Result<(Vec<Analysis>, (f64, f64)), AppError> {
    let (mut found, mut best) = ((Vec::new(), Vec::new()), (f64::INFINITY, f64::INFINITY));
    for _ in 0..runs.max(1) {
        // The previous run's results are freed first, as a single run finds them.
        drop(std::mem::take(&mut found));
        let start = std::time::Instant::now();
        let params = RootParams::default().with_kernel(kernel);
        let roots = find_roots_batch(polys, &params)
            .into_iter()
            .enumerate()
            .map(|(i, r)| r.map_err(|e| AppError::Numerical(format!("{}: {e}", line(i)))))
            .collect::<Result<Vec<Roots>, AppError>>()?;
        let half = start.elapsed().as_secs_f64();
        let verdicts = classify_all_with(polys, &roots, kernel);
        let all = start.elapsed().as_secs_f64();
        found = (roots, verdicts);
        if all < best.1 {
            best = (half, all);
        }
    }
    let analyses = found
        .0
        .into_iter()
        .zip(found.1)
        .map(|(roots, verdict)| Analysis { roots, verdict })
        .collect();
    Ok((analyses, best))
}

/// A root (or a cluster) as documents carry it: `{"im", "multiplicity",
/// "radius", "re"}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RootJson {
    pub im: f64,
    pub multiplicity: usize,
    pub radius: f64,
    pub re: f64,
}

impl RootJson {
    pub fn value(&self) -> Complex64 {
        Complex64::new(self.re, self.im)
    }
}

impl From<&Root> for RootJson {
    fn from(r: &Root) -> Self {
        RootJson {
            im: r.im,
            multiplicity: r.multiplicity,
            radius: r.radius,
            re: r.re,
        }
    }
}

/// The Routh–Hurwitz part of a verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RouthHurwitzJson {
    pub consistent_with_discs: bool,
    pub hurwitz: Vec<f64>,
    pub imag_axis: usize,
    pub lhp: usize,
    pub lienard_chipart: bool,
    pub rhp: usize,
}

/// The spectral abscissa max Re λ with its radius.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpectralAbscissaJson {
    pub radius: f64,
    pub value: f64,
}

impl Analysis {
    pub fn roots_json(&self) -> Vec<RootJson> {
        self.roots.roots.iter().map(RootJson::from).collect()
    }

    pub fn routh_hurwitz_json(&self) -> RouthHurwitzJson {
        let v = &self.verdict;
        RouthHurwitzJson {
            consistent_with_discs: v.consistent,
            hurwitz: v.hurwitz.to_vec(),
            imag_axis: v.routh.counts.imag_axis,
            lhp: v.routh.counts.lhp,
            lienard_chipart: v.lienard_chipart,
            rhp: v.routh.counts.rhp,
        }
    }

    pub fn stability(&self) -> Stability {
        self.verdict.stability
    }

    /// What decided the verdict.
    pub fn verdict_basis(&self) -> VerdictBasis {
        self.verdict.basis
    }

    /// Why the verdict is undecided, where it is.
    pub fn verdict_note(&self) -> Option<String> {
        self.verdict.note.map(str::to_string)
    }

    pub fn spectral_abscissa_json(&self) -> SpectralAbscissaJson {
        let (value, radius) = self.roots.spectral_abscissa();
        SpectralAbscissaJson { radius, value }
    }
}

/// How the readable output names a verdict's basis.
pub fn basis_words(basis: VerdictBasis) -> &'static str {
    match basis {
        VerdictBasis::Exact => "exact counts",
        VerdictBasis::RouthBalls => "Routh table in balls over the coefficient bounds",
        VerdictBasis::Structure => {
            "undamped structure (roots of q(lambda^2) real, negative, simple)"
        }
        _ => "root discs",
    }
}

/// The readable rows of roots: a header and one line per root or cluster.
pub fn root_rows(f: &mut dyn fmt::Write, roots: &[RootJson]) -> fmt::Result {
    writeln!(
        f,
        "  {:>24} {:>24} {:>10} {:>4}",
        "re", "im", "radius", "mult"
    )?;
    for r in roots {
        writeln!(
            f,
            "  {:>24.16e} {:>24.16e} {:>10.2e} {:>4}",
            r.re, r.im, r.radius, r.multiplicity
        )?;
    }
    Ok(())
}

/// An eigenvalue λ without a radius: `{"im", "re"}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LambdaJson {
    pub im: f64,
    pub re: f64,
}

impl From<Complex64> for LambdaJson {
    fn from(z: Complex64) -> Self {
        LambdaJson { im: z.im, re: z.re }
    }
}
