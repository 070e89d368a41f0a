//! The lane path (`ridesweep::sim::lanes`, the CPU backend's integration) against the scalar f64
//! reference (`sim::run_instance_on`): every metric column, the step counts and the
//! divergences equal bit for bit, on the committed studies' first batches.

use crate::common;

use ridesweep::sim::cpu_backend::{run_instance_on, unit_roads};
use ridesweep::sim::{Backend, CpuBackend, InstanceOutcome, InstanceParams, Scenario};
use ridesweep::sweep::{load, Plan};

/// The first `take` instances of the first batch of study `name`, with the scenario (its
/// drive shortened to `duration_s` where given, to keep the scalar reference quick).
fn first_batch(
    name: &str,
    take: usize,
    duration_s: Option<f64>,
) -> (Scenario, Vec<InstanceParams>) {
    let path = common::repo().join("configs").join(name);
    let (mut cfg, sw) = load(&path, None).unwrap_or_else(|e| panic!("{name}: {e}"));
    let plan = Plan::new(&cfg, &sw).unwrap();
    if let Some(d) = duration_s {
        cfg.simulation.duration_s = d;
    }
    let n = (sw.batch as u64).min(plan.len());
    // Spread over the batch: every scenario and several roads.
    let stride = (n / take as u64).max(1);
    let batch = (0..n)
        .step_by(stride as usize)
        .take(take)
        .map(|i| plan.params(&sw, i).unwrap())
        .collect();
    (Scenario::new(cfg).unwrap(), batch)
}

fn scalar(scn: &Scenario, batch: &[InstanceParams]) -> Vec<InstanceOutcome> {
    let roads = unit_roads(scn, batch);
    batch
        .iter()
        .enumerate()
        .map(|(i, p)| run_instance_on(scn, p, &roads[&p.road_seed], i as u64))
        .collect()
}

fn assert_bitwise(what: &str, lanes: &[InstanceOutcome], reference: &[InstanceOutcome]) {
    assert_eq!(lanes.len(), reference.len());
    let names = ridesweep::sim::metric_names();
    for (i, (a, b)) in lanes.iter().zip(reference).enumerate() {
        assert_eq!(a.params, b.params, "{what} #{i}");
        assert_eq!(a.steps_taken, b.steps_taken, "{what} #{i}: steps");
        match (&a.metrics, &b.metrics) {
            (Ok(x), Ok(y)) => {
                assert_eq!(x.len(), y.len());
                for (k, (u, v)) in x.iter().zip(y).enumerate() {
                    assert!(
                        u.to_bits() == v.to_bits(),
                        "{what} #{i} {}: lanes {u:e} vs scalar {v:e}",
                        names[k]
                    );
                }
            }
            (Err(x), Err(y)) => assert_eq!(x, y, "{what} #{i}"),
            _ => panic!(
                "{what} #{i}: {:?} vs {:?}",
                a.metrics.is_ok(),
                b.metrics.is_ok()
            ),
        }
    }
}

#[test]
fn paper_study_first_batch_equals_the_scalar_path_bit_for_bit() {
    // 10 instances: two full lane groups and a short one (its spare lanes repeat a member).
    let (scn, batch) = first_batch("study_paper.toml", 10, None);
    assert!(batch.iter().any(|p| p.control.active) && batch.iter().any(|p| !p.control.active));
    let lanes = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    assert_bitwise("study_paper", &lanes, &scalar(&scn, &batch));
}

#[test]
fn calibrated_study_first_batch_equals_the_scalar_path_bit_for_bit() {
    // 61 s drives shortened to 3 s (metrics from 0.5 s + axle delay): the same arithmetic.
    let (scn, batch) = first_batch("study_paper_calibrated.toml", 8, Some(3.0));
    let lanes = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    assert_bitwise("study_paper_calibrated", &lanes, &scalar(&scn, &batch));
}

#[test]
fn road_class_study_mixed_speeds_and_roughness_equal_the_scalar_path() {
    // Lanes of one group at different speeds (metrics starts), C and controllers.
    let (scn, batch) = first_batch("study_road_classes_calibrated.toml", 8, Some(2.0));
    let lanes = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    assert_bitwise(
        "study_road_classes_calibrated",
        &lanes,
        &scalar(&scn, &batch),
    );
}

#[test]
fn a_diverging_lane_stops_alone_and_as_the_scalar_path_does() {
    // τ far below the stability limit with a huge Γ blows up; its group's other lanes go on.
    let scn = common::scenario_with(|c| c.simulation.duration_s = 1.5);
    let mut batch: Vec<InstanceParams> = (1..=4).map(|s| scn.base_instance(s).unwrap()).collect();
    batch[1].control.active = true;
    batch[1].control.tau = 1e-6;
    batch[1].control.gamma = [1e7; 3];
    batch[2].control.active = true;
    batch[2].control.tau = 0.1;
    let lanes = CpuBackend::default()
        .run_batch(&scn, &batch, &|_| {})
        .unwrap();
    let reference = scalar(&scn, &batch);
    assert!(
        reference[1].metrics.is_err(),
        "the test instance must diverge"
    );
    assert!(reference[0].metrics.is_ok() && reference[2].metrics.is_ok());
    assert_bitwise("divergence", &lanes, &reference);
}
