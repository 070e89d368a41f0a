//! ridesweep: Monte Carlo ride-comfort sweeps of a 7-DOF vehicle carrying a seat and an
//! 11-DOF seated occupant, integrated on the GPU (WGSL through wgpu) and checked against an
//! f64 CPU reference path, judged by ISO 2631.
//!
//! See `ARCHITECTURE.md` for how the folders fit together.

pub mod analysis;
pub mod calibrate;
pub mod cli;
pub mod config;
pub mod error;
pub mod gpu;
pub mod integrate;
pub mod iso2631;
pub mod model;
pub mod optimize;
pub mod plot_style;
pub mod report;
pub mod road;
pub mod sim;
pub mod stats;
pub mod sweep;

pub use error::{Error, Result};
