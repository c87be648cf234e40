//! `sailstab locate ep` and `locate ep-curve`: exceptional points in Γ.
//!
//! The characteristic polynomial is affine in Γ (checked at Γ = 0, 1, 2):
//! P = A + ΓB, so every real double root, for every Γ, is a real root of
//! W = A′B − AB′ ([`sailstab_poly::pencil`]), found with a guaranteed radius.
//!
//! `ep` JSON: `{"model", "params", "points": [{"gamma", "lambda": {"re", "im"},
//! "radius", "kind", "residual"}]}`; `kind` is `complex_to_real` (a pair
//! turns real as Γ grows), `real_to_complex`, or `double_real_root`.
//! `ep-curve` JSON: `{"model", "x", "curve": [{X, "k", "k_ratio", "points":
//! [{"gamma", "gamma_over_sqrt_k_ratio", "lambda": {…}, "kind", "radius",
//! "residual"}], "note"}], "points": [{X, "k", "k_ratio", "gamma",
//! "gamma_over_sqrt_k_ratio", "lambda", "kind", "radius", "residual"}]}`:
//! `curve` has a row for every requested value (its
//! `points` empty and a `note` where there is no exceptional point),
//! `points` every exceptional point with its row's values; X is the swept
//! parameter's value under its name, and `k`, `k_ratio`,
//! `gamma_over_sqrt_k_ratio` appear where the model has k and k_min.

use crate::analysis::LambdaJson;
use crate::axis::{Axis, AxisRequest};
use crate::document::{count, Document};
use crate::error::{field_is, usage, AppError};
use crate::sail::SailRequest;
use crate::work::Work;
use num_complex::Complex64;
use sailstab_poly::pencil::{real_double_roots, Meeting};
use sailstab_poly::poly::Poly;
use sailstab_sails::any::{CharPolyRoute, ParamValues, SailSpec};
use serde::ser::{Serialize, SerializeMap, Serializer};
use serde::{Deserialize, Deserializer};
use std::fmt;

/// `sailstab locate ep`: every exceptional point in Γ > 0 of a sail (its
/// own Γ is what is solved for).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EpRequest {
    pub sail: SailRequest,
}

/// `sailstab locate ep-curve`: the exceptional points in Γ as another
/// parameter runs along an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct EpCurveRequest {
    pub sail: SailRequest,
    pub x: Axis,
}

impl EpCurveRequest {
    /// The default axis' parameter and number of points.
    pub const X: &'static str = "k_ratio";
    pub const POINTS: usize = 21;

    /// The request, checked: the axis against the sail, and not Γ itself.
    pub fn new(sail: SailRequest, x: &AxisRequest) -> Result<Self, AppError> {
        let x = x.resolve("x", &sail)?;
        if x.name == "gamma" {
            return Err(usage(format!(
                "{}: the curve gives gamma at each x; choose another parameter",
                field_is("x", "gamma")
            )));
        }
        Ok(EpCurveRequest { sail, x })
    }
}

/// A located exceptional point.
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
pub struct Ep {
    pub gamma: f64,
    pub kind: String,
    pub lambda: LambdaJson,
    pub radius: f64,
    pub residual: f64,
}

/// The characteristic polynomial at damping Γ.
fn poly_at(s: &SailSpec, gamma: f64) -> Result<Poly, AppError> {
    let p = s
        .with("gamma", gamma)?
        .resolve()?
        .char_poly(CharPolyRoute::Default)?;
    Ok(Poly::new(&p)?)
}

/// Whether λ's two nearest roots at Γ are real.
fn near_pair_is_real(s: &SailSpec, gamma: f64, lambda: f64) -> Result<bool, AppError> {
    let r = poly_at(s, gamma)?.roots()?;
    let mut near: Vec<(f64, f64)> = r
        .roots
        .iter()
        .flat_map(|x| std::iter::repeat_n((x.re, x.im), x.multiplicity))
        .collect();
    near.sort_by(|a, b| ((a.0 - lambda).hypot(a.1)).total_cmp(&(b.0 - lambda).hypot(b.1)));
    Ok(near.iter().take(2).all(|z| z.1 == 0.0))
}

/// All exceptional points in Γ > 0 for the sail `s`, by Γ.
fn exceptional_points(s: &SailSpec) -> Result<Vec<Ep>, AppError> {
    Ok(double_roots(s)?.0)
}

