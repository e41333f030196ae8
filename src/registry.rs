//! The shipped models by snake-case name (`estm`, `estm_printed`, `pacejka_stm`,
//! `road_train`, `trailer_ex14`, and whatever else [`ctc_models::MODELS`] holds), each with its default
//! parameter file (`models/NAME.toml`, compiled in), and [`Resolved`]: a model named on the
//! command line, shipped or read from a `.ctc` file ([`crate::model_file`]).

use std::path::Path;

use ctc_runtime::Model;

use crate::model_file::{self, FitError, ModelFile, ModelFileError};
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
    /// The model file cannot be read or has errors.
    #[error(transparent)]
    ModelFile(#[from] ModelFileError),
    /// A model file was given without `--params`.
    #[error(
        "model file `{file}` has no parameter file beside it; give one with --params FILE or put it next to the model with the extension .toml (`ctc params {file}` prints a starting file)"
    )]
    FileNeedsParams {
        /// The model file.
        file: String,
    },
    /// `--const` given with a shipped model name (it changes the model's source).
    #[error(
        "--const changes a model's source, so it needs a model file: give the file, e.g. `models/{model}.ctc`, instead of the name `{model}`"
    )]
    ConstNeedsFile {
        /// The model name given.
        model: String,
    },
    /// The parameter file does not fit the model file.
    #[error(transparent)]
    Fit(#[from] FitError),
    /// `A(p)` is singular at the parameters, so `ẋ` is undefined.
    #[error(
        "the mass matrix of model `{model}` is singular at the given parameters, so the equations cannot be solved for the derivatives; it depends on {params}: change them in the parameter file or with --set NAME=VALUE"
    )]
    SingularMass {
        /// The model's name on the command line.
        model: String,
        /// The parameters `A` depends on, with their values.
        params: String,
    },
}

/// A model named on the command line, resolved: a shipped model, or a model file derived at
/// start-up and owned here (borrow it with [`Resolved::entry`]).
#[derive(Debug)]
pub enum Resolved<'m> {
    /// A model of the registry.
    Shipped(Entry<'m>),
    /// A model file.
    File(Box<ModelFile>),
}

impl Resolved<'_> {
    /// The model as a registry entry (a model file has no default parameters).
    pub fn entry(&self) -> Entry<'_> {
        match self {
            Resolved::Shipped(e) => *e,
            Resolved::File(f) => Entry {
                name: f.name(),
                model: f.model(),
                default_params: None,
            },
        }
    }

    /// The model file, if the model is one.
    pub fn file(&self) -> Option<&ModelFile> {
        match self {
            Resolved::File(f) => Some(f),
            Resolved::Shipped(_) => None,
        }
    }

    /// Like [`Entry::params`], and for a model file: `file` (or, without it, the parameter file
    /// beside the model file, `NAME.toml` next to `NAME.ctc`, if there is one) is required and
    /// must be meant for it ([`model_file::check_fit`]). Either way the mass matrix must be regular at the
    /// parameters ([`model_file::singular_mass`]).
    pub fn params(
        &self,
        file: Option<&Path>,
        overrides: &[String],
    ) -> Result<ParamSet<'_>, RegistryError> {
        let entry = self.entry();
        let beside;
        let mut file = file;
        if let Resolved::File(f) = self {
            if file.is_none() {
                beside = sibling_params(Path::new(f.name()));
                file = beside.as_deref();
            }
            let path = file.ok_or_else(|| RegistryError::FileNeedsParams {
                file: f.name().to_owned(),
            })?;
            // Unreadable files are reported by the loader below, with its messages.
            if let Ok(text) = std::fs::read_to_string(path) {
                model_file::check_fit(f.model(), f.name(), path, &text)?;
            }
        }
        let set = entry.params(file, overrides)?;
        if let Some(params) = model_file::singular_mass(entry.model, set.values()) {
            return Err(RegistryError::SingularMass {
                model: entry.name.to_owned(),
                params,
            });
        }
        Ok(set)
    }
}

/// The default parameter file of model file `model`: `NAME.toml` in the same directory as
/// `NAME.ctc`, if it is a regular file.
fn sibling_params(model: &Path) -> Option<std::path::PathBuf> {
    let toml = model.with_extension("toml");
    toml.is_file().then_some(toml)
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

impl<'m> Registry<'m> {
    /// The model `arg` names: a `.ctc` file (a name ending in `.ctc` or containing a path
    /// separator, [`model_file::is_model_path`]), derived now, or a model of the registry.
    pub fn resolve(&self, arg: &str) -> Result<Resolved<'m>, RegistryError> {
        self.resolve_with(arg, &[])
    }

    /// [`Registry::resolve`] with new values for some `const`s of a model file (`--const
    /// N=4`); a shipped model's name with `consts` is an error.
    pub fn resolve_with(
        &self,
        arg: &str,
        consts: &[(String, f64)],
    ) -> Result<Resolved<'m>, RegistryError> {
        if model_file::is_model_path(arg) {
            return Ok(Resolved::File(Box::new(ModelFile::load_with(
                Path::new(arg),
                consts,
            )?)));
        }
        let entry = *self.get(arg)?;
        if !consts.is_empty() {
            return Err(RegistryError::ConstNeedsFile {
                model: arg.to_owned(),
            });
        }
        Ok(Resolved::Shipped(entry))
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

/// The shipped model sources (`models/*.ctc`, compiled in), by file name: what `ctc generate
/// MODEL` derives a shipped model from.
pub const SHIPPED_SOURCES: &[(&str, &str)] = &[
    (
        "car_trailer_large_angle.ctc",
        include_str!("../models/car_trailer_large_angle.ctc"),
    ),
    ("estm.ctc", include_str!("../models/estm.ctc")),
    (
        "estm_lagrange.ctc",
        include_str!("../models/estm_lagrange.ctc"),
    ),
    ("estm_mft.ctc", include_str!("../models/estm_mft.ctc")),
    (
        "estm_printed.ctc",
        include_str!("../models/estm_printed.ctc"),
    ),
    (
        "magic_formula.ctc",
        include_str!("../models/magic_formula.ctc"),
    ),
    (
        "pacejka_lagrange.ctc",
        include_str!("../models/pacejka_lagrange.ctc"),
    ),
    ("pacejka_stm.ctc", include_str!("../models/pacejka_stm.ctc")),
    ("road_train.ctc", include_str!("../models/road_train.ctc")),
    (
        "trailer_ex14.ctc",
        include_str!("../models/trailer_ex14.ctc"),
    ),
    (
        "trailer_ex14_lagrange.ctc",
        include_str!("../models/trailer_ex14_lagrange.ctc"),
    ),
];

/// The shipped model `name` derived from its compiled-in source `models/NAME.ctc`.
pub fn shipped_model_file(name: &str) -> Option<Result<ModelFile, ModelFileError>> {
    let file = format!("{name}.ctc");
    let (_, text) = SHIPPED_SOURCES.iter().find(|(f, _)| *f == file)?;
    let path = Path::new("models").join(&file);
    Some(ModelFile::from_text(
        &path,
        (*text).to_owned(),
        &model_file::Fs::Memory(SHIPPED_SOURCES),
    ))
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
