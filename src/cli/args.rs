//! The raw command line as clap parses it ([`LowArgs`]): strings and paths, nothing resolved.
//! [`super::hi`] turns it into a checked configuration.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// Stability analysis of car–trailer combinations: eigenvalues and modes against speed,
/// critical speeds, parameter sweeps and stability maps of the shipped models.
///
/// Units are SI throughout (m, kg, s, N, rad); speeds are in m/s, with km/h shown beside them.
/// Exit status: 0 on success, 2 on bad input (unknown model, parameter or flag, malformed
/// range, invalid value, unreadable parameter file, unwritable --out), 1 when an analysis fails
/// numerically.
#[derive(Debug, Parser)]
#[command(
    name = "ctc",
    version,
    about,
    long_about,
    max_term_width = 100,
    disable_help_subcommand = true
)]
pub struct LowArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the available models (name, number of states, speed parameter, description).
    Models(ModelsArgs),
    /// Print a model's default parameter file (a starting point for --params FILE).
    Params(ParamsArgs),
    /// Eigenvalues and modes against speed, critical speeds and a Routh–Hurwitz check.
    Analyze(AnalyzeArgs),
    /// Every speed at which the linearised system loses or regains stability.
    Critical(CriticalArgs),
    /// Critical speed against one parameter.
    Sweep(SweepArgs),
    /// Which parameters move the critical speed most: dV_c/dp and the elasticity of every
    /// parameter (exact, from the symbolic derivatives), ranked; with --speed V the derivative
    /// of every eigenvalue at that speed.
    Sensitivity(SensitivityArgs),
    /// Tolerances by Monte Carlo: the distribution of the critical speed when parameters vary
    /// randomly (--vary NAME=DIST), reproducible for a seed.
    Robust(RobustArgs),
    /// Two-parameter stability map: stable, oscillatory or divergent in each grid cell (at most
    /// 1,000,000 cells).
    Map(MapArgs),
    /// Time response of the full nonlinear model from an initial state, under a steering input.
    Simulate(SimulateArgs),
    /// The Hopf point and the branch of limit cycles born there (amplitude, period, stability).
    Cycles(CyclesArgs),
    /// Check a model file: every error with its source line, or a one-line summary.
    Check(super::check::CheckArgs),
    /// Write a model as C (header and source) or as Rust (as in generated/) into a directory.
    Generate(super::generate::GenerateArgs),
    /// Build a Functional Mock-up Unit (FMI 2.0 or 3.0; Model Exchange and/or Co-Simulation).
    Fmu(super::fmu::FmuArgs),
    /// Print a model's derived equations of motion (DSL syntax, or LaTeX with --latex).
    Equations(super::equations::EquationsArgs),
    /// Virtual pulse-steer test (ISO 9815): damping by the amplitude-ratio method vs speed.
    PulseTest(PulseTestArgs),
    /// The Hopf point continued in (parameter, speed): critical speed, l1 and type at each
    /// value, Bautin points (l1 = 0), folds, and the safe speed (the fold of cycles).
    HopfCurve(super::bifurcations::HopfCurveArgs),
    /// Frequency response of one output to one input at each speed (Bode magnitude and phase,
    /// static gain) and the rearward amplification |a_y2 / a_y1| (ISO 14791).
    Frequency(super::frequency::FrequencyArgs),
    /// Print the help of ctc, or of one command (the same as `ctc COMMAND --help`).
    Help(HelpArgs),
}

/// `ctc help` (clap's own help subcommand takes no `--help`; this one does).
#[derive(Debug, Args)]
pub struct HelpArgs {
    /// The command whose help to print, e.g. `map`; default: the help of ctc.
    #[arg(value_name = "COMMAND")]
    pub command: Option<String>,
}

/// `ctc models`.
#[derive(Debug, Args)]
pub struct ModelsArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// `ctc params`.
#[derive(Debug, Args)]
pub struct ParamsArgs {
    /// The model: a name (see `ctc models`), or a `.ctc` model file (a name ending in `.ctc`
    /// or containing a path separator), for which a starting parameter file is printed.
    #[arg(value_name = "MODEL|FILE.ctc")]
    pub model: String,
}

/// The model and its parameters, shared by the analysis commands.
#[derive(Debug, Args)]
pub struct ModelArgs {
    /// The model: a name (see `ctc models`), or a `.ctc` model file (a name ending in `.ctc`
    /// or containing a path separator), derived at start-up.
    #[arg(value_name = "MODEL|FILE.ctc", default_value = ctc::registry::DEFAULT_MODEL)]
    pub model: String,
    /// A complete parameter file (flat TOML `name = value`, SI units; a regular file of at most
    /// 1 MiB); default: the model's shipped parameters (`ctc params MODEL`); required for a
    /// model file.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override one parameter, e.g. `--set m2=1500`; repeatable, applied in order.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Give a `const` of a model file another value, e.g. `--const N=4` (one template,
    /// several sizes: docs/dsl.md); repeatable. Model files only.
    #[arg(long = "const", value_name = "NAME=VALUE")]
    pub consts: Vec<String>,
}

