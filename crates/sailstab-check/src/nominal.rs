//! Appendix C's scale factors and Sec. IV's dimensional frequencies, from
//! the stated nominal values.

use crate::mm::engine_poly;
use crate::{rel, Check, Status};
use sailstab_model::mm::MmSpec;
use sailstab_model::nominal::{NominalInputs, Scales};
use sailstab_model::params::Value;
use sailstab_model::presets::paper_value;
use sailstab_poly::poly::Poly;
use serde_json::{json, Value as Json};

/// Compares computed numbers with printed ones (`paper_values.json` names):
/// agrees when each lies within half a unit of the printed last digit.
fn against_printed(
    name: &'static str,
    source: &'static str,
    computed: &[(&str, f64)],
    note: String,
) -> Check {
    let mut worst = 0.0f64;
    let mut all_within = true;
    let mut rows = Vec::new();
    for (key, value) in computed {
        let Some(pv) = paper_value(key) else {
            all_within = false;
            continue;
        };
        worst = worst.max(rel(*value, pv.value, 0.0));
        all_within &= (value - pv.value).abs() <= pv.half_width;
        rows.push(json!({"name": key, "printed": pv.value, "computed": value}));
    }
    Check {
        name: name.into(),
        source: source.into(),
        status: if all_within {
            Status::Agrees
        } else {
            Status::Disagrees
        },
        max_rel_diff: worst,
        worst_point: Json::Array(rows),
        criterion: "within half a unit of the printed last digit".into(),
        note,
    }
}

fn scales() -> Check {
    let s = Scales::from_inputs(&NominalInputs::default());
    against_printed(
        "nominal.scales",
        "sec:app:nominal_values",
        &[
            ("appc.m_s_kg", s.m_s),
            ("appc.t_s_s", s.t_s),
            ("appc.k_s_kg_per_s2", s.k_s),
            ("appc.gamma_s_kg_per_s", s.gamma_s),
            ("appc.i0_w_per_m2", s.i0),
        ],
        "m_s, t_s, k_s, Gamma_s and I0 from the stated sail mass, area, acceleration and geometry; agreement within the printed rounding".into(),
    )
}

fn frequencies() -> Check {
    let s = Scales::from_inputs(&NominalInputs::default());
    // Fig. 3(a), "column (a)" of Sec. IV, at Γ = 1e-3: below the λ5,6
    // bifurcation (Γ ≈ 0.0084), so that all three pairs oscillate.
    let spec = MmSpec {
        delta0: 0.1,
        epsilon: 0.1,
        phi: Value::Ratio(1.15),
        k: Value::Ratio(1.1),
        gamma: 1e-3,
    };
    let upper: Vec<f64> = spec
        .resolve()
        .ok()
        .and_then(|p| engine_poly(&p))
        .and_then(|c| Poly::new(&c).ok())
        .and_then(|p| p.roots().ok())
        .map(|r| {
            r.roots
                .iter()
                .filter(|x| x.im > 0.0)
                .map(|x| x.im)
                .collect()
        })
        .unwrap_or_default();
    // λ₁,₂ has |Im λ| ≈ 0.52 and λ₃,₄ ≈ 1.6 (Sec. III); λ₅,₆ is what remains.
    let nearest = |target: f64| {
        upper
            .iter()
            .copied()
            .min_by(|a, b| (a - target).abs().total_cmp(&(b - target).abs()))
    };
    let w12 = nearest(0.52).unwrap_or(f64::NAN);
    let w34 = nearest(1.6).unwrap_or(f64::NAN);
    let w56 = upper
        .iter()
        .copied()
        .filter(|&w| w != w12 && w != w34)
        .fold(0.0, f64::max);
    let per_s = |w: f64| s.per_second(w);
    against_printed(
        "nominal.frequencies",
        "sec:stability_analysis",
        &[
            ("sec4.omega12_rad_per_s", per_s(w12)),
            ("sec4.omega34_rad_per_s", per_s(w34)),
            ("sec4.omega56_rad_per_s", per_s(w56)),
        ],
        format!(
            "Im lambda / t_s at the Fig. 3(a) parameters, Gamma = 1e-3 (all pairs oscillate), with Appendix C's t_s = {:.3e} s: omega_12 = {:.1}, omega_34 = {:.1}, omega_56 = {:.1} rad/s against the printed 68, 560, 28",
            s.t_s,
            per_s(w12),
            per_s(w34),
            per_s(w56)
        ),
    )
}

pub(crate) fn checks() -> Vec<Check> {
    vec![scales(), frequencies()]
}
