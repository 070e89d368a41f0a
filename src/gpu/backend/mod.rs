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
//! The parts, by role: `options` (knobs, timing), `limits` (loop and workgroup limits,
//! the host's loop check), `records` (the host-built Pod records), `buffer_plan`
//! (buffer sizes, sub-batch size), `buffers` (the buffer set and its bindings),
//! `batch_run` (what the stages of a batch share), `dispatch` (road passes, chunk
//! loop), `readback` (buffers back to outcomes), `counters` (cut-short detection),
//! `metrics` (accumulators to metric rows), `gpu_backend` (the `sim::Backend`).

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
