//! The command-line interface: one file per subcommand.

pub mod app;
pub mod common;
pub mod freq_cmd;
pub mod iso2631_cmd;
pub mod modes_cmd;
pub mod simulate_cmd;

pub use app::{main_entry, Cli, Command};
