//! The reader against hand-written texts and files: values, sorted pairs, and each error's
//! one-line message with the file, the line and the fix.

use super::*;

const GOOD: &str = "# car\nm1 = 1955.0 # kg\nIz1 = 2690\na = -1.5e-3\n";

fn scratch(name: &str, text: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ctc-param-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[track_caller]
fn one_line(e: impl std::fmt::Display) -> String {
    let s = e.to_string();
    assert!(!s.contains('\n'), "not one line: {s}");
    s
}

#[test]
fn a_flat_file_loads_as_sorted_pairs_with_integers_as_floats() {
    let path = scratch("good.toml", GOOD.as_bytes());
    let pairs = load(&path).unwrap();
    let want = [("Iz1", 2690.0), ("a", -1.5e-3), ("m1", 1955.0)];
    assert_eq!(pairs.len(), want.len());
    for ((k, v), (wk, wv)) in pairs.iter().zip(want) {
        assert_eq!((k.as_str(), *v), (wk, wv));
    }
    let lines: Vec<usize> = parse(GOOD, "t").unwrap().iter().map(|e| e.line).collect();
    assert_eq!(lines, [3, 4, 2]);
}

#[test]
fn bad_values_name_the_parameter_the_line_and_the_fix() {
    for (value, want) in [
        (
            "\"fifty\"",
            "is not a number (found the string \"fifty\"); give a number",
        ),
        ("true", "is not a number (found the boolean true)"),
        ("[1, 2]", "is not a number (found an array)"),
        ("nan", "is NaN, which is not finite; give a finite number"),
        ("-inf", "is -inf, which is not finite"),
    ] {
        let text = GOOD.replace("2690", value);
        let e = one_line(pairs(&text, "parameter file `p.toml`").unwrap_err());
        assert!(
            e.starts_with("parameter `Iz1` in parameter file `p.toml`, line 3 ")
                && e.contains(want),
            "{value}: {e}"
        );
    }
    let e =
        one_line(pairs(&format!("{GOOD}[car]\nm = 1\n"), "parameter file `p.toml`").unwrap_err());
    assert_eq!(
        e,
        "parameter file `p.toml`, line 5 has a table `car`, but parameter files are flat; write \
         `name = value` lines without `[sections]`"
    );
}

#[test]
fn a_bad_value_is_kept_with_its_entry_until_asked_for() {
    // A caller that checks names first (ctc's ParamSet: an unknown name before its value)
    // gets every entry, the bad one included.
    let entries = parse(&GOOD.replace("2690", "\"x\""), "t").unwrap();
    assert_eq!(entries.len(), 3);
    assert_eq!(entries[0].name, "Iz1");
    assert_eq!(
        entries[0].value,
        Err(BadValue::NotNumeric("the string \"x\"".into()))
    );
    assert_eq!(entries[1].number("t").unwrap(), -1.5e-3);
}

#[test]
fn syntax_errors_and_repeated_names_give_the_line() {
    let e =
        one_line(pairs(&GOOD.replace("a = ", "a = = "), "parameter file `p.toml`").unwrap_err());
    assert!(
        e.starts_with("parameter file `p.toml`, line 4: TOML syntax error: ")
            && e.ends_with("; write one `name = value` per line"),
        "{e}"
    );
    let e = one_line(pairs(&format!("{GOOD}m1 = 3.0\n"), "o").unwrap_err());
    assert!(
        e.starts_with("o, line 5: TOML syntax error"),
        "duplicate key: {e}"
    );
}

#[test]
fn unreadable_non_regular_and_oversized_files_are_named() {
    let e = one_line(load(Path::new("/nonexistent/p.toml")).unwrap_err());
    assert!(
        e.starts_with("cannot read parameter file `/nonexistent/p.toml`: "),
        "{e}"
    );
    let dir = std::env::temp_dir();
    let e = one_line(load(&dir).unwrap_err());
    assert!(e.contains("is not a regular file (a directory)"), "{e}");
    let big = scratch("big.toml", &vec![b'#'; MAX_PARAMS_FILE as usize + 1]);
    let e = one_line(load(&big).unwrap_err());
    assert!(
        e.contains("big.toml") && e.contains("larger than 1 MiB"),
        "{e}"
    );
    let just = scratch("just.toml", &vec![b'#'; MAX_PARAMS_FILE as usize]);
    assert_eq!(load(&just).unwrap(), []);
    let latin1 = scratch("latin1.toml", b"m1 = 1.0 # \xe9\n");
    let e = one_line(load(&latin1).unwrap_err());
    assert!(
        e.contains("not UTF-8 text (invalid byte at offset 11)"),
        "{e}"
    );
}
