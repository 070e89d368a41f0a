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
//! [`Error::Gpu`], never a result.

use std::sync::Mutex;
use std::time::Instant;

use super::context::GpuContext;
use super::kernels::Kernels;
use super::layout::{GpuGlobals, GpuHarmonic, GpuInstance, GpuRoad, GpuState, NO_DIVERGENCE};
use crate::config::TrackRelation;
use crate::error::{Error, Result};
use crate::iso2631::evaluator::STATE_LEN;
use crate::iso2631::octaves::{level_period, PyramidLayout, NUM_LEVELS};
use crate::iso2631::{ChannelAccumulators, ChannelMetrics};
use crate::road::grid::grid_len;
use crate::sim::evaluate::{evaluator_design, finish_metrics_with_iri};
use crate::sim::metrics::{CornerAccumulators, CHANNELS};
use crate::sim::{Backend, BackendInfo, Divergence, InstanceOutcome, InstanceParams, Scenario};

/// llvmpipe's loop cut-off, iterations per invocation (shared/spec/platform.md).
pub const LLVMPIPE_LOOP_LIMIT: u64 = 65_535;
/// The most loop iterations the host lets one invocation run per dispatch: the limit with
/// a margin for the loop's bookkeeping.
pub const MAX_LOOP_ITERATIONS: u64 = 60_000;
/// Loop iterations per RK4 step of each stage per dispatch: the integrate stage's time loop
/// and the ISO stage's sample loop (one iteration per sample; everything inside both is
/// straight-line generated code).
pub const LOOP_ITERATIONS_PER_STEP: u64 = 1;
/// 32-bit words of one channel's ISO record (`IsoChannel`: the evaluator state, the count of
/// samples the front took, then the samples each level of the band pyramid took).
pub const ISO_CHANNEL_WORDS: usize = STATE_LEN + 1 + NUM_LEVELS;
/// 32-bit words of ISO records per instance.
pub const ISO_STATE_PER_INSTANCE: usize = CHANNELS.len() * ISO_CHANNEL_WORDS;
/// Workgroup size of every stage.
const WORKGROUP: u32 = 64;
/// Most workgroups per dispatch dimension.
const MAX_WORKGROUPS: u64 = 65_535;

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

/// The GPU backend.
pub struct GpuBackend {
    ctx: GpuContext,
    options: GpuOptions,
    kernels: Mutex<Option<Kernels>>,
    timing: Mutex<GpuTiming>,
}

/// Splits a value v ≥ 0 into 32.32 fixed point (integer, fraction·2^32).
fn fixed(v: f64) -> (u32, u32) {
    let int = v.floor();
    let mut frac = ((v - int) * 4_294_967_296.0).round();
    let mut int = int as u64;
    if frac >= 4_294_967_296.0 {
        frac = 0.0;
        int += 1;
    }
    (int as u32, frac as u32)
}

/// The device record of one instance.
pub fn gpu_instance(scn: &Scenario, p: &InstanceParams) -> Result<GpuInstance> {
    let dx = scn.road.dx;
    let (pos_int, pos_frac) = fixed(p.speed * 0.5 * scn.dt / dx);
    let c = &p.control;
    let f3 = |v: [f64; 3]| v.map(|x| x as f32);
    let start_index = evaluator_design(scn, p)?.start_index();
    Ok(GpuInstance {
        seed: p.road_seed,
        ctrl_on: c.active as u32,
        grid_len: grid_len(scn.road_length(p.speed), dx) as u32,
        start_index: start_index.min(u32::MAX as u64) as u32,
        pos_int,
        pos_frac,
        // A measured profile is driven as measured: C does not shape it.
        sqrt_c: if scn.measured.is_some() {
            1.0
        } else {
            p.c.sqrt() as f32
        },
        ramp_len: (p.speed * scn.ramp_s) as f32,
        speed_over_dx: (p.speed / dx) as f32,
        road_row: 0,
        gamma: f3(c.gamma),
        alpha: f3(c.alpha),
        x_ref: f3(c.x_ref),
        v_ref: f3(c.v_ref),
        inv_tau: if c.active { (1.0 / c.tau) as f32 } else { 0.0 },
        force_limit: if c.force_limit.is_finite() {
            c.force_limit.min(3e38) as f32
        } else {
            3e38
        },
    })
}

