//! The octave structure of the band path (IEC 61260 / ANSI S1.11 multirate analysers): the
//! one-third-octave bank is split into octaves of three bands, the top octave runs at the band
//! rate fb = fs/D_b, and each lower octave at half the rate of the one above it, its input the
//! output of a decimating low-pass (this file's [`decimator`]) with every second sample kept.
//!
//! Level k (k = 0 … [`NUM_LEVELS`] − 1) runs at fb/2^k: its sample m is produced at input
//! index (m + 1)·D_b·2^k − 1. Octave k holds bands 19 − 3k − 2 … 19 − 3k (the lowest octave
//! the two bands 1 and 1.25 Hz). Per input sample the band path costs
//! Σ_k (3·3 + 3)/(D_b·2^k) ≈ 24/D_b section updates instead of 60/D_b with every band at fb,
//! and the low bands' poles sit far from z = 1 at their low rates.
//!
//! # The decimating low-pass
//! A 6th-order Butterworth low-pass at [`DECIMATOR_CUTOFF`]·r (r the rate of the level it
//! filters), bilinear and pre-warped. What it must do at r ≥ 500/2^k Hz (worst case D_b·fb =
//! fs at the 500 Hz floor): pass the next octave's bands (top edge 0.0898·r) and remove what
//! would alias onto them after dropping every second sample (0.41·r and up). Achieved:
//! amplitude droop 8.1e-6 at 0.0898·r and 1.8e-6 at the next octave's top centre 0.0796·r;
//! attenuation ≥ 81 dB from 0.41·r to r/2 (the test below). A band's reading carries the droop of the
//! decimators above it (the one right above dominates; the others see it an octave or more
//! lower), well inside the band tests' 1.3e-4.
//!
//! # Wf
//! The motion sickness weighting Wf (nothing above 2 Hz) runs at level [`WF_LEVEL`]
//! (fb/8 ∈ [62.5, 125) Hz for fs ≥ 500 Hz·8): the matched design needs no higher rate and its
//! 0.08 Hz poles stay far from z = 1.

use super::biquad::Biquad;
use super::NUM_BANDS;
use std::f64::consts::PI;

/// Levels of the band path: octaves of three bands from 80 Hz down to 1 Hz (7: the lowest
/// holds two bands).
pub const NUM_LEVELS: usize = 7;
/// Bands per octave.
pub const BANDS_PER_OCTAVE: usize = 3;
/// Sections of one decimating low-pass (6th order).
pub const DECIMATOR_SECTIONS: usize = 3;
/// Decimators: one above every level but the top (level k + 1 is fed by decimator k).
pub const NUM_DECIMATORS: usize = NUM_LEVELS - 1;
/// Decimator cutoff as a fraction of the rate it runs at: 0.2 passes the next octave flat
/// (droop ≤ 8.1e-6) and leaves ≥ 81 dB from 0.41 of the rate (see module docs).
pub const DECIMATOR_CUTOFF: f64 = 0.2;
/// Level at which Wf runs (fb/8).
pub const WF_LEVEL: usize = 3;

/// The level (octave) of band `i` (0 = 1 Hz … 19 = 80 Hz).
pub const fn band_level(i: usize) -> usize {
    (NUM_BANDS - 1 - i) / BANDS_PER_OCTAVE
}

/// The bands of level `k`, lowest first.
pub fn level_bands(k: usize) -> std::ops::Range<usize> {
    let top = NUM_BANDS - 1 - BANDS_PER_OCTAVE * k;
    top.saturating_sub(BANDS_PER_OCTAVE - 1)..top + 1
}

/// Input samples per level-k sample: D_b·2^k.
pub fn level_period(decim_b: u32, k: usize) -> u64 {
    (decim_b as u64) << k
}

/// The decimating low-pass that feeds level k + 1, designed at level k's rate `rate_hz`.
pub fn decimator(rate_hz: f64) -> [Biquad; DECIMATOR_SECTIONS] {
    butterworth_lowpass6(DECIMATOR_CUTOFF * rate_hz, rate_hz)
}

