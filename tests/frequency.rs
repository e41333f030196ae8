//! The outputs, their Jacobians and the frequency response, by independent derivations:
//! the output Jacobians `dy/dx`, `dy/du` of every shipped model against central differences of
//! `outputs` at seeded random states; the transfer function `H(jω) = C (jωI − J)⁻¹ G + D`
//! against `C (jωA + B_eff)⁻¹ E + D` assembled here from the emitted mass matrix `A`, linear
//! matrix `B` and central differences of the remainder `V` (`B_eff = B − ∂V/∂x`,
//! `E = ∂V/∂u`); the static gain against the steady state of a nonlinear simulation under a
//! constant small steering input; the named outputs of the ESTM against a hand evaluation.

use ctc::linear::frequency::{self, StaticGainStatus, state_space};
use ctc::nonlinear::{self, Input, SimSettings, Tolerances};
use ctc::registry::Registry;
use ctc_runtime::Model;
use ctc_runtime::nalgebra::{Complex, DMatrix, DVector};

use ctc_test_support::Rng;

/// The defaults of a shipped model.
fn defaults(name: &str) -> (&'static dyn Model, Vec<f64>) {
    let registry = Registry::shipped();
    let entry = *registry.get(name).expect("shipped model");
    let p = entry.params(None, &[]).expect("valid defaults");
    (entry.model, p.values().to_vec())
}

/// Central differences of the outputs of `m` with respect to `x` (`wrt_x`) or `u`, step
/// `1e-6 · max(1, |v|)`, column-major `ny × len`.
fn output_differences(m: &dyn Model, x: &[f64], u: &[f64], p: &[f64], wrt_x: bool) -> Vec<f64> {
    let ny = m.info().ny();
    let len = if wrt_x { x.len() } else { u.len() };
    let mut out = vec![0.0; ny * len];
    for j in 0..len {
        let (mut xp, mut xm, mut up, mut um) = (x.to_vec(), x.to_vec(), u.to_vec(), u.to_vec());
        let v = if wrt_x { x[j] } else { u[j] };
        let h = 1e-6 * v.abs().max(1.0);
        if wrt_x {
            xp[j] += h;
            xm[j] -= h;
        } else {
            up[j] += h;
            um[j] -= h;
        }
        let (mut yp, mut ym) = (vec![0.0; ny], vec![0.0; ny]);
        m.outputs(&xp, &up, p, &mut yp);
        m.outputs(&xm, &um, p, &mut ym);
        for i in 0..ny {
            out[i + j * ny] = (yp[i] - ym[i]) / (2.0 * h);
        }
    }
    out
}

#[test]
fn output_jacobians_equal_central_differences_on_every_shipped_model() {
    // Guards `output_jacobian` / `output_input_jacobian` (the total derivatives through
    // ẋ = f(x, u)) of every generated model: at 5 seeded random states per model, each entry
    // agrees with central differences of `outputs` to 1e-6 of the matrix's largest entry.
    let registry = Registry::shipped();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut checked = 0;
    for entry in registry.entries() {
        let (m, p) = defaults(entry.name);
        let info = m.info();
        let (n, nu, ny) = (info.n(), info.nu(), info.ny());
        if ny == 0 {
            continue;
        }
        for _ in 0..5 {
            let x: Vec<f64> = (0..n).map(|_| rng.uniform(-0.05, 0.05)).collect();
            let u: Vec<f64> = (0..nu).map(|_| rng.uniform(-0.02, 0.02)).collect();
            for wrt_x in [true, false] {
                let len = if wrt_x { n } else { nu };
                let mut got = vec![0.0; ny * len];
                let provided = if wrt_x {
                    m.output_jacobian(&x, &u, &p, &mut got)
                } else {
                    m.output_input_jacobian(&x, &u, &p, &mut got)
                };
                assert!(provided, "{}: output Jacobians provided", entry.name);
                let want = output_differences(m, &x, &u, &p, wrt_x);
                let scale = want.iter().fold(1e-12f64, |a, v| a.max(v.abs()));
                for (k, (a, b)) in got.iter().zip(&want).enumerate() {
                    assert!(
                        (a - b).abs() <= 1e-6 * scale,
                        "{} {} entry {k}: symbolic {a:e} vs differences {b:e} (scale {scale:e})",
                        entry.name,
                        if wrt_x { "dy/dx" } else { "dy/du" }
                    );
                }
            }
        }
        checked += 1;
    }
    assert!(checked >= 5, "models with outputs checked: {checked}");
}

