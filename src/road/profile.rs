//! The road profile as a pure function of (seed, track, distance), and its sampled form.
//!
//! H(l) = (1 − q) H0(l) + q H1(l), with H0 = Σ_k A_k cos(Ω_k l + φ_k) and
//! H1 = A_d cos(2π l / l1 + φ), A_d = sqrt(2 D0 q / (1 − q)) (paper Appendix C).
//!
//! Phases are carried in 32-bit fixed point (a full turn = 2^32): the phase of harmonic k
//! at grid index j is `phi0_k + j·inc_k` with wrapping u32 arithmetic, where
//! `inc_k = round(Ω_k dx / 2π · 2^32)`. Integer arithmetic is bit-identical in Rust and
//! WGSL, so the GPU evaluates exactly the same phases and the cosine's argument always
//! stays in [0, 2π), where f32 is accurate (a plain f32 Ω·l at l = 100 m would lose
//! 1e-3 rad). The frequency actually used is `inc_k · 2π / (2^32 dx)`, within 1e-8
//! relative of Ω_k. The same holds for the harmonic undulation.
//!
//! A raised-cosine ramp-in over the first `ramp_length` metres brings the road up from
//! zero smoothly; distances l ≤ 0 (the rear wheels before they reach the start) are flat.

use super::rng::{hash32, Stream};
use super::spectrum::{Harmonic, RoadSpectrum};
use crate::config::{HarmonicPhase, RoadConfig, TrackRelation};
use crate::error::{Error, Result};

/// Fixed-point phase: 2^32 units per turn.
const TURN: f64 = 4_294_967_296.0;

/// Everything that defines a family of roads; with a seed it defines one road.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadModel {
    /// Spectrum of the random part.
    pub spectrum: RoadSpectrum,
    /// Harmonics (unit-C amplitudes, nominal frequencies).
    pub harmonics: Vec<Harmonic>,
    /// Harmonic proportion q.
    pub q: f64,
    /// Wavelength of the harmonic undulation, m.
    pub l1: f64,
    /// Fixed phase of H1, or None for a seeded random phase.
    pub harmonic_phase: Option<f64>,
    /// Left/right relation.
    pub tracks: TrackRelation,
    /// Grid spacing, m.
    pub dx: f64,
}

/// Per-harmonic fixed-point data of one road seed: the table the GPU receives.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseTable {
    /// Phase increment per grid sample of each harmonic, 2^-32 turn.
    pub inc: Vec<u32>,
    /// Initial phase (at j = 0) per harmonic of the left track.
    pub phi0_left: Vec<u32>,
    /// Initial phase of the right track.
    pub phi0_right: Vec<u32>,
    /// Increment of the harmonic undulation.
    pub inc_h1: u32,
    /// Initial phase of the harmonic undulation.
    pub phi0_h1: u32,
}

/// Phase increment (2^-32 turn per sample) of a frequency Ω (rad/m) on spacing dx.
pub fn phase_increment(omega: f64, dx: f64) -> u32 {
    ((omega * dx / std::f64::consts::TAU * TURN).round() as u64 & 0xffff_ffff) as u32
}

/// The angle in [0, 2π) of a fixed-point phase.
#[inline]
pub fn phase_angle(phase: u32) -> f64 {
    phase as f64 * (std::f64::consts::TAU / TURN)
}

impl RoadModel {
    /// Builds the road model from a validated config section.
    pub fn from_config(r: &RoadConfig) -> Result<Self> {
        let spectrum = RoadSpectrum {
            w: r.w,
            omega_min: std::f64::consts::TAU / r.l_max,
            omega_max: std::f64::consts::TAU / r.l_min,
            harmonics: r.harmonics,
        };
        let harmonic_phase = match &r.harmonic_phase {
            HarmonicPhase::Fixed(p) => Some(*p),
            HarmonicPhase::Named(s) if s == "random" => None,
            HarmonicPhase::Named(s) => {
                return Err(Error::param(
                    "road.harmonic_phase",
                    format!("`{s}`: expected a number (rad) or \"random\""),
                ))
            }
        };
        Ok(RoadModel {
            harmonics: spectrum.harmonics(),
            spectrum,
            q: r.q,
            l1: r.l1,
            harmonic_phase,
            tracks: r.tracks,
            dx: r.l_min / r.samples_per_min_wavelength as f64,
        })
    }

