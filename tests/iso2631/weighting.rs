//! Acceptance: the discrete weightings against their analog definition (issue 3).

use ridesweep::iso2631::{analog_response, EvaluatorConfig, EvaluatorDesign, Weighting};

/// 1/3-octave centres 10^(n/10) Hz from `lo` to `hi` inclusive.
fn centres(lo: f64, hi: f64) -> Vec<f64> {
    (-20..=20)
        .map(|n| 10f64.powf(n as f64 / 10.0))
        .filter(|f| *f >= lo * 0.999 && *f <= hi * 1.001)
        .collect()
}

fn worst_error(w: Weighting, fs: f64) -> (f64, f64) {
    let d = EvaluatorDesign::new(EvaluatorConfig {
        fs_hz: fs,
        weighting: w,
        start_s: 0.0,
    })
    .unwrap();
    let (lo, hi) = if w == Weighting::Wf {
        (0.1, 2.0)
    } else {
        (0.5, 80.0)
    };
    let mut worst = (0.0, 0.0);
    for f in centres(lo, hi) {
        let digital = if w == Weighting::Wf {
            d.wf_response(f)
        } else {
            d.weighting_response(f)
        };
        let e = digital.norm() / analog_response(w, f).norm() - 1.0;
        if e.abs() > worst.0 {
            worst = (e.abs(), f);
        }
    }
    worst
}

#[test]
fn every_weighting_within_2_percent_at_4k_and_1k() {
    for fs in [4000.0, 1000.0, 2000.0, 10000.0, 3000.0] {
        for w in Weighting::ALL {
            let (e, f) = worst_error(w, fs);
            println!(
                "fs {fs:6} Hz {w}: worst |H|/|H_analog| - 1 = {:.3e} at {f:.3} Hz",
                e
            );
            assert!(e < 0.02, "{w} at fs {fs}: {e} at {f} Hz");
        }
    }
}

#[test]
fn analog_check_values_at_100_rad_s() {
    // ISO 8041 check values (spec): |H| at 100 rad/s, Wf at 2.5 rad/s; given to 4 digits.
    let at =
        |w: Weighting, rad_s: f64| analog_response(w, rad_s / (2.0 * std::f64::consts::PI)).norm();
    for (w, rad_s, expected) in [
        (Weighting::Wk, 100.0, 0.7718),
        (Weighting::Wd, 100.0, 0.1261),
        (Weighting::Wc, 100.0, 0.5145),
        (Weighting::We, 100.0, 0.06287),
        (Weighting::Wj, 100.0, 1.019),
        (Weighting::Wb, 100.0, 0.8126),
        (Weighting::Wf, 2.5, 0.3888),
    ] {
        let h = at(w, rad_s);
        println!("{w}: |H({rad_s} rad/s)| = {h:.5} (check value {expected})");
        assert!((h / expected - 1.0).abs() < 6e-4, "{w}: {h} vs {expected}");
    }
}

#[test]
fn digital_weighting_agrees_with_a_sine_through_the_evaluator() {
    // The response used above must be what the evaluator really does: a sine through the
    // f64 evaluator, every weighting, at 4 kHz, a few frequencies.
    use ridesweep::iso2631::Evaluator;
    for w in Weighting::ALL {
        let freqs: &[f64] = if w == Weighting::Wf {
            &[0.5, 1.0]
        } else {
            &[1.0, 6.3, 25.0, 63.0]
        };
        // Wf's 0.08 Hz high-pass rings for tens of seconds: settle 60 s.
        let (start, len) = if w == Weighting::Wf {
            (60.0, 40.0)
        } else {
            (10.0, 20.0)
        };
        for &f in freqs {
            let fs = 4000.0;
            let d = EvaluatorDesign::new(EvaluatorConfig {
                fs_hz: fs,
                weighting: w,
                start_s: start,
            })
            .unwrap();
            let mut e = Evaluator::<f64>::new(&d);
            for n in 0..((start + len) * fs) as usize {
                e.push((2.0 * std::f64::consts::PI * f * n as f64 / fs).sin());
            }
            let m = e.finish();
            let (measured, expected) = if w == Weighting::Wf {
                (m.msdv / len.sqrt(), d.wf_response(f).norm() / 2f64.sqrt())
            } else {
                (m.a_w, d.weighting_response(f).norm() / 2f64.sqrt())
            };
            assert!(
                (measured / expected - 1.0).abs() < 1e-3,
                "{w} {f} Hz: {measured} vs {expected}"
            );
            let analog = analog_response(w, f).norm() / 2f64.sqrt();
            assert!(
                (measured / analog - 1.0).abs() < 0.02,
                "{w} {f} Hz vs analog"
            );
        }
    }
}
