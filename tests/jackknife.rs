//! The jack-knife of the large-angle car–caravan (issue 11): above its critical speed
//! (16.26 m/s), `ctc simulate car_trailer_large_angle --speed 30 --x0 theta=0.05` leaves the
//! straight run, the articulation angle passes 90° and the run says so, in text and JSON. The
//! time is checked against an independent run of the library that does not stop at the bound
//! (articulation bound 10 rad), where `|theta|` is seen crossing π/2 between two samples.

mod cli_support;

use cli_support::json;
use ctc::nonlinear::{DivergenceBounds, Input, SimSettings, initial_state, simulate, with_speed};
use ctc::registry::Registry;
use std::f64::consts::FRAC_PI_2;

const ARGS: &[&str] = &[
    "simulate",
    "car_trailer_large_angle",
    "--speed",
    "30",
    "--x0",
    "theta=0.05",
    "--t-end",
    "30",
];

#[test]
fn car_trailer_large_angle_jackknifes_at_30_m_s() {
    let v = json(&[ARGS, &["--json"]].concat());
    let j = &v["jackknife"];
    assert_eq!(j["state"], "theta", "{v}");
    let (t, angle) = (j["t"].as_f64().unwrap(), j["angle"].as_f64().unwrap());
    assert!(angle.abs() >= FRAC_PI_2, "{v}");
    assert!(t > 1.0 && t < 30.0, "{v}");
    assert_eq!(v["status"], "diverged");
    let found = v["diverged_at"].as_f64().unwrap();
    assert!(
        t <= found,
        "the crossing {t} is before the step that found it, {found}"
    );

    // Independent: the same run, not stopped at 90°, crosses |theta| = π/2 between two samples
    // 10 ms apart; interpolated there (its error is far below a sample interval) it is the
    // reported time to within the linear interpolation over one integrator step (≈ 40 ms at
    // this point): 5 ms.
    let registry = Registry::shipped();
    let entry = registry.get("car_trailer_large_angle").unwrap();
    let m = entry.model;
    let p = with_speed(m, entry.params(None, &[]).unwrap().values(), 30.0).unwrap();
    let settings = SimSettings {
        t_end: 20.0,
        bounds: DivergenceBounds {
            articulation: 10.0,
            ..DivergenceBounds::default()
        },
        ..SimSettings::default()
    };
    let x0 = initial_state(m, &[("theta", 0.05)]).unwrap();
    let sim = simulate(m, &p, &x0, Input::None, &settings).unwrap();
    let theta = sim.series("theta").unwrap();
    let k = theta.iter().position(|x| x.abs() >= FRAC_PI_2).unwrap();
    let (a0, a1) = (theta[k - 1].abs(), theta[k].abs());
    let crossing = sim.t[k - 1] + (FRAC_PI_2 - a0) / (a1 - a0) * (sim.t[k] - sim.t[k - 1]);
    assert!(
        (t - crossing).abs() <= 5e-3,
        "independent {crossing}, reported {t}"
    );
    assert!(
        theta[k + 10].abs() > FRAC_PI_2,
        "it keeps folding: {}",
        theta[k + 10]
    );

    let text = cli_support::ctc(ARGS);
    assert_eq!(text.code, 0, "{}", text.stderr);
    assert!(
        text.stdout
            .contains("JACK-KNIFE: the articulation angle `theta` passed 90 deg at t = "),
        "{}",
        text.stdout
    );
}

#[test]
fn a_run_without_a_jackknife_has_no_jackknife_field() {
    // Below the critical speed the articulation decays: no field, no line.
    let args = [
        "simulate",
        "car_trailer_large_angle",
        "--speed",
        "12",
        "--x0",
        "theta=0.05",
        "--t-end",
        "10",
    ];
    let v = json(&[&args[..], &["--json"]].concat());
    assert!(v.get("jackknife").is_none(), "{v}");
    assert_eq!(v["status"], "completed");
    assert!(!cli_support::ctc(&args).stdout.contains("JACK-KNIFE"));
}
