//! `ctc fmu`: the `--json` answer has exactly the fields docs/json.md lists, the FMU is a zip
//! with the standard's layout and the parameter values of `--set`, and bad input is one line
//! on stderr with exit status 2 and no file written. `CTC_FMU_BIN=/path/to/ctc` runs another
//! binary (the shared target's `ctc` may be another worktree's).

use std::collections::BTreeSet;
use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ctc() -> PathBuf {
    std::env::var_os("CTC_FMU_BIN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_BIN_EXE_ctc")))
}

fn run(args: &[&str]) -> Output {
    Command::new(ctc()).args(args).output().expect("run ctc")
}

/// The field names under "## `ctc fmu --json`" in docs/json.md.
fn documented() -> BTreeSet<String> {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/json.md"))
        .expect("docs/json.md");
    let mut inside = false;
    let mut out = BTreeSet::new();
    for line in text.lines() {
        if let Some(head) = line.strip_prefix("## ") {
            inside = head == "`ctc fmu --json`";
            continue;
        }
        if inside && let Some(row) = line.strip_prefix("| `") {
            out.insert(row.split('`').next().unwrap_or_default().to_owned());
        }
    }
    out
}

fn entries(path: &Path) -> Vec<(String, Vec<u8>)> {
    let file = std::fs::File::open(path).expect("the FMU");
    let mut zip = zip::ZipArchive::new(file).expect("a zip archive");
    (0..zip.len())
        .map(|i| {
            let mut f = zip.by_index(i).expect("entry");
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).expect("read");
            (f.name().expect("name").into_owned(), bytes)
        })
        .collect()
}

#[test]
fn fmu_json_has_the_documented_fields_and_the_archive_the_set_values() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("estm.fmu");
    let o = run(&[
        "fmu",
        "estm",
        "--out",
        out.to_str().expect("utf-8"),
        "--set",
        "m2=1234.5",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let fields: BTreeSet<String> = v.as_object().expect("object").keys().cloned().collect();
    assert_eq!(
        fields,
        documented(),
        "docs/json.md lists exactly the fields"
    );
    assert_eq!(v["fmi"], 2);
    assert_eq!(v["kind"], "both");
    assert_eq!(v["states"].as_array().expect("states").len(), 8);
    // 8 states, the hitch force Fyh, the named outputs ay1, ay2, r2.
    let outputs: Vec<&str> = v["outputs"]
        .as_array()
        .expect("outputs")
        .iter()
        .map(|o| o.as_str().expect("a name"))
        .collect();
    assert_eq!(outputs.len(), 12, "{outputs:?}");
    assert_eq!(outputs[8..], ["Fyh", "ay1", "ay2", "r2"]);
    let files = entries(&out);
    let names: Vec<&str> = files.iter().map(|f| f.0.as_str()).collect();
    assert!(names.contains(&"modelDescription.xml"), "{names:?}");
    assert!(names.contains(&"binaries/linux64/estm.so"), "{names:?}");
    let md = String::from_utf8(files[0].1.clone()).expect("utf-8");
    assert!(md.contains(r#"name="m2""#));
    assert!(
        md.contains(r#"<Real start="1234.5" unit="kg"/>"#),
        "the --set value is m2's start value"
    );
    // Nothing but the FMU is left in the directory (the temporary file was renamed).
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("estm.fmu")]);
}

#[test]
fn fmu_fmi3_cs_only_writes_an_fmi3_archive() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("t.fmu");
    let o = run(&[
        "fmu",
        "trailer_ex14",
        "--out",
        out.to_str().expect("utf-8"),
        "--fmi",
        "3",
        "--kind",
        "cs",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files = entries(&out);
    let names: Vec<&str> = files.iter().map(|f| f.0.as_str()).collect();
    assert!(
        names.contains(&"binaries/x86_64-linux/trailer_ex14.so"),
        "{names:?}"
    );
    assert!(names.contains(&"sources/buildDescription.xml"), "{names:?}");
    let md = String::from_utf8(files[0].1.clone()).expect("utf-8");
    assert!(md.contains(r#"fmiVersion="3.0""#));
    assert!(md.contains("<CoSimulation") && !md.contains("<ModelExchange"));
}

#[test]
fn fmu_bad_input_is_one_line_exit_2_and_writes_nothing() {
    // Each bad flag or value: exit 2, one `error:` line naming the flag, no file written.
    let dir = tempfile::tempdir().expect("tempdir");
    let good = dir.path().join("x.fmu");
    let good = good.to_str().expect("utf-8");
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).expect("mkdir");
    let missing = dir.path().join("no/such/x.fmu");
    let zip_name = good.replace(".fmu", ".zip");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["fmu", "estm", "--out", good, "--fmi", "4"], "--fmi"),
        (vec!["fmu", "estm", "--out", good, "--kind", "xx"], "--kind"),
        (vec!["fmu", "estm", "--out", &zip_name], "--out"),
        (vec!["fmu", "estm", "--out", sub.to_str().unwrap()], "--out"),
        (
            vec!["fmu", "estm", "--out", missing.to_str().unwrap()],
            "--out",
        ),
        (vec!["fmu", "estm", "--out", good, "--set", "m9=1"], "m9"),
        (vec!["fmu", "estm", "--out", good, "--set", "m2=nan"], "m2"),
        (
            vec!["fmu", "estm", "--out", good, "--set", "d1r_C=2"],
            "d1r_C",
        ),
        (vec!["fmu", "no_such_model", "--out", good], "no_such_model"),
    ];
    for (args, names) in cases {
        let o = run(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: one line: {err}");
        assert!(
            err.starts_with("error: ") && err.contains(names),
            "{args:?}: {err}"
        );
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .expect("dir")
            .map(|e| e.expect("entry").file_name())
            .collect();
        assert_eq!(
            left,
            vec![std::ffi::OsString::from("sub")],
            "{args:?}: nothing written"
        );
    }
}
