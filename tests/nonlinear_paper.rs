//! Zhang et al. 2017's global-stability experiments (phase portraits at vx = 35.0, 40.9 and
//! 45.0 m/s, their Figs. 5 and 6) on `estm` and `estm_printed`, and the limit-cycle branches
//! behind them; and Pacejka's statement that below the linear critical speed an unstable
//! periodic orbit bounds the region of attraction of straight running (the subcritical normal
//! form always; `estm_mft`, the ESTM with Magic Formula tyres, once it is generated).
//!
//! The figures of docs/nonlinear.md are written by this test: set `CTC_FIGURES_DIR=docs/figures`
//! to rewrite them (otherwise they go to a temporary directory).

mod nonlinear_support;

use std::path::PathBuf;

use ctc::nonlinear::{
    ContinuationSettings, Input, SimSettings, Simulation, Status, cycles, default_phase_pairs,
    find_hopf, initial_state, plot_bifurcation, plot_phase_portraits, plot_time_responses,
    simulate, with_speed,
};
use ctc_runtime::Model;
use nonlinear_support::NormalForm;

const SPEEDS: [f64; 3] = [35.0, 40.9, 45.0];

/// Whether the docs' figures are being written (then the branches are continued further, to
/// an articulation amplitude of 0.5 rad; otherwise to 0.2 rad, which every check here needs).
fn full() -> bool {
    std::env::var_os("CTC_FIGURES_DIR").is_some()
}

/// Continuation settings: the defaults with the amplitude limit of [`full`].
fn branch_settings() -> ContinuationSettings {
    ContinuationSettings {
        max_amplitude: if full() { 0.5 } else { 0.2 },
        ..ContinuationSettings::default()
    }
}

