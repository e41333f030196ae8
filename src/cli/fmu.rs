//! `ctc fmu FILE.ctc|MODEL --out NAME.fmu [--fmi 2|3] [--kind me|cs|both]`: a Functional
//! Mock-up Unit of the model (crate `ctc-fmu`, docs/fmu.md), from the same derived system as
//! `ctc generate --lang c`, with the parameter set of `--params`/`--set` as its parameters'
//! start values. The archive is written atomically (a temporary file renamed into place).

use std::path::PathBuf;

use clap::Args;
use serde::Serialize;

use super::args::ModelArgs;
use super::hi::{self, FmuConfig};
use super::{CliError, print, print_json};

/// `ctc fmu`.
#[derive(Debug, Args)]
pub struct FmuArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The FMU written (a file name ending in `.fmu`; written atomically).
    #[arg(long, value_name = "NAME.fmu")]
    pub out: PathBuf,
    /// The FMI version: 2 (FMI 2.0, the default) or 3 (FMI 3.0).
    #[arg(long, value_name = "2|3")]
    pub fmi: Option<String>,
    /// The interfaces: `me` (Model Exchange), `cs` (Co-Simulation) or `both` (the default).
    #[arg(long, value_name = "me|cs|both")]
    pub kind: Option<String>,
    /// Print what was written as JSON on stdout (docs/json.md).
    #[arg(long)]
    pub json: bool,
}

/// The `--json` answer of `ctc fmu` (docs/json.md).
#[derive(Debug, Serialize)]
pub struct FmuReport {
    /// The model as named on the command line.
    pub model: String,
    /// The FMI version, `2` or `3`.
    pub fmi: u8,
    /// `me`, `cs` or `both`.
    pub kind: &'static str,
    /// The FMU written.
    pub path: String,
    /// The states (each also an output), in order.
    pub states: Vec<String>,
    /// The parameters (tunable), in order.
    pub parameters: Vec<String>,
    /// The outputs: the states, then the eliminated unknowns, then the named outputs.
    pub outputs: Vec<String>,
}

/// Builds the FMU and writes it.
pub fn fmu(args: &FmuArgs) -> Result<(), CliError> {
    let config: FmuConfig = hi::resolve_fmu(args)?;
    let resolved = hi::resolve_model(&args.model)?;
    let params = resolved.params(args.model.params.as_deref(), &args.model.set)?;
    // A model file is derived already; a shipped model from its compiled-in source, as
    // `ctc generate` and `ctc equations` do.
    let shipped;
    let file = match resolved.file() {
        Some(f) => f,
        None => {
            shipped = super::generate::shipped_source(resolved.entry().name, "build the FMU")?;
            &shipped
        }
    };
    let defaults = super::generate::named_params(file.model(), params.values());
    let command = format!(
        "ctc fmu {} --fmi {} --kind {}",
        args.model.model,
        config.fmi.major(),
        config.kind.name()
    );
    let opts = ctc_fmu::FmuOptions {
        fmi: config.fmi,
        kind: config.kind,
        source_name: args.model.model.clone(),
        command,
        cc: None,
        binary: true,
    };
    let built = ctc_fmu::build(file.system(), &defaults, &opts)
        .map_err(|e| CliError::Usage(format!("cannot build the FMU: {e}")))?;
    ctc_fmu::write_atomically(&args.out, &built.archive)
        .map_err(|e| CliError::Usage(format!("--out: cannot write {}: {e}", args.out.display())))?;
    if args.json {
        print_json(&FmuReport {
            model: args.model.model.clone(),
            fmi: config.fmi.major(),
            kind: config.kind.name(),
            path: args.out.display().to_string(),
            states: built.states,
            parameters: built.parameters,
            outputs: built.outputs,
        })
    } else {
        print(&format!(
            "Wrote {} (FMI {}.0, {}; {} states, {} parameters, {} outputs)\n",
            args.out.display(),
            config.fmi.major(),
            match config.kind {
                ctc_fmu::Kind::ModelExchange => "Model Exchange",
                ctc_fmu::Kind::CoSimulation => "Co-Simulation",
                ctc_fmu::Kind::Both => "Model Exchange and Co-Simulation",
            },
            built.states.len(),
            built.parameters.len(),
            built.outputs.len()
        ))
    }
}
