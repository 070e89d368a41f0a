//! The per-batch buffer set on the device ([`BatchBuffers`], one field per WGSL binding) and
//! the bind groups of the four production stages ([`BindGroups`]): which buffer sits at
//! which binding of which stage is decided here and nowhere else.

use super::batch_run::{BatchRun, SubBatch};
use super::buffer_plan::BufferSizes;
use super::records::BatchRecords;
use crate::error::Result;
use crate::gpu::layout::GpuState;
use crate::gpu::measured_road::measured_grid_rows;

/// The buffers of one sub-batch (each stage file's `@binding` lines say where it reads
/// them; [`BindGroups::new`] binds them in that order).
pub(super) struct BatchBuffers {
    /// `GpuGlobals` (uniform).
    pub globals: wgpu::Buffer,
    /// `GpuHarmonic` table.
    pub harmonics: wgpu::Buffer,
    /// `GpuInstance` records.
    pub instances: wgpu::Buffer,
    /// `GpuRoad` records (distinct roads).
    pub roads: wgpu::Buffer,
    /// The roads' phase tables (`road_phases` writes, `road_synth` reads).
    pub phases: wgpu::Buffer,
    /// The road grids, two rows per road (synthesised, or a measured profile's stretches).
    pub grid: wgpu::Buffer,
    /// `GpuState` per instance: the integrator state and its step counters.
    pub states: wgpu::Buffer,
    /// ISO records per instance and channel (evaluator state and sample counters).
    pub iso: wgpu::Buffer,
    /// One chunk's channel accelerations (integrate writes, iso_eval reads).
    pub acc: wgpu::Buffer,
    /// One chunk's band-pyramid records.
    pub pyramid: wgpu::Buffer,
    /// Timestamp queries, when asked for and the device has them.
    pub timestamps: Option<(wgpu::QuerySet, wgpu::Buffer)>,
}

impl BatchBuffers {
    /// Creates and fills the buffers of sub-batch `sub` from its records `rec`.
    pub fn create(run: &BatchRun, sub: SubBatch, rec: &BatchRecords) -> Result<Self> {
        let (ctx, scn) = (run.ctx, run.scn);
        let shape = (sub.len(), rec.n_roads(), rec.stride);
        let sizes = BufferSizes::new(scn, run.options, shape, rec.harmonics.len() as u64);
        let states0 = vec![GpuState::initial(); sub.params.len()];
        let use_ts = run.options.timestamps && ctx.has_timestamps();
        ctx.scoped("batch set-up", || {
            use wgpu::util::DeviceExt;
            let globals = ctx
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("globals"),
                    contents: bytemuck::bytes_of(&rec.globals),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
            let harmonics = ctx.storage_buffer("harmonics", bytemuck::cast_slice(&rec.harmonics));
            let instances = ctx.storage_buffer("instances", bytemuck::cast_slice(&rec.instances));
            let roads = ctx.storage_buffer("roads", bytemuck::cast_slice(&rec.roads));
            let phases = ctx.empty_storage("phases", sizes.phases);
            // A measured profile's stretches come from the host, one row pair per instance
            // (`distinct_roads` unshared); a synthetic road is synthesised on the device.
            let grid = match &scn.measured {
                Some(_) => ctx.storage_buffer(
                    "road grid",
                    bytemuck::cast_slice(&measured_grid_rows(scn, sub.params, rec.stride)),
                ),
                None => ctx.empty_storage("road grid", sizes.grid),
            };
            let states = ctx.storage_buffer("states", bytemuck::cast_slice(&states0));
            let iso = ctx.empty_storage("iso states", sizes.iso);
            let acc = ctx.empty_storage("channel accelerations", sizes.acc);
            let pyramid = ctx.empty_storage("band pyramid", sizes.pyramid);
            let timestamps = use_ts.then(|| ctx.timestamp_queries("timestamps"));
            BatchBuffers {
                globals,
                harmonics,
                instances,
                roads,
                phases,
                grid,
                states,
                iso,
                acc,
                pyramid,
                timestamps,
            }
        })
    }

    /// Bytes allocated on the device by the set (the timestamp queries left out).
    pub fn bytes(&self) -> u64 {
        [
            &self.harmonics,
            &self.instances,
            &self.roads,
            &self.phases,
            &self.grid,
            &self.states,
            &self.iso,
            &self.acc,
            &self.pyramid,
        ]
        .iter()
        .map(|b| b.size())
        .sum::<u64>()
            + self.globals.size()
    }
}

/// The bind groups of the production stages over one [`BatchBuffers`].
pub(super) struct BindGroups {
    /// `road_phases` (leaves out the harmonics' binding 1 and the grid's binding 4).
    pub road_phases: wgpu::BindGroup,
    /// `road_synth`.
    pub road_synth: wgpu::BindGroup,
    /// `integrate`.
    pub integrate: wgpu::BindGroup,
    /// `iso_eval`.
    pub iso: wgpu::BindGroup,
}

impl BindGroups {
    /// Binds `b` to the pipelines of `run`.
    pub fn new(run: &BatchRun, b: &BatchBuffers) -> Result<Self> {
        let (ctx, k) = (run.ctx, run.kernels);
        let road = [&b.globals, &b.harmonics, &b.roads, &b.phases, &b.grid];
        Ok(BindGroups {
            road_phases: ctx.bind(&k.road_phases, &road, &[1, 4])?,
            road_synth: ctx.bind(&k.road_synth, &road, &[])?,
            integrate: ctx.bind(
                &k.integrate,
                &[&b.globals, &b.instances, &b.grid, &b.states, &b.acc],
                &[],
            )?,
            iso: ctx.bind(
                &k.iso,
                &[
                    &b.globals,
                    &b.instances,
                    &b.states,
                    &b.acc,
                    &b.iso,
                    &b.pyramid,
                ],
                &[],
            )?,
        })
    }
}
