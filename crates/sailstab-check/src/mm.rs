//! The MM sail: equations of motion, Λ₀…Λ₅, k_min and φ_min.

use crate::{compare_rhs, rel, Check, Sampler, Settings, Worst, WorstAgainst, AGREE_TOL};
use sailstab_model::dalembert::Engine;
use sailstab_model::geometry::MmGeometry;
use sailstab_model::linearise::linearise;
use sailstab_model::mm::{self, MmParams, MmSail};
use sailstab_poly::poly::Poly;
use sailstab_poly::verdict::routh::routh;
use serde_json::{json, Value as Json};

pub(crate) fn params_json(p: &MmParams) -> Json {
    json!({"delta0": p.delta0, "epsilon": p.epsilon, "phi": p.phi, "k": p.k, "gamma": p.gamma})
}

/// The characteristic polynomial of the engine's (first-principles)
/// equations at their solved equilibrium.
pub(crate) fn engine_poly(p: &MmParams) -> Option<Vec<f64>> {
    linearise(&Engine(MmGeometry(*p))).ok().map(|l| l.char_poly)
}

/// A root in the open right half-plane: the spectral abscissa max Re λ is
/// positive. (A root crossing the axis moves its real part linearly in the
/// parameter, so bisection on this sign locates the boundary to rounding; the
/// Routh table's zero test, 1e-9 relative, would blur it to ~1e-7.)
pub(crate) fn unstable(poly: &[f64]) -> bool {
    Poly::new(poly)
        .and_then(|p| p.roots())
        .map(|r| r.spectral_abscissa().0 > 0.0)
        .unwrap_or(true)
}

/// A root whose guaranteed disc lies entirely right of the axis (for
/// marginally stable systems, whose roots on the axis come back with real
/// parts of rounding size).
pub(crate) fn surely_unstable(poly: &[f64]) -> bool {
    Poly::new(poly)
        .and_then(|p| p.roots())
        .map(|r| r.roots.iter().any(|x| x.re - x.radius > 0.0))
        .unwrap_or(true)
}

/// The boundary of `unstable_at` in [lo, hi] by bisection to 1e-14 relative,
/// if the predicate is true at lo and false at hi (necessity and sufficiency
/// on this bracket), else `None`.
pub(crate) fn boundary(unstable_at: impl Fn(f64) -> Option<bool>, lo: f64, hi: f64) -> Option<f64> {
    if unstable_at(lo)? == unstable_at(hi)? || !unstable_at(lo)? {
        return None;
    }
    let (mut a, mut b) = (lo, hi);
    while (b - a) > 1e-14 * b.abs() {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if unstable_at(m)? {
            a = m;
        } else {
            b = m;
        }
    }
    Some(0.5 * (a + b))
}

/// The spectral abscissa max Re λ and its guaranteed radius.
pub(crate) fn abscissa(poly: &[f64]) -> Option<(f64, f64)> {
    Poly::new(poly)
        .and_then(|p| p.roots())
        .ok()
        .map(|r| r.spectral_abscissa())
}

/// How sharply a boundary located at `x` by the sign of the spectral
/// abscissa is determined: the abscissa is known to its radius r, and moves
/// with slope s across the boundary, so the sign is undetermined within
/// r/|s| of it. Returned relative to |x|, or `None` if the slope cannot be
/// measured (`abscissa_at` failing nearby).
pub(crate) fn boundary_uncertainty(
    abscissa_at: impl Fn(f64) -> Option<(f64, f64)>,
    x: f64,
) -> Option<f64> {
    let h = 1e-6 * x.abs();
    let (lo, hi, at) = (abscissa_at(x - h)?, abscissa_at(x + h)?, abscissa_at(x)?);
    let slope = (hi.0 - lo.0) / (2.0 * h);
    let radius = at.1.max(lo.1).max(hi.1);
    Some(radius / (slope.abs() * x.abs()))
}

/// A located boundary agrees with the printed formula within 1e-10 relative
/// or within twice its own uncertainty where that is larger.
pub(crate) const BOUNDARY_TOL: f64 = 1e-10;

/// The criterion text of a located boundary.
pub(crate) fn boundary_criterion() -> String {
    format!("rel. diff ≤ {BOUNDARY_TOL:.0e}, or twice the located boundary's own uncertainty (the abscissa radius over its slope) where larger, at every point")
}

