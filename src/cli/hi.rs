//! Resolution of the raw arguments ([`super::args`]) into checked values: the model and its
//! parameter set ([`Setup`]), and the ranges and grids given as `FROM:TO[:N]` strings.
//! Every failure is a [`CliError::Usage`] (or a typed library error) that names the flag.

use ctc::linear;
use ctc::nonlinear::{self, ContinuationSettings, Input, SimSettings};
use ctc::params::{ParamSet, parse_assignment, suggest};
use ctc::registry::{Registry, Resolved};
use ctc::render::text::num;
use ctc::report::{self, Grid};
use ctc_runtime::Model;

use super::CliError;
use super::args::{CyclesArgs, ModelArgs, SimulateArgs};

/// The most points a grid may have (per axis), so a typo cannot ask for hours of work.
pub const MAX_POINTS: usize = 100_000;

/// A model with a complete, validated parameter set, borrowing the model from the
/// [`Resolved`] that owns it ([`resolve_model`]).
#[derive(Clone)]
pub struct Setup<'m> {
    /// The model's snake name, or the model file as given.
    pub name: &'m str,
    /// The model.
    pub model: &'m dyn Model,
    /// The parameters (validated by the model's `require` conditions).
    pub params: ParamSet<'m>,
    /// The name of the speed parameter.
    pub speed: &'static str,
}

/// The model the arguments name: a shipped model, or a `.ctc` file derived now.
pub fn resolve_model(args: &ModelArgs) -> Result<Resolved<'static>, CliError> {
    Ok(Registry::shipped().resolve(&args.model)?)
}

impl<'m> Setup<'m> {
    /// Loads the parameter file or the defaults for `model` (from [`resolve_model`]), applies
    /// the overrides and validates. The model must have a speed parameter.
    pub fn resolve(model: &'m Resolved<'_>, args: &ModelArgs) -> Result<Self, CliError> {
        let entry = model.entry();
        let params = model.params(args.params.as_deref(), &args.set)?;
        let speed = entry.model.info().speed.ok_or_else(|| {
            CliError::Usage(format!(
                "model `{}` has no speed parameter, so it has no speed-dependent stability to analyse",
                entry.name
            ))
        })?;
        Ok(Self {
            name: entry.name,
            model: entry.model,
            params,
            speed,
        })
    }

    /// Checks that `param` names a parameter of the model (with a suggestion if not).
    pub fn param_name(&self, param: &str, flag: &str) -> Result<&'static str, CliError> {
        let info = self.model.info();
        match info.param_index(param) {
            Some(i) => Ok(info.params[i].name),
            None => {
                let hint = suggest(param, info.params.iter().map(|p| p.name), || {
                    format!("see `ctc params {}` for the names", self.name)
                });
                Err(CliError::Usage(format!(
                    "{flag}: unknown parameter `{param}` for model `{}`; {hint}",
                    self.name
                )))
            }
        }
    }

    /// The index of the state `name` given by `flag` (with a suggestion if there is none).
    pub fn state_index(&self, name: &str, flag: &str) -> Result<usize, CliError> {
        let info = self.model.info();
        info.state_index(name).ok_or_else(|| {
            let hint = suggest(name, info.states.iter().copied(), || {
                format!("its states are {}", info.states.join(", "))
            });
            CliError::Usage(format!(
                "{flag}: model `{}` has no state `{name}`; {hint}",
                self.name
            ))
        })
    }

    /// Checks the model's `require` conditions with `param` set to each of `values` (given by
    /// `flag` as `spec`), so that an out-of-range value is reported against the flag.
    pub fn check_values(
        &self,
        param: &str,
        values: &[f64],
        flag: &str,
        spec: &str,
    ) -> Result<(), CliError> {
        let i = self
            .param_name(param, flag)
            .map(|n| self.model.info().param_index(n))?;
        let Some(i) = i else { return Ok(()) };
        let mut p = self.params.values().to_vec();
        for &v in values {
            p[i] = v;
            if let Err(e) = self.model.validate(&p) {
                return Err(CliError::Usage(format!(
                    "{flag} {spec}: {e}; choose values inside the admissible range"
                )));
            }
        }
        Ok(())
    }
}

