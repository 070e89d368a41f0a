//! Acceptance: one-third-octave bands (issue 3): a sine at each centre reads its own band
//! within 1 % and the adjacent bands well below.

use ridesweep::iso2631::{
    band_centre_hz, Evaluator, EvaluatorConfig, EvaluatorDesign, Weighting, NUM_BANDS,
};
use std::f64::consts::PI;

fn design(fs: f64, start_s: f64) -> EvaluatorDesign {
    EvaluatorDesign::new(EvaluatorConfig {
        fs_hz: fs,
        weighting: Weighting::Wk,
        start_s,
    })
    .unwrap()
}

#[test]
fn sine_at_each_centre_reads_its_band() {
    let fs = 4000.0;
    let amp = 1.0;
    let rms = amp / 2f64.sqrt();
    let mut worst_own: f64 = 0.0;
    let mut worst_adjacent: f64 = 0.0;
    for i in 0..NUM_BANDS {
        let f = band_centre_hz(i);
        // Settle for 30 s (the 1 Hz band's least damped poles, Q ≈ 8.7, decay as e^{-0.36 t}),
        // then a whole number of periods, ≥ 10 s (a partial period would bias the rms by up
        // to 1/(4πfT)).
        let (start, len) = (30.0, (10.0 * f).ceil() / f);
        let d = design(fs, start);
        let mut e = Evaluator::<f64>::new(&d);
        for n in 0..((start + len) * fs) as usize {
            e.push(amp * (2.0 * PI * f * n as f64 / fs).sin());
        }
        let m = e.finish();
        let own = m.band_rms[i] / rms - 1.0;
        println!(
            "band {i:2} ({f:7.3} Hz): own {own:+.2e}, lower {:.4}, upper {:.4}",
            m.band_rms.get(i.wrapping_sub(1)).map_or(0.0, |v| v / rms),
            m.band_rms.get(i + 1).map_or(0.0, |v| v / rms)
        );
        worst_own = worst_own.max(own.abs());
        // Issue 3 asks for 1 %; the filters do 100× better, so guard that.
        assert!(own.abs() < 1e-3, "band {i} ({f:.3} Hz): {own:+.4}");
        for j in [i.wrapping_sub(1), i + 1] {
            if j < NUM_BANDS {
                let ratio = m.band_rms[j] / rms;
                worst_adjacent = worst_adjacent.max(ratio);
                assert!(ratio < 0.15, "band {j} reads {ratio} of a {f:.3} Hz sine");
            }
        }
        // Bands two away are far down.
        for j in [i.wrapping_sub(2), i + 2] {
            if j < NUM_BANDS {
                assert!(m.band_rms[j] / rms < 0.02, "band {j} two away");
            }
        }
    }
    println!(
        "own band error ≤ {:.2e}; adjacent bands ≤ {:.3} of the rms ({:.1} dB)",
        worst_own,
        worst_adjacent,
        20.0 * worst_adjacent.log10()
    );
}

#[test]
fn band_response_is_unity_at_centre_and_minus_3db_at_edges() {
    for fs in [4000.0, 1000.0] {
        let d = design(fs, 0.0);
        for i in 0..NUM_BANDS {
            let (lo, hi) = ridesweep::iso2631::band_edges_hz(i);
            let c = d.band_response(i, band_centre_hz(i)).norm();
            assert!((c - 1.0).abs() < 1e-3, "band {i} at centre: {c}");
            for e in [lo, hi] {
                let g = d.band_response(i, e).norm();
                assert!((g - 0.5f64.sqrt()).abs() < 2e-3, "band {i} edge {e}: {g}");
            }
        }
    }
}
