//! Test-only helpers shared by the workspace's tests (a dev-dependency, never a dependency of
//! a shipped crate): reading a model parameter file (`models/NAME.toml`, flat `name = number`
//! entries) into name/value pairs, with the workspace's one reader (`ctc-param-file`).
//!
//! Every function panics with the file's path on an unreadable or malformed file, since a test
//! cannot go on without its parameters.

use std::path::{Path, PathBuf};

/// The workspace root (the directory holding `models/`).
pub fn workspace_root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

/// The directory of the shipped models and their parameter files, `models/` of the workspace.
pub fn models_dir() -> PathBuf {
    workspace_root().join("models")
}

/// The entries of the parameter file at `path` as `(name, value)` pairs, sorted by name, as
/// [`ctc_param_file::load`] reads them (an integer value is taken as the same `f64`).
///
/// # Panics
///
/// With the loader's one-line message if the file cannot be read or parsed, or an entry is not
/// a finite number.
pub fn param_pairs(path: impl AsRef<Path>) -> Vec<(String, f64)> {
    ctc_param_file::load(path.as_ref()).unwrap_or_else(|e| panic!("{e}"))
}

/// The entries of the parameter text `text` (named `origin` in messages, e.g. the embedded
/// defaults of a model) as `(name, value)` pairs, sorted by name ([`ctc_param_file::pairs`]).
///
/// # Panics
///
/// With the loader's one-line message if the text is not a flat file of finite numbers.
pub fn text_pairs(text: &str, origin: &str) -> Vec<(String, f64)> {
    ctc_param_file::pairs(text, origin).unwrap_or_else(|e| panic!("{e}"))
}

/// The pairs of the shipped parameter file `models/{name}.toml` ([`param_pairs`]), e.g.
/// `model_params("estm")`.
pub fn model_params(name: &str) -> Vec<(String, f64)> {
    param_pairs(models_dir().join(format!("{name}.toml")))
}

/// The values of `pairs` in the order of `names` (e.g. a model's parameter names).
///
/// # Panics
///
/// If a name has no pair.
pub fn in_order<'a>(pairs: &[(String, f64)], names: impl IntoIterator<Item = &'a str>) -> Vec<f64> {
    names
        .into_iter()
        .map(|name| {
            pairs
                .iter()
                .find(|(k, _)| k == name)
                .map(|&(_, v)| v)
                .unwrap_or_else(|| panic!("no parameter `{name}` in the file"))
        })
        .collect()
}

/// `pairs` borrowed as `(&str, f64)`, the form a generated `Params::from_pairs` takes.
pub fn as_str_pairs(pairs: &[(String, f64)]) -> Vec<(&str, f64)> {
    pairs.iter().map(|(k, v)| (k.as_str(), *v)).collect()
}

/// A seeded xorshift64 generator of uniform numbers in `[lo, hi)` (53 random bits), for tests
/// that need reproducible states without a proptest runner.
pub struct Rng(pub u64);

impl Rng {
    /// The next number, uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}