/// Parses `FROM:TO:N` (`N ≥ 2` equally spaced values) given by `flag`.
pub fn parse_grid(flag: &str, spec: &str) -> Result<Grid, CliError> {
    let parts: Vec<&str> = spec.split(':').collect();
    let [lo, hi, n] = parts[..] else {
        return Err(usage(flag, spec, "expected FROM:TO:N, e.g. 10:60:251"));
    };
    let (lo, hi) = bounds(flag, spec, lo, hi)?;
    let n = count(flag, spec, n)?;
    Ok(Grid { lo, hi, n })
}

/// Parses `FROM:TO:N` given by `flag` like [`parse_grid`], and also `V:V:1`, the single
/// value `V`.
pub fn parse_grid_or_single(flag: &str, spec: &str) -> Result<Grid, CliError> {
    let parts: Vec<&str> = spec.split(':').collect();
    if let [lo, hi, n] = parts[..]
        && n.trim() == "1"
    {
        let (lo, hi) = (number(flag, spec, lo)?, number(flag, spec, hi)?);
        if lo != hi {
            return Err(usage(flag, spec, "a single value (N = 1) needs FROM = TO"));
        }
        return Ok(Grid { lo, hi, n: 1 });
    }
    parse_grid(flag, spec)
}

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

/// The most samples `ctc simulate` writes (`--t-end / --dt + 1`): a million rows of the CSV,
/// some 150 MB for the ESTM, so a slip of the `--dt` exponent cannot fill the disk.
pub const MAX_SAMPLES: usize = 1_000_000;

/// The most orbits `ctc cycles --max-points` may ask for (each is a shooting solve).
pub const MAX_ORBITS: usize = 1_000;

/// What `ctc simulate` runs: the parameters (with the speed set), the initial state, the input
/// and the integration settings.
pub struct SimulationRequest<'m> {
    /// The parameters, the speed parameter set to `--speed`.
    pub params: ParamSet<'m>,
    /// The full initial state.
    pub x0: Vec<f64>,
    /// The input.
    pub input: Input,
    /// End time and sample interval.
    pub settings: SimSettings,
}

/// The flags of `ctc simulate`: `--speed` (admissible), `--x0`, `--input` (only for a model
/// with inputs), `--t-end`, `--dt` (at most [`MAX_SAMPLES`] samples).
pub fn resolve_simulation<'m>(
    setup: &Setup<'m>,
    args: &SimulateArgs,
) -> Result<SimulationRequest<'m>, CliError> {
    let speed = match args.speed {
        Some(v) if !v.is_finite() => {
            return Err(CliError::Usage(format!(
                "--speed {v}: give a finite speed in m/s"
            )));
        }
        Some(v) => {
            let spec = num(v);
            setup.check_values(setup.speed, &[v], "--speed", &spec)?;
            v
        }
        None => setup.params.get(setup.speed).unwrap_or(f64::NAN),
    };
    let mut params = setup.params.clone();
    params
        .set(setup.speed, speed)
        .map_err(|e| CliError::Usage(format!("--speed: {e}")))?;
    let x0 = initial_state(setup, &args.x0)?;
    let input = parse_input(args.input.as_deref().unwrap_or("none"))?;
    if !input.is_none() && setup.model.info().nu() == 0 {
        return Err(CliError::Usage(format!(
            "--input: model `{}` has no inputs; use `--input none` and an initial state (--x0)",
            setup.name
        )));
    }
    let t_end = match args.t_end {
        Some(t) if t.is_finite() && t > 0.0 => t,
        Some(t) => {
            return Err(CliError::Usage(format!(
                "--t-end {}: give a positive, finite end time in seconds",
                num(t)
            )));
        }
        None => SimSettings::default().t_end,
    };
    let dt = match args.dt {
        Some(dt) if dt.is_finite() && dt > 0.0 && dt <= t_end => dt,
        Some(dt) => {
            return Err(CliError::Usage(format!(
                "--dt {}: give a positive sample interval no longer than --t-end ({} s)",
                num(dt),
                num(t_end)
            )));
        }
        None => SimSettings::default().dt.min(t_end),
    };
    // `t_end / dt` may overflow to inf, which fails this test too.
    if t_end / dt >= MAX_SAMPLES as f64 {
        return Err(CliError::Usage(format!(
            "--t-end {} with --dt {} gives {} samples, more than the {MAX_SAMPLES} allowed; use a larger --dt or a shorter --t-end",
            num(t_end),
            num(dt),
            num((t_end / dt).floor() + 1.0)
        )));
    }
    let settings = SimSettings {
        t_end,
        dt,
        ..SimSettings::default()
    };
    Ok(SimulationRequest {
        params,
        x0,
        input,
        settings,
    })
}

