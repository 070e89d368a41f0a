//! The generated WGSL right-hand side equals the CPU `model::rhs` at random states, to f32
//! precision: |Δ_i| ≤ 1e-5·(|ref_i| + s_i), where s_i is the rms of component i over the
//! probes (an f32 evaluation of sums of spring and damper forces with cancellation loses a
//! few ulp of the largest term, which is of the order of the component's typical size).

#![allow(clippy::needless_range_loop)] // index loops over fixed-size model arrays read clearest

use crate::common::gpu_support;

use gpu_support::*;
use ridesweep::gpu::probes::{gpu_rhs, RhsProbe};
use ridesweep::model::{rhs, N_STATE};
use ridesweep::road::rng::{hash32, unit_from_bits};

#[test]
fn generated_rhs_matches_cpu() {
    let Some(ctx) = context() else { return };
    let scn = scenario(paper_config(1.0));
    let params = sample_instances(&scn, 64, 5);
    let u = |i: u32, k: u32| 2.0 * unit_from_bits(hash32(11, i, k)) - 1.0;
    let probes: Vec<RhsProbe> = (0..512u32)
        .map(|i| {
            let mut x = [0.0; N_STATE];
            for k in 0..N_STATE {
                // Positions ~1 cm (angles ~0.05 rad), velocities ~0.2 m/s, û ~ 300 N.
                let scale = match k {
                    1 | 2 => 0.05,
                    0..=18 => 0.01,
                    19..=37 => 0.2,
                    _ => 300.0,
                };
                x[k] = scale * u(i, k as u32);
            }
            let mut p = params[i as usize % params.len()];
            // Exercise the force limit on some probes.
            if i % 4 == 3 {
                p.control.force_limit = 150.0;
            }
            RhsProbe {
                x,
                z: std::array::from_fn(|c| 0.005 * u(i, 100 + c as u32)),
                zd: std::array::from_fn(|c| 0.1 * u(i, 110 + c as u32)),
                params: p,
            }
        })
        .collect();
    let gpu = gpu_rhs(&ctx, &scn, &probes).unwrap();
    let cpu: Vec<[f64; 53]> = probes
        .iter()
        .map(|pr| {
            // The CPU sees the same f32-rounded inputs as the GPU.
            let x: [f64; N_STATE] = pr.x.map(|v| v as f32 as f64);
            let z = pr.z.map(|v| v as f32 as f64);
            let zd = pr.zd.map(|v| v as f32 as f64);
            let mut dx = [0.0; N_STATE];
            let e = rhs(&scn.model, &pr.params.control, &x, &z, &zd, &mut dx);
            let mut out = [0.0; 53];
            out[..N_STATE].copy_from_slice(&dx);
            out[41..45].copy_from_slice(&e.travel);
            out[45..49].copy_from_slice(&e.tyre_force);
            out[49..53].copy_from_slice(&e.actuator);
            out
        })
        .collect();
    let mut rms = [0.0f64; 53];
    for c in &cpu {
        for k in 0..53 {
            rms[k] += c[k] * c[k] / cpu.len() as f64;
        }
    }
    let rms = rms.map(f64::sqrt);
    let mut worst: f64 = 0.0;
    let mut worst_at = 0;
    for (g, c) in gpu.iter().zip(&cpu) {
        for k in 0..53 {
            let e = (g[k] as f64 - c[k]).abs() / (c[k].abs() + rms[k] + 1e-30);
            if e > worst {
                worst = e;
                worst_at = k;
            }
        }
    }
    println!("generated rhs vs CPU: max |Δ|/(|ref| + rms) = {worst:.2e} (component {worst_at}; bound 1e-5)");
    assert!(worst <= 1e-5, "component {worst_at}: {worst:e}");
}
