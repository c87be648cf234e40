//! The MA sail (Appendix B): equations of motion, time scale, the
//! linearisation point, Δ₁…Δ₃, the eigenvalues and the damped-modes claim.

use crate::{compare_rhs, rel, Check, Sampler, Settings, Status, Worst, AGREE_TOL};
use sailstab_model::dalembert::Engine;
use sailstab_model::geometry::{MaGeometry, MaInternalGeometry};
use sailstab_model::linearise::{char_poly_at, linearise};
use sailstab_model::ma::{self, MaParams, MaSail};
use sailstab_model::nominal::{ma_time_scale, ma_time_scale_printed, NominalInputs, Scales};
use sailstab_model::sail::Sail;
use sailstab_poly::poly::Poly;
use serde_json::{json, Value as Json};

fn params_json(p: &MaParams) -> Json {
    json!({"delta0": p.delta0, "phi": p.phi, "k": p.k, "gamma": p.gamma, "alpha0": p.alpha0})
}

fn eom(s: &Settings) -> Check {
    let mut u = Sampler::new(s.seed ^ 0x31);
    let mut w = Worst::new();
    for _ in s.draws() {
        let p = u.ma();
        for _ in 0..4 {
            let mut z: [f64; 8] = std::array::from_fn(|_| u.offset(0.1));
            z[3] += p.alpha0;
            compare_rhs(
                &Engine(MaGeometry(p)),
                &MaSail(p),
                &z,
                &mut w,
                &params_json(&p),
            );
        }
    }
    w.into_check(
        "ma.eom",
        "eq:app:equations_of_motion_ma",
        AGREE_TOL,
        "d'Alembert engine with the printed forces (eq:app:spring_force_ma) in units m_s = m1 vs printed; those spring forces sum to a net force 2f sin(alpha)(sin theta, -cos theta) on the sail: not internal (errata E6)".into(),
    )
}

fn time_scale() -> Check {
    let n = NominalInputs::default();
    let sc = Scales::from_inputs(&n);
    let (first, printed) = (
        ma_time_scale(sc.m1, n.l, sc.i0, n.area),
        ma_time_scale_printed(sc.m1, n.l, sc.i0, n.area),
    );
    let mut w = Worst::new();
    w.see(rel(printed, first, 0.0), || json!({"m1": sc.m1, "L": n.l, "I0": sc.i0, "A": n.area, "t_s_printed": printed, "t_s_first_principles": first}));
    w.into_check(
        "ma.time_scale",
        "eq:MLT_scale_factors_ma",
        AGREE_TOL,
        "the printed MA equations follow from d'Alembert's principle with t_s = sqrt(m1 L c/(I0 A)); the printed sqrt(M L c/(I0 A)) with M = 2 m1 is sqrt(2) larger (errata E3)".into(),
    )
}

fn equilibrium(s: &Settings) -> Check {
    let mut u = Sampler::new(s.seed ^ 0x32);
    let mut w = Worst::new();
    for _ in s.draws() {
        let p = u.ma();
        let Ok(lin) = linearise(&Engine(MaGeometry(p))) else {
            w.see(f64::NAN, || params_json(&p));
            continue;
        };
        let alpha = lin.equilibrium.state[3];
        w.see(rel(p.alpha0, alpha, 0.0), || {
            json!({"params": params_json(&p), "alpha_star": alpha, "residual_at_alpha0": ma::equilibrium_residual(&p, p.alpha0)})
        });
    }
    w.into_check(
        "ma.equilibrium",
        "sec:app:stability_analysis",
        AGREE_TOL,
        "the paper linearises about alpha = alpha0, where the laser torque is unbalanced; the engine's equilibrium alpha* solves k(alpha0 - alpha) = laser torque (errata E4)".into(),
    )
}

/// Λ₁₀, Λ₂₁, Λ₂₂ from the product (λ² + Γλ + Λ₁₀)(λ⁴ + Λ₂₁λ² + Λ₂₂).
fn factor_coefficients(c: &[f64], gamma: f64) -> (f64, f64, f64) {
    let l21 = c[3] / gamma;
    let l22 = c[5] / gamma;
    (c[2] - l21, l21, l22)
}

fn engine_at_alpha0(p: &MaParams) -> Option<Vec<f64>> {
    let sail = Engine(MaGeometry(*p));
    char_poly_at(&sail, &sail.paper_point()).ok()
}

