//! EU Directive 2002/44/EC figures and the SEAT value: hand-computable cases, the floor
//! channel's kinematics, and a stiff seat (SEAT → 100 %).

use crate::common;

use ridesweep::iso2631::exposure::{
    eu_exposure, eu_exposure_of, hours_to_a8, seat_value_pct, ExposureForm, EAV_A8, ELV_A8,
    MAX_HOURS,
};
use ridesweep::iso2631::{Evaluator, EvaluatorConfig, EvaluatorDesign, Weighting};
use ridesweep::model::description::{DOF_BOUNCE, DOF_PITCH, DOF_ROLL};
use ridesweep::sim::metrics::{ChannelAt, FLOOR_CHANNEL, SEAT_CHANNEL};
use ridesweep::sim::{metric_names, run_instance_cpu, CHANNELS};

/// a_w = 0.5 m/s² for 8 h: A(8) = EAV exactly, 8 h to the EAV and 8·(1.15/0.5)² = 42.32 h
/// to the ELV; 2 h a day halves A(8); an a_w of 1 m/s² reaches the EAV after 2 h.
#[test]
fn a8_and_hours_of_a_constant_a_w() {
    // VDV small enough that the A(8) form governs: a long measurement of a steady signal.
    let e = eu_exposure(0.5, 1.0, 3600.0, 8.0, 1.0);
    assert!((e.a8 - 0.5).abs() < 1e-12);
    assert!((e.hours_to_eav - 8.0).abs() < 1e-9);
    assert!((e.hours_to_elv - 8.0 * (ELV_A8 / 0.5_f64).powi(2)).abs() < 1e-9);
    assert!((e.hours_to_elv - 42.32).abs() < 1e-9);
    assert_eq!(e.eav_form, ExposureForm::A8);
    assert!((eu_exposure(0.5, 1.0, 3600.0, 2.0, 1.0).a8 - 0.25).abs() < 1e-12);
    assert!((hours_to_a8(1.0, 1.0, EAV_A8) - 2.0).abs() < 1e-12);
    // x/y axes: k = 1.4.
    assert!((eu_exposure(0.5, 1.0, 3600.0, 8.0, 1.4).a8 - 0.7).abs() < 1e-12);
    // No vibration: capped hours, not infinity.
    let z = eu_exposure(0.0, 0.0, 10.0, 8.0, 1.0);
    assert_eq!(z.hours_to_eav, MAX_HOURS);
}

/// The VDV form: VDV = 4 m/s^1.75 over 60 s reaches 9.1 after 60 s·(9.1/4)⁴ = 26.8 min and
/// governs when it comes first; VDV_exp scales by (T/T_meas)^¼.
#[test]
fn vdv_form_and_which_form_governs() {
    let e = eu_exposure(0.3, 4.0, 60.0, 8.0, 1.0);
    let t_vdv = 60.0 / 3600.0 * (9.1_f64 / 4.0).powi(4);
    assert!((e.hours_to_eav - t_vdv).abs() < 1e-9, "{}", e.hours_to_eav);
    assert_eq!(e.eav_form, ExposureForm::Vdv);
    assert!((e.vdv_exp - 4.0 * (8.0 * 3600.0 / 60.0_f64).powf(0.25)).abs() < 1e-9);
}

/// A sinusoid through the real evaluator: a_w and VDV of a steady signal, then A(8) and the
/// hours from the channel metrics — the same numbers as the formulas on its a_w.
#[test]
fn a8_of_an_evaluated_steady_signal() {
    let fs = 1000.0;
    let design = EvaluatorDesign::new(EvaluatorConfig {
        fs_hz: fs,
        weighting: Weighting::Wk,
        start_s: 2.0,
    })
    .unwrap();
    let mut ev = Evaluator::new(&design);
    for n in 0..(62.0 * fs) as usize {
        ev.push(1.0 * (std::f64::consts::TAU * 5.0 * n as f64 / fs).sin());
    }
    let m = ev.finish();
    let e = eu_exposure_of(&m, 8.0);
    println!(
        "5 Hz, 1 m/s² amplitude: a_w {:.4}, VDV {:.4} over {:.1} s; A(8) {:.4}, {:.3} h to EAV",
        m.a_w, m.vdv, m.duration_s, e.a8, e.hours_to_eav
    );
    // Wk at 5 Hz is about 1.0 (ISO 2631-1 Table 3: 1.03 at 5 Hz): a_w ≈ 0.73 m/s².
    assert!((m.a_w - 0.73).abs() < 0.03, "a_w {}", m.a_w);
    assert!((e.a8 - m.a_w).abs() < 1e-12);
    let by_a8 = 8.0 * (0.5 / m.a_w).powi(2);
    // The steady sinusoid's VDV form reaches 9.1 much later than A(8) reaches 0.5.
    assert_eq!(e.eav_form, ExposureForm::A8);
    assert!((e.hours_to_eav - by_a8).abs() < 1e-9);
}

#[test]
fn seat_value_of_equal_signals_is_100_percent() {
    assert_eq!(seat_value_pct(0.37, 0.37), 100.0);
    assert_eq!(seat_value_pct(0.2, 0.4), 50.0);
    assert_eq!(seat_value_pct(0.2, 0.0), 0.0);
}

