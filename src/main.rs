//! The `ctc` command line: stability analysis of car–trailer combinations (see `ctc --help`).

#![warn(clippy::too_many_lines)]

fn main() -> std::process::ExitCode {
    ctc::cli::main()
}
