//! A sweep larger than one buffer runs as several batches with the same results.

use crate::common::gpu_support;

use gpu_support::*;
use ridesweep::gpu::{GpuBackend, GpuContext, GpuOptions};
use ridesweep::sim::Backend;

#[test]
fn several_batches_give_the_same_results_as_one() {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(0.5));
    let batch = sample_instances(&scn, 23, 9);
    let one = GpuBackend::new(ctx, GpuOptions::default());
    let a = one.run_batch(&scn, &batch, &|_| {}).unwrap();
    assert_eq!(one.last_timing().dispatches, 2);
    let small = GpuBackend::new(
        GpuContext::new().unwrap(),
        GpuOptions {
            max_batch: Some(5),
            ..GpuOptions::default()
        },
    );
    assert_eq!(small.max_batch(&scn), 5);
    let last = std::sync::Mutex::new(0u64);
    let b = small
        .run_batch(&scn, &batch, &|d| *last.lock().unwrap() = d)
        .unwrap();
    // 5 sub-batches of 2 dispatches each.
    assert_eq!(small.last_timing().dispatches, 10);
    assert_eq!(
        *last.lock().unwrap(),
        23 * scn.steps,
        "progress reaches every instance-step"
    );
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.params, y.params);
        let (mx, my) = (x.metrics.as_ref().unwrap(), y.metrics.as_ref().unwrap());
        for (u, v) in mx.iter().zip(my) {
            assert!(u == v || (u.is_nan() && v.is_nan()), "{u} vs {v}");
        }
    }
    println!("23 instances: one batch and 5 sub-batches agree exactly");
}

/// The ISO stage feeds samples in blocks aligned on band instants (D_b = 8 at 4 kHz) and the
/// ragged head and tail of a chunk one by one: a chunk length that is no multiple of D_b
/// (333 steps: every chunk has a head and a tail) must give the metrics of aligned chunks
/// (1000 steps), the same operations in the same order.
#[test]
fn unaligned_chunks_give_the_metrics_of_aligned_ones() {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(1.2));
    let batch = sample_instances(&scn, 6, 5);
    let aligned = GpuBackend::new(ctx, GpuOptions::default());
    let a = aligned.run_batch(&scn, &batch, &|_| {}).unwrap();
    let ragged = GpuBackend::new(
        GpuContext::new().unwrap(),
        GpuOptions {
            steps_per_dispatch: 333,
            ..GpuOptions::default()
        },
    );
    let b = ragged.run_batch(&scn, &batch, &|_| {}).unwrap();
    assert_eq!(
        ragged.last_timing().dispatches,
        15,
        "4800 steps in chunks of 333"
    );
    let mut worst: f64 = 0.0;
    for (x, y) in a.iter().zip(&b) {
        let (mx, my) = (x.metrics.as_ref().unwrap(), y.metrics.as_ref().unwrap());
        assert!(mx[1] > 0.0, "a_w accumulated");
        for (u, v) in mx.iter().zip(my) {
            worst = worst.max((u - v).abs() / u.abs().max(v.abs()).max(1e-30));
        }
    }
    println!("chunks of 333 vs 1000 steps: largest relative difference {worst:.2e} (bound 1e-6)");
    assert!(worst <= 1e-6, "{worst:e}");
}