#[test]
fn estm_outputs_equal_a_hand_evaluation() {
    // Guards the named outputs' emission: ay1 = der(vy1) + vx r1,
    // ay2 = der(vy2) + vx r1 with vy2 = vy1 − lh1 r1 − lh2 r2, r2 = r1 − dtheta_h, from the
    // model's right-hand side, at a random state.
    let (m, p) = defaults("estm");
    let info = m.info();
    assert_eq!(info.outputs, ["Fyh", "ay1", "ay2", "r2"]);
    let at = |name: &str| p[info.param_index(name).unwrap()];
    let (vx, lh1, lh2) = (at("vx"), at("lh1"), at("lh2"));
    let mut rng = Rng(7);
    let x: Vec<f64> = (0..8).map(|_| rng.uniform(-0.1, 0.1)).collect();
    let u = [0.02];
    let mut xd = [0.0; 8];
    m.rhs(&x, &u, &p, &mut xd);
    let mut y = [0.0; 4];
    m.outputs(&x, &u, &p, &mut y);
    // States: vy1, r1, theta_h, dtheta_h, ...
    let (r1, dth) = (x[1], x[3]);
    let r2 = r1 - dth;
    let ay1 = xd[0] + vx * r1;
    let dvy2 = xd[0] - lh1 * xd[1] - lh2 * (xd[1] - xd[3]);
    let ay2 = dvy2 + vx * r1;
    for (got, want) in [(y[1], ay1), (y[2], ay2), (y[3], r2)] {
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1e-3),
            "{got} vs {want}"
        );
    }
}

/// `H(jω)` of input `k` to output `i` assembled from the emitted `A`, `B` and differences of
/// `V`: `C (jωA + B_eff)⁻¹ E + D`, with `C`, `D` the model's output Jacobians.
fn independent_transfer(m: &dyn Model, p: &[f64], i: usize, k: usize, omega: f64) -> Complex<f64> {
    let info = m.info();
    let (n, nu, ny) = (info.n(), info.nu(), info.ny());
    let (x0, u0) = (vec![0.0; n], vec![0.0; nu]);
    let (mut a, mut b) = (vec![0.0; n * n], vec![0.0; n * n]);
    m.mass_matrix(p, &mut a);
    m.linear_matrix(p, &mut b);
    let h = 1e-6;
    let dv = |xs: &[f64], us: &[f64]| {
        let mut v = vec![0.0; n];
        m.nonlinear(xs, us, p, &mut v);
        v
    };
    // B_eff = B − ∂V/∂x, E = ∂V/∂u (A ẋ + B x = V(x, u)).
    let mut beff = DMatrix::from_column_slice(n, n, &b);
    for j in 0..n {
        let (mut xp, mut xm) = (x0.clone(), x0.clone());
        xp[j] = h;
        xm[j] = -h;
        let (vp, vm) = (dv(&xp, &u0), dv(&xm, &u0));
        for r in 0..n {
            beff[(r, j)] -= (vp[r] - vm[r]) / (2.0 * h);
        }
    }
    let (mut up, mut um) = (u0.clone(), u0.clone());
    up[k] = h;
    um[k] = -h;
    let (vp, vm) = (dv(&x0, &up), dv(&x0, &um));
    let e = DVector::from_fn(n, |r, _| Complex::new((vp[r] - vm[r]) / (2.0 * h), 0.0));
    let am = DMatrix::from_column_slice(n, n, &a);
    let mm = DMatrix::from_fn(n, n, |r, c| Complex::new(beff[(r, c)], omega * am[(r, c)]));
    let z = mm.lu().solve(&e).expect("regular");
    let (mut c, mut d) = (vec![0.0; ny * n], vec![0.0; ny * nu]);
    assert!(m.output_jacobian(&x0, &u0, p, &mut c));
    assert!(m.output_input_jacobian(&x0, &u0, p, &mut d));
    (0..n).fold(Complex::new(d[i + k * ny], 0.0), |acc, r| {
        acc + z[r] * c[i + r * ny]
    })
}

#[test]
fn transfer_function_equals_the_mass_matrix_form_at_several_speeds() {
    // Guards H(jω) = C (jωI − J)⁻¹ G + D against C (jωA + B_eff)⁻¹ E + D built from the
    // emitted matrices, for every output of the ESTM and the ESTM with saturating tyres, at
    // three speeds and four frequencies (1e-6 relative: the differences of V).
    for name in ["estm", "estm_mft"] {
        let (m, p0) = defaults(name);
        let info = m.info();
        let vi = info.speed_index().unwrap();
        for speed in [15.0, 25.0, 35.0] {
            let mut p = p0.clone();
            p[vi] = speed;
            let ss = state_space(m, &p, speed).expect("linearisation");
            for i in 0..info.ny() {
                for f in [0.07, 0.4, 1.1, 3.0] {
                    let w = 2.0 * std::f64::consts::PI * f;
                    let got = ss.transfer(i, 0, w).expect("regular");
                    let want = independent_transfer(m, &p, i, 0, w);
                    assert!(
                        (got - want).norm() <= 1e-6 * want.norm(),
                        "{name} {} at {speed} m/s, {f} Hz: {got} vs {want}",
                        info.outputs[i]
                    );
                }
            }
        }
    }
}

