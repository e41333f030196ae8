//! `ctc check FILE.ctc`: every diagnostic of a model file, rendered with its source line and a
//! caret under the span (codespan-reporting), or a one-line summary of the model; with
//! `--json`, the same as a [`ctc::report::CheckReport`].

use std::io::IsTerminal as _;
use std::path::PathBuf;

use clap::Args;
use ctc::model_file::ModelFile;
use ctc::registry::RegistryError;

use super::{CliError, print, print_json};

/// `ctc check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The model file to check, e.g. `my_trailer.ctc` (includes are read relative to it).
    #[arg(value_name = "FILE.ctc")]
    pub file: PathBuf,
    /// Print the result as JSON on stdout (docs/json.md): the model, or every diagnostic with
    /// its file, line and column (exit 2 when there are errors).
    #[arg(long)]
    pub json: bool,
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
    if args.json {
        let report = ctc::report::check(&args.file).map_err(RegistryError::from)?;
        print_json(&report)?;
        return if report.ok {
            Ok(())
        } else {
            let n = report.diagnostics.len();
            Err(CliError::Usage(format!(
                "`{}` cannot be used: {n} error{} (listed in the JSON on stdout)",
                args.file.display(),
                if n == 1 { "" } else { "s" }
            )))
        };
    }
    let file = ModelFile::load(&args.file).map_err(RegistryError::from)?;
    print(&format!("{}\n", file.summary()))
}
