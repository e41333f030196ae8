//! The `ctc` command line: stability analysis of car–trailer combinations (see `ctc --help`).

#![warn(clippy::too_many_lines)]

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