    /// The amplitude A_d of the harmonic undulation for unevenness C.
    pub fn harmonic_amplitude(&self, c: f64) -> f64 {
        if self.q <= 0.0 {
            0.0
        } else {
            (2.0 * self.spectrum.d0(c) * self.q / (1.0 - self.q)).sqrt()
        }
    }

    /// The fixed-point phase table of one road seed.
    pub fn phase_table(&self, seed: u32) -> PhaseTable {
        let n = self.harmonics.len() as u32;
        let left: Vec<u32> = (0..n)
            .map(|k| hash32(seed, Stream::RoadPhaseLeft as u32, k))
            .collect();
        let right = match self.tracks {
            TrackRelation::Identical => left.clone(),
            TrackRelation::Independent => (0..n)
                .map(|k| hash32(seed, Stream::RoadPhaseRight as u32, k))
                .collect(),
        };
        let phi0_h1 = match self.harmonic_phase {
            Some(p) => ((p / std::f64::consts::TAU).rem_euclid(1.0) * TURN) as u64 as u32,
            None => hash32(seed, Stream::HarmonicPhase as u32, 0),
        };
        PhaseTable {
            inc: self
                .harmonics
                .iter()
                .map(|h| phase_increment(h.omega, self.dx))
                .collect(),
            phi0_left: left,
            phi0_right: right,
            inc_h1: phase_increment(std::f64::consts::TAU / self.l1, self.dx),
            phi0_h1,
        }
    }

    /// The un-ramped road height (m) of `track` (0 left, 1 right) at grid index j, for
    /// unevenness C: the exact function that both integrators sample.
    pub fn height_at_index(&self, table: &PhaseTable, c: f64, track: usize, j: i64) -> f64 {
        let phi0 = if track == 0 {
            &table.phi0_left
        } else {
            &table.phi0_right
        };
        let ju = j as u32; // wrapping: negative j works in two's complement
        let mut h0 = 0.0;
        for ((h, &inc), &p0) in self.harmonics.iter().zip(&table.inc).zip(phi0) {
            h0 += h.unit_amplitude * phase_angle(p0.wrapping_add(ju.wrapping_mul(inc))).cos();
        }
        let h1 = phase_angle(table.phi0_h1.wrapping_add(ju.wrapping_mul(table.inc_h1))).cos();
        let sc = c.sqrt();
        (1.0 - self.q) * sc * h0 + self.q * self.harmonic_amplitude(c) * h1
    }

    /// The un-ramped road height at an arbitrary distance l (m): the continuous function
    /// whose samples [`Self::height_at_index`] returns (equal to it at l = j·dx).
    pub fn height_exact(&self, table: &PhaseTable, c: f64, track: usize, l: f64) -> f64 {
        let phi0 = if track == 0 {
            &table.phi0_left
        } else {
            &table.phi0_right
        };
        let s = l / self.dx;
        let mut h0 = 0.0;
        for ((h, &inc), &p0) in self.harmonics.iter().zip(&table.inc).zip(phi0) {
            h0 += h.unit_amplitude
                * (phase_angle(p0) + inc as f64 / TURN * std::f64::consts::TAU * s).cos();
        }
        let h1 = (phase_angle(table.phi0_h1)
            + table.inc_h1 as f64 / TURN * std::f64::consts::TAU * s)
            .cos();
        (1.0 - self.q) * c.sqrt() * h0 + self.q * self.harmonic_amplitude(c) * h1
    }
}

/// The raised-cosine ramp-in window over [0, ramp_length] (m); 0 for l ≤ 0.
#[inline]
pub fn ramp_window(l: f64, ramp_length: f64) -> f64 {
    if l <= 0.0 {
        0.0
    } else if l >= ramp_length {
        1.0
    } else {
        0.5 * (1.0 - (std::f64::consts::PI * l / ramp_length).cos())
    }
}