/// The flags of `ctc cycles`: `--range`, `--max-points` (2 to [`MAX_ORBITS`]),
/// `--max-amplitude`, `--state`.
pub fn resolve_cycles(setup: &Setup, args: &CyclesArgs) -> Result<ContinuationSettings, CliError> {
    let mut settings = ContinuationSettings::default();
    if let Some(spec) = &args.range {
        let (lo, hi) = parse_range("--range", spec)?;
        setup.check_values(setup.speed, &[lo, hi], "--range", spec)?;
        settings.hopf.v_min = lo;
        settings.hopf.v_max = hi;
    }
    if let Some(n) = args.max_points {
        if !(2..=MAX_ORBITS).contains(&n) {
            return Err(CliError::Usage(format!(
                "--max-points {n}: give a number of orbits from 2 to {MAX_ORBITS}"
            )));
        }
        settings.max_points = n;
    }
    if let Some(a) = args.max_amplitude {
        if !(a.is_finite() && a > 0.0) {
            return Err(CliError::Usage(format!(
                "--max-amplitude {}: give a positive number",
                num(a)
            )));
        }
        settings.max_amplitude = a;
    }
    if let Some(s) = &args.state {
        setup.state_index(s, "--state")?;
        settings.amplitude_state = Some(s.clone());
    }
    Ok(settings)
}

/// `--x0 NAME=VALUE` entries as a full initial state (the rest zero).
fn initial_state(setup: &Setup, specs: &[String]) -> Result<Vec<f64>, CliError> {
    let mut values = Vec::with_capacity(specs.len());
    for spec in specs {
        let (name, value) = parse_assignment(spec).ok_or_else(|| {
            CliError::Usage(format!(
                "malformed --x0 `{spec}`; write --x0 STATE=VALUE, e.g. --x0 vy1=0.1"
            ))
        })?;
        setup.state_index(name, "--x0")?;
        let value = match value.parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                return Err(CliError::Usage(format!(
                    "--x0 {spec}: `{value}` is not a finite number"
                )));
            }
        };
        values.push((name, value));
    }
    Ok(nonlinear::initial_state(setup.model, &values)?)
}

/// Parses `none`, `steer-pulse:AMP:DURATION` or `steer-sine:AMP:FREQ_HZ:CYCLES`.
fn parse_input(spec: &str) -> Result<Input, CliError> {
    let bad = |what: &str| {
        CliError::Usage(format!(
            "--input `{spec}`: {what}; write none, steer-pulse:AMP:DURATION or steer-sine:AMP:FREQ_HZ:CYCLES"
        ))
    };
    let parts: Vec<&str> = spec.split(':').collect();
    let nums = |k: usize| -> Result<Vec<f64>, CliError> {
        if parts.len() != k + 1 {
            return Err(bad(&format!("`{}` takes {k} numbers", parts[0])));
        }
        parts[1..]
            .iter()
            .map(|s| match s.trim().parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(bad(&format!("`{s}` is not a finite number"))),
            })
            .collect()
    };
    let input = match parts[0] {
        "none" if parts.len() == 1 => Input::None,
        "steer-pulse" => {
            let v = nums(2)?;
            Input::SteerPulse {
                amp: v[0],
                duration: v[1],
            }
        }
        "steer-sine" => {
            let v = nums(3)?;
            Input::SteerSine {
                amp: v[0],
                freq_hz: v[1],
                cycles: v[2],
            }
        }
        _ => return Err(bad("unknown input")),
    };
    input.validate().map_err(|e| bad(&e.to_string()))?;
    Ok(input)
}

/// Parses a speed range `FROM:TO` given by `flag`.
pub fn parse_range(flag: &str, spec: &str) -> Result<(f64, f64), CliError> {
    let parts: Vec<&str> = spec.split(':').collect();
    let [lo, hi] = parts[..] else {
        return Err(usage(flag, spec, "expected FROM:TO, e.g. 1:100"));
    };
    bounds(flag, spec, lo, hi)
}

/// Parses a map axis `NAME:FROM:TO:N` given by `flag`.
pub fn parse_axis(flag: &str, spec: &str) -> Result<(String, Grid), CliError> {
    let Some((name, rest)) = spec.split_once(':') else {
        return Err(usage(
            flag,
            spec,
            "expected NAME:FROM:TO:N, e.g. C3:0:100000:51",
        ));
    };
    if name.trim().is_empty() || rest.split(':').count() != 3 {
        return Err(usage(
            flag,
            spec,
            "expected NAME:FROM:TO:N, e.g. C3:0:100000:51",
        ));
    }
    Ok((name.trim().to_owned(), parse_grid(flag, rest)?))
}

