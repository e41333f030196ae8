//! The shipped models by snake-case name (`estm`, `estm_printed`, `pacejka_stm`,
//! `trailer_ex14`, and whatever else [`ctc_models::MODELS`] holds), each with its default
//! parameter file (`models/NAME.toml`, compiled in).

use ctc_runtime::Model;

use crate::params::{Origin, ParamSet, ParamsError, suggest};

/// The model used when none is named.
pub const DEFAULT_MODEL: &str = "estm";

/// One model available by name.
#[derive(Clone, Copy)]
pub struct Entry<'m> {
    /// The snake-case name used on the command line and for files, e.g. `"pacejka_stm"`.
    pub name: &'m str,
    /// The model.
    pub model: &'m dyn Model,
    /// The text of its default parameter file, if it ships one.
    pub default_params: Option<&'m str>,
}

impl std::fmt::Debug for Entry<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Entry")
            .field("name", &self.name)
            .finish_non_exhaustive()
    }
}

impl<'m> Entry<'m> {
    /// The model's default parameter set (not yet checked by [`ParamSet::validate`]).
    pub fn defaults(&self) -> Result<ParamSet<'m>, RegistryError> {
        let text = self
            .default_params
            .ok_or_else(|| RegistryError::NoDefaults {
                model: self.name.to_owned(),
            })?;
        Ok(ParamSet::parse(
            self.model,
            self.name,
            text,
            Origin::Defaults(self.name.to_owned()),
        )?)
    }

    /// The parameter set from `file` if given, else the defaults, with the `overrides`
    /// (`NAME=VALUE`) applied in order and the model's conditions checked.
    pub fn params(
        &self,
        file: Option<&std::path::Path>,
        overrides: &[String],
    ) -> Result<ParamSet<'m>, RegistryError> {
        let mut set = match file {
            Some(path) => ParamSet::load(self.model, self.name, path)?,
            None => self.defaults()?,
        };
        for spec in overrides {
            set.apply_override(spec)?;
        }
        set.validate()?;
        Ok(set)
    }
}

/// Why a model could not be found or its parameters not built.
#[derive(Debug, thiserror::Error)]
pub enum RegistryError {
    /// No model of that name.
    #[error("unknown model `{name}`{hint} (available: {available})")]
    Unknown {
        /// The name given.
        name: String,
        /// `"; did you mean `X`?"` or empty.
        hint: String,
        /// Comma-separated names of all models.
        available: String,
    },
    /// The model ships no default parameter file.
    #[error(
        "model `{model}` ships no default parameters; give a parameter file with --params FILE"
    )]
    NoDefaults {
        /// The model.
        model: String,
    },
    /// The parameters are bad.
    #[error(transparent)]
    Params(#[from] ParamsError),
}

/// A list of models by name.
#[derive(Clone, Debug)]
pub struct Registry<'m> {
    entries: Vec<Entry<'m>>,
}

impl<'m> Registry<'m> {
    /// A registry of the given entries, in listing order.
    pub fn new(entries: Vec<Entry<'m>>) -> Self {
        Self { entries }
    }

    /// The entries, in listing order.
    pub fn entries(&self) -> &[Entry<'m>] {
        &self.entries
    }

    /// The entry called `name`, or an error listing the names (with a suggestion if one is
    /// close).
    pub fn get(&self, name: &str) -> Result<&Entry<'m>, RegistryError> {
        self.entries.iter().find(|e| e.name == name).ok_or_else(|| {
            let names = self.entries.iter().map(|e| e.name);
            RegistryError::Unknown {
                name: name.to_owned(),
                hint: match suggest(name, names.clone(), String::new) {
                    h if h.is_empty() => h,
                    h => format!("; {h}"),
                },
                available: names.collect::<Vec<_>>().join(", "),
            }
        })
    }
}

impl Registry<'static> {
    /// Every model of [`ctc_models::MODELS`], in its order, with its shipped parameter file.
    pub fn shipped() -> Self {
        Self::new(
            ctc_models::MODELS
                .iter()
                .map(|&(name, model)| Entry {
                    name,
                    model,
                    default_params: default_params(name),
                })
                .collect(),
        )
    }
}

/// The shipped default parameter file of model `name`, if any (the generator's table
/// [`ctc_models::DEFAULT_PARAMS`]).
pub fn default_params(name: &str) -> Option<&'static str> {
    ctc_models::default_params(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_model_has_valid_complete_defaults() {
        let reg = Registry::shipped();
        let names: Vec<&str> = reg.entries().iter().map(|e| e.name).collect();
        for want in ["estm", "estm_printed", "pacejka_stm", "trailer_ex14"] {
            assert!(names.contains(&want), "{want} missing from {names:?}");
        }
        for e in reg.entries() {
            let p = e
                .params(None, &[])
                .unwrap_or_else(|err| panic!("{}: {err}", e.name));
            assert_eq!(p.values().len(), e.model.info().np());
            // The listed name is the one ctc_models resolves.
            let by_name = ctc_models::by_name(e.name).unwrap();
            assert!(std::ptr::addr_eq(by_name, e.model));
        }
        assert!(reg.get(DEFAULT_MODEL).is_ok());
    }

    #[test]
    fn unknown_model_suggests_and_lists() {
        let reg = Registry::shipped();
        let e = reg.get("estn").unwrap_err().to_string();
        assert!(
            e.contains("unknown model `estn`; did you mean `estm`?"),
            "{e}"
        );
        assert!(
            e.contains("pacejka_stm") && e.contains("trailer_ex14"),
            "{e}"
        );
        let e = reg.get("quarter_car").unwrap_err().to_string();
        assert!(!e.contains("did you mean"), "{e}");
    }

    #[test]
    fn overrides_and_conditions_apply() {
        let reg = Registry::shipped();
        let e = reg.get("estm").unwrap();
        let p = e.params(None, &["m2=1500".into()]).unwrap();
        assert_eq!(p.get("m2"), Some(1500.0));
        let err = e.params(None, &["m2=-1".into()]).unwrap_err().to_string();
        assert!(err.contains("`m2`") && err.contains("m2 > 0"), "{err}");
        let err = e
            .params(None, &["d1r_C=1.5".into()])
            .unwrap_err()
            .to_string();
        assert!(err.contains("d1r_C <= 1"), "{err}");
    }
}
