//! The two Jacobian sources of a sweep ([`JacobianSource`]): the speed form is taken for the
//! shipped ESTM, and every model it does not fit — a speed inside nonlinear terms, a
//! speed-dependent mass matrix, an equilibrium remainder that is not exactly zero, a `require`
//! that fails at some speed — gets the model path, bit for bit and error for error.

use ctc_runtime::{Model, ModelInfo, ParamError};

use super::*;
use crate::linear::linspace;
use crate::registry::Registry;

/// How a [`Variant`] departs from the ESTM.
#[derive(Clone, Copy, Debug)]
enum Kind {
    /// The ESTM itself.
    Plain,
    /// An aerodynamic-like `V²` term in one Jacobian entry: not of the speed form.
    SpeedSquared,
    /// The whole Jacobian divided by `1 + V/100`, as a mass matrix growing with the speed
    /// would: not of the speed form.
    SpeedMass,
    /// A remainder `V(0, 0)` of `10⁻¹⁴·V` in the first equation: an equilibrium that moves
    /// with the speed, within the equilibrium tolerance.
    MovingEquilibrium,
    /// A `require` that rejects the speeds in `(30, 30.02)`: between the form's check speeds.
    Gap,
}

/// The shipped ESTM, changed as `kind` says.
struct Variant {
    kind: Kind,
}

fn estm() -> &'static dyn Model {
    &ctc_models::estm::Estm
}

fn speed_of(p: &[f64]) -> f64 {
    p[estm().info().speed_index().expect("the ESTM has a speed")]
}

impl Model for Variant {
    fn info(&self) -> &'static ModelInfo {
        estm().info()
    }
    fn validate(&self, p: &[f64]) -> Result<(), ParamError> {
        estm().validate(p)?;
        let v = speed_of(p);
        if matches!(self.kind, Kind::Gap) && v > 30.0 && v < 30.02 {
            return Err(ParamError {
                param: "vx",
                value: v,
                condition: "vx outside (30, 30.02)",
                reason: "a test gap",
            });
        }
        Ok(())
    }
    fn mass_matrix(&self, p: &[f64], out: &mut [f64]) {
        estm().mass_matrix(p, out);
    }
    fn linear_matrix(&self, p: &[f64], out: &mut [f64]) {
        estm().linear_matrix(p, out);
    }
    fn nonlinear(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        estm().nonlinear(x, u, p, out);
        if matches!(self.kind, Kind::MovingEquilibrium) {
            out[0] += 1e-14 * speed_of(p);
        }
    }
    fn rhs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        estm().rhs(x, u, p, out);
        if matches!(self.kind, Kind::MovingEquilibrium) {
            out[0] += 1e-14 * speed_of(p);
        }
    }
    fn jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        estm().jacobian(x, u, p, out);
        let (n, v) = (self.info().n(), speed_of(p));
        match self.kind {
            Kind::SpeedSquared => out[1 + n] -= 1e-4 * v * v,
            Kind::SpeedMass => out.iter_mut().for_each(|j| *j /= 1.0 + v / 100.0),
            _ => {}
        }
    }
    fn input_jacobian(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        estm().input_jacobian(x, u, p, out);
    }
    fn outputs(&self, x: &[f64], u: &[f64], p: &[f64], out: &mut [f64]) {
        estm().outputs(x, u, p, out);
    }
}

fn estm_params() -> Vec<f64> {
    let registry = Registry::shipped();
    let entry = registry
        .entries()
        .iter()
        .find(|e| e.name == "estm")
        .expect("the ESTM is shipped");
    entry.params(None, &[]).unwrap().values().to_vec()
}

fn speeds() -> Vec<f64> {
    linspace(10.0, 61.0, 2001, "speeds").unwrap()
}

