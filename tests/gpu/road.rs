//! The device's unit road grid (C = 1 m³, no ramp-in: instances scale it at lookup) equals
//! the CPU's to f32 rounding, also where instances share a road.
//!
//! Bound: each grid value is Σ_k A_k cos(φ_k) over n harmonics plus the undulation. In f32 the phase-to-angle conversion (2^-24 relative of an
//! angle ≤ π), the cosine (a few ulp) and the n-term sum each add O(ε) per term, so
//! |Δ| ≤ K·ε·Σ|A_k| with ε = 2^-24; we require K = 16 (n = 200 terms summed in
//! sequence give at most about n·ε in the worst case, but rounding errors of a sum of
//! terms of random sign grow like √n, and the measured K, 3.5 on llvmpipe, is printed).

#![allow(clippy::needless_range_loop)] // index loops over fixed-size model arrays read clearest

use crate::common::gpu_support;

use gpu_support::*;
use ridesweep::gpu::probes::gpu_road_grids;
use ridesweep::sim::road_grid;

#[test]
fn road_grid_matches_cpu_to_f32_rounding() {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(1.0));
    let mut batch = sample_instances(&scn, 12, 3);
    // Instances 8..12 reuse the roads of 0..4 at other speeds (grid lengths) and C.
    for i in 8..12 {
        batch[i].road_seed = batch[i - 8].road_seed;
    }
    let gpu = gpu_road_grids(&ctx, &scn, &batch).unwrap();
    let sum_amp: f64 = scn
        .road
        .harmonics
        .iter()
        .map(|h| (1.0 - scn.road.q) * h.unit_amplitude)
        .sum::<f64>()
        + scn.road.q * scn.road.harmonic_amplitude(1.0);
    let eps = f32::EPSILON as f64 / 2.0;
    let mut worst_k: f64 = 0.0;
    for (p, g) in batch.iter().zip(&gpu) {
        let cpu = road_grid(&scn, p);
        let scale = sum_amp;
        for t in 0..2 {
            assert_eq!(cpu.tracks[t].len(), g[t].len(), "grid length");
            for (a, b) in cpu.tracks[t].iter().zip(&g[t]) {
                worst_k = worst_k.max((a - *b as f64).abs() / (eps * scale));
            }
        }
    }
    println!("road grid: max |Δ| = {worst_k:.2} ε Σ|A_k| (bound 16)");
    assert!(worst_k <= 16.0, "road grid differs by {worst_k} ε Σ|A|");
}
