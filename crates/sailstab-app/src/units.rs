//! A parameter's facts, each in one place: its symbol and its kind of
//! quantity are the sail's [`ParamInfo`] (the built-in models' table, or
//! the design file's `symbol` and `unit`), and its SI unit follows from
//! the kind and Appendix C's nominal sail ([`SiScales::factor`]).
//!
//! [`SiScales::factor`]: sailstab_sails::any::SiScales::factor

use sailstab_sails::any::{AnySail, Model, ParamInfo};
use std::collections::BTreeMap;

/// The factor that turns parameter `name` of `sail` into SI units, and the
/// unit; None for a pure number or an angle.
pub fn si_factor(sail: &AnySail, name: &str) -> Option<(f64, String)> {
    let info = sail.params().iter().find(|p| p.name == name)?;
    sail.si_scales().factor(info.unit)
}

/// The symbols of `sail`'s parameters, by name.
pub fn symbols(sail: &AnySail) -> BTreeMap<String, String> {
    sail.params()
        .iter()
        .map(|p| (p.name.to_string(), p.symbol.to_string()))
        .collect()
}

/// The symbol of parameter `name`: from `known` (a document's symbols),
/// else the built-in models' table, else the name itself.
pub fn symbol_in(known: &BTreeMap<String, String>, name: &str) -> String {
    known.get(name).cloned().unwrap_or_else(|| symbol(name))
}

/// The paper's symbol of parameter `name` (the built-in models' table), or
/// the name itself.
pub fn symbol(name: &str) -> String {
    built_in(name).map_or_else(|| name.to_string(), |p| p.symbol.to_string())
}

fn built_in(name: &str) -> Option<&'static ParamInfo> {
    Model::ALL
        .iter()
        .flat_map(|m| m.params())
        .find(|p| p.name == name)
}
