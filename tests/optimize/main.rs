//! Test crate `optimize`: `ridesweep optimize` (`src/optimize/`, `src/config/optimize.rs`)
//! through its library entry with a fake backend whose objective has a known optimum
//! (`fake.rs`): the search, its constraints and fronts, determinism, refusals, and the
//! `[optimize]` table's errors, a finished folder resumed (`resume.rs`). Kill + `--resume` is `tests/optimize_resume.rs`, a binary of
//! its own because it sets a process-wide variable (the stop-after hook).
//!
//! One binary for all of them, so that the library and wgpu are linked once. To add a test
//! file: put `tests/optimize/<topic>.rs` here, add its `mod` line below (sorted), and reach
//! the shared harness as `crate::common` (see `tests/README.md`).

#[path = "../common/mod.rs"]
mod common;

mod config;
mod fake;
mod front;
mod hostile;
mod messages;
mod passive;
mod resume;
mod search;