fn deltas(s: &Settings) -> Vec<Check> {
    let mut u = Sampler::new(s.seed ^ 0x33);
    let mut w: Vec<Worst> = (0..3).map(|_| Worst::new()).collect();
    for _ in s.draws() {
        let p = u.ma();
        let Some(c) = engine_at_alpha0(&p) else {
            w.iter_mut()
                .for_each(|x| x.see(f64::NAN, || params_json(&p)));
            continue;
        };
        let (l10, l21, l22) = factor_coefficients(&c, p.gamma);
        let first = [l10 - p.k, l21 / 2.0, 1.0 - 4.0 * l22 / (l21 * l21)];
        let printed = [
            ma::delta1(&p, p.alpha0),
            ma::delta2(&p, p.alpha0),
            ma::delta3_printed(&p),
        ];
        for i in 0..3 {
            w[i].see(rel(printed[i], first[i], 0.0), || {
                json!({"params": params_json(&p), "printed": printed[i], "first_principles": first[i]})
            });
        }
    }
    let names = ["ma.Delta1", "ma.Delta2", "ma.Delta3"];
    w.into_iter()
        .enumerate()
        .map(|(i, x)| {
            x.into_check(
                names[i],
                "eq:app:stab_conds_ma_Deltas",
                AGREE_TOL,
                "from the engine's AD polynomial at the paper's point alpha = alpha0 (not an equilibrium: ma.equilibrium)".into(),
            )
        })
        .collect()
}

fn roots(c: &[f64]) -> Vec<num_complex::Complex64> {
    Poly::new(c)
        .and_then(|p| p.roots())
        .map(|r| {
            r.roots
                .iter()
                .flat_map(|x| std::iter::repeat_n(x.value(), x.multiplicity))
                .collect()
        })
        .unwrap_or_default()
}

fn eigenvalues(s: &Settings) -> Check {
    let mut u = Sampler::new(s.seed ^ 0x34);
    let mut w = Worst::new();
    for _ in s.draws() {
        let p = u.ma();
        let computed = engine_at_alpha0(&p).map(|c| roots(&c)).unwrap_or_default();
        let d = ma::eigenvalues_printed(&p)
            .iter()
            .map(|l| {
                computed
                    .iter()
                    .map(|r| (l - r).norm() / l.norm().max(r.norm()).max(1e-300))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        w.see(d, || json!({"params": params_json(&p)}));
    }
    w.into_check(
        "ma.eigenvalues",
        "eq:app:eigenvalues_ma",
        AGREE_TOL,
        "printed eigenvalues vs roots of the engine's AD polynomial at alpha0: the second line should read +-i sqrt(Delta2){1 +- sqrt(Delta3)}^(1/2) (errata E5)".into(),
    )
}

/// The claim that at best two modes are damped and four are not, at the
/// true equilibrium of the MA sail with an internal torsion spring.
fn damped_modes(s: &Settings) -> Check {
    let mut u = Sampler::new(s.seed ^ 0x35);
    let (mut violations, mut n, mut printed_unstable) = (0usize, 0usize, 0usize);
    let mut worst = Json::Null;
    for _ in s.draws() {
        let p = u.ma();
        let Ok(lin) = linearise(&Engine(MaInternalGeometry(p))) else {
            continue;
        };
        n += 1;
        let r = roots(&lin.char_poly);
        let size = r.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let damped = r.iter().filter(|z| z.re < -1e-9 * size).count();
        let growing = r.iter().filter(|z| z.re > 1e-9 * size).count();
        if damped > 2 || growing > 0 {
            violations += 1;
            worst = json!({"params": params_json(&p), "damped": damped, "growing": growing});
        }
        let printed_forces = linearise(&Engine(MaGeometry(p)))
            .ok()
            .map(|l| roots(&l.char_poly));
        if printed_forces.is_some_and(|r| r.iter().any(|z| z.re > 1e-9 * size)) {
            printed_unstable += 1;
        }
    }
    let frac = if n == 0 {
        f64::INFINITY
    } else {
        violations as f64 / n as f64
    };
    Check {
        name: "ma.damped_modes".into(),
        source: "sec:app:stability_analysis".into(),
        status: if violations == 0 && n > 0 { Status::Agrees } else { Status::Disagrees },
        max_rel_diff: frac,
        worst_point: worst,
        criterion: "no violating point".into(),
        note: format!(
            "fraction of points violating 'at most two damped modes, none growing' with an internal torsion spring at the true equilibrium ({violations}/{n}); with the printed (non-internal) spring forces the true equilibrium is unstable at {printed_unstable}/{n} points (errata E4, E6)"
        ),
    }
}

pub(crate) fn checks(s: &Settings) -> Vec<Check> {
    let mut out = vec![eom(s), time_scale(), equilibrium(s)];
    out.extend(deltas(s));
    out.push(eigenvalues(s));
    out.push(damped_modes(s));
    out
}
