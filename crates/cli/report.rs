//! The roots-and-verdict part of the JSON documents, specified once:
//! `"roots"`/`"eigenvalues"`: `[{"re", "im", "radius", "multiplicity"}]`,
//! `"stability"`: `asymptotically_stable` | `marginally_stable` | `unstable`,
//! `"routh_hurwitz"`: `{"rhp", "imag_axis", "lhp", "hurwitz": [Δ1…Δn],
//! "lienard_chipart", "consistent_with_discs"}`, `"spectral_abscissa"`:
//! `{"value", "radius"}`.
//!
//! Fields are declared in alphabetical order, as every JSON object of the
//! tool writes its keys. The readable root rows are here too ([`root_rows`]).

use crate::error::CliError;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::RootParams;
use sailstab_poly::roots::{find_roots_batch, Kernel, Root, Roots};
use sailstab_poly::verdict::{classify, classify_all_with, Verdict};
use serde::Serialize;
use std::borrow::Cow;
use std::fmt;

/// Roots, verdict and Routh–Hurwitz data of `p`.
pub struct Analysis {
    pub roots: Roots,
    pub verdict: Verdict,
}

/// Finds the roots of `p` and classifies it; non-convergence is exit status 1.
pub fn analyse(p: &Poly) -> Result<Analysis, CliError> {
    let roots = p.roots()?;
    let verdict = classify(p, &roots);
    Ok(Analysis { roots, verdict })
}

/// [`analyse`] for many polynomials: the roots in batches
/// ([`find_roots_batch`]), the first failure being the error, then the
/// verdicts in batches ([`classify_all_with`]), by `kernel`. Runs `runs` (≥ 1) times and
/// returns the last run's analyses with the fastest run's times in seconds:
/// (roots with radii, everything).
pub fn analyse_all(
    polys: &[Poly],
    runs: u32,
    kernel: Kernel,
) -> Result<(impl Iterator<Item = Analysis>, (f64, f64)), CliError> {
    let (mut found, mut best) = ((Vec::new(), Vec::new()), (f64::INFINITY, f64::INFINITY));
    for _ in 0..runs.max(1) {
        // The previous run's results are freed first, as a single run finds them.
        drop(std::mem::take(&mut found));
        let start = std::time::Instant::now();
        let params = RootParams {
            kernel,
            ..RootParams::default()
        };
        let roots = find_roots_batch(polys, &params)
            .into_iter()
            .map(|r| r.map_err(|e| CliError::Numerical(e.to_string())))
            .collect::<Result<Vec<Roots>, CliError>>()?;
        let half = start.elapsed().as_secs_f64();
        let verdicts = classify_all_with(polys, &roots, kernel);
        let all = start.elapsed().as_secs_f64();
        found = (roots, verdicts);
        if all < best.1 {
            best = (half, all);
        }
    }
    // Paired only as they are printed, without a vector of them.
    let analyses = found
        .0
        .into_iter()
        .zip(found.1)
        .map(|(roots, verdict)| Analysis { roots, verdict });
    Ok((analyses, best))
}

/// A root as JSON: `{"im", "multiplicity", "radius", "re"}`.
#[derive(Debug, Clone, Serialize)]
pub struct RootJson {
    pub im: f64,
    pub multiplicity: usize,
    pub radius: f64,
    pub re: f64,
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

/// The Routh–Hurwitz part of a verdict as JSON.
#[derive(Serialize)]
pub struct RouthHurwitzJson<'a> {
    pub consistent_with_discs: bool,
    pub hurwitz: Cow<'a, [f64]>,
    pub imag_axis: usize,
    pub lhp: usize,
    pub lienard_chipart: bool,
    pub rhp: usize,
}

impl RouthHurwitzJson<'_> {
    /// The same view owning its determinants.
    pub fn into_owned(self) -> RouthHurwitzJson<'static> {
        RouthHurwitzJson {
            consistent_with_discs: self.consistent_with_discs,
            hurwitz: Cow::Owned(self.hurwitz.into_owned()),
            imag_axis: self.imag_axis,
            lhp: self.lhp,
            lienard_chipart: self.lienard_chipart,
            rhp: self.rhp,
        }
    }
}

/// The spectral abscissa with its radius as JSON.
#[derive(Serialize)]
pub struct SpectralAbscissaJson {
    pub radius: f64,
    pub value: f64,
}

impl Analysis {
    pub fn roots_json(&self) -> Vec<RootJson> {
        self.roots.roots.iter().map(RootJson::from).collect()
    }

    pub fn routh_hurwitz_json(&self) -> RouthHurwitzJson<'_> {
        let v = &self.verdict;
        RouthHurwitzJson {
            consistent_with_discs: v.consistent,
            hurwitz: Cow::Borrowed(v.hurwitz.as_slice()),
            imag_axis: v.routh.counts.imag_axis,
            lhp: v.routh.counts.lhp,
            lienard_chipart: v.lienard_chipart,
            rhp: v.routh.counts.rhp,
        }
    }

    pub fn stability(&self) -> &'static str {
        self.verdict.stability.as_str()
    }

    /// `discs` or `exact`: what decided the verdict.
    pub fn verdict_basis(&self) -> &'static str {
        self.verdict.basis.as_str()
    }

    pub fn spectral_abscissa_json(&self) -> SpectralAbscissaJson {
        let (value, radius) = self.roots.spectral_abscissa();
        SpectralAbscissaJson { radius, value }
    }
}

/// The readable rows of `roots`: a header and one line per root or cluster.
pub fn root_rows(f: &mut dyn fmt::Write, roots: &Roots) -> fmt::Result {
    writeln!(
        f,
        "  {:>24} {:>24} {:>10} {:>4}",
        "re", "im", "radius", "mult"
    )?;
    for r in &roots.roots {
        writeln!(
            f,
            "  {:>24.16e} {:>24.16e} {:>10.2e} {:>4}",
            r.re, r.im, r.radius, r.multiplicity
        )?;
    }
    Ok(())
}
