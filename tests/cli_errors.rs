//! End-to-end tests of bad input: every class gives exit status 2, nothing on stdout and one
//! line on stderr (`error: ...`) that names the input at fault — never a panic.

mod cli_support;

use cli_support::{bad_input, ctc};

#[track_caller]
fn check(args: &[&str], wants: &[&str]) {
    let line = bad_input(args);
    for w in wants {
        assert!(line.contains(w), "ctc {args:?}: {line:?} lacks {w:?}");
    }
}

#[test]
fn unknown_model_suggests_the_closest_and_lists_all() {
    check(
        &["analyze", "estn"],
        &[
            "unknown model `estn`",
            "did you mean `estm`?",
            "pacejka_stm",
        ],
    );
    check(
        &["critical", "quarter_car"],
        &["unknown model `quarter_car`", "trailer_ex14"],
    );
    check(&["params", "pacejka"], &["unknown model `pacejka`"]);
}

#[test]
fn unknown_parameter_suggests_the_closest() {
    check(
        &["analyze", "--set", "m22=1500"],
        &["unknown parameter `m22`", "did you mean `m2`?"],
    );
    check(
        &["critical", "pacejka_stm", "--set", "c3=1"],
        &["`c3`", "did you mean `C3`?"],
    );
    check(
        &["sweep", "--param", "lh", "--values", "3:7:5"],
        &["--param", "`lh`", "did you mean"],
    );
    check(
        &["map", "--x", "C3:0:1:3", "--y", "vx:1:50:4"],
        &["--x", "`C3`"],
    );
}

#[test]
fn unknown_flags_and_subcommands_are_one_line_too() {
    check(&["analyze", "--frobnicate"], &["--frobnicate"]);
    check(&["analyze", "--sett", "m2=1"], &["--sett", "--set"]);
    check(&["analyse"], &["analyse", "analyze"]);
    check(&["sweep", "--values", "3:7:5"], &["--param"]);
}

#[test]
fn malformed_ranges_name_the_flag() {
    check(
        &["analyze", "--speeds", "10:60"],
        &["--speeds `10:60`", "FROM:TO:N"],
    );
    check(
        &["analyze", "--speeds", "10:60:1"],
        &["--speeds", "N = 1", "needs FROM = TO"],
    );
    check(
        &["analyze", "--speeds", "10:60:0"],
        &["--speeds", "N must be"],
    );
    check(
        &["analyze", "--speeds", "60:10:5"],
        &["FROM must be below TO"],
    );
    check(&["analyze", "--speeds", "a:10:5"], &["`a` is not a number"]);
    check(&["critical", "--range", "1:2:3"], &["--range", "FROM:TO"]);
    check(
        &["sweep", "--param", "lh2", "--values", "3:7"],
        &["--values"],
    );
    check(
        &["map", "--x", "m2:1", "--y", "vx:1:50:4"],
        &["--x", "NAME:FROM:TO:N"],
    );
    check(
        &["map", "--x", "vx:1:50:4", "--y", "vx:1:2:3"],
        &["both vary `vx`"],
    );
    check(
        &[
            "map",
            "pacejka_stm",
            "--x",
            "C3:0:1:3",
            "--y",
            "V:1:50:4",
            "--variant",
            "f",
        ],
        &["--variant", "NAME=VALUE"],
    );
}

#[test]
fn non_finite_and_non_numeric_values_are_rejected() {
    check(&["analyze", "--set", "m2=nan"], &["`m2`", "not finite"]);
    check(&["analyze", "--set", "m2=inf"], &["`m2`", "not finite"]);
    check(&["analyze", "--set", "m2=heavy"], &["`m2`", "not a number"]);
    check(
        &["analyze", "--set", "m2"],
        &["malformed override `m2`", "NAME=VALUE"],
    );
    check(
        &["analyze", "--speeds", "10:inf:5"],
        &["--speeds", "not a finite number"],
    );
}

