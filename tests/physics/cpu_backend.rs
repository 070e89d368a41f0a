//! The CPU reference backend end to end: metric columns are complete, finite and coherent.

use crate::common;

use ridesweep::sim::{metric_names, Backend, CpuBackend};

fn col(names: &[String], values: &[f64], name: &str) -> f64 {
    values[names
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no column {name}"))]
}

#[test]
fn paper_instances_give_complete_coherent_metrics() {
    let scn = common::scenario_with(|c| c.simulation.duration_s = 3.0);
    let mut batch = vec![scn.base_instance(1).unwrap(), scn.base_instance(2).unwrap()];
    let mut smc = scn.base_instance(1).unwrap();
    smc.control.active = true;
    smc.control.tau = 0.1;
    batch.push(smc);
    let out = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    let names = metric_names();
    for o in &out {
        assert_eq!(o.steps_taken, scn.steps);
        let m = o.metrics.as_ref().expect("no divergence");
        assert_eq!(m.len(), names.len());
        assert!(m.iter().all(|v| v.is_finite()), "non-finite metric");
        // The band powers of 1–80 Hz add up to at most the unweighted power (Parseval, with
        // a little band-edge overlap) and to a good part of it: the printed k6 = 500 N/m puts
        // a seat mode at 0.24 Hz, below the 1 Hz band, which carries the rest.
        let rms = col(&names, m, "seat.rms");
        let bands: f64 = ridesweep::sim::metrics::BAND_LABELS
            .iter()
            .map(|b| col(&names, m, &format!("seat.band_{b}")).powi(2))
            .sum();
        let ratio = bands.sqrt() / rms;
        assert!((0.5..1.05).contains(&ratio), "band total / rms = {ratio}");
        assert!(col(&names, m, "pelvis.fdp_hours") > 0.0);
        assert!(col(&names, m, "seat.crest_factor") > 1.0);
    }
    // Different roads, different metrics; the controller changes them too.
    let m0 = out[0].metrics.as_ref().unwrap();
    let m1 = out[1].metrics.as_ref().unwrap();
    let m2 = out[2].metrics.as_ref().unwrap();
    let a = col(&names, m0, "head.a_w");
    assert!((a - col(&names, m1, "head.a_w")).abs() > 1e-6 * a);
    assert!(col(&names, m2, "actuator_force_1.peak") > 0.0);
    assert_eq!(col(&names, m0, "actuator_force_1.peak"), 0.0);
    println!(
        "passive head a_w {a:.4} m/s², SMC (τ = 0.1 s) {:.4}",
        col(&names, m2, "head.a_w")
    );
}
