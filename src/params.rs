//! Parameter sets: a model's parameter values loaded from a flat TOML file, with `--set`
//! overrides, checked for completeness, finiteness and the model's own `require` conditions.
//!
//! A parameter file is flat TOML, one `name = value` per line, SI units and radians, comments
//! allowed:
//!
//! ```toml
//! # car
//! m1 = 1955.0   # total mass [kg]
//! Iz1 = 2690    # yaw inertia [kg m^2] (integers are fine)
//! ```
//!
//! Every parameter of the model must appear exactly once (TOML itself rejects a repeated key);
//! an unknown name is an error with a "did you mean" suggestion. Overrides (`NAME=VALUE`) are
//! applied after loading, and [`ParamSet::validate`] then runs the model's
//! [`Model::validate`]. No function here panics on bad input, and no value is ever NaN or
//! infinite.

use std::fmt;
use std::path::{Path, PathBuf};

use ctc_param_file::BadValue;
pub use ctc_param_file::{LineNo, MAX_PARAMS_FILE, ReadError, TextError};
use ctc_runtime::{Model, ParamError};

/// Where parameter values came from, for error messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Origin {
    /// A parameter file given by the user.
    File(PathBuf),
    /// The default parameter file shipped with the named model.
    Defaults(String),
    /// A `--set NAME=VALUE` override.
    Override,
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::File(p) => write!(f, "parameter file `{}`", p.display()),
            Origin::Defaults(m) => write!(f, "the default parameters of model `{m}`"),
            Origin::Override => write!(f, "--set"),
        }
    }
}

/// Why a parameter set could not be built. Each message is one line that names the parameter
/// (or file) and says how to fix it.
#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    /// The parameter file could not be read (see [`ReadError`]).
    #[error(transparent)]
    File(#[from] ReadError),
    /// The text is not a flat TOML file of finite numbers, or an override's value is not a
    /// finite number (see [`TextError`]).
    #[error(transparent)]
    Text(#[from] TextError),
    /// A name that is not a parameter of the model.
    #[error("unknown parameter `{name}` in {origin}{at} for model `{model}`{hint}")]
    Unknown {
        /// The name given.
        name: String,
        /// Where it was given.
        origin: Origin,
        /// `", line N"` or empty.
        at: LineNo,
        /// The model's snake name.
        model: String,
        /// `"; did you mean `X`?"` or a pointer to the list of names.
        hint: String,
    },
    /// A parameter the file does not give.
    #[error(
        "parameter `{name}` is missing from {origin}; add a line `{name} = VALUE` (see `ctc params {model}` for all names)"
    )]
    Missing {
        /// The missing parameter.
        name: &'static str,
        /// The file.
        origin: Origin,
        /// The model's snake name.
        model: String,
    },
    /// An override that is not of the form `NAME=VALUE`.
    #[error("malformed override `{spec}`; write `--set NAME=VALUE`, e.g. `--set m2=1500`")]
    MalformedOverride {
        /// The override as given.
        spec: String,
    },
    /// The values violate one of the model's `require` conditions.
    #[error("{error}; change `{}` in the parameter file or with `--set {}=VALUE`", error.param, error.param)]
    Invalid {
        /// The model's error.
        error: ParamError,
    },
}

/// A complete set of parameter values for one model, in [`ctc_runtime::ModelInfo::params`]
/// order. Every value is finite (a `ParamSet` with a NaN cannot be built).
#[derive(Clone)]
pub struct ParamSet<'m> {
    model: &'m dyn Model,
    model_name: String,
    values: Vec<f64>,
}

impl fmt::Debug for ParamSet<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ParamSet")
            .field("model", &self.model_name)
            .field("values", &self.values)
            .finish()
    }
}