/// The per-batch constants (everything but the instance count and grid stride).
pub fn gpu_globals(scn: &Scenario) -> GpuGlobals {
    let road = &scn.road;
    // Seed 0's table: its increments and the fixed undulation phase do not depend on the seed.
    let table = road.phase_table(0);
    let (wheelbase_int, wheelbase_frac) = fixed(scn.model.wheelbase / road.dx);
    GpuGlobals {
        n_instances: 0,
        steps: scn.steps as u32,
        chunk_steps: 0,
        debug_step_cap: u32::MAX,
        dt: scn.dt as f32,
        half_dt: (0.5 * scn.dt) as f32,
        dt_over_6: (scn.dt / 6.0) as f32,
        grid_stride: 0,
        wheelbase_int,
        wheelbase_frac,
        n_harmonics: road.harmonics.len() as u32,
        identical_tracks: (road.tracks == TrackRelation::Identical) as u32,
        h1_fixed: road.harmonic_phase.is_some() as u32,
        h1_phase0: table.phi0_h1,
        h1_amp_unit: (road.q * road.harmonic_amplitude(1.0)) as f32,
        dx: road.dx as f32,
        h1_inc: table.inc_h1,
        debug_iso_cap: u32::MAX,
        n_roads: 0,
        debug_level_cap: u32::MAX,
    }
}

/// The harmonic table (increments, (1 − q)-scaled unit amplitudes).
pub fn gpu_harmonics(scn: &Scenario) -> Vec<GpuHarmonic> {
    let table = scn.road.phase_table(0);
    scn.road
        .harmonics
        .iter()
        .zip(&table.inc)
        .map(|(h, &inc)| GpuHarmonic {
            inc,
            amp: ((1.0 - scn.road.q) * h.unit_amplitude) as f32,
        })
        .collect()
}

/// The distinct roads of `instances` (records from [`gpu_instance`]) in order of first
/// appearance, each as long as the longest road any of its instances needs; sets every
/// instance's `road_row` and `grid_len` to its road's.
pub fn distinct_roads(instances: &mut [GpuInstance], share: bool) -> Vec<GpuRoad> {
    let mut roads: Vec<GpuRoad> = Vec::new();
    let mut row_of: std::collections::HashMap<u64, usize> = std::collections::HashMap::new();
    for (i, inst) in instances.iter_mut().enumerate() {
        // Unshared (a measured profile's per-instance stretches): a row per instance.
        let key = if share {
            inst.seed as u64
        } else {
            (1u64 << 32) | i as u64
        };
        let r = *row_of.entry(key).or_insert_with(|| {
            roads.push(GpuRoad {
                seed: inst.seed,
                grid_len: 0,
            });
            roads.len() - 1
        });
        roads[r].grid_len = roads[r].grid_len.max(inst.grid_len);
        inst.road_row = r as u32;
    }
    for inst in instances.iter_mut() {
        inst.grid_len = roads[inst.road_row as usize].grid_len;
    }
    roads
}

/// Grid samples per `road_synth` invocation (twin: `ROAD_BLOCK` in road_synth.wgsl).
pub const ROAD_SYNTH_BLOCK: u64 = 16;

fn workgroups(n: u64) -> u32 {
    n.div_ceil(WORKGROUP as u64) as u32
}

/// Workgroups (x, y) covering `n` invocations in one dimension: x ≤ 65 535, and y > 1 only
/// with x = 65 535, so the kernels' index gid.x + gid.y·65 535·64 is contiguous.
pub fn workgroups_2d(n: u64) -> (u32, u32) {
    let groups = n.div_ceil(WORKGROUP as u64).max(1);
    (
        groups.min(MAX_WORKGROUPS) as u32,
        groups.div_ceil(MAX_WORKGROUPS) as u32,
    )
}

