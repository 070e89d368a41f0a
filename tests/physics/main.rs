//! Test crate `physics`: the model's layers through the library's API — `src/model/`,
//! `src/integrate/`, `src/road/`, `src/sim/` (the CPU reference backend), `src/analysis/`
//! (modes, frequency responses, biodynamics) and `src/calibrate/`.
//!
//! One binary for all of them, so that the library and wgpu are linked once. To add a test
//! file: put `tests/physics/<topic>.rs` here, add its `mod` line below (sorted), and reach
//! the shared harness as `crate::common` (see `tests/README.md`).

#[path = "../common/mod.rs"]
mod common;

// src/model/ and src/integrate/
mod contact;
mod integrator;
mod model;

// src/road/
mod road;
mod road_iri;
mod road_measured;

// src/sim/: the CPU reference backend, and its SIMD lanes (src/sim/lanes/) bit for bit against it
mod cpu_backend;
mod lanes_backend;
mod lanes_kernels;
mod lanes_quotient;
mod lanes_rk4_stages;
mod lanes_road;
mod lanes_road_block;
mod passive_scales;

// src/analysis/: the linearised model, frequency responses, the occupant's biodynamics
mod analysis_crosscheck;
mod analysis_freq;
mod analysis_modes;
mod biodynamics;

// src/calibrate/: the occupant calibration and the studies built on it
mod calibrate;
mod calibrate_studies;