fn figures_dir() -> PathBuf {
    let dir = std::env::var_os("CTC_FIGURES_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join(format!("ctc-paper-{}", std::process::id())));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A model by snake name with its shipped default parameters (the registry), or, for a model
/// the registry does not know yet, its parameter file `models/NAME.toml`.
fn shipped(name: &str) -> (&'static dyn Model, Vec<f64>) {
    let model = ctc_models::by_name(name).expect("a shipped model");
    let registry = ctc::registry::Registry::shipped();
    let entry = registry.get(name).expect("registered");
    let set = entry
        .params(None, &[])
        .expect("its default parameters load");
    (model, set.values().to_vec())
}

/// The paper's experiment: from straight running (the origin), a steering-wheel pulse of
/// 0.2 rad for 0.5 s, then 60 s of free motion.
fn experiment(model: &dyn Model, p: &[f64], v: f64) -> Simulation {
    let pv = with_speed(model, p, v).unwrap();
    let x0 = vec![0.0; model.info().n()];
    let input = Input::SteerPulse {
        amp: 0.2,
        duration: 0.5,
    };
    let s = SimSettings {
        t_end: 60.0,
        ..SimSettings::default()
    };
    simulate(model, &pv, &x0, input, &s).unwrap()
}

#[test]
fn paper_experiments_diverge_above_the_linear_critical_speed() {
    let dir = figures_dir();
    for name in ["estm", "estm_printed"] {
        let (m, p) = shipped(name);
        let hopf = find_hopf(m, &p, &Default::default()).unwrap();
        // The paper's own linear critical speed (113.2 km/h) is below all three speeds, so
        // straight running is linearly unstable in each experiment; it cannot converge at
        // 35.0 m/s as Fig. 5(a) shows.
        assert!(hopf.speed < SPEEDS[0], "{name}: v_H = {}", hopf.speed);
        let sims: Vec<Simulation> = SPEEDS.iter().map(|&v| experiment(m, &p, v)).collect();
        for (v, sim) in SPEEDS.iter().zip(&sims) {
            eprintln!(
                "{name} at {v} m/s: {:?}, diverged at {:?} s, max |theta_h| {:.3} rad",
                sim.status, sim.diverged_at, sim.max_abs[2]
            );
            // Linear tyres: no bounded motion exists at these speeds (the cycle branch ends
            // below 32 m/s, see the continuation test below); the articulation runs away.
            assert_eq!(sim.status, Status::Diverged, "{name} at {v} m/s");
        }
        let refs: Vec<&Simulation> = sims.iter().collect();
        plot_phase_portraits(
            &refs,
            &default_phase_pairs(m),
            &dir.join(format!("{name}_phase.svg")),
        )
        .unwrap();
        plot_time_responses(
            &sims[1],
            &["theta_h", "dtheta_h", "vy1", "r1", "dphi1", "Fyh"],
            &dir.join(format!("{name}_time_40.9.svg")),
        )
        .unwrap();
    }
}

#[test]
fn estm_limit_cycles_exist_only_in_a_narrow_window_above_the_critical_speed() {
    let dir = figures_dir();
    let mut all = Vec::new();
    for name in ["estm", "estm_printed"] {
        let (m, p) = shipped(name);
        let c = cycles(m, &p, &branch_settings()).unwrap();
        let vmax = c.branch.iter().map(|b| b.speed).fold(f64::MIN, f64::max);
        let vmin = c.branch.iter().map(|b| b.speed).fold(f64::MAX, f64::min);
        eprintln!(
            "{name}: Hopf {:.4} m/s ({:?}, l1 = {:.3e} ± {:.1e}, {:.4} Hz); branch speeds [{vmin:.4}, {vmax:.4}] up to amplitude {:.3}; folds {:?}; stop: {}",
            c.hopf.speed,
            c.hopf.kind,
            c.hopf.first_lyapunov_coefficient,
            c.hopf.l1_error,
            c.hopf.frequency_hz,
            c.branch.last().unwrap().amplitude,
            c.folds(),
            c.stop
        );
        // Up to an articulation amplitude of 0.2 rad (0.5 rad with the figures; both far
        // beyond small angles) every cycle lies within 1 m/s of the critical speed; the
        // paper's 40.9 m/s is far outside.
        assert!(vmax < c.hopf.speed + 1.0 && vmin > c.hopf.speed - 1.0);
        for b in &c.branch {
            assert!(b.floquet.iter().any(|z| (z[0] - 1.0).hypot(z[1]) < 1e-6));
        }
        all.push((name, c));
    }
    let refs: Vec<(&str, &ctc::nonlinear::Cycles)> = all.iter().map(|(n, c)| (*n, c)).collect();
    plot_bifurcation(&refs, &dir.join("estm_bifurcation.svg")).unwrap();
}

/// Pacejka's statement on a system where it holds by construction: for the subcritical normal
/// form below the Hopf point, states inside the unstable cycle return to the origin and states
/// outside it run away.
#[test]
fn unstable_cycle_bounds_the_region_of_attraction_in_the_normal_form() {
    // ṙ = μr + r³ (μ = −0.1, a = 1): the unstable cycle r* = √0.1. Closed form:
    // r(t)⁻² = −1/μ + (r₀⁻² + 1/μ) e^{−2μt}; inside (r₀ < r*) it decays, outside it blows
    // up where r⁻² reaches 0: t* = ln((1/μ) / (r₀⁻² + 1/μ)) / (−2μ).
    let mu: f64 = -0.1;
    let p = [mu, 1.0, 1.0, 0.0];
    let r_star = (-mu).sqrt();
    let s = SimSettings {
        t_end: 60.0,
        ..SimSettings::default()
    };
    let r0 = 0.95 * r_star;
    let inside = simulate(&NormalForm, &p, &[r0, 0.0], Input::None, &s).unwrap();
    assert_eq!(inside.status, Status::Completed);
    let r_end = inside.y.last().unwrap().sqrt();
    let exact = (-1.0 / mu + (r0.powi(-2) + 1.0 / mu) * (-2.0 * mu * 60.0f64).exp()).powf(-0.5);
    assert!((r_end - exact).abs() < 1e-6 * exact, "{r_end} vs {exact}");
    assert!(r_end < 0.01 * r_star);
    let r0 = 1.05 * r_star;
    let outside = simulate(&NormalForm, &p, &[r0, 0.0], Input::None, &s).unwrap();
    assert_eq!(outside.status, Status::Diverged);
    let t_blow = (-1.0 / mu / (-1.0 / mu - r0.powi(-2))).ln() / (-2.0 * mu);
    let t = outside.diverged_at.unwrap();
    assert!((t - t_blow).abs() < 1e-3, "{t} vs {t_blow}");
}

/// The same on the ESTM with Magic Formula tyres: below the critical speed the unstable cycle
/// found by continuation separates returning from runaway motions.
#[test]
fn estm_mft_unstable_cycle_bounds_the_region_of_attraction() {
    let (m, p) = shipped("estm_mft");
    let dir = figures_dir();
    let c = cycles(m, &p, &branch_settings()).unwrap();
    eprintln!(
        "estm_mft: Hopf {:.4} m/s ({:?}, l1 = {:.3e}), stop: {}",
        c.hopf.speed, c.hopf.kind, c.hopf.first_lyapunov_coefficient, c.stop
    );
    for b in c.branch.iter().step_by(4) {
        eprintln!(
            "  v = {:.3} m/s ({:.1} km/h): theta_h amplitude {:.4} rad, T = {:.3} s, stable {}",
            b.speed,
            3.6 * b.speed,
            b.amplitude,
            b.period,
            b.stable.map_or("undecided".into(), |s| s.to_string())
        );
    }
    plot_bifurcation(&[("estm_mft", &c)], &dir.join("estm_mft_bifurcation.svg")).unwrap();
    // Pick the first unstable orbit below 29 m/s and start just inside and outside it.
    let k = c
        .branch
        .iter()
        .position(|b| b.speed < 29.0 && b.stable == Some(false))
        .expect("an unstable cycle below 29 m/s");
    let orbit = &c.orbits[k];
    let pv = with_speed(m, &p, orbit.speed.unwrap()).unwrap();
    let s = SimSettings {
        t_end: 60.0,
        ..SimSettings::default()
    };
    let run = |scale: f64| {
        let x0: Vec<f64> = orbit.x0.iter().map(|v| scale * v).collect();
        simulate(m, &pv, &x0, Input::None, &s).unwrap()
    };
    let inside = run(0.9);
    let outside = run(1.1);
    let th = |sim: &Simulation| sim.series("theta_h").unwrap().last().copied().unwrap();
    eprintln!(
        "  at {:.3} m/s: 0.9 x orbit -> {:?} (final theta_h {:.2e}); 1.1 x orbit -> {:?} at {:?} s",
        orbit.speed.unwrap(),
        inside.status,
        th(&inside),
        outside.status,
        outside.diverged_at
    );
    assert_eq!(inside.status, Status::Completed);
    assert!(th(&inside).abs() < 0.1 * c.branch[k].amplitude);
    assert!(outside.status == Status::Diverged || outside.max_abs[2] > 2.0 * c.branch[k].amplitude);
    let sims: Vec<Simulation> = SPEEDS.iter().map(|&v| experiment(m, &p, v)).collect();
    for (v, sim) in SPEEDS.iter().zip(&sims) {
        eprintln!(
            "estm_mft at {v} m/s: {:?}, diverged at {:?} s, max |theta_h| {:.3} rad",
            sim.status, sim.diverged_at, sim.max_abs[2]
        );
    }
    let refs: Vec<&Simulation> = sims.iter().collect();
    plot_phase_portraits(
        &refs,
        &default_phase_pairs(m),
        &dir.join("estm_mft_phase.svg"),
    )
    .unwrap();
    let x0 = initial_state(m, &[]).unwrap();
    assert_eq!(x0.len(), m.info().n());
}
