//! `Model::nonlinear_reads` of every generated model keeps its promise: where it says the
//! remainder `V(x, u; p)` does not read parameter `k`, changing `p[k]` (to other values, zero,
//! a huge value, a negative one) leaves `V` unchanged bit for bit at seeded random states and
//! inputs; and where it says `V` reads `k`, some change of `p[k]` does change `V` (the list is
//! not padded). The speed sweeps rely on the first half: they check the equilibrium
//! `V(0, 0) = 0` once when `V` does not read the speed.

use ctc_runtime::Model;
use ctc_test_support::Rng;

/// The default parameters of the shipped model `name`, in the model's order.
fn default_params(name: &str, model: &dyn Model) -> Vec<f64> {
    let text = ctc_models::default_params(name).unwrap_or_else(|| panic!("{name}: no parameters"));
    let pairs = ctc_test_support::text_pairs(text, &format!("the default parameters of `{name}`"));
    ctc_test_support::in_order(&pairs, model.info().params.iter().map(|p| p.name))
}

/// `V(x, u; p)` as bits.
fn remainder(model: &dyn Model, x: &[f64], u: &[f64], p: &[f64]) -> Vec<u64> {
    let mut out = vec![0.0; x.len()];
    model.nonlinear(x, u, p, &mut out);
    out.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn nonlinear_reads_is_exactly_the_parameters_the_remainder_depends_on() {
    let mut rng = Rng(0x4ead_5eed);
    let mut unread_speeds = 0;
    assert!(ctc_models::MODELS.len() >= 10, "every shipped model");
    for &(name, model) in ctc_models::MODELS {
        let info = model.info();
        let p = default_params(name, model);
        let (n, nu) = (info.n(), info.nu());
        let points: Vec<(Vec<f64>, Vec<f64>)> = (0..8)
            .map(|k| {
                let scale = if k % 2 == 0 { 0.05 } else { 1.5 };
                let x = (0..n).map(|_| rng.uniform(-scale, scale)).collect();
                let u = (0..nu).map(|_| rng.uniform(-0.1, 0.1)).collect();
                (x, u)
            })
            .collect();
        for (k, param) in info.params.iter().enumerate() {
            let reads = model.nonlinear_reads(k);
            let mut changed = false;
            for value in [p[k] * 1.37 + 0.5, 0.0, 1e6, -p[k] - 1.0] {
                let mut q = p.clone();
                q[k] = value;
                for (x, u) in &points {
                    let (a, b) = (remainder(model, x, u, &p), remainder(model, x, u, &q));
                    if !reads {
                        assert_eq!(a, b, "{name}: V changed with `{}` = {value}", param.name);
                    }
                    changed |= a != b;
                }
            }
            if reads {
                assert!(
                    changed,
                    "{name}: says V reads `{}`, which never changes it",
                    param.name
                );
            }
            if info.speed_index() == Some(k) && !reads {
                unread_speeds += 1;
            }
        }
        assert!(
            !model.nonlinear_reads(info.params.len()),
            "{name}: an index past the end"
        );
    }
    // The ESTM family's dampers act on roll rates, not the speed: the sweeps' one-check case.
    assert!(
        unread_speeds >= 4,
        "only {unread_speeds} models whose V ignores the speed"
    );
}