#[test]
fn static_gain_equals_the_steady_state_of_a_simulation() {
    // Guards H(0) = −C J⁻¹ G + D: the ESTM at 20 m/s (below its critical speed, no neutral
    // mode) under a constant steering-wheel angle of 1e-4 rad settles, after 80 s, to outputs
    // y = H(0) u to 1e-6 relative.
    let (m, mut p) = defaults("estm");
    let info = m.info();
    let speed = 20.0;
    p[info.speed_index().unwrap()] = speed;
    let ss = state_space(m, &p, speed).unwrap();
    let amp = 1e-4;
    let settings = SimSettings {
        t_end: 80.0,
        dt: 0.5,
        tol: Tolerances::new(1e-11, 1e-15),
        ..SimSettings::default()
    };
    let input = Input::SteerPulse { amp, duration: 1e3 };
    let sim = nonlinear::simulate(m, &p, &vec![0.0; info.n()], input, &settings).unwrap();
    let ny = info.ny();
    let last = &sim.y[sim.y.len() - ny..];
    for (i, name) in info.outputs.iter().enumerate() {
        let bode = frequency::bode(&ss, speed, i, 0, &[0.1]).unwrap();
        assert_eq!(bode.static_gain_status, StaticGainStatus::Steady);
        let gain = bode.static_gain.expect("a static gain");
        let want = last[i] / amp;
        assert!(
            (gain - want).abs() <= 1e-6 * want.abs(),
            "{name}: static gain {gain:e} vs simulated {want:e}"
        );
    }
}

/// A body sliding sideways with damping: its position `y` is a neutral state (`J` singular).
const SLIDER: &str = r#"
pub model Slider {
    params { m, c, V }
    speed V;
    states { y, v }
    inputs { F }
    /// lateral acceleration [m/s^2]
    output a = der(v);
    der(y) == v;
    m * der(v) == -c * V * v + F;
}
"#;

#[test]
fn static_gain_of_a_model_with_a_neutral_mode_is_named() {
    // Guards the neutral-mode refusal: with a position state J is singular, and the static
    // gain is reported as undefined, by name (not as a huge number); the dynamic response is
    // still there: |H(jω)| of a = F / (m jω + c V) · jω.
    let rt = codegen::tape::RuntimeModel::from_source(SLIDER, std::path::Path::new("slider.ctc"))
        .unwrap_or_else(|d| panic!("{d}"));
    let p = [2.0, 0.5, 10.0];
    let ss = state_space(&rt, &p, 10.0).unwrap();
    assert!(ss.has_neutral_mode().unwrap());
    let bode = frequency::bode(&ss, 10.0, 0, 0, &[0.5]).unwrap();
    assert_eq!(bode.static_gain_status, StaticGainStatus::NeutralMode);
    assert_eq!(bode.static_gain, None);
    let w = 2.0 * std::f64::consts::PI * 0.5;
    let want = (Complex::new(0.0, w) / Complex::new(5.0, 2.0 * w)).norm();
    assert!((bode.magnitude[0] - want).abs() <= 1e-12 * want, "{bode:?}");
}

#[test]
fn phase_is_unwrapped_and_frequencies_log_spaced() {
    // Guards the Bode data's conventions: log-spaced frequencies with the ends as given, and
    // no phase step above 180° along frequency.
    let f = frequency::log_frequencies(0.05, 5.0, 200).unwrap();
    assert_eq!((f[0], f[199], f.len()), (0.05, 5.0, 200));
    let r: Vec<f64> = f.windows(2).map(|w| w[1] / w[0]).collect();
    assert!(r.iter().all(|q| (q - r[0]).abs() < 1e-12), "constant ratio");
    assert_eq!(
        frequency::unwrap_deg(&[170.0, -175.0, -170.0, 175.0]),
        [170.0, 185.0, 190.0, 175.0]
    );
    let (m, p) = defaults("estm");
    let ss = state_space(m, &p, 30.0).unwrap();
    let b = frequency::bode(&ss, 30.0, 2, 0, &f).unwrap();
    assert!(b.phase_deg.windows(2).all(|w| (w[1] - w[0]).abs() < 180.0));
}