fn with_k(p: &MmParams, k: f64) -> Option<MmParams> {
    MmParams::new(p.delta0, p.epsilon, p.phi, k, p.gamma).ok()
}

fn eom(s: &Settings) -> Check {
    let mut u = Sampler::new(s.seed ^ 0x11);
    let mut w = Worst::new();
    for _ in s.draws() {
        let p = u.mm();
        for _ in 0..4 {
            let z: [f64; 8] = std::array::from_fn(|i| {
                if i == 1 || i == 5 {
                    u.offset(1.0)
                } else {
                    u.offset(0.2)
                }
            });
            compare_rhs(
                &Engine(MmGeometry(p)),
                &MmSail::new(p),
                &z,
                &mut w,
                &params_json(&p),
            );
        }
    }
    w.into_check(
        "mm.eom",
        "eq:equations_of_motion_mm",
        AGREE_TOL,
        "d'Alembert engine (positions eq:positions_mm, forces eq:laser_force, eq:spring_force_mm) vs printed, at random states".into(),
    )
}

fn lambdas(s: &Settings) -> Vec<Check> {
    const NAMES: [&str; 6] = [
        "mm.Lambda0",
        "mm.Lambda1",
        "mm.Lambda2",
        "mm.Lambda3",
        "mm.Lambda4",
        "mm.Lambda5",
    ];
    let mut u = Sampler::new(s.seed ^ 0x12);
    let mut worst: Vec<Worst> = (0..6).map(|_| Worst::new()).collect();
    let mut ratio5 = Vec::new();
    for _ in s.draws() {
        let p = u.mm();
        let printed = mm::lambda_printed(&p);
        let Some(ad) = engine_poly(&p) else {
            worst
                .iter_mut()
                .for_each(|w| w.see(f64::NAN, || params_json(&p)));
            continue;
        };
        for i in 0..6 {
            let computed = ad[6 - i];
            worst[i].see(rel(printed[i], computed, 0.0), || {
                json!({"params": params_json(&p), "printed": printed[i], "first_principles": computed})
            });
        }
        ratio5.push(ad[1] / printed[5] * p.epsilon);
    }
    let ratio_note = if ratio5.iter().all(|r| (r - 1.0).abs() < 1e-10) {
        "; first principles = printed / epsilon at every point: Lambda5 = 2 Gamma/(epsilon(1 - epsilon)) = -tr J (errata E1)"
    } else {
        ""
    };
    worst
        .into_iter()
        .enumerate()
        .map(|(i, w)| {
            let note = format!(
                "printed Eq. eq:app:eom_coefficiences_mm vs the AD characteristic polynomial of the engine's equations{}",
                if i == 5 { ratio_note } else { "" }
            );
            w.into_check(NAMES[i], "eq:app:eom_coefficiences_mm", AGREE_TOL, note)
        })
        .collect()
}

fn k_min(s: &Settings) -> Check {
    k_min_against(s, mm::k_min)
}

/// The k_min check of `formula` (the printed Eq. `eq:kphi_min` in
/// [`checks`]; a wrong one in the tests).
pub(crate) fn k_min_against(s: &Settings, formula: fn(f64, f64, f64) -> f64) -> Check {
    let mut u = Sampler::new(s.seed ^ 0x13);
    let mut w = WorstAgainst::new();
    let mut undamped_at_zero = 0;
    let (mut n, mut bracketed) = (0, 0);
    for _ in s.draws() {
        let p = u.mm();
        let printed = formula(p.delta0, p.epsilon, p.phi);
        let poly = |k: f64| with_k(&p, k).and_then(|q| engine_poly(&q));
        let at = |k: f64| poly(k).map(|c| unstable(&c));
        let located = boundary(at, 0.5 * printed, 1.5 * printed);
        n += 1;
        bracketed += usize::from(located.is_some());
        let d = located.map_or(f64::INFINITY, |k| rel(k, printed, 0.0));
        let u = located
            .and_then(|k| boundary_uncertainty(|k| poly(k).and_then(|c| abscissa(&c)), k))
            .unwrap_or(0.0);
        w.see(d, BOUNDARY_TOL.max(2.0 * u), || json!({"params": params_json(&p), "k_min_printed": printed, "k_min_located": located, "uncertainty": u}));
        // Γ = 0: never asymptotically stable (roots stay on the axis or cross it).
        let undamped = MmParams::new(p.delta0, p.epsilon, p.phi, 2.0 * printed, 0.0)
            .ok()
            .and_then(|q| engine_poly(&q))
            .is_some_and(|c| routh(&c).counts.lhp < 6);
        undamped_at_zero += usize::from(undamped);
    }
    let note = format!(
        "boundary located by bisection in k on the sign of the spectral abscissa of the engine's AD polynomial; unstable below and stable above (necessary and sufficient on [k_min/2, 3k_min/2]) at {bracketed}/{n} points; with Gamma = 0 not asymptotically stable (Routh-Hurwitz) at {undamped_at_zero}/{n} points"
    );
    w.into_check("mm.k_min", "eq:kphi_min", boundary_criterion(), note)
}

