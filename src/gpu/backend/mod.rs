//! The GPU backend: a batch of instances becomes per-instance Pod records, one road grid per
//! distinct road seed of the batch synthesised on the device at unit roughness
//! (`road_phases`, `road_synth`; instances scale it by √C and ramp it in at lookup, so a
//! batch on common random roads synthesises each road once), and a series of chunks, each an
//! RK4 dispatch of bounded length (`integrate`, one invocation per instance) followed by
//! the ISO 2631 evaluation of that chunk's samples (`iso_eval`, one invocation per instance
//! and channel); the per-instance accumulators come back and are finished on the host with
//! the CPU path's code. Batches larger than the adapter's buffers allow run as several
//! sub-batches.
//!
//! Every instance counts the steps and samples it really took, and every channel the
//! samples its evaluator took; the host checks them against the scenario, so a kernel that
//! stopped early (llvmpipe cuts loops off silently at 65 535 iterations) is an
//! [`crate::Error::Gpu`], never a result.
//!
//! The parts, one role per file (this file only re-exports, so `gpu::backend::X` paths
//! stay as they were):
//!
//! - `gpu_backend`: [`GpuBackend`], the `sim::Backend`: the kernel cache, the batch cut into
//!   sub-batches, one sub-batch's steps in order.
//! - `options`: [`GpuOptions`] (knobs, test caps) and [`GpuTiming`] (what the bench reads).
//! - `limits`: llvmpipe's loop cut-off, workgroup grids and the per-instance stages'
//!   workgroup size (8 on a software adapter, 64 on a GPU: [`stage_workgroup`]), the host's
//!   check that no stage would loop past it.
//! - `records`: the host-built Pod records of a sub-batch (`GpuInstance`, distinct
//!   `GpuRoad`s, harmonics, `GpuGlobals`).
//! - `buffer_plan`: every buffer's size, the ISO record layout, how many instances fit a
//!   sub-batch.
//! - `buffers`: the per-batch buffer set (`BatchBuffers`, one field per buffer) and each
//!   stage's bindings (`BindGroups`).
//! - `batch_run`: what the stages share: `BatchRun` (device, pipelines, scenario, options,
//!   progress) and `SubBatch`.
//! - `dispatch`: the road passes, the chunk loop (integrate then ISO per chunk), step and
//!   progress counting.
//! - `readback`: states, ISO records and the road grid mapped back, outcomes in parallel.
//! - `counters`: cut-short detection: every step, sample and pyramid-level count checked
//!   against the scenario.
//! - `metrics`: accumulators to metric rows with the CPU path's finishing code; the IRI from
//!   the device's grid.

mod batch_run;
mod buffer_plan;
mod buffers;
mod counters;
mod dispatch;
mod gpu_backend;
mod limits;
mod metrics;
mod options;
mod readback;
mod records;

pub use buffer_plan::{ISO_CHANNEL_WORDS, ISO_STATE_PER_INSTANCE};
pub use gpu_backend::GpuBackend;
pub use limits::{
    stage_workgroup, workgroups_2d, LLVMPIPE_LOOP_LIMIT, LOOP_ITERATIONS_PER_STEP,
    MAX_LOOP_ITERATIONS, ROAD_SYNTH_BLOCK, SOFTWARE_WORKGROUP,
};
pub use options::{GpuOptions, GpuTiming};
pub use records::{distinct_roads, gpu_globals, gpu_harmonics, gpu_instance};