/// Whether the sweep of `model` over `speeds` runs on the speed form (the fit is accepted and
/// the form path decides every speed).
fn on_form(model: &dyn Model, p: &[f64], speeds: &[f64]) -> bool {
    let settings = EigenSettings::default();
    let mut lin = Linearizer::new(model, p, settings.equilibrium_tol).unwrap();
    let Some(form) = sweep_form(&mut lin, speeds, settings.neutral_tol) else {
        return false;
    };
    matches!(
        sweep_on(&mut lin, Some(&form), speeds, &settings),
        Ok(Some(_))
    )
}

fn sweep(model: &dyn Model, p: &[f64], speeds: &[f64], jacobian: JacobianSource) -> String {
    let settings = EigenSettings {
        jacobian,
        ..EigenSettings::default()
    };
    match eigen_sweep_with(model, p, speeds, &settings) {
        Ok(points) => serde_json::to_string(&points).unwrap(),
        Err(e) => format!("error: {e}"),
    }
}

#[test]
fn the_estm_sweep_runs_on_the_speed_form() {
    let p = estm_params();
    let s = speeds();
    let model = Variant { kind: Kind::Plain };
    assert!(on_form(&model, &p, &s));
    let mut lin = Linearizer::new(&model, &p, DEFAULT_EQUILIBRIUM_TOL).unwrap();
    let form = sweep_form(&mut lin, &s, DEFAULT_NEUTRAL_TOL).unwrap();
    assert!(form.worst <= SWEEP_FIT_TOL, "{:e}", form.worst);
    // Too few speeds: the fit would cost more than it saves.
    assert!(!on_form(&model, &p, &s[..FORM_MIN_SPEEDS - 1]));
}

/// Every variant the form does not describe gets exactly the model path's result.
#[test]
fn models_outside_the_speed_form_get_the_model_path() {
    let p = estm_params();
    let s = speeds();
    for kind in [
        Kind::SpeedSquared,
        Kind::SpeedMass,
        Kind::MovingEquilibrium,
        Kind::Gap,
    ] {
        let model = Variant { kind };
        assert!(!on_form(&model, &p, &s), "{kind:?}");
        let auto = sweep(&model, &p, &s, JacobianSource::Auto);
        let reference = sweep(&model, &p, &s, JacobianSource::Model);
        assert_eq!(auto, reference, "{kind:?}");
        if matches!(kind, Kind::Gap) {
            assert!(
                auto.starts_with("error: ") && auto.contains("30.0"),
                "{auto}"
            );
        } else {
            assert!(auto.starts_with('['), "{kind:?}: {auto}");
        }
    }
}

/// The form path and the model path give the same sweep of the ESTM: eigenvalues to rounding
/// of `‖J‖`, the same labels, stability verdicts and tracked slots.
#[test]
fn form_and_model_paths_agree_on_the_estm() {
    let p = estm_params();
    let s = speeds();
    let settings = |jacobian| EigenSettings {
        jacobian,
        ..EigenSettings::default()
    };
    let form = eigen_sweep_with(estm(), &p, &s, &settings(JacobianSource::Auto)).unwrap();
    let model = eigen_sweep_with(estm(), &p, &s, &settings(JacobianSource::Model)).unwrap();
    let scale = model
        .iter()
        .flat_map(|pt| pt.eigenvalues.iter().flatten())
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    for (a, b) in form.iter().zip(&model) {
        assert_eq!(a.stable, b.stable, "at {} m/s", a.speed);
        for (x, y) in a
            .eigenvalues
            .iter()
            .flatten()
            .zip(b.eigenvalues.iter().flatten())
        {
            assert!(
                (x - y).abs() <= 1e-12 * scale,
                "at {} m/s: {x} vs {y}",
                a.speed
            );
        }
        for (x, y) in a.modes.iter().zip(&b.modes) {
            assert_eq!((x.id, &x.label), (y.id, &y.label), "at {} m/s", a.speed);
            assert!((x.share - y.share).abs() <= 1e-12, "at {} m/s", a.speed);
        }
    }
}