#[test]
fn non_positive_speed_mass_or_inertia_names_the_parameter() {
    check(&["analyze", "--set", "m2=-5"], &["`m2` = -5", "m2 > 0"]);
    check(&["analyze", "--set", "Iz1=0"], &["`Iz1` = 0", "Iz1 > 0"]);
    check(
        &["critical", "pacejka_stm", "--set", "Ic=-1"],
        &["`Ic`", "Ic > 0"],
    );
    check(&["analyze", "--set", "vx=0"], &["`vx` = 0", "vx > 0"]);
    check(
        &["analyze", "--speeds", "0:60:5"],
        &["--speeds 0:60:5", "`vx` = 0"],
    );
    check(
        &["analyze", "--speeds", "-10:60:5"],
        &["--speeds", "`vx` = -10"],
    );
    check(&["critical", "--range", "0:60"], &["--range", "vx > 0"]);
    check(
        &["sweep", "--param", "m2", "--values", "-100:100:3"],
        &["--values", "m2 > 0"],
    );
    check(
        &["map", "--x", "m2:0:2000:3", "--y", "vx:1:50:4"],
        &["--x", "m2 > 0"],
    );
}

#[test]
fn damper_outside_its_admissible_region_names_the_parameter() {
    check(
        &["analyze", "--set", "d1r_C=1.5"],
        &["`d1r_C`", "d1r_C <= 1"],
    );
    check(&["analyze", "--set", "d2c_B=0"], &["`d2c_B`", "d2c_B > 0"]);
}

#[test]
fn bad_parameter_files_name_the_file_and_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.toml");
    check(
        &["analyze", "--params", missing.to_str().unwrap()],
        &["cannot read parameter file", "missing.toml"],
    );
    let defaults = ctc(&["params", "estm"]).stdout;
    let write = |name: &str, text: String| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_owned()
    };
    let syntax = write("syntax.toml", format!("{defaults}\nm1 = = 3\n"));
    let line = defaults.lines().count() + 2;
    check(
        &["analyze", "--params", &syntax],
        &["syntax.toml", &format!("line {line}"), "TOML"],
    );
    let unknown = write("unknown.toml", defaults.replace("m2 =", "m22 ="));
    check(
        &["analyze", "--params", &unknown],
        &["unknown parameter `m22`", "did you mean `m2`?"],
    );
    let no_m2: String = defaults
        .lines()
        .filter(|l| !l.starts_with("m2 "))
        .map(|l| format!("{l}\n"))
        .collect();
    let missing_param = write("no_m2.toml", no_m2);
    check(
        &["analyze", "--params", &missing_param],
        &["`m2` is missing", "no_m2.toml"],
    );
    let text = write(
        "text.toml",
        defaults.replace("m2 = 1880.0", "m2 = \"1880\""),
    );
    check(
        &["analyze", "--params", &text],
        &["`m2`", "not a number", "text.toml"],
    );
    let nan = write("nan.toml", defaults.replace("m2 = 1880.0", "m2 = nan"));
    check(&["analyze", "--params", &nan], &["`m2`", "not finite"]);
    let negative = write("neg.toml", defaults.replace("m2 = 1880.0", "m2 = -1880.0"));
    check(
        &["analyze", "--params", &negative],
        &["`m2` = -1880", "m2 > 0"],
    );
}

#[test]
fn unwritable_out_is_an_error_before_any_work() {
    // /proc refuses new directories even to root, unlike permission bits.
    check(
        &["analyze", "--out", "/proc/ctc-test-out"],
        &["cannot write output directory", "/proc/ctc-test-out"],
    );
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "").unwrap();
    check(
        &["analyze", "--out", file.to_str().unwrap()],
        &["is not a directory"],
    );
    let under_file = file.join("run");
    check(
        &["analyze", "--out", under_file.to_str().unwrap()],
        &["not an existing directory"],
    );
}

#[test]
fn help_and_version_succeed_on_stdout() {
    for args in [
        &["--help"][..],
        &["--version"],
        &["analyze", "--help"],
        &["help", "map"],
    ] {
        let r = ctc(args);
        assert_eq!(r.code, 0, "{args:?}");
        assert!(!r.stdout.is_empty() && r.stderr.is_empty(), "{args:?}");
    }
    // No subcommand: the help on stderr and status 2.
    let r = ctc(&[]);
    assert_eq!(r.code, 2);
    assert!(r.stdout.is_empty() && r.stderr.contains("Usage"));
}
