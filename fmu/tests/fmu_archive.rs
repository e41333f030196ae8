//! The FMUs of every shipped model (FMI 2 and 3): the archive's layout, a well-formed
//! `modelDescription.xml` with one variable per state, derivative, input, output and
//! parameter, and the compiled binary loaded with `dlopen`: its derivatives equal the
//! generated Rust's `Model::rhs` and its directional derivatives the generated Jacobians
//! `∂f/∂x`, `∂f/∂u` (1e-12 relative), at seeded states and inputs.

use std::ffi::{CString, c_char, c_int, c_uint, c_void};
use std::io::Read as _;
use std::path::{Path, PathBuf};

use codegen::derive::System;
use ctc_fmu::{FmiVersion, FmuOptions, Kind};
use quick_xml::events::Event;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace")
        .to_path_buf()
}

fn derive_file(path: &Path) -> System {
    let ts = codegen::generate::read_tokens(path).expect("read model");
    let dir = path.parent().expect("dir").to_path_buf();
    let mut resolve = codegen::generate::file_resolver(dir);
    codegen::derive_source(ts, &mut resolve).expect("the model derives")
}

/// The pairs of the parameter file `models/<name>`.
fn params_file(name: &str) -> Vec<(String, f64)> {
    ctc_test_support::param_pairs(ctc_test_support::models_dir().join(name))
}

/// The shipped models and their parameter files.
const MODELS: &[(&str, &str)] = &[
    ("estm", "estm.toml"),
    ("estm_mft", "estm_mft.toml"),
    ("estm_printed", "estm.toml"),
    ("pacejka_stm", "pacejka_stm.toml"),
    ("trailer_ex14", "trailer_ex14.toml"),
];

struct Built {
    sys: System,
    defaults: Vec<(String, f64)>,
    files: Vec<(String, Vec<u8>)>,
}

fn build(model: &str, params: &str, fmi: FmiVersion) -> Built {
    let sys = derive_file(&root().join("models").join(format!("{model}.ctc")));
    let defaults = params_file(params);
    let opts = FmuOptions {
        fmi,
        kind: Kind::Both,
        source_name: format!("models/{model}.ctc"),
        command: "fmu_archive test".into(),
        cc: None,
        binary: true,
    };
    let fmu = ctc_fmu::build(&sys, &defaults, &opts).expect("the FMU builds");
    assert_eq!(fmu.identifier, model);
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(fmu.archive)).expect("a zip");
    let files = (0..zip.len())
        .map(|i| {
            let mut f = zip.by_index(i).expect("entry");
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).expect("read entry");
            (f.name().expect("entry name").into_owned(), bytes)
        })
        .collect();
    Built {
        sys,
        defaults,
        files,
    }
}

fn file<'a>(b: &'a Built, name: &str) -> &'a [u8] {
    &b.files
        .iter()
        .find(|f| f.0 == name)
        .unwrap_or_else(|| panic!("{name} in the archive"))
        .1
}

/// Parses the XML (it must be well-formed) and returns the root's attributes and the number
/// of elements of each name.
fn read_xml(
    text: &[u8],
) -> (
    Vec<(String, String)>,
    std::collections::BTreeMap<String, usize>,
) {
    let mut reader = quick_xml::Reader::from_reader(text);
    let mut buf = Vec::new();
    let mut root = None;
    let mut counts = std::collections::BTreeMap::new();
    let mut depth = 0i32;
    loop {
        match reader.read_event_into(&mut buf).expect("well-formed XML") {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e) if root.is_none() => {
                root = Some(
                    e.attributes()
                        .map(|a| {
                            let a = a.expect("attribute");
                            (
                                a.key.as_ref().to_owned(),
                                a.normalized_value(quick_xml::XmlVersion::Explicit1_0)
                                    .expect("value")
                                    .into_owned(),
                            )
                        })
                        .collect(),
                );
                depth += 1;
            }
            Event::Start(e) => {
                *counts.entry(e.name().as_ref().to_owned()).or_insert(0) += 1;
                depth += 1;
            }
            Event::Empty(e) => {
                *counts.entry(e.name().as_ref().to_owned()).or_insert(0) += 1;
            }
            Event::End(_) => depth -= 1,
            _ => {}
        }
        buf.clear();
    }
    assert_eq!(depth, 0, "every element closed");
    (root.expect("a root element"), counts)
}

