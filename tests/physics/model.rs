//! The model: rest on a flat road, the controller's corner distribution, the description.

use crate::common;

use ridesweep::model::controller::{collect, distribute};
use ridesweep::model::{rhs, N_STATE};
use ridesweep::sim::{integrate_instance, road_grid};

#[test]
fn corner_distribution_returns_the_body_forces_exactly() {
    let (a, b, c, d) = (1.945, 2.115, 0.58, 1.16);
    let arms = ridesweep::model::description::corner_arms(a, b, c, d);
    for u in [
        [1000.0, 0.0, 0.0],
        [0.0, 500.0, 0.0],
        [0.0, 0.0, 250.0],
        [-812.5, 77.0, 13.25],
    ] {
        let corners = distribute(a, b, c, d, u);
        let back = collect(&arms, &corners);
        for i in 0..3 {
            assert!(
                (back[i] - u[i]).abs() < 1e-12 * (1.0 + u[i].abs()),
                "{u:?} → {back:?}"
            );
        }
        // The paper's split keeps the rear pair in the ratio d : c.
        assert!((corners[2] * c - corners[3] * d).abs() < 1e-9);
    }
}

#[test]
fn flat_road_leaves_the_system_at_rest() {
    for active in [false, true] {
        let scn = common::scenario_with(|cfg| {
            cfg.road.c = Some(0.0);
            cfg.road.q = 0.0;
            cfg.simulation.duration_s = 1.0;
        });
        let mut p = scn.base_instance(1).unwrap();
        p.control.active = active;
        let grid = road_grid(&scn, &p);
        let mut max_acc = 0.0f64;
        let x = integrate_instance(&scn, &p, &grid, 0, |s| {
            max_acc = s.dx.iter().fold(max_acc, |m, v| m.max(v.abs()));
        })
        .unwrap();
        assert!(x.iter().all(|&v| v == 0.0), "state moved: {x:?}");
        assert_eq!(max_acc, 0.0);
    }
}

#[test]
fn static_rhs_is_zero_and_a_bounce_displacement_pushes_back() {
    let scn = common::scenario_with(|_| {});
    let ctrl = scn.base_control();
    let mut dx = [0.0; N_STATE];
    rhs(
        &scn.model,
        &ctrl,
        &[0.0; N_STATE],
        &[0.0; 4],
        &[0.0; 4],
        &mut dx,
    );
    assert!(dx.iter().all(|&v| v == 0.0));
    let mut x = [0.0; N_STATE];
    x[0] = 0.01;
    rhs(&scn.model, &ctrl, &x, &[0.0; 4], &[0.0; 4], &mut dx);
    // Body up 1 cm: the four suspension springs (95 540 N/m) and the seat spring pull it
    // down: ÿ5 = −(Σk5i + k6)·0.01 / m5 (the seat mass does not move yet).
    let expect = -(27000.0 * 2.0 + 20770.0 * 2.0 + 500.0) * 0.01 / 1108.64;
    assert!((dx[19] - expect).abs() < 1e-9, "{} vs {expect}", dx[19]);
    // And the stretched front spring pulls wheel 1 up.
    assert!((dx[19 + 3] - 27000.0 * 0.01 / 66.5).abs() < 1e-9);
}

#[test]
fn description_has_the_spec_topology() {
    let scn = common::scenario_with(|_| {});
    let m = &scn.model;
    assert_eq!(m.links.len(), 4 + 4 + 1 + 11 + 1);
    let total_occupant: f64 = m.inertia[8..].iter().sum();
    assert!((total_occupant - 91.749).abs() < 1e-9, "{total_occupant}");
    let k159 = &m.links[m.link_index("torso_thoracic_k159").unwrap()];
    assert_eq!((k159.k, k159.c), (877.0, 3581.6));
}
