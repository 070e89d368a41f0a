//! The three calibrated study configs: they build on the calibrated occupant, drive at least
//! 60 s of metrics window, use a sliding-mode τ the linear analysis calls stable, and plan
//! to their documented sizes.

use std::path::Path;

use ridesweep::analysis::modal_report;
use ridesweep::config::ControllerKind;
use ridesweep::sim::Scenario;
use ridesweep::sweep::{load, Plan};

fn load_study(name: &str) -> (ridesweep::config::Config, ridesweep::sweep::SweepConfig) {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("configs/study_{name}_calibrated.toml"));
    load(&path, None).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn calibrated_studies_use_the_calibrated_occupant_60_s_and_a_stable_tau() {
    let occupant = ridesweep::config::load_config(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/car_calibrated.toml"),
    )
    .unwrap();
    for (name, size) in [("paper", 600), ("gains", 128 * 6), ("road_classes", 600)] {
        let (cfg, sw) = load_study(name);
        assert_eq!(cfg.model, occupant.model, "{name}");
        let scn = Scenario::new(cfg.clone()).unwrap();
        for speed in [10.0, 20.0, 30.0] {
            let window = cfg.simulation.duration_s - scn.metrics_start(speed);
            assert!(window >= 60.0, "{name}: {window} s at {speed} m/s");
        }
        assert_eq!(Plan::new(&cfg, &sw).unwrap().len(), size, "{name}");
        // Every sliding-mode scenario's τ (or the sampled range's lower end) is stable with
        // the paper's gains.
        let mut taus: Vec<f64> = sw
            .scenario
            .iter()
            .filter(|s| s.controller == Some(ControllerKind::SlidingMode))
            .map(|s| s.tau.unwrap_or(cfg.controller.tau))
            .collect();
        if let Some(ridesweep::sweep::ParamSpec::LogUniform { lo, .. }) = sw.params.0.get("tau") {
            taus.push(*lo);
        }
        assert!(!taus.is_empty(), "{name}");
        for tau in taus {
            let mut ctrl = scn.base_control();
            ctrl.active = true;
            ctrl.tau = tau;
            let r = modal_report(&scn.model, &ctrl).unwrap();
            assert!(
                r.unstable.is_empty(),
                "{name}: τ = {tau} s unstable: {:?}",
                r.unstable
            );
            assert!(scn.dt < r.rk4_dt_limit_s, "{name}");
        }
    }
}

#[test]
fn the_calibrated_paper_study_compares_with_the_printed_run() {
    let (_, sw) = load_study("paper");
    assert!(sw.report.paper);
    let dir = sw.report.compare_with_dir.expect("compare_with");
    assert!(dir.ends_with("results/study_paper"), "{}", dir.display());
}
