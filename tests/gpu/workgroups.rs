//! The per-instance stages' workgroup size: 8 on a software adapter (so a small batch
//! spreads over llvmpipe's threads), 64 on a GPU, and the host's dispatch counts cover every
//! instance with either size.

use crate::common::gpu_support;

use gpu_support::*;
use ridesweep::gpu::backend::{stage_workgroup, workgroups_2d, SOFTWARE_WORKGROUP};
use ridesweep::gpu::kernels::Kernels;
use ridesweep::gpu::{GpuBackend, GpuOptions};
use ridesweep::sim::Backend;

#[test]
fn software_adapters_get_workgroups_of_eight_gpus_of_sixty_four() {
    assert_eq!(SOFTWARE_WORKGROUP, 8);
    assert_eq!(stage_workgroup(wgpu::DeviceType::Cpu), 8);
    for t in [
        wgpu::DeviceType::DiscreteGpu,
        wgpu::DeviceType::IntegratedGpu,
        wgpu::DeviceType::VirtualGpu,
        wgpu::DeviceType::Other,
    ] {
        assert_eq!(stage_workgroup(t), 64, "{t:?}");
    }
}

/// The kernels index invocation gid.x + gid.y·65 535·size: the grid must reach every
/// n − 1 with the fewest groups, y > 1 only when x is full (else the indices have holes).
#[test]
fn dispatch_grid_covers_every_invocation_with_either_size() {
    for size in [8u32, 64] {
        let s = size as u64;
        for n in [
            0u64,
            1,
            7,
            8,
            9,
            63,
            64,
            65,
            32 * 12,
            65_535 * s - 1,
            65_535 * s,
            65_535 * s + 1,
            3 * 65_535 * s + 5,
        ] {
            let (x, y) = workgroups_2d(n, size);
            let groups = x as u64 * y as u64;
            assert!(
                groups * s >= n,
                "size {size}, n {n}: {x}×{y} groups too few"
            );
            assert!(
                y == 1 || x == 65_535,
                "size {size}, n {n}: {x}×{y} leaves holes"
            );
            assert!(x as u64 <= 65_535);
            // Fewest groups: only the last row may be part-empty.
            let needed = n.div_ceil(s).max(1);
            assert!(groups - needed < 65_535, "size {size}, n {n}: {x}×{y}");
            assert_eq!(y as u64, needed.div_ceil(65_535), "size {size}, n {n}");
        }
    }
    // 32 instances (validate's batch) in workgroups of 8: four, one per two llvmpipe threads.
    assert_eq!(workgroups_2d(32, 8), (4, 1));
    assert_eq!(workgroups_2d(32, 64), (1, 1));
}

/// 19 instances on the device: three workgroups of 8 on llvmpipe, the last one part-empty.
/// Every instance takes every step, and the last instance's metrics are those it gets alone
/// (its index lands on its own data).
#[test]
fn a_batch_across_partial_workgroups_runs_every_instance() {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(0.4));
    let software = ctx.adapter_info.device_type == wgpu::DeviceType::Cpu;
    let k = Kernels::new(&ctx, &scn).unwrap();
    assert_eq!(k.workgroup, if software { 8 } else { 64 });
    let batch = sample_instances(&scn, 19, 4);
    let all = GpuBackend::new(ctx, GpuOptions::default())
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    assert_eq!(all.len(), 19);
    for (i, o) in all.iter().enumerate() {
        assert_eq!(o.steps_taken, scn.steps, "instance {i}");
        assert!(o.metrics.is_ok(), "instance {i}: {:?}", o.metrics);
    }
    let alone = GpuBackend::new(
        ridesweep::gpu::GpuContext::new().unwrap(),
        GpuOptions::default(),
    )
    .run_batch(&scn, &batch[18..], &|_| {})
    .unwrap();
    let (a, b) = (
        all[18].metrics.as_ref().unwrap(),
        alone[0].metrics.as_ref().unwrap(),
    );
    for (j, (u, v)) in a.iter().zip(b).enumerate() {
        assert!(
            u == v || (u.is_nan() && v.is_nan()),
            "metric {j}: {u} vs {v}"
        );
    }
    // Distinct instances give distinct numbers (not one instance's result copied).
    let m0 = all[0].metrics.as_ref().unwrap();
    assert!(m0.iter().zip(a).any(|(u, v)| u != v));
}
