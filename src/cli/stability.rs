//! The linear-stability commands: `ctc analyze`, `ctc critical`, `ctc sensitivity`, `ctc robust`,
//! `ctc sweep`, `ctc map`. Each resolves its flags ([`super::hi`]), builds the report ([`ctc::report`]) and renders it
//! ([`ctc::render::linear`]): a summary or JSON on stdout and, with `--out`, the files.

use ctc::linear::Progress;
use ctc::render::linear as render;
use ctc::report;

use super::args::{AnalyzeArgs, CriticalArgs, MapArgs, RobustArgs, SensitivityArgs, SweepArgs};
use super::hi::{self, Setup, resolve_model};
use super::{CliError, finish, open_out, print, print_json, written_text};

/// `ctc analyze`.
pub fn analyze(args: &AnalyzeArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let grid = hi::resolve_speeds(&setup, args.speeds.speeds.as_deref(), args.speeds.speed)?;
    let out = open_out(&args.out)?;
    let report = report::analyze(setup.model, setup.name, setup.params.values(), &grid)?;
    let written = match out {
        Some(mut out) => {
            render::write_analysis(&mut out, setup.model, &setup.params.to_toml(), &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let text = render::analyze_text(&report, &grid);
    print(&(text + &written_text(written.as_deref())))
}

/// `ctc critical`.
pub fn critical(args: &CriticalArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let range = hi::resolve_range(&setup, args.search.range.as_deref())?;
    let report = report::critical(setup.model, setup.name, setup.params.values(), range)?;
    if args.json {
        return print_json(&report);
    }
    print(&render::critical_summary(&report))
}

/// `ctc sensitivity`: the critical speed's sensitivities, or with `--speed` the eigenvalues'.
pub fn sensitivity(args: &SensitivityArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let params_toml = setup.params.to_toml();
    if let Some(v) = args.speed {
        let speed = hi::resolve_sensitivity_speed(&setup, v)?;
        let out = open_out(&args.out)?;
        let report =
            report::mode_sensitivity(setup.model, setup.name, setup.params.values(), speed)?;
        let written = match out {
            Some(mut out) => {
                render::write_mode_sensitivity(&mut out, &params_toml, &report)?;
                Some(finish(out)?)
            }
            None => None,
        };
        if args.out.json {
            return print_json(&report);
        }
        let text = render::mode_sensitivity_text(&report);
        return print(&(text + &written_text(written.as_deref())));
    }
    let range = hi::resolve_range(&setup, args.search.range.as_deref())?;
    let out = open_out(&args.out)?;
    let report = report::sensitivity(setup.model, setup.name, setup.params.values(), range)?;
    let written = match out {
        Some(mut out) => {
            render::write_sensitivity(&mut out, &params_toml, &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let text = render::sensitivity_text(setup.model, &report);
    print(&(text + &written_text(written.as_deref())))
}

/// `ctc robust`: the critical speed's distribution over Monte Carlo samples.
pub fn robust(args: &RobustArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let (variations, samples, limit) =
        hi::resolve_robust(&setup, &args.vary, args.samples, args.limit_kmh)?;
    let range = hi::resolve_range(&setup, args.search.range.as_deref())?;
    let out = open_out(&args.out)?;
    let report = report::robust(
        setup.model,
        setup.name,
        setup.params.values(),
        &variations,
        (samples, args.seed.unwrap_or(0)),
        range,
        limit,
        Progress::Bar,
    )?;
    let written = match out {
        Some(mut out) => {
            render::write_robust(
                &mut out,
                &setup.params.to_toml(),
                &variations,
                limit,
                &report,
            )?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let text = render::robust_text(&report, limit);
    print(&(text + &written_text(written.as_deref())))
}

/// `ctc sweep`.
pub fn sweep(args: &SweepArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let (param, values) = hi::resolve_sweep(&setup, &args.param, &args.values)?;
    let range = hi::resolve_range(&setup, args.search.range.as_deref())?;
    let out = open_out(&args.out)?;
    let report = report::sweep(
        setup.model,
        setup.name,
        setup.params.values(),
        param,
        &values,
        range,
        Progress::Bar,
    )?;
    let written = match out {
        Some(mut out) => {
            render::write_sweep(&mut out, setup.model, &setup.params.to_toml(), &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let text = render::sweep_text(setup.model, &report);
    print(&(text + &written_text(written.as_deref())))
}

/// `ctc map`.
pub fn map(args: &MapArgs) -> Result<(), CliError> {
    let model = resolve_model(&args.model)?;
    let setup = Setup::resolve(&model, &args.model)?;
    let (x, y, variants) = hi::resolve_map(&setup, &args.x, &args.y, &args.variant)?;
    let out = open_out(&args.out)?;
    let report = report::map(
        setup.model,
        setup.name,
        setup.params.values(),
        (&x, &y),
        variants,
        Progress::Bar,
    )?;
    let written = match out {
        Some(mut out) => {
            render::write_map(&mut out, setup.model, &setup.params.to_toml(), &report)?;
            Some(finish(out)?)
        }
        None => None,
    };
    if args.out.json {
        return print_json(&report);
    }
    let text = render::map_text(setup.model, &report);
    print(&(text + &written_text(written.as_deref())))
}
