//! The `ctc` command line: clap parses [`args::LowArgs`], [`hi`] resolves it, the command
//! modules run the analysis library and print or write the results.
//!
//! Errors are one line on stderr, `error: ...`, naming the input at fault; exit status 2 for
//! bad input (including clap's usage errors), 1 when an analysis fails numerically, 0 on
//! success. Nothing panics on bad input, and `--out` is written atomically
//! ([`ctc::render::output::OutDir`]), so a failed run leaves no files; an interrupted one (SIGINT,
//! SIGTERM, SIGHUP) neither: the handler removes the staging directories and exits with status
//! 128 + the signal's number.
//!
//! [`run_captured`] runs one command line in-process and returns what it would print (the
//! Python package `ctc_dynamics` calls it with `--json`), or the one-line error it would give.

mod args;
mod bifurcations;
mod check;
mod dynamics;
mod equations;
mod fmu;
mod frequency;
mod generate;
mod hi;
mod info;
mod pulse;
mod stability;

use ctc::core::CoreError;
use std::io::{self, Write};
use std::process::ExitCode;

use clap::error::{ContextKind, ErrorKind};
use clap::{CommandFactory, Parser};
use ctc::linear::LinearError;
use ctc::registry::RegistryError;
use ctc::render::RenderError;
use ctc::render::output::OutputError;
use ctc::render::plot::PlotError;

use args::{Command, LowArgs};

