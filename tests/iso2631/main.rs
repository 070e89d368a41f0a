//! Test crate `iso2631`: `src/iso2631/` through the library's API — the frequency
//! weightings, one-third-octave bands, the streaming evaluator, the assessments, and the
//! EU Directive 2002/44/EC figures with the SEAT value. (The `iso2631` command on CSV files
//! is tested with the other commands, in `tests/cli/`.)
//!
//! One binary for all of them, so that the library and wgpu are linked once. To add a test
//! file: put `tests/iso2631/<topic>.rs` here, add its `mod` line below (sorted), and reach
//! the shared harness as `crate::common` (see `tests/README.md`).

#[path = "../common/mod.rs"]
mod common;

mod assess;
mod bands;
mod evaluator;
mod exposure_seat;
mod weighting;
