//! The passive factors of `[sweep.params]` (`k_susp_scale`, `b_susp_scale`, `k_seat_scale`,
//! `b_seat_scale`, `model::PassiveScales`) on the CPU paths: a factor equals the config
//! with that `[model]` value scaled, bit for bit, on the scalar path and in lanes; lanes on a
//! batch mixing factors equal the scalar path bit for bit.

use crate::common;

use ridesweep::model::PassiveScales;
use ridesweep::sim::{
    run_instance_cpu, Backend, CpuBackend, InstanceOutcome, InstanceParams, Scenario,
};

/// The paper's car with the sliding-mode controller (τ 0.3 s, stable), 2 s drives.
fn short(edit: impl FnOnce(&mut ridesweep::config::Config)) -> Scenario {
    common::scenario_with(|c| {
        c.simulation.duration_s = 2.0;
        c.controller.kind = ridesweep::config::ControllerKind::SlidingMode;
        c.controller.tau = 0.3;
        edit(c)
    })
}

fn metrics(o: &InstanceOutcome) -> Vec<u64> {
    o.metrics
        .as_ref()
        .unwrap_or_else(|d| panic!("diverged: {d:?}"))
        .iter()
        .map(|x| x.to_bits())
        .collect()
}

fn lanes(scn: &Scenario, batch: &[InstanceParams]) -> Vec<InstanceOutcome> {
    CpuBackend::default()
        .run_batch(scn, batch, &|_| {})
        .unwrap()
}

#[test]
fn k_susp_scale_2_equals_the_config_with_k_susp_doubled_bit_for_bit() {
    let scn = short(|_| {});
    let doubled = short(|c| c.model.k_susp = c.model.k_susp.map(|k| 2.0 * k));
    let unit = scn.base_instance(11).unwrap();
    let scaled = InstanceParams {
        passive: PassiveScales {
            k_susp: 2.0,
            ..PassiveScales::UNIT
        },
        ..unit
    };
    // Scalar path.
    let a = run_instance_cpu(&scn, &scaled, 0);
    let b = run_instance_cpu(&doubled, &unit, 0);
    assert_eq!(metrics(&a), metrics(&b));
    // The factor does something: the suspension's own travel changes.
    let plain = run_instance_cpu(&scn, &unit, 0);
    assert_ne!(metrics(&a), metrics(&plain));
    // Lanes (the CPU backend), four of each so that the groups are full.
    let la = lanes(&scn, &[scaled; 4]);
    let lb = lanes(&doubled, &[unit; 4]);
    for (x, y) in la.iter().zip(&lb) {
        assert_eq!(metrics(x), metrics(y));
        assert_eq!(metrics(x), metrics(&a));
    }
}

#[test]
fn lanes_on_a_batch_mixing_factors_equal_the_scalar_path_bit_for_bit() {
    let scn = short(|_| {});
    let f = |k_susp, b_susp, k_seat, b_seat| PassiveScales {
        k_susp,
        b_susp,
        k_seat,
        b_seat,
    };
    let factors = [
        PassiveScales::UNIT,
        f(1.5, 1.0, 1.0, 1.0),
        f(1.0, 0.7, 1.0, 1.0),
        f(1.0, 1.0, 2.0, 0.5),
        f(0.8, 1.3, 0.6, 1.7),
    ];
    // Interleaved (factors vary fastest) on two roads, passive and controlled: the backend
    // must regroup them into lanes of one description.
    let base = scn.base_instance(3).unwrap();
    let mut batch = Vec::new();
    for seed in [3u32, 4] {
        for active in [true, false] {
            for s in &factors {
                let mut p = InstanceParams {
                    road_seed: seed,
                    passive: *s,
                    ..base
                };
                if !active {
                    p.control = ridesweep::model::ControlParams::passive();
                }
                batch.push(p);
            }
        }
    }
    let got = lanes(&scn, &batch);
    assert_eq!(got.len(), batch.len());
    let mut distinct = std::collections::HashSet::new();
    for (i, (o, p)) in got.iter().zip(&batch).enumerate() {
        assert_eq!(o.params, *p, "#{i}: outcomes in batch order");
        let reference = run_instance_cpu(&scn, p, i as u64);
        assert_eq!(metrics(o), metrics(&reference), "#{i} {:?}", p.passive);
        distinct.insert(metrics(o));
    }
    // Every factor set gives its own result.
    assert_eq!(distinct.len(), batch.len());
}