impl<'m> ParamSet<'m> {
    /// Parses a flat TOML parameter text for `model` (called `model_name` in messages), taken
    /// from `origin`. Every parameter must be given; the model's `require` conditions are
    /// *not* checked yet (overrides may follow), see [`ParamSet::validate`].
    pub fn parse(
        model: &'m dyn Model,
        model_name: &str,
        text: &str,
        origin: Origin,
    ) -> Result<Self, ParamsError> {
        let shown = origin.to_string();
        let entries = ctc_param_file::parse(text, &shown)?;
        let info = model.info();
        let mut values = vec![None; info.np()];
        for entry in &entries {
            // A table first, then the name, then the value: the first fault of the entry.
            if entry.value == Err(BadValue::Table) {
                entry.number(&shown)?;
            }
            let Some(i) = info.param_index(&entry.name) else {
                let at = LineNo(Some(entry.line));
                return Err(unknown(model, model_name, &entry.name, origin, at));
            };
            values[i] = Some(entry.number(&shown)?);
        }
        let values = values
            .iter()
            .zip(info.params)
            .map(|(v, p)| {
                v.ok_or_else(|| ParamsError::Missing {
                    name: p.name,
                    origin: origin.clone(),
                    model: model_name.to_owned(),
                })
            })
            .collect::<Result<Vec<f64>, _>>()?;
        Ok(Self {
            model,
            model_name: model_name.to_owned(),
            values,
        })
    }

    /// Reads and parses the parameter file at `path` (see [`ParamSet::parse`]). The path must
    /// be a regular file (checked before it is opened, so a FIFO cannot block) of at most
    /// [`MAX_PARAMS_FILE`] bytes ([`ctc_param_file::read_bounded`]).
    pub fn load(model: &'m dyn Model, model_name: &str, path: &Path) -> Result<Self, ParamsError> {
        let text = ctc_param_file::read_bounded(path)?;
        Self::parse(model, model_name, &text, Origin::File(path.to_owned()))
    }

    /// Builds a set from values in parameter order (e.g. computed ones), rejecting non-finite
    /// values. Panics never; a wrong length is reported as the first missing parameter.
    pub fn from_values(
        model: &'m dyn Model,
        model_name: &str,
        values: &[f64],
    ) -> Result<Self, ParamsError> {
        let info = model.info();
        if values.len() < info.np() {
            return Err(ParamsError::Missing {
                name: info.params[values.len()].name,
                origin: Origin::Override,
                model: model_name.to_owned(),
            });
        }
        let mut set = Self {
            model,
            model_name: model_name.to_owned(),
            values: vec![0.0; info.np()],
        };
        for (p, &v) in info.params.iter().zip(values) {
            set.set(p.name, v)?;
        }
        Ok(set)
    }

    /// Applies one override `NAME=VALUE` (spaces around either side allowed; the value is a
    /// Rust/TOML float such as `1500`, `1.5e3`, `-0.1`).
    pub fn apply_override(&mut self, spec: &str) -> Result<(), ParamsError> {
        let (name, value) =
            parse_assignment(spec).ok_or_else(|| ParamsError::MalformedOverride {
                spec: spec.to_owned(),
            })?;
        let Some(_) = self.model.info().param_index(name) else {
            return Err(unknown(
                self.model,
                &self.model_name,
                name,
                Origin::Override,
                LineNo(None),
            ));
        };
        let v: f64 = value.parse().map_err(|_| TextError::NotNumeric {
            name: name.to_owned(),
            origin: Origin::Override.to_string(),
            at: LineNo(None),
            found: format!("`{value}`"),
        })?;
        self.set(name, v)
    }

