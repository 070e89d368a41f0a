//! Every per-instance metric of the GPU path agrees with the f64 CPU path within 1e-3
//! relative, on the paper config (passive and sliding-mode instances with random road
//! seeds, C, speeds and gains; τ ≥ 0.1 s, see `gpu_support::sample_instances`).
//!
//! Relative difference: |g − c| / max(|c|, floor) with the floors of
//! `ridesweep::gpu::compare` (1e-3 × the channel's unweighted rms for channel metrics: the
//! 50–80 Hz bands of the occupant segments hold only 1e-4–1e-6 of it and sit at the f32
//! rounding level; 1e-9 of the unit for the others). Achieved: ≤ 1.1e-4. Duration shortened to 2 s (CI has 2 cores); the metrics window
//! starts at ramp end + axle delay, 0.64–0.92 s.

use crate::common::gpu_support;

use gpu_support::*;
use ridesweep::gpu::compare::{fold_max, relative_differences};
use ridesweep::gpu::{GpuBackend, GpuOptions};
use ridesweep::sim::{metric_names, Backend, CpuBackend};

const TOLERANCE: f64 = 1e-3;

#[test]
fn gpu_metrics_agree_with_cpu() {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(2.0));
    let batch = sample_instances(&scn, 256, 2026);
    let gpu = GpuBackend::new(ctx, GpuOptions::default());
    let t = std::time::Instant::now();
    let g = gpu.run_batch(&scn, &batch, &|_| {}).unwrap();
    let tg = t.elapsed();
    let t = std::time::Instant::now();
    let c = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    println!(
        "{} instances × {} steps: GPU {tg:?}, CPU {:?}",
        batch.len(),
        scn.steps,
        t.elapsed()
    );
    let names = metric_names();
    let mut worst = vec![0.0f64; names.len()];
    for (go, co) in g.iter().zip(&c) {
        assert_eq!(go.steps_taken, scn.steps);
        let (gm, cm) = (go.metrics.as_ref().unwrap(), co.metrics.as_ref().unwrap());
        fold_max(&mut worst, &relative_differences(&names, gm, cm));
    }
    let mut overall: (f64, &str) = (0.0, "");
    for (k, n) in names.iter().enumerate() {
        if worst[k] > overall.0 {
            overall = (worst[k], n);
        }
    }
    for (k, n) in names.iter().enumerate() {
        if !c[0].metrics.as_ref().unwrap()[k].is_nan() {
            println!("  {n:28} max rel diff {:.2e}", worst[k]);
        }
    }
    println!(
        "largest relative difference: {:.2e} ({}), tolerance {TOLERANCE:e}",
        overall.0, overall.1
    );
    assert!(
        overall.0 <= TOLERANCE,
        "{} differs by {:e}",
        overall.1,
        overall.0
    );
}

/// The paper's own controller (τ = 0.01 s, Γ = 500, α = 0.8) and passive suspension, at
/// the paper's speed and C: the slowly unstable wheel-hop mode of τ = 0.01 grows little over
/// 2 s, so the same tolerance holds (figure printed).
#[test]
fn paper_controller_agrees_with_cpu() {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(2.0));
    let mut batch = Vec::new();
    for i in 0..32u32 {
        let mut p = scn.base_instance(1000 + i).unwrap();
        p.control = scn.base_control();
        p.control.active = i % 2 == 1;
        batch.push(p);
    }
    let g = GpuBackend::new(ctx, GpuOptions::default())
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    let c = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    let names = metric_names();
    let mut worst: (f64, String) = (0.0, String::new());
    for (go, co) in g.iter().zip(&c) {
        let (gm, cm) = (go.metrics.as_ref().unwrap(), co.metrics.as_ref().unwrap());
        for (k, r) in relative_differences(&names, gm, cm).into_iter().enumerate() {
            if r > worst.0 {
                worst = (r, names[k].clone());
            }
        }
    }
    println!(
        "paper controller (τ = 0.01 s): largest relative difference {:.2e} ({})",
        worst.0, worst.1
    );
    assert!(worst.0 <= TOLERANCE);
}
