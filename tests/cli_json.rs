//! End-to-end tests of the `ctc` binary's JSON output: the shape of every command's document,
//! and its physics checked against identities and an independent eigenvalue computation
//! (nalgebra's Schur form of the generated models' Jacobians), never against numbers copied
//! from the program's own output.

mod cli_support;

use std::f64::consts::PI;

use cli_support::{ctc, defaults, eigenvalues, jacobian, json, max_real};
use serde_json::Value;

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn models_lists_every_shipped_model_with_its_metadata() {
    let v = json(&["models", "--json"]);
    let list = v.as_array().unwrap();
    for m in ctc_models::MODELS {
        let entry = list.iter().find(|e| e["name"] == m.0).expect("listed");
        let info = m.1.info();
        assert_eq!(entry["states"].as_array().unwrap().len(), info.n());
        assert_eq!(entry["speed_param"].as_str(), info.speed);
        assert_eq!(entry["params"].as_array().unwrap().len(), info.np());
    }
    // The table form names them too, one line each plus a header.
    let r = ctc(&["models"]);
    assert_eq!(r.code, 0);
    assert_eq!(r.stdout.lines().count(), ctc_models::MODELS.len() + 1);
}

#[test]
fn params_prints_a_file_that_loads_back_to_the_defaults() {
    for (name, model) in ctc_models::MODELS {
        let r = ctc(&["params", name]);
        assert_eq!(r.code, 0, "{name}: {}", r.stderr);
        let p =
            ctc::params::ParamSet::parse(*model, name, &r.stdout, ctc::params::Origin::Override)
                .unwrap();
        assert_eq!(p.values(), defaults(name).1.as_slice(), "{name}");
    }
}

#[test]
fn analyze_json_has_the_documented_shape_and_consistent_eigenvalues() {
    let v = json(&["analyze", "--speeds", "10:60:26", "--json"]);
    assert_eq!(v["model"], "estm");
    assert_eq!(v["speed_param"], "vx");
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 26);
    let (model, p) = defaults("estm");
    for (k, pt) in points.iter().enumerate() {
        let speed = f(&pt["speed"]);
        assert!((speed - (10.0 + 2.0 * k as f64)).abs() < 1e-9);
        let eig = pt["eigenvalues"].as_array().unwrap();
        assert_eq!(eig.len(), 8);
        // Trace identity: Σ λ = tr J, and the eigenvalues come in conjugate pairs (Σ Im = 0).
        let j = jacobian(model, &p, speed);
        let (sum_re, sum_im) = eig
            .iter()
            .fold((0.0, 0.0), |(a, b), e| (a + f(&e[0]), b + f(&e[1])));
        let scale = j.abs().max();
        assert!(
            (sum_re - j.trace()).abs() < 1e-9 * scale * 8.0,
            "{speed}: {sum_re} vs {}",
            j.trace()
        );
        assert!(sum_im.abs() < 1e-9 * scale * 8.0);
        // The same spectrum as the independent method.
        let mut mine: Vec<(f64, f64)> = eig.iter().map(|e| (f(&e[0]), f(&e[1]))).collect();
        let mut theirs: Vec<(f64, f64)> = eigenvalues(&j).iter().map(|l| (l.re, l.im)).collect();
        for s in [&mut mine, &mut theirs] {
            s.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        }
        for (a, b) in mine.iter().zip(&theirs) {
            let tol = 1e-7 * scale;
            assert!(
                (a.0 - b.0).abs() < tol && (a.1 - b.1).abs() < tol,
                "{speed}: {a:?} vs {b:?}"
            );
        }
        // Modes: one per real eigenvalue or complex pair, with f = Im/2π and ζ = -Re/|λ|.
        let modes = pt["modes"].as_array().unwrap();
        let complex = mine.iter().filter(|e| e.1 > 0.0).count();
        let real = mine.iter().filter(|e| e.1 == 0.0).count();
        assert_eq!(modes.len(), complex + real);
        for m in modes {
            let (re, im) = (f(&m["re"]), f(&m["im"]));
            assert!(im >= 0.0);
            assert!((f(&m["frequency_hz"]) - im / (2.0 * PI)).abs() < 1e-12 * (1.0 + im));
            let zeta = -re / re.hypot(im);
            assert!((f(&m["damping_ratio"]) - zeta).abs() < 1e-12);
            assert!(
                ["yaw", "roll"].contains(&m["label"].as_str().unwrap()),
                "{m}"
            );
        }
    }
    // The critical speed is the first crossing, oscillatory, inside the range, and the
    // independent spectrum is stable just below it and unstable just above.
    let crossings = v["crossings"].as_array().unwrap();
    assert!(!crossings.is_empty());
    assert_eq!(v["critical"], crossings[0]);
    let vc = f(&v["critical"]["speed"]);
    assert!(vc > 10.0 && vc < 60.0);
    assert_eq!(v["critical"]["kind"], "oscillatory");
    assert!(max_real(model, &p, 0.99 * vc) < 0.0);
    assert!(max_real(model, &p, 1.01 * vc) > 0.0);
    // Routh–Hurwitz agrees with the eigenvalues wherever the program checked.
    for h in v["hurwitz"].as_array().unwrap() {
        assert_eq!(h["agree"], true, "{h}");
        let stable = max_real(model, &p, f(&h["speed"])) < 0.0;
        assert_eq!(h["eigen_stable"], stable);
    }
}

