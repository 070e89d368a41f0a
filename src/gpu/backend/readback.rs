//! The sub-batch's results back from the device: the states and ISO records (and a
//! synthetic road's grid, for its IRI), each through `GpuContext::read_buffer`, so a failed
//! mapping or a lost device is an error, never a zeroed buffer; then one outcome per
//! instance, in parallel (`metrics::outcome`).

use rayon::prelude::*;

use super::batch_run::{BatchRun, SubBatch};
use super::buffer_plan::ISO_STATE_PER_INSTANCE;
use super::buffers::BatchBuffers;
use super::metrics::{iri_from_device_grid, outcome};
use super::records::BatchRecords;
use crate::error::Result;
use crate::gpu::layout::GpuState;
use crate::sim::road_columns::road_iri;
use crate::sim::InstanceOutcome;

/// Reads sub-batch `sub`'s buffers `bufs` back and turns them into its outcomes, in order.
pub(super) fn read_outcomes(
    run: &BatchRun,
    sub: SubBatch,
    rec: &BatchRecords,
    bufs: &BatchBuffers,
) -> Result<Vec<InstanceOutcome>> {
    let (ctx, scn, batch) = (run.ctx, run.scn, sub.params);
    let out: Vec<GpuState> = ctx.read_buffer(&bufs.states, batch.len())?;
    let iso_out: Vec<u32> = ctx.read_buffer(&bufs.iso, batch.len() * ISO_STATE_PER_INSTANCE)?;
    // A synthetic road's IRI from the grid the device synthesised (C = 1, unramped, the
    // same heights the instances drove, in f32): no road is synthesised again on the host.
    // A measured road's comes from the host (`road_iri`, cached).
    let device_grid: Option<Vec<f32>> = match scn.measured {
        None => Some(ctx.read_buffer(&bufs.grid, (2 * rec.n_roads() * rec.stride) as usize)?),
        Some(_) => None,
    };
    let iris: Vec<[f64; 2]> = (0..batch.len())
        .into_par_iter()
        .map(|j| match &device_grid {
            Some(g) => iri_from_device_grid(scn, &batch[j], &rec.instances[j], g, rec.stride),
            None => road_iri(scn, &batch[j]),
        })
        .collect();
    let iso_recs: Vec<&[u32]> = iso_out.chunks_exact(ISO_STATE_PER_INSTANCE).collect();
    (0..batch.len())
        .into_par_iter()
        .map(|j| {
            outcome(
                scn,
                &batch[j],
                (&out[j], iso_recs[j]),
                iris[j],
                sub.first_index + j as u64,
            )
        })
        .collect()
}
