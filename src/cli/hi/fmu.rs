//! The resolver of `ctc fmu`: the FMI version, the FMU kind and the output file.

use super::CliError;

/// The checked flags of `ctc fmu`.
#[derive(Clone, Copy, Debug)]
pub struct FmuConfig {
    /// `--fmi`.
    pub fmi: ctc_fmu::FmiVersion,
    /// `--kind`.
    pub kind: ctc_fmu::Kind,
}

/// Checks `ctc fmu`'s flags before any work: `--fmi 2|3`, `--kind me|cs|both`, and `--out` a
/// file name ending in `.fmu` that is not a directory, in a directory that exists.
pub fn resolve_fmu(args: &crate::cli::fmu::FmuArgs) -> Result<FmuConfig, CliError> {
    let fmi = match args.fmi.as_deref().map(str::trim) {
        None | Some("2") | Some("2.0") => ctc_fmu::FmiVersion::Fmi2,
        Some("3") | Some("3.0") => ctc_fmu::FmiVersion::Fmi3,
        Some(other) => {
            return Err(CliError::Usage(format!(
                "--fmi: `{other}` is not an FMI version; use 2 (FMI 2.0) or 3 (FMI 3.0)"
            )));
        }
    };
    let kind = match args.kind.as_deref().map(str::trim) {
        None | Some("both") => ctc_fmu::Kind::Both,
        Some("me") => ctc_fmu::Kind::ModelExchange,
        Some("cs") => ctc_fmu::Kind::CoSimulation,
        Some(other) => {
            return Err(CliError::Usage(format!(
                "--kind: `{other}` is not an FMU kind; use me (Model Exchange), cs \
                 (Co-Simulation) or both"
            )));
        }
    };
    let out = &args.out;
    let shown = out.display();
    if out.extension().and_then(|e| e.to_str()) != Some("fmu")
        || out.file_stem().is_none_or(|s| s.is_empty())
    {
        return Err(CliError::Usage(format!(
            "--out: `{shown}` does not end in `.fmu`; name the FMU file, e.g. --out estm.fmu"
        )));
    }
    if out.is_dir() {
        return Err(CliError::Usage(format!(
            "--out: `{shown}` is a directory; name the FMU file inside it, e.g. {}",
            out.join("model.fmu").display()
        )));
    }
    let dir = match out.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => std::path::Path::new("."),
    };
    if !dir.is_dir() {
        return Err(CliError::Usage(format!(
            "--out: the directory `{}` does not exist; create it first",
            dir.display()
        )));
    }
    Ok(FmuConfig { fmi, kind })
}
