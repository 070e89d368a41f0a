//! The backend's knobs ([`GpuOptions`]) and what it measured of its last batch
//! ([`GpuTiming`]).

/// Tuning and test knobs.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuOptions {
    /// RK4 steps per dispatch. Default 1000 (1000 loop iterations per invocation in each
    /// stage, far below llvmpipe's cut-off): a fraction of a second per dispatch on llvmpipe for a few
    /// hundred instances, and frequent progress.
    pub steps_per_dispatch: u32,
    /// Cap on instances per sub-batch (None: from the adapter's limits). Tests force a tiny
    /// one to exercise batching.
    pub max_batch: Option<usize>,
    /// Test knob: the kernel stops after this many steps in total, as if cut short.
    pub debug_step_cap: Option<u32>,
    /// Test knob: the ISO stage stops at this sample index, as if cut short.
    pub debug_iso_cap: Option<u32>,
    /// Test knob: the band pyramid's levels (not the ISO front) stop at this sample index.
    pub debug_level_cap: Option<u32>,
    /// Test knob: skip the host's loop-limit check on `steps_per_dispatch` (to show that a
    /// dispatch the driver cuts short is still caught by the step counts).
    pub allow_long_dispatch: bool,
    /// Record GPU-only time with timestamp queries where the device has them.
    pub timestamps: bool,
}

impl Default for GpuOptions {
    fn default() -> Self {
        GpuOptions {
            steps_per_dispatch: 1000,
            max_batch: None,
            debug_step_cap: None,
            debug_iso_cap: None,
            debug_level_cap: None,
            allow_long_dispatch: false,
            timestamps: false,
        }
    }
}

/// Timing of the last `run_batch`, s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuTiming {
    /// Wall-clock time of the whole batch (upload, synthesis, integration, readback).
    pub wall_s: f64,
    /// GPU time of the road passes from timestamps (None when unavailable).
    pub road_gpu_s: Option<f64>,
    /// GPU time of the integrate passes from timestamps.
    pub integrate_gpu_s: Option<f64>,
    /// GPU time of the ISO evaluation passes from timestamps.
    pub iso_gpu_s: Option<f64>,
    /// Instance-steps integrated.
    pub instance_steps: u64,
    /// Dispatches of the integrate stage.
    pub dispatches: u64,
    /// Road grids synthesised (distinct roads summed over sub-batches).
    pub roads: u64,
    /// Device bytes allocated per instance by the largest sub-batch (all buffers / n).
    pub device_bytes_per_instance: f64,
}

/// Adds the GPU time `v` of one pass (None without timestamps) to the stage total `acc`,
/// which stays None until a pass reports a time.
pub(super) fn add_gpu_time(acc: &mut Option<f64>, v: Option<f64>) {
    if let Some(v) = v {
        *acc = Some(acc.unwrap_or(0.0) + v);
    }
}
