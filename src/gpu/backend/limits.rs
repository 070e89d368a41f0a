//! The limits a dispatch must stay within: llvmpipe's loop cut-off (shared/spec/platform.md),
//! the workgroup grid, and the host's check that no stage of a scenario would loop past
//! them — a dispatch the driver cut short would otherwise return a wrong answer silently.

use super::options::GpuOptions;
use crate::error::{Error, Result};
use crate::sim::Scenario;

/// llvmpipe's loop cut-off, iterations per invocation (shared/spec/platform.md).
pub const LLVMPIPE_LOOP_LIMIT: u64 = 65_535;
/// The most loop iterations the host lets one invocation run per dispatch: the limit with
/// a margin for the loop's bookkeeping.
pub const MAX_LOOP_ITERATIONS: u64 = 60_000;
/// Loop iterations per RK4 step of each stage per dispatch: the integrate stage's time loop
/// and the ISO stage's sample loop (one iteration per sample; everything inside both is
/// straight-line generated code).
pub const LOOP_ITERATIONS_PER_STEP: u64 = 1;
/// Grid samples per `road_synth` invocation (twin: `ROAD_BLOCK` in road_synth.wgsl).
pub const ROAD_SYNTH_BLOCK: u64 = 16;
/// Workgroup size of the road stages, and of the per-instance stages on a GPU.
pub(super) const WORKGROUP: u32 = 64;
/// Workgroup size of the per-instance stages (integrate, ISO) on a software adapter
/// (`wgpu::DeviceType::Cpu`: llvmpipe, SwiftShader, WARP). llvmpipe runs each workgroup on
/// one of its threads, so a batch of 32 instances in one workgroup of 64 ran on one thread
/// while the others idled (`validate --instances 32`); in workgroups of 8 the same batch is
/// four workgroups. 8 is llvmpipe's f32 SIMD width at 256 bits (its invocations run eight at a
/// time, so a smaller workgroup would leave vector lanes empty); big batches run as fast in
/// workgroups of 8 as of 64 (measured: `results/bench/cpu-lanes-cpufast2.md`).
pub const SOFTWARE_WORKGROUP: u32 = 8;
/// Most workgroups per dispatch dimension.
pub(super) const MAX_WORKGROUPS: u64 = 65_535;

/// The workgroup size of the per-instance stages on an adapter of type `device_type`: the
/// WGSL override `WORKGROUP_SIZE` of integrate.wgsl and iso_eval.wgsl, and the size the
/// host's dispatch counts ([`workgroups_2d`]) use.
pub fn stage_workgroup(device_type: wgpu::DeviceType) -> u32 {
    match device_type {
        wgpu::DeviceType::Cpu => SOFTWARE_WORKGROUP,
        _ => WORKGROUP,
    }
}

/// Workgroups of [`WORKGROUP`] invocations covering `n` invocations along x (the road
/// stages' harmonics and blocks).
pub(super) fn workgroups(n: u64) -> u32 {
    n.div_ceil(WORKGROUP as u64) as u32
}

/// Workgroups (x, y) of `size` invocations covering `n` invocations in one dimension:
/// x ≤ 65 535, and y > 1 only with x = 65 535, so the kernels' index
/// gid.x + gid.y·65 535·size is contiguous.
pub fn workgroups_2d(n: u64, size: u32) -> (u32, u32) {
    let groups = n.div_ceil(size as u64).max(1);
    (
        groups.min(MAX_WORKGROUPS) as u32,
        groups.div_ceil(MAX_WORKGROUPS) as u32,
    )
}

/// Workgroups (y, z) covering `rows` road rows (two per road): row = gid.y + 65 535·gid.z.
pub(super) fn road_rows(rows: u64) -> (u32, u32) {
    (
        rows.min(MAX_WORKGROUPS) as u32,
        rows.div_ceil(MAX_WORKGROUPS) as u32,
    )
}

/// Err where a stage of scenario `scn` under `options` would loop more often per invocation
/// than [`MAX_LOOP_ITERATIONS`], or count more steps than its u32 counters hold.
pub(super) fn check_scenario(scn: &Scenario, options: &GpuOptions) -> Result<()> {
    if scn.steps >= u32::MAX as u64 - 1 {
        return Err(Error::Gpu(format!(
            "{} steps: more than the GPU's u32 step counter holds",
            scn.steps
        )));
    }
    let chunk = options.steps_per_dispatch as u64;
    if chunk == 0 {
        return Err(Error::Gpu("steps_per_dispatch must be ≥ 1".into()));
    }
    // road_synth loops ROAD_SYNTH_BLOCK + 1 times per harmonic (the config allows 2048).
    let harmonics = scn.road.harmonics.len() as u64;
    if harmonics * (ROAD_SYNTH_BLOCK + 1) + ROAD_SYNTH_BLOCK > MAX_LOOP_ITERATIONS {
        return Err(Error::Gpu(format!(
            "{harmonics} road harmonics: the synthesis loop would exceed the \
             {MAX_LOOP_ITERATIONS} iterations allowed per invocation"
        )));
    }
    // The ISO stage loops once per sample of the chunk (chunk + 1 with the final one).
    let iterations = (chunk + 1) * LOOP_ITERATIONS_PER_STEP;
    if iterations > MAX_LOOP_ITERATIONS && !options.allow_long_dispatch {
        return Err(Error::Gpu(format!(
            "steps_per_dispatch {chunk} means {iterations} loop iterations per invocation per \
             dispatch, above the {MAX_LOOP_ITERATIONS} allowed (llvmpipe silently cuts loops \
             off at {LLVMPIPE_LOOP_LIMIT})"
        )));
    }
    Ok(())
}
