//! The command line: subcommands and the error boundary (errors are printed, never a
//! panic backtrace).

use clap::{Parser, Subcommand};

use super::bench_cmd::{self, BenchArgs};
use super::biodynamics_cmd::{self, BiodynamicsArgs};
use super::calibrate_cmd::{self, CalibrateArgs};
use super::devices_cmd::{self, DevicesArgs};
use super::export_cmd::{self, ExportArgs};
use super::freq_cmd::{self, FreqArgs};
use super::iso2631_cmd::{self, Iso2631Args};
use super::merge_cmd::{self, MergeArgs};
use super::modes_cmd::{self, ModesArgs};
use super::optimize_cmd::{self, OptimizeArgs};
use super::report_cmd::{self, ReportArgs};
use super::run_cmd::{self, RunArgs};
use super::simulate_cmd::{self, SimulateArgs};
use super::validate_cmd::{self, ValidateArgs};

/// ridesweep — how road vibration reaches a seated driver, and for how long they may ride.
///
/// Monte Carlo sweeps of a 7-DOF nonlinear vehicle with a seat and an 11-DOF seated occupant
/// (Qassem et al.), driven by random-plus-harmonic roads, passive or with a sliding-mode
/// active suspension; integrated on the GPU (WGSL via wgpu) or the f64 CPU reference path,
/// judged by ISO 2631.
///
/// Start with `ridesweep modes configs/paper.toml` (what the model is), then
/// `ridesweep simulate configs/paper.toml` (one ride), then `ridesweep run
/// configs/study_paper.toml --out runs/paper` (the Monte Carlo study: open
/// runs/paper/report.md).
#[derive(Parser, Debug)]
#[command(name = "ridesweep", version, about, long_about, verbatim_doc_comment)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// The linearised model: natural frequencies, damping ratios, dominant degrees of
    /// freedom, the fastest eigenvalue and the RK4 step limit, and a parameter sanity report.
    Modes(ModesArgs),
    /// Frequency-domain solution of the linearised model: transfer functions, response PSDs
    /// and rms for the configured road, transmissibility (CSV and SVG plots).
    Freq(FreqArgs),
    /// The occupant's biodynamic responses (apparent mass, impedance, seat-to-head and
    /// floor-to-seat transmissibility, static deflections) against ISO 5982 and Fairley &
    /// Griffin.
    Biodynamics(BiodynamicsArgs),
    /// Fit occupant and seat-cushion stiffness/damping scales to the biodynamic references;
    /// writes a config overlay.
    Calibrate(CalibrateArgs),
    /// A Monte Carlo sweep: instances through the chosen backend, then instances.csv,
    /// summary.csv (quantiles, exceedance probabilities with 95 % intervals), sensitivity,
    /// manifest.json and report.md with SVG plots. Shardable and resumable.
    Run(RunArgs),
    /// Robust design: CMA-ES over controller settings (the [optimize] table) on the road
    /// distribution of [sweep], each generation's candidates on common roads in one batch;
    /// chance constraints judged with the sweep's intervals, unstable candidates rejected
    /// before simulation, the best re-checked on fresh roads; best.toml, history.csv,
    /// report.md (--front for ε-constraint trade-off fronts, --resume after a kill).
    Optimize(OptimizeArgs),
    /// Combine the shard folders of one sweep into exactly the unsharded result.
    Merge(MergeArgs),
    /// Convert a finished run's instance table between CSV and Apache Parquet (typed
    /// columns, the run's identity in the file's metadata; for pandas, polars, DuckDB).
    Export(ExportArgs),
    /// Write the report (report.md and plots/) of a finished run folder again from its
    /// results, computing nothing (e.g. after a change to the report code).
    Report(ReportArgs),
    /// One instance: time histories to CSV (the floor beneath the seat included) and rms
    /// per channel, and the IRI of the road it drives.
    Simulate(SimulateArgs),
    /// Run the same instances through the GPU and the f64 CPU path and compare every
    /// metric; exit 0 passed, 1 beyond the tolerance, 2 usage or input error (--junit,
    /// --summary for CI).
    Validate(ValidateArgs),
    /// Instance-steps per second of the GPU and the CPU path on the same work, in one run.
    Bench(BenchArgs),
    /// List the GPU adapters wgpu finds.
    Devices(DevicesArgs),
    /// Evaluate measured accelerations (CSV: column `t` in s, one column per channel in
    /// m/s²) by ISO 2631: a_w, VDV, MTVV, MSDV, crest factor, 1/3-octave bands, comfort,
    /// health caution zone and fatigue-decreased-proficiency exposure, and the EU Directive
    /// 2002/44/EC daily exposure (A(8), VDV, hours to the action and limit values).
    Iso2631(Iso2631Args),
}

/// Parses the command line and runs it; returns the process exit code.
pub fn main_entry() -> std::process::ExitCode {
    super::exit::install_print_panic_hook();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Modes(a) => modes_cmd::run(a),
        Command::Freq(a) => freq_cmd::run(a),
        Command::Biodynamics(a) => biodynamics_cmd::run(a),
        Command::Calibrate(a) => calibrate_cmd::run(a),
        Command::Simulate(a) => simulate_cmd::run(a),
        Command::Run(a) => run_cmd::run(a),
        Command::Optimize(a) => optimize_cmd::run(a),
        Command::Validate(a) => validate_cmd::run(a),
        Command::Bench(a) => bench_cmd::run(a),
        Command::Devices(a) => devices_cmd::run(a),
        Command::Merge(a) => merge_cmd::run(a),
        Command::Report(a) => report_cmd::run(a),
        Command::Export(a) => export_cmd::run(a),
        Command::Iso2631(a) => iso2631_cmd::run(a),
    };
    super::exit::exit_code(result)
}