/// The floor channel is the body point at the seat mount: ÿ5 + s_y θ̈ − s_a α̈.
#[test]
fn floor_channel_is_the_seat_mount() {
    let scn = common::scenario_with(|_| {});
    let ch = CHANNELS[FLOOR_CHANNEL];
    assert_eq!(ch.name, "floor");
    assert_eq!(ch.at, ChannelAt::SeatMount);
    assert_eq!(CHANNELS[SEAT_CHANNEL].name, "seat");
    let terms = ch.terms(&scn.model);
    assert_eq!(
        terms,
        vec![(DOF_BOUNCE, 1.0), (DOF_PITCH, 0.785), (DOF_ROLL, -0.295)]
    );
    let mut acc = [0.0; 19];
    acc[DOF_BOUNCE] = 1.0;
    acc[DOF_PITCH] = 2.0;
    acc[DOF_ROLL] = 4.0;
    assert!((ch.accel(&scn.model, &acc) - (1.0 + 1.57 - 1.18)).abs() < 1e-12);
}

/// A (nearly) rigid seat — stiff and well damped, its resonance far above the road's
/// energy — transmits the floor as it is: SEAT ≈ 100 % in both forms. The paper's soft
/// seat (0.3 Hz) isolates: SEAT well below 100 %.
#[test]
fn rigid_seat_has_seat_value_100_percent() {
    let names = metric_names();
    let col = |n: &str| names.iter().position(|x| x == n).unwrap();
    let stiff = common::scenario_with(|c| {
        c.model.k_seat = 5.0e6; // N/m: 32 Hz on the seat and its load
        c.model.b_seat = 2.0e4; // N·s/m: ζ ≈ 0.4
        c.simulation.duration_s = 4.0;
    });
    let p = stiff.base_instance(5).unwrap();
    let m = run_instance_cpu(&stiff, &p, 0).metrics.unwrap();
    let (pct, vdv_pct) = (m[col("seat.seat_pct")], m[col("seat.seat_vdv_pct")]);
    println!(
        "stiff seat: floor a_w {:.4}, seat a_w {:.4}: SEAT {pct:.2} % (VDV form {vdv_pct:.2} %)",
        m[col("floor.a_w")],
        m[col("seat.a_w")]
    );
    assert!((pct - 100.0).abs() < 2.0, "SEAT {pct} %");
    assert!((vdv_pct - 100.0).abs() < 2.0, "SEAT (VDV) {vdv_pct} %");
    let soft = common::scenario_with(|c| c.simulation.duration_s = 4.0);
    let m = run_instance_cpu(&soft, &soft.base_instance(5).unwrap(), 0)
        .metrics
        .unwrap();
    println!("paper seat: SEAT {:.2} %", m[col("seat.seat_pct")]);
    assert!(m[col("seat.seat_pct")] < 90.0);
    // The floor differs from the body's centre of mass (pitch and roll lever arms).
    assert!((m[col("floor.a_w")] - m[col("body_bounce.a_w")]).abs() > 1e-4);
}

/// The exposure columns of an instance follow from its seat a_w and VDV and the configured
/// daily exposure time.
#[test]
fn instance_exposure_columns_follow_the_config() {
    let names = metric_names();
    let col = |n: &str| names.iter().position(|x| x == n).unwrap();
    let scn = common::scenario_with(|c| {
        c.simulation.duration_s = 2.0;
        c.assessment.daily_exposure_h = 2.0;
    });
    let m = run_instance_cpu(&scn, &scn.base_instance(1).unwrap(), 0)
        .metrics
        .unwrap();
    let a_w = m[col("seat.a_w")];
    assert!((m[col("seat.a8")] - a_w * 0.5).abs() < 1e-12);
    let by_a8 = 8.0 * (0.5 / a_w).powi(2);
    let h = m[col("seat.hours_to_eav")];
    assert!(h <= by_a8.min(MAX_HOURS) + 1e-9);
    assert!(m[col("seat.eav_form")] == 0.0 || m[col("seat.eav_form")] == 1.0);
    if m[col("seat.eav_form")] == 0.0 {
        assert!((h - by_a8.min(MAX_HOURS)).abs() < 1e-9);
    }
}

/// The floor channel's linear form ÿ5 + p θ̈ + r α̈ against the exact second derivative of
/// z = y5 + p sin θ + r sin α on a paper instance (passive and the paper's controller): the
/// rms of the difference is below 1e-4 of the floor's rms, as the channel's doc claims.
#[test]
fn floor_linear_form_matches_exact_kinematics() {
    use ridesweep::model::N_DOF;
    use ridesweep::sim::{integrate_instance, road_grid};
    let scn = common::scenario_with(|c| c.simulation.duration_s = 3.0);
    let (p_arm, r_arm) = scn.model.seat_arm;
    for active in [false, true] {
        let mut p = scn.base_instance(9).unwrap();
        p.control.active = active;
        let grid = road_grid(&scn, &p);
        let ch = CHANNELS[FLOOR_CHANNEL];
        let (mut sq, mut diff_sq) = (0.0, 0.0);
        integrate_instance(&scn, &p, &grid, 0, |s| {
            let acc = &s.dx[N_DOF..2 * N_DOF];
            let lin = ch.accel(&scn.model, acc);
            let (th, al) = (s.x[DOF_PITCH], s.x[DOF_ROLL]);
            let (thd, ald) = (s.x[N_DOF + DOF_PITCH], s.x[N_DOF + DOF_ROLL]);
            let exact = acc[DOF_BOUNCE]
                + p_arm * (th.cos() * acc[DOF_PITCH] - th.sin() * thd * thd)
                + r_arm * (al.cos() * acc[DOF_ROLL] - al.sin() * ald * ald);
            sq += exact * exact;
            diff_sq += (lin - exact).powi(2);
        })
        .unwrap();
        let rel = (diff_sq / sq).sqrt();
        println!("controller active {active}: rms(linear − exact)/rms(floor) = {rel:.2e}");
        assert!(rel < 1e-4, "{rel}");
    }
}
