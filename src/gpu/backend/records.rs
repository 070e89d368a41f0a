//! The host-side records of a sub-batch, the contents of its upload: one [`GpuInstance`] per
//! instance, one [`GpuRoad`] per distinct road, the harmonic table and the [`GpuGlobals`]
//! (each a `#[repr(C)]` twin of a WGSL struct in `gpu::layout`).

use super::options::GpuOptions;
use crate::config::TrackRelation;
use crate::error::Result;
use crate::gpu::layout::{GpuGlobals, GpuHarmonic, GpuInstance, GpuRoad};
use crate::road::grid::grid_len;
use crate::sim::evaluate::evaluator_design;
use crate::sim::{InstanceParams, Scenario};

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
    let static_loads = scn.tyre_static_loads(&p.passive);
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
        // On the config's own model, which the shaders are generated from (the backend runs
        // every batch on the unscaled scenario).
        k_susp_scale: p.passive.k_susp as f32,
        b_susp_scale: p.passive.b_susp as f32,
        k_seat_scale: p.passive.k_seat as f32,
        b_seat_scale: p.passive.b_seat as f32,
        tyre_preload: static_loads.map(|f| f as f32),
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

/// Every record one sub-batch uploads, built together because they depend on each other:
/// the roads are the instances' distinct seeds, and the globals carry the counts and the
/// longest road.
pub(super) struct BatchRecords {
    /// One per instance, `road_row` and `grid_len` set to its road's.
    pub instances: Vec<GpuInstance>,
    /// The distinct roads, in order of first appearance.
    pub roads: Vec<GpuRoad>,
    /// The harmonic table (the same for every road).
    pub harmonics: Vec<GpuHarmonic>,
    /// The constants, with this sub-batch's counts, stride and the test knobs.
    pub globals: GpuGlobals,
    /// Samples per road-grid row: the longest road of the sub-batch.
    pub stride: u64,
}

impl BatchRecords {
    /// The records of sub-batch `batch` of scenario `scn`.
    pub fn new(scn: &Scenario, batch: &[InstanceParams], options: &GpuOptions) -> Result<Self> {
        let mut instances: Vec<GpuInstance> = batch
            .iter()
            .map(|p| gpu_instance(scn, p))
            .collect::<Result<_>>()?;
        let roads = distinct_roads(&mut instances, scn.measured.is_none());
        let stride = roads.iter().map(|r| r.grid_len).max().unwrap_or(1) as u64;
        let mut globals = gpu_globals(scn);
        globals.n_instances = batch.len() as u32;
        globals.n_roads = roads.len() as u32;
        globals.chunk_steps = options.steps_per_dispatch;
        globals.grid_stride = stride as u32;
        if let Some(cap) = options.debug_step_cap {
            globals.debug_step_cap = cap;
        }
        if let Some(cap) = options.debug_iso_cap {
            globals.debug_iso_cap = cap;
        }
        if let Some(cap) = options.debug_level_cap {
            globals.debug_level_cap = cap;
        }
        Ok(BatchRecords {
            instances,
            roads,
            harmonics: gpu_harmonics(scn),
            globals,
            stride,
        })
    }

    /// Distinct roads of the sub-batch.
    pub fn n_roads(&self) -> u64 {
        self.roads.len() as u64
    }
}
