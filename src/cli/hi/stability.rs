//! The resolvers of the linear-stability commands (`analyze`, `critical`, `sensitivity`,
//! `robust`, `sweep`, `map`): speeds, ranges, samples, sweep values and map axes.

use super::*;

/// The most grid cells `ctc map` evaluates, over the base map and its variants together (an
/// eigenvalue problem each; 10,000 ESTM cells take about 3 s in a debug build).
pub const MAX_MAP_CELLS: usize = 1_000_000;

/// The most values `ctc sweep --values` may have: each is a whole critical-speed search (some
/// hundred eigenvalue problems), so this is about the work of the largest map.
pub const MAX_SWEEP_VALUES: usize = 10_000;

/// The speeds of `ctc analyze`: `--speeds FROM:TO:N` (or `V:V:1`), `--speed V`, or the default
/// range around the critical speed ([`report::default_speed_grid`]); each admissible.
pub fn resolve_speeds(
    setup: &Setup,
    speeds: Option<&str>,
    speed: Option<f64>,
) -> Result<Grid, CliError> {
    let (grid, spec) = match (speeds, speed) {
        (Some(s), _) => (parse_grid_or_single("--speeds", s)?, s.to_owned()),
        (None, Some(v)) => {
            let spec = num(v);
            if !v.is_finite() {
                return Err(CliError::Usage(format!(
                    "--speed {spec}: give a finite speed in m/s"
                )));
            }
            (Grid { lo: v, hi: v, n: 1 }, spec)
        }
        (None, None) => {
            let g = report::default_speed_grid(setup.model, setup.params.values())?;
            let spec = format!("{}:{}:{}", g.lo, g.hi, g.n);
            (g, spec)
        }
    };
    setup.check_values(setup.speed, &grid.values(), "--speeds", &spec)?;
    Ok(grid)
}

/// The speed range of `--range FROM:TO` ([`report::DEFAULT_RANGE`] without it), admissible at
/// both ends.
pub fn resolve_range(setup: &Setup, spec: Option<&str>) -> Result<(f64, f64), CliError> {
    let (lo, hi) = match spec {
        Some(s) => parse_range("--range", s)?,
        None => report::DEFAULT_RANGE,
    };
    let spec = spec.map_or_else(|| format!("{lo}:{hi}"), str::to_owned);
    setup.check_values(setup.speed, &[lo, hi], "--range", &spec)?;
    Ok((lo, hi))
}

/// The speed of `ctc sensitivity --speed V`: finite, positive and admissible.
pub fn resolve_sensitivity_speed(setup: &Setup, v: f64) -> Result<f64, CliError> {
    let spec = num(v);
    if !(v.is_finite() && v > 0.0) {
        return Err(CliError::Usage(format!(
            "--speed {spec}: give a finite, positive speed in m/s"
        )));
    }
    setup.check_values(setup.speed, &[v], "--speed", &spec)?;
    Ok(v)
}

/// The most samples `ctc robust --samples` takes.
pub const MAX_ROBUST_SAMPLES: usize = 1_000_000;

/// The flags of `ctc robust`: each `--vary NAME=DIST` (a parameter, not the speed, at most once;
/// `pct:P` resolved around the parameter's value), `--samples` (1 to [`MAX_ROBUST_SAMPLES`], default
/// 1000) and `--limit-kmh` (finite, positive).
pub fn resolve_robust(
    setup: &Setup,
    vary: &[String],
    samples: Option<usize>,
    limit_kmh: Option<f64>,
) -> Result<(Vec<linear::Variation>, usize, Option<f64>), CliError> {
    let mut out: Vec<linear::Variation> = Vec::new();
    for spec in vary {
        let bad = |why: &str| CliError::Usage(format!("--vary {spec}: {why}"));
        let (name, dist) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected NAME=DIST, e.g. m2=pct:10"))?;
        let param = setup.param_name(name.trim(), "--vary")?;
        if param == setup.speed {
            return Err(bad(
                "that is the speed parameter, which the critical-speed search varies itself",
            ));
        }
        if out.iter().any(|v| v.param == param) {
            return Err(bad(
                "this parameter is already varied; give each parameter once",
            ));
        }
        let parts: Vec<&str> = dist.trim().split(':').collect();
        let number = |s: &str| -> Result<f64, CliError> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&format!("`{s}` is not a finite number")))
        };
        let value = setup.params.values()[setup
            .model
            .info()
            .param_index(param)
            .expect("a checked name")];
        let dist = match parts.as_slice() {
            ["uniform", lo, hi] => linear::Dist::Uniform {
                lo: number(lo)?,
                hi: number(hi)?,
            },
            ["normal", mean, sd] => linear::Dist::Normal {
                mean: number(mean)?,
                sd: number(sd)?,
            },
            ["pct", pct] => {
                let pct = number(pct)?;
                if !(pct > 0.0 && pct < 100.0) {
                    return Err(bad("P of pct:P must be in (0, 100)"));
                }
                if value == 0.0 {
                    return Err(bad(
                        "the parameter is 0, so ±P % of it is no range; give uniform:LO:HI",
                    ));
                }
                let d = value.abs() * pct / 100.0;
                linear::Dist::Uniform {
                    lo: value - d,
                    hi: value + d,
                }
            }
            _ => {
                return Err(bad(
                    "DIST must be uniform:LO:HI, normal:MEAN:SD or pct:P, e.g. m2=pct:10",
                ));
            }
        };
        dist.check().map_err(|e| bad(&e))?;
        out.push(linear::Variation {
            param: param.to_owned(),
            dist,
        });
    }
    let samples = samples.unwrap_or(1000);
    if !(1..=MAX_ROBUST_SAMPLES).contains(&samples) {
        return Err(CliError::Usage(format!(
            "--samples {samples}: give 1 to {MAX_ROBUST_SAMPLES} samples"
        )));
    }
    if let Some(l) = limit_kmh
        && !(l.is_finite() && l > 0.0)
    {
        return Err(CliError::Usage(format!(
            "--limit-kmh {}: give a finite, positive speed in km/h",
            num(l)
        )));
    }
    Ok((out, samples, limit_kmh))
}