impl GpuBackend {
    /// A backend on `ctx`.
    pub fn new(ctx: GpuContext, options: GpuOptions) -> Self {
        GpuBackend {
            ctx,
            options,
            kernels: Mutex::new(None),
            timing: Mutex::new(GpuTiming::default()),
        }
    }

    /// The device context.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The options.
    pub fn options(&self) -> &GpuOptions {
        &self.options
    }

    /// Timing of the last batch.
    pub fn last_timing(&self) -> GpuTiming {
        self.timing.lock().map(|t| *t).unwrap_or_default()
    }

    /// Flops per RK4 step of a passive and an active instance (from the generated code).
    pub fn step_flops(&self, scn: &Scenario) -> (usize, usize) {
        match super::kernels::ComposedShaders::for_scenario(scn) {
            Ok(s) => (
                s.generated.step_flops_passive,
                s.generated.step_flops_active,
            ),
            Err(_) => (0, 0),
        }
    }

    /// Most f32 state values one ISO invocation holds (the front or one pyramid level), from
    /// the generated code: what must fit in registers on a discrete GPU.
    pub fn iso_invocation_states(&self, scn: &Scenario) -> usize {
        super::kernels::ComposedShaders::for_scenario(scn)
            .map_or(0, |s| s.generated.iso_max_invocation_states)
    }

    /// Largest buffer a binding may have, bytes.
    fn max_binding(&self) -> u64 {
        let l = self.ctx.device.limits();
        l.max_storage_buffer_binding_size.min(l.max_buffer_size)
    }

    /// Most instances one sub-batch may hold when its longest road has `stride` samples.
    pub fn batch_limit(&self, scn: &Scenario, stride: u64) -> usize {
        let max = self.max_binding();
        let per_grid = 2 * stride.max(1) * 4;
        let per_phase = 2 * scn.road.harmonics.len().max(1) as u64 * 4;
        let per_state = std::mem::size_of::<GpuState>() as u64;
        let per_iso = ISO_STATE_PER_INSTANCE as u64 * 4;
        let per_acc = CHANNELS.len() as u64 * (self.options.steps_per_dispatch as u64 + 1) * 4;
        let per_pyr = CHANNELS.len() as u64 * self.pyramid(scn).record_len() * 4;
        let mut n = (max / per_grid)
            .min(max / per_phase)
            .min(max / per_state)
            .min(max / per_iso)
            .min(max / per_acc)
            .min(max / per_pyr.max(1));
        // Dispatch dimensions: every stage folds its invocations into (x, y) workgroups
        // (`workgroups_2d`; the road stages into (y, z) rows), up to 65 535² groups.
        n = n.min(u32::MAX as u64 / CHANNELS.len() as u64 / 2);
        let n = n.max(1) as usize;
        match self.options.max_batch {
            Some(cap) => n.min(cap.max(1)),
            None => n,
        }
    }

    /// The band pyramid's layout for scenario `scn` (its D_b; one dispatch's samples).
    fn pyramid(&self, scn: &Scenario) -> PyramidLayout {
        // An unusable rate fails later with its own error; D_b = 1 is the largest layout.
        let decim_b = scn
            .base_instance(0)
            .ok()
            .and_then(|p| evaluator_design(scn, &p).ok())
            .map_or(1, |d| d.band_decimation());
        PyramidLayout {
            decim_b,
            chunk_samples: self.options.steps_per_dispatch + 1,
        }
    }

    fn check_scenario(&self, scn: &Scenario) -> Result<()> {
        if scn.steps >= u32::MAX as u64 - 1 {
            return Err(Error::Gpu(format!(
                "{} steps: more than the GPU's u32 step counter holds",
                scn.steps
            )));
        }
        let chunk = self.options.steps_per_dispatch as u64;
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
        if iterations > MAX_LOOP_ITERATIONS && !self.options.allow_long_dispatch {
            return Err(Error::Gpu(format!(
                "steps_per_dispatch {chunk} means {iterations} loop iterations per invocation per \
                 dispatch, above the {MAX_LOOP_ITERATIONS} allowed (llvmpipe silently cuts loops \
                 off at {LLVMPIPE_LOOP_LIMIT})"
            )));
        }
        Ok(())
    }