/// 6th-order Butterworth low-pass at `fc_hz`, bilinear with pre-warping, three sections.
pub fn butterworth_lowpass6(fc_hz: f64, fs_hz: f64) -> [Biquad; 3] {
    let c = 2.0 * fs_hz;
    let wc = c * (PI * fc_hz / fs_hz).tan();
    std::array::from_fn(|k| {
        // Butterworth pole pairs of order 6: s² + 2 sin(π(2k+1)/12)·ωc·s + ωc².
        let damping = 2.0 * (PI * (2 * k + 1) as f64 / 12.0).sin();
        Biquad::bilinear([0.0, 0.0, wc * wc], [1.0, damping * wc, wc * wc], c)
    })
}

/// Where a chunk's level samples lie in the GPU's pyramid buffer: one record per channel,
/// levels 1 … 6 (level 0's samples are taken through octave 0 where they are made, in the
/// front), level k's samples of the chunk at `offset(k) ..`, slot j holding the level's sample
/// ⌊first/P_k⌋ + j (P_k = D_b·2^k) of a chunk whose first input index is `first`. The
/// capacity of level k is ⌊(chunk + 1)/P_k⌋ + 2 (a chunk of at most chunk + 1 input samples
/// produces at most ⌈(chunk + 1)/P_k⌉ level samples). The WGSL twin is generated from this
/// (`gpu::codegen`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PyramidLayout {
    /// D_b.
    pub decim_b: u32,
    /// Input samples per dispatch chunk, at most (chunk_steps + 1).
    pub chunk_samples: u32,
}

impl PyramidLayout {
    /// Capacity of level k, samples.
    pub fn capacity(&self, k: usize) -> u64 {
        self.chunk_samples as u64 / level_period(self.decim_b, k) + 2
    }

    /// First slot of level k ≥ 1 in a record.
    pub fn offset(&self, k: usize) -> u64 {
        (1..k).map(|j| self.capacity(j)).sum()
    }

    /// f32 values per channel record.
    pub fn record_len(&self) -> u64 {
        self.offset(NUM_LEVELS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::iso2631::biquad::cascade_response;

    /// The figures of the module docs: pass band flat to the next octave's top edge, stop
    /// band from 0.41 of the rate.
    #[test]
    fn decimator_passes_the_next_octave_and_stops_its_images() {
        for r in [500.0, 731.0, 999.0] {
            let d = decimator(r);
            let g = |f: f64| cascade_response(&d, f, r).norm();
            let edge = 1.0 - g(0.0898 * r);
            let centre = 1.0 - g(0.0796 * r);
            let stop = (0..=90)
                .map(|j| g((0.41 + j as f64 * 0.001) * r))
                .fold(0.0, f64::max);
            println!("rate {r} Hz: droop {edge:.2e} at the edge, {centre:.2e} at the centre, stop {:.1} dB", 20.0 * stop.log10());
            assert!(edge.abs() < 2e-5 && centre.abs() < 5e-6, "{edge} {centre}");
            assert!(stop < 1e-4, "{stop}");
        }
    }

    #[test]
    fn octaves_cover_every_band_once() {
        let mut seen = [0; NUM_BANDS];
        for k in 0..NUM_LEVELS {
            for i in level_bands(k) {
                assert_eq!(band_level(i), k);
                seen[i] += 1;
            }
        }
        assert!(seen.iter().all(|&n| n == 1), "{seen:?}");
        let layout = PyramidLayout {
            decim_b: 8,
            chunk_samples: 1001,
        };
        assert_eq!(layout.capacity(1), 64);
        assert_eq!(layout.offset(2), 64);
        assert_eq!(
            layout.record_len(),
            (1..7).map(|k| 1001 / (8 << k) + 2).sum::<u64>()
        );
    }
}
