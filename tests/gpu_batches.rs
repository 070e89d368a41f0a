//! A sweep larger than one buffer runs as several batches with the same results.

mod gpu_support;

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