/// The swept parameter (`--param`, not the speed) and its values (`--values FROM:TO:N`, at
/// most [`MAX_SWEEP_VALUES`], each admissible).
pub fn resolve_sweep(
    setup: &Setup,
    param: &str,
    spec: &str,
) -> Result<(&'static str, Vec<f64>), CliError> {
    let param = setup.param_name(param, "--param")?;
    if param == setup.speed {
        return Err(CliError::Usage(format!(
            "--param {param}: that is the speed parameter; a sweep gives the critical speed against another parameter (for quantities against speed use `ctc analyze --speeds`)"
        )));
    }
    let grid = parse_grid("--values", spec)?;
    if grid.n > MAX_SWEEP_VALUES {
        return Err(CliError::Usage(format!(
            "--values `{spec}`: {} values, more than the {MAX_SWEEP_VALUES} a sweep may have (each is a critical-speed search); use a smaller N",
            grid.n
        )));
    }
    let values = grid.values();
    setup.check_values(param, &values, "--values", spec)?;
    Ok((param, values))
}

/// A map's variants: `(label, overrides, parameter values)` for each `--variant`.
pub type Variants = Vec<(String, Vec<String>, Vec<f64>)>;

/// The axes of `ctc map` (`--x`, `--y`: two different parameters, at most [`MAX_MAP_CELLS`]
/// cells over all maps) and its variants, every cell admissible for every variant.
pub fn resolve_map(
    setup: &Setup,
    x_spec: &str,
    y_spec: &str,
    variant_specs: &[String],
) -> Result<(linear::Axis, linear::Axis, Variants), CliError> {
    let axis = |flag: &str, spec: &str| -> Result<linear::Axis, CliError> {
        let (name, grid) = parse_axis(flag, spec)?;
        let name = setup.param_name(&name, flag)?;
        let values = grid.values();
        setup.check_values(name, &values, flag, spec)?;
        Ok(linear::Axis::new(name, values))
    };
    let (x, y) = (axis("--x", x_spec)?, axis("--y", y_spec)?);
    let maps = 1 + variant_specs.len();
    let cells = x.values.len().saturating_mul(y.values.len());
    let total = cells.saturating_mul(maps);
    if total > MAX_MAP_CELLS {
        let count = if maps > 1 {
            format!("{cells} cells × {maps} maps (the base and each --variant) = {total} cells")
        } else {
            format!("{cells} cells")
        };
        return Err(CliError::Usage(format!(
            "--x {x_spec} × --y {y_spec}: {count}, more than the {MAX_MAP_CELLS} a map may have; use fewer values in --x or --y"
        )));
    }
    if x.param == y.param {
        return Err(CliError::Usage(format!(
            "--x and --y both vary `{}`; choose two different parameters",
            x.param
        )));
    }
    let mut variants = Vec::new();
    for spec in variant_specs {
        let overrides = parse_variant(spec)?;
        let mut p = setup.params.clone();
        for o in &overrides {
            p.apply_override(o)
                .map_err(|e| CliError::Usage(format!("--variant {spec}: {e}")))?;
        }
        p.validate()
            .map_err(|e| CliError::Usage(format!("--variant {spec}: {e}")))?;
        let probe = Setup {
            params: p,
            ..setup.clone()
        };
        probe.check_values(&x.param, &x.values, "--x", x_spec)?;
        probe.check_values(&y.param, &y.values, "--y", y_spec)?;
        variants.push((spec.clone(), overrides, probe.params.values().to_vec()));
    }
    Ok((x, y, variants))
}
