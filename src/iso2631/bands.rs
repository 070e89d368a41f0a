//! One-third-octave band filters, 1 to 80 Hz (20 bands, IEC 61260 base-10 series).
//!
//! Each band is a 6th-order Butterworth band-pass (order-3 low-pass prototype, three biquads)
//! whose edges centre·10^(∓1/20) are pre-warped, so the digital filter has its −3 dB points
//! exactly at the nominal band edges and unit gain at the (warped) geometric centre. Each band
//! runs at the rate of its octave in the evaluator's pyramid (`octaves.rs`): 80–50 Hz at the band
//! rate fb ∈ [500, 1000) Hz, each lower octave at half the rate of the one above, so every
//! band sees the same ratio of rate to centre frequency (≈ 6.3 at the top of an octave) and the
//! 1 Hz band's poles are as far from z = 1 as the 80 Hz band's.
//!
//! Achieved (printed by `cargo test --test iso2631 bands:: -- --nocapture`, 4 kHz input): a sine
//! at an exact centre 10^(n/10) Hz reads its own band within 1.1e-4 (the worst is 80 Hz, the
//! anti-alias droop; every other band within 8.4e-6); the adjacent bands read it at
//! 0.107–0.131 of its rms (−19.4 to −17.7 dB), the inherent skirt of a 6th-order Butterworth one-third-octave filter, the usual
//! realisation of a class-1 band filter (the IEC 61260 mask itself was not checked point by
//! point); bands two away read < 2 %.
//! The −3 dB points sit on the nominal edges within 2e-3.
//!
//! Settling: the 1 Hz band's least damped poles (Q ≈ 8.7) decay as e^{−0.36 t}, so its reading
//! needs about 20 s after a start transient to settle to 1e-3, and its 0.23 Hz bandwidth needs
//! records much longer than 1/B ≈ 4 s for a stable rms of a random signal. Bands 0.5–0.8 Hz are
//! not provided: an eighth level of the pyramid would hold them, but they need records of
//! minutes to settle and to average.

use super::biquad::Biquad;
use num_complex::Complex64;
use std::f64::consts::PI;

/// Number of one-third-octave bands (1 Hz … 80 Hz nominal).
pub const NUM_BANDS: usize = 20;
/// Biquads per band filter.
pub const BAND_SECTIONS: usize = 3;

/// Nominal band centres in Hz (the labels of ISO 2631 tables).
pub const BAND_NOMINAL_HZ: [f64; NUM_BANDS] = [
    1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0,
    50.0, 63.0, 80.0,
];

/// Nominal centres as text, the keys of the JSON `bands` object.
pub const BAND_LABELS: [&str; NUM_BANDS] = [
    "1", "1.25", "1.6", "2", "2.5", "3.15", "4", "5", "6.3", "8", "10", "12.5", "16", "20", "25",
    "31.5", "40", "50", "63", "80",
];

/// Exact centre of band `i` (0 = 1 Hz): 10^(i/10) Hz.
pub fn band_centre_hz(i: usize) -> f64 {
    10f64.powf(i as f64 / 10.0)
}

/// Lower and upper edge of band `i` in Hz: centre·10^(∓1/20).
pub fn band_edges_hz(i: usize) -> (f64, f64) {
    let c = band_centre_hz(i);
    let r = 10f64.powf(0.05);
    (c / r, c * r)
}

/// The three biquads of band `i` at sampling rate `fs_hz` (must exceed twice the upper edge).
pub fn design_band(i: usize, fs_hz: f64) -> [Biquad; BAND_SECTIONS] {
    let (f1, f2) = band_edges_hz(i);
    let c = 2.0 * fs_hz;
    let warp = |f: f64| c * (PI * f / fs_hz).tan();
    let (w1, w2) = (warp(f1), warp(f2));
    let w0sq = w1 * w2;
    let bw = w2 - w1;
    // Low-pass prototype poles of order 3: −1 and −½ ± j√3/2. Each maps to the two roots of
    // s² − p·B·s + ω0² = 0; the real one gives a conjugate pair (one section), the complex
    // pair gives two sections.
    let section = |s: Complex64| {
        let d = [1.0, -2.0 * s.re, s.norm_sqr()];
        Biquad::bilinear([0.0, bw, 0.0], d, c)
    };
    let roots = |p: Complex64| {
        let pb = p * bw;
        let r = (pb * pb - 4.0 * w0sq).sqrt();
        ((pb + r) / 2.0, (pb - r) / 2.0)
    };
    let (r0, _) = roots(Complex64::new(-1.0, 0.0));
    let (ra, rb) = roots(Complex64::new(-0.5, 3f64.sqrt() / 2.0));
    [section(r0), section(ra), section(rb)]
}
