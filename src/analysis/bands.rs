//! 1/3-octave band rms from the response PSD: the fast frequency-domain answer for a
//! stationary road that the sweep's time-domain band values are compared with.
//!
//! Bands follow the base-10 series: band n has centre 10^(n/10) Hz and edges
//! 10^((n ± ½)/10) Hz; the nominal labels 1 … 80 Hz are those of
//! [`crate::sim::metrics::BAND_LABELS`] (n = 0 … 19).

use super::freq_response::{FreqModel, N_OUT};
use crate::sim::metrics::BAND_LABELS;

/// Centre and edges (Hz) of band n (centre 10^(n/10)).
pub fn band_edges(n: usize) -> (f64, f64, f64) {
    let x = n as f64 / 10.0;
    (10f64.powf(x), 10f64.powf(x - 0.05), 10f64.powf(x + 0.05))
}

/// Simpson intervals per band: the PSD varies smoothly within a 23 % wide band except at
/// lightly damped peaks, and the model's least damped poles (ζ ≈ 0.15) are 2ζ ≈ 30 % wide.
pub const INTERVALS_PER_BAND: usize = 32;

/// rms (units of each output) per 1/3-octave band, `[band][output]`, bands of
/// [`BAND_LABELS`]: the random part integrated over the band edges plus the undulation's
/// line when its frequency falls inside the band (lower edge inclusive).
pub fn third_octave_rms(fm: &FreqModel) -> Vec<[f64; N_OUT]> {
    let line = fm.line_variance();
    let f_line = fm.road.line_omega_t() / std::f64::consts::TAU;
    (0..BAND_LABELS.len())
        .map(|n| {
            let (_, lo, hi) = band_edges(n);
            let tau = std::f64::consts::TAU;
            let v = fm.random_variance(tau * lo, tau * hi, INTERVALS_PER_BAND);
            let with_line = (lo..hi).contains(&f_line);
            std::array::from_fn(|i| (v[i] + if with_line { line[i] } else { 0.0 }).sqrt())
        })
        .collect()
}
