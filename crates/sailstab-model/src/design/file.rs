//! A sail design read from a TOML file of formulas ([`Design`]): its
//! coordinates, parameters, point masses and their positions, mirrors,
//! forces and validity conditions, for the d'Alembert engine
//! ([`crate::dalembert`]) as a [`Geometry`] (through [`DesignGeometry`],
//! one per number of coordinates). The format is `docs/designs.md`'s.
//!
//! Every formula is parsed once ([`Formula`]); its names are the
//! coordinates, their velocities (`v` + name, as `eig` prints them), the
//! parameters and, in the beam profile, `X` (the mirror's position across
//! the beam).

use super::compiled::{Compiled, Frames, Route};
use super::expr::{line_col, Formula, FormulaError};
use super::table::Table;
use crate::any::{ParamInfo, UnitKind};
use crate::dalembert::{Geometry, Vec2};
use crate::error::{ParamError, StateError};
use crate::sail::{c, Scalar};
use serde::Deserialize;
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::sync::{Arc, OnceLock};
use toml::Spanned;

/// What is wrong with a design file: where (line and column) and what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DesignError {
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl std::fmt::Display for DesignError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.line, self.column, self.message)
    }
}

impl std::error::Error for DesignError {}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDesign {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    units: Option<Spanned<String>>,
    coordinates: Vec<Spanned<String>>,
    parameters: BTreeMap<String, RawParam>,
    #[serde(rename = "mass")]
    masses: Vec<RawMass>,
    #[serde(default, rename = "mirror")]
    mirrors: Vec<RawMirror>,
    #[serde(default, rename = "force")]
    forces: Vec<RawForce>,
    #[serde(default, rename = "generalised_force")]
    generalised: Vec<RawGeneralised>,
    #[serde(default)]
    beam: Option<Spanned<String>>,
    #[serde(default)]
    dissipated_power: Option<Spanned<String>>,
    #[serde(default, rename = "valid")]
    valid: Vec<RawValid>,
    #[serde(default)]
    start: BTreeMap<Spanned<String>, Spanned<RawStart>>,
    #[serde(default)]
    printed: Option<RawPrinted>,
}

/// Closed forms printed elsewhere (a paper), to hold against the
/// first-principles route.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPrinted {
    /// The monic non-trivial factor's coefficients after the leading 1,
    /// descending powers.
    #[serde(default)]
    char_poly: Option<Vec<Spanned<String>>>,
    #[serde(default)]
    k_min: Option<Spanned<String>>,
    #[serde(default)]
    phi_min: Option<Spanned<String>>,
}