fn phi_min(s: &Settings) -> Check {
    phi_min_against(s, mm::phi_min)
}

/// The φ_min check of `formula` (the printed Eq. `eq:kphi_min` in
/// [`checks`]; a wrong one in the tests).
pub(crate) fn phi_min_against(s: &Settings, formula: fn(f64, f64) -> f64) -> Check {
    let mut u = Sampler::new(s.seed ^ 0x14);
    let mut w = WorstAgainst::new();
    let (mut n, mut bracketed) = (0, 0);
    for _ in s.draws() {
        let p = u.mm();
        let printed = formula(p.delta0, p.epsilon);
        let k_ratio = p.k / mm::k_min(p.delta0, p.epsilon, p.phi);
        let poly = |phi: f64| {
            let k = k_ratio * mm::k_min(p.delta0, p.epsilon, phi);
            MmParams::new(p.delta0, p.epsilon, phi, k, p.gamma)
                .ok()
                .and_then(|q| engine_poly(&q))
        };
        let at = |phi: f64| poly(phi).map(|c| unstable(&c));
        let hi = (1.3 * printed).min(std::f64::consts::FRAC_PI_2 - 1e-3);
        let located = boundary(at, 0.7 * printed, hi);
        n += 1;
        bracketed += usize::from(located.is_some());
        let d = located.map_or(f64::INFINITY, |x| rel(x, printed, 0.0));
        let u = located
            .and_then(|x| boundary_uncertainty(|x| poly(x).and_then(|c| abscissa(&c)), x))
            .unwrap_or(0.0);
        w.see(d, BOUNDARY_TOL.max(2.0 * u), || json!({"params": params_json(&p), "k_ratio": k_ratio, "phi_min_printed": printed, "phi_min_located": located, "uncertainty": u}));
    }
    w.into_check(
        "mm.phi_min",
        "eq:kphi_min",
        boundary_criterion(),
        format!("boundary located by bisection in phi at fixed k/k_min and Gamma on the sign of the spectral abscissa of the engine's AD polynomial; unstable below and stable above (necessary and sufficient on [0.7, 1.3] phi_min) at {bracketed}/{n} points, independent of k/k_min and Gamma as printed"),
    )
}

pub(crate) fn checks(s: &Settings) -> Vec<Check> {
    let mut out = vec![eom(s)];
    out.extend(lambdas(s));
    out.push(k_min(s));
    out.push(phi_min(s));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The located boundaries agree with the printed formulas at many
    /// points, and a formula wrong by 1e-7 (relative) is caught.
    #[test]
    fn boundaries_agree_and_a_wrong_formula_does_not() {
        let s = Settings {
            samples: 200,
            seed: 7,
            stop: None,
        };
        assert!(phi_min_against(&s, mm::phi_min).agrees());
        assert!(k_min_against(&s, mm::k_min).agrees());
        let off = phi_min_against(&s, |d, e| mm::phi_min(d, e) * (1.0 + 1e-7));
        assert!(!off.agrees(), "{off:?}");
        let off = k_min_against(&s, |d, e, p| mm::k_min(d, e, p) * (1.0 + 1e-7));
        assert!(!off.agrees(), "{off:?}");
    }
}
