//! Test crate `cli`: what a user of the `ridesweep` binary meets — each command's output,
//! and its refusals of bad or hostile input (`*_hostile.rs`, beside the tests of the
//! command or layer they attack): config errors naming file, key and line; closed pipes,
//! full devices, locks and foreign folders; `--force`; the `iso2631` command on CSV files;
//! `validate` as other projects' CI runs it.
//!
//! One binary for all of them, so that the library and wgpu are linked once. To add a test
//! file: put `tests/cli/<topic>.rs` here, add its `mod` line below (sorted), and reach the
//! shared harness as `crate::common` (see `tests/README.md`); the binary under test is
//! `env!("CARGO_BIN_EXE_ridesweep")` (`crate::common::ridesweep`).

#[path = "../common/mod.rs"]
mod common;

// Config files (src/config/) as the commands read them
mod config_errors;
mod config_hostile;

// Every command: errors, pipes and devices, locks, foreign folders, --force
mod binary_hostile;
mod design_hostile;
mod errors_hostile;
mod force_hostile;

// Issue 17's second round, one named test per item: runs, shards and reports
// (`run_hostile`), absurd numbers and flags (`numeric_hostile`), links, devices and CSV
// separators (`files_hostile`); the proptest fuzz suite over every numeric key, count flag
// and malformed CSV (`fuzz_hostile`); their harness with a time limit per case
// (`hostile_support`)
mod files_hostile;
mod fuzz_hostile;
mod hostile_support;
mod memory_limits;
mod numeric_hostile;
mod publish_abort;
mod run_hostile;

// `ridesweep iso2631 FILE.csv`
mod iso2631;
mod iso2631_eu;
mod iso2631_hostile;

// `ridesweep validate`
mod validate_ci;
