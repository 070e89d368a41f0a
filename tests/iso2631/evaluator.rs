//! Acceptance: the streaming evaluator's metrics against hand-computed values (issue 3), the
//! f32 instantiation against f64, and the metrics start time.

use ridesweep::iso2631::{
    ChannelAccumulators, ChannelMetrics, Evaluator, EvaluatorConfig, EvaluatorDesign, Weighting,
};
use std::f64::consts::PI;

fn design(fs: f64, w: Weighting, start_s: f64) -> EvaluatorDesign {
    EvaluatorDesign::new(EvaluatorConfig {
        fs_hz: fs,
        weighting: w,
        start_s,
    })
    .unwrap()
}

fn run(d: &EvaluatorDesign, n: usize, x: impl Fn(f64) -> f64) -> ChannelMetrics {
    let mut e = Evaluator::<f64>::new(d);
    let fs = d.config().fs_hz;
    for i in 0..n {
        e.push(x(i as f64 / fs));
    }
    e.finish()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Steady-state maximum of the exponential running mean square (τ) of a sine of rms `r` at
/// `f`: the mean square r²(1 − cos 2ωt) is smoothed by 1/(1 + jωτ), so its ripple at 2ω
/// shrinks by 1/√(1 + (2ωτ)²).
fn sine_mtvv(r: f64, f: f64, tau: f64) -> f64 {
    let x = 4.0 * PI * f * tau;
    (r * r * (1.0 + 1.0 / (1.0 + x * x).sqrt())).sqrt()
}

#[test]
fn sine_metrics_match_hand_computation() {
    let fs = 4000.0;
    let (amp, start, len) = (1.5, 5.0, 20.0);
    for (w, f) in [
        (Weighting::Wk, 8.0),
        (Weighting::Wk, 2.0),
        (Weighting::Wd, 1.0),
        (Weighting::Wk, 40.0),
    ] {
        let d = design(fs, w, start);
        let m = run(&d, ((start + len) * fs) as usize, |t| {
            amp * (2.0 * PI * f * t).sin()
        });
        let gain = d.weighting_response(f).norm();
        let aw = gain * amp / 2f64.sqrt();
        let vdv = gain * amp * (3.0 / 8.0 * len).powf(0.25);
        let mtvv = sine_mtvv(aw, f, 1.0);
        println!(
            "{w} {f} Hz: a_w {:.6} (hand {aw:.6}), VDV {:.6} ({vdv:.6}), MTVV {:.6} ({mtvv:.6}), crest {:.5}",
            m.a_w, m.vdv, m.mtvv, m.crest_factor
        );
        assert!(
            (m.duration_s - len).abs() < 1e-9,
            "duration {}",
            m.duration_s
        );
        assert!(rel(m.rms, amp / 2f64.sqrt()) < 1e-4, "rms {}", m.rms);
        assert!(rel(m.a_w, aw) < 1e-3, "a_w {} vs {aw}", m.a_w);
        assert!(rel(m.vdv, vdv) < 1e-3, "vdv {} vs {vdv}", m.vdv);
        assert!(rel(m.mtvv, mtvv) < 2e-3, "mtvv {} vs {mtvv}", m.mtvv);
        assert!(
            rel(m.crest_factor, 2f64.sqrt()) < 2e-3,
            "crest {}",
            m.crest_factor
        );
        assert!(rel(m.peak, gain * amp) < 2e-3, "peak {}", m.peak);
        // And the digital gain is the analog definition's, within 1 %.
        let analog = ridesweep::iso2631::analog_response(w, f).norm();
        assert!(rel(gain, analog) < 0.01);
    }
}

#[test]
fn msdv_of_a_slow_sine() {
    // 0.2 Hz, 1 m/s² amplitude, 100 s (20 periods) after 60 s of settling (Wf's 0.08 Hz
    // high-pass rings for tens of seconds).
    let fs = 1000.0;
    let (f, start, len) = (0.2, 60.0, 100.0);
    let d = design(fs, Weighting::Wk, start);
    let m = run(&d, ((start + len) * fs) as usize, |t| {
        (2.0 * PI * f * t).sin()
    });
    let gain = d.wf_response(f).norm();
    let msdv = gain / 2f64.sqrt() * len.sqrt();
    println!(
        "MSDV {:.6} hand {msdv:.6} (|Wf(0.2 Hz)| = {gain:.5})",
        m.msdv
    );
    assert!(rel(m.msdv, msdv) < 2e-3, "msdv {} vs {msdv}", m.msdv);
    // Hand value from the analog definition too: |Wf(0.2 Hz)| ≈ 0.9…, within 1 %.
    let analog = ridesweep::iso2631::analog_response(Weighting::Wf, f).norm();
    assert!(rel(gain, analog) < 0.01);
}

/// Running mean square (τ = 1 s, from 0) during a sine burst of rms r at f, t from burst
/// start: the exact solution of τ ms' = a² − ms for a² = r²(1 − cos 2ωt).
fn burst_ms(r: f64, f: f64, t: f64) -> f64 {
    let x = 4.0 * PI * f; // 2ω, τ = 1
    let decay = (-t).exp();
    let osc = ((x * t).cos() + x * (x * t).sin() - decay) / (1.0 + x * x);
    r * r * (1.0 - decay - osc)
}

#[test]
fn burst_metrics_match_hand_computation() {
    // 10 s of silence, a 2 s burst of an 8 Hz sine (16 periods), 8 s of silence.
    let fs = 4000.0;
    let (f, amp, t0, tb, total) = (8.0, 2.0, 10.0, 2.0, 20.0);
    let d = design(fs, Weighting::Wk, 0.0);
    let m = run(&d, (total * fs) as usize, |t| {
        if t >= t0 && t < t0 + tb {
            amp * (2.0 * PI * f * (t - t0)).sin()
        } else {
            0.0
        }
    });
    let gain = d.weighting_response(f).norm();
    let r = gain * amp / 2f64.sqrt();
    let aw = r * (tb / total).sqrt();
    let vdv = gain * amp * (3.0 / 8.0 * tb).powf(0.25);
    let crest = 2f64.sqrt() * (total / tb).sqrt();
    let mtvv = (0..=2000)
        .map(|k| burst_ms(r, f, tb * k as f64 / 2000.0))
        .fold(0.0, f64::max)
        .sqrt();
    println!(
        "burst: a_w {:.5} ({aw:.5}) VDV {:.5} ({vdv:.5}) MTVV {:.5} ({mtvv:.5}) crest {:.4} ({crest:.4})",
        m.a_w, m.vdv, m.mtvv, m.crest_factor
    );
    // The weighting's switch-on/off transients add a little energy at the burst edges.
    assert!(rel(m.a_w, aw) < 5e-3, "a_w {} vs {aw}", m.a_w);
    assert!(rel(m.vdv, vdv) < 5e-3, "vdv {} vs {vdv}", m.vdv);
    assert!(rel(m.mtvv, mtvv) < 5e-3, "mtvv {} vs {mtvv}", m.mtvv);
    // The abrupt switch-on makes the weighted signal overshoot, so the peak (and crest
    // factor) exceeds the steady amplitude: checked on the smooth burst below.
    assert!(m.crest_factor > crest, "crest {}", m.crest_factor);
    assert!(m.mtvv / m.a_w > 1.5, "a burst must trip the MTVV/a_w check");
}

#[test]
fn smooth_burst_metrics_match_reference_signal() {
    // A 5 Hz sine (middle of Wk's flat range) under a raised-cosine envelope: 1 s up, 3 s
    // plateau, 1 s down, from 8 s, in a 20 s record. The envelope is slow against 5 Hz, so
    // the weighted signal is |H(5 Hz)|·env(t)·A·sin(…) (up to a delay); the reference metrics
    // are computed from that ideal signal, without any filter.
    let fs = 4000.0;
    let (f, amp, t0, total) = (5.0, 2.0, 8.0, 20.0);
    let env = |t: f64| {
        let u = t - t0;
        if !(0.0..5.0).contains(&u) {
            0.0
        } else if u < 1.0 {
            0.5 - 0.5 * (PI * u).cos()
        } else if u < 4.0 {
            1.0
        } else {
            0.5 + 0.5 * (PI * (u - 4.0)).cos()
        }
    };
    let x = |t: f64| env(t) * amp * (2.0 * PI * f * (t - t0)).sin();
    let d = design(fs, Weighting::Wk, 0.0);
    let m = run(&d, (total * fs) as usize, x);
    let gain = d.weighting_response(f).norm();
    let n = (total * fs) as usize;
    let dt = 1.0 / fs;
    let (mut s2, mut s4, mut ms, mut max_ms, mut peak) = (0.0, 0.0, 0.0f64, 0.0f64, 0.0f64);
    let c = 1.0 - (-dt).exp();
    for i in 0..n {
        let w = gain * x(i as f64 * dt);
        s2 += w * w;
        s4 += w.powi(4);
        ms += c * (w * w - ms);
        max_ms = max_ms.max(ms);
        peak = peak.max(w.abs());
    }
    let aw = (s2 / n as f64).sqrt();
    let vdv = (s4 * dt).powf(0.25);
    let crest = peak / aw;
    let mtvv = max_ms.sqrt();
    println!(
        "smooth burst: a_w {:.5} ({aw:.5}) VDV {:.5} ({vdv:.5}) MTVV {:.5} ({mtvv:.5}) crest {:.4} ({crest:.4})",
        m.a_w, m.vdv, m.mtvv, m.crest_factor
    );
    assert!(rel(m.a_w, aw) < 2e-3, "a_w {} vs {aw}", m.a_w);
    assert!(rel(m.vdv, vdv) < 2e-3, "vdv {} vs {vdv}", m.vdv);
    assert!(rel(m.mtvv, mtvv) < 2e-3, "mtvv {} vs {mtvv}", m.mtvv);
    assert!(
        rel(m.crest_factor, crest) < 3e-3,
        "crest {} vs {crest}",
        m.crest_factor
    );
    // Closed form of the same: ∫env² = 3 + 2·3/8 s, ∫env⁴ = 3 + 2·35/128 s (plateau + ramps).
    let aw_closed = gain * amp / 2f64.sqrt() * ((3.0 + 0.75) / total).sqrt();
    assert!(
        rel(aw, aw_closed) < 1e-3,
        "reference {aw} vs closed form {aw_closed}"
    );
}

/// Deterministic broadband test signal: white noise through two resonances (body ≈ 1.3 Hz,
/// wheel hop ≈ 11 Hz), a white floor and a small offset, as a seat acceleration looks.
fn broadband(n: usize, fs: f64) -> Vec<f64> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let resonator = |f0: f64, q: f64| {
        let w = 2.0 * PI * f0 / fs;
        let r = 1.0 - w / (2.0 * q);
        (2.0 * r * w.cos(), -r * r, 0.0f64, 0.0f64)
    };
    let (mut r1, mut r2) = (resonator(1.3, 3.0), resonator(11.0, 4.0));
    let raw: Vec<f64> = (0..n)
        .map(|_| {
            let e = uniform();
            let y1 = r1.0 * r1.2 + r1.1 * r1.3 + e * 0.02;
            r1.3 = r1.2;
            r1.2 = y1;
            let y2 = r2.0 * r2.2 + r2.1 * r2.3 + e * 0.05;
            r2.3 = r2.2;
            r2.2 = y2;
            y1 + y2 + 0.3 * uniform()
        })
        .collect();
    // Scale to 1 m/s² rms (a rough road's seat level) plus a 0.02 m/s² offset.
    let rms = (raw.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    raw.iter().map(|v| v / rms + 0.02).collect()
}

#[test]
fn f32_matches_f64_on_broadband_signal() {
    for (fs, secs) in [(4000.0, 30.0), (10000.0, 12.0), (2000.0, 30.0)] {
        let n = (fs * secs) as usize;
        let x = broadband(n, fs);
        let d = design(fs, Weighting::Wk, 2.0);
        let mut e64 = Evaluator::<f64>::new(&d);
        let mut e32 = Evaluator::<f32>::new(&d);
        let x32: Vec<f32> = x.iter().map(|&v| v as f32).collect();
        let clock = std::time::Instant::now();
        e32.push_all(&x32);
        let ns = clock.elapsed().as_nanos() as f64 / n as f64;
        println!("f32 evaluator: {ns:.0} ns per input sample per channel (this build's opt level)");
        e64.push_all(&x);
        let (m64, m32) = (e64.finish(), e32.finish());
        let mut worst = [
            ("rms", rel(m32.rms, m64.rms)),
            ("a_w", rel(m32.a_w, m64.a_w)),
            ("vdv", rel(m32.vdv, m64.vdv)),
            ("mtvv", rel(m32.mtvv, m64.mtvv)),
            ("msdv", rel(m32.msdv, m64.msdv)),
            ("peak", rel(m32.peak, m64.peak)),
        ]
        .to_vec();
        let band = (0..m64.band_rms.len())
            .map(|i| rel(m32.band_rms[i], m64.band_rms[i]))
            .fold(0.0, f64::max);
        worst.push(("band (worst of 20)", band));
        println!(
            "fs {fs} Hz, {n} samples, a_w {:.4} m/s²: f32 vs f64 relative:",
            m64.a_w
        );
        for (name, e) in &worst {
            println!("  {name:>20}: {e:.2e}");
            assert!(*e < 1e-3, "{name}: {e}");
        }
        // The f32 state read back through from_state gives the same metrics as finish().
        let acc = ChannelAccumulators::from_state(e32.state(), e32.samples(), &d);
        assert_eq!(ChannelMetrics::from_accumulators(&acc, &d), m32);
    }
}

#[test]
fn samples_before_start_move_filters_but_not_accumulators() {
    let fs = 4000.0;
    let sine = |t: f64| (2.0 * PI * 6.3 * t).sin();
    // A 50 ms, 20 m/s² shock at 1 s on top of the sine; metrics from 5 s.
    let spiked = |t: f64| sine(t) + if (t - 1.0).abs() < 0.025 { 20.0 } else { 0.0 };
    let with_start = run(&design(fs, Weighting::Wk, 5.0), 25 * 4000, spiked);
    let clean = run(&design(fs, Weighting::Wk, 5.0), 25 * 4000, sine);
    let from_zero = run(&design(fs, Weighting::Wk, 0.0), 25 * 4000, spiked);
    assert!((with_start.duration_s - 20.0).abs() < 1e-9);
    // The spike's ringing has decayed (Wk's slowest pole, 0.4 Hz with Q = 0.71, decays as
    // e^{-1.8 t}) but not to zero: the metrics agree to 1e-3, while without the start time the
    // spike dominates the peak.
    println!(
        "peak {} vs clean {}, a_w {} vs {}",
        with_start.peak, clean.peak, with_start.a_w, clean.a_w
    );
    assert!(
        rel(with_start.peak, clean.peak) < 1e-3,
        "spike leaked into peak"
    );
    assert!(rel(with_start.a_w, clean.a_w) < 1e-3);
    assert!(
        from_zero.peak > 5.0 * clean.peak,
        "without start the spike counts"
    );
    assert!((from_zero.duration_s - 25.0).abs() < 1e-9);
}

#[test]
fn design_layout_is_what_the_docs_say() {
    use ridesweep::iso2631::evaluator::{COEFF_LEN, NUM_SECTIONS, STATE_LEN};
    let d = design(4000.0, Weighting::Wk, 0.0);
    assert_eq!(d.weighting_decimation(), 4);
    assert_eq!(d.band_decimation(), 8);
    // 3 anti-alias + 4 weighting + 4 Wf + 60 band + 18 decimator sections.
    assert_eq!(NUM_SECTIONS, 89);
    assert_eq!(STATE_LEN, 205);
    assert_eq!(ridesweep::iso2631::state_len(), 205);
    assert_eq!(d.level_rate_hz(6), 4000.0 / 8.0 / 64.0);
    // The split of the state across the GPU's invocations covers it once, and each part is
    // small (≤ 64 f32: no spill on discrete GPUs).
    let parts = d.invocation_states();
    let mut all: Vec<usize> = parts.iter().flatten().copied().collect();
    all.sort_unstable();
    assert_eq!(all, (0..STATE_LEN).collect::<Vec<_>>());
    let sizes: Vec<usize> = parts.iter().map(Vec::len).collect();
    println!(
        "state values per phase of an ISO invocation (front with level 0, levels 1–6): {sizes:?}"
    );
    assert!(sizes.iter().all(|&n| n <= 64), "{sizes:?}");
    let t = d.coefficient_table();
    assert_eq!(t.len(), COEFF_LEN);
    assert!((t[COEFF_LEN - 1] as f64 - (1.0 - (-1.0f64 / 1000.0).exp())).abs() < 1e-9);
    let d1k = design(1000.0, Weighting::Wk, 0.0);
    assert_eq!((d1k.weighting_decimation(), d1k.band_decimation()), (1, 2));
    assert!(EvaluatorDesign::new(EvaluatorConfig {
        fs_hz: 100.0,
        weighting: Weighting::Wk,
        start_s: 0.0
    })
    .is_err());
}

/// Why the sections are state-variable filters: the same designed biquads run in f32 as
/// transposed direct form II lose far more accuracy than the SVF realisation the evaluator
/// uses. Printed for the record; asserted only for the SVF (and that TDF2 is worse).
#[test]
fn svf_beats_direct_form_in_f32() {
    use ridesweep::iso2631::biquad::{Biquad, Svf};
    use ridesweep::iso2631::evaluator::SEC_WEIGHTING;
    let fs = 4000.0;
    let d = design(fs, Weighting::Wk, 0.0);
    let fb = d.band_rate_hz();
    let fw = d.weighting_rate_hz();
    let x = broadband((fs * 30.0) as usize, fs);
    // Cascades at their own rate, fed with every D-th input sample (the filters' behaviour
    // in f32 is what is compared, not the anti-aliasing).
    // The 1 Hz band as a single-rate bank would run it, at fb (the octave pyramid runs it
    // at fb/64, where its poles are far from z = 1 and either form would do).
    let single_rate_band = ridesweep::iso2631::bands::design_band(0, fb);
    let cases: [(&str, &[Biquad], usize); 2] = [
        ("1 Hz band @ fb", &single_rate_band, (fs / fb) as usize),
        (
            "Wk @ fw",
            &d.sections()[SEC_WEIGHTING..SEC_WEIGHTING + 4],
            (fs / fw) as usize,
        ),
    ];
    for (name, secs, step) in cases {
        let input: Vec<f64> = x.iter().step_by(step).copied().collect();
        let rms = |y: &[f64]| (y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64).sqrt();
        let tdf2 = |v: &[f64], f32_path: bool| -> Vec<f64> {
            let mut st = vec![[0.0f64; 2]; secs.len()];
            let mut st32 = vec![[0.0f32; 2]; secs.len()];
            v.iter()
                .map(|&x| {
                    let mut u = x;
                    let mut u32 = x as f32;
                    for (k, b) in secs.iter().enumerate() {
                        let [b0, b1, b2, a1, a2] = b.0;
                        if f32_path {
                            let [b0, b1, b2, a1, a2] = [b0, b1, b2, a1, a2].map(|c| c as f32);
                            let s = &mut st32[k];
                            let y = b0 * u32 + s[0];
                            s[0] = b1 * u32 - a1 * y + s[1];
                            s[1] = b2 * u32 - a2 * y;
                            u32 = y;
                        } else {
                            let s = &mut st[k];
                            let y = b0 * u + s[0];
                            s[0] = b1 * u - a1 * y + s[1];
                            s[1] = b2 * u - a2 * y;
                            u = y;
                        }
                    }
                    if f32_path {
                        u32 as f64
                    } else {
                        u
                    }
                })
                .collect()
        };
        let svf32 = |v: &[f64]| -> Vec<f64> {
            let c: Vec<[f32; 6]> = secs.iter().map(|b| Svf::from_biquad(b).cast()).collect();
            let mut st = vec![[0.0f32; 2]; secs.len()];
            v.iter()
                .map(|&x| {
                    let mut u = x as f32;
                    for (k, ck) in c.iter().enumerate() {
                        u = Svf::tick(ck, &mut st[k], u);
                    }
                    u as f64
                })
                .collect()
        };
        let reference = rms(&tdf2(&input, false));
        let e_tdf2 = (rms(&tdf2(&input, true)) / reference - 1.0).abs();
        let e_svf = (rms(&svf32(&input)) / reference - 1.0).abs();
        println!("{name}: f32 rms error TDF2 {e_tdf2:.2e}, SVF {e_svf:.2e}");
        assert!(e_svf < 1e-4, "{name}: SVF {e_svf}");
        assert!(e_tdf2 > e_svf, "{name}");
    }
}
