//! Small kernels and entry points that expose intermediate results for tests: the random
//! stream, the generated right-hand side, the synthesised road grid.

use super::backend::{distinct_roads, gpu_globals, gpu_harmonics, gpu_instance};
use super::context::GpuContext;
use super::kernels::{ComposedShaders, Kernels};
use super::layout::GpuInstance;
use crate::error::Result;
use crate::model::N_STATE;
use crate::sim::{InstanceParams, Scenario};

fn run(
    ctx: &GpuContext,
    label: &str,
    pipeline: &wgpu::ComputePipeline,
    bg: &wgpu::BindGroup,
    wg: (u32, u32),
) -> Result<()> {
    ctx.run_pass(label, pipeline, bg, (wg.0, wg.1, 1), None)?;
    Ok(())
}

/// hash32 of every (seed, stream, counter) triple, computed on the device.
pub fn gpu_hash32(ctx: &GpuContext, triples: &[[u32; 3]]) -> Result<Vec<u32>> {
    let shaders = ComposedShaders::for_scenario(&probe_scenario()?)?;
    let p = ctx.pipeline("probe_rng.wgsl", &shaders.probe_rng, "probe_rng")?;
    let input = ctx.storage_buffer("triples", bytemuck::cast_slice(triples));
    let output = ctx.empty_storage("hashes", triples.len() as u64 * 4);
    let bg = ctx.bind(&p, &[&input, &output], &[])?;
    run(
        ctx,
        "probe_rng",
        &p,
        &bg,
        ((triples.len() as u32).div_ceil(64), 1),
    )?;
    ctx.read_buffer(&output, triples.len())
}

/// A scenario for the stages that do not depend on it (the RNG probe composes with any).
fn probe_scenario() -> Result<Scenario> {
    let cfg: crate::config::Config = toml::from_str(include_str!("../../configs/paper.toml"))
        .map_err(|e| crate::Error::Other(format!("bundled paper config: {e}")))?;
    Scenario::new(cfg)
}

/// One probe of the right-hand side: state, road heights and velocities, controller.
#[derive(Clone, Copy, Debug)]
pub struct RhsProbe {
    /// State x.
    pub x: [f64; N_STATE],
    /// Road heights under the corners, m.
    pub z: [f64; 4],
    /// Road velocities, m/s.
    pub zd: [f64; 4],
    /// Instance (for its controller setting).
    pub params: InstanceParams,
}

/// The generated right-hand side at each probe: dx (41), travel, tyre force, actuator force.
pub fn gpu_rhs(ctx: &GpuContext, scn: &Scenario, probes: &[RhsProbe]) -> Result<Vec<[f32; 53]>> {
    let shaders = ComposedShaders::for_scenario(scn)?;
    let p = ctx.pipeline("probe_rhs.wgsl", &shaders.probe_rhs, "probe_rhs")?;
    let mut inputs = Vec::with_capacity(probes.len() * 49);
    for pr in probes {
        inputs.extend(pr.x.iter().chain(&pr.z).chain(&pr.zd).map(|&v| v as f32));
    }
    let insts: Vec<GpuInstance> = probes
        .iter()
        .map(|pr| gpu_instance(scn, &pr.params))
        .collect::<Result<_>>()?;
    let ib = ctx.storage_buffer("inputs", bytemuck::cast_slice(&inputs));
    let pb = ctx.storage_buffer("instances", bytemuck::cast_slice(&insts));
    let ob = ctx.empty_storage("outputs", probes.len() as u64 * 53 * 4);
    let bg = ctx.bind(&p, &[&ib, &pb, &ob], &[])?;
    run(
        ctx,
        "probe_rhs",
        &p,
        &bg,
        ((probes.len() as u32).div_ceil(64), 1),
    )?;
    let flat: Vec<f32> = ctx.read_buffer(&ob, probes.len() * 53)?;
    Ok(flat
        .chunks_exact(53)
        .map(|c| c.try_into().expect("53 values"))
        .collect())
}

/// The unit road grids (left, right track; C = 1 m³, no ramp-in) the device synthesises
/// for `batch`, one per instance of the instance's own length (the device synthesises each
/// distinct road once; instances on one road get copies of its row).
pub fn gpu_road_grids(
    ctx: &GpuContext,
    scn: &Scenario,
    batch: &[InstanceParams],
) -> Result<Vec<[Vec<f32>; 2]>> {
    let k = Kernels::new(ctx, scn)?;
    let mut insts: Vec<GpuInstance> = batch
        .iter()
        .map(|p| gpu_instance(scn, p))
        .collect::<Result<_>>()?;
    let own_len: Vec<u32> = insts.iter().map(|i| i.grid_len).collect();
    let roads = distinct_roads(&mut insts, true);
    let stride = roads.iter().map(|r| r.grid_len).max().unwrap_or(1);
    let harm = gpu_harmonics(scn);
    let mut g = gpu_globals(scn);
    g.n_instances = batch.len() as u32;
    g.n_roads = roads.len() as u32;
    g.grid_stride = stride;
    let n = roads.len() as u64;
    let gb = {
        use wgpu::util::DeviceExt;
        ctx.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("globals"),
                contents: bytemuck::bytes_of(&g),
                usage: wgpu::BufferUsages::UNIFORM,
            })
    };
    let hb = ctx.storage_buffer("harmonics", bytemuck::cast_slice(&harm));
    let ib = ctx.storage_buffer("roads", bytemuck::cast_slice(&roads));
    let phb = ctx.empty_storage("phases", 2 * n * harm.len() as u64 * 4);
    let grb = ctx.empty_storage("grid", 2 * n * stride as u64 * 4);
    let bg1 = ctx.bind(&k.road_phases, &[&gb, &hb, &ib, &phb, &grb], &[1, 4])?;
    let bg2 = ctx.bind(&k.road_synth, &[&gb, &hb, &ib, &phb, &grb], &[])?;
    run(
        ctx,
        "road_phases",
        &k.road_phases,
        &bg1,
        ((harm.len() as u32).div_ceil(64), 2 * n as u32),
    )?;
    run(
        ctx,
        "road_synth",
        &k.road_synth,
        &bg2,
        (
            (stride as u64)
                .div_ceil(super::backend::ROAD_SYNTH_BLOCK)
                .div_ceil(64) as u32,
            2 * n as u32,
        ),
    )?;
    let flat: Vec<f32> = ctx.read_buffer(&grb, (2 * n * stride as u64) as usize)?;
    Ok(insts
        .iter()
        .zip(&own_len)
        .map(|(inst, &len)| {
            let row = |t: usize| {
                let b = (2 * inst.road_row as usize + t) * stride as usize;
                flat[b..b + len as usize].to_vec()
            };
            [row(0), row(1)]
        })
        .collect())
}
