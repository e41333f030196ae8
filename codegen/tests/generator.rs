//! The file generator's typed errors (each names the file and the cause) and the table of
//! default parameter files it writes beside `ctc_models::MODELS`.

use codegen::EmitOptions;
use codegen::generate::{GenerateError, expand_file, read_tokens, workspace_root};

#[test]
fn generate_error_names_the_unreadable_file() {
    // Guards the typed `Read` error: it carries the path and the I/O cause, and says both.
    let path = workspace_root().join("models/no_such_model.ctc");
    let err = read_tokens(&path).expect_err("a missing file does not read");
    let GenerateError::Read { path: p, source } = &err else {
        panic!("expected a read error, got {err:?}");
    };
    assert_eq!(p, &path);
    assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
    let text = err.to_string();
    assert!(
        text.starts_with(&format!("cannot read {}: ", path.display())),
        "{text}"
    );
}

#[test]
fn generate_error_names_the_file_that_does_not_tokenize() {
    // Guards the typed `Tokenize` error: an unclosed bracket names the file.
    let dir = std::env::temp_dir().join(format!("codegen-generator-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("broken.ctc");
    std::fs::write(&path, "model Broken { params { k ").expect("write");
    let err = read_tokens(&path).expect_err("an unclosed brace does not tokenize");
    assert!(
        matches!(&err, GenerateError::Tokenize { path: p, .. } if *p == path),
        "{err:?}"
    );
    assert!(err.to_string().contains("cannot tokenize"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn generate_error_carries_the_model_diagnostics() {
    // Guards the typed `Model` error: a model with errors names its file, and the diagnostics
    // (with positions) are the error's, not a string.
    let dir = std::env::temp_dir().join(format!("codegen-generator-m-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("bad.ctc");
    std::fs::write(
        &path,
        "model Bad { params { k } states { x } der(x) == q; }",
    )
    .expect("write");
    let err = expand_file(&path, &EmitOptions::default()).expect_err("`q` is undefined");
    let GenerateError::Model {
        path: p,
        diagnostics,
    } = &err
    else {
        panic!("expected model diagnostics, got {err:?}");
    };
    assert_eq!(p, &path);
    assert!(diagnostics.has_errors());
    let text = err.to_string();
    assert!(
        text.starts_with(&format!("{}:\n", path.display())),
        "{text}"
    );
    assert!(text.contains("`q` is not defined"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn default_params_table_gives_each_shipped_model_its_file() {
    // Guards the generated table that replaced the hand-written match of `ctc`'s registry:
    // every shipped model with a parameter file `models/NAME.toml` has it (a variant without
    // its own file, `estm_printed` or `estm_lagrange`, has its base model's), and nothing else is listed.
    let models = workspace_root().join("models");
    let read = |f: &str| std::fs::read_to_string(models.join(f)).expect("parameter file");
    let want = [
        ("car_trailer_large_angle", "car_trailer_large_angle.toml"),
        ("estm", "estm.toml"),
        ("estm_lagrange", "estm.toml"),
        ("estm_mft", "estm_mft.toml"),
        ("estm_printed", "estm.toml"),
        ("pacejka_lagrange", "pacejka_lagrange.toml"),
        ("pacejka_stm", "pacejka_stm.toml"),
        ("road_train", "road_train.toml"),
        ("trailer_ex14", "trailer_ex14.toml"),
        ("trailer_ex14_lagrange", "trailer_ex14_lagrange.toml"),
    ];
    let names: Vec<&str> = ctc_models::DEFAULT_PARAMS.iter().map(|(n, _)| *n).collect();
    assert_eq!(names, want.map(|(n, _)| n));
    for (name, file) in want {
        assert_eq!(
            ctc_models::default_params(name),
            Some(read(file).as_str()),
            "{name}"
        );
    }
    assert_eq!(ctc_models::default_params("magic_formula"), None);
    for (name, _) in ctc_models::MODELS {
        assert!(
            ctc_models::default_params(name).is_some(),
            "{name} has no defaults"
        );
    }
}
