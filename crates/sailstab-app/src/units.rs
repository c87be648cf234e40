//! SI units of a sail's quantities, from Appendix C's nominal sail
//! ([`sailstab_model::any::SiScales`]): the one place that says which
//! parameter has which unit.

use sailstab_model::any::AnySail;

/// The factor that turns parameter `name` of `sail` into SI units, and the
/// unit; None for a dimensionless one.
pub fn si_factor(sail: &AnySail, name: &str) -> Option<(f64, String)> {
    let s = sail.si_scales();
    match name {
        "k" => Some((s.k_s, s.k_unit)),
        "gamma" => Some((s.gamma_s, s.gamma_unit)),
        _ => None,
    }
}

/// The paper's symbol of parameter `name` (the built-in models' table,
/// [`sailstab_model::any::ParamInfo::symbol`]), or the name itself.
pub fn symbol(name: &str) -> String {
    sailstab_model::any::Model::ALL
        .iter()
        .flat_map(|m| m.params())
        .find(|p| p.name == name)
        .map_or_else(|| name.to_string(), |p| p.symbol.to_string())
}
