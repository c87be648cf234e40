//! The sail a request is about ([`SailRequest`]): a built-in model, a preset
//! or a design file, and the parameters set over it, checked once for both
//! front ends.

use crate::error::{field, usage, AppError};
use sailstab_design::compiled::Route;
use sailstab_design::file::Design;
use sailstab_model::presets::preset;
use sailstab_sails::any::{canonical_name, AnySail, Model, SailSpec};
use std::path::Path;
use std::sync::Arc;

/// A sail as a user states it, validated: where it starts from (a model's
/// defaults, a preset's values over them, or a design file's defaults) and
/// the parameters given over that, each once.
#[derive(Debug, Clone, PartialEq)]
pub struct SailRequest {
    /// The model's or design's defaults, before any value is set.
    origin: SailSpec,
    /// A preset's values and then the user's, in the order they are set.
    settings: Vec<(String, f64)>,
    /// The user's values alone.
    given: Vec<(String, f64)>,
    /// `origin` with `settings` set.
    spec: SailSpec,
    /// How a front end's user gave a value, by name, where it is not the
    /// flag of that name (`--set gamma=0.2`), for messages.
    typed: Vec<(String, String)>,
}

/// A parameter name as a flag (`phi_ratio` is `--phi-ratio`).
pub fn flag(name: &str) -> String {
    name.replace('_', "-")
}

impl SailRequest {
    /// The sail from a model (default MM), a preset or a design file, and
    /// the parameters given by name over it (either spelling: `phi-ratio`
    /// is `phi_ratio`).
    ///
    /// Refused: a design with a model or a preset; a preset of another model
    /// than the one given; a parameter given twice, or with its other form
    /// (`phi` and `phi_ratio`); a name the sail does not have
    /// ([`AppError::UnknownName`]).
    pub fn new(
        model: Option<&str>,
        preset_name: Option<&str>,
        design: Option<&Path>,
        given: Vec<(String, f64)>,
    ) -> Result<SailRequest, AppError> {
        let model = model.map(Model::from_name).transpose()?;
        let (origin, preset_values) = match (design, preset_name, model) {
            (Some(_), _, Some(_)) => {
                return Err(usage(format!(
                    "{} conflicts with {}: a design file is a sail of its own",
                    field("design"),
                    field("model")
                )))
            }
            (Some(_), Some(_), None) => {
                return Err(usage(format!(
                    "{} conflicts with {}: presets are for the built-in models",
                    field("design"),
                    field("preset")
                )))
            }
            (Some(path), None, None) => (SailSpec::design(Arc::new(Design::read(path)?)), vec![]),
            (None, Some(name), model) => {
                let p = preset(name)?;
                let own = Model::from_name(&p.model)?;
                if let Some(m) = model.filter(|&m| m != own) {
                    return Err(usage(format!(
                        "preset '{name}' is for the {} model, not the {} model given by {}",
                        own.name(),
                        m.name(),
                        field("model")
                    )));
                }
                let values = p.values().map(|(n, v)| (n.to_string(), v)).collect();
                (SailSpec::new(own), values)
            }
            (None, None, model) => (SailSpec::new(model.unwrap_or_default()), vec![]),
        };
        SailRequest::over(origin, preset_values, given)
    }

    /// The same sail with `given` set over the values it has (a caller
    /// that needs the sail's parameter names before it has the values).
    pub fn with(self, given: Vec<(String, f64)>) -> Result<SailRequest, AppError> {
        let mut all = self.given.clone();
        all.extend(given);
        let preset: Vec<(String, f64)> =
            self.settings[..self.settings.len() - self.given.len()].to_vec();
        SailRequest::over(self.origin, preset, all)
    }

    /// The same sail with a design's equations evaluated by `route`
    /// (`Route::Reference`: the formula interpreter, for cross-checks).
    /// Refused for a built-in model unless `route` is the default.
    pub fn with_design_route(mut self, route: Route) -> Result<SailRequest, AppError> {
        match (
            self.origin.with_design_route(route),
            self.spec.with_design_route(route),
        ) {
            (Some(origin), Some(spec)) => {
                self.origin = origin;
                self.spec = spec;
                Ok(self)
            }
            _ if route == Route::Compiled => Ok(self),
            _ => Err(usage(format!(
                "{} applies to design files ({}): the built-in models have one route",
                field("design_route"),
                field("design")
            ))),
        }
    }

    /// The sail of an already read design file with the values given.
    pub fn design(design: Arc<Design>, given: Vec<(String, f64)>) -> Result<SailRequest, AppError> {
        SailRequest::over(SailSpec::design(design), vec![], given)
    }