#[test]
fn critical_json_crossings_are_real_stability_changes() {
    for name in ["estm", "estm_printed", "pacejka_stm"] {
        let v = json(&["critical", name, "--json"]);
        assert_eq!(v["model"], name);
        let (model, p) = defaults(name);
        assert_eq!(v["speed_param"].as_str(), model.info().speed);
        let crossings = v["crossings"].as_array().unwrap();
        assert!(!crossings.is_empty(), "{name}");
        assert_eq!(
            v["critical"], crossings[0],
            "{name}: stable at the low end, so the first"
        );
        assert_eq!(v["stable_at_min"], true);
        let mut last = 0.0;
        for c in crossings {
            let speed = f(&c["speed"]);
            assert!(speed > last, "{name}: crossings by increasing speed");
            last = speed;
            assert!((f(&c["speed_kmh"]) - 3.6 * speed).abs() < 1e-9 * speed);
            let kind = c["kind"].as_str().unwrap();
            assert!(["oscillatory", "divergent"].contains(&kind));
            // At the crossing the independent spectrum has an eigenvalue on the imaginary axis
            // at the reported frequency (0 for a divergent crossing).
            let j = jacobian(model, &p, speed);
            let w = 2.0 * PI * f(&c["frequency_hz"]);
            let scale = j.abs().max();
            let hit = eigenvalues(&j)
                .iter()
                .any(|l| l.re.abs() < 1e-6 * scale && (l.im.abs() - w).abs() < 1e-6 * scale);
            assert!(hit, "{name}: no eigenvalue at ±{w}i at {speed} m/s");
            if kind == "divergent" {
                assert_eq!(f(&c["frequency_hz"]), 0.0);
            }
        }
        let vc = f(&v["critical"]["speed"]);
        assert!(vc > 0.0);
        assert!(max_real(model, &p, 0.99 * vc) < 0.0 && max_real(model, &p, 1.01 * vc) > 0.0);
    }
    // The ESTM loses stability by snaking.
    let v = json(&["critical", "--json"]);
    assert_eq!(v["critical"]["kind"], "oscillatory");
}

#[test]
fn critical_json_is_null_when_stable_throughout() {
    // Exercise 1.4's trailer with g = f and no yaw spring/damper is stable at every speed when
    // 0 < C < cy f (docs/trailer_ex14.md); the defaults satisfy it.
    let v = json(&["critical", "trailer_ex14", "--range", "1:60", "--json"]);
    assert_eq!(v["crossings"].as_array().unwrap().len(), 0);
    assert!(v["critical"].is_null());
    assert_eq!(v["stable_at_min"], true);
    assert_eq!(v["range"], serde_json::json!([1.0, 60.0]));
}

#[test]
fn sweep_json_follows_the_parameter_and_rises_with_drawbar_length() {
    let v = json(&["sweep", "--param", "lh2", "--values", "3:7:5", "--json"]);
    assert_eq!(
        (v["model"].as_str(), v["param"].as_str()),
        (Some("estm"), Some("lh2"))
    );
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 5);
    let (model, mut p) = defaults("estm");
    let i = model.info().param_index("lh2").unwrap();
    let mut last = 0.0;
    for (k, pt) in points.iter().enumerate() {
        let value = f(&pt["value"]);
        assert!((value - (3.0 + k as f64)).abs() < 1e-12);
        let c = &pt["critical"];
        let vc = f(&c["speed"]);
        // Zhang et al., Fig. 4: the critical speed rises with the drawbar length.
        assert!(vc > last, "not increasing at lh2 = {value}");
        last = vc;
        p[i] = value;
        assert!(max_real(model, &p, 0.99 * vc) < 0.0 && max_real(model, &p, 1.01 * vc) > 0.0);
    }
}

