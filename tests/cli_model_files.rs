//! End-to-end tests of `.ctc` model files on the `ctc` command line: every analysis command
//! takes a file, `ctc check` renders diagnostics as a compiler does (source line, caret,
//! `file:line:col`, help), `ctc params FILE.ctc` prints a starting parameter file, `ctc
//! generate` writes C or Rust, and every bad input is one rendered error with exit 2, no
//! output files and no panic.

mod cli_support;

use std::path::Path;

use cli_support::{Run, ctc, ctc_in, json};

/// A small model written only by these tests (not shipped): a mass on a spring whose damping
/// `c - V` falls with the speed, so it loses stability (oscillatory) exactly at `V = c`.
const TINY: &str = r#"
/// A test oscillator whose damping falls with speed.
pub model Tiny {
    params {
        /// mass [kg]
        m,
        /// damping at rest [N s/m]
        c,
        /// stiffness [N/m]
        k,
        /// speed [m/s]
        V,
    }
    speed V;
    states { x, v }
    require m > 0, "the mass must be positive";
    require k > 0, "the spring must be stiff";
    der(x) == v;
    m * der(v) + (c - V) * v + k * x == 0;
}
"#;

/// [`TINY`] with two misspelt names (`dammp` for `damp`, `sprin` for `spring`).
fn bad() -> String {
    TINY.replace(
        "    m * der(v) + (c - V) * v + k * x == 0;",
        "    let damp = c - V;\n    let spring = k * x;\n    m * der(v) + dammp * v + sprin == 0;",
    )
}

const TINY_PARAMS: &str = "m = 2.0\nc = 17.5\nk = 50.0\nV = 10.0\n";

/// Writes `files` (`name`, text) into a fresh temporary directory.
fn dir_with(files: &[(&str, &str)]) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in files {
        let path = dir.path().join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(path, text).unwrap();
    }
    dir
}

/// The files directly in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Asserts a bad-input failure of a model file: exit 2, nothing on stdout, no panic, no
/// colour (stderr is a pipe), and one rendered error (a first line starting with `error`).
#[track_caller]
fn rejected(r: &Run, what: &str) {
    assert_eq!(r.code, 2, "{what}: expected exit 2, stderr: {}", r.stderr);
    assert!(r.stdout.is_empty(), "{what}: stdout: {}", r.stdout);
    assert!(!r.stderr.contains("panicked"), "{what}: {}", r.stderr);
    assert!(
        !r.stderr.contains('\x1b'),
        "{what}: colour on a pipe: {}",
        r.stderr
    );
    assert!(r.stderr.starts_with("error"), "{what}: {}", r.stderr);
}

#[test]
fn missing_model_file_is_one_error() {
    // Guards: a file path that does not exist is one line naming it, exit 2.
    let r = ctc(&["analyze", "no/such/model.ctc", "--params", "x.toml"]);
    rejected(&r, "missing");
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("cannot read model file `no/such/model.ctc`"),
        "{}",
        r.stderr
    );
}

#[test]
fn directory_as_model_file_is_one_error() {
    // Guards: a directory given as the model file is refused by kind, not read.
    let r = ctc(&["check", "models/"]);
    rejected(&r, "directory");
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(r.stderr.contains("is a directory"), "{}", r.stderr);
}

#[test]
fn unreadable_model_file_is_one_error() {
    // Guards: bytes that are not UTF-8 text (and, when not root, a file without read
    // permission) are one error naming the file.
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("bin.ctc");
    std::fs::write(&bin, [0x70, 0x75, 0x62, 0xff, 0xfe, 0x00]).unwrap();
    let r = ctc(&["check", bin.to_str().unwrap()]);
    rejected(&r, "binary");
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(r.stderr.contains("not UTF-8"), "{}", r.stderr);
    #[cfg(unix)]
    if unsafe { libc::geteuid() } != 0 {
        use std::os::unix::fs::PermissionsExt as _;
        let locked = dir.path().join("locked.ctc");
        std::fs::write(&locked, TINY).unwrap();
        std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o000)).unwrap();
        let r = ctc(&["check", locked.to_str().unwrap()]);
        rejected(&r, "unreadable");
        assert!(r.stderr.contains("cannot read model file"), "{}", r.stderr);
    }
}

#[test]
fn file_without_a_model_is_a_rendered_error() {
    // Guards: a file of only `fn`s (no `model`) says so, rendered, exit 2.
    let d = dir_with(&[("lib.ctc", "fn sq(x) { x * x }\n")]);
    let r = ctc_in(d.path(), &["check", "lib.ctc"]);
    rejected(&r, "no model");
    assert!(r.stderr.contains("no model found"), "{}", r.stderr);
}