    /// Sets parameter `name` to `value`; the value must be finite and the name known.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ParamsError> {
        let i = self.model.info().param_index(name).ok_or_else(|| {
            unknown(
                self.model,
                &self.model_name,
                name,
                Origin::Override,
                LineNo(None),
            )
        })?;
        if !value.is_finite() {
            return Err(TextError::NonFinite {
                name: name.to_owned(),
                origin: Origin::Override.to_string(),
                at: LineNo(None),
                value,
            }
            .into());
        }
        self.values[i] = value;
        Ok(())
    }

    /// Runs the model's `require` conditions ([`Model::validate`]) on the values.
    pub fn validate(&self) -> Result<(), ParamsError> {
        self.model
            .validate(&self.values)
            .map_err(|error| ParamsError::Invalid { error })
    }

    /// The value of parameter `name`, if the model has it.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.model.info().param_index(name).map(|i| self.values[i])
    }

    /// The values in parameter order, the slice the [`Model`] methods take.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The model the set is for.
    pub fn model(&self) -> &'m dyn Model {
        self.model
    }

    /// The model's name as used in messages (its snake name).
    pub fn model_name(&self) -> &str {
        &self.model_name
    }

    /// The set as a flat TOML text that [`ParamSet::parse`] reads back to the same values
    /// (floats are written with Rust's shortest round-trip formatting).
    pub fn to_toml(&self) -> String {
        let mut out = format!(
            "# parameters of model `{}` (SI units, rad)\n",
            self.model_name
        );
        for (p, v) in self.model.info().params.iter().zip(&self.values) {
            out.push_str(&format!("{} = {}\n", p.name, toml_float(*v)));
        }
        out
    }
}

/// `"did you mean `X`?"` for the candidate the code generator's one "did you mean"
/// ([`codegen::lower::did_you_mean`]: the closest by edit distance, case-insensitive, within a
/// third of the longer name) picks, else `otherwise()`: the one wording of a suggestion after
/// an unknown name, in model files and on the command line alike.
pub fn suggest<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
    otherwise: impl FnOnce() -> String,
) -> String {
    match codegen::lower::did_you_mean(name, candidates.into_iter()) {
        Some(s) => format!("did you mean `{s}`?"),
        None => otherwise(),
    }
}

/// Splits `NAME=VALUE` into trimmed, non-empty parts.
pub fn parse_assignment(spec: &str) -> Option<(&str, &str)> {
    let (name, value) = spec.split_once('=')?;
    let (name, value) = (name.trim(), value.trim());
    (!name.is_empty() && !value.is_empty()).then_some((name, value))
}

fn unknown(
    model: &dyn Model,
    model_name: &str,
    name: &str,
    origin: Origin,
    at: LineNo,
) -> ParamsError {
    let names = model.info().params.iter().map(|p| p.name);
    let hint = format!(
        "; {}",
        suggest(name, names, || format!(
            "see `ctc params {model_name}` for its parameter names"
        ))
    );
    ParamsError::Unknown {
        name: name.to_owned(),
        origin,
        at,
        model: model_name.to_owned(),
        hint,
    }
}