/// The real double roots in Γ > 0, by Γ: the exceptional points (two roots
/// parting like √|Γ − Γ₀|), and the crossings (a root that does not move
/// with Γ met by one that does: two branches crossing, no exceptional
/// point; kind `crossing`).
pub(crate) fn double_roots(s: &SailSpec) -> Result<(Vec<Ep>, Vec<Ep>), AppError> {
    let (p0, b) = s.gamma_pencil()?;
    let roots = real_double_roots(&p0, &b)?;
    let (mut eps, mut crossings) = (Vec::new(), Vec::new());
    for d in roots.into_iter().filter(|d| d.t > 0.0) {
        let (g, l) = (d.t, d.lambda.re);
        let p = poly_at(s, g)?;
        let (v, dv) = p.eval_with_derivative(Complex64::new(l, 0.0));
        let scale: f64 = p
            .coeffs()
            .iter()
            .rev()
            .enumerate()
            .map(|(i, c)| c.abs() * l.abs().powi(i as i32))
            .sum();
        let residual = v.norm().max(dv.norm() * l.abs().max(1.0)) / scale.max(f64::MIN_POSITIVE);
        let kind = if d.meeting == Meeting::Crossing {
            "crossing"
        } else {
            let (before, after) = (
                near_pair_is_real(s, g * (1.0 - 1e-6), l)?,
                near_pair_is_real(s, g * (1.0 + 1e-6), l)?,
            );
            match (before, after) {
                (false, true) => "complex_to_real",
                (true, false) => "real_to_complex",
                _ => "double_real_root",
            }
        };
        let ep = Ep {
            gamma: g,
            kind: kind.into(),
            lambda: LambdaJson { im: 0.0, re: l },
            radius: d.lambda.radius,
            residual,
        };
        match d.meeting {
            Meeting::Branch => eps.push(ep),
            Meeting::Crossing => crossings.push(ep),
        }
    }
    eps.sort_by(|a, b| a.gamma.total_cmp(&b.gamma));
    crossings.sort_by(|a, b| a.gamma.total_cmp(&b.gamma));
    Ok((eps, crossings))
}

/// The document of `locate ep`: the exceptional points, and apart from
/// them the crossings of two branches (double roots that are not
/// exceptional).
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
pub struct EpDocument {
    pub crossings: Vec<Ep>,
    pub model: String,
    pub params: ParamValues,
    pub points: Vec<Ep>,
}

impl fmt::Display for EpDocument {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "exceptional points in gamma > 0 ({} model): {}",
            self.model,
            self.points.len()
        )?;
        writeln!(
            f,
            "  {:>24} {:>24} {:>10} {:>10}  kind",
            "gamma", "lambda", "radius", "residual"
        )?;
        for e in self.points.iter().chain(&self.crossings) {
            writeln!(
                f,
                "  {:>24.16e} {:>24.16e} {:>10.2e} {:>10.2e}  {}",
                e.gamma, e.lambda.re, e.radius, e.residual, e.kind
            )?;
        }
        if !self.crossings.is_empty() {
            writeln!(
                f,
                "({}: a root that does not move with gamma met by one that does, no exceptional point)",
                count(self.crossings.len(), "crossing")
            )?;
        }
        Ok(())
    }
}

impl Document for EpDocument {}

/// The exceptional points the request asks for.
pub fn ep(r: &EpRequest) -> Result<EpDocument, AppError> {
    let s = r.sail.spec();
    let sail = s.resolve()?;
    let (points, crossings) = double_roots(s)?;
    Ok(EpDocument {
        crossings,
        model: sail.name().to_string(),
        params: sail.values(),
        points,
    })
}

/// One requested point of the curve and the exceptional points there
/// (none, one or more).
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePoint {
    pub x: f64,
    pub k: Option<f64>,
    pub k_ratio: Option<f64>,
    pub eps: Vec<Ep>,
}

/// The document of `locate ep-curve`: a row for every requested value.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveDocument {
    pub model: String,
    pub x: String,
    pub rows: Vec<CurvePoint>,
}

/// Why a requested value has no exceptional point.
const NO_EP: &str = "no exceptional point in gamma > 0";

/// An exceptional point of the curve as a JSON object; with `row`, its
/// row's values too (the flat `points` list).
struct PointJson<'a> {
    name: &'a str,
    row: Option<&'a CurvePoint>,
    k_ratio: Option<f64>,
    ep: &'a Ep,
}

impl Serialize for PointJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let (name, ep) = (self.name, self.ep);
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("gamma", &ep.gamma)?;
        if let Some(kr) = self.k_ratio {
            m.serialize_entry("gamma_over_sqrt_k_ratio", &(ep.gamma / kr.sqrt()))?;
        }
        if let Some(p) = self.row {
            if let Some(k) = p.k.filter(|_| name != "k") {
                m.serialize_entry("k", &k)?;
            }
            if let Some(kr) = p.k_ratio.filter(|_| name != "k_ratio") {
                m.serialize_entry("k_ratio", &kr)?;
            }
        }
        m.serialize_entry("kind", &ep.kind)?;
        m.serialize_entry("lambda", &ep.lambda)?;
        m.serialize_entry("radius", &ep.radius)?;
        m.serialize_entry("residual", &ep.residual)?;
        if let Some(p) = self.row {
            m.serialize_entry(name, &p.x)?;
        }
        m.end()
    }
}

/// A requested value with its exceptional points (the `curve` list).
struct RowJson<'a>(&'a str, &'a CurvePoint);

