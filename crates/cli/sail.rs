//! From the sail flags to the model crate's [`SailSpec`]: the preset (if
//! named) or the model's defaults, then every flag given, by name.

use crate::args::SailArgs;
use crate::error::CliError;
use sailstab_model::any::{AnySail, Model, SailSpec};

/// The unresolved parameters from the flags (and a preset, if named).
pub fn spec(a: &SailArgs) -> Result<SailSpec, CliError> {
    let model = a.model.as_deref().map(Model::from_name).transpose()?;
    let mut spec = match &a.preset {
        Some(name) => {
            let spec = SailSpec::preset(name)?;
            if let Some(m) = model.filter(|&m| m != spec.model()) {
                return Err(CliError::Usage(format!(
                    "preset '{name}' is for the {} model, not the {} model given by --model",
                    spec.model().name(),
                    m.name()
                )));
            }
            spec
        }
        None => SailSpec::new(model.unwrap_or_default()),
    };
    for (name, v) in a.given() {
        spec.set(name, v)
            .map_err(|e| CliError::Usage(format!("--{}: {e}", flag(name))))?;
    }
    Ok(spec)
}

/// The validated sail from the flags.
pub fn build(a: &SailArgs) -> Result<AnySail, CliError> {
    Ok(spec(a)?.resolve()?)
}

/// A parameter name as a flag (`phi_ratio` is `--phi-ratio`).
pub fn flag(name: &str) -> String {
    name.replace('_', "-")
}