/// Everything a command can fail with, and so the exit status.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input found by the command line itself (a malformed range, an unknown axis).
    #[error("{0}")]
    Usage(String),
    /// Unknown model or bad parameters.
    #[error(transparent)]
    Registry(#[from] RegistryError),
    /// The `--out` directory cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The linear analysis failed.
    #[error(transparent)]
    Linear(#[from] LinearError),
    /// The nonlinear analysis failed (or its inputs are bad).
    #[error(transparent)]
    Nonlinear(#[from] ctc::nonlinear::NonlinearError),
    /// The frequency response failed (or the model lacks output Jacobians).
    #[error(transparent)]
    Frequency(#[from] ctc::linear::frequency::FrequencyError),
    /// A plot could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// Writing to stdout failed.
    #[error("cannot write to stdout: {0}")]
    Stdout(#[from] io::Error),
    /// JSON serialization failed.
    #[error("cannot serialize the results as JSON: {0}")]
    Json(#[from] serde_json::Error),
}

impl CliError {
    /// 2 for bad input, 1 for a failed analysis.
    fn exit_code(&self) -> u8 {
        match self {
            CliError::Usage(_) | CliError::Registry(_) | CliError::Output(_) => 2,
            CliError::Linear(e) => match e {
                LinearError::Core(e) => core_exit_code(e),
                LinearError::InvalidPolynomial { .. } => 1,
                LinearError::BadAxis { .. }
                | LinearError::InvalidRange { .. }
                | LinearError::NoDerivatives { .. } => 2,
            },
            CliError::Nonlinear(e) => dynamics::exit_code(e),
            CliError::Frequency(e) => frequency::exit_code(e),
            CliError::Plot(_) | CliError::Stdout(_) | CliError::Json(_) => 1,
        }
    }
}

impl From<RenderError> for CliError {
    fn from(e: RenderError) -> Self {
        match e {
            RenderError::Output(e) => CliError::Output(e),
            RenderError::Plot(e) => CliError::Plot(e),
        }
    }
}

/// 2 for an error in what was asked for, 1 for a numerical failure.
pub(crate) fn core_exit_code(e: &CoreError) -> u8 {
    if e.is_input_error() { 2 } else { 1 }
}

/// Parses the command line, runs the command and reports errors; the process's exit status.
pub fn main() -> ExitCode {
    clean_up_on_signals();
    let args = match LowArgs::try_parse() {
        Ok(args) => args,
        Err(e) => return clap_error(e),
    };
    if let Command::Help(a) = &args.command {
        return help(a);
    }
    match dispatch(&args.command) {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`ctc analyze --json | head`) is the reader's choice, not an error.
        Err(CliError::Stdout(e)) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        // A model file's diagnostics: rendered with their source lines, as a compiler does.
        Err(CliError::Registry(RegistryError::ModelFile(e))) => {
            let _ = write!(io::stderr().lock(), "{}", e.render(check::stderr_color()));
            ExitCode::from(2)
        }
        Err(e) => {
            let _ = writeln!(io::stderr().lock(), "error: {}", error_line(&e));
            ExitCode::from(e.exit_code())
        }
    }
}

/// Runs one command (any but `help`).
fn dispatch(command: &Command) -> Result<(), CliError> {
    match command {
        Command::Models(a) => info::models(a),
        Command::Params(a) => info::params(a),
        Command::Analyze(a) => stability::analyze(a),
        Command::Critical(a) => stability::critical(a),
        Command::Sweep(a) => stability::sweep(a),
        Command::Sensitivity(a) => stability::sensitivity(a),
        Command::Robust(a) => stability::robust(a),
        Command::Map(a) => stability::map(a),
        Command::Simulate(a) => dynamics::simulate(a),
        Command::Cycles(a) => dynamics::cycles(a),
        Command::Check(a) => check::check(a),
        Command::Generate(a) => generate::generate(a),
        Command::Fmu(a) => fmu::fmu(a),
        Command::Equations(a) => equations::equations(a),
        Command::PulseTest(a) => pulse::pulse_test(a),
        Command::HopfCurve(a) => bifurcations::hopf_curve(a),
        Command::Frequency(a) => frequency::frequency(a),
        Command::Help(a) => {
            help(a);
            Ok(())
        }
    }
}

/// The error's message on one line, as `ctc` prints it after `error: `.
fn error_line(e: &CliError) -> String {
    let line = e
        .to_string()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    ctc::render::text::compact_numbers(&line)
}

/// How an in-process run ([`run_captured`]) failed: the text `ctc` prints on stderr and its
/// exit status.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunError {
    /// What `ctc` prints on stderr, without the `error: ` prefix and the final newline (a model
    /// file's diagnostics: every one with its source lines, uncoloured).
    pub message: String,
    /// The exit status: 2 for bad input, 1 for a failed analysis.
    pub exit_code: u8,
}

/// Runs the command line `argv` (`argv[0]` is the program name) in this process as `ctc` would
/// and returns what it prints on stdout, or the error it reports. The same parser, flag checks,
/// analyses and renderings as the binary; the help of a command (`--help`) is an error of
/// status 0 whose message is the help text.
pub fn run_captured<I, T>(argv: I) -> Result<String, RunError>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let args = LowArgs::try_parse_from(argv).map_err(|e| match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => RunError {
            message: e.render().to_string(),
            exit_code: 0,
        },
        _ => RunError {
            message: clap_error_line(&e).trim_start_matches("error: ").to_owned(),
            exit_code: 2,
        },
    })?;
    let previous = CAPTURE.with(|c| c.replace(Some(String::new())));
    let result = dispatch(&args.command);
    let captured = CAPTURE.with(|c| c.replace(previous)).unwrap_or_default();
    match result {
        Ok(()) => Ok(captured),
        Err(CliError::Registry(RegistryError::ModelFile(e))) => Err(RunError {
            message: e
                .render(false)
                .trim_end()
                .trim_start_matches("error: ")
                .to_owned(),
            exit_code: 2,
        }),
        Err(e) => Err(RunError {
            message: error_line(&e),
            exit_code: e.exit_code(),
        }),
    }
}

/// The help text of `ctc COMMAND` (`ctc --help` without a command), as `--help` prints it.
pub fn help_text(command: Option<&str>) -> String {
    let argv = std::iter::once("ctc").chain(command).chain(["--help"]);
    match LowArgs::try_parse_from(argv) {
        Err(e) => e.render().to_string(),
        Ok(_) => String::new(),
    }
}

thread_local! {
    /// Where [`print`] writes instead of stdout during a [`run_captured`] on this thread.
    static CAPTURE: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Help and version go to stdout with status 0; a usage error becomes one line on stderr
/// (clap's message, its tip if any, and a pointer to `--help`) with status 2.
fn clap_error(e: clap::Error) -> ExitCode {
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            // `ctc` alone: a short usage on stderr (the full help is `ctc --help`).
            let _ = write!(io::stderr().lock(), "{}", short_usage());
            ExitCode::from(2)
        }
        _ => {
            let _ = writeln!(io::stderr().lock(), "{}", clap_error_line(&e));
            ExitCode::from(2)
        }
    }
}

