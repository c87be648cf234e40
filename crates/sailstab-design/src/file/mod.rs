//! A sail design read from a TOML file of formulas ([`Design`]): its
//! coordinates, parameters, point masses and their positions, mirrors,
//! forces and validity conditions, for the d'Alembert engine
//! ([`sailstab_model::dalembert`]) as a [`Geometry`] (through [`DesignGeometry`],
//! one per number of coordinates). The format is `docs/designs.md`'s.
//!
//! Every formula is parsed once ([`Formula`]); its names are the
//! coordinates, their velocities (`v` + name, as `eig` prints them), the
//! parameters and, in the beam profile, `X` (the mirror's position across
//! the beam).
//!
//! In three parts, as data flows: [`schema`], the TOML as serde reads it;
//! [`validation`], the checks that turn it into a [`Design`] (every error
//! at its line and column); [`geometry`], the design bound to a parameter
//! point as the engine's geometry.

use super::compiled::{Compiled, Frames, Route};
use super::expr::{line_col, Formula, FormulaError};
use super::table::Table;
use sailstab_model::catalog::{ParamInfo, UnitKind};
use sailstab_model::dalembert::{Geometry, Vec2};
use sailstab_model::error::{ParamError, StateError};
use sailstab_model::sail::{c, Scalar};
use std::cell::RefCell;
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

mod geometry;
mod schema;
mod validation;

pub use geometry::{DesignGeometry, MAX_Q};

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
    pub units: sailstab_model::catalog::Model,
    pub params: Vec<DesignParam>,
    /// The parameters as [`SailSpec`](sailstab_model::catalog::ParamInfo) lists them.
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
    /// ([`sailstab_model::enclosure`]).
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

#[cfg(test)]
mod tests {
    use super::*;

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
