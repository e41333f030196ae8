//! The native module `ctc_dynamics._native`: one function per `ctc` command, each running the
//! command line's own parser, flag checks, analysis and JSON rendering
//! ([`ctc::cli::run_captured`]) with the GIL released, and returning the printed text.
//!
//! The Python layer (`ctc_dynamics/__init__.py`) builds the flags from keyword arguments,
//! parses the JSON into dicts with NumPy arrays and raises `CtcError` for a failure.

use pyo3::prelude::*;

/// Runs `ctc COMMAND ARGS…` in-process without the GIL: `(0, stdout)` on success, or
/// `(status, message)` with the exit status and the one-line error `ctc` prints (status 0: the
/// help text asked for with `--help`).
fn run(py: Python<'_>, command: &str, args: Vec<String>) -> (u8, String) {
    let argv: Vec<String> = ["ctc".to_owned(), command.to_owned()]
        .into_iter()
        .chain(args)
        .collect();
    py.detach(move || match ctc::cli::run_captured(argv) {
        Ok(text) => (0, text),
        Err(e) => (e.exit_code.max(1), e.message),
    })
}

macro_rules! command {
    ($($fn_name:ident => $command:literal),* $(,)?) => {
        $(
            #[doc = concat!("`ctc ", $command, " ARGS…`: `(0, stdout)` or `(exit status, error message)`.")]
            #[pyfunction]
            fn $fn_name(py: Python<'_>, args: Vec<String>) -> (u8, String) {
                run(py, $command, args)
            }
        )*
        /// Registers the command functions.
        fn add_commands(m: &Bound<'_, PyModule>) -> PyResult<()> {
            $( m.add_function(wrap_pyfunction!($fn_name, m)?)?; )*
            Ok(())
        }
    };
}

command! {
    models => "models",
    params => "params",
    analyze => "analyze",
    critical => "critical",
    sweep => "sweep",
    map => "map",
    simulate => "simulate",
    cycles => "cycles",
}

/// The text `ctc COMMAND --help` prints (`ctc --help` for `None`).
#[pyfunction]
#[pyo3(signature = (command=None))]
fn help_text(command: Option<&str>) -> String {
    ctc::cli::help_text(command)
}

/// The native half of `ctc_dynamics`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    add_commands(m)?;
    m.add_function(wrap_pyfunction!(help_text, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
