//! RK4 against test models with known solutions, and on the full nonlinear model.

use crate::common;

use common::test_models::{Decay, Oscillator};
use ridesweep::integrate::{max_stable_step, OdeModel, Rk4};
use ridesweep::model::{ControlParams, N_STATE};
use ridesweep::road::RoadGrid;
use ridesweep::sim::VehicleOde;

#[test]
fn rk4_matches_exponential_decay_with_fourth_order_error() {
    let m = Decay { lambda: -3.0 };
    let err = |h: f64| {
        let mut x = [1.0];
        let n = (1.0 / h).round() as u64;
        Rk4::new(1).integrate(&m, 0.0, h, n, &mut x);
        (x[0] - m.exact(1.0, 1.0)).abs()
    };
    let ratio = err(0.02) / err(0.01);
    println!("decay error ratio for h/2: {ratio:.2}");
    assert!((ratio - 16.0).abs() < 1.0, "ratio {ratio}");
}

#[test]
fn rk4_matches_damped_oscillator() {
    let m = Oscillator {
        omega: 2.0 * std::f64::consts::PI,
        zeta: 0.05,
    };
    let mut x = [1.0, 0.0];
    let h = 1e-3;
    Rk4::new(2).integrate(&m, 0.0, h, 2000, &mut x);
    let e = (x[0] - m.exact(2.0)).abs();
    println!("oscillator error after 2 s: {e:.3e}");
    assert!(e < 1e-9, "error {e}");
    assert!(m.dim() == 2);
}

#[test]
fn rk4_step_limit_is_where_decay_stops_decaying() {
    // Just below the limit the numerical solution of x' = -x decays, just above it grows.
    let h_lim = max_stable_step(num_complex::Complex64::new(-1.0, 0.0));
    for (h, decays) in [(0.99 * h_lim, true), (1.01 * h_lim, false)] {
        let mut x = [1.0];
        Rk4::new(1).integrate(&Decay { lambda: -1.0 }, 0.0, h, 2000, &mut x);
        assert_eq!(x[0].abs() < 1.0, decays, "h = {h}, x = {}", x[0]);
    }
}

/// The full nonlinear model (sliding-mode, flat road) from a tilted, moving initial state.
fn nonlinear_free_response(h: f64, t_end: f64) -> [f64; N_STATE] {
    let scn = common::scenario_with(|_| {});
    let grid = RoadGrid {
        dx: 0.01,
        tracks: [vec![0.0; 8], vec![0.0; 8]],
    };
    let mut ctrl = scn.base_control();
    ctrl.active = true;
    ctrl.tau = 0.1;
    let ode = VehicleOde {
        desc: &scn.model,
        ctrl,
        grid: &grid,
        scale: ridesweep::road::grid::RoadScale::NONE,
        speed: 0.0,
    };
    let mut x = [0.0; N_STATE];
    x[0] = 0.02; // bounce, m
    x[1] = 0.08; // pitch, rad: large enough that sin θ ≠ θ matters
    x[2] = -0.06; // roll, rad
    x[19 + 8] = 0.1; // pelvis velocity, m/s
    let n = (t_end / h).round() as u64;
    Rk4::new(N_STATE).integrate(&ode, 0.0, h, n, &mut x);
    x
}

#[test]
fn rk4_is_fourth_order_on_the_full_nonlinear_model() {
    let h = 2e-4;
    let (a, b, c) = (
        nonlinear_free_response(h, 0.2),
        nonlinear_free_response(h / 2.0, 0.2),
        nonlinear_free_response(h / 4.0, 0.2),
    );
    let diff = |u: &[f64], v: &[f64]| {
        u.iter()
            .zip(v)
            .map(|(p, q)| (p - q).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let ratio = diff(&a, &b) / diff(&b, &c);
    println!("nonlinear model: |x_h − x_h/2| / |x_h/2 − x_h/4| = {ratio:.2} (16 for order 4)");
    assert!((ratio - 16.0).abs() < 2.0, "ratio {ratio}");
}

#[test]
fn passive_free_response_decays() {
    let scn = common::scenario_with(|_| {});
    let grid = RoadGrid {
        dx: 0.01,
        tracks: [vec![0.0; 8], vec![0.0; 8]],
    };
    let ode = VehicleOde {
        desc: &scn.model,
        ctrl: ControlParams::passive(),
        grid: &grid,
        scale: ridesweep::road::grid::RoadScale::NONE,
        speed: 0.0,
    };
    let mut x = [0.0; N_STATE];
    x[0] = 0.05;
    x[1] = 0.02;
    x[3] = 0.01;
    let energy = |x: &[f64; N_STATE]| -> f64 {
        (0..19)
            .map(|i| scn.model.inertia[i] * x[19 + i].powi(2))
            .sum::<f64>()
            + x[..19].iter().map(|v| v * v).sum::<f64>() * 1e4
    };
    let e0 = energy(&x);
    let mut rk = Rk4::new(N_STATE);
    let mut last = f64::INFINITY;
    for window in 0..4 {
        rk.integrate(&ode, window as f64 * 5.0, 2.5e-4, 20_000, &mut x);
        let e = energy(&x);
        println!(
            "after {} s: energy proxy {:.3e} (start {e0:.3e})",
            (window + 1) * 5,
            e
        );
        assert!(e < last, "energy proxy grew");
        last = e;
    }
    // The slowest mode (seat–pelvis, overdamped, 0.05 Hz) decays slowly: after 20 s the
    // initial disturbance has lost at least 99 % of its measure.
    assert!(last < 0.01 * e0, "{last} vs {e0}");
    assert!(ode.dim() == N_STATE);
}