    fn over(
        origin: SailSpec,
        preset_values: Vec<(String, f64)>,
        given: Vec<(String, f64)>,
    ) -> Result<SailRequest, AppError> {
        let given: Vec<(String, f64)> = given
            .into_iter()
            .map(|(n, v)| (canonical_name(n.trim()), v))
            .collect();
        let mut spec = origin.clone();
        for (name, v) in &preset_values {
            spec.set(name, *v)?;
        }
        for (i, (name, _)) in given.iter().enumerate() {
            let before = &given[..i];
            if before.iter().any(|(n, _)| n == name) {
                return Err(usage(format!("{} is given twice", field(name))));
            }
            let partner =
                |a: &str, b: &str| origin.param(a).and_then(|p| p.ratio_of.as_deref()) == Some(b);
            if let Some((other, _)) = before
                .iter()
                .find(|(n, _)| partner(n, name) || partner(name, n))
            {
                return Err(usage(format!(
                    "{} conflicts with {}: they set the same parameter; give one",
                    field(name),
                    field(other)
                )));
            }
        }
        for (name, v) in &given {
            spec.set(name, *v)
                .map_err(|e| AppError::from(e).at(&field(name)))?;
        }
        let mut settings = preset_values;
        settings.extend(given.iter().cloned());
        Ok(SailRequest {
            origin,
            settings,
            given,
            spec,
            typed: vec![],
        })
    }

    /// The parameters, unresolved (for a sweep to vary one by name).
    pub fn spec(&self) -> &SailSpec {
        &self.spec
    }

    /// The validated sail.
    pub fn sail(&self) -> Result<AnySail, AppError> {
        Ok(self.spec.resolve()?)
    }

    /// The values the user gave, by name.
    pub fn given(&self) -> &[(String, f64)] {
        &self.given
    }

    /// The same request, with how the user typed some of the values
    /// (`("gamma", "--set gamma=0.2")`), which messages then quote.
    pub fn typed_as(mut self, typed: Vec<(String, String)>) -> SailRequest {
        self.typed = typed;
        self
    }

    /// A given value as the user typed it (`--set gamma=0.2`), or the
    /// parameter as a field (`--gamma`, `gamma`).
    pub fn quoted(&self, name: &str) -> String {
        self.typed
            .iter()
            .find(|(n, _)| n == name)
            .map_or_else(|| field(name), |(_, t)| t.clone())
    }

    /// Whether the user gave `name` or its other form (`phi` and
    /// `phi_ratio`), and which.
    pub fn sets(&self, name: &str) -> Option<&str> {
        let info = self.spec.param(name)?;
        self.given.iter().map(|(g, _)| g.as_str()).find(|g| {
            *g == info.name
                || info.ratio_of.as_deref() == Some(*g)
                || self.spec.param(g).and_then(|p| p.ratio_of.as_deref())
                    == Some(info.name.as_ref())
        })
    }

    /// The defaults the sail starts from and the values set over them (a
    /// preset's, then the user's), in order: what an ensemble's base point
    /// keeps, so that a value given relative to a minimum stays relative as
    /// the minimum moves.
    pub fn base(&self) -> (SailSpec, Vec<(String, f64)>) {
        (self.origin.clone(), self.settings.clone())
    }
}

impl Default for SailRequest {
    /// The paper's Sec. VI sail (the MM model's defaults).
    fn default() -> Self {
        let spec = SailSpec::new(Model::default());
        SailRequest {
            origin: spec.clone(),
            settings: vec![],
            given: vec![],
            spec,
            typed: vec![],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(
        model: Option<&str>,
        preset: Option<&str>,
        given: &[(&str, f64)],
    ) -> Result<SailRequest, AppError> {
        let given = given.iter().map(|(n, v)| (n.to_string(), *v)).collect();
        SailRequest::new(model, preset, None, given)
    }

    #[test]
    fn conflicts_are_refused_with_both_names() {
        let e = req(None, None, &[("phi", 0.8), ("phi_ratio", 1.1)]).unwrap_err();
        assert!(
            e.to_string().contains("phi_ratio conflicts with phi"),
            "{e}"
        );
        let e = req(None, None, &[("k_ratio", 2.0), ("k", 0.004)]).unwrap_err();
        assert!(e.to_string().contains("k conflicts with k_ratio"), "{e}");
        let e = req(None, None, &[("gamma", 0.1), ("gamma", 0.2)]).unwrap_err();
        assert!(e.to_string().contains("given twice"), "{e}");
        let e = req(Some("ma"), Some("fig3a"), &[]).unwrap_err();
        assert!(e.to_string().contains("is for the mm model"), "{e}");
        let e =
            SailRequest::new(Some("simple"), None, Some(Path::new("x.toml")), vec![]).unwrap_err();
        assert!(e.to_string().contains("design conflicts with model"), "{e}");
    }

    #[test]
    fn an_unknown_name_is_its_own_kind() {
        let e = req(None, None, &[("gammma", 0.1)]).unwrap_err();
        assert!(
            matches!(&e, AppError::UnknownName { name, .. } if name == "gammma"),
            "{e:?}"
        );
        assert!(e.to_string().starts_with("gammma: "), "{e}");
    }

    #[test]
    fn a_preset_then_the_given_values() {
        let r = req(None, Some("fig3b"), &[("gamma", 0.02)]).unwrap();
        let (origin, settings) = r.base();
        assert_eq!(origin, SailSpec::new(Model::Mm));
        assert_eq!(settings.last(), Some(&("gamma".to_string(), 0.02)));
        assert_eq!(r.sets("k"), None);
        assert_eq!(r.sets("gamma"), Some("gamma"));
        let v = r.sail().unwrap().values();
        assert_eq!(v.get("gamma"), Some(0.02));
    }
}
