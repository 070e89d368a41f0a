//! The frequency response against analytic answers: a base-excited single mass, the full
//! model's static limit (everything follows the road), the input-independence of the
//! seat→segment transmissibility, the band integration and the undulation's line.

use nalgebra::DMatrix;
use num_complex::Complex64;
use ridesweep::analysis::bands::{band_edges, third_octave_rms};
use ridesweep::analysis::freq_response::{
    accel_transfer, heave_displacement_gain, FreqModel, N_OUT, OUT_SEAT_ATTACHMENT,
};
use ridesweep::config::{load_config, TrackRelation};
use ridesweep::model::description::{DOF_PELVIS, DOF_SEAT};
use ridesweep::model::{LinearModel, N_DOF};
use ridesweep::sim::Scenario;

fn paper() -> Scenario {
    let cfg = load_config(std::path::Path::new("configs/paper.toml")).expect("paper config");
    Scenario::new(cfg).expect("scenario")
}

/// m ẍ = −k (x − z) − c (ẋ − ż): transmissibility (k + icω) / (k − mω² + icω).
#[test]
fn single_mass_on_a_moving_base() {
    let (m, k, c) = (10.0, 4000.0, 40.0); // ω_n = 20 rad/s, ζ = 0.1
    let lin = LinearModel {
        a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k / m, -c / m]),
        b_z: DMatrix::from_row_slice(2, 1, &[0.0, k / m]),
        b_zd: DMatrix::from_row_slice(2, 1, &[0.0, c / m]),
        with_controller: false,
    };
    for &w in &[0.01, 1.0, 10.0, 20.0, 35.0, 300.0] {
        let g = accel_transfer(&lin, 1, w).unwrap()[(0, 0)];
        let t = Complex64::new(k, c * w) / Complex64::new(k - m * w * w, c * w);
        let expect = t * (-w * w);
        assert!(
            (g - expect).norm() < 1e-9 * expect.norm().max(1e-12),
            "ω {w}: {g} vs {expect}"
        );
    }
    // ω → 0: the mass follows the base (displacement transmissibility 1).
    let g = accel_transfer(&lin, 1, 1e-3).unwrap()[(0, 0)] / (-1e-6);
    assert!((g - 1.0).norm() < 1e-6);
    // At ω_n: |T| = sqrt(1 + (2ζ)²) / (2ζ) = 5.099.
    let t = accel_transfer(&lin, 1, 20.0).unwrap()[(0, 0)].norm() / 400.0;
    assert!((t - (1.04f64).sqrt() / 0.2).abs() < 1e-9, "{t}");
    // Far above: |T| → c/(mω) (the damper's asymptote), below 1: isolation.
    let t = accel_transfer(&lin, 1, 2000.0).unwrap()[(0, 0)].norm() / 4e6;
    assert!(t < 0.01);
}

#[test]
fn the_whole_car_follows_a_slow_heave() {
    let s = paper();
    let fm = FreqModel::new(&s, &s.base_control(), 20.0, 1e-6);
    let g = heave_displacement_gain(&fm.lin, 1e-3).unwrap();
    for i in 0..N_DOF {
        let expect = if i == 1 || i == 2 { 0.0 } else { 1.0 };
        assert!((g[i] - expect).norm() < 1e-3, "dof {i}: {}", g[i]);
    }
}

#[test]
fn seat_to_segment_transmissibility_is_input_independent() {
    // The occupant is driven only through the seat, so a_head / a_seat must not depend on
    // which corner excites the car; at low frequency it tends to 1.
    let s = paper();
    let fm = FreqModel::new(&s, &s.base_control(), 20.0, 1e-6);
    let head = DOF_PELVIS + 4;
    for &w in &[2.0, 8.0, 30.0, 120.0] {
        let h = fm.corner_gains(w);
        let ratios: Vec<Complex64> = (0..4).map(|c| h[(head, c)] / h[(DOF_SEAT, c)]).collect();
        for r in &ratios[1..] {
            assert!(
                (r - ratios[0]).norm() < 1e-6 * ratios[0].norm(),
                "{ratios:?}"
            );
        }
        let seat: Vec<Complex64> = (0..4)
            .map(|c| h[(DOF_SEAT, c)] / h[(OUT_SEAT_ATTACHMENT, c)])
            .collect();
        for r in &seat[1..] {
            assert!((r - seat[0]).norm() < 1e-6 * seat[0].norm());
        }
    }
    let g = fm.track_gains(0.01);
    let t = FreqModel::transmissibility(&g, DOF_SEAT, head);
    assert!((t - 1.0).abs() < 1e-3, "{t}");
}

