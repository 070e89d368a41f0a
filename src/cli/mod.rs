//! The command-line interface: one file per subcommand.

pub mod app;
pub mod bench_cmd;
pub mod biodynamics_cmd;
pub mod calibrate_cmd;
pub mod common;
pub mod devices_cmd;
pub mod exit;
pub mod export_cmd;
pub mod freq_cmd;
pub mod iso2631_cmd;
pub mod merge_cmd;
pub mod modes_cmd;
pub mod optimize_cmd;
pub mod report_cmd;
pub mod run_cmd;
pub mod simulate_cmd;
pub mod validate_cmd;

pub use app::{main_entry, Cli, Command};