#[test]
fn map_json_regions_agree_with_the_margin_and_the_independent_spectrum() {
    let v = json(&[
        "map",
        "pacejka_stm",
        "--x",
        "C3:10000:100000:7",
        "--y",
        "V:2:40:6",
        "--variant",
        "f=2.0",
        "--json",
    ]);
    assert_eq!(v["x"]["param"], "C3");
    assert_eq!(v["y"]["param"], "V");
    let xs: Vec<f64> = v["x"]["values"].as_array().unwrap().iter().map(f).collect();
    let ys: Vec<f64> = v["y"]["values"].as_array().unwrap().iter().map(f).collect();
    assert_eq!((xs.len(), ys.len()), (7, 6));
    let (model, p) = defaults("pacejka_stm");
    let ic3 = model.info().param_index("C3").unwrap();
    let maps = std::iter::once((v["regions"].clone(), v["max_real"].clone(), p.clone())).chain(
        v["variants"].as_array().unwrap().iter().map(|var| {
            assert_eq!(var["label"], "f=2.0");
            let mut q = p.clone();
            q[model.info().param_index("f").unwrap()] = 2.0;
            (var["regions"].clone(), var["max_real"].clone(), q)
        }),
    );
    let mut count = 0;
    for (regions, margins, q) in maps {
        count += 1;
        let regions = regions.as_array().unwrap();
        assert_eq!(regions.len(), ys.len());
        for (iy, row) in regions.iter().enumerate() {
            let row = row.as_array().unwrap();
            assert_eq!(row.len(), xs.len());
            for (ix, r) in row.iter().enumerate() {
                let r = r.as_str().unwrap();
                assert!(
                    [
                        "stable",
                        "oscillatory",
                        "divergent",
                        "oscillatory_divergent"
                    ]
                    .contains(&r)
                );
                let m = f(&margins[iy][ix]);
                assert_eq!(r == "stable", m < 0.0, "region {r} vs margin {m}");
                let mut qq = q.clone();
                qq[ic3] = xs[ix];
                let independent = max_real(model, &qq, ys[iy]);
                assert!(
                    (independent - m).abs() < 1e-7 * (1.0 + m.abs()),
                    "{independent} vs {m}"
                );
            }
        }
    }
    assert_eq!(count, 2);
}

#[test]
fn speed_may_be_either_map_axis() {
    let a = json(&[
        "map",
        "pacejka_stm",
        "--x",
        "V:5:30:4",
        "--y",
        "C3:20000:80000:3",
        "--json",
    ]);
    let b = json(&[
        "map",
        "pacejka_stm",
        "--x",
        "C3:20000:80000:3",
        "--y",
        "V:5:30:4",
        "--json",
    ]);
    // The same cells, transposed.
    for iy in 0..3 {
        for ix in 0..4 {
            assert_eq!(a["regions"][iy][ix], b["regions"][ix][iy]);
        }
    }
}

#[test]
fn analyze_speeds_27_27_1_gives_that_single_point() {
    // Guards issue 10: a single speed (`--speeds 27:27:1`, `--speed 27`) was refused ("FROM
    // must be below TO", "N must be an integer from 2"); it is the analysis at that speed.
    let a = json(&["analyze", "estm", "--speeds", "27:27:1", "--json"]);
    let b = json(&["analyze", "estm", "--speed", "27", "--json"]);
    assert_eq!(a, b);
    let points = a["points"].as_array().unwrap();
    assert_eq!(points.len(), 1);
    assert_eq!(f(&points[0]["speed"]), 27.0);
    assert!(!points[0]["modes"].as_array().unwrap().is_empty());
    assert_eq!(a["crossings"].as_array().unwrap().len(), 0);
    assert_eq!(a["stable_at_min"], points[0]["stable"]);
    assert!(
        a["hurwitz"]
            .as_array()
            .unwrap()
            .iter()
            .all(|h| h["agree"] == true)
    );
    let bad = cli_support::ctc(&["analyze", "estm", "--speeds", "27:28:1"]);
    assert_eq!(bad.code, 2);
    assert!(bad.stderr.contains("needs FROM = TO"), "{}", bad.stderr);
}

#[test]
fn generate_json_names_the_files_it_wrote() {
    // Guards `ctc generate --json` (docs/json.md): the model, the language, the directory and
    // the files, which exist; a bad model is still one line on stderr, exit 2, nothing on
    // stdout and no directory.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rs");
    let out_s = out.to_str().unwrap();
    let v = json(&[
        "generate",
        "pacejka_stm",
        "--lang",
        "rust",
        "--out",
        out_s,
        "--json",
    ]);
    assert_eq!(v["model"], "pacejka_stm");
    assert_eq!(v["lang"], "rust");
    assert_eq!(v["files"], serde_json::json!(["pacejka_stm.rs"]));
    let written = std::path::Path::new(v["out"].as_str().unwrap());
    assert!(written.join("pacejka_stm.rs").is_file(), "{v}");
    let bad = dir.path().join("bad");
    let line = cli_support::bad_input(&[
        "generate",
        "pacejka_stn",
        "--lang",
        "c",
        "--out",
        bad.to_str().unwrap(),
        "--json",
    ]);
    assert!(line.contains("pacejka_stn"), "{line}");
    assert!(!bad.exists());
}