#[test]
fn axle_delay_and_track_relation() {
    let s = paper();
    let fm = FreqModel::new(&s, &s.base_control(), 20.0, 1e-6);
    // At ω = 2πV/(a+b) the rear wheels see exactly the front wheels' input.
    let w = std::f64::consts::TAU * 20.0 / s.model.wheelbase;
    let h = fm.corner_gains(w);
    let g = fm.track_gains(w);
    for i in 0..N_OUT {
        assert!((g.left[i] - (h[(i, 0)] + h[(i, 2)])).norm() < 1e-9 * g.left[i].norm());
        assert!((g.right[i] - (h[(i, 1)] + h[(i, 3)])).norm() < 1e-9 * g.right[i].norm());
    }
    // Identical tracks add in amplitude: on a laterally symmetric car (c = d, seat on the
    // centre line) they cannot roll it at all, while independent tracks do.
    let mut cfg = s.config.clone();
    cfg.model.c = 0.87;
    cfg.model.d = 0.87;
    cfg.model.s_a = 0.0;
    let sym = Scenario::new(cfg).unwrap();
    let fm = FreqModel::new(&sym, &sym.base_control(), 20.0, 1e-6);
    for &w in &[3.0, 10.0, 60.0] {
        let g = fm.track_gains(w);
        let ind = g.random_gain(2, TrackRelation::Independent);
        let idl = g.random_gain(2, TrackRelation::Identical);
        assert!(
            ind > 0.0 && idl < 1e-12 * ind,
            "roll at {w}: identical {idl} vs independent {ind}"
        );
        // and for a common input the left and right transfers of bounce are equal.
        assert!((g.left[0] - g.right[0]).norm() < 1e-9 * g.left[0].norm());
    }
}

#[test]
fn bands_partition_the_spectrum_and_carry_the_line() {
    let s = paper(); // q = 0.1: a line at 2πV/l1 (9.05 Hz at 20 m/s)
    let fm = FreqModel::new(&s, &s.base_control(), 20.0, s.base_c().unwrap());
    let bands = third_octave_rms(&fm);
    // Contiguous edges.
    for n in 0..19 {
        assert!((band_edges(n).2 - band_edges(n + 1).1).abs() < 1e-12);
    }
    let tau = std::f64::consts::TAU;
    let (lo, hi) = (band_edges(0).1, band_edges(19).2);
    let random = fm.random_variance(tau * lo, tau * hi, 4000);
    let line = fm.line_variance();
    let f_line = fm.road.line_omega_t() / tau;
    assert!((8.0..10.0).contains(&f_line));
    for i in 0..N_OUT {
        let sum: f64 = bands.iter().map(|b| b[i] * b[i]).sum();
        let expect = random[i] + line[i];
        assert!(
            (sum / expect - 1.0).abs() < 1e-3,
            "output {i}: {sum} vs {expect}"
        );
    }
    // The line sits in the 8 Hz or 10 Hz band and dominates the wheel there.
    let n = (0..20)
        .find(|&n| (band_edges(n).1..band_edges(n).2).contains(&f_line))
        .unwrap();
    let wheel = 3;
    assert!(bands[n][wheel].powi(2) > line[wheel]);
    // Its amplitude is q·A_d: A²/2 |G_L + G_R|².
    let g = fm.track_gains(fm.road.line_omega_t());
    let a = s.road.q * s.road.harmonic_amplitude(s.base_c().unwrap());
    assert!((line[wheel] - 0.5 * a * a * g.common_gain(wheel)).abs() < 1e-12 * line[wheel]);
}

#[test]
fn freq_files_are_written_with_units() {
    use ridesweep::analysis::freq_report::{compute, write_all, FreqSetup};
    let s = paper();
    let fm = FreqModel::new(&s, &s.base_control(), 20.0, s.base_c().unwrap());
    let setup = FreqSetup {
        f_min_hz: 0.1,
        f_max_hz: 100.0,
        points: 60,
    };
    let res = compute(&fm, &setup);
    let dir = tempfile::tempdir().unwrap();
    let files = write_all(&res, &fm, dir.path()).unwrap();
    for name in [
        "transmissibility.csv",
        "response_psd.csv",
        "rms.csv",
        "transmissibility.svg",
        "response_psd.svg",
        "third_octave_rms.svg",
    ] {
        assert!(files.iter().any(|f| f.ends_with(name)), "{name} missing");
    }
    let psd = std::fs::read_to_string(dir.path().join("response_psd.csv")).unwrap();
    assert!(psd.lines().next().unwrap().contains("head[(m/s^2)^2/Hz]"));
    assert_eq!(psd.lines().count(), 61);
    let tr = std::fs::read_to_string(dir.path().join("transmissibility.csv")).unwrap();
    let header = tr.lines().next().unwrap();
    for col in [
        "seat_to_head",
        "seat_to_pelvis",
        "seat_to_lower_arm",
        "seat_attachment_to_seat",
        "body_bounce_to_seat",
    ] {
        assert!(header.contains(col), "{col}");
    }
    assert!(!tr.contains("NaN"));
    let rms = std::fs::read_to_string(dir.path().join("rms.csv")).unwrap();
    assert!(rms.lines().next().unwrap().ends_with("band_63,band_80"));
    let svg = std::fs::read_to_string(dir.path().join("transmissibility.svg")).unwrap();
    assert!(svg.contains("Acceleration transmissibility") && svg.contains("frequency (Hz)"));
    // The random part's rms matches the road-PSD integral of the discrete harmonics.
    for r in &res.rms {
        assert!(
            (r.rms_continuous / r.rms_discrete - 1.0).abs() < 0.01,
            "{}",
            r.output
        );
    }
}
