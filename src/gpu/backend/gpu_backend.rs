//! [`GpuBackend`]: `sim::Backend` on a device. A batch runs as sub-batches that fit the
//! adapter's buffers (`buffer_plan`); each sub-batch is records built on the host
//! (`records`), a buffer set and its bindings (`buffers`), the road and
//! chunk dispatches (`dispatch`) and the readback into outcomes
//! (`readback`, `counters`, `metrics`).

use std::sync::Mutex;
use std::time::Instant;

use super::batch_run::{BatchRun, SubBatch};
use super::buffer_plan::{batch_limit, sub_batch_end};
use super::buffers::{BatchBuffers, BindGroups};
use super::dispatch::{integrate_chunks, synthesise_roads};
use super::limits::check_scenario;
use super::options::{GpuOptions, GpuTiming};
use super::readback::read_outcomes;
use super::records::BatchRecords;
use crate::error::{Error, Result};
use crate::gpu::context::GpuContext;
use crate::gpu::kernels::{ComposedShaders, Kernels};
use crate::road::grid::grid_len;
use crate::sim::{Backend, BackendInfo, InstanceOutcome, InstanceParams, Scenario};

/// The GPU backend.
pub struct GpuBackend {
    ctx: GpuContext,
    options: GpuOptions,
    kernels: Mutex<Option<Kernels>>,
    timing: Mutex<GpuTiming>,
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
        match ComposedShaders::for_scenario(scn) {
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
        ComposedShaders::for_scenario(scn).map_or(0, |s| s.generated.iso_max_invocation_states)
    }

    /// Largest buffer a binding may have, bytes.
    fn max_binding(&self) -> u64 {
        let l = self.ctx.device.limits();
        l.max_storage_buffer_binding_size.min(l.max_buffer_size)
    }

    /// Most instances one sub-batch may hold when its longest road has `stride` samples.
    pub fn batch_limit(&self, scn: &Scenario, stride: u64) -> usize {
        batch_limit(self.max_binding(), scn, &self.options, stride)
    }

    /// Runs `f` with the pipelines of `scn`, compiling them when the model or the step
    /// changed since the last batch (both fix the generated code).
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

    /// Every sub-batch of `batch` through the device, in order.
    fn device_work(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
        timing: &mut GpuTiming,
    ) -> Result<Vec<InstanceOutcome>> {
        self.with_kernels(scn, |kernels| {
            let run = BatchRun {
                ctx: &self.ctx,
                kernels,
                scn,
                options: &self.options,
                progress,
            };
            let mut out = Vec::with_capacity(batch.len());
            let mut start = 0usize;
            while start < batch.len() {
                let end = sub_batch_end(scn, batch, start, |s| self.batch_limit(scn, s));
                let sub = SubBatch {
                    params: &batch[start..end],
                    first_index: start as u64,
                };
                out.extend(run_sub_batch(&run, sub, timing)?);
                start = end;
            }
            Ok(out)
        })
    }
}

/// Runs one sub-batch that fits the buffers: records, buffers, dispatches, readback.
fn run_sub_batch(
    run: &BatchRun,
    sub: SubBatch,
    timing: &mut GpuTiming,
) -> Result<Vec<InstanceOutcome>> {
    let rec = BatchRecords::new(run.scn, sub.params, run.options)?;
    let bufs = BatchBuffers::create(run, sub, &rec)?;
    timing.roads += rec.n_roads();
    timing.device_bytes_per_instance = timing
        .device_bytes_per_instance
        .max(bufs.bytes() as f64 / sub.len() as f64);
    let binds = BindGroups::new(run, &bufs)?;
    synthesise_roads(run, &rec, (&bufs, &binds), timing)?;
    integrate_chunks(run, sub, (&bufs, &binds), timing)?;
    read_outcomes(run, sub, &rec, &bufs)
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
        // The shaders are generated from the config's own model; each instance's passive
        // factors scale it in the generated right-hand side (`Instance.*_scale`).
        let unscaled = scn.scaled_for(&crate::model::PassiveScales::UNIT);
        let scn: &Scenario = &unscaled;
        check_scenario(scn, &self.options)?;
        for p in batch {
            scn.check_road(p.speed)?;
        }
        let t0 = Instant::now();
        let mut timing = GpuTiming::default();
        // A synthetic road's IRI comes from the device's own road grid (`readback`); a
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
