//! Measured road profiles on the GPU: the profile's stretch of every instance is resampled
//! on the host (f64, `road::measured`, the CPU path's code) and uploaded as the road grid,
//! in place of the device's synthesis from the phase table.

use crate::sim::{road_grid, InstanceParams, Scenario};

/// The road-grid buffer of a sub-batch from the measured profile: per instance the left
/// then the right track, each `stride` f32 samples (the layout `road_synth` writes and
/// `shaders/shared/road_lookup.wgsl` reads); samples past a shorter grid stay 0 and are
/// never read (each instance's `grid_len` bounds its lookups).
pub fn measured_grid_rows(scn: &Scenario, batch: &[InstanceParams], stride: u64) -> Vec<f32> {
    let stride = stride as usize;
    let mut rows = vec![0.0f32; 2 * batch.len() * stride];
    for (i, p) in batch.iter().enumerate() {
        let grid = road_grid(scn, p);
        for (t, track) in grid.tracks.iter().enumerate() {
            let row = &mut rows[(2 * i + t) * stride..][..stride];
            for (dst, &h) in row.iter_mut().zip(track) {
                *dst = h as f32;
            }
        }
    }
    rows
}
