//! The simple rigid sail (Appendix A): Λ₂, Λ₄ and φ_min.

use crate::mm::{boundary, surely_unstable};
use crate::{rel, Check, Sampler, Settings, Worst, AGREE_TOL};
use sailstab_model::dalembert::Engine;
use sailstab_model::geometry::SimpleGeometry;
use sailstab_model::linearise::linearise;
use sailstab_model::simple::{self, SimpleParams};
use serde_json::json;

fn engine_poly(p: &SimpleParams) -> Option<Vec<f64>> {
    linearise(&Engine(SimpleGeometry(*p)))
        .ok()
        .map(|l| l.char_poly)
}

fn lambdas(s: &Settings) -> Vec<Check> {
    let mut u = Sampler::new(s.seed ^ 0x21);
    let (mut w2, mut w4) = (Worst::new(), Worst::new());
    for _ in s.draws() {
        let p = u.simple();
        let point = || json!({"delta0": p.delta0, "phi": p.phi});
        let Some(c) = engine_poly(&p) else {
            w2.see(f64::NAN, point);
            w4.see(f64::NAN, point);
            continue;
        };
        // λ⁴ + Λ₄λ² + Λ₂: the odd coefficients vanish exactly (no damping).
        w4.see(
            rel(simple::lambda4(&p), c[2], 0.0).max(c[1].abs() + c[3].abs()),
            point,
        );
        w2.see(rel(simple::lambda2(&p), c[4], 0.0), point);
    }
    let note = "printed Eq. eq:app:characteristic_simple vs the AD characteristic polynomial of the engine's equations";
    vec![
        w2.into_check(
            "simple.Lambda2",
            "eq:app:characteristic_simple",
            AGREE_TOL,
            note.into(),
        ),
        w4.into_check(
            "simple.Lambda4",
            "eq:app:characteristic_simple",
            AGREE_TOL,
            note.into(),
        ),
    ]
}

fn phi_min(s: &Settings) -> Check {
    let mut u = Sampler::new(s.seed ^ 0x22);
    let mut w = Worst::new();
    let mut corrected = 0.0f64;
    for _ in s.draws() {
        let d = u.uniform(0.0, 1.0);
        let printed = simple::phi_min_printed(d);
        let first = simple::phi_min(d);
        let at = |phi: f64| {
            simple::SimpleSpec {
                delta0: d,
                phi: sailstab_model::params::Value::Absolute(phi),
            }
            .resolve()
            .ok()
            .and_then(|p| engine_poly(&p))
            .map(|c| surely_unstable(&c))
        };
        let located = boundary(at, 0.5 * first, (1.5 * first).min(1.5));
        let diff = located.map_or(f64::INFINITY, |x| rel(x, printed, 0.0));
        corrected = corrected.max(located.map_or(f64::INFINITY, |x| rel(x, first, 0.0)));
        w.see(
            diff,
            || json!({"delta0": d, "phi_min_printed": printed, "phi_min_located": located}),
        );
    }
    w.into_check(
        "simple.phi_min",
        "sec:app:characteristic_polynomial_simple",
        1e-10,
        format!("boundary of marginal stability located by bisection in phi on roots whose guaranteed discs lie right of the axis; it is arctan(sqrt(2(1 + delta0))/(2 + delta0)), the printed argument lacks the square root (errata E2; corrected formula max rel. diff {corrected:.1e})"),
    )
}

pub(crate) fn checks(s: &Settings) -> Vec<Check> {
    let mut out = lambdas(s);
    out.push(phi_min(s));
    out
}
