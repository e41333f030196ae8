//! `ctc frequency`: the Bode magnitude and phase of one input/output pair at each speed, the
//! static gains and, for a model with outputs `ay1` and `ay2`, the rearward amplification.
//! Parses → resolves ([`super::hi::resolve_frequency`]) → [`ctc::report::frequency`] → renders
//! ([`ctc::render::linear::frequency_text`], [`ctc::render::linear::write_frequency`]).

use clap::Args;
use ctc::render::linear as render;
use ctc::report;

use super::args::{ModelArgs, OutArgs, SpeedsArgs};
use super::hi::{self, Setup, resolve_model};
use super::{CliError, finish, open_out, print, print_json, written_text};

/// `ctc frequency`.
#[derive(Debug, Args)]
#[command(mut_arg("speeds", |a| a.help(
    "The speeds [m/s]: N equally spaced values from FROM to TO, e.g. `15:35:5` (`V:V:1`: one \
     speed). Default: the parameter set's speed"
)))]
pub struct FrequencyArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The input, e.g. `delta_H` (default: the model's first input).
    #[arg(long, value_name = "NAME")]
    pub input: Option<String>,
    /// The output, e.g. `ay2` (see `ctc info MODEL`; default: `ay2` if the model has it, else
    /// its first output).
    #[arg(long, value_name = "NAME")]
    pub output: Option<String>,
    #[command(flatten)]
    pub speeds: SpeedsArgs,
    /// The frequencies [Hz]: N log-spaced values from FROM to TO (0 < FROM < TO), default
    /// `0.05:5:200`.
    #[arg(long, value_name = "FROM:TO:N", allow_hyphen_values = true)]
    pub freqs: Option<String>,
    #[command(flatten)]
    pub out: OutArgs,
}

/// `ctc frequency`.
pub fn frequency(args: &FrequencyArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let req = hi::resolve_frequency(&setup, args)?;
    let out = open_out(&args.out)?;
    let report = report::frequency(setup.model, setup.name, setup.params.values(), &req)?;
    let written = match out {
        Some(mut out) => {
            render::write_frequency(&mut out, &setup.params.to_toml(), &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    print(&(render::frequency_text(&report) + &written_text(written.as_deref())))
}

/// The exit status of a failed frequency response: that of the linearisation's error, 2 for a
/// model without output Jacobians, 1 for a non-finite Jacobian.
pub(crate) fn exit_code(e: &ctc::linear::frequency::FrequencyError) -> u8 {
    use ctc::linear::frequency::FrequencyError as E;
    match e {
        E::Linear(e) => super::CliError::Linear(e.clone()).exit_code(),
        E::NoOutputJacobian { .. } => 2,
        E::NonFinite { .. } => 1,
    }
}