/// Where results go.
#[derive(Debug, Args)]
pub struct OutArgs {
    /// Write CSV tables, SVG plots, JSON and the parameters used into DIR (created if needed;
    /// written atomically: a failed run leaves nothing behind).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the results as JSON on stdout instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// `--speeds FROM:TO:N` or `--speed V`: the speeds of a linear analysis (`analyze`,
/// `frequency`). The help of `--speeds` is `analyze`'s; a command that words it otherwise
/// changes it with `#[command(mut_arg("speeds", ...))]`.
#[derive(Debug, Args)]
pub struct SpeedsArgs {
    /// The speeds [m/s]: N equally spaced values from FROM to TO, e.g. `10:60:251`. Default: a
    /// range around the critical speed.
    /// (`V:V:1` is the single speed V.)
    #[arg(long, value_name = "FROM:TO:N", allow_hyphen_values = true)]
    pub speeds: Option<String>,
    /// A single speed [m/s]: the same as `--speeds V:V:1`.
    #[arg(
        long,
        value_name = "V",
        conflicts_with = "speeds",
        allow_hyphen_values = true
    )]
    pub speed: Option<f64>,
}

/// `--range FROM:TO`: the speed range a critical-speed or Hopf search covers. The help is
/// `critical`'s; a command that says what it searches for changes it with
/// `#[command(mut_arg("range", ...))]`.
#[derive(Debug, Args)]
pub struct RangeArgs {
    /// The speed range searched [m/s], e.g. `1:100` (the default).
    #[arg(long, value_name = "FROM:TO", allow_hyphen_values = true)]
    pub range: Option<String>,
}

/// `ctc analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub speeds: SpeedsArgs,
    #[command(flatten)]
    pub out: OutArgs,
}

/// `ctc critical`.
#[derive(Debug, Args)]
pub struct CriticalArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub search: RangeArgs,
    /// Print JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
}

/// `ctc sensitivity`.
#[derive(Debug, Args)]
#[command(mut_arg("range", |a| a.help(
    "The speed range searched for the critical speed [m/s], e.g. `1:100` (the default)"
)))]
pub struct SensitivityArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub search: RangeArgs,
    /// Instead of the critical speed's sensitivities: the derivative of every eigenvalue with
    /// respect to every parameter at this speed [m/s].
    #[arg(
        long,
        value_name = "V",
        conflicts_with = "range",
        allow_hyphen_values = true
    )]
    pub speed: Option<f64>,
    #[command(flatten)]
    pub out: OutArgs,
}

/// `ctc robust`.
#[derive(Debug, Args)]
#[command(mut_arg("range", |a| a.help(
    "The speed range searched for each sample's critical speed [m/s], e.g. `1:100` (the default)"
)))]
pub struct RobustArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// A varied parameter and its distribution: `NAME=uniform:LO:HI`, `NAME=normal:MEAN:SD` or
    /// `NAME=pct:P` (uniform within ±P % of the parameter's value); repeatable, at least one.
    #[arg(
        long,
        value_name = "NAME=DIST",
        required = true,
        allow_hyphen_values = true
    )]
    pub vary: Vec<String>,
    /// The number of samples (default 1000, at most 1,000,000).
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// The seed of the random streams (default 0): the same seed gives the same samples,
    /// whatever the number of threads.
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// A speed limit [km/h]: the probability that the critical speed falls below it is reported.
    #[arg(long = "limit-kmh", value_name = "V", allow_hyphen_values = true)]
    pub limit_kmh: Option<f64>,
    #[command(flatten)]
    pub search: RangeArgs,
    #[command(flatten)]
    pub out: OutArgs,
}

/// `ctc sweep`.
#[derive(Debug, Args)]
#[command(mut_arg("range", |a| a.help(
    "The speed range searched for each value [m/s], e.g. `1:100` (the default)"
)))]
pub struct SweepArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The parameter varied (not the speed), e.g. `lh2`.
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// Its values: N equally spaced from FROM to TO, e.g. `3:7:41` (N at most 10000).
    #[arg(long, value_name = "FROM:TO:N", allow_hyphen_values = true)]
    pub values: String,
    #[command(flatten)]
    pub search: RangeArgs,
    #[command(flatten)]
    pub out: OutArgs,
}

/// `ctc map`.
#[derive(Debug, Args)]
pub struct MapArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The horizontal axis: a parameter (or the speed) and N values, e.g. `C3:0:100000:51`.
    /// The grid (N of --x times N of --y, times the number of maps with --variant) may have
    /// at most 1,000,000 cells.
    #[arg(long, value_name = "NAME:FROM:TO:N", allow_hyphen_values = true)]
    pub x: String,
    /// The vertical axis, e.g. `V:1:50:50`.
    #[arg(long, value_name = "NAME:FROM:TO:N", allow_hyphen_values = true)]
    pub y: String,
    /// A variant whose stability boundary is drawn too: overrides `NAME=VALUE[,NAME=VALUE…]`
    /// on top of the parameters, e.g. `--variant f=2.0 --variant mc=1600`; repeatable.
    #[arg(long, value_name = "NAME=VALUE,…")]
    pub variant: Vec<String>,
    #[command(flatten)]
    pub out: OutArgs,
}

