//! The report of `ctc generate`: which model was written in which language, where, and the
//! files.

use serde::Serialize;

/// `ctc generate --json`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct GenerateReport {
    /// The model as given: a shipped model's name or the path of a `.ctc` file.
    pub model: String,
    /// The language: `"c"` or `"rust"`.
    pub lang: String,
    /// The directory written.
    pub out: String,
    /// The files written into it, by name.
    pub files: Vec<String>,
}