impl Serialize for RowJson<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let (name, p) = (self.0, self.1);
        let eps: Vec<PointJson> = p
            .eps
            .iter()
            .map(|ep| PointJson {
                name,
                row: None,
                k_ratio: p.k_ratio,
                ep,
            })
            .collect();
        let mut m = s.serialize_map(None)?;
        if let Some(k) = p.k.filter(|_| name != "k") {
            m.serialize_entry("k", &k)?;
        }
        if let Some(kr) = p.k_ratio.filter(|_| name != "k_ratio") {
            m.serialize_entry("k_ratio", &kr)?;
        }
        m.serialize_entry("note", &eps.is_empty().then_some(NO_EP))?;
        m.serialize_entry("points", &eps)?;
        m.serialize_entry(name, &p.x)?;
        m.end()
    }
}

/// JSON: `{"model", "x", "curve": [a row per requested value, its
/// exceptional points under "points", "note" where there are none],
/// "points": [every exceptional point with its row's values]}`.
impl Serialize for CurveDocument {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let name = self.x.as_str();
        let curve: Vec<RowJson> = self.rows.iter().map(|p| RowJson(name, p)).collect();
        let points: Vec<PointJson> = self
            .rows
            .iter()
            .flat_map(|p| {
                p.eps.iter().map(move |ep| PointJson {
                    name,
                    row: Some(p),
                    k_ratio: p.k_ratio,
                    ep,
                })
            })
            .collect();
        let mut m = s.serialize_map(Some(4))?;
        m.serialize_entry("curve", &curve)?;
        m.serialize_entry("model", &self.model)?;
        m.serialize_entry("points", &points)?;
        m.serialize_entry("x", &self.x)?;
        m.end()
    }
}

/// A row of the `curve` list as it is read: the swept value under its
/// name, k and k/k_min where they are not the swept one, the points.
type RowMap = serde_json::Map<String, serde_json::Value>;

#[derive(Deserialize)]
struct CurveJson {
    curve: Vec<RowMap>,
    model: String,
    x: String,
}

impl<'de> Deserialize<'de> for CurveDocument {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let j = CurveJson::deserialize(d)?;
        let name = j.x.as_str();
        let rows = j
            .curve
            .into_iter()
            .map(|row| {
                let num = |key: &str| row.get(key).and_then(|v| v.as_f64());
                let x = num(name)
                    .ok_or_else(|| D::Error::custom(format!("a curve row without {name}")))?;
                let eps: Vec<Ep> = match row.get("points") {
                    Some(p) => serde_json::from_value(p.clone()).map_err(D::Error::custom)?,
                    None => return Err(D::Error::custom("a curve row without points")),
                };
                Ok(CurvePoint {
                    x,
                    k: if name == "k" { Some(x) } else { num("k") },
                    k_ratio: if name == "k_ratio" {
                        Some(x)
                    } else {
                        num("k_ratio")
                    },
                    eps,
                })
            })
            .collect::<Result<Vec<_>, D::Error>>()?;
        Ok(CurveDocument {
            model: j.model,
            x: j.x,
            rows,
        })
    }
}

impl fmt::Display for CurveDocument {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let found: usize = self.rows.iter().map(|p| p.eps.len()).sum();
        writeln!(
            f,
            "exceptional points in gamma against {} ({} model): {} at {}",
            self.x,
            self.model,
            count(found, "point"),
            count(self.rows.len(), "value")
        )?;
        writeln!(
            f,
            "  {:>12} {:>22} {:>22} {:>12}  kind",
            self.x, "gamma", "lambda", "g/sqrt(kr)"
        )?;
        for p in &self.rows {
            if p.eps.is_empty() {
                writeln!(
                    f,
                    "  {:>12.6e} {:>22} {:>22} {:>12}  {NO_EP}",
                    p.x, "-", "-", "-"
                )?;
            }
            for ep in &p.eps {
                let law = p.k_ratio.map_or_else(
                    || "-".to_string(),
                    |kr| format!("{:.6}", ep.gamma / kr.sqrt()),
                );
                writeln!(
                    f,
                    "  {:>12.6e} {:>22.15e} {:>22.15e} {:>12}  {}",
                    p.x, ep.gamma, ep.lambda.re, law, ep.kind
                )?;
            }
        }
        Ok(())
    }
}

impl Document for CurveDocument {}

/// The curve the request asks for.
pub fn ep_curve(r: &EpCurveRequest, work: &Work) -> Result<CurveDocument, AppError> {
    let base = r.sail.spec();
    base.gamma_pencil()?; // a sail without Γ is bad input before the sweep
    let mut rows = Vec::new();
    for &x in &r.x.values {
        work.check()?;
        let s = base.with(&r.x.name, x)?;
        let sail = s.resolve()?;
        let (k, k_min) = (sail.values().get("k"), sail.k_min());
        rows.push(CurvePoint {
            x,
            k,
            // The swept ratio itself where it is swept (no rounding).
            k_ratio: match r.x.name.as_str() {
                "k_ratio" => Some(x),
                _ => k.zip(k_min).map(|(k, m)| k / m),
            },
            eps: exceptional_points(&s)?,
        });
    }
    Ok(CurveDocument {
        model: base.name().to_string(),
        x: r.x.name.clone(),
        rows,
    })
}