/// `ctc simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The speed [m/s]; default: the speed in the parameters.
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Initial value of one state, e.g. `--x0 vy1=0.1`; repeatable; unnamed states start at 0.
    #[arg(long, value_name = "STATE=VALUE", allow_hyphen_values = true)]
    pub x0: Vec<String>,
    /// The steering input: `none`, `steer-pulse:AMP:DURATION` (rad, s) or
    /// `steer-sine:AMP:FREQ_HZ:CYCLES`.
    #[arg(long, value_name = "INPUT", allow_hyphen_values = true)]
    pub input: Option<String>,
    /// End time [s] (default 10).
    #[arg(long = "t-end", value_name = "T", allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// Output sample interval [s] (default 0.01); at most 1,000,000 samples (--t-end / --dt).
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    pub dt: Option<f64>,
    #[command(flatten)]
    pub out: OutArgs,
}

/// `ctc cycles`.
#[derive(Debug, Args)]
#[command(mut_arg("range", |a| a.help(
    "The speed range searched for the Hopf point [m/s], e.g. `1:100` (the default)"
)))]
pub struct CyclesArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub search: RangeArgs,
    /// The state whose amplitude is reported (default: the articulation angle).
    #[arg(long, value_name = "STATE")]
    pub state: Option<String>,
    /// Stop after this many orbits (default 120, at most 1000).
    #[arg(long, value_name = "N")]
    pub max_points: Option<usize>,
    /// Stop when the amplitude exceeds this (default 0.5, in the state's unit).
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub max_amplitude: Option<f64>,
    #[command(flatten)]
    pub out: OutArgs,
}

/// `ctc pulse-test`.
#[derive(Debug, Args)]
pub struct PulseTestArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The speeds [m/s]: N equally spaced from FROM to TO, e.g. `15:30:6` (`V:V:1`: one speed).
    #[arg(long, value_name = "FROM:TO:N", allow_hyphen_values = true)]
    pub speeds: String,
    /// The steering pulse height [rad] (default 0.01).
    #[arg(long, value_name = "RAD", allow_hyphen_values = true)]
    pub amp: Option<f64>,
    /// Scale the pulse so that the car's peak lateral acceleration reaches G [g], e.g. 0.2.
    #[arg(
        long = "target-ay",
        value_name = "G",
        conflicts_with = "amp",
        allow_hyphen_values = true
    )]
    pub target_ay: Option<f64>,
    /// The pulse length [s] (default 0.5).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// The simulated time [s] (default 60).
    #[arg(long = "t-end", value_name = "T", allow_hyphen_values = true)]
    pub t_end: Option<f64>,
    /// The signal evaluated (a state or output; default: the articulation angle).
    #[arg(long, value_name = "NAME")]
    pub signal: Option<String>,
    #[command(flatten)]
    pub out: OutArgs,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    /// The `(help, value name)` of flag `arg` of subcommand `sub`.
    fn flag(sub: &str, arg: &str) -> (String, String) {
        let cmd = LowArgs::command();
        let a = cmd
            .find_subcommand(sub)
            .and_then(|s| s.get_arguments().find(|a| a.get_id() == arg).cloned())
            .unwrap_or_else(|| panic!("{sub} --{arg}"));
        let help = a.get_help().map(ToString::to_string).unwrap_or_default();
        let name = a.get_value_names().map_or("", |n| n[0].as_str()).to_owned();
        (help, name)
    }

    /// Guards the shared [`RangeArgs`] and [`SpeedsArgs`]: clap accepts the command (the
    /// `conflicts_with` of `--speed` still names a flag), and each command keeps its own help
    /// for the shared flag (its `mut_arg` applied), `hopf-curve` its value name `V1:V2`.
    #[test]
    fn shared_speed_flags_keep_each_commands_help() {
        LowArgs::command().debug_assert();
        let ranges = [
            "critical",
            "sensitivity",
            "robust",
            "sweep",
            "cycles",
            "hopf-curve",
        ];
        let helps: Vec<(String, String)> = ranges.iter().map(|c| flag(c, "range")).collect();
        for (i, (help, name)) in helps.iter().enumerate() {
            assert!(
                help.starts_with("The speed range searched"),
                "{}: {help}",
                ranges[i]
            );
            let want = if ranges[i] == "hopf-curve" {
                "V1:V2"
            } else {
                "FROM:TO"
            };
            assert_eq!(name, want, "{}", ranges[i]);
            for (j, other) in helps.iter().enumerate().skip(i + 1) {
                assert_ne!(help, &other.0, "{} and {}", ranges[i], ranges[j]);
            }
        }
        let (analyze, frequency) = (flag("analyze", "speeds"), flag("frequency", "speeds"));
        assert!(
            analyze.0.contains("around the critical speed"),
            "{analyze:?}"
        );
        assert!(
            frequency.0.contains("the parameter set's speed"),
            "{frequency:?}"
        );
        assert_eq!(flag("analyze", "speed"), flag("frequency", "speed"));
    }
}