/// A start value: a number, or a formula in the parameters.
#[derive(Deserialize)]
#[serde(untagged)]
enum RawStart {
    Number(f64),
    Formula(String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParam {
    default: Spanned<f64>,
    #[serde(default)]
    min: Option<f64>,
    #[serde(default)]
    max: Option<f64>,
    /// How figures label it (default: the name).
    #[serde(default)]
    symbol: Option<String>,
    /// Its kind of quantity ([`UnitKind`]), which gives its SI unit.
    #[serde(default)]
    unit: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMass {
    name: Spanned<String>,
    mass: Spanned<String>,
    x: Spanned<String>,
    y: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMirror {
    mass: Spanned<String>,
    normal: [Spanned<String>; 2],
    #[serde(default)]
    scale: Option<Spanned<String>>,
    #[serde(default)]
    response: Option<RawResponse>,
}

/// A mirror's optical response from a table, in place of the ideal law.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawResponse {
    /// The CSV file, relative to the design file.
    table: Spanned<String>,
    /// The wavelength it is read at (a two-axis table's), a formula.
    #[serde(default)]
    wavelength: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawForce {
    mass: Spanned<String>,
    fx: Spanned<String>,
    fy: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGeneralised {
    coordinate: Spanned<String>,
    q: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawValid {
    name: String,
    positive: Spanned<String>,
}

/// A formula's place in the file.
#[derive(Debug, Clone, PartialEq)]
struct Site {
    line: usize,
    column: usize,
    text: String,
    formula: Formula,
}

/// A design file that cannot be read or is refused.
#[derive(Debug, thiserror::Error)]
pub enum DesignFileError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}:{error}")]
    Parse { path: String, error: DesignError },
}

/// A parameter: its default and allowed range.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignParam {
    pub name: String,
    pub default: f64,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// How figures label it.
    pub symbol: String,
    /// Its kind of quantity, which gives its SI unit.
    pub unit: UnitKind,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct Mass {
    pub(super) name: String,
    pub(super) mass: Formula,
    pub(super) x: Formula,
    pub(super) y: Formula,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct Mirror {
    pub(super) mass: usize,
    pub(super) normal: [Formula; 2],
    pub(super) scale: Option<Formula>,
    /// Its response table, where it has one in place of the ideal law.
    pub(super) response: Option<Response>,
}

/// A mirror's response: its table (an index into the design's tables)
/// and the wavelength formula it is read at (a two-axis table's).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Response {
    pub(super) table: usize,
    pub(super) wavelength: Option<Formula>,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct Force {
    pub(super) mass: usize,
    pub(super) f: [Formula; 2],
}

/// A design, parsed and checked: formulas compiled, names resolved (owned:
/// a design read again, edited, is a new value).
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// The state's names, coordinates then velocities.
    pub state_names: Vec<String>,
    pub name: String,
    pub description: String,
    pub coordinates: Vec<String>,
    /// The index of the beam coordinate `y` among the coordinates.
    pub y: usize,
    /// The paper's unit system the formulas are written in (`units`:
    /// `mm`, the default, `ma` or `simple`), which gives the SI scales and
    /// the laser energy's factor.
    pub units: crate::any::Model,
    pub params: Vec<DesignParam>,
    /// The parameters as [`SailSpec`](crate::any::SailSpec) lists them.
    pub param_info: Vec<ParamInfo>,
    /// The file's text (an ensemble's settings carry it, so that its
    /// shards can be merged without the file).
    pub source: String,
    /// Where it was read from, as messages name it (`<design>` for text).
    pub origin: String,
    /// Every formula with its place in the file, for messages.
    sites: Vec<Site>,
    pub(super) masses: Vec<Mass>,
    pub(super) mirrors: Vec<Mirror>,
    pub(super) forces: Vec<Force>,
    pub(super) generalised: Vec<(usize, Formula)>,
    pub(super) beam: Formula,
    pub(super) dissipated: Option<Formula>,
    pub(super) valid: Vec<(String, Formula)>,
    /// The mirrors' response tables, each read once.
    pub(super) tables: Vec<Arc<Table>>,
    /// Each table's path as the file names it, and its text (an
    /// ensemble's settings carry them with [`Design::source`]).
    pub table_texts: Vec<(String, String)>,
    start: Vec<Formula>,
    printed: Printed<Formula>,
    /// Which route evaluates the equations (the compiled programs unless
    /// a cross-check asks for the reference).
    pub route: Route,
    /// The compiled programs, built on first use.
    compiled: Cache<Arc<Compiled>>,
    /// Whether formulas are bound without folding constants ([`Design::unfolded`]).
    unfolded: bool,
}

/// A value computed on first use from the rest of its owner, so that it
/// takes no part in the owner's equality (a design compiled and the same
/// design not yet compiled are equal).
#[derive(Debug, Clone)]
struct Cache<T>(OnceLock<T>);

impl<T> Default for Cache<T> {
    fn default() -> Self {
        Cache(OnceLock::new())
    }
}

impl<T> PartialEq for Cache<T> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl<T> Cache<T> {
    fn get_or_init(&self, f: impl FnOnce() -> T) -> &T {
        self.0.get_or_init(f)
    }
}

/// The printed closed forms, as formulas or as values at a point.
#[derive(Debug, Clone, PartialEq)]
struct Printed<T> {
    char_poly: Option<Vec<T>>,
    k_min: Option<T>,
    phi_min: Option<T>,
}

/// "coordinate 'theta'" or "velocity 'vtheta'" for state slot `i` of `q`
/// coordinates.
fn state_word(i: usize, q: usize, name: &str) -> String {
    if i < q {
        format!("coordinate '{name}'")
    } else {
        format!("velocity '{name}'")
    }
}

/// The keys of the file's top level, which TOML puts into a table when
/// they follow its header.
const TOP_LEVEL: [&str; 14] = [
    "name",
    "description",
    "units",
    "coordinates",
    "parameters",
    "mass",
    "mirror",
    "force",
    "generalised_force",
    "beam",
    "dissipated_power",
    "valid",
    "start",
    "printed",
];

/// A TOML error in the file's words: a top-level key read into the
/// `[parameters]` table (TOML's rule: every key after a `[table]` header
/// belongs to that table) is named and explained, not reported as the
/// parser's internal type.
fn toml_message(text: &str, offset: usize, message: &str) -> String {
    if !message.contains("RawParam") {
        return message.to_string();
    }
    let line_start = text[..offset.min(text.len())]
        .rfind('\n')
        .map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("");
    let key = line
        .split('=')
        .next()
        .unwrap_or("")
        .trim()
        .trim_matches('"');
    if TOP_LEVEL.contains(&key) {
        format!(
            "'{key}' is a top-level key, but it follows the [parameters] table, into which \
             TOML reads it: move it above the first [table] header (docs/designs.md)"
        )
    } else {
        format!(
            "parameter '{key}' must be a table such as {{ default = 0.1, min = 0 }} ({message})"
        )
    }
}

/// The largest design file, in bytes (the shipped ones are 1–4 KB); its
/// formulas are bounded by [`super::expr::MAX_FORMULA_BYTES`] each, and
/// its equations by [`super::graph::MAX_NODES`] graph nodes.
pub const MAX_FILE_BYTES: usize = 262_144;

fn too_long(bytes: u64) -> String {
    format!("the design file is {bytes} bytes long: at most {MAX_FILE_BYTES} are read")
}

/// Where a design's tables come from: a table's path as the file names it
/// → its text, or why it cannot be had.
pub type TableSource<'a> = &'a dyn Fn(&str) -> Result<String, String>;

impl Design {
    /// Parses and checks the design file's `text`; a design given as text
    /// reads no table files ([`Design::parse_with`] and [`Design::read`]
    /// do).
    pub fn parse(text: &str) -> Result<Design, DesignError> {
        Design::parse_with(text, &|path| {
            Err(format!(
                "table '{path}': a design given as text reads no files; read the design from \
                 its file, whose directory the table's path is relative to"
            ))
        })
    }

    /// Parses and checks the design file's `text`, its response tables'
    /// texts from `tables`.
    /// A text longer than [`MAX_FILE_BYTES`] is refused before it is read
    /// as TOML.
    pub fn parse_with(text: &str, tables: TableSource) -> Result<Design, DesignError> {
        let at = |offset: usize, message: String| {
            let (line, column) = line_col(text, offset);
            DesignError {
                line,
                column,
                message,
            }
        };
        if text.len() > MAX_FILE_BYTES {
            return Err(at(0, too_long(text.len() as u64)));
        }
        let raw: RawDesign = toml::from_str(text).map_err(|e| {
            let offset = e.span().map_or(0, |s| s.start);
            at(offset, toml_message(text, offset, e.message()))
        })?;
        let q = raw.coordinates.len();
        if q == 0 || q > MAX_Q {
            return Err(at(
                0,
                format!("{q} coordinates: between 1 and {MAX_Q} are supported"),
            ));
        }
        let coordinates: Vec<String> = raw
            .coordinates
            .iter()
            .map(|c| c.get_ref().clone())
            .collect();
        for (i, c) in raw.coordinates.iter().enumerate() {
            if coordinates[..i].contains(c.get_ref()) {
                return Err(at(
                    c.span().start,
                    format!("coordinate '{}' named twice", c.get_ref()),
                ));
            }
        }
        let params: Vec<DesignParam> = raw
            .parameters
            .iter()
            .map(|(name, p)| {
                let unit = match &p.unit {
                    None => UnitKind::None,
                    Some(u) => UnitKind::from_name(u.get_ref()).ok_or_else(|| {
                        let kinds: Vec<&str> = UnitKind::ALL.iter().map(|k| k.name()).collect();
                        at(
                            u.span().start,
                            format!(
                                "unit = '{}' of parameter {name}: the kinds are {}",
                                u.get_ref(),
                                kinds.join(", ")
                            ),
                        )
                    })?,
                };
                let default = *p.default.get_ref();
                if p.min.is_some_and(|m| default < m) || p.max.is_some_and(|m| default > m) {
                    return Err(at(
                        p.default.span().start,
                        format!(
                            "parameter {name}: default = {default} is outside its own range [{}, {}]",
                            p.min.unwrap_or(f64::NEG_INFINITY),
                            p.max.unwrap_or(f64::INFINITY)
                        ),
                    ));
                }
                Ok(DesignParam {
                    name: name.clone(),
                    default,
                    min: p.min,
                    max: p.max,
                    symbol: p.symbol.clone().unwrap_or_else(|| name.clone()),
                    unit,
                })
            })
            .collect::<Result<_, DesignError>>()?;
        // Slots: coordinates, velocities, parameters, then X (beam only).
        let mut names: Vec<String> = coordinates.clone();
        names.extend(coordinates.iter().map(|c| format!("v{c}")));
        names.extend(params.iter().map(|p| p.name.clone()));
        let with_x: Vec<String> = names.iter().cloned().chain(["X".to_string()]).collect();
        let names_ref: Vec<&str> = names.iter().map(String::as_str).collect();
        let x_ref: Vec<&str> = with_x.iter().map(String::as_str).collect();
        let sites: RefCell<Vec<Site>> = RefCell::new(Vec::new());
        let formula = |s: &Spanned<String>, names: &[&str]| -> Result<Formula, DesignError> {
            let f = Formula::parse(s.get_ref(), names).map_err(|e: FormulaError| {
                // +1: the opening quote of the string.
                at(s.span().start + 1 + e.offset, e.message)
            })?;
            let (line, column) = line_col(text, s.span().start + 1);
            sites.borrow_mut().push(Site {
                line,
                column,
                text: s.get_ref().clone(),
                formula: f.clone(),
            });
            Ok(f)
        };
        let mut mass_names: Vec<String> = Vec::new();
        let mut masses = Vec::new();
        for m in &raw.masses {
            if mass_names.contains(m.name.get_ref()) {
                return Err(at(
                    m.name.span().start,
                    format!("mass '{}' named twice", m.name.get_ref()),
                ));
            }
            mass_names.push(m.name.get_ref().clone());
            let mass = formula(&m.mass, &names_ref)?;
            if let Some(&i) = mass.uses().iter().find(|&&i| i < 2 * q) {
                return Err(at(
                    m.mass.span().start,
                    format!(
                        "the mass of '{}' may depend on the parameters only, not on the {}",
                        m.name.get_ref(),
                        state_word(i, q, &names[i])
                    ),
                ));
            }
            let position = |f: &Spanned<String>| -> Result<Formula, DesignError> {
                let g = formula(f, &names_ref)?;
                if g.uses().iter().any(|&i| (q..2 * q).contains(&i)) {
                    return Err(at(
                        f.span().start,
                        "a position may depend on the coordinates and parameters only, \
                         not on velocities"
                            .into(),
                    ));
                }
                Ok(g)
            };
            masses.push(Mass {
                name: m.name.get_ref().clone(),
                mass,
                x: position(&m.x)?,
                y: position(&m.y)?,
            });
        }
        if masses.is_empty() {
            return Err(at(0, "no [[mass]]: a design needs at least one".into()));
        }
        let mass_index = |s: &Spanned<String>| -> Result<usize, DesignError> {
            mass_names
                .iter()
                .position(|n| n == s.get_ref())
                .ok_or_else(|| {
                    at(
                        s.span().start,
                        format!(
                            "no mass called '{}' (they are {})",
                            s.get_ref(),
                            mass_names.join(", ")
                        ),
                    )
                })
        };
        let mut table_list: Vec<Arc<Table>> = Vec::new();
        let mut table_texts: Vec<(String, String)> = Vec::new();
        // Validity conditions that keep each table's reads inside it.
        let mut table_valid: Vec<(String, Formula)> = Vec::new();
        let mut mirrors = Vec::new();
        for (number, m) in raw.mirrors.iter().enumerate() {
            let mass = mass_index(&m.mass)?;
            let normal = [
                formula(&m.normal[0], &names_ref)?,
                formula(&m.normal[1], &names_ref)?,
            ];
            let scale = m
                .scale
                .as_ref()
                .map(|s| formula(s, &names_ref))
                .transpose()?;
            let response = match &m.response {
                None => None,
                Some(r) => {
                    let path = r.table.get_ref();
                    let index = match table_texts.iter().position(|(p, _)| p == path) {
                        Some(i) => i,
                        None => {
                            let csv = tables(path).map_err(|e| at(r.table.span().start, e))?;
                            let t = Table::parse(&csv, path).map_err(|e| {
                                at(
                                    r.table.span().start,
                                    if e.line == 0 {
                                        format!("table '{path}': {}", e.message)
                                    } else {
                                        format!("table '{path}':{}: {}", e.line, e.message)
                                    },
                                )
                            })?;
                            table_list.push(Arc::new(t));
                            table_texts.push((path.clone(), csv));
                            table_list.len() - 1
                        }
                    };
                    let table = &table_list[index];
                    let wavelength = match (&r.wavelength, table.has_wavelength()) {
                        (Some(w), true) => Some(formula(w, &names_ref)?),
                        (None, false) => None,
                        (Some(w), false) => {
                            return Err(at(
                                w.span().start,
                                format!(
                                    "table '{path}' has no wavelength column, so the mirror \
                                     reads it at no wavelength: remove 'wavelength'"
                                ),
                            ))
                        }
                        (None, true) => {
                            return Err(at(
                                r.table.span().start,
                                format!(
                                    "table '{path}' has a wavelength axis: say where it is \
                                     read, response = {{ table = \"{path}\", wavelength = \
                                     \"...\" }}"
                                ),
                            ))
                        }
                    };
                    // ϑ = atan2(n_x, −n_y), the angle from −ŷ to n̂.
                    let angle = format!(
                        "atan2(({}), -({}))",
                        m.normal[0].get_ref(),
                        m.normal[1].get_ref()
                    );
                    // Inside the range reads are taken in (the ends and
                    // rounding past them included).
                    let ((lo, hi), (a, b)) = (table.angle_range(), table.angle_read_range());
                    let mut keep = vec![
                        (format!("{angle} - ({a:e})"), format!("ϑ ≥ {lo:.6}")),
                        (format!("({b:e}) - {angle}"), format!("ϑ ≤ {hi:.6}")),
                    ];
                    if let (Some(w), Some((lo, hi)), Some((a, b))) = (
                        &r.wavelength,
                        table.wavelength_range(),
                        table.wavelength_read_range(),
                    ) {
                        let w = w.get_ref();
                        keep.push((format!("({w}) - ({a:e})"), format!("λ ≥ {lo:.6}")));
                        keep.push((format!("({b:e}) - ({w})"), format!("λ ≤ {hi:.6}")));
                    }
                    for (text, bound) in keep {
                        let f = Formula::parse(&text, &names_ref)
                            .map_err(|e| at(r.table.span().start, e.message))?;
                        table_valid.push((
                            format!("mirror {} inside table {path} ({bound})", number + 1),
                            f,
                        ));
                    }
                    Some(Response {
                        table: index,
                        wavelength,
                    })
                }
            };
            mirrors.push(Mirror {
                mass,
                normal,
                scale,
                response,
            });
        }
        let forces = raw
            .forces
            .iter()
            .map(|f| {
                Ok(Force {
                    mass: mass_index(&f.mass)?,
                    f: [formula(&f.fx, &names_ref)?, formula(&f.fy, &names_ref)?],
                })
            })
            .collect::<Result<Vec<_>, DesignError>>()?;
        let generalised = raw
            .generalised
            .iter()
            .map(|g| {
                let k = coordinates
                    .iter()
                    .position(|c| c == g.coordinate.get_ref())
                    .ok_or_else(|| {
                        at(
                            g.coordinate.span().start,
                            format!("no coordinate called '{}'", g.coordinate.get_ref()),
                        )
                    })?;
                Ok((k, formula(&g.q, &names_ref)?))
            })
            .collect::<Result<Vec<_>, DesignError>>()?;
        let beam = match &raw.beam {
            Some(b) => formula(b, &x_ref)?,
            None => Formula::parse("delta0 + X^2", &x_ref).map_err(|e| {
                at(
                    0,
                    format!("the default beam δ₀ + X² needs a parameter delta0: {e}"),
                )
            })?,
        };
        let dissipated = raw
            .dissipated_power
            .as_ref()
            .map(|d| formula(d, &names_ref))
            .transpose()?;
        let mut valid = raw
            .valid
            .iter()
            .map(|v| Ok((v.name.clone(), formula(&v.positive, &names_ref)?)))
            .collect::<Result<Vec<_>, DesignError>>()?;
        valid.extend(table_valid);
        let zero = Formula::parse("0", &names_ref).map_err(|e| at(0, e.message))?;
        let mut start = vec![zero; q];
        for (name, v) in &raw.start {
            let k = coordinates
                .iter()
                .position(|c| c == name.get_ref())
                .ok_or_else(|| {
                    at(
                        name.span().start,
                        format!("[start]: no coordinate called '{}'", name.get_ref()),
                    )
                })?;
            let f = match v.get_ref() {
                RawStart::Number(x) => Formula::parse(&format!("{x:e}"), &names_ref)
                    .map_err(|e| at(v.span().start, e.message))?,
                RawStart::Formula(text) => {
                    formula(&Spanned::new(v.span(), text.clone()), &names_ref)?
                }
            };
            if let Some(&i) = f.uses().iter().find(|&&i| i < 2 * q) {
                return Err(at(
                    v.span().start,
                    format!(
                        "a start value may depend on the parameters only, not on the {}",
                        state_word(i, q, &names[i])
                    ),
                ));
            }
            start[k] = f;
        }
        let params_only = |f: &Spanned<String>, what: &str| -> Result<Formula, DesignError> {
            let g = formula(f, &names_ref)?;
            if let Some(&i) = g.uses().iter().find(|&&i| i < 2 * q) {
                return Err(at(
                    f.span().start,
                    format!(
                        "{what} may depend on the parameters only, not on the {}",
                        state_word(i, q, &names[i])
                    ),
                ));
            }
            Ok(g)
        };
        let printed = match &raw.printed {
            None => Printed {
                char_poly: None,
                k_min: None,
                phi_min: None,
            },
            Some(p) => Printed {
                char_poly: p
                    .char_poly
                    .as_ref()
                    .map(|c| {
                        c.iter()
                            .map(|f| params_only(f, "a printed coefficient"))
                            .collect::<Result<Vec<_>, _>>()
                    })
                    .transpose()?,
                k_min: p
                    .k_min
                    .as_ref()
                    .map(|f| params_only(f, "a printed k_min"))
                    .transpose()?,
                phi_min: p
                    .phi_min
                    .as_ref()
                    .map(|f| params_only(f, "a printed phi_min"))
                    .transpose()?,
            },
        };
        // Every coordinate moves some mass.
        for (k, cname) in coordinates.iter().enumerate() {
            if !masses
                .iter()
                .any(|m| m.x.uses().contains(&k) || m.y.uses().contains(&k))
            {
                return Err(at(
                    raw.coordinates[k].span().start,
                    format!("no mass's position depends on the coordinate '{cname}'"),
                ));
            }
        }
        let y = coordinates.iter().position(|c| c == "y").ok_or_else(|| {
            at(
                raw.coordinates[0].span().start,
                "no coordinate called 'y': the beam pushes the sail along y, its position along \
                 the beam, which must be one of the coordinates"
                    .into(),
            )
        })?;
        let units = match &raw.units {
            None => crate::any::Model::Mm,
            Some(u) => crate::any::Model::from_name(u.get_ref()).map_err(|_| {
                at(
                    u.span().start,
                    format!(
                        "units = '{}': the paper's unit systems are mm, ma and simple",
                        u.get_ref()
                    ),
                )
            })?,
        };
        let state_names: Vec<String> = names[..2 * q].iter().map(|n| n.to_string()).collect();
        let param_info = params
            .iter()
            .map(|p| ParamInfo {
                name: p.name.clone().into(),
                symbol: p.symbol.clone().into(),
                range: p.range().into(),
                ratio_of: None,
                unit: p.unit,
            })
            .collect();
        let design = Design {
            state_names,
            name: raw.name.clone(),
            description: raw.description,
            coordinates,
            y,
            units,
            params,
            param_info,
            source: text.to_string(),
            origin: "<design>".into(),
            sites: sites.into_inner(),
            masses,
            mirrors,
            forces,
            generalised,
            beam,
            dissipated,
            valid,
            tables: table_list,
            table_texts,
            start,
            printed,
            route: Route::Compiled,
            unfolded: false,
            compiled: Cache::default(),
        };
        let compiled = Compiled::new(&design).map_err(|e| at(0, e.to_string()))?;
        design.compiled.get_or_init(|| Arc::new(compiled));
        Ok(design)
    }

    /// The design's compiled programs ([`Compiled`]), built on first use.
    pub fn compiled(&self) -> &Arc<Compiled> {
        self.compiled.get_or_init(|| {
            // Compiled when parsed (Design::parse_with), where a design too
            // large to compile is refused; a design is built no other way.
            Arc::new(Compiled::new(self).expect("a parsed design compiles"))
        })
    }

    /// Which route evaluates its equations, and (compiled) which code
    /// runs them and why.
    pub fn route_description(&self) -> String {
        match self.route {
            Route::Compiled => self.compiled().route(),
            Route::Reference => {
                "reference: the d'Alembert engine over the formula interpreter".to_string()
            }
        }
    }

    /// The design with its equations evaluated by `route`.
    pub fn with_route(mut self, route: Route) -> Design {
        self.route = route;
        self
    }

    /// The design on the reference route with its formulas bound unfolded
    /// ([`Formula::bind_unfolded`]): the form a ball evaluation encloses
    /// ([`crate::enclosure`]).
    pub fn unfolded(mut self) -> Design {
        self.route = Route::Reference;
        self.unfolded = true;
        self
    }

    /// Reads and checks the design file at `path`; messages name it.
    pub fn read(path: &std::path::Path) -> Result<Design, DesignFileError> {
        let shown = path.display().to_string();
        let io = |source| DesignFileError::Io {
            path: shown.clone(),
            source,
        };
        // No more than the limit is read, whatever the file's size.
        let mut text = String::new();
        std::io::Read::read_to_string(
            &mut std::io::Read::take(
                std::fs::File::open(path).map_err(io)?,
                1 + MAX_FILE_BYTES as u64,
            ),
            &mut text,
        )
        .map_err(io)?;
        if text.len() > MAX_FILE_BYTES {
            let size = std::fs::metadata(path).map_or(text.len() as u64, |m| m.len());
            return Err(DesignFileError::Parse {
                path: shown,
                error: DesignError {
                    line: 1,
                    column: 1,
                    message: too_long(size),
                },
            });
        }
        let dir = path.parent().unwrap_or(std::path::Path::new(""));
        let tables = |p: &str| {
            let at = dir.join(p);
            std::fs::read_to_string(&at).map_err(|e| format!("table '{p}': {}: {e}", at.display()))
        };
        let mut d = Design::parse_with(&text, &tables).map_err(|error| DesignFileError::Parse {
            path: shown.clone(),
            error,
        })?;
        d.origin = shown;
        Ok(d)
    }

    /// The parameters' default values.
    pub fn defaults(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.default).collect()
    }

    /// Checks `values` (one per parameter) against the allowed ranges.
    pub fn check_params(&self, values: &[f64]) -> Result<(), ParamError> {
        for ((p, info), &value) in self.params.iter().zip(&self.param_info).zip(values) {
            if !value.is_finite() {
                return Err(ParamError::NotFinite {
                    name: info.name.clone(),
                    value,
                });
            }
            if p.min.is_some_and(|m| value < m) || p.max.is_some_and(|m| value > m) {
                return Err(ParamError::OutOfRange {
                    name: info.name.clone(),
                    value,
                    range: info.range.clone(),
                });
            }
        }
        Ok(())
    }

    /// The names of the point masses, in the file's order.
    pub fn mass_names(&self) -> Vec<&str> {
        self.masses.iter().map(|m| m.name.as_str()).collect()
    }

    /// The names of the validity conditions, in the file's order.
    pub fn condition_names(&self) -> Vec<&str> {
        self.valid.iter().map(|(n, _)| n.as_str()).collect()
    }

    /// How many mirrors, point forces and generalised forces it has.
    pub fn counts(&self) -> (usize, usize, usize) {
        (
            self.mirrors.len(),
            self.forces.len(),
            self.generalised.len(),
        )
    }

    /// The mirrors' response tables, each once, in the order the mirrors
    /// first name them.
    pub fn tables(&self) -> &[Arc<Table>] {
        &self.tables
    }

    /// Whether the design defines the dampers' dissipated power.
    pub fn has_dissipated_power(&self) -> bool {
        self.dissipated.is_some()
    }

    /// The design at the parameter point `values` (one per parameter,
    /// checked against the ranges): the constants (masses, start, printed
    /// forms) evaluated, the compiled programs' parameter parts run on the
    /// compiled route; the formulas are bound on first use
    /// ([`Design::bind_formulas`]).
    fn bind(&self, values: &[f64]) -> Result<Bound, ParamError> {
        self.check_params(values)?;
        let q = self.coordinates.len();
        // Slots: the state (zero: these formulas read none), the
        // parameters, X.
        let values_of: Vec<f64> = match self.route {
            Route::Compiled => self.compiled().constants(values),
            Route::Reference => {
                let mut slots = vec![0.0; 2 * q];
                slots.extend_from_slice(values);
                slots.push(0.0);
                self.masses
                    .iter()
                    .map(|m| &m.mass)
                    .chain(&self.start)
                    .map(|f| f.eval::<f64>(&slots))
                    .collect()
            }
        };
        let (masses, start) = values_of.split_at(self.masses.len());
        Ok(Bound {
            masses: masses.to_vec(),
            start: start.to_vec(),
            printed: Cache::default(),
            frames: (self.route == Route::Compiled).then(|| self.compiled().frames(values)),
            formulas: Cache::default(),
        })
    }

    /// The start values' formulas, by coordinate.
    pub(super) fn start_formulas(&self) -> &[Formula] {
        &self.start
    }

    /// The printed forms at the parameter point `values`.
    fn printed_at(&self, values: &[f64]) -> Printed<f64> {
        let mut slots = vec![0.0; 2 * self.coordinates.len()];
        slots.extend_from_slice(values);
        slots.push(0.0);
        let constant = |f: &Formula| f.eval::<f64>(&slots);
        let p = &self.printed;
        Printed {
            char_poly: p
                .char_poly
                .as_ref()
                .map(|c| std::iter::once(1.0).chain(c.iter().map(constant)).collect()),
            k_min: p.k_min.as_ref().map(constant),
            phi_min: p.phi_min.as_ref().map(constant),
        }
    }

    /// The formulas at the parameter point `values`: parameters bound,
    /// constants folded (the reference route's form).
    fn bind_formulas(&self, values: &[f64]) -> Formulas {
        let q = self.coordinates.len();
        let b = |f: &Formula| {
            if self.unfolded {
                f.bind_unfolded(2 * q, values)
            } else {
                f.bind(2 * q, values)
            }
        };
        Formulas {
            positions: self.masses.iter().map(|m| [b(&m.x), b(&m.y)]).collect(),
            mirrors: self
                .mirrors
                .iter()
                .map(|m| Mirror {
                    mass: m.mass,
                    normal: [b(&m.normal[0]), b(&m.normal[1])],
                    scale: m.scale.as_ref().map(b),
                    response: m.response.as_ref().map(|r| Response {
                        table: r.table,
                        wavelength: r.wavelength.as_ref().map(b),
                    }),
                })
                .collect(),
            forces: self
                .forces
                .iter()
                .map(|f| Force {
                    mass: f.mass,
                    f: [b(&f.f[0]), b(&f.f[1])],
                })
                .collect(),
            generalised: self.generalised.iter().map(|(k, g)| (*k, b(g))).collect(),
            beam: b(&self.beam),
            dissipated: self.dissipated.as_ref().map(b),
            valid: self.valid.iter().map(|(_, f)| b(f)).collect(),
        }
    }
}

impl DesignParam {
    /// The allowed range as text, `[min, max]` with ±inf where open.
    pub fn range(&self) -> String {
        format!(
            "[{}, {}]",
            self.min.map_or("-inf".into(), |m| m.to_string()),
            self.max.map_or("inf".into(), |m| m.to_string())
        )
    }
}

/// Where a mirror reads its response table: the mirror (1-based, the
/// file's order), the table (an index into [`Design::tables`]), the angle
/// ϑ = atan2(n_x, −n_y) and the wavelength.
#[derive(Debug, Clone, PartialEq)]
pub struct TableRead {
    pub mirror: usize,
    pub table: usize,
    pub angle: f64,
    pub wavelength: Option<f64>,
}

/// The most coordinates a design may have.
pub const MAX_Q: usize = 8;

/// A design at one parameter point: its constants, the compiled
/// programs' parameter parts, and its formulas bound (on first use).
#[derive(Debug, Clone, PartialEq)]
struct Bound {
    masses: Vec<f64>,
    start: Vec<f64>,
    /// The printed forms, evaluated on first use (only the commands that
    /// compare them read them).
    printed: Cache<Printed<f64>>,
    /// The compiled programs' parameter parts (on the compiled route).
    frames: Option<Frames>,
    formulas: Cache<Formulas>,
}

/// A design's formulas at one parameter point (slots: the coordinates,
/// their velocities, then X).
#[derive(Debug, Clone, PartialEq)]
struct Formulas {
    positions: Vec<[Formula; 2]>,
    mirrors: Vec<Mirror>,
    forces: Vec<Force>,
    generalised: Vec<(usize, Formula)>,
    beam: Formula,
    dissipated: Option<Formula>,
    valid: Vec<Formula>,
}

/// Whether the bound constants (masses, start) are finite.
fn b_constants(b: &Bound) -> bool {
    b.masses.iter().chain(&b.start).all(|v| v.is_finite())
}

/// A design at parameter values, as the engine's [`Geometry`] with `Q`
/// coordinates (the design's number). Its formulas are bound to the values
/// once, at construction; an evaluation reads its slots from the stack.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignGeometry<const Q: usize> {
    pub design: Arc<Design>,
    pub values: Vec<f64>,
    bound: Arc<Bound>,
}

impl<const Q: usize> DesignGeometry<Q> {
    /// The design at `values` (one per parameter, in the file's order,
    /// checked against the ranges); `Q` must be its number of coordinates.
    pub fn new(design: Arc<Design>, values: Vec<f64>) -> Result<Self, ParamError> {
        if design.coordinates.len() != Q {
            return Err(ParamError::Arity(format!(
                "the design has {} coordinates, not {Q}",
                design.coordinates.len()
            )));
        }
        if values.len() != design.params.len() {
            return Err(ParamError::Arity(format!(
                "{} values for the design's {} parameters",
                values.len(),
                design.params.len()
            )));
        }
        let bound = Arc::new(design.bind(&values)?);
        Ok(DesignGeometry {
            design,
            values,
            bound,
        })
    }

    fn printed(&self) -> &Printed<f64> {
        self.bound
            .printed
            .get_or_init(|| self.design.printed_at(&self.values))
    }

    /// Whether the start point passes [`super::sail::DesignSail::new`]'s
    /// checks on the compiled route: every formula and constant finite,
    /// the validity conditions positive, the mass matrix's condition
    /// number at most `max_condition`. `false` also off that route (the
    /// reference checks then, and names what fails).
    pub fn start_is_fine(&self, max_condition: f64) -> bool {
        let Some(frames) = &self.bound.frames else {
            return false;
        };
        if !b_constants(&self.bound) {
            return false;
        }
        let q = self.start();
        let (finite, conditions, mass) = self.design.compiled().start_check(frames, &q);
        finite
            && conditions.iter().all(|v| *v > 0.0)
            && super::sail::condition_at_most(&mass, max_condition)
    }

    /// The compiled programs and their parameter parts, on the compiled
    /// route.
    pub fn compiled_frames(&self) -> Option<(&Compiled, &Frames)> {
        self.bound
            .frames
            .as_ref()
            .map(|f| (self.design.compiled().as_ref(), f))
    }

    /// The formulas bound to the parameter point (the reference route's;
    /// bound on first use).
    fn formulas(&self) -> &Formulas {
        self.bound
            .formulas
            .get_or_init(|| self.design.bind_formulas(&self.values))
    }

    /// The first formula (as `FILE:LINE:COL: `text``) that is not finite at
    /// the coordinates `q` with the velocities zero (the beam at the first
    /// mirror's x).
    pub fn first_non_finite(&self, q: &[f64]) -> Option<String> {
        let q: [f64; Q] = std::array::from_fn(|k| q[k]);
        let constants = b_constants(&self.bound);
        if let Some(frames) = &self.bound.frames {
            // The compiled route: every formula in one program run.
            if constants && self.design.compiled().all_finite(frames, &q) {
                return None;
            }
        }
        let v = [0.0; Q];
        let x = self.formulas().mirrors.first().map_or(0.0, |m| {
            self.formulas().positions[m.mass][0].eval_at(&q, &v, 0.0)
        });
        let mut s = [0.0; 2 * MAX_Q + 1];
        s[..Q].copy_from_slice(&q);
        s[2 * Q] = x;
        let b = self.formulas();
        let all = b.positions.iter().flatten();
        let all = all.chain(b.mirrors.iter().flat_map(|m| {
            m.normal
                .iter()
                .chain(&m.scale)
                .chain(m.response.iter().flat_map(|r| &r.wavelength))
        }));
        let all = all.chain(b.forces.iter().flat_map(|f| &f.f));
        let all = all.chain(b.generalised.iter().map(|(_, g)| g));
        let all = all.chain([&b.beam]).chain(&b.dissipated).chain(&b.valid);
        if constants && all.map(|f| f.eval(&s)).all(f64::is_finite) {
            return None;
        }
        // Which one, by its place in the file (the slow route, for the message).
        self.design.sites.iter().find_map(|site| {
            let v = site.formula.bind(2 * Q, &self.values).eval(&s);
            (!v.is_finite()).then(|| {
                format!(
                    "{}:{}:{}: '{}' (= {v})",
                    self.design.origin, site.line, site.column, site.text
                )
            })
        })
    }

    /// The printed characteristic polynomial (monic, descending), if the
    /// design has one.
    pub fn printed_char_poly(&self) -> Option<&[f64]> {
        self.printed().char_poly.as_deref()
    }

    /// The printed k_min and φ_min, where the design has them.
    pub fn printed_minima(&self) -> (Option<f64>, Option<f64>) {
        let p = self.printed();
        (p.k_min, p.phi_min)
    }

    /// Where each mirror with a response table reads it at the
    /// coordinates `q` (velocities zero).
    pub fn table_reads(&self, q: &[f64; Q]) -> Vec<TableRead> {
        let v = [0.0; Q];
        self.formulas()
            .mirrors
            .iter()
            .enumerate()
            .filter_map(|(i, m)| {
                let r = m.response.as_ref()?;
                let n = [
                    m.normal[0].eval_at(q, &v, 0.0),
                    m.normal[1].eval_at(q, &v, 0.0),
                ];
                Some(TableRead {
                    mirror: i + 1,
                    table: r.table,
                    angle: n[0].atan2(-n[1]),
                    wavelength: r.wavelength.as_ref().map(|w| w.eval_at(q, &v, 0.0)),
                })
            })
            .collect()
    }

    /// The validity conditions' values at q, in the file's order.
    pub fn conditions(&self, q: &[f64; Q]) -> Vec<f64> {
        if let Some(frames) = &self.bound.frames {
            let compiled = self.design.compiled();
            let mut out = vec![0.0; compiled.condition_count()];
            compiled.conditions(frames, q, &mut out);
            return out;
        }
        let v = [0.0; Q];
        self.formulas()
            .valid
            .iter()
            .map(|f| f.eval_at(q, &v, 0.0))
            .collect()
    }
}

impl<const Q: usize> Geometry<Q> for DesignGeometry<Q> {
    fn coordinate_names(&self) -> [&str; Q] {
        std::array::from_fn(|k| self.design.state_names[k].as_str())
    }

    fn masses(&self) -> Vec<f64> {
        self.bound.masses.clone()
    }

    fn positions<S: Scalar>(&self, q: &[S; Q]) -> Vec<Vec2<S>> {
        self.formulas()
            .positions
            .iter()
            .map(|[x, y]| [x.eval_at(q, &[], S::zero()), y.eval_at(q, &[], S::zero())])
            .collect()
    }

    fn forces<S: Scalar>(&self, q: &[S; Q], v: &[S; Q]) -> Vec<Vec2<S>> {
        let zero = S::zero();
        let mut f = vec![[S::zero(); 2]; self.bound.masses.len()];
        for m in &self.formulas().mirrors {
            let n = [
                m.normal[0].eval_at(q, v, zero),
                m.normal[1].eval_at(q, v, zero),
            ];
            let x = self.formulas().positions[m.mass][0].eval_at(q, &[], zero);
            let intensity = self.formulas().beam.eval_at(q, v, x);
            let scale = m
                .scale
                .as_ref()
                .map_or(c::<S>(1.0), |k| k.eval_at(q, v, zero));
            match &m.response {
                // Eq. `eq:laser_force`: F = −s Ī(x)(n̂·ŷ)² n̂.
                None => {
                    let k = -(scale * intensity * n[1] * n[1]);
                    f[m.mass][0] += k * n[0];
                    f[m.mass][1] += k * n[1];
                }
                // F = s Ī(x) (f_x(ϑ), f_y(ϑ)), ϑ = atan2(n_x, −n_y).
                Some(r) => {
                    let angle = n[0].atan2(-n[1]);
                    let lambda = r
                        .wavelength
                        .as_ref()
                        .map_or(zero, |w| w.eval_at(q, v, zero));
                    let t = &self.design.tables[r.table];
                    let k = scale * intensity;
                    f[m.mass][0] += k * t.at(0, 0, 0, angle, lambda);
                    f[m.mass][1] += k * t.at(1, 0, 0, angle, lambda);
                }
            }
        }
        for force in &self.formulas().forces {
            f[force.mass][0] += force.f[0].eval_at(q, v, zero);
            f[force.mass][1] += force.f[1].eval_at(q, v, zero);
        }
        f
    }

    fn generalised_forces<S: Scalar>(&self, q: &[S; Q], v: &[S; Q]) -> [S; Q] {
        let mut out = [S::zero(); Q];
        for (k, g) in &self.formulas().generalised {
            out[*k] += g.eval_at(q, v, S::zero());
        }
        out
    }

    fn q_ddot<S: Scalar>(&self, q: &[S; Q], v: &[S; Q]) -> [S; Q] {
        match &self.bound.frames {
            Some(frames) => self.design.compiled().accelerations(frames, q, v),
            None => crate::dalembert::accelerations(self, q, v),
        }
    }

    fn check(&self, q: &[f64; Q]) -> Result<(), StateError> {
        if let Some(frames) = &self.bound.frames {
            // On the compiled route, without allocating.
            let compiled = self.design.compiled();
            let mut out = [0.0; 64];
            let n = compiled.condition_count();
            if n <= out.len() {
                compiled.conditions(frames, q, &mut out[..n]);
                match out[..n].iter().position(|v| v.is_nan() || *v <= 0.0) {
                    None => return Ok(()),
                    Some(i) => {
                        return Err(StateError::Design {
                            condition: self.design.valid[i].0.clone(),
                            value: out[i],
                        })
                    }
                }
            }
        }
        for ((name, _), value) in self.design.valid.iter().zip(self.conditions(q)) {
            if value.is_nan() || value <= 0.0 {
                return Err(StateError::Design {
                    condition: name.clone(),
                    value,
                });
            }
        }
        Ok(())
    }

    fn start(&self) -> [f64; Q] {
        std::array::from_fn(|k| self.bound.start[k])
    }

    fn dissipated_power(&self, q: &[f64; Q], v: &[f64; Q]) -> Option<f64> {
        self.formulas()
            .dissipated
            .as_ref()
            .map(|d| d.eval_at(q, v, 0.0))
    }

    fn intercepted_power(&self, q: &[f64; Q]) -> Option<f64> {
        if self.formulas().mirrors.is_empty() {
            return None;
        }
        let v = [0.0; Q];
        let mut total = 0.0;
        for m in &self.formulas().mirrors {
            let ny = m.normal[1].eval_at(q, &v, 0.0);
            let x = self.formulas().positions[m.mass][0].eval_at(q, &[], 0.0);
            total += self.formulas().beam.eval_at(q, &v, x) * (-ny);
        }
        Some(total)
    }
}

/// `Engine<DesignGeometry<Q>>` as a [`crate::sail::Sail`] of 2Q states
/// (the engine's equations; the state names and the beam coordinate the
/// design's; the Jacobian at rest by the fast path).
macro_rules! design_sail {
    ($($q:literal => $n:literal),*) => {$(
        crate::dalembert::engine_sail!(
            DesignGeometry<$q>, $q, $n, "design",
            |sail| std::array::from_fn(|i| sail.0.design.state_names[i].as_str()),
            {
                fn cyclic(&self) -> usize {
                    self.0.design.y
                }

                /// On the compiled route, one program run for q̈ and both
                /// powers.
                fn rhs_and_powers(&self, z: &[f64; $n]) -> ([f64; $n], Option<f64>, Option<f64>) {
                    let q: [f64; $q] = std::array::from_fn(|i| z[i]);
                    let v: [f64; $q] = std::array::from_fn(|i| z[$q + i]);
                    let (a, dissipated, intercepted) = match &self.0.bound.frames {
                        Some(frames) => self.0.design.compiled().accelerations_and_powers(frames, &q, &v),
                        None => (
                            crate::dalembert::accelerations(&self.0, &q, &v),
                            Geometry::dissipated_power(&self.0, &q, &v),
                            Geometry::intercepted_power(&self.0, &q),
                        ),
                    };
                    (std::array::from_fn(|i| if i < $q { v[i] } else { a[i - $q] }), dissipated, intercepted)
                }

                /// At rest (every velocity zero, as at every Newton iterate
                /// of the equilibrium) by
                /// [`crate::dalembert::rest_derivatives`]; elsewhere the AD
                /// Jacobian of the equations.
                fn jacobian(&self, z: &[f64; $n]) -> ([f64; $n], [[f64; $n]; $n]) {
                    if z[$q..].iter().any(|v| *v != 0.0) {
                        return crate::jacobian::jacobian(self, z);
                    }
                    let q: [f64; $q] = std::array::from_fn(|i| z[i]);
                    let (a, da_dq, da_dv) = match &self.0.bound.frames {
                        Some(frames) => self.0.design.compiled().rest(frames, &q),
                        None => crate::dalembert::rest_derivatives(&self.0, &q),
                    };
                    let f = std::array::from_fn(|i| if i < $q { 0.0 } else { a[i - $q] });
                    let j = std::array::from_fn(|r| {
                        std::array::from_fn(|c| match (r < $q, c < $q) {
                            (true, true) => 0.0,
                            (true, false) => f64::from(u8::from(c - $q == r)),
                            (false, true) => da_dq[r - $q][c],
                            (false, false) => da_dv[r - $q][c - $q],
                        })
                    });
                    (f, j)
                }
            }
        );
    )*};
}

design_sail!(1 => 2, 2 => 4, 3 => 6, 4 => 8, 5 => 10, 6 => 12, 7 => 14, 8 => 16);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dalembert::Engine;
    use crate::linearise::linearise;
    use crate::mm::MmSail;
    use crate::sail::Sail;
    use sailstab_testkit::max_rel_diff;

    fn shipped(name: &str) -> Arc<Design> {
        let path = format!("{}/../../data/designs/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        Arc::new(Design::parse(&text).unwrap_or_else(|e| panic!("{path}:{e}")))
    }

    /// data/designs/mm.toml is the MM sail: the same equations of motion at
    /// random states, the same equilibrium and characteristic polynomial,
    /// at the defaults and at other parameter points.
    #[test]
    fn the_mm_design_is_the_mm_model() {
        let design = shipped("mm.toml");
        let mut s = sailstab_testkit::Stream::new(19);
        for (delta0, epsilon, phi_ratio, k_ratio, gamma) in [
            (0.0, 0.1, 1.05, 1.1, 0.01),
            (0.1, 0.1, 1.15, 4.6869, 0.04),
            (0.3, 0.35, 1.2, 2.0, 0.1),
        ] {
            let spec = crate::any::SailSpec::new(crate::any::Model::Mm)
                .with("delta0", delta0)
                .and_then(|s| s.with("epsilon", epsilon))
                .and_then(|s| s.with("phi_ratio", phi_ratio))
                .and_then(|s| s.with("k_ratio", k_ratio))
                .and_then(|s| s.with("gamma", gamma))
                .unwrap();
            let values = spec.resolve().unwrap().values();
            let p = crate::mm::MmParams {
                delta0,
                epsilon,
                phi: values.get("phi").unwrap(),
                k: values.get("k").unwrap(),
                gamma,
            };
            let hand = MmSail::new(p);
            // The design's parameters in its file's order (sorted names).
            let by_name = |n: &str| match n {
                "delta0" => p.delta0,
                "epsilon" => p.epsilon,
                "phi" => p.phi,
                "k" => p.k,
                _ => p.gamma,
            };
            let vals: Vec<f64> = design.params.iter().map(|q| by_name(&q.name)).collect();
            let file = Engine(DesignGeometry::<4>::new(design.clone(), vals).unwrap());
            for _ in 0..50 {
                let z: [f64; 8] = std::array::from_fn(|_| 0.3 * s.signed());
                let (a, b) = (file.rhs(&z), hand.rhs(&z));
                assert!(max_rel_diff(&a, &b, 1e-3) < 1e-12, "{a:?}\n{b:?}");
                let (w1, w2) = (
                    file.dissipated_power(&z).unwrap(),
                    hand.dissipated_power(&z).unwrap(),
                );
                assert!((w1 - w2).abs() <= 1e-14 * w2.abs().max(1e-3));
                let (e1, e2) = (
                    file.intercepted_power(&z).unwrap(),
                    hand.intercepted_power(&z).unwrap(),
                );
                assert!((e1 - e2).abs() <= 1e-13 * e2.abs());
            }
            let (l1, l2) = (linearise(&file).unwrap(), linearise(&hand).unwrap());
            assert!(max_rel_diff(&l1.equilibrium.state, &l2.equilibrium.state, 1e-3) < 1e-12);
            assert!(
                max_rel_diff(&l1.char_poly, &l2.char_poly, 0.0) < 1e-12,
                "{:?}\n{:?}",
                l1.char_poly,
                l2.char_poly
            );
        }
    }

    #[test]
    fn errors_name_the_line_and_column() {
        let text = std::fs::read_to_string(format!(
            "{}/../../data/designs/mm.toml",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap();
        let bad = text.replace(
            "x = \"x - (1 + epsilon*xi)*cos(theta)\"",
            "x = \"x - (1 + epsilom*xi)*cos(theta)\"",
        );
        let e = Design::parse(&bad).unwrap_err();
        let line = bad.lines().position(|l| l.contains("epsilom")).unwrap() + 1;
        assert_eq!(e.line, line, "{e}");
        assert!(e.message.contains("unknown name 'epsilom'"), "{e}");
        let col = bad.lines().nth(line - 1).unwrap().find("epsilom").unwrap() + 1;
        assert_eq!(e.column, col, "{e}");
        let e = Design::parse("name = \"a\"\ncoordinates = [\"x\"]\n[parameters]\n").unwrap_err();
        assert!(e.message.contains("mass"), "{e}");
        let e = Design::parse("name = ").unwrap_err();
        assert_eq!(e.line, 1, "{e}");
    }
}

#[cfg(test)]
mod shipped_designs {
    use super::*;
    use crate::dalembert::Engine;
    use crate::geometry::{CrossMassGeometry, MaGeometry, MaInternalGeometry, SimpleGeometry};
    use crate::linearise::linearise;
    use crate::sail::Sail;
    use sailstab_testkit::max_rel_diff;

    fn load(name: &str) -> Arc<Design> {
        let path = format!("{}/../../data/designs/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        Arc::new(Design::parse(&text).unwrap_or_else(|e| panic!("{path}:{e}")))
    }

    /// The design's equations against a sail's at random states near `base`,
    /// and their equilibria and characteristic polynomials (each test runs
    /// three parameter points).
    fn same<const N: usize>(a: &impl Sail<N>, b: &impl Sail<N>, base: [f64; N], seed: u64) {
        let mut s = sailstab_testkit::Stream::new(seed);
        for _ in 0..50 {
            let z: [f64; N] = std::array::from_fn(|i| base[i] + 0.2 * s.signed());
            let (x, y) = (a.rhs(&z), b.rhs(&z));
            assert!(max_rel_diff(&x, &y, 1e-3) < 1e-12, "{x:?}\n{y:?}");
            assert_eq!(
                a.dissipated_power(&z).is_some(),
                b.dissipated_power(&z).is_some()
            );
        }
        let (la, lb) = (linearise(a).unwrap(), linearise(b).unwrap());
        assert!(max_rel_diff(&la.equilibrium.state, &lb.equilibrium.state, 1e-3) < 1e-12);
        assert!(max_rel_diff(&la.char_poly, &lb.char_poly, 0.0) < 1e-12);
    }

    fn values(d: &Design, by_name: impl Fn(&str) -> f64) -> Vec<f64> {
        d.params.iter().map(|p| by_name(&p.name)).collect()
    }

    #[test]
    fn simple_cross_mass_and_the_two_ma_are_the_engine_geometries() {
        use crate::params::Value;
        let mut seed = 3;
        for (delta0, phi_ratio) in [(0.0, 1.05), (0.1, 1.2), (0.3, 1.5)] {
            let d = load("simple.toml");
            let spec = crate::simple::SimpleSpec {
                delta0,
                phi: Value::Ratio(phi_ratio),
            };
            let p = spec.resolve().unwrap();
            let v = values(&d, |n| if n == "delta0" { p.delta0 } else { p.phi });
            seed += 1;
            same(
                &Engine(DesignGeometry::<3>::new(d, v).unwrap()),
                &Engine(SimpleGeometry(p)),
                [0.0; 6],
                seed,
            );
        }
        for (delta0, epsilon, phi_ratio, k_ratio, gamma) in [
            (0.0, 0.1, 1.05, 1.1, 0.01),
            (0.1, 0.25, 1.15, 4.6869, 0.04),
            (0.3, 0.4, 1.2, 2.0, 0.1),
        ] {
            let d = load("cross-mass.toml");
            let spec = crate::mm::MmSpec {
                delta0,
                epsilon,
                phi: Value::Ratio(phi_ratio),
                k: Value::Ratio(k_ratio),
                gamma,
            };
            let p = spec.resolve().unwrap();
            let by = |n: &str| match n {
                "delta0" => p.delta0,
                "epsilon" => p.epsilon,
                "phi" => p.phi,
                "k" => p.k,
                _ => p.gamma,
            };
            let v = values(&d, by);
            seed += 1;
            same(
                &Engine(DesignGeometry::<4>::new(d, v).unwrap()),
                &Engine(CrossMassGeometry(p)),
                [0.0; 8],
                seed,
            );
        }
        for (delta0, phi, k, gamma, alpha0) in [
            (0.1, 0.2, 1.0, 0.1, 1.0),
            (0.0, 0.1, 0.5, 0.02, 0.8),
            (0.3, 0.3, 2.0, 0.5, 1.3),
        ] {
            let p = crate::ma::MaParams::new(delta0, phi, k, gamma, alpha0).unwrap();
            let by = |n: &str| match n {
                "delta0" => p.delta0,
                "phi" => p.phi,
                "k" => p.k,
                "gamma" => p.gamma,
                _ => p.alpha0,
            };
            let mut base = [0.0; 8];
            base[3] = p.alpha0;
            let d = load("ma-internal.toml");
            let v = values(&d, by);
            seed += 1;
            same(
                &Engine(DesignGeometry::<4>::new(d, v.clone()).unwrap()),
                &Engine(MaInternalGeometry(p)),
                base,
                seed,
            );
            let d = load("ma.toml");
            same(
                &Engine(DesignGeometry::<4>::new(d, v).unwrap()),
                &Engine(MaGeometry(p)),
                base,
                seed + 100,
            );
        }
    }
}

#[cfg(test)]
mod mutations {
    use super::*;
    use crate::any::SailSpec;
    use proptest::prelude::*;

    const SHIPPED: [&str; 9] = [
        "mm.toml",
        "simple.toml",
        "ma.toml",
        "ma-internal.toml",
        "cross-mass.toml",
        "pendulum.toml",
        "mm-table.toml",
        "grating-table.toml",
        "grating.toml",
    ];

    fn text(name: &str) -> String {
        std::fs::read_to_string(format!(
            "{}/../../data/designs/{name}",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap()
    }

    /// Whatever parses goes the whole way: the sail at its defaults, its
    /// equilibrium and linearisation, and the equations away from rest;
    /// every failure is an error, not a panic.
    fn all_the_way(text: &str) -> Result<(), TestCaseError> {
        all_the_way_with(text, &shipped_table)
    }

    /// A shipped table, by the path a design names it with.
    fn shipped_table(path: &str) -> Result<String, String> {
        std::fs::read_to_string(format!(
            "{}/../../data/designs/{path}",
            env!("CARGO_MANIFEST_DIR")
        ))
        .map_err(|e| e.to_string())
    }

    fn all_the_way_with(text: &str, tables: TableSource) -> Result<(), TestCaseError> {
        match Design::parse_with(text, tables) {
            Err(e) => prop_assert!(e.line >= 1 && e.column >= 1),
            Ok(d) => {
                if let Ok(sail) = SailSpec::design(Arc::new(d)).resolve() {
                    let _ = sail.linearise();
                    let _ = sail.rhs(&vec![0.01; sail.dim()]);
                    let _ = sail.dissipated_power(&vec![0.01; sail.dim()]);
                }
            }
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        /// Random edits of a shipped file (a character replaced, deleted or
        /// inserted, several times) never panic: the file is refused with a
        /// position, or it parses and the sail built from it answers or
        /// fails with an error.
        #[test]
        fn mutated_files_never_panic(
            file in 0usize..SHIPPED.len(),
            edits in proptest::collection::vec((any::<u16>(), 0u8..3, "[-+*/^()=\\[\\]{}\",.a-z0-9 \n]"), 1..6)
        ) {
            let mut text: Vec<char> = text(SHIPPED[file]).chars().collect();
            for (at, kind, ch) in edits {
                let i = at as usize % text.len().max(1);
                let c = ch.chars().next().unwrap_or(' ');
                match kind {
                    0 => text[i] = c,
                    1 => { text.remove(i); }
                    _ => text.insert(i, c),
                }
            }
            all_the_way(&text.into_iter().collect::<String>())?;
        }

        /// Random edits of a shipped response table never panic: the
        /// design is refused with a position, or it answers or fails with
        /// an error.
        #[test]
        fn mutated_tables_never_panic(
            which in 0usize..2,
            edits in proptest::collection::vec((any::<u16>(), 0u8..3, "[-+.,e0-9 \n#a-z]"), 1..6)
        ) {
            let (design, table) = [
                ("mm-table.toml", "tables/mm-ideal.csv"),
                ("grating-table.toml", "tables/grating.csv"),
            ][which];
            let mut csv: Vec<char> = shipped_table(table).unwrap().chars().collect();
            for (at, kind, ch) in edits {
                let i = at as usize % csv.len().max(1);
                let c = ch.chars().next().unwrap_or(' ');
                match kind {
                    0 => csv[i] = c,
                    1 => { csv.remove(i); }
                    _ => csv.insert(i, c),
                }
            }
            let csv: String = csv.into_iter().collect();
            all_the_way_with(&text(design), &|_| Ok(csv.clone()))?;
        }

        /// Random bytes never panic.
        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            all_the_way(&String::from_utf8_lossy(&bytes))?;
        }
    }
}

#[cfg(test)]
mod response_tables {
    use super::*;
    use crate::any::{AnySail, SailSpec};
    use num_complex::Complex64;

    fn path(name: &str) -> std::path::PathBuf {
        format!("{}/../../data/designs/{name}", env!("CARGO_MANIFEST_DIR")).into()
    }

    fn text(name: &str) -> String {
        std::fs::read_to_string(path(name)).unwrap()
    }

    /// A design's text with its tables from `tables` (path → CSV).
    fn with_tables(text: &str, tables: &[(&str, String)]) -> Arc<Design> {
        let lookup = |p: &str| {
            tables
                .iter()
                .find(|(q, _)| *q == p)
                .map(|(_, t)| t.clone())
                .ok_or_else(|| format!("no table {p}"))
        };
        Arc::new(Design::parse_with(text, &lookup).unwrap_or_else(|e| panic!("{e}")))
    }

    /// The law (f_x, f_y) at every `step` degrees over [−90°, 90°], as CSV.
    fn sampled(step: f64, law: impl Fn(f64) -> (f64, f64)) -> String {
        let mut t = String::from("angle,fx,fy\n");
        let n = (180.0 / step).round() as i64;
        for i in 0..=n {
            let a = (-90.0 + step * i as f64).to_radians();
            let (x, y) = law(a);
            t.push_str(&format!("{a:e},{x:e},{y:e}\n"));
        }
        t
    }

    fn ideal(a: f64) -> (f64, f64) {
        (-a.cos().powi(2) * a.sin(), a.cos().powi(3))
    }

    fn grating(lateral: f64) -> impl Fn(f64) -> (f64, f64) {
        move |a: f64| (a.cos().powi(2) * (lateral - a.sin()), a.cos().powi(3))
    }

    /// The eigenvalues of the design at the parameters `given` over its
    /// defaults.
    fn eigenvalues(d: &Arc<Design>, given: &[(&str, f64)]) -> Vec<Complex64> {
        let mut spec = SailSpec::design(d.clone());
        for (n, v) in given {
            spec = spec.with(n, *v).unwrap();
        }
        let sail: AnySail = spec.resolve().unwrap();
        let lin = sail.linearise().unwrap();
        let roots = sailstab_poly::poly::Poly::new(&lin.char_poly)
            .unwrap()
            .roots()
            .unwrap();
        roots
            .roots
            .iter()
            .map(|r| Complex64::new(r.re, r.im))
            .collect()
    }

    /// The largest distance from an eigenvalue of `a` to the nearest of
    /// `b`'s, relative to the largest modulus.
    fn distance(a: &[Complex64], b: &[Complex64]) -> f64 {
        let scale = b.iter().map(|z| z.norm()).fold(0.0, f64::max);
        a.iter()
            .map(|z| {
                b.iter()
                    .map(|w| (z - w).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
            / scale
    }

    const POINTS: [&[(&str, f64)]; 3] = [
        &[],
        &[("gamma", 0.04), ("k", 0.006)],
        &[("epsilon", 0.2), ("phi", 0.9), ("k", 0.02)],
    ];

    /// mm-table.toml (the ideal mirror at every degree) has mm.toml's
    /// eigenvalues to the spline's accuracy, and the error falls by more
    /// than 6× when the table's step halves (the Jacobian reads the
    /// spline's first derivative, O(h³)).
    #[test]
    fn the_tabulated_ideal_mirror_is_mm_toml() {
        let shipped = Arc::new(Design::read(&path("mm-table.toml")).unwrap());
        let formula = Arc::new(Design::read(&path("mm.toml")).unwrap());
        let source = text("mm-table.toml");
        let at = |step: f64| with_tables(&source, &[("tables/mm-ideal.csv", sampled(step, ideal))]);
        let (coarse, fine) = (at(2.0), at(1.0));
        for given in POINTS {
            let exact = eigenvalues(&formula, given);
            let e_shipped = distance(&eigenvalues(&shipped, given), &exact);
            let e2 = distance(&eigenvalues(&coarse, given), &exact);
            let e1 = distance(&eigenvalues(&fine, given), &exact);
            assert!(e_shipped < 5e-6, "{given:?}: {e_shipped:.2e}");
            assert!(
                (e_shipped - e1).abs() <= 1e-12,
                "{given:?}: {e_shipped:.2e} {e1:.2e}"
            );
            assert!(e2 / e1 > 6.0, "{given:?}: 2°: {e2:.2e}, 1°: {e1:.2e}");
        }
    }

    /// A two-axis table constant along the wavelength is the one-axis
    /// table; one that varies is its formula twin's law at every
    /// wavelength (the law is linear in λ, which the spline holds exactly:
    /// what differs is the angle's spline error, as on one axis).
    #[test]
    fn two_axis_tables_against_one_axis_and_formulas() {
        let two_axes = |lambdas: &[f64], law: &dyn Fn(f64, f64) -> (f64, f64)| {
            let mut t = String::from("wavelength,angle,fx,fy\n");
            for &w in lambdas {
                for i in 0..=180 {
                    let a = (-90.0 + i as f64).to_radians();
                    let (x, y) = law(a, w);
                    t.push_str(&format!("{w:e},{a:e},{x:e},{y:e}\n"));
                }
            }
            t
        };
        let lambdas = [0.8, 0.9, 1.0, 1.1, 1.2, 1.3];
        // Constant in λ.
        let source = text("mm-table.toml");
        let one = with_tables(&source, &[("tables/mm-ideal.csv", sampled(1.0, ideal))]);
        let constant = source.replace(
            "response = { table = \"tables/mm-ideal.csv\" }",
            "response = { table = \"tables/mm-2d.csv\", wavelength = \"1.05 + 0.1*xi\" }",
        );
        let two = with_tables(
            &constant,
            &[("tables/mm-2d.csv", two_axes(&lambdas, &|a, _| ideal(a)))],
        );
        for given in POINTS {
            let d = distance(&eigenvalues(&two, given), &eigenvalues(&one, given));
            assert!(d <= 1e-12, "{given:?}: {d:.2e}");
        }
        // Varying in λ: f_x = cos²ϑ (0.05 λ − sin ϑ) against the formulas.
        let param = "[parameters]\nlambda = { default = 1.0, min = 0.8, max = 1.3 }\n";
        let table = text("grating-table.toml")
            .replacen("[parameters]\n", param, 1)
            .replace(
                "response = { table = \"tables/grating.csv\" }",
                "response = { table = \"tables/grating-2d.csv\", wavelength = \"lambda\" }",
            );
        let law = |a: f64, w: f64| grating(0.05 * w)(a);
        let table = with_tables(
            &table,
            &[("tables/grating-2d.csv", two_axes(&lambdas, &law))],
        );
        let twin = text("grating.toml")
            .replacen("[parameters]\n", param, 1)
            .replace("(0.05 - sin", "(0.05*lambda - sin");
        let twin = Arc::new(Design::parse(&twin).unwrap());
        let one_axis = Arc::new(Design::read(&path("grating-table.toml")).unwrap());
        let formula = Arc::new(Design::read(&path("grating.toml")).unwrap());
        let tolerance = 10.0 * distance(&eigenvalues(&one_axis, &[]), &eigenvalues(&formula, &[]));
        for lambda in [0.85, 1.0, 1.17, 1.3] {
            let given = [("lambda", lambda)];
            let d = distance(&eigenvalues(&table, &given), &eigenvalues(&twin, &given));
            assert!(
                d <= tolerance,
                "λ = {lambda}: {d:.2e} (tolerance {tolerance:.2e})"
            );
        }
        assert!(tolerance < 1e-4, "{tolerance:.2e}");
    }

    /// grating-table.toml against its formula twin grating.toml: the same
    /// eigenvalues to the spline's accuracy over Γ, on both routes.
    #[test]
    fn the_grating_table_is_its_formula_twin() {
        let table = Arc::new(Design::read(&path("grating-table.toml")).unwrap());
        let reference = Arc::new((*table).clone().with_route(Route::Reference));
        let twin = Arc::new(Design::read(&path("grating.toml")).unwrap());
        for gamma in [0.001, 0.01, 0.1, 1.0] {
            let given = [("gamma", gamma)];
            let exact = eigenvalues(&twin, &given);
            let fast = eigenvalues(&table, &given);
            assert!(distance(&fast, &exact) < 5e-6, "Γ = {gamma}");
            assert!(
                distance(&eigenvalues(&reference, &given), &fast) < 1e-13,
                "Γ = {gamma}: the routes differ"
            );
        }
    }

    /// A table's problems are refused at the design's `response` with the
    /// table's own line; a design given as text reads no table file.
    #[test]
    fn table_problems_name_the_table_and_its_line() {
        let source = text("mm-table.toml");
        let mut bad = sampled(1.0, ideal);
        bad = bad.replacen("\n-1.5533", "\n-1.5533x", 1);
        let lookup = |_: &str| Ok::<_, String>(bad.clone());
        let e = Design::parse_with(&source, &lookup).unwrap_err();
        assert!(
            e.message
                .starts_with("table 'tables/mm-ideal.csv':3: angle = '-1.5533"),
            "{e}"
        );
        let line = source
            .lines()
            .position(|l| l.contains("response = {"))
            .unwrap()
            + 1;
        assert_eq!(e.line, line, "{e}");
        let e = Design::parse(&source).unwrap_err();
        assert!(e.message.contains("reads no files"), "{e}");
        let two = source.replace(
            "response = { table = \"tables/mm-ideal.csv\" }",
            "response = { table = \"tables/mm-ideal.csv\", wavelength = \"1\" }",
        );
        let good = sampled(1.0, ideal);
        let lookup = |_: &str| Ok::<_, String>(good.clone());
        let e = Design::parse_with(&two, &lookup).unwrap_err();
        assert!(e.message.contains("no wavelength column"), "{e}");
    }
}
