//! The resolver of `ctc frequency`: the input and output by name (with "did you mean"), the
//! speeds (admissible), and the log-spaced frequencies (`0 < FROM < TO`, finite).

use super::*;
use crate::cli::frequency::FrequencyArgs;
use ctc::linear::frequency::log_frequencies;

/// `--input`, `--output`, `--speeds`/`--speed` and `--freqs` of `ctc frequency`, checked.
pub fn resolve_frequency(
    setup: &Setup,
    args: &FrequencyArgs,
) -> Result<report::FrequencyRequest, CliError> {
    let info = setup.model.info();
    if info.inputs.is_empty() {
        return Err(CliError::Usage(format!(
            "model `{}` has no inputs, so it has no frequency response; use a model with a \
             steering input (e.g. estm)",
            setup.name
        )));
    }
    if info.outputs.is_empty() {
        return Err(CliError::Usage(format!(
            "model `{}` has no outputs; declare one in its source (`output NAME = EXPR;`, \
             docs/dsl.md)",
            setup.name
        )));
    }
    let input = match &args.input {
        Some(name) => named(name, info.inputs, "--input", "input", setup.name)?,
        None => 0,
    };
    let output = match &args.output {
        Some(name) => named(name, info.outputs, "--output", "output", setup.name)?,
        None => info.outputs.iter().position(|o| *o == "ay2").unwrap_or(0),
    };
    let speeds = match (&args.speeds.speeds, args.speeds.speed) {
        (None, None) => {
            let i = info
                .speed_index()
                .expect("Setup::resolve checked the speed");
            vec![setup.params.values()[i]]
        }
        (s, v) => stability::resolve_speeds(setup, s.as_deref(), v)?.values(),
    };
    let freqs_hz = match &args.freqs {
        Some(spec) => {
            let g = parse_grid_or_single("--freqs", spec)?;
            if g.lo.is_nan() || g.lo <= 0.0 {
                return Err(CliError::Usage(format!(
                    "--freqs {spec}: frequencies must be positive (they are log-spaced); e.g. \
                     0.05:5:200"
                )));
            }
            if g.n == 1 {
                vec![g.lo]
            } else {
                log_frequencies(g.lo, g.hi, g.n)?
            }
        }
        None => {
            let (lo, hi, n) = report::DEFAULT_FREQS;
            log_frequencies(lo, hi, n)?
        }
    };
    Ok(report::FrequencyRequest {
        input,
        output,
        speeds,
        freqs_hz,
    })
}

/// The index of `name` among `names` (the model's inputs or outputs), or a usage error with a
/// suggestion.
fn named(
    name: &str,
    names: &[&str],
    flag: &str,
    what: &str,
    model: &str,
) -> Result<usize, CliError> {
    names.iter().position(|n| *n == name).ok_or_else(|| {
        let hint = suggest(name, names.iter().copied(), || {
            format!("its {what}s are {}", names.join(", "))
        });
        CliError::Usage(format!(
            "{flag}: model `{model}` has no {what} `{name}`; {hint}"
        ))
    })
}
