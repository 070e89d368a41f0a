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
