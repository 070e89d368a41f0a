//! Test crate `gpu`: `src/gpu/` — the WGSL twins of the Rust structs, the generated
//! right-hand side, the generator and the road grid on the device, the GPU path's metrics
//! against the f64 CPU path, batching, kernels cut short, backend selection, and roads
//! shared within a batch. The device comes from `crate::common::gpu_support::context()`
//! (llvmpipe where there is no GPU; a loud skip where there is no adapter at all).
//!
//! One binary for all of them, so that the library and wgpu are linked once. To add a test
//! file: put `tests/gpu/<topic>.rs` here, add its `mod` line below (sorted), and reach the
//! shared harness as `crate::common` (see `tests/README.md`).

#[path = "../common/mod.rs"]
mod common;

// Without a device: layouts and shader structure
mod layout;
mod shaders;

// On the device
mod agreement;
mod batches;
mod contact;
mod cut_short;
mod measured_floor;
mod rhs;
mod rng;
mod road;
mod select;
mod shared_roads;
mod workgroups;
