//! The fast first critical speed against the eigenvalue path ([`super::super::critical_speeds`]):
//! every shipped model and 500 seeded random ESTM parameter sets, with the number of samples
//! the fast path solved itself (the rest fell back, which agrees by construction).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::linear::critical_speeds;
use crate::registry::Registry;

/// The relative agreement the issue asks for.
const AGREE: f64 = 1e-9;

/// Compares one parameter set; returns whether the fast path solved it.
fn compare(model: &dyn Model, p: &[f64], settings: &CriticalSettings, what: &str) -> bool {
    let want = critical_speeds(model, p, settings).map(|c| c.first().cloned());
    let mut fast = FastCritical::new(model, p, settings).expect("the nominal set is valid");
    let got = fast.first();
    match (got, want) {
        (Ok(Some(g)), Ok(Some(w))) => {
            let rel = (g.speed - w.speed).abs() / w.speed;
            assert!(
                rel <= AGREE,
                "{what}: speed {} vs {} ({rel:e})",
                g.speed,
                w.speed
            );
            assert_eq!(g.kind, w.kind, "{what}");
            assert_eq!(g.direction, w.direction, "{what}");
            assert_eq!(g.label, w.label, "{what}");
            let scale = w.eigenvalue[1].abs().max(1.0);
            assert!(
                (g.eigenvalue[1] - w.eigenvalue[1]).abs() <= 1e-6 * scale,
                "{what}: {g:?} vs {w:?}"
            );
            assert!(
                (g.frequency_hz - w.frequency_hz).abs() <= 1e-6 * w.frequency_hz.max(1.0),
                "{what}"
            );
        }
        (Ok(None), Ok(None)) => {}
        (Err(g), Err(w)) => assert_eq!(g, w, "{what}"),
        (g, w) => panic!("{what}: fast {g:?}, eigenvalue path {w:?}"),
    }
    fast.stats.fast == 1
}

#[test]
fn fast_first_crossing_equals_the_eigenvalue_path_on_every_shipped_model() {
    let registry = Registry::shipped();
    let settings = CriticalSettings::default();
    let mut solved = Vec::new();
    for entry in registry.entries() {
        let Ok(set) = entry.params(None, &[]) else {
            continue;
        };
        if entry.model.info().speed_index().is_none() {
            continue;
        }
        if compare(entry.model, set.values(), &settings, entry.name) {
            solved.push(entry.name);
        }
    }
    eprintln!("solved by the Hurwitz scan: {solved:?}");
    assert!(solved.contains(&"estm"), "{solved:?}");
}

#[test]
fn fast_first_crossing_equals_the_eigenvalue_path_on_500_random_estm_sets() {
    // Guards the fast path of `ctc robust`: 500 parameter sets of the ESTM with every
    // parameter but the dampers' shape factors (at their bound 1) drawn ±10 % (seeded), each compared to
    // `critical_speeds(..).first()`. Counts how many the fast path solved itself.
    let registry = Registry::shipped();
    let entry = registry.get("estm").expect("estm");
    let nominal = entry.params(None, &[]).expect("defaults").values().to_vec();
    let info = entry.model.info();
    let speed = info.speed_index().unwrap();
    let settings = CriticalSettings::default();
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let (mut fast, mut total) = (0, 0);
    for s in 0..500 {
        let mut p = nominal.clone();
        for (k, x) in p.iter_mut().enumerate() {
            if k != speed && *x != 0.0 && !info.params[k].name.ends_with("_C") {
                *x *= 1.0 + rng.random_range(-0.1..0.1);
            }
        }
        if entry.model.validate(&p).is_err() {
            continue;
        }
        total += 1;
        if compare(entry.model, &p, &settings, &format!("sample {s}")) {
            fast += 1;
        }
    }
    eprintln!("{fast} of {total} valid samples solved by the Hurwitz scan");
    assert!(total >= 400, "{total}");
    assert!(fast * 10 >= total * 9, "{fast} of {total}");
}