#[test]
fn file_with_two_models_is_a_rendered_error() {
    // Guards: a second `model` in one file is a diagnostic on it, with its line.
    let two = format!("{TINY}\n{}", TINY.replace("Tiny", "Other"));
    let d = dir_with(&[("two.ctc", &two)]);
    let r = ctc_in(d.path(), &["check", "two.ctc"]);
    rejected(&r, "two models");
    let line = two.lines().position(|l| l.contains("model Other")).unwrap() + 1;
    assert!(
        r.stderr.contains(&format!("two.ctc:{line}:")),
        "{}",
        r.stderr
    );
}

#[test]
fn model_with_errors_renders_every_error_with_caret_location_and_help() {
    // Guards: all diagnostics of a model, each with `file:line:col`, the source line, a caret
    // under the span and the "did you mean" help as a note.
    let bad = bad();
    let d = dir_with(&[("bad.ctc", &bad)]);
    let r = ctc_in(d.path(), &["check", "bad.ctc"]);
    rejected(&r, "errors");
    let line = bad.lines().position(|l| l.contains("dammp")).unwrap() + 1;
    let text = bad.lines().nth(line - 1).unwrap();
    let col = |name: &str| text.find(name).unwrap() + 1;
    let e = &r.stderr;
    assert!(
        e.contains(&format!("bad.ctc:{line}:{}", col("dammp"))),
        "{e}"
    );
    assert!(
        e.contains(&format!("bad.ctc:{line}:{}", col("sprin"))),
        "{e}"
    );
    assert!(
        e.contains(&format!("{line} │ {text}")),
        "no source line: {e}"
    );
    let caret = format!("│ {}^^^^^\n", " ".repeat(col("dammp") - 1));
    assert!(e.contains(&caret), "no caret under `dammp`: {e}");
    assert!(e.contains("help: did you mean `damp`?"), "{e}");
    assert!(e.contains("help: did you mean `spring`?"), "{e}");
    assert!(e.contains("`bad.ctc` cannot be used: 2 errors"), "{e}");
    // The same rendering in every other command.
    let p = d.path().join("p.toml");
    std::fs::write(&p, TINY_PARAMS).unwrap();
    let r2 = ctc_in(d.path(), &["analyze", "bad.ctc", "--params", "p.toml"]);
    rejected(&r2, "analyze");
    assert_eq!(r2.stderr, r.stderr);
}

#[test]
fn include_escaping_the_model_directory_is_refused() {
    // Guards: an include with `../` above the model file's directory or an absolute path is a
    // diagnostic on the include, and the outside file is not read.
    let d = dir_with(&[
        ("shared.ctc", "fn sq(x) { x * x }\n"),
        (
            "m/model.ctc",
            &format!("include \"../shared.ctc\";\n{TINY}"),
        ),
        ("m/abs.ctc", &format!("include \"/etc/hostname\";\n{TINY}")),
    ]);
    for file in ["m/model.ctc", "m/abs.ctc"] {
        let r = ctc_in(d.path(), &["check", file]);
        rejected(&r, file);
        assert!(
            r.stderr.contains("outside the directory of the model file"),
            "{}",
            r.stderr
        );
        assert!(r.stderr.contains(&format!("{file}:1:")), "{}", r.stderr);
    }
}

#[test]
fn missing_include_is_a_rendered_error() {
    // Guards: an include of a file that does not exist is a diagnostic on the include.
    let d = dir_with(&[("model.ctc", &format!("include \"nope.ctc\";\n{TINY}"))]);
    let r = ctc_in(d.path(), &["check", "model.ctc"]);
    rejected(&r, "missing include");
    assert!(r.stderr.contains("model.ctc:1:"), "{}", r.stderr);
    assert!(r.stderr.contains("no such file"), "{}", r.stderr);
}

#[test]
fn diagnostic_in_an_included_file_is_shown_in_that_file() {
    // Guards: the span of an error inside an included file is mapped to that file (its
    // name, line and text), not to the including one.
    let lib = "// helpers\n\nfn damp(w) {\n    w * cc\n}\n";
    let model = format!(
        "include \"lib/helpers.ctc\";\n{}",
        TINY.replace("(c - V) * v", "damp(v)")
    );
    let d = dir_with(&[("lib/helpers.ctc", lib), ("model.ctc", &model)]);
    let r = ctc_in(d.path(), &["check", "model.ctc"]);
    rejected(&r, "error in include");
    assert!(r.stderr.contains("lib/helpers.ctc:4:9"), "{}", r.stderr);
    assert!(r.stderr.contains("w * cc"), "{}", r.stderr);
}

