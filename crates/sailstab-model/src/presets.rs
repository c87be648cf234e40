//! The paper's parameter presets (`data/presets.json`) and published numbers
//! (`data/paper_values.json`), compiled into the library.

use crate::error::ParamError;
use serde::Deserialize;
use std::collections::BTreeMap;

const PRESETS_JSON: &str = include_str!("../../../data/presets.json");
const PAPER_VALUES_JSON: &str = include_str!("../../../data/paper_values.json");

/// A named parameter set. Unset fields take the model's defaults.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    pub model: String,
    pub delta0: Option<f64>,
    pub epsilon: Option<f64>,
    pub phi: Option<f64>,
    pub phi_ratio: Option<f64>,
    pub k: Option<f64>,
    pub k_ratio: Option<f64>,
    pub gamma: Option<f64>,
    pub alpha0: Option<f64>,
    /// Where in the paper the set comes from.
    pub source: String,
}

#[derive(Deserialize)]
struct PresetFile {
    presets: BTreeMap<String, Preset>,
}

/// A number printed in the paper, with its printed rounding and source.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperValue {
    pub name: String,
    pub value: f64,
    /// Half a unit of the last printed digit.
    pub half_width: f64,
    /// The preset the value belongs to.
    pub params: String,
    pub source: String,
}

#[derive(Deserialize)]
struct ValueFile {
    values: Vec<PaperValue>,
}

/// All presets by name.
pub fn presets() -> BTreeMap<String, Preset> {
    // The file is part of the build; a malformed file fails the test suite.
    serde_json::from_str::<PresetFile>(PRESETS_JSON)
        .map(|f| f.presets)
        .unwrap_or_default()
}

/// The preset called `name`.
///
/// ```
/// let p = sailstab_model::presets::preset("fig3b").unwrap();
/// assert_eq!(p.k_ratio, Some(4.6869));
/// ```
pub fn preset(name: &str) -> Result<Preset, ParamError> {
    let all = presets();
    all.get(name).cloned().ok_or_else(|| {
        ParamError::UnknownPreset(
            name.to_string(),
            all.keys().cloned().collect::<Vec<_>>().join(", "),
        )
    })
}

/// All published values.
pub fn paper_values() -> Vec<PaperValue> {
    serde_json::from_str::<ValueFile>(PAPER_VALUES_JSON)
        .map(|f| f.values)
        .unwrap_or_default()
}

/// The published value called `name`, if the data file has it.
pub fn paper_value(name: &str) -> Option<PaperValue> {
    paper_values().into_iter().find(|v| v.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_files_parse_and_reference_known_presets() {
        serde_json::from_str::<PresetFile>(PRESETS_JSON).unwrap();
        let values = serde_json::from_str::<ValueFile>(PAPER_VALUES_JSON)
            .unwrap()
            .values;
        assert!(values.len() > 30);
        let names = presets();
        for v in &values {
            assert!(
                names.contains_key(&v.params),
                "{} names unknown preset {}",
                v.name,
                v.params
            );
            assert!(v.half_width >= 0.0 && !v.source.is_empty());
        }
        assert!(preset("nope").unwrap_err().to_string().contains("fig3a"));
    }
}
