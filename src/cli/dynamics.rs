//! The nonlinear commands: `ctc simulate` (a time response of the full model) and `ctc cycles`
//! (the Hopf point and the branch of limit cycles born there). Each resolves its flags
//! ([`super::hi`]), runs [`ctc::nonlinear`], builds the report ([`ctc::report`]) and renders
//! it ([`ctc::render::dynamics`]).

use ctc::nonlinear::{self, NonlinearError};
use ctc::render::dynamics as render;
use ctc::report;

use super::args::{CyclesArgs, SimulateArgs};
use super::hi::{self, Setup, resolve_model};
use super::{CliError, finish, open_out, print, print_json, written_text};

/// `ctc simulate`.
pub fn simulate(args: &SimulateArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let req = hi::resolve_simulation(&setup, args)?;
    let out = open_out(&args.out)?;
    let sim = nonlinear::simulate(
        setup.model,
        req.params.values(),
        &req.x0,
        req.input,
        &req.settings,
    )?;
    let report = report::simulate(setup.model, &sim, &req.x0, req.input);
    let written = match out {
        Some(mut out) => {
            let toml = req.params.to_toml();
            render::write_simulation(&mut out, setup.model, &toml, &sim, &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let text = render::simulate_text(setup.model, setup.name, &sim, &req.x0, &report);
    print(&(text + &written_text(written.as_deref())))
}

/// `ctc cycles`.
pub fn cycles(args: &CyclesArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let settings = hi::resolve_cycles(&setup, args)?;
    let out = open_out(&args.out)?;
    let cyc = nonlinear::cycles(setup.model, setup.params.values(), &settings)?;
    let report = report::cycles(
        setup.model,
        setup.name,
        setup.params.values(),
        &settings,
        cyc,
    );
    let written = match out {
        Some(mut out) => {
            render::write_cycles(&mut out, &setup.params.to_toml(), &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    print(&(render::cycles_text(&report) + &written_text(written.as_deref())))
}

/// 2 for errors in what the user asked for, 1 for numerical failures.
pub fn exit_code(e: &NonlinearError) -> u8 {
    match e {
        NonlinearError::Core(e) => super::core_exit_code(e),
        NonlinearError::UnknownState { .. }
        | NonlinearError::DroppedState { .. }
        | NonlinearError::BadInitialState(_)
        | NonlinearError::NoInputs { .. } => 2,
        _ => 1,
    }
}