#[test]
fn params_file_for_another_model_is_refused() {
    // Guards: the shipped ESTM's parameter file given for another model file is named as
    // such, not reported as one unknown parameter.
    let d = dir_with(&[("tiny.ctc", TINY)]);
    let estm = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/estm.toml");
    let r = ctc_in(
        d.path(),
        &["analyze", "tiny.ctc", "--params", estm.to_str().unwrap()],
    );
    rejected(&r, "other model");
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(r.stderr.contains("is for another model"), "{}", r.stderr);
    assert!(r.stderr.contains("ctc params tiny.ctc"), "{}", r.stderr);
}

#[test]
fn singular_mass_matrix_is_an_error_naming_the_parameters() {
    // Guards: a model that derives (regular for generic parameters) but whose mass matrix is
    // singular at the given values is one error naming the parameters A depends on, exit 2.
    let text = TINY.replace("    require m > 0, \"the mass must be positive\";\n", "");
    let d = dir_with(&[
        ("s.ctc", &text),
        ("p.toml", &TINY_PARAMS.replace("m = 2.0", "m = 0")),
    ]);
    let r = ctc_in(d.path(), &["critical", "s.ctc", "--params", "p.toml"]);
    rejected(&r, "singular");
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(r.stderr.contains("mass matrix"), "{}", r.stderr);
    assert!(r.stderr.contains("singular"), "{}", r.stderr);
    assert!(r.stderr.contains("m = 0"), "{}", r.stderr);
}

#[test]
fn model_file_without_params_is_refused() {
    // Guards: a model file without --params and without a NAME.toml beside it is refused; the
    // error says to give --params.
    let d = dir_with(&[("tiny.ctc", TINY)]);
    let r = ctc_in(d.path(), &["analyze", "tiny.ctc"]);
    rejected(&r, "no params");
    assert!(r.stderr.contains("--params FILE"), "{}", r.stderr);
    assert!(r.stderr.contains("ctc params tiny.ctc"), "{}", r.stderr);
}

