//! The report of `ctc check FILE.ctc --json`: whether a model file derives, what model it
//! holds, and every diagnostic with its place in the sources.

use std::path::Path;

use serde::Serialize;

use crate::model_file::{Located, ModelFile, ModelFileError};

/// `ctc check --json`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct CheckReport {
    /// The model file as given.
    pub file: String,
    /// Whether the model derives without errors.
    pub ok: bool,
    /// The model it holds (`None` when it has errors).
    pub model: Option<CheckedModel>,
    /// Every diagnostic, in the order the engine found them (empty when `ok`).
    pub diagnostics: Vec<CheckDiagnostic>,
}

/// The size of a model that derives.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct CheckedModel {
    /// The model's name (`model NAME { … }`).
    pub name: String,
    /// The number of states, inputs, eliminated unknowns and parameters.
    pub states: usize,
    /// Inputs.
    pub inputs: usize,
    /// Eliminated unknowns.
    pub unknowns: usize,
    /// Parameters.
    pub parameters: usize,
    /// The speed parameter, if the model declares one.
    pub speed: Option<String>,
}

/// One diagnostic of a model file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct CheckDiagnostic {
    /// Always `"error"` (the engine reports no warnings).
    pub severity: &'static str,
    /// What is wrong.
    pub message: String,
    /// How to fix it, if the diagnostic says.
    pub help: Option<String>,
    /// The source file of the span (the model file or an included one); `None` with the
    /// line and column fields when the span is in no file read.
    pub file: Option<String>,
    /// 1-based line of the span's start.
    pub line: Option<usize>,
    /// 1-based column (characters) of the span's start.
    pub column: Option<usize>,
    /// 1-based line of the span's end.
    pub end_line: Option<usize>,
    /// The column just after the span's end.
    pub end_column: Option<usize>,
    /// The text of the span's first line.
    pub source_line: Option<String>,
}

impl From<Located> for CheckDiagnostic {
    fn from(d: Located) -> Self {
        let at = d.at;
        CheckDiagnostic {
            severity: "error",
            message: d.message,
            help: d.help,
            file: at.as_ref().map(|p| p.file.display().to_string()),
            line: at.as_ref().map(|p| p.line),
            column: at.as_ref().map(|p| p.column),
            end_line: at.as_ref().map(|p| p.end_line),
            end_column: at.as_ref().map(|p| p.end_column),
            source_line: at.map(|p| p.source_line),
        }
    }
}

/// Derives the model file at `path`: its report, `ok` or with its diagnostics; an error only
/// when the file cannot be read at all (missing, not a file, not UTF-8, too large).
pub fn check(path: &Path) -> Result<CheckReport, ModelFileError> {
    let file = path.display().to_string();
    match ModelFile::load(path) {
        Ok(m) => {
            let info = m.model().info();
            Ok(CheckReport {
                file,
                ok: true,
                model: Some(CheckedModel {
                    name: info.name.to_owned(),
                    states: info.n(),
                    inputs: info.nu(),
                    unknowns: m.unknowns(),
                    parameters: info.np(),
                    speed: info.speed.map(str::to_owned),
                }),
                diagnostics: vec![],
            })
        }
        Err(ModelFileError::Diagnostics(r)) => Ok(CheckReport {
            file,
            ok: false,
            model: None,
            diagnostics: r.located().into_iter().map(CheckDiagnostic::from).collect(),
        }),
        Err(e) => Err(e),
    }
}