/// Parses a variant `NAME=VALUE[,NAME=VALUE…]` into its assignments (checked later against the
/// model by [`ParamSet::apply_override`]).
pub fn parse_variant(spec: &str) -> Result<Vec<String>, CliError> {
    let parts: Vec<String> = spec.split(',').map(|s| s.trim().to_owned()).collect();
    if parts.iter().any(|p| !p.contains('=')) {
        return Err(usage(
            "--variant",
            spec,
            "expected NAME=VALUE[,NAME=VALUE...], e.g. f=2.0,mc=1600",
        ));
    }
    Ok(parts)
}

fn usage(flag: &str, spec: &str, what: &str) -> CliError {
    CliError::Usage(format!("{flag} `{spec}`: {what}"))
}

fn number(flag: &str, spec: &str, s: &str) -> Result<f64, CliError> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| usage(flag, spec, &format!("`{s}` is not a number")))?;
    if !v.is_finite() {
        return Err(usage(flag, spec, &format!("`{s}` is not a finite number")));
    }
    Ok(v)
}

fn bounds(flag: &str, spec: &str, lo: &str, hi: &str) -> Result<(f64, f64), CliError> {
    let (lo, hi) = (number(flag, spec, lo)?, number(flag, spec, hi)?);
    // Both are finite here, so `>=` is the exact negation of `<`.
    if lo >= hi {
        return Err(usage(flag, spec, "FROM must be below TO"));
    }
    Ok((lo, hi))
}

fn count(flag: &str, spec: &str, n: &str) -> Result<usize, CliError> {
    match n.trim().parse::<usize>() {
        Ok(n) if (2..=MAX_POINTS).contains(&n) => Ok(n),
        _ => Err(usage(
            flag,
            spec,
            &format!("N must be an integer from 2 to {MAX_POINTS}, got `{n}`"),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_parse_and_include_both_ends() {
        let g = parse_grid("--speeds", "10:60:251").unwrap();
        let v = g.values();
        assert_eq!((v.len(), v[0], v[250]), (251, 10.0, 60.0));
        assert!((v[1] - 10.2).abs() < 1e-12);
        assert_eq!(parse_range("--range", "1:100").unwrap(), (1.0, 100.0));
        let (name, g) = parse_axis("--x", "C3:0:1e5:51").unwrap();
        assert_eq!((name.as_str(), g.hi, g.n), ("C3", 1e5, 51));
    }

    #[test]
    fn grid_spanning_beyond_f64_has_finite_values() {
        // Guards issue 9 item 13: `-1e308:1e308:3` overflowed the step to inf, so the first
        // value was inf·0 = NaN and the error named `V` = NaN instead of the value given.
        let g = parse_grid("--speeds", "-1e308:1e308:3").unwrap();
        assert_eq!(g.values(), vec![-1e308, 0.0, 1e308]);
        let v = parse_grid("--speeds", "-1.7e308:1.7e308:1000")
            .unwrap()
            .values();
        assert!(v.iter().all(|x| x.is_finite()) && v.windows(2).all(|w| w[0] < w[1]));
        assert_eq!((v[0], v[999]), (-1.7e308, 1.7e308));
    }

    #[test]
    fn malformed_specs_name_the_flag() {
        for (spec, want) in [
            ("10:60", "expected FROM:TO:N"),
            ("a:60:10", "`a` is not a number"),
            ("10:inf:10", "not a finite number"),
            ("60:10:5", "FROM must be below TO"),
            ("10:60:1", "N must be an integer"),
            ("10:60:2.5", "N must be an integer"),
            ("10:60:-3", "N must be an integer"),
        ] {
            let e = parse_grid("--speeds", spec).unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("--speeds `{spec}`")) && e.contains(want),
                "{e}"
            );
        }
        assert!(parse_range("--range", "1:2:3").is_err());
        assert!(parse_axis("--x", "C3:0:1").is_err());
        assert!(parse_axis("--x", ":0:1:3").is_err());
        assert!(parse_variant("f=2,mc").is_err());
        assert_eq!(
            parse_variant("f=2, mc=1600").unwrap(),
            vec!["f=2", "mc=1600"]
        );
    }
}
