//! `ctc hopf-curve`: the Hopf point continued in (parameter, speed) with `l₁`, Bautin points,
//! folds and the safe speed (the fold of cycles) of every value. Flags resolved by
//! [`super::hi::resolve_hopf_curve`], the report built by [`ctc::report::hopf_curve`], rendered
//! by [`ctc::render::bifurcations`].

use clap::Args;
use ctc::render::bifurcations as render;
use ctc::report;

use super::args::{ModelArgs, OutArgs, RangeArgs};
use super::hi::{Setup, resolve_hopf_curve, resolve_model};
use super::{CliError, finish, open_out, print, print_json, written_text};

/// `ctc hopf-curve`.
#[derive(Debug, Args)]
#[command(mut_arg("range", |a| a.help(
    "The speed range searched for the Hopf point [m/s] (default `1:100`)"
).value_name("V1:V2")))]
pub struct HopfCurveArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The parameter along which the Hopf point is continued, e.g. `d2r_G`.
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// Its values: N equally spaced from FROM to TO, e.g. `0.3:2.0:18` (at most 200).
    #[arg(long, value_name = "FROM:TO:N", allow_hyphen_values = true)]
    pub values: String,
    #[command(flatten)]
    pub search: RangeArgs,
    /// Orbits per branch of cycles behind the safe speed (default 120, at most 1000).
    #[arg(long, value_name = "N")]
    pub max_points: Option<usize>,
    /// Stop a branch when the articulation amplitude exceeds this [rad] (default 0.5).
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub max_amplitude: Option<f64>,
    /// Only the Hopf curve and its Bautin points: no branches of cycles, no safe speed.
    #[arg(long = "no-safe-speed")]
    pub no_safe_speed: bool,
    #[command(flatten)]
    pub out: OutArgs,
}

/// `ctc hopf-curve`.
pub fn hopf_curve(args: &HopfCurveArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let req = resolve_hopf_curve(&setup, args)?;
    let out = open_out(&args.out)?;
    let report = report::hopf_curve(
        setup.model,
        setup.name,
        setup.params.values(),
        req.index,
        &req.values,
        &req.settings,
    )?;
    let written = match out {
        Some(mut out) => {
            render::write_hopf_curve(&mut out, &setup.params.to_toml(), &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    print(&(render::hopf_curve_text(&report) + &written_text(written.as_deref())))
}
