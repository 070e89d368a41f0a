//! Each road once: a batch whose instances share road seeds (other C, speed, controller)
//! gives the same metrics as the same instances each on a road of its own. The shared batch
//! synthesises each distinct road once at unit roughness; every instance reads it through
//! its own √C and ramp-in. The CPU path must agree bit for bit (the samples of a unit road do
//! not depend on the grid's length); the GPU path to f32 rounding of the same operations
//! (it runs the same shader on the same values, so in practice exactly too).

use crate::common::gpu_support;

use gpu_support::*;
use ridesweep::gpu::{GpuBackend, GpuOptions};
use ridesweep::sim::cpu_backend::unit_roads;
use ridesweep::sim::{run_instance_cpu, Backend, CpuBackend, InstanceParams, Scenario};

/// 12 instances on 3 roads: instance i runs on the road of instance i % 3, with its own C,
/// speed (10–30 m/s, so different grid lengths and ramp lengths) and controller.
fn shared_batch(scn: &Scenario) -> Vec<InstanceParams> {
    let mut batch = sample_instances(scn, 12, 21);
    for i in 3..12 {
        batch[i].road_seed = batch[i % 3].road_seed;
    }
    batch
}

fn metrics(o: &ridesweep::sim::InstanceOutcome) -> &[f64] {
    o.metrics.as_ref().expect("no divergence")
}

#[test]
fn cpu_shared_roads_give_the_metrics_of_own_roads() {
    let scn = scenario(paper_config(1.2));
    let batch = shared_batch(&scn);
    assert_eq!(unit_roads(&scn, &batch).len(), 3, "3 distinct roads");
    let shared = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    let mut differ = 0;
    for (i, (p, o)) in batch.iter().zip(&shared).enumerate() {
        let alone = run_instance_cpu(&scn, p, i as u64);
        assert_eq!(o.steps_taken, scn.steps);
        // 1.2 s reaches past the metrics start (ramp 0.5 s + axle delay): real values.
        assert!(metrics(o)[1] > 0.0, "a_w of the first channel accumulated");
        assert_eq!(metrics(o), metrics(&alone), "instance {i}");
        // The instances on one road are still different instances.
        if i >= 3 && metrics(o) != metrics(&shared[i % 3]) {
            differ += 1;
        }
    }
    assert_eq!(
        differ, 9,
        "instances sharing a road keep their own C/speed/controller"
    );
    println!("CPU: 12 instances on 3 shared roads equal their own-road runs bit for bit");
}

#[test]
fn gpu_shared_roads_give_the_metrics_of_own_roads() {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(1.2));
    let batch = shared_batch(&scn);
    let gpu = GpuBackend::new(ctx, GpuOptions::default());
    let shared = gpu.run_batch(&scn, &batch, &|_| {}).unwrap();
    assert_eq!(
        gpu.last_timing().roads,
        3,
        "3 roads synthesised for 12 instances"
    );
    let mut worst: f64 = 0.0;
    for (p, o) in batch.iter().zip(&shared) {
        let alone = gpu
            .run_batch(&scn, std::slice::from_ref(p), &|_| {})
            .unwrap();
        assert_eq!(gpu.last_timing().roads, 1);
        for (a, b) in metrics(o).iter().zip(metrics(&alone[0])) {
            let rel = (a - b).abs() / a.abs().max(b.abs()).max(1e-30);
            worst = worst.max(rel);
        }
    }
    println!("GPU: shared vs own roads, largest relative difference {worst:.2e} (bound 1e-6)");
    assert!(
        worst <= 1e-6,
        "shared roads change the GPU metrics by {worst:e}"
    );
    // And the shared GPU batch still agrees with the CPU reference (validate's tolerance).
    let cpu = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    let cmp = ridesweep::gpu::validation::compare(&shared, &cpu).unwrap();
    let (w, name) = cmp.worst();
    println!("GPU vs CPU on shared roads: worst {w:.2e} ({name})");
    assert!(w <= 1e-3, "GPU vs CPU {w:e} at {name}");
}