#[test]
fn every_shipped_model_has_an_fmu_with_the_standard_layout_and_well_formed_xml() {
    for fmi in [FmiVersion::Fmi2, FmiVersion::Fmi3] {
        for &(model, params) in MODELS {
            let b = build(model, params, fmi);
            let names: Vec<&str> = b.files.iter().map(|f| f.0.as_str()).collect();
            let platform = fmi.platform_dir();
            let glue = if fmi == FmiVersion::Fmi2 {
                "sources/fmi2_glue.c"
            } else {
                "sources/fmi3_glue.c"
            };
            for want in [
                "modelDescription.xml".to_owned(),
                format!("sources/{model}.h"),
                format!("sources/{model}.c"),
                "sources/ctc_fmu_model.h".into(),
                "sources/ctc_fmu_core.h".into(),
                glue.into(),
                format!("binaries/{platform}/{model}.so"),
            ] {
                assert!(
                    names.contains(&want.as_str()),
                    "{model}: {want} in {names:?}"
                );
            }
            assert_eq!(
                names.contains(&"sources/buildDescription.xml"),
                fmi == FmiVersion::Fmi3,
                "{model}: buildDescription.xml is FMI 3's"
            );
            assert!(names.iter().all(|n| !n.contains('\\')));
            let (root, counts) = read_xml(file(&b, "modelDescription.xml"));
            let attr = |k: &str| root.iter().find(|a| a.0 == k).map(|a| a.1.as_str());
            let l = &b.sys.lowered;
            let (n, nu, ny, np) = (
                l.states.len(),
                l.inputs.len(),
                // The outputs after the states: the unknowns, then the named outputs.
                l.def.unknowns.len() + l.def.outputs.len(),
                l.params.len(),
            );
            match fmi {
                FmiVersion::Fmi2 => {
                    assert_eq!(attr("fmiVersion"), Some("2.0"));
                    assert_eq!(
                        counts.get("ScalarVariable").copied(),
                        Some(2 * n + nu + ny + np),
                        "{model}"
                    );
                    assert_eq!(counts.get("ModelExchange"), Some(&1));
                    assert_eq!(counts.get("CoSimulation"), Some(&1));
                    // Outputs (n + ny), derivatives (n), initial unknowns (n + ny).
                    assert_eq!(counts.get("Unknown").copied(), Some(3 * n + 2 * ny));
                }
                FmiVersion::Fmi3 => {
                    assert_eq!(attr("fmiVersion"), Some("3.0"));
                    assert_eq!(
                        counts.get("Float64").copied(),
                        Some(2 * n + nu + ny + np + 1),
                        "{model}: the variables and the time"
                    );
                    assert_eq!(counts.get("ContinuousStateDerivative").copied(), Some(n));
                    assert_eq!(counts.get("Output").copied(), Some(n + ny));
                    read_xml(file(&b, "sources/buildDescription.xml"));
                }
            }
        }
    }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

/// One loaded FMU's binary, with the functions the test calls.
struct Loaded {
    _dir: tempfile::TempDir,
    lib: libloading::Library,
    fmi: FmiVersion,
    token: CString,
}

type Inst = *mut c_void;

impl Loaded {
    fn open(b: &Built, model: &str, fmi: FmiVersion) -> Self {
        let dir = tempfile::tempdir().expect("tempdir");
        let so = dir.path().join(format!("{model}.so"));
        std::fs::write(
            &so,
            file(b, &format!("binaries/{}/{model}.so", fmi.platform_dir())),
        )
        .expect("write the binary");
        // SAFETY: the library is the FMU's own binary, just compiled; loading runs no
        // initialisers beyond the C runtime's.
        let lib = unsafe { libloading::Library::new(&so) }.expect("dlopen the FMU's binary");
        let (root, _) = read_xml(file(b, "modelDescription.xml"));
        let key = if fmi == FmiVersion::Fmi2 {
            "guid"
        } else {
            "instantiationToken"
        };
        let token = root.into_iter().find(|a| a.0 == key).expect("token").1;
        Loaded {
            _dir: dir,
            lib,
            fmi,
            token: CString::new(token).expect("token"),
        }
    }

    /// A Model Exchange instance (no callbacks: the glue then uses calloc and logs nothing).
    fn instantiate(&self) -> Inst {
        let c = self.try_instantiate();
        assert!(!c.is_null(), "instantiated");
        c
    }

    /// [`Loaded::instantiate`], null on failure.
    fn try_instantiate(&self) -> Inst {
        let name = c"test".as_ptr();
        let res = c"".as_ptr();
        // SAFETY: the signatures are the standard's; the strings outlive the call.
        unsafe {
            match self.fmi {
                FmiVersion::Fmi2 => {
                    let f: libloading::Symbol<
                        unsafe extern "C" fn(
                            *const c_char,
                            c_int,
                            *const c_char,
                            *const c_char,
                            *const c_void,
                            c_int,
                            c_int,
                        ) -> Inst,
                    > = self.lib.get(b"fmi2Instantiate").expect("fmi2Instantiate");
                    f(name, 0, self.token.as_ptr(), res, std::ptr::null(), 0, 0)
                }
                FmiVersion::Fmi3 => {
                    let f: libloading::Symbol<
                        unsafe extern "C" fn(
                            *const c_char,
                            *const c_char,
                            *const c_char,
                            bool,
                            bool,
                            *mut c_void,
                            *const c_void,
                        ) -> Inst,
                    > = self
                        .lib
                        .get(b"fmi3InstantiateModelExchange")
                        .expect("fmi3InstantiateModelExchange");
                    f(
                        name,
                        self.token.as_ptr(),
                        res,
                        false,
                        false,
                        std::ptr::null_mut(),
                        std::ptr::null(),
                    )
                }
            }
        }
    }

    fn call0(&self, c: Inst, name: &str) -> c_int {
        let full = format!("fmi{}{name}", self.fmi.major());
        // SAFETY: `name` is a function `(instance) -> status` of the standard.
        unsafe {
            let f: libloading::Symbol<unsafe extern "C" fn(Inst) -> c_int> =
                self.lib.get(full.as_bytes()).expect("function");
            f(c)
        }
    }

    fn set_real(&self, c: Inst, vr: &[c_uint], v: &[f64]) -> c_int {
        let name: &[u8] = match self.fmi {
            FmiVersion::Fmi2 => b"fmi2SetReal",
            FmiVersion::Fmi3 => b"fmi3SetFloat64",
        };
        // SAFETY: both have the shape (instance, refs, n, values[, n]) -> status; FMI 3's
        // extra nValues argument is passed.
        unsafe {
            match self.fmi {
                FmiVersion::Fmi2 => {
                    let f: libloading::Symbol<
                        unsafe extern "C" fn(Inst, *const c_uint, usize, *const f64) -> c_int,
                    > = self.lib.get(name).expect("set");
                    f(c, vr.as_ptr(), vr.len(), v.as_ptr())
                }
                FmiVersion::Fmi3 => {
                    let f: libloading::Symbol<
                        unsafe extern "C" fn(
                            Inst,
                            *const c_uint,
                            usize,
                            *const f64,
                            usize,
                        ) -> c_int,
                    > = self.lib.get(name).expect("set");
                    f(c, vr.as_ptr(), vr.len(), v.as_ptr(), v.len())
                }
            }
        }
    }

    fn get_real(&self, c: Inst, vr: &[c_uint]) -> Vec<f64> {
        let name: &[u8] = match self.fmi {
            FmiVersion::Fmi2 => b"fmi2GetReal",
            FmiVersion::Fmi3 => b"fmi3GetFloat64",
        };
        let mut out = vec![f64::NAN; vr.len()];
        // SAFETY: (instance, refs, n, values[, n]) -> status; FMI 3's extra nValues is passed.
        let s = unsafe {
            match self.fmi {
                FmiVersion::Fmi2 => {
                    let f: libloading::Symbol<
                        unsafe extern "C" fn(Inst, *const c_uint, usize, *mut f64) -> c_int,
                    > = self.lib.get(name).expect("get");
                    f(c, vr.as_ptr(), vr.len(), out.as_mut_ptr())
                }
                FmiVersion::Fmi3 => {
                    let f: libloading::Symbol<
                        unsafe extern "C" fn(Inst, *const c_uint, usize, *mut f64, usize) -> c_int,
                    > = self.lib.get(name).expect("get");
                    f(c, vr.as_ptr(), vr.len(), out.as_mut_ptr(), out.len())
                }
            }
        };
        assert_eq!(s, 0, "get status");
        out
    }

    fn derivatives(&self, c: Inst, n: usize) -> Vec<f64> {
        let name: &[u8] = match self.fmi {
            FmiVersion::Fmi2 => b"fmi2GetDerivatives",
            FmiVersion::Fmi3 => b"fmi3GetContinuousStateDerivatives",
        };
        let mut out = vec![f64::NAN; n];
        // SAFETY: (instance, values, n) -> status in both versions.
        let s = unsafe {
            let f: libloading::Symbol<unsafe extern "C" fn(Inst, *mut f64, usize) -> c_int> =
                self.lib.get(name).expect("derivatives");
            f(c, out.as_mut_ptr(), n)
        };
        assert_eq!(s, 0, "derivatives status");
        out
    }

    fn directional(&self, c: Inst, unknown: &[c_uint], known: &[c_uint], seed: &[f64]) -> Vec<f64> {
        let mut out = vec![f64::NAN; unknown.len()];
        // SAFETY: the standard's signatures (FMI 3 adds the seed and sensitivity lengths).
        let s = unsafe {
            match self.fmi {
                FmiVersion::Fmi2 => {
                    let f: libloading::Symbol<
                        unsafe extern "C" fn(
                            Inst,
                            *const c_uint,
                            usize,
                            *const c_uint,
                            usize,
                            *const f64,
                            *mut f64,
                        ) -> c_int,
                    > = self
                        .lib
                        .get(b"fmi2GetDirectionalDerivative")
                        .expect("directional");
                    f(
                        c,
                        unknown.as_ptr(),
                        unknown.len(),
                        known.as_ptr(),
                        known.len(),
                        seed.as_ptr(),
                        out.as_mut_ptr(),
                    )
                }
                FmiVersion::Fmi3 => {
                    let f: libloading::Symbol<
                        unsafe extern "C" fn(
                            Inst,
                            *const c_uint,
                            usize,
                            *const c_uint,
                            usize,
                            *const f64,
                            usize,
                            *mut f64,
                            usize,
                        ) -> c_int,
                    > = self
                        .lib
                        .get(b"fmi3GetDirectionalDerivative")
                        .expect("directional");
                    f(
                        c,
                        unknown.as_ptr(),
                        unknown.len(),
                        known.as_ptr(),
                        known.len(),
                        seed.as_ptr(),
                        seed.len(),
                        out.as_mut_ptr(),
                        out.len(),
                    )
                }
            }
        };
        assert_eq!(s, 0, "directional derivative status");
        out
    }

    fn free(&self, c: Inst) {
        let name = format!("fmi{}FreeInstance", self.fmi.major());
        // SAFETY: (instance) -> void.
        unsafe {
            let f: libloading::Symbol<unsafe extern "C" fn(Inst)> =
                self.lib.get(name.as_bytes()).expect("free");
            f(c);
        }
    }
}

#[test]
fn fmu_derivatives_and_directional_derivatives_equal_the_generated_rust() {
    let mut rng = ctc_test_support::Rng(0x5eed_f0f0);
    for fmi in [FmiVersion::Fmi2, FmiVersion::Fmi3] {
        for &(model, params) in MODELS {
            let b = build(model, params, fmi);
            let m = ctc_models::by_name(model).expect("a shipped model");
            let info = m.info();
            // The FMU's outputs after the states are the eliminated unknowns, then the named
            // outputs (docs/fmu.md): `info.ny()` of them, as `Model::outputs` writes them.
            let (n, nu, ny) = (info.n(), info.nu(), info.ny());
            assert_eq!(
                ny,
                b.sys.lowered.def.unknowns.len() + b.sys.lowered.def.outputs.len(),
                "{model}: outputs = unknowns + named outputs"
            );
            let p: Vec<f64> = info
                .params
                .iter()
                .map(|q| {
                    b.defaults
                        .iter()
                        .find(|d| d.0 == q.name)
                        .expect("a default")
                        .1
                })
                .collect();
            let lib = Loaded::open(&b, model, fmi);
            let c = lib.instantiate();
            assert_eq!(lib.call0(c, "EnterInitializationMode"), 0);
            assert_eq!(
                lib.call0(c, "ExitInitializationMode"),
                0,
                "{model}: valid defaults"
            );
            let vr_x: Vec<c_uint> = (0..n as c_uint).collect();
            let vr_xd: Vec<c_uint> = (n as c_uint..2 * n as c_uint).collect();
            let vr_u: Vec<c_uint> = (2 * n as c_uint..(2 * n + nu) as c_uint).collect();
            let vr_p0 = (2 * n + nu + ny) as c_uint;
            for case in 0..6 {
                let x: Vec<f64> = (0..n).map(|_| rng.uniform(-0.2, 0.2)).collect();
                let u: Vec<f64> = (0..nu).map(|_| rng.uniform(-0.1, 0.1)).collect();
                // A different speed in half the cases, through the parameter's value reference.
                let mut pc = p.clone();
                if case % 2 == 1
                    && let Some(speed) = info.speed.and_then(|s| info.param_index(s))
                {
                    pc[speed] = 17.5;
                    assert_eq!(lib.set_real(c, &[vr_p0 + speed as c_uint], &[17.5]), 0);
                } else if let Some(speed) = info.speed.and_then(|s| info.param_index(s)) {
                    assert_eq!(lib.set_real(c, &[vr_p0 + speed as c_uint], &[p[speed]]), 0);
                }
                assert_eq!(lib.set_real(c, &vr_x, &x), 0);
                if nu > 0 {
                    assert_eq!(lib.set_real(c, &vr_u, &u), 0);
                }
                let got = lib.derivatives(c, n);
                let mut want = vec![0.0; n];
                m.rhs(&x, &u, &pc, &mut want);
                for i in 0..n {
                    assert!(
                        close(got[i], want[i]),
                        "{model} FMI {}: der({}) = {} vs Model::rhs {}",
                        fmi.major(),
                        info.states[i],
                        got[i],
                        want[i]
                    );
                }
                // Column-major, as `Model` writes matrices.
                let mut jx = vec![0.0; n * n];
                m.jacobian(&x, &u, &pc, &mut jx);
                let mut ju = vec![0.0; n * nu];
                m.input_jacobian(&x, &u, &pc, &mut ju);
                for j in 0..n {
                    let col = lib.directional(c, &vr_xd, &vr_x[j..=j], &[1.0]);
                    for i in 0..n {
                        assert!(
                            close(col[i], jx[j * n + i]),
                            "{model} FMI {}: d der({})/d {} = {} vs Model::jacobian {}",
                            fmi.major(),
                            info.states[i],
                            info.states[j],
                            col[i],
                            jx[j * n + i]
                        );
                    }
                }
                for k in 0..nu {
                    let col = lib.directional(c, &vr_xd, &vr_u[k..=k], &[1.0]);
                    for i in 0..n {
                        assert!(
                            close(col[i], ju[k * n + i]),
                            "{model}: d der({})/d {} = {} vs Model::input_jacobian {}",
                            info.states[i],
                            info.inputs[k],
                            col[i],
                            ju[k * n + i]
                        );
                    }
                }
                check_outputs(&lib, c, m, model, fmi, (&x, &u, &pc));
                // A seed along every known at once is the Jacobian times the seed.
                let seed: Vec<f64> = (0..n + nu).map(|_| rng.uniform(-1.0, 1.0)).collect();
                let known: Vec<c_uint> = vr_x.iter().chain(&vr_u).copied().collect();
                let along = lib.directional(c, &vr_xd, &known, &seed);
                for i in 0..n {
                    let mut s = 0.0;
                    for j in 0..n {
                        s += jx[j * n + i] * seed[j];
                    }
                    for k in 0..nu {
                        s += ju[k * n + i] * seed[n + k];
                    }
                    assert!(
                        close(along[i], s),
                        "{model}: J·seed row {i}: {} vs {s}",
                        along[i]
                    );
                }
            }
            lib.free(c);
        }
    }
}

/// The outputs after the states at the point `(x, u, p)`: their values are `Model::outputs`,
/// their directional derivatives the rows of the generated output Jacobians.
fn check_outputs(
    lib: &Loaded,
    c: Inst,
    m: &dyn ctc_runtime::Model,
    model: &str,
    fmi: FmiVersion,
    (x, u, pc): (&[f64], &[f64], &[f64]),
) {
    let info = m.info();
    let (n, nu, ny) = (info.n(), info.nu(), info.ny());
    let vr_x: Vec<c_uint> = (0..n as c_uint).collect();
    let vr_u: Vec<c_uint> = (2 * n as c_uint..(2 * n + nu) as c_uint).collect();
    // The outputs after the states: their values are `Model::outputs`, their
    // directional derivatives the rows of the generated output Jacobians
    // (`ny × n` and `ny × nu` column-major, the unknowns first).
    let vr_y: Vec<c_uint> = ((2 * n + nu) as c_uint..(2 * n + nu + ny) as c_uint).collect();
    let got_y = lib.get_real(c, &vr_y);
    let mut want_y = vec![0.0; ny];
    m.outputs(x, u, pc, &mut want_y);
    for r in 0..ny {
        assert!(
            close(got_y[r], want_y[r]),
            "{model} FMI {}: {} = {} vs Model::outputs {}",
            fmi.major(),
            info.outputs[r],
            got_y[r],
            want_y[r]
        );
    }
    let (mut jy, mut jyu) = (vec![0.0; ny * n], vec![0.0; ny * nu]);
    assert!(m.output_jacobian(x, u, pc, &mut jy));
    assert!(m.output_input_jacobian(x, u, pc, &mut jyu));
    for (j, vr) in vr_x.iter().chain(&vr_u).enumerate() {
        let col = lib.directional(c, &vr_y, &[*vr], &[1.0]);
        for r in 0..ny {
            let want = if j < n {
                jy[j * ny + r]
            } else {
                jyu[(j - n) * ny + r]
            };
            assert!(
                close(col[r], want),
                "{model} FMI {}: d {}/d known {j} = {} vs Model::output_jacobian {want}",
                fmi.major(),
                info.outputs[r],
                col[r]
            );
        }
    }
}

#[test]
fn fmu_rejects_a_wrong_token_and_a_parameter_that_breaks_a_require() {
    // The binary checks the GUID / instantiation token, and a parameter value that breaks one
    // of the model's `require`s is an error at ExitInitializationMode and when set afterwards.
    for fmi in [FmiVersion::Fmi2, FmiVersion::Fmi3] {
        let b = build("estm", "estm.toml", fmi);
        let info = ctc_models::by_name("estm").expect("estm").info();
        let mut lib = Loaded::open(&b, "estm", fmi);
        let token = std::mem::replace(&mut lib.token, CString::new("{wrong}").expect("token"));
        assert!(
            lib.try_instantiate().is_null(),
            "FMI {}: wrong token",
            fmi.major()
        );
        lib.token = token;
        let (n, nu, ny) = (info.n(), info.nu(), info.ny());
        let vr_c = (2 * n + nu + ny + info.param_index("d1r_C").expect("d1r_C")) as c_uint;
        let c = lib.instantiate();
        assert_eq!(lib.call0(c, "EnterInitializationMode"), 0);
        assert_eq!(
            lib.set_real(c, &[vr_c], &[2.0]),
            0,
            "set before initialization"
        );
        assert_eq!(
            lib.call0(c, "ExitInitializationMode"),
            3,
            "d1r_C <= 1 is required"
        );
        lib.free(c);
        let c = lib.instantiate();
        assert_eq!(lib.call0(c, "EnterInitializationMode"), 0);
        assert_eq!(lib.call0(c, "ExitInitializationMode"), 0);
        assert_eq!(
            lib.set_real(c, &[vr_c], &[2.0]),
            3,
            "set after initialization"
        );
        assert_eq!(lib.set_real(c, &[vr_c], &[0.5]), 0, "a valid value again");
        // A derivative cannot be set.
        assert_eq!(lib.set_real(c, &[n as c_uint], &[1.0]), 3);
        lib.free(c);
    }
}