    fn with_kernels<T>(&self, scn: &Scenario, f: impl FnOnce(&Kernels) -> Result<T>) -> Result<T> {
        let mut guard = self
            .kernels
            .lock()
            .map_err(|_| Error::Gpu("kernel cache poisoned".into()))?;
        if guard
            .as_ref()
            .map(|k| k.desc != scn.model || k.dt != scn.dt)
            .unwrap_or(true)
        {
            *guard = Some(Kernels::new(&self.ctx, scn)?);
        }
        f(guard.as_ref().expect("kernels just built"))
    }

    /// Runs one sub-batch that fits the buffers; `done` counts instance-steps before it.
    #[allow(clippy::too_many_arguments)] // private: each argument is a distinct input
    fn run_sub_batch(
        &self,
        k: &Kernels,
        scn: &Scenario,
        batch: &[InstanceParams],
        first_index: u64,
        done: u64,
        progress: &(dyn Fn(u64) + Sync),
        timing: &mut GpuTiming,
    ) -> Result<Vec<InstanceOutcome>> {
        let ctx = &self.ctx;
        let n = batch.len() as u64;
        let mut instances: Vec<GpuInstance> = batch
            .iter()
            .map(|p| gpu_instance(scn, p))
            .collect::<Result<_>>()?;
        let roads = distinct_roads(&mut instances, scn.measured.is_none());
        let n_roads = roads.len() as u64;
        let stride = roads.iter().map(|r| r.grid_len).max().unwrap_or(1) as u64;
        let harmonics = gpu_harmonics(scn);
        let mut globals = gpu_globals(scn);
        globals.n_instances = n as u32;
        globals.n_roads = n_roads as u32;
        globals.chunk_steps = self.options.steps_per_dispatch;
        globals.grid_stride = stride as u32;
        if let Some(cap) = self.options.debug_step_cap {
            globals.debug_step_cap = cap;
        }
        if let Some(cap) = self.options.debug_iso_cap {
            globals.debug_iso_cap = cap;
        }
        if let Some(cap) = self.options.debug_level_cap {
            globals.debug_level_cap = cap;
        }
        let states0 = vec![GpuState::initial(); batch.len()];
        let use_ts = self.options.timestamps && ctx.has_timestamps();

        let (buffers, ts) = ctx.scoped("batch set-up", || {
            use wgpu::util::DeviceExt;
            let g = ctx
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("globals"),
                    contents: bytemuck::bytes_of(&globals),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
            let h = ctx.storage_buffer("harmonics", bytemuck::cast_slice(&harmonics));
            let inst = ctx.storage_buffer("instances", bytemuck::cast_slice(&instances));
            let road = ctx.storage_buffer("roads", bytemuck::cast_slice(&roads));
            let phases = ctx.empty_storage("phases", 2 * n_roads * harmonics.len() as u64 * 4);
            // A measured profile's stretches come from the host, one row pair per instance
            // (`distinct_roads` unshared); a synthetic road is synthesised on the device.
            let grid = match &scn.measured {
                Some(_) => ctx.storage_buffer(
                    "road grid",
                    bytemuck::cast_slice(&super::measured_road::measured_grid_rows(
                        scn, batch, stride,
                    )),
                ),
                None => ctx.empty_storage("road grid", 2 * n_roads * stride * 4),
            };
            let states = ctx.storage_buffer("states", bytemuck::cast_slice(&states0));
            let iso = ctx.empty_storage("iso states", n * ISO_STATE_PER_INSTANCE as u64 * 4);
            let acc = ctx.empty_storage(
                "channel accelerations",
                n * CHANNELS.len() as u64 * (self.options.steps_per_dispatch as u64 + 1) * 4,
            );
            let pyr = ctx.empty_storage(
                "band pyramid",
                n * CHANNELS.len() as u64 * self.pyramid(scn).record_len() * 4,
            );
            let ts = use_ts.then(|| ctx.timestamp_queries("timestamps"));
            ((g, h, inst, road, phases, grid, states, iso, acc, pyr), ts)
        })?;
        let (g, h, inst, road, phases, grid, states, iso, acc, pyr) = &buffers;
        timing.roads += n_roads;
        let bytes: u64 = [h, inst, road, phases, grid, states, iso, acc, pyr]
            .iter()
            .map(|b| b.size())
            .sum::<u64>()
            + g.size();
        timing.device_bytes_per_instance = timing
            .device_bytes_per_instance
            .max(bytes as f64 / n as f64);
        let road_bg = ctx.bind(&k.road_phases, &[g, h, road, phases, grid], &[1, 4])?;
        let synth_bg = ctx.bind(&k.road_synth, &[g, h, road, phases, grid], &[])?;
        let int_bg = ctx.bind(&k.integrate, &[g, inst, grid, states, acc], &[])?;
        let iso_bg = ctx.bind(&k.iso, &[g, inst, states, acc, iso, pyr], &[])?;

        // One pass per submission; with timestamps its GPU time is read back right after.
        let run_pass = |label: &str,
                        pipeline: &wgpu::ComputePipeline,
                        bg: &wgpu::BindGroup,
                        wg: (u32, u32, u32)| {
            ctx.run_pass(label, pipeline, bg, wg, ts.as_ref())
        };
        let add = |acc: &mut Option<f64>, v: Option<f64>| {
            if let Some(v) = v {
                *acc = Some(acc.unwrap_or(0.0) + v);
            }
        };

        // Rows (two per road) along y and z: row = gid.y + 65 535·gid.z.
        let rows = 2 * n_roads;
        let (ry, rz) = (
            rows.min(MAX_WORKGROUPS) as u32,
            rows.div_ceil(MAX_WORKGROUPS) as u32,
        );
        // A measured profile's grid came from the host; otherwise synthesise it here.
        if scn.measured.is_none() {
            let t = run_pass(
                "road_phases",
                &k.road_phases,
                &road_bg,
                (workgroups(harmonics.len() as u64), ry, rz),
            )?;
            add(&mut timing.road_gpu_s, t);
            let t = run_pass(
                "road_synth",
                &k.road_synth,
                &synth_bg,
                (workgroups(stride.div_ceil(ROAD_SYNTH_BLOCK)), ry, rz),
            )?;
            add(&mut timing.road_gpu_s, t);
        }

        let chunk = self.options.steps_per_dispatch as u64;
        let dispatches = scn.steps.div_ceil(chunk).max(1);
        let mut steps_dispatched = 0u64;
        let wg_int = workgroups_2d(n);
        let wg_iso = workgroups_2d(n * CHANNELS.len() as u64);
        for _ in 0..dispatches {
            if ts.is_some() {
                // Timed: one pass per submission, each read back (the bench's stage times).
                let t = run_pass("integrate", &k.integrate, &int_bg, (wg_int.0, wg_int.1, 1))?;
                add(&mut timing.integrate_gpu_s, t);
                let t = run_pass("iso_eval", &k.iso, &iso_bg, (wg_iso.0, wg_iso.1, 1))?;
                add(&mut timing.iso_gpu_s, t);
            } else {
                // Untimed: both passes of the chunk in one submission, one wait per chunk
                // (a pass boundary orders the ISO stage after the integrate stage).
                ctx.scoped("chunk", || {
                    let mut enc =
                        ctx.device
                            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                                label: Some("chunk"),
                            });
                    for (label, pipeline, bg, wg) in [
                        ("integrate", &k.integrate, &int_bg, wg_int),
                        ("iso_eval", &k.iso, &iso_bg, wg_iso),
                    ] {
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
                ctx.wait()?;
            }
            timing.dispatches += 1;
            steps_dispatched = (steps_dispatched + chunk).min(scn.steps);
            progress(done + steps_dispatched * n);
        }

        let out: Vec<GpuState> = ctx.read_buffer(states, batch.len())?;
        let iso_out: Vec<u32> = ctx.read_buffer(iso, batch.len() * ISO_STATE_PER_INSTANCE)?;
        timing.instance_steps += scn.steps * n;
        // A synthetic road's IRI from the grid the device synthesised (C = 1, unramped, the
        // same heights the instances drove, in f32): no road is synthesised again on the host.
        // A measured road's comes from the host (`road_iri`, cached).
        let device_grid: Option<Vec<f32>> = match scn.measured {
            None => Some(ctx.read_buffer(grid, (2 * n_roads * stride) as usize)?),
            Some(_) => None,
        };
        use rayon::prelude::*;
        let iris: Vec<[f64; 2]> = (0..batch.len())
            .into_par_iter()
            .map(|j| match &device_grid {
                Some(g) => iri_from_device_grid(scn, &batch[j], &instances[j], g, stride),
                None => crate::sim::road_columns::road_iri(scn, &batch[j]),
            })
            .collect();
        let iso_recs: Vec<&[u32]> = iso_out.chunks_exact(ISO_STATE_PER_INSTANCE).collect();
        (0..batch.len())
            .into_par_iter()
            .map(|j| {
                outcome(
                    scn,
                    &batch[j],
                    &out[j],
                    iso_recs[j],
                    iris[j],
                    first_index + j as u64,
                )
            })
            .collect()
    }
}

/// The IRI (m/km, left and right track) of instance `p` from the device's road grid `grid`
/// (rows of `stride` f32, row 2·road + track, C = 1, unramped): the twin of
/// `sim::road_columns::road_iri_uncached` on the heights the instance drove, scaled by √C.
fn iri_from_device_grid(
    scn: &Scenario,
    p: &InstanceParams,
    inst: &GpuInstance,
    grid: &[f32],
    stride: u64,
) -> [f64; 2] {
    let dx = scn.road.dx;
    let own_len = crate::road::grid::grid_len(scn.road_length(p.speed), dx);
    let n = crate::sim::road_columns::driven_samples(scn, p.speed, dx, own_len);
    let row = |t: u64| {
        let start = ((2 * inst.road_row as u64 + t) * stride) as usize;
        grid[start..start + n.min(stride as usize)]
            .iter()
            .map(|&h| h as f64)
            .collect::<Vec<f64>>()
    };
    let scale = p.c.max(0.0).sqrt();
    [0, 1].map(|t| crate::road::iri::iri_m_per_km(&row(t), dx) * scale)
}

/// Checks one instance's counters and finishes its metrics with the code the CPU path
/// uses (`iso2631` finishing, `sim::evaluate::finish_metrics`).
fn outcome(
    scn: &Scenario,
    p: &InstanceParams,
    st: &GpuState,
    iso: &[u32],
    iri: [f64; 2],
    index: u64,
) -> Result<InstanceOutcome> {
    let (steps, samples) = (st.steps_done as u64, st.samples_done as u64);
    if st.diverged_at != NO_DIVERGENCE {
        let step = st.diverged_at as u64;
        if steps != step || samples != step || step > scn.steps {
            return Err(Error::Gpu(format!(
                "instance {index}: inconsistent counters after divergence (step {step}, \
                 {steps} steps, {samples} samples)"
            )));
        }
        return Ok(InstanceOutcome {
            params: *p,
            steps_taken: steps,
            metrics: Err(Divergence {
                step,
                time_s: step as f64 * scn.dt,
                message: "non-finite state or derivative (GPU, f32)".into(),
            }),
        });
    }
    if steps != scn.steps || samples != scn.steps + 1 {
        return Err(Error::Gpu(format!(
            "instance {index}: the kernel took {steps} of {} steps ({samples} of {} samples): \
             it was cut short (a driver loop limit or a lost dispatch), so no result is returned",
            scn.steps,
            scn.steps + 1
        )));
    }
    let design = evaluator_design(scn, p)?;
    let mut channels: Vec<ChannelMetrics> = Vec::with_capacity(CHANNELS.len());
    for (ch, rec) in iso.chunks_exact(ISO_CHANNEL_WORDS).enumerate() {
        let taken = rec[STATE_LEN] as u64;
        if taken != samples {
            return Err(Error::Gpu(format!(
                "instance {index}, channel {}: the ISO stage took {taken} of {samples} samples: \
                 it was cut short, so no result is returned",
                CHANNELS[ch].name
            )));
        }
        for k in 0..NUM_LEVELS {
            let (taken, expected) = (
                rec[STATE_LEN + 1 + k] as u64,
                samples / level_period(design.band_decimation(), k),
            );
            if taken != expected {
                return Err(Error::Gpu(format!(
                    "instance {index}, channel {}: level {k} of the band pyramid took {taken} of \
                     {expected} samples: it was cut short, so no result is returned",
                    CHANNELS[ch].name
                )));
            }
        }
        let state: Vec<f32> = rec[..STATE_LEN]
            .iter()
            .map(|&b| f32::from_bits(b))
            .collect();
        channels.push(ChannelMetrics::from_accumulators(
            &ChannelAccumulators::from_state(&state, samples, &design),
            &design,
        ));
    }
    let mut corners = CornerAccumulators::default();
    for q in 0..3 {
        for c in 0..4 {
            corners.sum_sq[q][c] = st.corner_sum_sq[4 * q + c] as f64;
            corners.peak[q][c] = st.corner_peak[4 * q + c] as f64;
        }
    }
    corners.count = samples.saturating_sub(design.start_index());
    let values = finish_metrics_with_iri(scn, &channels, &corners, iri);
    if values.iter().any(|v| !v.is_finite()) {
        return Err(Error::Gpu(format!(
            "instance {index}: non-finite accumulator read back"
        )));
    }
    Ok(InstanceOutcome {
        params: *p,
        steps_taken: steps,
        metrics: Ok(values),
    })
}

impl Backend for GpuBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: "gpu".into(),
            device: self.ctx.describe(),
        }
    }

    fn max_batch(&self, scn: &Scenario) -> usize {
        let stride = grid_len(
            scn.road_length(scn.config.simulation.speed_mps),
            scn.road.dx,
        ) as u64;
        self.batch_limit(scn, stride)
    }

    fn run_batch(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<InstanceOutcome>> {
        self.check_scenario(scn)?;
        for p in batch {
            scn.check_road(p.speed)?;
        }
        let t0 = Instant::now();
        let mut timing = GpuTiming::default();
        // A synthetic road's IRI comes from the device's own road grid (`run_sub_batch`); a
        // measured road's is worked out on the host while the device integrates, once per
        // road, so that the outcomes find it cached.
        let (out, ()) = rayon::join(
            || self.device_work(scn, batch, progress, &mut timing),
            || {
                if scn.measured.is_some() {
                    crate::sim::road_columns::prefill_iri(scn, batch)
                }
            },
        );
        let out = out?;
        timing.wall_s = t0.elapsed().as_secs_f64();
        if let Ok(mut t) = self.timing.lock() {
            *t = timing;
        }
        Ok(out)
    }
}

impl GpuBackend {
    /// Every sub-batch of `batch` through the device, in order.
    fn device_work(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
        timing: &mut GpuTiming,
    ) -> Result<Vec<InstanceOutcome>> {
        self.with_kernels(scn, |k| {
            let mut out = Vec::with_capacity(batch.len());
            let mut start = 0usize;
            while start < batch.len() {
                // Grow the sub-batch while its longest road still fits the limit.
                let mut end = start;
                let mut stride = 0u64;
                while end < batch.len() {
                    let s = grid_len(scn.road_length(batch[end].speed), scn.road.dx) as u64;
                    let s = stride.max(s);
                    if end > start && end - start + 1 > self.batch_limit(scn, s) {
                        break;
                    }
                    stride = s;
                    end += 1;
                }
                let sub = &batch[start..end];
                let done = start as u64 * scn.steps;
                out.extend(self.run_sub_batch(
                    k,
                    scn,
                    sub,
                    start as u64,
                    done,
                    progress,
                    timing,
                )?);
                start = end;
            }
            Ok(out)
        })
    }
}
