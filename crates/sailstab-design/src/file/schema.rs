//! The design file's TOML schema as serde reads it: every table and key
//! `docs/designs.md` describes, each formula with its place in the file
//! (`Spanned`), unknown keys refused; and a TOML error in the file's
//! words ([`toml_message`]). [`super::validation`] turns it into a
//! [`super::Design`].

use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDesign {
    pub(super) name: String,
    #[serde(default)]
    pub(super) description: String,
    #[serde(default)]
    pub(super) units: Option<Spanned<String>>,
    pub(super) coordinates: Vec<Spanned<String>>,
    pub(super) parameters: BTreeMap<String, RawParam>,
    #[serde(rename = "mass")]
    pub(super) masses: Vec<RawMass>,
    #[serde(default, rename = "mirror")]
    pub(super) mirrors: Vec<RawMirror>,
    #[serde(default, rename = "force")]
    pub(super) forces: Vec<RawForce>,
    #[serde(default, rename = "generalised_force")]
    pub(super) generalised: Vec<RawGeneralised>,
    #[serde(default)]
    pub(super) beam: Option<Spanned<String>>,
    #[serde(default)]
    pub(super) dissipated_power: Option<Spanned<String>>,
    #[serde(default, rename = "valid")]
    pub(super) valid: Vec<RawValid>,
    #[serde(default)]
    pub(super) start: BTreeMap<Spanned<String>, Spanned<RawStart>>,
    #[serde(default)]
    pub(super) printed: Option<RawPrinted>,
}

/// Closed forms printed elsewhere (a paper), to hold against the
/// first-principles route.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPrinted {
    /// The monic non-trivial factor's coefficients after the leading 1,
    /// descending powers.
    #[serde(default)]
    pub(super) char_poly: Option<Vec<Spanned<String>>>,
    #[serde(default)]
    pub(super) k_min: Option<Spanned<String>>,
    #[serde(default)]
    pub(super) phi_min: Option<Spanned<String>>,
}

/// A start value: a number, or a formula in the parameters.
#[derive(Deserialize)]
#[serde(untagged)]
pub(super) enum RawStart {
    Number(f64),
    Formula(String),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawParam {
    pub(super) default: Spanned<f64>,
    #[serde(default)]
    pub(super) min: Option<f64>,
    #[serde(default)]
    pub(super) max: Option<f64>,
    /// How figures label it (default: the name).
    #[serde(default)]
    pub(super) symbol: Option<String>,
    /// Its kind of quantity ([`UnitKind`]), which gives its SI unit.
    #[serde(default)]
    pub(super) unit: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMass {
    pub(super) name: Spanned<String>,
    pub(super) mass: Spanned<String>,
    pub(super) x: Spanned<String>,
    pub(super) y: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMirror {
    pub(super) mass: Spanned<String>,
    pub(super) normal: [Spanned<String>; 2],
    #[serde(default)]
    pub(super) scale: Option<Spanned<String>>,
    #[serde(default)]
    pub(super) response: Option<RawResponse>,
}

/// A mirror's optical response from a table, in place of the ideal law.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawResponse {
    /// The CSV file, relative to the design file.
    pub(super) table: Spanned<String>,
    /// The wavelength it is read at (a two-axis table's), a formula.
    #[serde(default)]
    pub(super) wavelength: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawForce {
    pub(super) mass: Spanned<String>,
    pub(super) fx: Spanned<String>,
    pub(super) fy: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawGeneralised {
    pub(super) coordinate: Spanned<String>,
    pub(super) q: Spanned<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawValid {
    pub(super) name: String,
    pub(super) positive: Spanned<String>,
}

/// The keys of the file's top level, which TOML puts into a table when
/// they follow its header.
pub(super) const TOP_LEVEL: [&str; 14] = [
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
pub(super) fn toml_message(text: &str, offset: usize, message: &str) -> String {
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
