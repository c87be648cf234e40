//! The roots-and-verdict part of the JSON documents, specified once:
//! `"roots"`/`"eigenvalues"`: `[{"re", "im", "radius", "multiplicity"}]`,
//! `"stability"`: `asymptotically_stable` | `marginally_stable` | `unstable`,
//! `"routh_hurwitz"`: `{"rhp", "imag_axis", "lhp", "hurwitz": [Δ1…Δn],
//! "lienard_chipart", "consistent_with_discs"}`, `"spectral_abscissa"`:
//! `{"value", "radius"}`.

use crate::error::CliError;
use sailstab_poly::aberth::AberthParams;
use sailstab_poly::poly::Poly;
use sailstab_poly::roots::{find_roots_batch, Roots};
use sailstab_poly::stability::{classify, Verdict};
use serde_json::{json, Value as Json};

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

/// The roots of many polynomials in batches ([`find_roots_batch`]), the
/// first failure being the error; [`sailstab_poly::stability::classify_all`] then gives their
/// verdicts (as [`analyse`] does for one).
pub fn roots_all(polys: &[Poly]) -> Result<Vec<Roots>, CliError> {
    find_roots_batch(polys, &AberthParams::default())
        .into_iter()
        .map(|r| r.map_err(|e| CliError::Numerical(e.to_string())))
        .collect()
}

impl Analysis {
    pub fn roots_json(&self) -> Json {
        Json::Array(
            self.roots
                .roots
                .iter()
                .map(|r| json!({"re": r.re, "im": r.im, "radius": r.radius, "multiplicity": r.multiplicity}))
                .collect(),
        )
    }

    pub fn routh_hurwitz_json(&self) -> Json {
        let v = &self.verdict;
        json!({
            "rhp": v.routh.counts.rhp,
            "imag_axis": v.routh.counts.imag_axis,
            "lhp": v.routh.counts.lhp,
            "hurwitz": v.hurwitz.as_slice(),
            "lienard_chipart": v.lienard_chipart,
            "consistent_with_discs": v.consistent,
        })
    }

    pub fn stability(&self) -> &'static str {
        self.verdict.stability.as_str()
    }

    pub fn spectral_abscissa_json(&self) -> Json {
        let (value, radius) = self.roots.spectral_abscissa();
        json!({"value": value, "radius": radius})
    }
}