#[test]
fn params_of_a_model_file_is_a_template_that_must_be_filled_in() {
    // Guards: `ctc params FILE.ctc` lists every parameter with its doc and `require`s; the
    // placeholders are refused with a message to fill them in; filled in, the file loads.
    let d = dir_with(&[("tiny.ctc", TINY)]);
    let r = ctc_in(d.path(), &["params", "tiny.ctc"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let t = &r.stdout;
    for want in [
        "# mass [kg]\n# require m > 0 (the mass must be positive)\nm = \"FILL IN\"",
        "# stiffness [N/m]\n# require k > 0 (the spring must be stiff)\nk = \"FILL IN\"",
        "# speed [m/s]\nV = \"FILL IN\"",
    ] {
        assert!(t.contains(want), "{want:?} not in\n{t}");
    }
    std::fs::write(d.path().join("p.toml"), t).unwrap();
    let r = ctc_in(d.path(), &["critical", "tiny.ctc", "--params", "p.toml"]);
    rejected(&r, "placeholder");
    assert!(r.stderr.contains("placeholder"), "{}", r.stderr);
    assert!(
        r.stderr.contains("fill in its value (mass [kg])"),
        "{}",
        r.stderr
    );
    let filled = t
        .replace("m = \"FILL IN\"", "m = 2.0")
        .replace("c = \"FILL IN\"", "c = 17.5")
        .replace("k = \"FILL IN\"", "k = 50")
        .replace("V = \"FILL IN\"", "V = 10");
    std::fs::write(d.path().join("p.toml"), filled).unwrap();
    let r = ctc_in(d.path(), &["critical", "tiny.ctc", "--params", "p.toml"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
}

#[test]
fn estm_file_gives_the_critical_speed_of_the_shipped_estm() {
    // Guards: the ESTM derived at run time from models/estm.ctc finds the same critical speed
    // as the generated model (the tape evaluates the generated code's operations).
    let shipped = json(&["analyze", "estm", "--json"]);
    let file = json(&[
        "analyze",
        "models/estm.ctc",
        "--params",
        "models/estm.toml",
        "--json",
    ]);
    assert!(shipped["critical"]["speed"].is_number(), "{shipped}");
    assert_eq!(file["critical"], shipped["critical"]);
    assert_eq!(file["crossings"], shipped["crossings"]);
    assert_eq!(file["points"], shipped["points"]);
}

#[test]
fn model_file_uses_the_parameter_file_beside_it() {
    // Guards: `ctc analyze models/estm.ctc` without --params reads models/estm.toml (the
    // parameter file of the same name beside the model file) and finds the shipped ESTM's
    // critical speed; --params still takes precedence.
    let shipped = json(&["analyze", "estm", "--json"]);
    let file = json(&["analyze", "models/estm.ctc", "--json"]);
    assert!(shipped["critical"]["speed"].is_number(), "{shipped}");
    assert_eq!(file["critical"], shipped["critical"]);
    assert_eq!(file["points"], shipped["points"]);
    let d = dir_with(&[("tiny.ctc", TINY), ("tiny.toml", TINY_PARAMS)]);
    let r = ctc_in(d.path(), &["critical", "tiny.ctc", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!(
        (v["critical"]["speed"].as_f64().unwrap() - 17.5).abs() < 1e-6,
        "{v}"
    );
}

#[test]
fn new_model_file_is_analysed_without_rebuilding() {
    // Guards: a model file that exists only in a temporary directory is derived and analysed
    // by the installed binary; the critical speed is the exact one, V = c.
    let d = dir_with(&[("tiny.ctc", TINY), ("p.toml", TINY_PARAMS)]);
    let r = ctc_in(
        d.path(),
        &["critical", "tiny.ctc", "--params", "p.toml", "--json"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let vc = v["critical"]["speed"].as_f64().unwrap();
    assert!((vc - 17.5).abs() < 1e-6, "{v}");
    assert_eq!(v["critical"]["kind"], "oscillatory");
    // Every command that takes a model takes the file.
    for args in [
        &[
            "analyze", "tiny.ctc", "--params", "p.toml", "--speeds", "1:30:30",
        ][..],
        &[
            "sweep", "tiny.ctc", "--params", "p.toml", "--param", "c", "--values", "10:20:3",
            "--range", "1:40",
        ],
        &[
            "map",
            "tiny.ctc",
            "--params",
            "p.toml",
            "--x",
            "c:10:20:3",
            "--y",
            "V:1:30:4",
        ],
        &[
            "simulate", "tiny.ctc", "--params", "p.toml", "--x0", "x=0.1", "--t-end", "1",
        ],
        &[
            "cycles",
            "tiny.ctc",
            "--params",
            "p.toml",
            "--range",
            "1:40",
            "--max-points",
            "3",
            "--state",
            "x",
        ],
    ] {
        let r = ctc_in(d.path(), args);
        assert!(r.code == 0 || r.code == 1, "{args:?}: {}", r.stderr);
        assert!(!r.stderr.contains("panicked"), "{args:?}: {}", r.stderr);
        if args[0] != "cycles" {
            assert_eq!(r.code, 0, "{args:?}: {}", r.stderr);
        }
    }
}

#[test]
fn check_summarises_a_good_model_file() {
    // Guards: `ctc check` of a correct file is exit 0 and one line with the model's sizes.
    let r = ctc(&["check", "models/estm.ctc"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(
        r.stdout,
        "models/estm.ctc: model Estm is fine: 8 states, 1 input, 1 unknown, 60 parameters, \
         speed parameter `vx`\n"
    );
}

#[test]
fn generate_rust_is_the_generated_crate_module() {
    // Guards: `ctc generate --lang rust` writes what generated/ holds (below the header line
    // naming the command), from the shipped name and from the model file alike.
    let want = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("generated/src/trailer_ex14.rs"),
    )
    .unwrap();
    let body = |s: &str| s.split_once('\n').unwrap().1.to_owned();
    let out = tempfile::tempdir().unwrap();
    for (model, dir) in [("trailer_ex14", "a"), ("models/trailer_ex14.ctc", "b")] {
        let target = out.path().join(dir);
        let r = ctc(&[
            "generate",
            model,
            "--lang",
            "rust",
            "--out",
            target.to_str().unwrap(),
        ]);
        assert_eq!(r.code, 0, "{model}: {}", r.stderr);
        let got = std::fs::read_to_string(target.join("trailer_ex14.rs")).unwrap();
        assert_eq!(body(&got), body(&want), "{model}");
        assert!(got.starts_with(&format!(
            "//! Generated by `ctc generate {model} --lang rust`"
        )));
    }
}

#[test]
fn generate_c_writes_header_and_source() {
    // Guards: `ctc generate FILE --lang c` writes NAME.h and NAME.c with the C contract's
    // names, the defaults from --params included.
    let d = dir_with(&[("tiny.ctc", TINY), ("p.toml", TINY_PARAMS)]);
    let r = ctc_in(
        d.path(),
        &[
            "generate", "tiny.ctc", "--lang", "c", "--params", "p.toml", "--out", "c",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(listing(&d.path().join("c")), ["tiny.c", "tiny.h"]);
    let h = std::fs::read_to_string(d.path().join("c/tiny.h")).unwrap();
    for want in [
        "tiny_params",
        "tiny_rhs",
        "tiny_jacobian",
        "tiny_validate",
        "TINY_N",
        "tiny_default_params",
    ] {
        assert!(h.contains(want), "{want} not in the header");
    }
}

#[test]
fn generate_of_a_bad_model_writes_no_directory() {
    // Guards: a model with errors (or an unknown model) gives the rendered error and leaves
    // no output directory, not even an empty one.
    let d = dir_with(&[("bad.ctc", &bad())]);
    for lang in ["c", "rust"] {
        let r = ctc_in(
            d.path(),
            &["generate", "bad.ctc", "--lang", lang, "--out", "out"],
        );
        rejected(&r, lang);
        assert!(r.stderr.contains("did you mean `damp`?"), "{}", r.stderr);
        assert!(!d.path().join("out").exists());
    }
    let r = ctc_in(
        d.path(),
        &["generate", "estn", "--lang", "c", "--out", "out"],
    );
    rejected(&r, "unknown");
    assert!(!d.path().join("out").exists());
    assert_eq!(listing(d.path()), ["bad.ctc"]);
}

#[test]
fn broken_examples_render_as_docs_model_files_shows() {
    // Guards: the captured `ctc check` output in docs/model-files.md is what the binary prints
    // for each of docs/examples/broken/*.ctc (exit 2), so the docs cannot go stale.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("docs/model-files.md")).unwrap();
    let dir = root.join("docs/examples/broken");
    for name in ["typo.ctc", "escape.ctc", "equations.ctc"] {
        let r = ctc_in(&dir, &["check", name]);
        rejected(&r, name);
        let block = format!("$ ctc check {name}\n{}$ echo $?\n2\n", r.stderr);
        assert!(doc.contains(&block), "docs/model-files.md lacks:\n{block}");
    }
}

/// The road train's parameters at N = 1: `pacejka_stm`'s defaults under the mapping of
/// verify/tests/road_train.rs.
const ROAD_TRAIN_1: &str = "m1 = 1500.0\nI1 = 2250.0\nlf1 = 1.2\nlr1 = 1.4\nCf1 = 80000.0\n\
Cr1 = 80000.0\nm2 = 1200.0\nI2 = 2700.0\nlrh1 = 2.0\nlfh2 = 1.7\nlr2 = 0.3\nCr2 = 60000.0\n\
V = 20.0\n";

/// The `Critical speed: ...` line of a `ctc critical` summary.
fn critical_line(r: &Run) -> String {
    assert_eq!(r.code, 0, "{}", r.stderr);
    r.stdout
        .lines()
        .find(|l| l.starts_with("Critical speed"))
        .unwrap_or_else(|| panic!("no critical speed: {}", r.stdout))
        .to_string()
}

#[test]
fn const_flag_instantiates_the_road_train_template_at_another_size() {
    // Guards `--const N=1`: the shipped template at one trailer is pacejka_stm (same critical
    // speed and frequency), without a copy of the source.
    let dir = dir_with(&[("rt1.toml", ROAD_TRAIN_1)]);
    let params = dir.path().join("rt1.toml");
    let params = params.to_str().unwrap();
    let one = ctc(&[
        "critical",
        "models/road_train.ctc",
        "--const",
        "N=1",
        "--params",
        params,
    ]);
    let stm = ctc(&["critical", "pacejka_stm"]);
    assert_eq!(critical_line(&one), critical_line(&stm));
    // Without --const the file is its own N = 2, which these parameters do not fit.
    let two = ctc(&["critical", "models/road_train.ctc", "--params", params]);
    rejected(&two, "N = 2 with N = 1 parameters");
}

#[test]
fn bad_const_flags_are_one_error_each() {
    // Guards --const on bad input: not NAME=VALUE, a shipped name, a name that is no const.
    let r = ctc(&["critical", "models/road_train.ctc", "--const", "N=four"]);
    rejected(&r, "not a number");
    assert!(r.stderr.contains("--const N=four"), "{}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    let r = ctc(&["critical", "road_train", "--const", "N=4"]);
    rejected(&r, "shipped name");
    assert!(r.stderr.contains("models/road_train.ctc"), "{}", r.stderr);
    let r = ctc(&["critical", "models/road_train.ctc", "--const", "M=4"]);
    rejected(&r, "no such const");
    assert!(r.stderr.contains("`M` is not a `const`"), "{}", r.stderr);
    let r = ctc(&["critical", "models/road_train.ctc", "--const", "4=4"]);
    rejected(&r, "not a name");
}

#[test]
fn check_json_places_every_diagnostic_where_the_rendered_text_does() {
    // Guards `ctc check --json`: the same diagnostics as the rendered check (message, help,
    // 1-based line and column of each misspelt name, its source line), exit 2 with one line
    // on stderr; a model that derives gives `ok` and its sizes, exit 0.
    let bad = bad();
    let d = dir_with(&[("bad.ctc", &bad), ("tiny.ctc", TINY)]);
    let r = ctc_in(d.path(), &["check", "bad.ctc", "--json"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(
        r.stderr
            .starts_with("error: `bad.ctc` cannot be used: 2 errors"),
        "{}",
        r.stderr
    );
    let v: serde_json::Value = serde_json::from_str(&r.stdout).expect("JSON on stdout");
    assert_eq!(v["ok"], false);
    assert!(v["model"].is_null());
    let line = bad.lines().position(|l| l.contains("dammp")).unwrap() + 1;
    let text = bad.lines().nth(line - 1).unwrap();
    let diags = v["diagnostics"].as_array().unwrap();
    assert_eq!(diags.len(), 2, "{v}");
    for (d, (name, fix)) in diags.iter().zip([("dammp", "damp"), ("sprin", "spring")]) {
        assert_eq!(d["severity"], "error");
        assert_eq!(d["file"], "bad.ctc");
        assert_eq!(d["line"], line);
        assert_eq!(d["column"], text.find(name).unwrap() + 1, "{d}");
        assert_eq!(d["end_line"], line);
        assert_eq!(
            d["end_column"],
            text.find(name).unwrap() + 1 + name.len(),
            "{d}"
        );
        assert_eq!(d["source_line"], text);
        assert!(d["message"].as_str().unwrap().contains(name), "{d}");
        assert!(
            d["help"]
                .as_str()
                .unwrap()
                .contains(&format!("did you mean `{fix}`?")),
            "{d}"
        );
    }
    let ok = ctc_in(d.path(), &["check", "tiny.ctc", "--json"]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    let v: serde_json::Value = serde_json::from_str(&ok.stdout).expect("JSON on stdout");
    assert_eq!(v["ok"], true);
    assert_eq!(v["model"]["states"], 2);
    assert_eq!(v["model"]["parameters"], 4);
    assert_eq!(v["model"]["speed"], "V");
    assert_eq!(v["diagnostics"], serde_json::json!([]));
}

#[test]
fn check_json_of_an_error_in_an_include_names_the_included_file() {
    // Guards: the place of a diagnostic inside an included file is that file's line and
    // column, as in the rendered text (lib/helpers.ctc:4:9).
    let lib = "// helpers\n\nfn damp(w) {\n    w * cc\n}\n";
    let model = format!(
        "include \"lib/helpers.ctc\";\n{}",
        TINY.replace("(c - V) * v", "damp(v)")
    );
    let d = dir_with(&[("lib/helpers.ctc", lib), ("model.ctc", &model)]);
    let r = ctc_in(d.path(), &["check", "model.ctc", "--json"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).expect("JSON on stdout");
    let d0 = &v["diagnostics"][0];
    assert!(
        d0["file"].as_str().unwrap().ends_with("lib/helpers.ctc"),
        "{d0}"
    );
    assert_eq!(
        (d0["line"].as_u64(), d0["column"].as_u64()),
        (Some(4), Some(9)),
        "{d0}"
    );
    assert_eq!(d0["source_line"], "    w * cc");
}

#[test]
fn check_json_of_a_missing_file_is_one_line_and_no_json() {
    // Guards: a file that cannot be read is bad input as everywhere (one line, exit 2, nothing
    // on stdout), not a JSON report.
    let d = dir_with(&[]);
    let r = ctc_in(d.path(), &["check", "nosuch.ctc", "--json"]);
    rejected(&r, "missing file with --json");
}
