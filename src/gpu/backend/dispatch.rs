//! The dispatches of one sub-batch: the road passes, then the chunks — each an RK4 dispatch
//! of at most `steps_per_dispatch` steps (`integrate`) followed by the ISO 2631 evaluation
//! of that chunk's samples (`iso_eval`). Chunks keep every loop far below llvmpipe's silent
//! cut-off; the kernels count the steps they really took, and the readback checks them.

use super::batch_run::{BatchRun, SubBatch};
use super::buffers::{BatchBuffers, BindGroups};
use super::limits::{road_rows, workgroups, workgroups_2d, ROAD_SYNTH_BLOCK};
use super::options::{add_gpu_time, GpuTiming};
use super::records::BatchRecords;
use crate::error::Result;
use crate::sim::metrics::CHANNELS;

/// A pass: its label, pipeline and bind group.
type Pass<'a> = (&'a str, &'a wgpu::ComputePipeline, &'a wgpu::BindGroup);

/// One pass in its own submission; with timestamps its GPU time is read back right after.
fn run_pass(
    run: &BatchRun,
    bufs: &BatchBuffers,
    (label, pipeline, bg): Pass,
    wg: (u32, u32, u32),
) -> Result<Option<f64>> {
    run.ctx
        .run_pass(label, pipeline, bg, wg, bufs.timestamps.as_ref())
}

/// Synthesises the sub-batch's road grids on the device (phase table, then grid; two rows
/// per road along y and z); a measured profile's grid came from the host and is left as is.
pub(super) fn synthesise_roads(
    run: &BatchRun,
    rec: &BatchRecords,
    (bufs, binds): (&BatchBuffers, &BindGroups),
    timing: &mut GpuTiming,
) -> Result<()> {
    if run.scn.measured.is_some() {
        return Ok(());
    }
    let k = run.kernels;
    let (ry, rz) = road_rows(2 * rec.n_roads());
    let phases = (workgroups(rec.harmonics.len() as u64), ry, rz);
    let t = run_pass(
        run,
        bufs,
        ("road_phases", &k.road_phases, &binds.road_phases),
        phases,
    )?;
    add_gpu_time(&mut timing.road_gpu_s, t);
    let blocks = workgroups(rec.stride.div_ceil(ROAD_SYNTH_BLOCK));
    let t = run_pass(
        run,
        bufs,
        ("road_synth", &k.road_synth, &binds.road_synth),
        (blocks, ry, rz),
    )?;
    add_gpu_time(&mut timing.road_gpu_s, t);
    Ok(())
}

/// Integrates the sub-batch over the scenario's steps in chunks, each chunk's ISO pass after
/// its integrate pass, reporting progress after every chunk.
pub(super) fn integrate_chunks(
    run: &BatchRun,
    sub: SubBatch,
    (bufs, binds): (&BatchBuffers, &BindGroups),
    timing: &mut GpuTiming,
) -> Result<()> {
    let (scn, k, n) = (run.scn, run.kernels, sub.len());
    let chunk = run.options.steps_per_dispatch as u64;
    let dispatches = scn.steps.div_ceil(chunk).max(1);
    let mut steps_dispatched = 0u64;
    let wg_int = workgroups_2d(n, k.workgroup);
    let wg_iso = workgroups_2d(n * CHANNELS.len() as u64, k.workgroup);
    let integrate = ("integrate", &k.integrate, &binds.integrate);
    let iso = ("iso_eval", &k.iso, &binds.iso);
    for _ in 0..dispatches {
        if bufs.timestamps.is_some() {
            // Timed: one pass per submission, each read back (the bench's stage times).
            let t = run_pass(run, bufs, integrate, (wg_int.0, wg_int.1, 1))?;
            add_gpu_time(&mut timing.integrate_gpu_s, t);
            let t = run_pass(run, bufs, iso, (wg_iso.0, wg_iso.1, 1))?;
            add_gpu_time(&mut timing.iso_gpu_s, t);
        } else {
            submit_chunk(run, [(integrate, wg_int), (iso, wg_iso)])?;
        }
        timing.dispatches += 1;
        steps_dispatched = (steps_dispatched + chunk).min(scn.steps);
        (run.progress)(sub.steps_before(scn) + steps_dispatched * n);
    }
    timing.instance_steps += scn.steps * n;
    Ok(())
}

/// Untimed: both passes of a chunk in one submission, one wait per chunk (a pass boundary
/// orders the ISO stage after the integrate stage).
fn submit_chunk(run: &BatchRun, passes: [(Pass, (u32, u32)); 2]) -> Result<()> {
    let ctx = run.ctx;
    ctx.scoped("chunk", || {
        let mut enc = ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("chunk"),
            });
        for ((label, pipeline, bg), wg) in passes {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(label),
                timestamp_writes: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, bg, &[]);
            pass.dispatch_workgroups(wg.0, wg.1, 1);
        }
        ctx.queue.submit([enc.finish()]);
    })?;
    ctx.wait()
}
