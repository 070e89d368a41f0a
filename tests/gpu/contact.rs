//! The shaders with unilateral tyres and bump stops (issue 28) against the f64 CPU path, on
//! a rough road where wheels leave it and suspensions hit their stops: every metric within
//! the agreement tolerance, the regime columns measured against what they are about
//! (`ridesweep::gpu::compare`'s floors: the smallest tyre load against the static load,
//! shares of time absolutely, one lift-off more or less as 1e-3). The contact kinks are
//! where f32 and f64 part first: a sample whose total tyre load is within f32 rounding of 0
//! may count as airborne on one path only; the measured differences are printed.

use crate::common;
use crate::common::gpu_support::*;

use ridesweep::gpu::compare::{fold_max, relative_differences};
use ridesweep::gpu::{GpuBackend, GpuOptions};
use ridesweep::model::{BumpStopsConfig, TyreContact};
use ridesweep::sim::{metric_names, Backend, CpuBackend};

const TOLERANCE: f64 = 1e-3;

#[test]
fn gpu_agrees_with_cpu_with_lift_off_and_stop_contact() {
    let Some(ctx) = context() else { return };
    let mut cfg = common::paper_config();
    cfg.road.c = None;
    cfg.road.class = Some("D".into());
    cfg.simulation.speed_mps = 25.0;
    cfg.simulation.duration_s = 2.0;
    cfg.model.tyre_contact = TyreContact::Unilateral;
    cfg.model.bump_stops = Some(BumpStopsConfig {
        jounce_clearance_m: [0.03; 4],
        rebound_clearance_m: [0.03; 4],
        ..BumpStopsConfig::default()
    });
    let scn = scenario(cfg);
    let batch: Vec<_> = (0..16)
        .map(|s| scn.base_instance(500 + s).unwrap())
        .collect();
    let g = GpuBackend::new(ctx, GpuOptions::default())
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    let c = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    let names = metric_names();
    let code = names.iter().position(|n| n == "regime.code").unwrap();
    let mut worst = vec![0.0f64; names.len()];
    let mut both = 0;
    for (go, co) in g.iter().zip(&c) {
        assert_eq!(go.steps_taken, scn.steps);
        let (gm, cm) = (go.metrics.as_ref().unwrap(), co.metrics.as_ref().unwrap());
        both += (cm[code] == 3.0) as usize;
        fold_max(&mut worst, &relative_differences(&names, gm, cm));
    }
    assert!(
        both >= 8,
        "{both} of 16 instances with lift-off and stop contact"
    );
    let (mut top, mut at) = (0.0, "");
    for (k, n) in names.iter().enumerate() {
        let regime = n.starts_with("regime.")
            || n.contains("airborne_")
            || n.contains("stop_")
            || n.starts_with("tyre_load_");
        if regime {
            println!("  {n:28} max rel diff {:.2e}", worst[k]);
        }
        if worst[k] > top {
            (top, at) = (worst[k], n);
        }
    }
    println!("largest difference {top:.2e} ({at}), tolerance {TOLERANCE:e}");
    assert!(top <= TOLERANCE, "{at} differs by {top:e}");
}