/// A float in a form TOML reads back exactly (always with a `.` or exponent).
fn toml_float(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) {
        s
    } else {
        format!("{s}.0")
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use ctc_runtime::{ModelInfo, ParamInfo};

    /// A hand-written two-state model (a damped oscillator moving at speed `v`) with the
    /// `require` conditions `m > 0`, `v > 0`, `c >= 0`.
    pub(crate) struct Osc;

    static OSC_INFO: ModelInfo = ModelInfo {
        name: "Osc",
        doc: "A damped oscillator.",
        states: &["x", "dx"],
        inputs: &["f"],
        params: &[
            ParamInfo {
                name: "m",
                doc: "mass [kg]",
            },
            ParamInfo {
                name: "k",
                doc: "stiffness [N/m]",
            },
            ParamInfo {
                name: "c",
                doc: "damping [N s/m]",
            },
            ParamInfo {
                name: "Iz1",
                doc: "inertia [kg m^2]",
            },
            ParamInfo {
                name: "v",
                doc: "speed [m/s]",
            },
        ],
        outputs: &[],
        speed: Some("v"),
        groups: &[],
    };

    impl Model for Osc {
        fn info(&self) -> &'static ModelInfo {
            &OSC_INFO
        }
        fn validate(&self, p: &[f64]) -> Result<(), ParamError> {
            let checks: [(bool, &'static str, usize, &'static str); 3] = [
                (p[0] > 0.0, "m", 0, "m > 0"),
                (p[2] >= 0.0, "c", 2, "c >= 0"),
                (p[4] > 0.0, "v", 4, "v > 0"),
            ];
            for (ok, param, i, condition) in checks {
                if !ok {
                    return Err(ParamError {
                        param,
                        value: p[i],
                        condition,
                        reason: "",
                    });
                }
            }
            Ok(())
        }
        fn mass_matrix(&self, p: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&[1.0, 0.0, 0.0, p[0]]);
        }
        fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&[0.0, p[1], -1.0, p[2]]);
        }
        fn nonlinear(&self, _x: &[f64], u: &[f64], _p: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&[0.0, u[0]]);
        }
        fn rhs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
            out[0] = x[1];
            out[1] = (u[0] - p[1] * x[0] - p[2] * x[1]) / p[0];
        }
        fn jacobian(&self, _x: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&[0.0, -p[1] / p[0], 1.0, -p[2] / p[0]]);
        }
        fn input_jacobian(&self, _x: &[f64], _u: &[f64], p: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&[0.0, 1.0 / p[0]]);
        }
        fn outputs(&self, _x: &[f64], _u: &[f64], _p: &[f64], _out: &mut [f64]) {}
    }

    const GOOD: &str = "# oscillator\nm = 2.0 # kg\nk = 50\nc = 0.5\nIz1 = 3.0\nv = 10.0\n";

    fn parse(text: &str) -> Result<ParamSet<'static>, ParamsError> {
        ParamSet::parse(&Osc, "osc", text, Origin::File("osc.toml".into()))
    }

    fn msg(e: ParamsError) -> String {
        let s = e.to_string();
        assert!(!s.contains('\n'), "message is not one line: {s}");
        s
    }

    #[test]
    fn loads_a_complete_file_in_parameter_order() {
        let p = parse(GOOD).unwrap();
        assert_eq!(p.values(), &[2.0, 50.0, 0.5, 3.0, 10.0]);
        assert_eq!(p.get("k"), Some(50.0));
        p.validate().unwrap();
    }

    #[test]
    fn to_toml_round_trips() {
        let mut p = parse(GOOD).unwrap();
        p.set("k", 0.1 + 0.2).unwrap();
        p.set("m", 1e-300).unwrap();
        let q = parse(&p.to_toml()).unwrap();
        assert_eq!(p.values(), q.values());
    }

    #[test]
    fn unknown_name_suggests_the_closest_and_gives_the_line() {
        let e = msg(parse(&GOOD.replace("Iz1", "iz1")).unwrap_err());
        assert!(e.contains("unknown parameter `iz1`"), "{e}");
        assert!(e.contains("line 5"), "{e}");
        assert!(e.contains("did you mean `Iz1`?"), "{e}");
        let e = msg(parse(&format!("{GOOD}zzzzzz = 1\n")).unwrap_err());
        assert!(e.contains("ctc params osc"), "{e}");
    }

    #[test]
    fn missing_name_is_named() {
        let e = msg(parse(&GOOD.replace("k = 50\n", "")).unwrap_err());
        assert!(
            e.contains("parameter `k` is missing from parameter file `osc.toml`"),
            "{e}"
        );
    }

    #[test]
    fn non_numeric_and_non_finite_values_are_rejected() {
        for (text, want) in [
            ("k = \"fifty\"", "not a number"),
            ("k = true", "not a number"),
            ("k = [1, 2]", "not a number"),
            ("k = nan", "not finite"),
            ("k = inf", "not finite"),
            ("k = -inf", "not finite"),
        ] {
            let e = msg(parse(&GOOD.replace("k = 50", text)).unwrap_err());
            assert!(
                e.contains("parameter `k`") && e.contains(want),
                "{text}: {e}"
            );
            assert!(e.contains("line 3"), "{e}");
        }
        let e = msg(parse(&format!("{GOOD}[car]\nm = 1\n")).unwrap_err());
        assert!(
            e.contains("table `car`") && e.contains("flat") && e.contains("line 7"),
            "{e}"
        );
    }

    #[test]
    fn syntax_error_gives_the_line() {
        let e = msg(parse(&GOOD.replace("c = 0.5", "c = = 0.5")).unwrap_err());
        assert!(
            e.contains("line 4") && e.contains("TOML syntax error"),
            "{e}"
        );
        let e = msg(parse(&format!("{GOOD}m = 3.0\n")).unwrap_err());
        assert!(e.contains("line 7"), "duplicate key: {e}");
    }

    #[test]
    fn unreadable_file_is_named() {
        let e = msg(ParamSet::load(&Osc, "osc", Path::new("/nonexistent/p.toml")).unwrap_err());
        assert!(
            e.contains("cannot read parameter file `/nonexistent/p.toml`"),
            "{e}"
        );
    }

    #[test]
    fn overrides_apply_and_are_checked() {
        let mut p = parse(GOOD).unwrap();
        p.apply_override(" k = 1.5e2 ").unwrap();
        assert_eq!(p.get("k"), Some(150.0));
        for (spec, want) in [
            ("k", "malformed override"),
            ("=3", "malformed override"),
            ("k=", "malformed override"),
            ("K=3", "did you mean `k`?"),
            ("k=abc", "not a number"),
            ("k=NaN", "not finite"),
            ("k=inf", "not finite"),
        ] {
            let e = msg(p.apply_override(spec).unwrap_err());
            assert!(e.contains(want), "{spec}: {e}");
        }
        assert_eq!(p.get("k"), Some(150.0), "a failed override changes nothing");
    }

    #[test]
    fn model_conditions_name_the_parameter() {
        let mut p = parse(GOOD).unwrap();
        p.apply_override("v=0").unwrap();
        let e = msg(p.validate().unwrap_err());
        assert!(e.contains("parameter `v` = 0 violates `v > 0`"), "{e}");
        assert!(e.contains("--set v=VALUE"), "{e}");
    }

    #[test]
    fn from_values_rejects_short_and_non_finite_input() {
        assert!(ParamSet::from_values(&Osc, "osc", &[1.0, 2.0]).is_err());
        assert!(ParamSet::from_values(&Osc, "osc", &[1.0, 2.0, f64::NAN, 1.0, 1.0]).is_err());
        let p = ParamSet::from_values(&Osc, "osc", &[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert_eq!(p.values(), &[1.0, 2.0, 3.0, 4.0, 5.0]);
    }

    #[test]
    fn did_you_mean_needs_a_close_candidate() {
        // Guards the suggestions of the command line, now the code generator's "did you mean".
        let names = ["m1", "m2", "Iz1", "lh2", "vx"];
        let none = || "none".to_owned();
        assert_eq!(suggest("IZ1", names, none), "did you mean `Iz1`?");
        assert_eq!(suggest("lh3", names, none), "did you mean `lh2`?");
        assert_eq!(suggest("speed", names, none), "none");
    }

    #[test]
    fn a_one_letter_name_is_not_suggested_for_another_one() {
        // Guards the one "did you mean": the command line's own copy suggested `m` for `--set
        // V=1` (one edit, the whole name); the generator's, which it now uses, does not.
        assert_eq!(suggest("V", ["m", "k"], || "none".to_owned()), "none");
        assert_eq!(
            codegen::lower::did_you_mean("V", ["m", "k"].into_iter()),
            None
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..Default::default()
        })]
        /// Any finite value survives a write/read round trip exactly.
        #[test]
        fn any_finite_value_round_trips(v in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO) {
            let mut p = parse(GOOD).unwrap();
            p.set("k", v).unwrap();
            let q = parse(&p.to_toml()).unwrap();
            proptest::prop_assert_eq!(q.get("k").unwrap().to_bits(), v.to_bits());
        }
    }
}
