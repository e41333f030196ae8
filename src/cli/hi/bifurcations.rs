//! The resolver of `ctc hopf-curve`: the parameter and its values, the speed range of the Hopf
//! search, and the limits of the cycle continuation behind the safe speed.

use super::*;
use ctc::nonlinear::HopfCurveSettings;

/// The most values `ctc hopf-curve --values` may ask for (each is a Hopf search and, with the
/// safe speed, a branch of cycles).
pub const MAX_CURVE_VALUES: usize = 200;

/// What `ctc hopf-curve` computes.
pub struct HopfCurveRequest {
    /// Its index in the parameters.
    pub index: usize,
    /// Its values, in the order given.
    pub values: Vec<f64>,
    /// The Hopf search and the continuation (`cycles: None` with `--no-safe-speed`).
    pub settings: HopfCurveSettings,
}

/// Every flag check of `ctc hopf-curve`: `--param` (a parameter, not the speed), `--values`
/// (`FROM:TO:N`, at most [`MAX_CURVE_VALUES`], each admissible), `--range`, `--max-points`,
/// `--max-amplitude`.
pub fn resolve_hopf_curve(
    setup: &Setup,
    args: &crate::cli::bifurcations::HopfCurveArgs,
) -> Result<HopfCurveRequest, CliError> {
    let param = setup.param_name(&args.param, "--param")?;
    if param == setup.speed {
        return Err(CliError::Usage(format!(
            "--param {param}: that is the speed parameter; the Hopf curve is the critical speed against another parameter"
        )));
    }
    let grid = parse_grid("--values", &args.values)?;
    if grid.n > MAX_CURVE_VALUES {
        return Err(CliError::Usage(format!(
            "--values `{}`: {} values, more than the {MAX_CURVE_VALUES} a Hopf curve may have (each is a Hopf search and a branch of cycles); use a smaller N",
            args.values, grid.n
        )));
    }
    let values = grid.values();
    setup.check_values(param, &values, "--values", &args.values)?;
    let cycles = continuation_settings(
        setup,
        args.search.range.as_deref(),
        args.max_points,
        args.max_amplitude,
    )?;
    let index = setup
        .model
        .info()
        .param_index(param)
        .ok_or_else(|| CliError::Usage(format!("--param {param}: not a parameter")))?;
    Ok(HopfCurveRequest {
        index,
        values,
        settings: HopfCurveSettings {
            hopf: cycles.hopf.clone(),
            cycles: (!args.no_safe_speed).then_some(cycles),
        },
    })
}
