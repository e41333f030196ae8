//! Reports: the serialisable result of every `ctc` command, and the builders that compute them.
//!
//! This is the JSON contract of the command line (`ctc COMMAND --json` prints one of these
//! types, `--out DIR` writes the same object to a file): a front end — the CLI today, a Python
//! package or an FMU tomorrow — calls a builder ([`analyze`], [`critical`], [`sweep`], [`map`],
//! [`simulate`], [`cycles`], [`hopf_curve`], [`pulse_test`], [`models`], [`sensitivity`],
//! [`mode_sensitivity`], [`robust`], [`frequency`]) and renders the value it gets ([`crate::render`]).
//! `docs/json.md` describes every field; a test checks that page against the serialized output.
//!
//! The policies that used to live in the command line live here too: the default speed range
//! of an analysis ([`default_speed_grid`], [`DEFAULT_RANGE`]), where the Routh–Hurwitz
//! cross-check is evaluated ([`hurwitz_checks`]) and how tracked modes are grouped into curves
//! for the charts ([`mode_curves`]).
//!
//! Units: speeds in m/s (the shipped models' unit) with km/h beside them, eigenvalues in 1/s
//! (real part) and rad/s (imaginary part), frequencies in Hz, angles in rad, times in s.

mod bifurcations;
mod check;
mod dynamics;
mod frequency;
mod generate;
mod grid;
mod info;
mod modes;
mod pulse;
mod robust;
mod sensitivity;
mod stability;

pub use bifurcations::{HopfCurveReport, hopf_curve};
pub use check::{CheckDiagnostic, CheckReport, CheckedModel, check};
pub use dynamics::{CyclesReport, SimulateReport, cycles, simulate};
pub use frequency::{DEFAULT_FREQS, FrequencyReport, FrequencyRequest, frequency};
pub use generate::GenerateReport;
pub use grid::Grid;
pub use info::{ModelReport, doc_line, models};
pub use modes::{ModeCurve, mode_curves};
pub use pulse::{PulsePoint, PulseReport, PulseRequest, pulse_test};
pub use robust::{CriticalStats, RobustReport, quantile, robust, stats};
pub use sensitivity::{
    EigenDerivative, ModeSensitivity, ModeSensitivityReport, REASON_NO_CROSSING, SensitivityReport,
    mode_sensitivity, sensitivity,
};
pub use stability::{
    AnalyzeReport, CriticalReport, DEFAULT_RANGE, HurwitzCheck, MapReport, MapVariant, SweepReport,
    analyze, critical, default_speed_grid, hurwitz_checks, map, sample_indices, sweep,
};
