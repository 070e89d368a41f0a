//! How large each per-batch buffer is, and so how many instances a sub-batch may hold: every
//! buffer must fit the adapter's largest storage binding, and a batch larger than that runs
//! as several sub-batches.

use super::options::GpuOptions;
use crate::gpu::layout::GpuState;
use crate::iso2631::evaluator::STATE_LEN;
use crate::iso2631::octaves::{PyramidLayout, NUM_LEVELS};
use crate::road::grid::grid_len;
use crate::sim::evaluate::evaluator_design;
use crate::sim::metrics::CHANNELS;
use crate::sim::{InstanceParams, Scenario};

/// 32-bit words of one channel's ISO record (`IsoChannel`: the evaluator state, the count of
/// samples the front took, then the samples each level of the band pyramid took).
pub const ISO_CHANNEL_WORDS: usize = STATE_LEN + 1 + NUM_LEVELS;
/// 32-bit words of ISO records per instance.
pub const ISO_STATE_PER_INSTANCE: usize = CHANNELS.len() * ISO_CHANNEL_WORDS;

/// The band pyramid's layout for scenario `scn` (its D_b; one dispatch's samples).
pub(super) fn pyramid(scn: &Scenario, options: &GpuOptions) -> PyramidLayout {
    // An unusable rate fails later with its own error; D_b = 1 is the largest layout.
    let decim_b = scn
        .base_instance(0)
        .ok()
        .and_then(|p| evaluator_design(scn, &p).ok())
        .map_or(1, |d| d.band_decimation());
    PyramidLayout {
        decim_b,
        chunk_samples: options.steps_per_dispatch + 1,
    }
}

/// Bytes of the buffers whose size depends on the sub-batch: `n` instances on `n_roads`
/// roads of `stride` samples with `harmonics` road harmonics (the globals, harmonics,
/// instance and road records are as long as their host vectors).
pub(super) struct BufferSizes {
    /// Phase table: a row per track of every road, one f32 pair per harmonic.
    pub phases: u64,
    /// Road grid: a row of `stride` f32 per track of every road.
    pub grid: u64,
    /// Integrator states.
    pub states: u64,
    /// ISO records (`ISO_STATE_PER_INSTANCE` words per instance).
    pub iso: u64,
    /// One chunk's channel accelerations (`steps_per_dispatch + 1` samples per channel).
    pub acc: u64,
    /// One chunk's band-pyramid records of every channel.
    pub pyramid: u64,
}

impl BufferSizes {
    /// The sizes for a sub-batch of that shape.
    pub fn new(
        scn: &Scenario,
        options: &GpuOptions,
        (n, n_roads, stride): (u64, u64, u64),
        harmonics: u64,
    ) -> Self {
        let channels = CHANNELS.len() as u64;
        BufferSizes {
            phases: 2 * n_roads * harmonics * 4,
            grid: 2 * n_roads * stride * 4,
            states: n * std::mem::size_of::<GpuState>() as u64,
            iso: n * ISO_STATE_PER_INSTANCE as u64 * 4,
            acc: n * channels * (options.steps_per_dispatch as u64 + 1) * 4,
            pyramid: n * channels * pyramid(scn, options).record_len() * 4,
        }
    }
}

/// Most instances one sub-batch may hold when its longest road has `stride` samples and no
/// buffer may exceed `max_binding` bytes.
pub(super) fn batch_limit(
    max_binding: u64,
    scn: &Scenario,
    options: &GpuOptions,
    stride: u64,
) -> usize {
    let max = max_binding;
    // Per instance at worst: a road of its own, and at least one harmonic's row.
    let harmonics = scn.road.harmonics.len().max(1) as u64;
    let one = BufferSizes::new(scn, options, (1, 1, stride.max(1)), harmonics);
    let mut n = (max / one.grid)
        .min(max / one.phases)
        .min(max / one.states)
        .min(max / one.iso)
        .min(max / one.acc)
        .min(max / one.pyramid.max(1));
    // Dispatch dimensions: every stage folds its invocations into (x, y) workgroups
    // (`workgroups_2d`; the road stages into (y, z) rows), up to 65 535² groups.
    n = n.min(u32::MAX as u64 / CHANNELS.len() as u64 / 2);
    let n = n.max(1) as usize;
    match options.max_batch {
        Some(cap) => n.min(cap.max(1)),
        None => n,
    }
}

/// The end of the sub-batch of `batch` that starts at `start`: grown while its longest road
/// still lets `limit(stride)` instances fit (at least one instance).
pub(super) fn sub_batch_end(
    scn: &Scenario,
    batch: &[InstanceParams],
    start: usize,
    limit: impl Fn(u64) -> usize,
) -> usize {
    let mut end = start;
    let mut stride = 0u64;
    while end < batch.len() {
        let s = grid_len(scn.road_length(batch[end].speed), scn.road.dx) as u64;
        let s = stride.max(s);
        if end > start && end - start + 1 > limit(s) {
            break;
        }
        stride = s;
        end += 1;
    }
    end
}
