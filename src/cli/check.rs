//! `ctc check FILE.ctc`: every diagnostic of a model file, rendered with its source line and a
//! caret under the span (codespan-reporting), or a one-line summary of the model.

use std::io::IsTerminal as _;
use std::path::PathBuf;

use clap::Args;
use ctc::model_file::ModelFile;
use ctc::registry::RegistryError;

use super::{CliError, print};

/// `ctc check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The model file to check, e.g. `my_trailer.ctc` (includes are read relative to it).
    #[arg(value_name = "FILE.ctc")]
    pub file: PathBuf,
}

/// Whether diagnostics on stderr are coloured: only on a terminal, and never when `NO_COLOR`
/// is set to anything non-empty (<https://no-color.org>) or `TERM` is `dumb`.
pub fn stderr_color() -> bool {
    let set = |v: &str| std::env::var_os(v).is_some_and(|s| !s.is_empty());
    std::io::stderr().is_terminal()
        && !set("NO_COLOR")
        && std::env::var_os("TERM").is_none_or(|t| t != "dumb")
}

/// `ctc check FILE.ctc`: exit 2 with the rendered diagnostics if the model has errors, else
/// the summary on stdout (states, inputs, unknowns, parameters, speed parameter).
pub fn check(args: &CheckArgs) -> Result<(), CliError> {
    let file = ModelFile::load(&args.file).map_err(RegistryError::from)?;
    print(&format!("{}\n", file.summary()))
}
