//! The `ctc` command line: clap parses [`args::LowArgs`], [`hi`] resolves it, the command
//! modules run the analysis library and print or write the results.
//!
//! Errors are one line on stderr, `error: ...`, naming the input at fault; exit status 2 for
//! bad input (including clap's usage errors), 1 when an analysis fails numerically, 0 on
//! success. Nothing panics on bad input, and `--out` is written atomically
//! ([`ctc::render::output::OutDir`]), so a failed run leaves no files; an interrupted one (SIGINT,
//! SIGTERM, SIGHUP) neither: the handler removes the staging directories and exits with status
//! 128 + the signal's number.

mod args;
mod check;
mod dynamics;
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
                LinearError::BadAxis { .. } | LinearError::InvalidRange { .. } => 2,
            },
            CliError::Nonlinear(e) => dynamics::exit_code(e),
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
    let result = match &args.command {
        Command::Models(a) => info::models(a),
        Command::Params(a) => info::params(a),
        Command::Analyze(a) => stability::analyze(a),
        Command::Critical(a) => stability::critical(a),
        Command::Sweep(a) => stability::sweep(a),
        Command::Map(a) => stability::map(a),
        Command::Simulate(a) => dynamics::simulate(a),
        Command::Cycles(a) => dynamics::cycles(a),
        Command::Check(a) => check::check(a),
        Command::Generate(a) => generate::generate(a),
        Command::PulseTest(a) => pulse::pulse_test(a),
        Command::Help(a) => return help(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`ctc analyze --json | head`) is the reader's choice, not an error.
        Err(CliError::Stdout(e)) if e.kind() == io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
        // A model file's diagnostics: rendered with their source lines, as a compiler does.
        Err(CliError::Registry(RegistryError::ModelFile(e))) => {
            let _ = write!(io::stderr().lock(), "{}", e.render(check::stderr_color()));
            ExitCode::from(2)
        }
        Err(e) => {
            let line = e
                .to_string()
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            let line = ctc::render::text::compact_numbers(&line);
            let _ = writeln!(io::stderr().lock(), "error: {line}");
            ExitCode::from(e.exit_code())
        }
    }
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
            } else if let Some(clap::error::ContextValue::String(s)) =
                e.get(ContextKind::SuggestedArg)
            {
                line.push_str(&format!("; did you mean `{s}`?"));
            }
            line.push_str("; see `ctc --help`");
            let _ = writeln!(io::stderr().lock(), "{line}");
            ExitCode::from(2)
        }
    }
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
