//! The road train (`models/road_train.ctc`, one indexed template) at N = 1 trailer is Pacejka's
//! car-caravan `pacejka_stm` under the mapping a = lf1, b = lr1, h = lrh1, f = lfh2,
//! g = lfh2 + lr2, C1 = Cf1, C2 = Cr1, C3 = Cr2 (no trailer front axle): the same eigenvalues
//! at many speeds. The N = 1 instance is made from the shipped source by overriding its
//! `const N` (codegen's `derive_source_with`), not by a copy of the file.

use codegen::tape::RuntimeModel;
use ctc_runtime::Model;

fn road_train(n: usize) -> RuntimeModel {
    let path = verify::models_dir().join("road_train.ctc");
    let src = std::fs::read_to_string(&path).expect("road_train.ctc");
    RuntimeModel::from_source_with(&src, &path, &[("N".into(), n as f64)])
        .unwrap_or_else(|d| panic!("{d}"))
}

fn sorted_eigenvalues(model: &dyn Model, p: &[f64], v: f64) -> Vec<(f64, f64)> {
    let j = ctc::linear::jacobian(model, p, v).expect("jacobian");
    let mut e: Vec<(f64, f64)> = ctc::linear::eigenvalues(&j)
        .expect("eigenvalues")
        .iter()
        .map(|l| (l.re, l.im))
        .collect();
    e.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    e
}

/// Guards the indexed template's kinematics and hitch forces: at N = 1 it is `pacejka_stm`
/// (eigenvalues within 1e-10 of their size at 60 speeds from 1 to 60 m/s).
#[test]
fn road_train_with_one_trailer_equals_pacejka_stm() {
    let stm = ctc_models::by_name("pacejka_stm").expect("pacejka_stm");
    let info = stm.info();
    // Distinct values, so that a swapped parameter shows.
    let (m, i, a, b, c1, c2, mc, ic, h, f, g, c3) = (
        1500.0, 2250.0, 1.2, 1.4, 80e3, 75e3, 1200.0, 2700.0, 2.0, 1.7, 2.1, 60e3,
    );
    let mut ps = vec![0.0; info.np()];
    for (name, v) in [
        ("m", m),
        ("I", i),
        ("a", a),
        ("b", b),
        ("C1", c1),
        ("C2", c2),
        ("mc", mc),
        ("Ic", ic),
        ("h", h),
        ("f", f),
        ("g", g),
        ("C3", c3),
        ("V", 20.0),
    ] {
        ps[info.param_index(name).expect(name)] = v;
    }
    let rt = road_train(1);
    let rinfo = rt.info();
    assert_eq!(rinfo.n(), 4);
    assert_eq!(
        rinfo.ny(),
        1,
        "the hitch force Fh2 is the one eliminated unknown"
    );
    let mut pr = vec![0.0; rinfo.np()];
    for (name, v) in [
        ("m1", m),
        ("I1", i),
        ("lf1", a),
        ("lr1", b),
        ("Cf1", c1),
        ("Cr1", c2),
        ("m2", mc),
        ("I2", ic),
        ("lrh1", h),
        ("lfh2", f),
        ("lr2", g - f),
        ("Cr2", c3),
        ("V", 20.0),
    ] {
        pr[rinfo.param_index(name).expect(name)] = v;
    }
    for k in 1..=60 {
        let v = f64::from(k);
        let want = sorted_eigenvalues(stm, &ps, v);
        let got = sorted_eigenvalues(&rt, &pr, v);
        let scale = want.iter().map(|l| l.0.hypot(l.1)).fold(1.0, f64::max);
        for (x, y) in got.iter().zip(&want) {
            assert!(
                (x.0 - y.0).abs() <= 1e-10 * scale && (x.1 - y.1).abs() <= 1e-10 * scale,
                "V = {v}: road_train {x:?} vs pacejka_stm {y:?}"
            );
        }
    }
}

/// Guards the template at other sizes: N trailers give 2N + 2 states and N hitch forces.
#[test]
fn road_train_instantiates_at_any_size() {
    for n in [1, 2, 3, 5] {
        let rt = road_train(n);
        assert_eq!(rt.info().n(), 2 * n + 2, "N = {n}");
        assert_eq!(rt.info().ny(), n, "N = {n}");
    }
}