/// The shipped models with a rigid-body (neutral) mode at every speed, with their default
/// parameters.
fn neutral_models() -> Vec<(&'static str, &'static dyn Model, Vec<f64>)> {
    let registry = Registry::shipped();
    [
        "pacejka_lagrange",
        "estm_lagrange",
        "car_trailer_large_angle",
    ]
    .into_iter()
    .map(|name| {
        let entry = registry
            .entries()
            .iter()
            .find(|e| e.name == name)
            .expect("shipped");
        let p = entry.params(None, &[]).unwrap().values().to_vec();
        (name, entry.model, p)
    })
    .collect()
}

/// The defect the golden tests caught: on a model with a rigid-body state, the damping ratio
/// ±1 of the neutral eigenvalue follows the sign of its rounding noise, which the form's `J`
/// (equal to the model's only to rounding) flipped. Such models keep the model path, bit for
/// bit.
#[test]
fn neutral_eigenvalue_damping_sign_keeps_the_model_path() {
    let s = speeds();
    for (name, model, p) in neutral_models() {
        let p = &p[..];
        assert!(!on_form(model, p, &s), "{name}");
        let auto = sweep(model, p, &s, JacobianSource::Auto);
        assert_eq!(auto, sweep(model, p, &s, JacobianSource::Model), "{name}");
    }
}

/// The defect: a neutral eigenvalue (the zero eigenvalue of a cyclic heading, zero up to
/// rounding) was reported with the damping ratio `−Re λ / |λ|` = ±1 of the sign of its rounding
/// noise. Now it has none, decided by the verdict's own test `|λ| ≤ neutral_tol · ‖J‖∞`: the
/// same setting that excepts it from `stable` takes its damping ratio away.
#[test]
fn neutral_eigenvalue_is_reported_neutral_not_plus_minus_one() {
    let speeds = linspace(10.0, 40.0, 61, "speeds").unwrap();
    let exact = EigenSettings {
        neutral_tol: 0.0,
        ..EigenSettings::default()
    };
    for (name, model, p) in neutral_models() {
        let p = &p[..];
        let mut lin = Linearizer::new(model, p, DEFAULT_EQUILIBRIUM_TOL).unwrap();
        let n = lin.n();
        let mut signs = Vec::new();
        for &v in &speeds {
            let zero = neutral_threshold(inf_norm(lin.eval(v).unwrap(), n), DEFAULT_NEUTRAL_TOL);
            let ma = modal_analysis(model, p, v).unwrap();
            let mut neutral = 0;
            for m in &ma.modes {
                let s = &m.summary;
                let l = Complex::new(s.re, s.im);
                assert_eq!(
                    s.damping_ratio.is_none(),
                    is_neutral(l, zero),
                    "{name} at {v}"
                );
                match s.damping_ratio {
                    None => neutral += 1,
                    Some(z) => assert_eq!(z, damping_ratio(l), "{name} at {v}"),
                }
            }
            assert_eq!(neutral, 1, "{name} at {v} m/s: one rigid-body mode");
            // Without a neutral disc the noise is a damping ratio again, ±1.
            let raw = modal_analysis_with(model, p, v, &exact).unwrap();
            let zeta: Vec<f64> = raw
                .modes
                .iter()
                .filter(|m| is_neutral(Complex::new(m.summary.re, m.summary.im), zero))
                .map(|m| {
                    m.summary
                        .damping_ratio
                        .expect("not neutral at neutral_tol 0")
                })
                .collect();
            assert_eq!(zeta.len(), 1, "{name} at {v}");
            assert_eq!(zeta[0].abs(), 1.0, "{name} at {v}");
            signs.push(zeta[0]);
        }
        // The sweep reports it the same way, at every speed.
        for pt in eigen_sweep(model, p, &speeds).unwrap() {
            let none = pt.modes.iter().filter(|m| m.damping_ratio.is_none());
            assert_eq!(none.count(), 1, "{name} at {} m/s", pt.speed);
        }
        eprintln!(
            "{name}: the neutral mode's raw ζ is +1 at {} and -1 at {} of {} speeds",
            signs.iter().filter(|&&z| z > 0.0).count(),
            signs.iter().filter(|&&z| z < 0.0).count(),
            signs.len()
        );
    }
}
