//! Acceptance: one-third-octave bands (issue 3): a sine at each centre reads its own band
//! within 1 % and the adjacent bands well below.

use ridesweep::iso2631::octaves::band_level;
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
        // then ≥ 10 s. The band's sum runs over its level's samples (one every P input
        // samples, P = D_b·2^level, 2 ms at the top octave, 128 ms at the lowest): the mean of
        // sin² over N samples Δ = P/fs apart is ½ only if N·Δ is a whole number of half
        // periods, so N is picked where N·Δ·2f is closest to an integer (a partial period
        // would bias the rms by up to 1/(4πfNΔ)).
        let start = 30.0;
        let d = design(fs, start);
        let p = (d.band_decimation() as u64) << band_level(i);
        let dt = p as f64 / fs;
        let n_min = (10.0 / dt).ceil() as u64;
        let off = |n: u64| {
            let h = n as f64 * dt * 2.0 * f;
            (h - h.round()).abs()
        };
        let n_level = (n_min..4 * n_min)
            .min_by(|a, b| off(*a).total_cmp(&off(*b)))
            .unwrap_or(n_min);
        let mut e = Evaluator::<f64>::new(&d);
        let total = (start * fs) as u64 + n_level * p;
        for n in 0..total {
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

/// The multirate bank's anti-aliasing: a sine at an image frequency of band i's centre — one
/// that sample dropping on the way down to band i's level folds exactly onto the centre
/// (r_k ± f for level rate r_k, and r_{k−1} − f one level up) — must not read in band i.
/// Only the decimators stand in its way (≥ 80 dB by design: asserted −60 dB). The image of
/// the first decimation, r_0 − f, is the input anti-alias filter's (≥ 49 dB from 411 Hz, the
/// evaluator's docs): asserted at −49 dB.
#[test]
fn images_of_a_centre_do_not_alias_into_its_band() {
    let fs = 4000.0;
    let rms = 0.5f64.sqrt();
    let mut worst: f64 = 0.0;
    for i in 0..NUM_BANDS {
        let k = band_level(i);
        if k == 0 {
            continue;
        }
        let d = design(fs, 20.0);
        let f = band_centre_hz(i);
        let r = d.level_rate_hz(k);
        let r0 = d.band_rate_hz();
        // 2r − f is a decimator's image from level 2 down; at level 1 it is r_0 − f.
        let mut images = vec![(r - f, 1e-3), (r + f, 1e-3), (r0 - f, 3.55e-3)];
        if k >= 2 {
            images.push((2.0 * r - f, 1e-3));
        }
        for (image, limit) in images {
            let mut e = Evaluator::<f64>::new(&d);
            for n in 0..(40.0 * fs) as usize {
                e.push((2.0 * PI * image * n as f64 / fs).sin());
            }
            let read = e.finish().band_rms[i] / rms;
            println!("band {i:2} ({f:6.3} Hz, level {k}): image {image:8.3} Hz reads {read:.2e}");
            if limit < 2e-3 {
                worst = worst.max(read);
            }
            assert!(read < limit, "band {i}: image {image} Hz reads {read}");
        }
    }
    println!(
        "worst decimator image reading {worst:.2e} of the sine's rms ({:.0} dB)",
        20.0 * worst.log10()
    );
}
