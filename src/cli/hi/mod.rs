//! Resolution of the raw arguments ([`super::args`]) into checked values: the model and its
//! parameter set ([`Setup`]), and the ranges and grids given as `FROM:TO[:N]` strings.
//! Every failure is a [`CliError::Usage`] (or a typed library error) that names the flag.

mod bifurcations;
mod dynamics;
mod fmu;
mod frequency;
mod stability;

use ctc::linear;
use ctc::nonlinear::pulse::{Excitation, PulseSettings};
use ctc::nonlinear::{self, ContinuationSettings, Input, SimSettings};
use ctc::params::{ParamSet, parse_assignment, suggest};
use ctc::registry::{Registry, Resolved};
use ctc::render::text::num;
use ctc::report::{self, Grid, PulseRequest};
use ctc_runtime::Model;

use super::CliError;
use super::args::{CyclesArgs, ModelArgs, PulseTestArgs, SimulateArgs};

pub use bifurcations::*;
pub use dynamics::*;
pub use fmu::*;
pub use frequency::*;
pub use stability::*;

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
    let consts = args
        .consts
        .iter()
        .map(|spec| parse_const(spec))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Registry::shipped().resolve_with(&args.model, &consts)?)
}

/// `NAME=VALUE` of `--const`: a name and a finite number.
fn parse_const(spec: &str) -> Result<(String, f64), CliError> {
    let bad = || {
        CliError::Usage(format!(
            "--const {spec}: expected NAME=VALUE with a finite number, e.g. --const N=4"
        ))
    };
    let (name, value) = spec.split_once('=').ok_or_else(bad)?;
    let name = name.trim();
    let value: f64 = value.trim().parse().map_err(|_| bad())?;
    if name.is_empty() || !value.is_finite() {
        return Err(bad());
    }
    Ok((name.to_owned(), value))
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
