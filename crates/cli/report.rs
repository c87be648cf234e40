//! The roots-and-verdict part of the JSON documents, specified once:
//! `"roots"`/`"eigenvalues"`: `[{"re", "im", "radius", "multiplicity"}]`,
//! `"stability"`: `asymptotically_stable` | `marginally_stable` | `unstable`,
//! `"routh_hurwitz"`: `{"rhp", "imag_axis", "lhp", "hurwitz": [Δ1…Δn],
//! "lienard_chipart", "consistent_with_discs"}`, `"spectral_abscissa"`:
//! `{"value", "radius"}`.
//!
//! They are written through typed views (serde's derive), not built as
//! `serde_json::Value` maps: a map per root cost `sailstab roots --json`
//! most of its time. Fields are declared in alphabetical order, the order
//! the maps wrote them in, so that the output is unchanged.

use crate::error::CliError;
use sailstab_poly::aberth::AberthParams;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::{find_roots_batch, Roots};
use sailstab_poly::stability::{classify, classify_all, Verdict};
use serde::Serialize;

/// Roots, verdict and Routh–Hurwitz data of `p`.
pub struct Analysis {
    pub roots: Roots,
    pub verdict: Verdict,
}

/// Finds the roots of `p` and classifies it; non-convergence is exit status 1.
pub fn analyse(p: &Poly) -> Result<Analysis, CliError> {
    let roots = p.roots().map_err(|e| CliError::Numerical(e.to_string()))?;
    let verdict = classify(p, &roots);
    Ok(Analysis { roots, verdict })
}

/// [`analyse`] for many polynomials: the roots in batches
/// ([`find_roots_batch`]), the first failure being the error, then the
/// verdicts in batches ([`classify_all`]). Runs `runs` (≥ 1) times and
/// returns the last run's analyses with the fastest run's times in seconds:
/// (roots with radii, everything).
pub fn analyse_all(
    polys: &[Poly],
    runs: u32,
) -> Result<(impl Iterator<Item = Analysis>, (f64, f64)), CliError> {
    let (mut found, mut best) = ((Vec::new(), Vec::new()), (f64::INFINITY, f64::INFINITY));
    for _ in 0..runs.max(1) {
        // The previous run's results are freed first, as a single run finds them.
        drop(std::mem::take(&mut found));
        let start = std::time::Instant::now();
        let roots = find_roots_batch(polys, &AberthParams::default())
            .into_iter()
            .map(|r| r.map_err(|e| CliError::Numerical(e.to_string())))
            .collect::<Result<Vec<Roots>, CliError>>()?;
        let half = start.elapsed().as_secs_f64();
        let verdicts = classify_all(polys, &roots);
        let all = start.elapsed().as_secs_f64();
        found = (roots, verdicts);
        if all < best.1 {
            best = (half, all);
        }
    }
    // Paired only as they are printed (a vector of them cost a quarter of
    // the timed time in fresh memory).
    let analyses = found
        .0
        .into_iter()
        .zip(found.1)
        .map(|(roots, verdict)| Analysis { roots, verdict });
    Ok((analyses, best))
}

/// A root as JSON: `{"im", "multiplicity", "radius", "re"}`.
#[derive(Serialize)]
pub struct RootJson {
    im: f64,
    multiplicity: usize,
    radius: f64,
    re: f64,
}

/// The Routh–Hurwitz part of a verdict as JSON.
#[derive(Serialize)]
pub struct RouthHurwitzJson<'a> {
    consistent_with_discs: bool,
    hurwitz: &'a [f64],
    imag_axis: usize,
    lhp: usize,
    lienard_chipart: bool,
    rhp: usize,
}

/// The spectral abscissa with its radius as JSON.
#[derive(Serialize)]
pub struct SpectralAbscissaJson {
    radius: f64,
    value: f64,
}

impl Analysis {
    pub fn roots_json(&self) -> Vec<RootJson> {
        self.roots
            .roots
            .iter()
            .map(|r| RootJson {
                im: r.im,
                multiplicity: r.multiplicity,
                radius: r.radius,
                re: r.re,
            })
            .collect()
    }

    pub fn routh_hurwitz_json(&self) -> RouthHurwitzJson<'_> {
        let v = &self.verdict;
        RouthHurwitzJson {
            consistent_with_discs: v.consistent,
            hurwitz: v.hurwitz.as_slice(),
            imag_axis: v.routh.counts.imag_axis,
            lhp: v.routh.counts.lhp,
            lienard_chipart: v.lienard_chipart,
            rhp: v.routh.counts.rhp,
        }
    }

    pub fn stability(&self) -> &'static str {
        self.verdict.stability.as_str()
    }

    pub fn spectral_abscissa_json(&self) -> SpectralAbscissaJson {
        let (value, radius) = self.roots.spectral_abscissa();
        SpectralAbscissaJson { radius, value }
    }
}
