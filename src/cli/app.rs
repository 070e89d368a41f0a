//! The command line: subcommands and the error boundary (errors are printed, never a
//! panic backtrace).

use clap::{Parser, Subcommand};

use super::bench_cmd::{self, BenchArgs};
use super::devices_cmd::{self, DevicesArgs};
use super::freq_cmd::{self, FreqArgs};
use super::iso2631_cmd::{self, Iso2631Args};
use super::merge_cmd::{self, MergeArgs};
use super::modes_cmd::{self, ModesArgs};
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
    /// A Monte Carlo sweep: instances through the chosen backend, then instances.csv,
    /// summary.csv (quantiles, exceedance probabilities with 95 % intervals), sensitivity,
    /// manifest.json and report.md with SVG plots. Shardable and resumable.
    Run(RunArgs),
    /// Combine the shard folders of one sweep into exactly the unsharded result.
    Merge(MergeArgs),
    /// One instance: time histories to CSV and rms per channel.
    Simulate(SimulateArgs),
    /// Run the same instances through the GPU and the f64 CPU path and compare every
    /// metric; exits non-zero beyond the tolerance.
    Validate(ValidateArgs),
    /// Instance-steps per second of the GPU and the CPU path on the same work, in one run.
    Bench(BenchArgs),
    /// List the GPU adapters wgpu finds.
    Devices(DevicesArgs),
    /// Evaluate measured accelerations (CSV: column `t` in s, one column per channel in
    /// m/s²) by ISO 2631: a_w, VDV, MTVV, MSDV, crest factor, 1/3-octave bands, comfort,
    /// health caution zone and fatigue-decreased-proficiency exposure.
    Iso2631(Iso2631Args),
}

/// Parses the command line and runs it; returns the process exit code.
pub fn main_entry() -> std::process::ExitCode {
    super::exit::install_print_panic_hook();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Modes(a) => modes_cmd::run(a),
        Command::Freq(a) => freq_cmd::run(a),
        Command::Simulate(a) => simulate_cmd::run(a),
        Command::Run(a) => run_cmd::run(a),
        Command::Validate(a) => validate_cmd::run(a),
        Command::Bench(a) => bench_cmd::run(a),
        Command::Devices(a) => devices_cmd::run(a),
        Command::Merge(a) => merge_cmd::run(a),
        Command::Iso2631(a) => iso2631_cmd::run(a),
    };
    super::exit::exit_code(result)
}