/// A usage error on one line: clap's message, its tip if any, and a pointer to `--help`.
fn clap_error_line(e: &clap::Error) -> String {
    let rendered = e.render().to_string();
    let mut lines = rendered.lines().map(str::trim);
    let first = lines.next().unwrap_or("error: invalid command line");
    let mut line = if first.starts_with("error:") {
        first.to_owned()
    } else {
        format!("error: {first}")
    };
    // "the following required arguments were not provided:" lists them below.
    if line.ends_with(':') {
        let items: Vec<&str> = lines.by_ref().take_while(|l| !l.is_empty()).collect();
        line.push(' ');
        line.push_str(&items.join(", "));
    }
    if let Some(tip) = lines.find(|l| l.starts_with("tip:")) {
        line.push_str(&format!("; {tip}"));
    } else if let Some(clap::error::ContextValue::String(s)) = e.get(ContextKind::SuggestedArg) {
        line.push_str(&format!("; did you mean `{s}`?"));
    }
    line.push_str("; see `ctc --help`");
    line
}

/// `ctc help [COMMAND]`: exactly what `ctc [COMMAND] --help` prints (an unknown command is
/// the same one-line error as `ctc COMMAND` gives).
fn help(args: &args::HelpArgs) -> ExitCode {
    let argv = std::iter::once("ctc")
        .chain(args.command.as_deref())
        .chain(["--help"]);
    match LowArgs::try_parse_from(argv) {
        Err(e) => clap_error(e),
        // `--help` always ends the parse with DisplayHelp; nothing else can parse.
        Ok(_) => ExitCode::SUCCESS,
    }
}

/// The usage printed for `ctc` without a command: four lines, the commands named from the
/// parser itself.
fn short_usage() -> String {
    let cmd = LowArgs::command();
    let names: Vec<&str> = cmd
        .get_subcommands()
        .map(|c| c.get_name())
        .filter(|n| *n != "help")
        .collect();
    format!(
        "Usage: ctc <COMMAND> [OPTIONS]\n\
         Stability analysis of car–trailer combinations.\n\
         Commands: {}\n\
         See `ctc --help` for all commands, `ctc help COMMAND` for one.\n",
        names.join(", ")
    )
}

/// On SIGINT, SIGTERM or SIGHUP: remove the staging directories of `--out` (nothing
/// half-written stays behind) and exit with status 128 + the signal's number, as a shell
/// reports a process killed by it.
#[cfg(unix)]
fn clean_up_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    // Without the handler (it cannot be installed) a signal kills the process as before; the
    // next run sweeps what it leaves.
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signo) = signals.forever().next() {
            ctc::render::output::remove_staging_dirs();
            std::process::exit(128 + signo);
        }
    });
}

#[cfg(not(unix))]
fn clean_up_on_signals() {}

/// Writes `text` to stdout.
pub(crate) fn print(text: &str) -> Result<(), CliError> {
    let captured = CAPTURE.with(|c| match c.borrow_mut().as_mut() {
        Some(buf) => {
            buf.push_str(text);
            true
        }
        None => false,
    });
    if captured {
        return Ok(());
    }
    let mut out = io::stdout().lock();
    out.write_all(text.as_bytes())?;
    out.flush()?;
    Ok(())
}

/// Writes `value` as pretty JSON and a newline to stdout.
pub(crate) fn print_json<T: serde::Serialize + ?Sized>(value: &T) -> Result<(), CliError> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    print(&text)
}

/// The `--out` directory asked for, opened for atomic writing (before the analysis runs, so a
/// bad target fails fast).
pub(crate) fn open_out(
    args: &args::OutArgs,
) -> Result<Option<ctc::render::output::OutDir>, CliError> {
    Ok(args
        .out
        .as_deref()
        .map(ctc::render::output::OutDir::create)
        .transpose()?)
}

/// Commits `out` into place; the directory written.
pub(crate) fn finish(out: ctc::render::output::OutDir) -> Result<std::path::PathBuf, CliError> {
    let target = out.target().to_owned();
    out.commit()?;
    Ok(target)
}

/// `"\nWrote results to DIR\n"`, or nothing without `--out`.
pub(crate) fn written_text(dir: Option<&std::path::Path>) -> String {
    dir.map_or_else(String::new, |d| {
        format!("\nWrote results to {}\n", d.display())
    })
}
