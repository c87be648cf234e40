//! From the sail flags to the model crate's [`SailSpec`]: a design file,
//! a preset or the model's defaults, then every flag given, by name.

use crate::args::SailArgs;
use crate::error::CliError;
use sailstab_model::any::{AnySail, Model, SailSpec};
use sailstab_model::design::file::Design;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// The design file at `path`, read and checked once per process.
pub fn design(path: &Path) -> Result<Arc<Design>, CliError> {
    static READ: OnceLock<Mutex<HashMap<PathBuf, Arc<Design>>>> = OnceLock::new();
    let cache = READ.get_or_init(Default::default);
    if let Some(d) = cache.lock().ok().and_then(|c| c.get(path).cloned()) {
        return Ok(d);
    }
    let d = Arc::new(Design::read(path).map_err(|e| CliError::Usage(e.to_string()))?);
    if let Ok(mut c) = cache.lock() {
        c.insert(path.to_path_buf(), d.clone());
    }
    Ok(d)
}

/// The sail the flags start from, before any parameter is set: the
/// design's defaults, the preset's values or the model's defaults.
pub fn origin(a: &SailArgs) -> Result<SailSpec, CliError> {
    if let Some(path) = &a.design {
        return Ok(SailSpec::design(design(path)?));
    }
    let model = a.model.as_deref().map(Model::from_name).transpose()?;
    Ok(match &a.preset {
        Some(name) => {
            let spec = SailSpec::preset(name)?;
            if let Some(m) = model.filter(|&m| Some(m) != spec.model()) {
                return Err(CliError::Usage(format!(
                    "preset '{name}' is for the {} model, not the {} model given by --model",
                    spec.name(),
                    m.name()
                )));
            }
            spec
        }
        None => SailSpec::new(model.unwrap_or_default()),
    })
}

/// The unresolved parameters from the flags (and a preset or design).
pub fn spec(a: &SailArgs) -> Result<SailSpec, CliError> {
    let mut spec = origin(a)?;
    for (name, v) in a.given() {
        spec.set(&name, v)
            .map_err(|e| CliError::Usage(format!("--{}: {e}", flag(&name))))?;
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
