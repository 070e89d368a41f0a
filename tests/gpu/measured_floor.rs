//! The new channel and road input on the GPU: the floor channel's WGSL comes from the same
//! lever arms as the CPU's, and a measured profile (host-resampled grid uploaded in place of
//! the device synthesis) gives the CPU path's metrics, floor, SEAT, A(8) and IRI included.

use crate::common::gpu_support;

use gpu_support::*;
use ridesweep::gpu::codegen::{generate, lit};
use ridesweep::gpu::compare::{fold_max, relative_differences};
use ridesweep::gpu::{GpuBackend, GpuOptions};
use ridesweep::sim::evaluate::evaluator_design;
use ridesweep::sim::metrics::FLOOR_CHANNEL;
use ridesweep::sim::{metric_names, Backend, CpuBackend};

/// The generated store of the floor channel is ÿ5 + s_y θ̈ + (−s_a) α̈ with the config's
/// lever arms; a changed seat position changes the generated code.
#[test]
fn floor_wgsl_uses_the_seat_arm() {
    let mut cfg = paper_config(1.0);
    cfg.model.s_y = 0.9;
    cfg.model.s_a = 0.4;
    let scn = scenario(cfg);
    let p = scn.base_instance(1).unwrap();
    let g = generate(&scn.model, &evaluator_design(&scn, &p).unwrap());
    let want = format!(
        "acc_out[base + {FLOOR_CHANNEL}u * stride] = r.acc[0] * {} + r.acc[1] * {} + r.acc[2] * {}; // floor",
        lit(1.0),
        lit(0.9),
        lit(-0.4)
    );
    assert!(
        g.accumulate.contains(&want),
        "missing `{want}` in:\n{}",
        g.accumulate
    );
    assert!(g.channels.contains("const N_CHANNELS: u32 = 14u;"));
}

#[test]
fn gpu_agrees_with_cpu_on_a_measured_profile() {
    let Some(ctx) = context() else { return };
    let mut cfg = paper_config(2.0);
    cfg.road.profile = Some(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("configs/profiles/example_class_c.csv"),
    );
    let scn = scenario(cfg);
    let mut batch = sample_instances(&scn, 16, 77);
    for p in &mut batch {
        p.speed = p.speed.min(25.0); // the 152 m profile holds 2 s at any of these speeds
    }
    let gpu = GpuBackend::new(ctx, GpuOptions::default());
    let g = gpu.run_batch(&scn, &batch, &|_| {}).unwrap();
    let c = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    let names = metric_names();
    let mut worst = vec![0.0f64; names.len()];
    for (go, co) in g.iter().zip(&c) {
        assert_eq!(go.steps_taken, scn.steps);
        let (gm, cm) = (go.metrics.as_ref().unwrap(), co.metrics.as_ref().unwrap());
        fold_max(&mut worst, &relative_differences(&names, gm, cm));
    }
    let (k, w) = worst
        .iter()
        .enumerate()
        .fold((0, 0.0), |a, (k, &w)| if w > a.1 { (k, w) } else { a });
    for m in [
        "floor.a_w",
        "seat.seat_pct",
        "seat.a8",
        "seat.hours_to_eav",
        "road.iri_left",
    ] {
        let i = names.iter().position(|n| n == m).unwrap();
        println!("{m:20} max rel diff {:.2e}", worst[i]);
    }
    println!("largest: {w:.2e} ({})", names[k]);
    assert!(w < 1e-3, "{} differs by {w:.2e}", names[k]);
}
